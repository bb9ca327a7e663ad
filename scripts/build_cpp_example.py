"""Builds examples/cpp against the *installed* stereorig package (the wheel's CMake config) and runs it.

Checks what a C++ robot app sees: find_package(stereorig CONFIG), the headers, the shared library.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import stereorig

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    build = ROOT / "build" / "example-cpp"
    shutil.rmtree(build, ignore_errors=True)
    bindir = Path(sys.executable).parent
    cmake = str(bindir / "cmake") if (bindir / "cmake").exists() else "cmake"
    env = dict(os.environ)
    cmd = [cmake, "-S", str(ROOT / "examples" / "cpp"), "-B", str(build), "-G", "Ninja",
           f"-DCMAKE_MAKE_PROGRAM={bindir / 'ninja'}", f"-Dstereorig_DIR={stereorig.get_cmake_dir()}"]
    subprocess.run(cmd, check=True, env=env)
    subprocess.run([cmake, "--build", str(build)], check=True, env=env)
    out = subprocess.run([str(build / "project_points")], check=True, capture_output=True, text=True).stdout
    print(out, end="")
    # The lecture's answer for the moved camera: (713.75, 1683.75).
    if "pixel 713.750000 1683.750000" not in out:
        print("example: unexpected output", file=sys.stderr)
        return 1
    print("example: built against", stereorig.get_cmake_dir(), "and ran correctly")
    return 0


if __name__ == "__main__":
    sys.exit(main())
