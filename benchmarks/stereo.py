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

import sys

from _binaries import run_passthrough  # benchmarks/ is on sys.path when a script here runs

if __name__ == "__main__":
    sys.exit(run_passthrough("bench_sgm", "STEREORIG_BENCH_SGM", sys.argv[1:], __doc__ or ""))
