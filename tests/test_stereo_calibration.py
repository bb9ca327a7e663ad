"""stereorig.calibrate_stereo / stereo_calibrate: the opencv-doc rig with our detection, ground truth, bad input.

Parity with cv::stereoCalibrate (RMS, R, T) is tested in C++ (cpp/tests/calib/test_stereo_calibrate.cpp).
"""

from __future__ import annotations

import glob

import numpy as np
import pytest
from render_board import random_views, true_corners

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def pairs() -> tuple[list[str], list[str]]:
    left = sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))
    return left, [p.replace("left", "right") for p in left]


def test_opencv_rig_with_our_detection() -> None:
    left, right = pairs()
    r = stereorig.calibrate_stereo(left, right, stereorig.Chessboard(9, 6, 0.025))
    assert len(r.pair_names) == 13 and not r.dropped
    assert r.rms <= 0.19  # OpenCV's sample pipeline: 0.444
    assert abs(r.baseline - 0.0832) < 0.001 and 0 < r.baseline_std < 1e-3
    np.testing.assert_allclose(r.R @ r.R.T, np.eye(3), atol=1e-12)
    # E = [T]x R and F = K2^-T E K1^-1.
    T = r.T
    Tx = np.array([[0, -T[2], T[1]], [T[2], 0, -T[0]], [-T[1], T[0], 0]])
    np.testing.assert_allclose(r.E, Tx @ r.R, atol=1e-12)
    F = np.linalg.inv(r.right.K).T @ r.E @ np.linalg.inv(r.left.K)
    np.testing.assert_allclose(r.F, F / F[2, 2], rtol=1e-9, atol=1e-12)
    assert r.per_pair_epipolar_rms.max() < 0.3
    report = r.report()
    assert {"rms", "per_pair_rms", "baseline_m", "baseline_std_m"} <= set(report)


def test_synthetic_rig_recovered_and_flipped_pair_dropped() -> None:
    K = np.array([[520.0, 0, 320.0], [0, 520.0, 240.0], [0, 0, 1]])
    left = stereorig.CameraModel(K, [-0.2, 0.05, 0, 0, 0], size=(640, 480))
    right = stereorig.CameraModel(K, [-0.21, 0.04, 0, 0, 0], size=(640, 480))
    R = stereorig.rodrigues_to_matrix([0.01, -0.02, 0.004])
    T = np.array([-0.12, 0.002, 0.001])
    board = stereorig.Chessboard(9, 6, 0.025)
    obj, lp, rp = [], [], []
    rng = np.random.default_rng(0)
    for Rb, tb in random_views(left, 10, 2):
        pts = board.object_points @ Rb.T + tb
        lp.append(left.project(pts) + rng.normal(0, 0.05, (54, 2)))
        rp.append(right.project(pts @ R.T + T) + rng.normal(0, 0.05, (54, 2)))
        obj.append(board.object_points)
    rp[4] = rp[4][::-1].copy()  # right view numbered from the other end
    r = stereorig.stereo_calibrate(obj, lp, rp, left, right, (640, 480))
    assert [name for name, _ in r.dropped] == ["pair 4"] and "corner order" in r.dropped[0][1]
    assert np.linalg.norm(r.T - T) < 3 * np.linalg.norm(r.translation_std) + 1e-4
    # Within the reported uncertainty (rotation about x trades against the cameras' cy).
    assert np.all(np.abs(stereorig.matrix_to_rodrigues(r.R @ R.T)) < 4 * r.rotation_std + 1e-6), r.rotation_std


def test_bad_input() -> None:
    left, right = pairs()
    board = stereorig.Chessboard(9, 6, 0.025)
    with pytest.raises(stereorig.CalibrationError, match="one per left image"):
        stereorig.calibrate_stereo(left, right[:-1], board)
    blank = np.full((480, 640), 100, np.uint8)
    images = [stereorig.imread(p, "gray") for p in left[:4]]
    # The board only ever in the left images.
    with pytest.raises(stereorig.CalibrationError):
        stereorig.calibrate_stereo(images, [blank] * 4, board)
    small = [np.pad(stereorig.imread(p, "gray"), ((0, 20), (0, 40)), mode="edge") for p in right[:4]]
    with pytest.raises(stereorig.CalibrationError, match="680x500"):
        stereorig.calibrate_stereo(images, small, board)
    cam = stereorig.CameraModel(np.diag([500.0, 500, 1]), size=(640, 480))
    pts = [true_corners(cam, np.eye(3), [0, 0, 0.5], 9, 6, 0.025)] * 3
    with pytest.raises(ValueError, match="right_points|object_points|left_points"):
        stereorig.stereo_calibrate([board.object_points] * 3, pts, pts[:2], cam, cam)
    with pytest.raises(TypeError, match="right_camera"):
        stereorig.stereo_calibrate([board.object_points] * 3, pts, pts, cam, "cam")  # type: ignore[arg-type]
