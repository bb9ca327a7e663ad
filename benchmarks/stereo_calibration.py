#!/usr/bin/env python3
"""Stereo calibration and rectification on Debian opencv-doc's left/right*.jpg: OpenCV's stereo_calib sample (its
own calls, (11,11) and the better (7,7) sub-pixel window) vs stereorig.calibrate_stereo + stereo_rectify, in one run.

Rectification is judged independently of both: corners found by OpenCV with a (5,5) window in the original images,
mapped through each R1/P1, R2/P2 with cv::undistortPoints (C++ binary bench_stereo_calibration), vertical disparity
left - right: RMS over the pairs of each pair's mean, overall RMS and max. Solve-parity with cv::stereoCalibrate and
cv::stereoRectify is a test (cpp/tests/calib/test_stereo_calibrate.cpp, cpp/tests/stereo/test_rectify.cpp).
"""

from __future__ import annotations

import glob
import os
import subprocess
import sys
import tempfile
import time
from typing import Dict

from _binaries import find_binary  # benchmarks/ is on sys.path when a script here runs

DATA = "/usr/share/doc/opencv-doc/examples/data"


def main() -> int:
    import stereorig

    left = sorted(glob.glob(os.path.join(DATA, "left[0-9][0-9].jpg")))
    right = [p.replace("left", "right") for p in left]
    t0 = time.perf_counter()
    rig = stereorig.calibrate_stereo(left, right, stereorig.Chessboard(9, 6, 0.025))
    rect = stereorig.stereo_rectify(rig.left, rig.right, rig.R, rig.T)
    ms = (time.perf_counter() - t0) * 1e3
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "stereo.yml")
        stereorig.save_calibration(rect.calibration(), path, "opencv")
        out = subprocess.run(
            [str(find_binary("bench_stereo_calibration")), "--ours", path], check=True, capture_output=True, text=True
        ).stdout
    v: Dict[str, float] = {}
    for line in out.splitlines():
        key, _, value = line.partition(" ")
        v[key] = float(value)
    v["ours.rms"] = rig.rms
    base = v["opencv11.rms"]
    print(
        "Stereo calibration (RMS over both images, px) and rectification (vertical disparity of independent "
        "(5,5) corners, px)"
    )
    print(f"{'pipeline':<48} {'stereo RMS':>10} {'vs sample':>9} {'pair-mean RMS':>13} {'vert RMS':>9} {'vert max':>9}")
    rows = [
        ("OpenCV stereo_calib sample, cornerSubPix (11,11)", "opencv11"),
        ("OpenCV stereo_calib sample, cornerSubPix (7,7)", "opencv7"),
        (f"stereorig calibrate_stereo + stereo_rectify ({ms:.0f} ms)", "ours"),
    ]
    for label, key in rows:
        rms = v[f"{key}.rms"]
        print(
            f"{label:<48} {rms:>10.4f} {rms / base:>8.2f}x {v[key + '.pair_mean_rms']:>13.4f} "
            f"{v[key + '.vertical_rms']:>9.4f} {v[key + '.vertical_max']:>9.4f}"
        )
    print(
        f"baseline {1000 * rig.baseline:.3f} +- {1000 * rig.baseline_std:.3f} mm; {len(rig.pair_names)} pairs, "
        f"{len(rig.dropped)} dropped"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
