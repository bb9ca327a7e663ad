#!/usr/bin/env python3
"""Chessboard calibration, stereorig vs OpenCV, on Debian opencv-doc's left*/right*.jpg (9x6, 25 mm) and synthetic
corner sets, in one run on the same machine.

Accuracy: RMS reprojection error and worst view of the whole pipeline (corners + solve): OpenCV's sample pipeline
(findChessboardCorners + cornerSubPix (11,11) + calibrateCamera), OpenCV with its best fixed window (7,7), and
stereorig.calibrate (our detection and refinement, board-plane pass, Ceres solve), none rejected.
Speed: the solve alone on OpenCV's own (11,11) corners, cv::calibrateCamera vs stereorig::CalibrateCamera, both in
the C++ process of bench_calibration (built with the C++ tests); 50 and 500 synthetic views.
"""

from __future__ import annotations

import glob
import os
import subprocess
import sys
import time
from typing import Dict

from _binaries import find_binary  # benchmarks/ is on sys.path when a script here runs

DATA = "/usr/share/doc/opencv-doc/examples/data"


def run_cpp() -> Dict[str, float]:
    out = subprocess.run([str(find_binary("bench_calibration"))], check=True, capture_output=True, text=True).stdout
    values = {}
    for line in out.splitlines():
        key, _, value = line.partition(" ")
        values[key] = float(value)
    return values


def main() -> int:
    import stereorig

    cpp = run_cpp()
    print("Accuracy of the whole pipeline (RMS over all corners, none rejected; px)")
    print(f"{'set':<6} {'pipeline':<44} {'RMS':>8} {'worst view':>11} {'vs OpenCV sample':>17}")
    for side in ("left", "right"):
        paths = sorted(glob.glob(os.path.join(DATA, f"{side}[0-9][0-9].jpg")))
        t0 = time.perf_counter()
        ours = stereorig.calibrate(paths, stereorig.Chessboard(9, 6, 0.025))
        ms = (time.perf_counter() - t0) * 1e3
        base = cpp[f"{side}.opencv_rms"]
        rows = [
            ("OpenCV sample: cornerSubPix (11,11)", base, cpp[f"{side}.opencv_worst"]),
            ("OpenCV best fixed window: cornerSubPix (7,7)", cpp[f"{side}7.opencv_rms"], cpp[f"{side}7.opencv_worst"]),
            (
                f"stereorig.calibrate ({ms:.0f} ms, {len(ours.rejected)} rejected)",
                ours.rms,
                float(ours.per_view_rms.max()),
            ),
        ]
        for name, rms, worst in rows:
            print(f"{side:<6} {name:<44} {rms:>8.4f} {worst:>11.4f} {rms / base:>16.2f}x")
    print()
    print("Solve speed on the same corners (median ms; same process; OpenCV default flags)")
    print(f"{'set':<14} {'views':>5} {'OpenCV ms':>10} {'ours ms':>9} {'speed-up':>9} {'|RMS diff| px':>14}")
    for name in ("left", "right", "synthetic50", "synthetic500"):
        cv_ms, our_ms = cpp[f"{name}.opencv_ms"], cpp[f"{name}.ours_ms"]
        diff = abs(cpp[f"{name}.opencv_rms"] - cpp[f"{name}.ours_rms"])
        speed = f"{cv_ms / our_ms:>8.1f}x" if cv_ms == cv_ms else f"{'n/a':>9}"
        cvs = f"{cv_ms:>10.2f}" if cv_ms == cv_ms else f"{'(skipped)':>10}"
        print(
            f"{name:<14} {int(cpp[name + '.views']):>5} {cvs} {our_ms:>9.2f} {speed} "
            f"{(f'{diff:.2e}' if diff == diff else 'n/a'):>14}"
        )
    print("(OpenCV's dense Levenberg-Marquardt is cubic in the views: 500 views would take minutes, so it is skipped.)")
    print()
    detect_12mp(stereorig)
    return 0


def detect_12mp(stereorig) -> None:  # type: ignore[no-untyped-def]
    """stereorig.detect on 4000 x 3000 images: opencv-doc's left01.jpg scaled up (a board) and the Aloe view
    scaled up (no board); the reduced-resolution search is compared with a full-resolution one
    (max_search_side=4000, what detect did before)."""
    import numpy as np

    def upscale(path: str) -> "np.ndarray":
        img = stereorig.imread(path, "gray").astype(np.float32)
        ys = np.clip(((np.arange(3000) + 0.5) * img.shape[0] / 3000 - 0.5).round().astype(int), 0, img.shape[0] - 1)
        xs = np.clip(((np.arange(4000) + 0.5) * img.shape[1] / 4000 - 0.5).round().astype(int), 0, img.shape[1] - 1)
        return np.ascontiguousarray(img[ys][:, xs].astype(np.uint8))

    board = stereorig.Chessboard(9, 6, 0.025)
    images = {
        "board (left01 x6.25)": upscale(os.path.join(DATA, "left01.jpg")),
        "no board (aloeL x3)": upscale(os.path.join(DATA, "aloeL.jpg")),
    }
    print("Detection on 12-megapixel images (4000 x 3000; median of 3 runs, ms)")
    print(f"{'image':<22} {'reduced 1/4 (default)':>22} {'full resolution':>16} {'speed-up':>9} {'found':>6}")
    for name, image in images.items():
        times = {}
        for side in (None, 4000):
            runs = []
            for _ in range(3):
                t0 = time.perf_counter()
                d = (
                    stereorig.detect(image, board)
                    if side is None
                    else stereorig.detect(image, board, max_search_side=side)
                )
                runs.append((time.perf_counter() - t0) * 1e3)
            times[side] = (sorted(runs)[1], d.found)
        (fast, found), (slow, _) = times[None], times[4000]
        print(f"{name:<22} {fast:>22.0f} {slow:>16.0f} {slow / fast:>8.1f}x {str(found):>6}")


if __name__ == "__main__":
    sys.exit(main())
