"""Hostile input through every Python entry point: a typed error naming the argument, never a crash."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import stereorig

K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
CAM = stereorig.CameraModel(K, [0.1, 0.01, 0, 0, 0], size=(640, 480))
DATA = Path("/usr/share/doc/opencv-doc/examples/data")

CASES: list[tuple[str, Callable[[], Any], type, str]] = [
    ("0-d points", lambda: CAM.project(np.float64(3)), ValueError, "points"),
    ("bool points", lambda: CAM.project(np.ones((2, 3), bool)), TypeError, "points"),
    ("object points", lambda: CAM.project(np.array([[1, 2, None]], object)), TypeError, "points"),
    ("complex points", lambda: CAM.project(np.ones((2, 3), complex)), TypeError, "points"),
    ("3-d points", lambda: CAM.project(np.ones((2, 3, 3))), ValueError, "points"),
    ("singular R", lambda: CAM.undistort_points(np.ones((3, 2)), np.zeros((3, 3))), ValueError, "R"),
    ("NaN P", lambda: CAM.undistort_points(np.ones((3, 2)), None, np.full((3, 4), np.nan)), ValueError, "P"),
    ("huge map", lambda: CAM.undistort_rectify_map(None, None, (1 << 20, 1 << 20)), ValueError, "32768"),
    ("zero map size", lambda: CAM.undistort_rectify_map(None, None, (0, 10)), ValueError, "size"),
    ("float map size", lambda: CAM.undistort_rectify_map(None, None, (10.5, 10)), TypeError, "size"),
    ("empty image", lambda: CAM.undistort(np.zeros((0, 0), np.uint8)), ValueError, "image"),
    ("5 channels", lambda: CAM.undistort(np.zeros((480, 640, 5), np.uint8)), ValueError, "image"),
    ("4-d image", lambda: CAM.undistort(np.zeros((480, 640, 3, 1), np.uint8)), ValueError, "image"),
    ("int64 image", lambda: CAM.undistort([[1, 2], [3, 4]]), TypeError, "image"),
    ("sizeless camera new K", lambda: stereorig.CameraModel(K, size=(1, 1)).optimal_new_K(0), ValueError, "size"),
    (
        "folding distortion new K",
        lambda: stereorig.CameraModel(K, [-5, 0, 0, 0, 0], size=(640, 480)).optimal_new_K(1),
        ValueError,
        "distortion",
    ),
    ("NaN alpha", lambda: CAM.optimal_new_K(float("nan")), ValueError, "alpha"),
    ("NaN dist", lambda: stereorig.CameraModel(K, [np.nan, 0, 0, 0, 0], size=(640, 480)), ValueError, "dist"),
    ("huge size", lambda: stereorig.CameraModel(K, size=(1 << 40, 5)), ValueError, "size"),
    ("string size", lambda: stereorig.CameraModel(K, size="ab"), TypeError, "size"),
    (
        "negative camera index",
        lambda: stereorig.load_camera(DATA / "left_intrinsics.yml", -1),
        stereorig.FormatError,
        "-1",
    ),
    ("folder as file", lambda: stereorig.load_camera("/tmp"), stereorig.FormatError, "directory"),
    ("endless file", lambda: stereorig.load_camera("/dev/zero"), stereorig.FormatError, "not a regular file"),
    ("image as calibration", lambda: stereorig.load_camera(DATA / "left01.jpg"), stereorig.FormatError, "left01.jpg"),
    (
        "write into missing folder",
        lambda: stereorig.save_camera(CAM, "/nonexistent/x.yaml"),
        stereorig.DeviceError,
        "x.yaml",
    ),
    ("calibration as image", lambda: stereorig.imread(DATA / "left_intrinsics.yml"), stereorig.FormatError, "image"),
    ("folder as image", lambda: stereorig.imread("/tmp"), stereorig.DeviceError, "directory"),
    (
        "float image to png",
        lambda: stereorig.imwrite("/tmp/stereorig-x.png", np.ones((4, 4), np.float32)),
        ValueError,
        "image",
    ),
    (
        "unknown image extension",
        lambda: stereorig.imwrite("/tmp/x.qqq", np.ones((4, 4), np.uint8)),
        stereorig.Error,
        "x.qqq",
    ),
    (
        "image into missing folder",
        lambda: stereorig.imwrite("/nonexistent/x.png", np.ones((4, 4), np.uint8)),
        stereorig.DeviceError,
        "x.png",
    ),
    ("imread mode", lambda: stereorig.imread(DATA / "left01.jpg", "foo"), ValueError, "mode"),
    ("NaN rvec", lambda: stereorig.rodrigues_to_matrix([np.nan, 0, 0]), ValueError, "rvec"),
    ("overflowing rvec", lambda: stereorig.rodrigues_to_matrix([1e300, 0, 0]), ValueError, "rvec"),
    ("NaN Euler angle", lambda: stereorig.euler_to_matrix(float("nan"), 0, 0), ValueError, "psi"),
    ("short t", lambda: stereorig.Rigid3(np.eye(3), [1, 2]), ValueError, "t"),
    (
        "two pixels for one ray",
        lambda: stereorig.pixel_ray(CAM, stereorig.Rigid3(), np.ones((2, 2))),
        ValueError,
        "pixel",
    ),
    (
        "bad pickle state",
        lambda: stereorig._core._reconstruct(stereorig.CameraModel, (1, 2)),
        ValueError,
        "pickle",
    ),
    (
        "empty calibration",
        lambda: stereorig.save_calibration(stereorig.Calibration(), "/tmp/stereorig-empty.yaml"),
        stereorig.FormatError,
        "nothing to write",
    ),
]


@pytest.mark.parametrize("name, call, exc, match", CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_typed_error(name: str, call: Callable[[], Any], exc: type, match: str) -> None:
    with pytest.raises(exc, match=match):
        call()


def test_non_finite_points_give_nan_not_garbage() -> None:
    assert np.isnan(CAM.project(np.full((3, 3), np.nan))).all()
    assert np.isnan(CAM.project(np.full((3, 3), np.inf))).all()
    assert np.isnan(CAM.unproject(np.full((3, 2), 1e300))).all()
    uv, d_point, d_params = CAM.project_jacobians(np.full((2, 3), np.nan))
    assert np.isnan(uv).all() and np.isnan(d_point).all() and np.isnan(d_params).all()


def test_read_only_and_broadcast_images_are_accepted() -> None:
    img = np.broadcast_to(np.uint8(3), (480, 640))  # zero strides: copied first, then read
    out = CAM.undistort(img)
    assert out.shape == (480, 640) and out[240, 320] == 3
