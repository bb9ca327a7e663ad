#!/usr/bin/env python3
"""Camera models, stereorig vs OpenCV: runs the C++ benchmark binary bench_camera and passes its table through.

The binary is built with the C++ tests (STEREORIG_BUILD_TESTS=ON, as `make build` does). It is looked up, in order:
  1. the first argument, if it is not an option (a path to bench_camera),
  2. the environment variable STEREORIG_BENCH_CAMERA,
  3. build/wheel/cpp/benchmarks/bench_camera (the `make build` tree),
  4. any other build/*/cpp/benchmarks/bench_camera, newest first.
Every remaining argument goes to the binary (--data DIR, --threads N, --min-time SECONDS).
Exit status: the binary's own, or 1 if it cannot be found or run.
"""

from __future__ import annotations

import sys

from _binaries import run_passthrough  # benchmarks/ is on sys.path when a script here runs

if __name__ == "__main__":
    sys.exit(run_passthrough("bench_camera", "STEREORIG_BENCH_CAMERA", sys.argv[1:], __doc__ or ""))
