"""stereorig.calibrate_camera / calibrate against ground truth (rendered boards) and the real OpenCV sample set.

Solver parity with cv::calibrateCamera and the covariance formula are checked in C++ (cpp/tests/calib), where
OpenCV is available; here the whole Python pipeline is judged against known cameras.
"""

from __future__ import annotations

import glob
import os
from typing import List, Tuple

import numpy as np
import pytest
from render_board import board_radiance, random_views, render_board, sensor_image, true_corners

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def plumb_bob_camera() -> stereorig.CameraModel:
    K = np.array([[520.0, 0, 318.0], [0, 521.5, 243.0], [0, 0, 1]])
    return stereorig.CameraModel(K, [-0.25, 0.08, 0.0008, -0.0004, -0.01], size=(640, 480))


def rendered_set(
    camera: stereorig.CameraModel,
    n: int,
    seed: int,
    cols: int,
    rows: int,
    square: float,
    noise: float,
    blur: float,
    supersample: int = 4,
    **view_options: object,
) -> List[np.ndarray]:
    views = random_views(camera, n, seed, cols=cols, rows=rows, square=square, **view_options)  # type: ignore[arg-type]
    return [
        render_board(
            camera,
            R,
            t,
            cols,
            rows,
            square,
            blur_sigma=blur,
            noise_sigma=noise,
            seed=1000 * seed + i,
            supersample=supersample,
        )
        for i, (R, t) in enumerate(views)
    ]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull (monotone chain)."""
    pts = sorted(map(tuple, points))

    def cross(o: Tuple[float, ...], a: Tuple[float, ...], b: Tuple[float, ...]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: List[Tuple[float, ...]] = []
    upper: List[Tuple[float, ...]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def inside(hull: np.ndarray, px: np.ndarray) -> np.ndarray:
    ok = np.ones(len(px), bool)
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        ok &= (b[0] - a[0]) * (px[:, 1] - a[1]) - (b[1] - a[1]) * (px[:, 0] - a[0]) >= 0
    return ok


@pytest.mark.parametrize("seed", [0, 1])
def test_ground_truth_rendered_boards(seed: int) -> None:
    truth = plumb_bob_camera()
    images = rendered_set(truth, 25, seed, 11, 8, 0.02, noise=1.0, blur=1.0, tilt_deg=(15.0, 50.0))
    result = stereorig.calibrate(images, stereorig.Chessboard(11, 8, 0.02))
    assert len(result.view_names) == 25 and not result.skipped and not result.rejected
    est, ref = np.array(result.camera.params), np.array(truth.params)
    assert abs(est[0] / ref[0] - 1) < 1e-3 and abs(est[1] / ref[1] - 1) < 1e-3
    assert abs(est[2] - ref[2]) < 0.5 and abs(est[3] - ref[3]) < 0.5
    # The estimated camera reproduces the true projection wherever the views put corners (their convex hull;
    # outside it any model only extrapolates): 0.05 px RMS over that area, twice that at worst. (The remaining
    # error is statistical, about the reported projection uncertainty, mostly a principal-point shift.)
    gx, gy = np.meshgrid(np.arange(0, 640, 4.0), np.arange(0, 480, 4.0))
    px = np.stack([gx.ravel(), gy.ravel()], 1)
    px = px[inside(convex_hull(np.concatenate(result.image_points)), px)]
    error = np.linalg.norm(result.camera.project(truth.unproject(px)) - px, axis=1)
    assert np.sqrt(np.mean(error**2)) < 0.05 and error.max() < 0.1, (np.sqrt(np.mean(error**2)), error.max())


def test_reported_sigma_is_honest_over_20_seeds() -> None:
    # Twelve views rendered once; each seed is a new draw of the sensor noise on them (the frequentist question:
    # over repeated noise, is the error within the reported sigma as often as a Gaussian says?).
    truth = plumb_bob_camera()
    views = random_views(truth, 12, 100, cols=9, rows=6, square=0.025)
    clean = [board_radiance(truth, R, t, 9, 6, 0.025, blur_sigma=0.8, supersample=4) for R, t in views]
    within = 0
    z = []
    for seed in range(20):
        images = [sensor_image(radiance, 4.0, 1000 * (100 + seed) + i) for i, radiance in enumerate(clean)]
        result = stereorig.calibrate(images, stereorig.Chessboard(9, 6, 0.025))
        z.append((result.camera.params[0] - truth.params[0]) / result.std["fx"])
        within += abs(z[-1]) <= 2
    assert within >= 17, np.round(z, 2)
    # Not over-cautious either: the errors are not all far inside one sigma.
    assert np.sqrt(np.mean(np.square(z))) > 0.4, np.round(z, 2)


def test_board_plane_refinement_removes_lens_curvature_bias() -> None:
    truth = plumb_bob_camera()
    images = rendered_set(truth, 12, 7, 9, 6, 0.025, noise=0.0, blur=0.8)
    errors = {}
    for passes in (0, 1):
        r = stereorig.calibrate(images, stereorig.Chessboard(9, 6, 0.025), board_plane_passes=passes)
        errors[passes] = abs(r.camera.params[0] - truth.params[0])
    assert errors[1] < 0.5 * errors[0], errors


def opencv_set(side: str) -> List[str]:
    paths = sorted(glob.glob(os.path.join(DATA, f"{side}[0-9][0-9].jpg")))
    if not paths:
        pytest.fail(f"Debian's opencv-doc images are missing from {DATA}: run `make deps`")
    return paths


@pytest.mark.parametrize("side,limit", [("left", 0.17), ("right", 0.175)])
def test_whole_pipeline_on_opencv_sample_set(side: str, limit: float) -> None:
    result = stereorig.calibrate(opencv_set(side), stereorig.Chessboard(9, 6, 0.025))
    assert len(result.view_names) == 13 and not result.rejected
    assert result.rms <= limit
    assert result.per_view_rms.max() <= 0.25
    assert result.report()["per_view_rms"][result.view_names[0]] == pytest.approx(result.per_view_rms[0])
    u = result.projection_uncertainty([[319.5, 239.5], [0, 239.5], [10, 10]])
    assert 0 < u[0] < u[1] < u[2]


def test_calibrate_camera_takes_opencv_layouts() -> None:
    truth = plumb_bob_camera()
    obj, img = [], []
    rng = np.random.default_rng(0)
    for R, t in random_views(truth, 10, 3):
        corners = true_corners(truth, R, t, 9, 6, 0.025) + rng.normal(0, 0.1, (54, 2))
        img.append(corners.astype(np.float32).reshape(-1, 1, 2))  # what cv2.findChessboardCorners returns
        obj.append(stereorig.Chessboard(9, 6, 0.025).object_points.astype(np.float32))
    r = stereorig.calibrate_camera(obj, img, (640, 480))
    assert r.rms < 0.2 and abs(r.camera.params[0] - 520.0) < 1.5
    assert r.rvecs.shape == (10, 3) and r.tvecs.shape == (10, 3) and r.covariance.shape == (9, 9)
    assert r.residuals[0].shape == (54, 2) and r.inliers[0].all()
    assert set(r.std) == set(r.param_names) == {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"}
    held = stereorig.calibrate_camera(
        obj, img, (640, 480), zero_tangent_dist=True, num_radial=2, fix_principal_point=True
    )
    assert list(held.camera.params[2:4]) == [319.5, 239.5] and list(held.camera.params[6:]) == [0.0, 0.0, 0.0]
    assert held.std["k3"] == 0 and not held.free["k3"]
    huber = stereorig.calibrate_camera(obj, img, (640, 480), robust="huber:0.5")
    assert abs(huber.camera.params[0] - r.camera.params[0]) < 1.0


def test_outliers_are_rejected_and_reported() -> None:
    truth = plumb_bob_camera()
    obj, img = [], []
    rng = np.random.default_rng(1)
    for R, t in random_views(truth, 10, 4):
        img.append(true_corners(truth, R, t, 9, 6, 0.025) + rng.normal(0, 0.1, (54, 2)))
        obj.append(stereorig.Chessboard(9, 6, 0.025).object_points)
    img[3][17] += [3.0, 4.0]
    r = stereorig.calibrate_camera(obj, img, (640, 480), reject_outliers=5)
    assert [(v, i) for v, i, _ in r.rejected] == [(3, 17)]
    assert r.rejected[0][2] > 4.0 and not r.inliers[3][17]


def test_bad_input_says_what_to_do() -> None:
    truth = plumb_bob_camera()
    board = stereorig.Chessboard(9, 6, 0.025)
    obj = [board.object_points] * 2
    img = [true_corners(truth, R, t, 9, 6, 0.025) for R, t in random_views(truth, 2, 5)]
    with pytest.raises(stereorig.CalibrationError, match="at least 3"):
        stereorig.calibrate_camera(obj, img, (640, 480))
    assert issubclass(stereorig.CalibrationError, ValueError)
    # Every board parallel to the image plane.
    flat = []
    for k in range(5):
        t = np.array([-0.1 + 0.01 * k, -0.06, 0.4 + 0.05 * k])
        flat.append(truth.project(board.object_points + t))
    with pytest.raises(stereorig.CalibrationError, match="tilt"):
        stereorig.calibrate_camera([board.object_points] * 5, flat, (640, 480))
    with pytest.raises(ValueError, match=r"image_points\[0\]"):
        stereorig.calibrate_camera(obj, [np.zeros((54, 3))] * 2, (640, 480))
    with pytest.raises(TypeError, match="image_size"):
        stereorig.calibrate_camera(obj, img, 640)
    with pytest.raises(ValueError, match="robust"):
        stereorig.calibrate_camera(obj * 2, img * 2, (640, 480), robust="tukey")
    with pytest.raises(ValueError, match="fixed: unknown parameter 'k7'"):
        stereorig.calibrate_camera([board.object_points] * 5, flat, (640, 480), fixed=["k7"])


def test_calibrate_images_wrong_target_and_sizes(tmp_path: "os.PathLike[str]") -> None:
    left = opencv_set("left")
    with pytest.raises(stereorig.CalibrationError, match="found in 0 of"):
        stereorig.calibrate(left[:4], stereorig.Chessboard(7, 5, 0.025))
    with pytest.raises(stereorig.CalibrationError, match="one size"):
        stereorig.calibrate(left[:3] + [os.path.join(DATA, "left.jpg")], stereorig.Chessboard(9, 6, 0.025))
    blank = np.full((480, 640), 128, np.uint8)
    r = stereorig.calibrate(left[:5] + [blank], stereorig.Chessboard(9, 6, 0.025))
    assert [name for name, _ in r.skipped] == ["image 5"]
