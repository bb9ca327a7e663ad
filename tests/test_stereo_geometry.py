"""Two-view geometry and rectification from Python, against ground truth on synthetic rigs and the opencv-doc set.

Parity with cv::findFundamentalMat, cv::recoverPose, cv::triangulatePoints and cv::stereoRectify is tested in C++
(cpp/tests/stereo/test_epipolar.cpp, test_triangulate.cpp, test_rectify.cpp).
"""

from __future__ import annotations

import glob

import numpy as np
import pytest

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def synthetic_rig(n: int = 200, seed: int = 0):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    K = np.array([[600.0, 0, 320], [0, 600, 240], [0, 0, 1]])
    R = stereorig.rodrigues_to_matrix([0.02, -0.1, 0.01])
    T = np.array([-0.2, 0.01, 0.02])
    X = rng.uniform([-1, -1, 3], [1, 1, 6], (n, 3))
    cam = stereorig.CameraModel(K, size=(640, 480), model="pinhole")
    left = cam.project(X)
    right = cam.project(X @ R.T + T)
    return K, R, T, X, left, right


def test_fundamental_pose_and_triangulation() -> None:
    K, R, T, X, left, right = synthetic_rig()
    rng = np.random.default_rng(1)
    noisy_l = left + rng.normal(0, 0.5, left.shape)
    noisy_r = right + rng.normal(0, 0.5, right.shape)
    outliers = rng.choice(len(left), 60, replace=False)
    noisy_r[outliers] = rng.uniform([0, 0], [640, 480], (60, 2))
    F, inliers = stereorig.find_fundamental(noisy_l, noisy_r, threshold=1.5)
    good = np.setdiff1d(np.arange(len(left)), outliers)
    assert inliers[good].mean() >= 0.95 and inliers[outliers].mean() < 0.1
    # Epipolar lines of the exact points pass through their matches.
    Ftrue = (
        np.linalg.inv(K).T @ (np.array([[0, -T[2], T[1]], [T[2], 0, -T[0]], [-T[1], T[0], 0]]) @ R) @ np.linalg.inv(K)
    )
    lines = stereorig.epilines(left, 1, Ftrue)
    np.testing.assert_allclose(np.sum(lines[:, :2] ** 2, axis=1), 1.0)
    assert np.abs(np.sum(lines * np.c_[right, np.ones(len(right))], axis=1)).max() < 1e-6
    E = stereorig.essential_from_fundamental(Ftrue, K, K)
    Rp, tp, front = stereorig.recover_pose(E, left, right, K, K)
    np.testing.assert_allclose(Rp, R, atol=1e-8)
    np.testing.assert_allclose(tp.ravel(), T / np.linalg.norm(T), atol=1e-8)
    assert front.all()
    P1 = K @ np.c_[np.eye(3), np.zeros(3)]
    P2 = K @ np.c_[R, T]
    for method in ("optimal", "dlt"):
        np.testing.assert_allclose(stereorig.triangulate(P1, P2, left, right, method), X, atol=1e-8)
    assert stereorig.depth_resolution(4.0, 600.0, 0.2) == pytest.approx(16.0 / 120.0)
    with pytest.raises(ValueError):
        stereorig.find_fundamental(left[:5], right[:5], method="8point")
    with pytest.raises(ValueError, match="method"):
        stereorig.triangulate(P1, P2, left, right, "magic")


def test_rectification_of_the_calibrated_opencv_rig() -> None:
    left = sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))
    right = [p.replace("left", "right") for p in left]
    rig = stereorig.calibrate_stereo(left, right, stereorig.Chessboard(9, 6, 0.025))
    rect = stereorig.stereo_rectify(rig.left, rig.right, rig.R, rig.T)
    assert rect.P1.shape == (3, 4) and rect.Q.shape == (4, 4) and rect.size == (640, 480)
    # ROS convention: the right P holds Tx = -fx' B.
    P2 = rect.right_camera.P
    assert P2[0, 3] == pytest.approx(-P2[0, 0] * rig.baseline, rel=1e-6)
    # Rows align: the calibration corners of every pair land on the same rectified row.
    lc, rc = rig.left_calibration, rig.right_calibration
    assert lc is not None and rc is not None
    dy = []
    for pl, pr in zip(lc.image_points, rc.image_points):
        dy.append(
            rig.left.undistort_points(pl, rect.R1, rect.P1)[:, 1]
            - rig.right.undistort_points(pr, rect.R2, rect.P2)[:, 1]
        )
    assert np.sqrt(np.mean(np.concatenate(dy) ** 2)) < 0.2
    a, b = rect.rectify(stereorig.imread(left[0], "gray"), stereorig.imread(right[0], "gray"))
    assert a.shape == (480, 640) and a.dtype == np.uint8 and b.shape == a.shape
    # Uncalibrated (Hartley) from the corners alone.
    pl = np.concatenate(lc.image_points)
    pr = np.concatenate(rc.image_points)
    F, _ = stereorig.find_fundamental(pl, pr, threshold=1.0)
    H1, H2, inl = stereorig.stereo_rectify_uncalibrated(pl, pr, F, (640, 480))
    hl = np.c_[pl, np.ones(len(pl))] @ H1.T
    hr = np.c_[pr, np.ones(len(pr))] @ H2.T
    v = hl[:, 1] / hl[:, 2] - hr[:, 1] / hr[:, 2]
    assert np.sqrt(np.mean(v[inl] ** 2)) < 0.5
