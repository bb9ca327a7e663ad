"""Builds examples/cpp against both installed forms of the stereorig CMake package and runs it.

1. the wheel's package (``stereorig.get_cmake_dir()``), what ``pip install`` users get;
2. a plain ``cmake --install`` of a standalone C++ build (GNU layout under a prefix), what C++-only
   robot apps get.
Each checks what an app sees: find_package(stereorig CONFIG), the headers, the shared library.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import stereorig

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
CMAKE = str(BIN / "cmake")
NINJA = [f"-DCMAKE_MAKE_PROGRAM={BIN / 'ninja'}", "-G", "Ninja"]
EXPECTED = "pixel 713.750000 1683.750000"  # the lecture's answer for the moved camera


def run(cmd: list[str]) -> str:
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def build_example(name: str, package_arg: str) -> None:
    build = ROOT / "build" / f"example-cpp-{name}"
    shutil.rmtree(build, ignore_errors=True)
    run([CMAKE, "-S", str(ROOT / "examples" / "cpp"), "-B", str(build), *NINJA, package_arg])
    run([CMAKE, "--build", str(build)])
    out = run([str(build / "project_points")])
    if EXPECTED not in out:
        raise SystemExit(f"example ({name}): unexpected output:\n{out}")
    print(f"example ({name}): {out.splitlines()[0]}; {EXPECTED}")


def wheel_compiler() -> list[str]:
    """The wheel build's C++ compiler (scikit-build-core takes Python's, e.g. g++, where CMake alone finds c++):
    with the same compiler path and the Makefile's CCACHE_BASEDIR, ccache serves the standalone build's library
    objects from the wheel build's instead of compiling them again."""
    cache = ROOT / "build" / "wheel" / "CMakeCache.txt"
    if cache.is_file():
        for line in cache.read_text().splitlines():
            if line.startswith("CMAKE_CXX_COMPILER:"):
                return [f"-DCMAKE_CXX_COMPILER={line.partition('=')[2]}"]
    return []


def standalone_install() -> Path:
    build, prefix = ROOT / "build" / "standalone", ROOT / "build" / "install"
    shutil.rmtree(prefix, ignore_errors=True)
    run(
        [
            CMAKE,
            "-S",
            str(ROOT),
            "-B",
            str(build),
            *NINJA,
            "-DCMAKE_BUILD_TYPE=Release",
            *wheel_compiler(),
            "-DSTEREORIG_BUILD_PYTHON=OFF",
            "-DSTEREORIG_BUILD_TESTS=OFF",
            f"-DCMAKE_INSTALL_PREFIX={prefix}",
        ]
    )
    run([CMAKE, "--build", str(build)])
    run([CMAKE, "--install", str(build)])
    return prefix


def main() -> int:
    build_example("wheel", f"-Dstereorig_DIR={stereorig.get_cmake_dir()}")
    prefix = standalone_install()
    build_example("cmake-install", f"-DCMAKE_PREFIX_PATH={prefix}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
