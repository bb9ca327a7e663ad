#!/usr/bin/env python3
"""Times `make test` (or `make demo`) stage by stage in a fresh clone, for the README's table.

    scripts/time_make_test.py [--target test|demo] [--clone DIR] [--keep]

Clones this checkout's HEAD into DIR (default /tmp/stereorig-timing/stereorig, which must not exist: nothing
else beside it), then runs the recipes `make TARGET` runs, in its order, one stage at a time: each stage is
`make -o PREREQ... STAGE`, so a stage runs only its own recipe (make treats the earlier stages as done, as one
`make TARGET` would). Prints each stage's wall time, the total, and the total without the apt step, as a
Markdown table; exits non-zero at the first stage that fails. Stage logs go to a fresh folder under /var/tmp
(printed), so nothing but the clone is in DIR's parent.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# (stage name, make target, targets treated as already made): the order of `make test` / `make demo`.
TEST_STAGES = [
    ("apt (make deps)", "deps", []),
    ("venv", ".venv/.stamp", ["deps"]),
    ("lint", "lint", ["venv"]),
    ("wheel build", "build", ["venv"]),
    ("ctest, pytest, C++ examples, stubs, beside the ASan build", "suites-beside-asan-build", []),
    ("ASan ctest", "run-asan", []),
    ("V4L2 VM + ROS (side by side)", "run-v4l2-and-ros", []),
]
DEMO_STAGES = [
    ("apt (make deps-core)", "deps-core", []),
    ("venv", ".venv/.stamp", ["deps-core"]),
    ("library + bindings build", "build-core", ["venv-core"]),
    ("demo", "demo", ["build-core"]),
]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--target", choices=("test", "demo"), default="test")
    parser.add_argument("--clone", type=Path, default=Path("/tmp/stereorig-timing/stereorig"))
    parser.add_argument("--keep", action="store_true", help="keep the clone afterwards")
    args = parser.parse_args()

    clone: Path = args.clone.resolve()
    if clone.exists():
        sys.exit(f"{clone} exists: give a new folder")
    clone.parent.mkdir(parents=True, exist_ok=True)
    logs = Path(tempfile.mkdtemp(prefix="stereorig-timing-logs-", dir="/var/tmp"))
    print(f"stage logs: {logs}", file=sys.stderr)
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], check=True, capture_output=True, text=True
    ).stdout.strip()
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)

    stages = TEST_STAGES if args.target == "test" else DEMO_STAGES
    rows = []
    for name, target, done in stages:
        command = ["make", *[f"-o{d}" for d in done], target]
        log = logs / f"{target.strip('.').replace('/', '_')}.log"
        t0 = time.monotonic()
        with log.open("w") as out:
            status = subprocess.run(command, cwd=clone, stdout=out, stderr=subprocess.STDOUT).returncode
        seconds = time.monotonic() - t0
        rows.append((name, seconds))
        print(f"{name}: {seconds:.0f} s", file=sys.stderr, flush=True)
        if status != 0:
            print(f"{name} failed (exit {status}); log: {log}", file=sys.stderr)
            return 1
    total = sum(s for _, s in rows)
    apt = rows[0][1]
    print(f"\n`make {args.target}` in a fresh clone of {commit} at {clone}, stage by stage:\n")
    print("| stage | wall time |\n|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds / 60:.1f} min ({seconds:.0f} s) |")
    print(f"| **total** | **{total / 60:.1f} min** ({total:.0f} s) |")
    print(f"| total without the apt step | {(total - apt) / 60:.1f} min ({total - apt:.0f} s) |")
    if not args.keep:
        shutil.rmtree(clone)
    return 0


if __name__ == "__main__":
    sys.exit(main())
