#!/usr/bin/env python3
"""Stereo matching, stereorig vs OpenCV: runs the C++ benchmark binary bench_sgm and passes its one table through.

Rows per pair (teddy, cones: Middlebury 2003 quarter size, 64 disparities; Aloe from opencv-doc at half size,
128 disparities): ours (SGM 8-path, 8-path without filling, 5-path, 4-path, 8-path on 1 thread, 8-path on the
portable SIMD path, SAD block matcher) and every OpenCV StereoSGBM mode (SGBM, HH, SGBM_3WAY, HH4) plus StereoBM,
all in the same process on the same grey pair with the same thread count (default 2). Columns: median ms per
pair, million cost cells (pixels x disparities) per second, bad-1.0 and bad-2.0 (share of ground-truth pixels
without a value or off by more than 1 / 2 px), density, average error, bad-2.0 among valid pixels, and the
speed ratios against OpenCV's SGBM_3WAY and MODE_HH.

The binary is built with the C++ tests (STEREORIG_BUILD_TESTS=ON, as `make build` does). It is looked up, in order:
  1. the first argument, if it is not an option (a path to bench_sgm),
  2. the environment variable STEREORIG_BENCH_SGM,
  3. build/wheel/cpp/benchmarks/bench_sgm (the `make build` tree),
  4. any other build/*/cpp/benchmarks/bench_sgm, newest first.
Every remaining argument goes to the binary (--data DIR, --opencv-data DIR, --threads N, --min-time SECONDS).
Exit status: the binary's own, or 1 if it cannot be found or run.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BINARY = "bench_sgm"


def find_binary(argv: list[str]) -> tuple[Path | None, list[str], list[Path]]:
    """Returns (binary or None, arguments for it, the places tried)."""
    tried: list[Path] = []
    if argv and not argv[0].startswith("-"):
        return Path(argv[0]), argv[1:], tried
    env = os.environ.get("STEREORIG_BENCH_SGM")
    if env:
        return Path(env), argv, tried
    default = REPO / "build" / "wheel" / "cpp" / "benchmarks" / BINARY
    tried.append(default)
    if default.is_file():
        return default, argv, tried
    others = sorted(
        (p for p in (REPO / "build").glob(f"*/cpp/benchmarks/{BINARY}") if p.is_file()),
        key=lambda p: p.stat().st_mtime,
        reverse=True,
    )
    tried.append(REPO / "build" / "*" / "cpp" / "benchmarks" / BINARY)
    return (others[0] if others else None), argv, tried


def main(argv: list[str]) -> int:
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    binary, args, tried = find_binary(argv)
    if binary is None:
        print(f"stereo.py: {BINARY} not found (tried {', '.join(str(p) for p in tried)}); build it with "
              "`make build` or set STEREORIG_BENCH_SGM", file=sys.stderr)
        return 1
    if not (binary.is_file() and os.access(binary, os.X_OK)):
        print(f"stereo.py: {binary} is not an executable file", file=sys.stderr)
        return 1
    print(f"# {binary}", flush=True)
    try:
        result = subprocess.run([str(binary), *args], check=False)  # the table streams straight through
    except OSError as e:
        print(f"stereo.py: cannot run {binary}: {e}", file=sys.stderr)
        return 1
    if result.returncode != 0:
        print(f"stereo.py: {binary.name} failed with exit status {result.returncode}", file=sys.stderr)
        return result.returncode if result.returncode > 0 else 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
