#!/usr/bin/env python3
"""Depth-camera calibration table (issue 8), for benchmarks/structured_light.py: ``depth_calibration_table()``.

Simulation (tests/render_board.py): a Kinect-like IR camera (VGA, f 580 px, plumb_bob) and an 800x600 colour camera
with a known color_from_depth (2.5 cm, ~0.7 degrees), a 7x5 chessboard of 6 cm squares rendered for both (the IR
frames dim 10-bit GRAY16 with hot pixels), 14 views at 0.5-1.3 m plus 5 at 1.5-3.5 m, and depth images of the board
planes through the depth camera (IR shifted by the Kinect offset (-4.8, -3.9) px) with a distance-dependent bias and
noise growing as Z^2.

1. Extrinsics vs the truth: stereorig.calibrate_depth_camera (joint, and with the mono intrinsics held) and OpenCV's
   cv::stereoCalibrate on the same corner detections (C++ binary bench_depth_calibration: CALIB_FIX_INTRINSIC from
   our mono intrinsics, and CALIB_USE_INTRINSIC_GUESS).
2. Depth bias (RMS of measured - true over 0.5-4 m) before and after the fitted correction, for an offset-and-scale
   bias and a disparity-space one, degree 1 and 2, with the board poses of the IR calibration.
Run alone: ``python benchmarks/_depth_calibration_table.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE))
sys.path.insert(0, str(_HERE.parent / "tests"))  # render_board.py: the shared chessboard renderer

from _binaries import find_binary  # noqa: E402

COLS, ROWS, SQUARE = 7, 5, 0.06
KINECT_OFFSET = (-4.8, -3.9)
Bias = Callable[[np.ndarray], np.ndarray]
BIASES: Dict[str, Bias] = {
    "1.02 z + 0.01": lambda z: 1.02 * z + 0.01,
    "1/z' = 1.015/z - 0.006": lambda z: 1.0 / (1.015 / z - 0.006),
}


def _scene():
    import stereorig

    ir = stereorig.CameraModel(
        np.array([[580.0, 0, 319.3], [0, 581.0, 242.6], [0, 0, 1]]),
        [-0.12, 0.2, 0.0008, -0.0005, -0.08],
        size=(640, 480),
    )
    color = stereorig.CameraModel(
        np.array([[650.0, 0, 401.2], [0, 649.0, 298.7], [0, 0, 1]]),
        [0.07, -0.12, -0.0004, 0.0006, 0.0],
        size=(800, 600),
    )
    c_from_d = stereorig.Rigid3(stereorig.rodrigues_to_matrix([0.004, -0.011, 0.003]), [-0.0252, 0.0009, 0.0014])
    return ir, color, c_from_d


def _poses(ir, color, c_from_d) -> List[Tuple[np.ndarray, np.ndarray]]:
    from render_board import random_views, true_corners

    def fits(cam, R, t) -> bool:
        px = true_corners(cam, R, t, COLS, ROWS, SQUARE)
        w, h = cam.size
        return bool(
            np.all(np.isfinite(px)) and np.all(px >= 12) and np.all(px[:, 0] <= w - 13) and np.all(px[:, 1] <= h - 13)
        )

    import stereorig

    poses = [
        (R, t)
        for R, t in random_views(ir, 30, 3, cols=COLS, rows=ROWS, square=SQUARE, coverage=(0.15, 0.45))
        if fits(color, c_from_d.R @ R, c_from_d.R @ t + c_from_d.t)
    ][:14]
    centre = np.array([(COLS - 1) * SQUARE / 2, (ROWS - 1) * SQUARE / 2, 0.0])
    for k, z in enumerate((1.5, 2.0, 2.5, 3.0, 3.5)):
        R = stereorig.rodrigues_to_matrix([0.25 * math.cos(k), 0.25 * math.sin(k), 0.05])
        poses.append((R, np.array([0.05 * math.sin(3 * k), 0.04 * math.cos(2 * k), z]) - R @ centre))
    return poses


def _plane_depth(ir, R, t, bias: Bias, rng) -> np.ndarray:
    import stereorig

    cal = stereorig.DepthCameraCalibration()
    cal.ir, cal.depth_offset = ir, KINECT_OFFSET
    gx, gy = np.meshgrid(np.arange(640.0), np.arange(480.0))
    rays = cal.depth_model().unproject(np.stack([gx.ravel(), gy.ravel()], 1))
    n = R[:, 2]
    z = (n @ t) / (rays @ n)
    q = (rays * z[:, None] - t) @ R
    on = (
        (z > 0)
        & (q[:, 0] > -2 * SQUARE)
        & (q[:, 0] < COLS * SQUARE)
        & (q[:, 1] > -2 * SQUARE)
        & (q[:, 1] < ROWS * SQUARE)
    )
    zm = bias(z) + 0.0015 * z * z * rng.normal(size=z.shape)
    return np.where(on, np.rint(zm * 1000), 0).astype(np.uint16).reshape(480, 640)


def _opencv(cal, path: str) -> Dict[str, List[float]]:
    """cv::stereoCalibrate on the corners calibrate_depth_camera solved, started from our mono intrinsics."""
    obj, a, b = cal.pair_points
    lines = []
    for c in (cal.ir_calibration.camera, cal.color_calibration.camera):
        K, d = c.K, list(c.dist) + [0.0] * (5 - len(c.dist))
        lines.append(
            " ".join(
                [str(int(v)) for v in c.size] + [repr(float(v)) for v in [K[0, 0], K[1, 1], K[0, 2], K[1, 2], *d[:5]]]
            )
        )
    lines.append(str(len(obj)))
    for X, u, v in zip(obj, a, b):
        lines.append(str(len(X)))
        lines += [" ".join(repr(float(x)) for x in (*X[k], *u[k], *v[k])) for k in range(len(X))]
    Path(path).write_text("\n".join(lines) + "\n")
    out = subprocess.run(
        [str(find_binary("bench_depth_calibration")), path], check=True, capture_output=True, text=True
    ).stdout
    return {k: [float(x) for x in rest.split()] for k, _, rest in (line.partition(" ") for line in out.splitlines())}


def depth_calibration_table() -> None:
    import stereorig
    from render_board import render_board

    ir, color, c_from_d = _scene()
    rng = np.random.default_rng(7)
    poses = _poses(ir, color, c_from_d)
    ir_images, color_images = [], []
    for R, t in poses:
        img = render_board(ir, R, t, COLS, ROWS, SQUARE, blur_sigma=0.6, noise_sigma=1.0, seed=rng)
        ir16 = np.rint(img * 0.6).astype(np.uint16)
        ir16.reshape(-1)[rng.integers(0, ir16.size, 40)] = 1023
        ir_images.append(ir16)
        color_images.append(
            render_board(
                color,
                c_from_d.R @ R,
                c_from_d.R @ t + c_from_d.t,
                COLS,
                ROWS,
                SQUARE,
                blur_sigma=0.6,
                noise_sigma=1.0,
                seed=rng,
            )
        )
    board = stereorig.Chessboard(COLS, ROWS, SQUARE)

    def errors(R: np.ndarray, t: np.ndarray) -> Tuple[float, float]:
        dt = 1000 * float(np.linalg.norm(np.asarray(t) - c_from_d.t))
        dr = float(np.degrees(np.linalg.norm(stereorig.matrix_to_rodrigues(np.asarray(R) @ c_from_d.R.T))))
        return dt, dr

    rows = []
    for label, fix in (
        ("stereorig calibrate_depth_camera (joint)", False),
        ("stereorig calibrate_depth_camera (mono intrinsics held)", True),
    ):
        t0 = time.perf_counter()
        cal = stereorig.calibrate_depth_camera(ir_images, color_images, board, fix_intrinsics=fix)
        ms = 1000 * (time.perf_counter() - t0)
        # The joint solve alone, on the same corners and start, to compare with OpenCV's solve time.
        obj, a, b = cal.pair_points
        t0 = time.perf_counter()
        stereorig._core.stereo_calibrate_depth_color(
            obj, a, b, cal.ir_calibration.camera, cal.color_calibration.camera, fix_intrinsics=fix
        )
        solve_ms = 1000 * (time.perf_counter() - t0)
        rows.append(
            (
                label,
                *errors(cal.color_from_depth.R, cal.color_from_depth.t),
                cal.stereo.rms,
                f"{solve_ms:.0f} ms solve ({ms:.0f} ms with detection and mono calibrations)",
            )
        )
    with tempfile.TemporaryDirectory() as tmp:
        cv = _opencv(cal, os.path.join(tmp, "pairs.txt"))
    for key, label in (
        ("fixed", "OpenCV stereoCalibrate, CALIB_FIX_INTRINSIC"),
        ("joint", "OpenCV stereoCalibrate, CALIB_USE_INTRINSIC_GUESS"),
    ):
        R = stereorig.rodrigues_to_matrix(cv[f"{key}.rvec"])
        rows.append((label, *errors(R, cv[f"{key}.t"]), cv[f"{key}.rms"][0], f"{cv[key + '.ms'][0]:.0f} ms solve"))
    print(
        f"Depth-camera extrinsics color_from_depth vs the truth ({len(poses)} rendered IR (uint16) + colour pairs, "
        "same detections for every row; criterion 1 mm, 0.1 deg)"
    )
    print(f"{'method':<56} {'|dt| mm':>8} {'dR deg':>8} {'RMS px':>7}  time")
    for label, dt, dr, rms, note in rows:
        print(f"{label:<56} {dt:>8.3f} {dr:>8.4f} {rms:>7.4f}  {note}")

    print()
    centre = np.array([(COLS - 1) * SQUARE / 2, (ROWS - 1) * SQUARE / 2, 0.0])
    dist = [float((R @ centre + t)[2]) for R, t in poses]
    print(
        f"Depth correction z_true = a + b z (+ c z^2) from {len(poses)} board planes at {min(dist):.2f}-"
        f"{max(dist):.2f} m (poses from the IR calibration); bias RMS over 0.5-4 m (mm)"
    )
    print(
        f"{'simulated bias':<24} {'degree':>6} {'before':>8} {'after':>8} {'removed':>8} "
        f"{'fit resid':>9} {'samples':>8}"
    )
    ir_cal = cal.ir_calibration
    k_of = {n: k for k, n in enumerate(ir_cal.view_names)}
    z = np.linspace(0.5, 4.0, 351)
    for name, bias in BIASES.items():
        depths, ir_poses = [], []
        for i, (R, t) in enumerate(poses):
            if f"image {i}" in k_of:
                depths.append(_plane_depth(ir, R, t, bias, rng))
                ir_poses.append(ir_cal.cam_from_board[k_of[f"image {i}"]])
        for degree in (1, 2):
            fit = stereorig.fit_depth_correction_from_planes(
                depths, ir_poses, ir_cal.camera, board, depth_offset=KINECT_OFFSET, degree=degree
            )
            zm = bias(z)
            before = 1000 * float(np.sqrt(np.mean((zm - z) ** 2)))
            after = 1000 * float(np.sqrt(np.mean((np.array([fit.correction(v) for v in zm]) - z) ** 2)))
            print(
                f"{name:<24} {degree:>6} {before:>8.2f} {after:>8.2f} {100 * (1 - after / before):>7.1f}% "
                f"{1000 * fit.rms_after:>9.2f} {fit.samples:>8}"
            )


if __name__ == "__main__":
    depth_calibration_table()
