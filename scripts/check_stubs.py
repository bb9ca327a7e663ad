"""The shipped stubs (python/stereorig/_core.pyi) are current, and mypy --strict accepts typed user code.

Regenerates the stub of the built extension with pybind11-stubgen and compares it with the committed one;
`python scripts/check_stubs.py --write` refreshes the committed file after an API change.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STUB = ROOT / "python" / "stereorig" / "_core.pyi"


def generate() -> str:
    with tempfile.TemporaryDirectory() as out:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "pybind11_stubgen",
                "stereorig._core",
                "-o",
                out,
                "--numpy-array-use-type-var",
                "--exit-code",
            ],
            check=True,
            cwd=tempfile.gettempdir(),
            env={**os.environ, "STEREORIG_STUBGEN": "1"},  # the raw bindings, whose signatures pybind11 prints
        )
        return fix_up((Path(out) / "stereorig" / "_core.pyi").read_text())


# The exception classes are made with PyErr_NewException under the public name stereorig.X, which the
# generator turns into imports from the package (a cycle); write them as the classes they are.
EXCEPTIONS = {
    "Error": "Exception",
    "InvalidArgumentError": "ValueError, Error",
    "FormatError": "InvalidArgumentError",
    "CalibrationError": "InvalidArgumentError",
    "DeviceError": "OSError, Error",
    "DeviceTimeout": "DeviceError, TimeoutError",
}


def fix_up(text: str) -> str:
    lines = [
        ln for ln in text.splitlines() if not (ln.startswith("from stereorig import ") and ln.split()[-1] in EXCEPTIONS)
    ]
    at = next(i for i, ln in enumerate(lines) if ln.startswith("__all__"))
    classes = [f"class {name}({bases}):\n    ..." for name, bases in EXCEPTIONS.items()]
    lines[at + 1 : at + 1] = classes
    out = "\n".join(lines) + "\n"
    out = out.replace(
        "__hash__: typing.ClassVar[None] = None", "__hash__: typing.ClassVar[None]  # type: ignore[assignment]"
    )
    out = out.replace("arg0: tuple)", "arg0: tuple[typing.Any, ...])")
    out = out.replace(
        "def read_recording_index(directory: str) -> tuple[list, str]:",
        "def read_recording_index(directory: str) -> tuple[list[tuple[int, str, int, float, float, str]], str]:",
    )
    # bindings/new_guard.cpp's refusing __new__ and the __init_subclass__ that restores allocation for Python
    # subclasses are not API: left out, as for any class whose __new__ is not meant to be called.
    for block in (GUARD_NEW, GUARD_INIT_SUBCLASS):
        out = out.replace(block, "")
    return out


GUARD_NEW = """    @staticmethod
    def __new__(*args, **kwargs):
        \"\"\"
        Refused: call the class instead.
        \"\"\"
"""
GUARD_INIT_SUBCLASS = """    @staticmethod
    def __init_subclass__(arg0: typing.Any, **kwargs) -> None:
        ...
"""


def main() -> int:
    fresh = generate()
    if "--write" in sys.argv:
        STUB.write_text(fresh)
        print(f"wrote {STUB}")
        return 0
    if not STUB.exists() or STUB.read_text() != fresh:
        print(f"{STUB} is stale: run `.venv/bin/python scripts/check_stubs.py --write`", file=sys.stderr)
        return 1
    # mypy --strict on the package sources with their stubs, and on a typed user script.
    subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--strict",
            "--no-incremental",
            "--cache-dir",
            "/dev/null",
            str(ROOT / "python" / "stereorig"),
            str(ROOT / "examples" / "python"),
        ],
        check=True,
        cwd=ROOT,
    )
    print("stubs: current; mypy --strict accepts examples/python")
    return 0


if __name__ == "__main__":
    sys.exit(main())
