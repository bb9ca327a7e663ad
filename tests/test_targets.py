"""Targets and detection from Python: shapes, ids, parallel detection, input forms and errors.

The accuracy of the corners (against cv::calibrateCamera, rendered boards, ChArUco drawn by OpenCV) is tested in
C++ (cpp/tests/calib/test_detect.cpp); here the Python surface is checked against rendered ground truth.
"""

from __future__ import annotations

import numpy as np
import pytest
from render_board import random_views, render_board, true_corners

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def test_chessboard_target_geometry() -> None:
    board = stereorig.Chessboard(9, 6, 0.025)
    assert board.grid_size == (9, 6)
    pts = board.object_points
    assert pts.shape == (54, 3)
    np.testing.assert_allclose(pts[10], [0.025, 0.025, 0.0])  # id = r * cols + c
    np.testing.assert_allclose(board.object_points_of([53]), [[8 * 0.025, 5 * 0.025, 0]])
    charuco = stereorig.Charuco(5, 7, 0.04, 0.03, "DICT_4X4_50")
    assert charuco.grid_size == (4, 6) and charuco.object_points.shape == (24, 3)
    with pytest.raises(ValueError):
        stereorig.Chessboard(1, 6, 0.025)
    with pytest.raises(ValueError, match="marker"):
        stereorig.Charuco(5, 7, 0.04, 0.05)
    with pytest.raises(ValueError, match="dictionary"):
        stereorig.Charuco(5, 7, 0.04, 0.03, "DICT_NOPE")


def test_detect_chessboard_matches_rendered_truth() -> None:
    K = np.array([[520.0, 0, 318.0], [0, 521.5, 243.0], [0, 0, 1]])
    cam = stereorig.CameraModel(K, [-0.2, 0.05, 0, 0, 0], size=(640, 480))
    R, t = random_views(cam, 1, 11)[0]
    image = render_board(cam, R, t, 9, 6, 0.025, blur_sigma=0.8, noise_sigma=2.0, seed=3)
    corners = stereorig.detect_chessboard(image, (9, 6))
    assert corners is not None and corners.shape == (54, 2)
    error = np.linalg.norm(corners - true_corners(cam, R, t, 9, 6, 0.025), axis=1)
    assert error.max() < 0.1, error.max()
    # Colour and 16-bit input give the same corners as grey.
    rgb = np.repeat(image[:, :, None], 3, axis=2)
    np.testing.assert_allclose(stereorig.detect_chessboard(rgb, (9, 6)), corners, atol=1e-6)
    wide = image.astype(np.uint16) * 257
    np.testing.assert_allclose(stereorig.detect_chessboard(wide, (9, 6)), corners, atol=1e-3)


def test_no_board_is_not_an_error() -> None:
    blank = np.full((480, 640), 128, np.uint8)
    assert stereorig.detect_chessboard(blank, (9, 6)) is None
    d = stereorig.detect(blank, stereorig.Chessboard(9, 6, 0.025))
    assert not d.found and d.message and len(d.points) == 0


def test_detect_many_equals_one_by_one() -> None:
    images = [stereorig.imread(f"{DATA}/left{i:02d}.jpg", "gray") for i in (1, 2, 3, 4)]
    images.append(np.zeros((480, 640), np.uint8))
    board = stereorig.Chessboard(9, 6, 0.025)
    many = stereorig.detect_many(images, board, threads=2)
    assert [d.found for d in many] == [True, True, True, True, False]
    for image, d in zip(images[:4], many):
        single = stereorig.detect(image, board)
        np.testing.assert_array_equal(d.points, single.points)
        np.testing.assert_array_equal(d.ids, np.arange(54))


def test_detection_bad_arguments() -> None:
    board = stereorig.Chessboard(9, 6, 0.025)
    with pytest.raises(TypeError, match="target"):
        stereorig.detect(np.zeros((10, 10), np.uint8), "9x6")  # type: ignore[arg-type]
    with pytest.raises((TypeError, ValueError), match="image"):
        stereorig.detect(np.zeros((10, 10), np.float64), board)
    with pytest.raises(ValueError, match="window_fraction"):
        stereorig.detect(np.zeros((10, 10), np.uint8), board, window_fraction=0)
    with pytest.raises(TypeError, match="images"):
        stereorig.detect_many(np.zeros((10, 10), np.uint8), board)
    assert [d.found for d in stereorig.detect_many(np.zeros((2, 40, 40), np.uint8), board)] == [False, False]
