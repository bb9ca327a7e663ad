"""stereorig's OpenNI2 virtual camera: a structured-light camera computed from a known scene (a tilted wall and
a moving sphere; cpp/src/devices/openni2/virtual_camera/scene.h), for offline pipelines and for CI of robots
without hardware. It is an OpenNI2 driver (``libStereorigVirtualCamera.so.0``) installed with the package.

Debian's OpenNI2 loads the drivers in ``OpenNI2/Drivers/`` beside whichever ``libOpenNI2.so.0`` the process
loaded, and has no environment variable for another folder. So the camera is used through a private tree,
put on ``LD_LIBRARY_PATH`` before the process starts:

    tree = stereorig.virtual_camera.make_openni2_tree("/tmp/oni-tree")
    subprocess.run([...], env=stereorig.virtual_camera.environment(tree))
    # in that process: stereorig.open("openni2://stereorig-vcam/0")

or from a shell: ``eval "$(stereorig virtual-camera --tree /tmp/oni-tree)"``.
"""

from __future__ import annotations

import glob
import os
from typing import Dict, Iterable, Optional

URI = "openni2://stereorig-vcam/0"
DRIVER_NAME = "libStereorigVirtualCamera.so.0"
# Debian's drivers kept beside ours by default: recordings (OniFile), the Dummy and real PrimeSense sensors.
DEFAULT_SYSTEM_DRIVERS = ("libOniFile.so.0", "libDummyDevice.so.0", "libPS1080.so.0")


def driver_path() -> str:
    """The installed virtual-camera driver."""
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "lib", "openni2", "Drivers", DRIVER_NAME)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: the virtual camera driver is not installed with this stereorig")
    return path


def system_openni2_library() -> str:
    """Debian's libOpenNI2.so.0 (the one libstereorig links)."""
    for pattern in ("/usr/lib/*/libOpenNI2.so.0", "/usr/lib/libOpenNI2.so.0", "/usr/local/lib/libOpenNI2.so.0"):
        found = sorted(glob.glob(pattern))
        if found:
            return os.path.realpath(found[0])
    raise FileNotFoundError("libOpenNI2.so.0 not found: install Debian's libopenni2-0")


def make_openni2_tree(directory: str, system_drivers: Iterable[str] = DEFAULT_SYSTEM_DRIVERS) -> str:
    """Creates (or refreshes) a private OpenNI2 tree of symlinks in `directory`: libOpenNI2.so.0 and
    OpenNI2/Drivers/ with the virtual camera plus the named Debian drivers that exist. Returns `directory`."""
    library = system_openni2_library()
    drivers = os.path.join(directory, "OpenNI2", "Drivers")
    os.makedirs(drivers, exist_ok=True)
    links = {os.path.join(directory, "libOpenNI2.so.0"): library, os.path.join(drivers, DRIVER_NAME): driver_path()}
    system_folder = os.path.join(os.path.dirname(library), "OpenNI2", "Drivers")
    for name in system_drivers:
        if os.path.isfile(os.path.join(system_folder, name)):
            links[os.path.join(drivers, name)] = os.path.join(system_folder, name)
    for link, target in links.items():
        if os.path.islink(link) or os.path.exists(link):
            os.remove(link)
        os.symlink(target, link)
    return directory


def environment(tree: str, base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """`base` (default os.environ) with `tree` first on LD_LIBRARY_PATH, for a subprocess."""
    env = dict(os.environ if base is None else base)
    env["LD_LIBRARY_PATH"] = os.pathsep.join(p for p in (os.path.abspath(tree), env.get("LD_LIBRARY_PATH")) if p)
    return env


__all__ = ["URI", "driver_path", "make_openni2_tree", "environment", "system_openni2_library"]
