"""A private rosmaster on a free loopback port, and processes in its ROS graph. Imports neither pytest nor ROS,
so that benchmarks/ros.py starts the same rig as the tests (tests/ros/conftest.py)."""

from __future__ import annotations

import os
import socket
import subprocess
import time
import xmlrpc.client
from pathlib import Path

from .ros_paths import ROS_PYTHON, START_TIMEOUT

NODELET_MANIFEST = """<?xml version="1.0"?>
<package format="2">
  <name>nodelet</name>
  <version>1.10.2</version>
  <description>Manifest only, for pluginlib's package lookup.</description>
  <maintainer email="none@example.invalid">none</maintainer>
  <license>BSD</license>
</package>
"""


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def ros_environment(root: Path) -> dict[str, str]:
    """The environment of a ROS graph on a free port, its files under ``root`` (which must exist)."""
    site = root / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(f"import sys\nsys.path.append({ROS_PYTHON!r})\n")
    # Debian ships nodelet's library but not its package.xml, and image_proc's nodelet loader (pluginlib)
    # looks the package up through rospack: a bare manifest on ROS_PACKAGE_PATH is all it needs.
    manifest = root / "packages" / "nodelet" / "package.xml"
    manifest.parent.mkdir(parents=True)
    manifest.write_text(NODELET_MANIFEST)
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}",
        ROS_IP="127.0.0.1",
        ROS_HOME=str(root / "home"),
        ROS_LOG_DIR=str(root / "log"),
        ROS_PACKAGE_PATH=f"{root / 'packages'}:/usr/share",
        PYTHONPATH=os.pathsep.join([str(site), *filter(None, [os.environ.get("PYTHONPATH")])]),
    )
    env.pop("ROS_NAMESPACE", None)
    return env


def start_master(env: dict[str, str], log_path: Path) -> subprocess.Popen[bytes]:
    """rosmaster --core on env's port, returned once it answers; stopped (and AssertionError) if it does not."""
    port = env["ROS_MASTER_URI"].rsplit(":", 1)[1]
    with open(log_path, "wb") as log:
        master = subprocess.Popen(
            ["rosmaster", "--core", "-p", port], env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
    proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    deadline = time.monotonic() + START_TIMEOUT
    try:
        while True:
            assert master.poll() is None, f"rosmaster exited: {log_path.read_text()}"
            try:
                proxy.getPid("/test")
                return master
            except OSError:
                assert time.monotonic() < deadline, "rosmaster did not answer"
                time.sleep(0.05)
    except BaseException:
        stop(master)
        raise


def launch(command: list[str], namespace: str, env: dict[str, str], log_path: Path) -> subprocess.Popen[bytes]:
    """A process in a ROS namespace, in its own process group (see ``stop``), its output in ``log_path``."""
    with open(log_path, "wb") as log:  # the child holds its own descriptor
        return subprocess.Popen(
            command,
            env=dict(env, ROS_NAMESPACE=namespace),
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )


# A node's clean shutdown (rospy closing its connections, the device's threads joined) takes under a second
# (0.2-0.9 s measured, with the V4L2 VM beside the suite too), but once took over 5 s with the VM beside it
# (not seen again in 17 runs): 20 s keeps a busy 2-core machine from failing the suite, a hang still shows as -9.
SHUTDOWN_TIMEOUT = 20.0


def stop(process: subprocess.Popen[bytes]) -> None:
    """SIGINT first (ROS nodes shut down cleanly on it), then SIGKILL to the whole process group."""
    if process.poll() is None:
        os.killpg(process.pid, 2)
        try:
            process.wait(timeout=SHUTDOWN_TIMEOUT)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, 9)
            process.wait(timeout=5)
