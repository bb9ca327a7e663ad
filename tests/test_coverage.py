"""stereorig.coverage: ROS-style X / Y / size / skew scores, checked on hand-made geometry and rendered sets."""

from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np
import numpy.typing as npt
import pytest
from conftest import make_cameras
from render_board import random_views, true_corners

import stereorig
from stereorig.coverage import GOOD_RANGES, coverage, view_parameters

FloatArray = npt.NDArray[np.float64]
COLS, ROWS = 9, 6
SIZE = (640, 480)


def grid(origin: Tuple[float, float], step: float, angle_deg: float = 0.0, shear_deg: float = 0.0) -> FloatArray:
    """Corners (COLS * ROWS, 2), row-major, of a board seen as a (rotated, sheared) regular grid."""
    r, c = np.divmod(np.arange(COLS * ROWS), COLS)
    shear = math.tan(math.radians(shear_deg))
    local = np.stack([c * step + shear * r * step, r * step], axis=1)
    a = math.radians(angle_deg)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return np.asarray(local @ rot.T + np.asarray(origin), dtype=np.float64)


def test_frontal_board_parameters_by_hand() -> None:
    step = 30.0
    w, h = (COLS - 1) * step, (ROWS - 1) * step  # 240 x 150 px outer-corner rectangle
    side = math.sqrt(w * h)
    centred = grid(((SIZE[0] - w) / 2, (SIZE[1] - h) / 2), step)
    x, y, size, skew = view_parameters(centred, SIZE, (COLS, ROWS))
    assert (x, y) == pytest.approx((0.5, 0.5))
    assert size == pytest.approx(math.sqrt(w * h / (SIZE[0] * SIZE[1])))
    assert skew == pytest.approx(0.0, abs=1e-12)
    # centroid half the board's apparent size from the left / top edge: 0; from the right / bottom: 1
    left_top = grid((side / 2 - w / 2, side / 2 - h / 2), step)
    assert view_parameters(left_top, SIZE, (COLS, ROWS))[:2] == pytest.approx([0.0, 0.0], abs=1e-12)
    right_bottom = grid((SIZE[0] - side / 2 - w / 2, SIZE[1] - side / 2 - h / 2), step)
    assert view_parameters(right_bottom, SIZE, (COLS, ROWS))[:2] == pytest.approx([1.0, 1.0])
    # a turn in the image plane keeps size and right angles
    turned = grid((300.0, 100.0), step, angle_deg=30.0)
    p = view_parameters(turned, SIZE, (COLS, ROWS))
    assert p[2] == pytest.approx(size) and p[3] == pytest.approx(0.0, abs=1e-12)


def test_skew_is_twice_the_angle_error_in_radians() -> None:
    sheared = grid((150.0, 100.0), 30.0, shear_deg=10.0)  # a parallelogram: angles 80 and 100 degrees
    assert view_parameters(sheared, SIZE, (COLS, ROWS))[3] == pytest.approx(2 * math.radians(10.0))
    strongly = grid((150.0, 100.0), 30.0, shear_deg=40.0)
    assert view_parameters(strongly, SIZE, (COLS, ROWS))[3] == 1.0  # clipped
    # a symmetric trapezoid (a board tilted about its horizontal axis): every corner is off by the same angle
    trapezoid = grid((150.0, 100.0), 30.0)
    r = np.arange(COLS * ROWS) // COLS
    centre_x = 150.0 + 4 * 30.0
    trapezoid[:, 0] = centre_x + (trapezoid[:, 0] - centre_x) * (1.0 + 0.1 * r)
    q = trapezoid[[0, COLS - 1, COLS * ROWS - 1, COLS * (ROWS - 1)]]
    leg = q[2] - q[1]
    expected = 2 * abs(math.atan2(leg[0], leg[1]))  # the legs lean by this angle from vertical
    assert view_parameters(trapezoid, SIZE, (COLS, ROWS))[3] == pytest.approx(expected)


def test_progress_is_range_over_good_range() -> None:
    step = 20.0
    w, h = (COLS - 1) * step, (ROWS - 1) * step
    side = math.sqrt(w * h)
    views = []
    for fx in (0.3, 0.6):  # x parameter 0.3 and 0.6: range 0.3 of the good 0.7
        cx = side / 2 + fx * (SIZE[0] - side)
        views.append(grid((cx - w / 2, SIZE[1] / 2 - h / 2), step))
    result = coverage(views, SIZE, (COLS, ROWS))
    assert result["x"] == pytest.approx(0.3 / GOOD_RANGES[0])
    assert result["y"] == pytest.approx(0.0, abs=1e-12)
    size = math.sqrt(w * h / (SIZE[0] * SIZE[1]))
    assert result["size"] == pytest.approx(size / GOOD_RANGES[2])  # from 0, not from the smallest view
    assert result["skew"] == pytest.approx(0.0, abs=1e-12)
    assert result["per_view"].shape == (2, 4)
    assert result["per_view"][:, 0] == pytest.approx([0.3, 0.6])
    opencv_layout = [v.reshape(-1, 1, 2) for v in views]  # (N, 1, 2) as cv2 returns corners
    assert np.array_equal(coverage(opencv_layout, SIZE, (COLS, ROWS))["per_view"], result["per_view"])
    as_floats = coverage(np.stack(views), (640.0, 480.0), (COLS, ROWS))  # type: ignore[arg-type]  # integral floats
    assert np.array_equal(as_floats["per_view"], result["per_view"])


def test_views_spread_over_the_image_score_higher_than_views_in_the_centre() -> None:
    cam = make_cameras()["plumb_bob"]
    spread = [true_corners(cam, R, t, COLS, ROWS, 0.025) for R, t in random_views(cam, 20, seed=5)]
    centre: List[FloatArray] = []
    for depth in (0.45, 0.5, 0.55):  # frontal, centred, at a few distances
        t = np.array([-4 * 0.025, -2.5 * 0.025, depth])
        centre.append(true_corners(cam, np.eye(3), t, COLS, ROWS, 0.025))
    good = coverage(spread, cam.size, (COLS, ROWS))
    poor = coverage(centre, cam.size, (COLS, ROWS))
    for key in ("x", "y", "size", "skew"):
        assert 0.0 <= poor[key] <= 1.0 and 0.0 <= good[key] <= 1.0
    assert good["x"] > 0.6 and good["y"] > 0.6 and good["size"] == 1.0 and good["skew"] > 0.5
    assert poor["x"] < 0.05 and poor["y"] < 0.05 and poor["skew"] < 0.05
    assert sum(good[k] for k in ("x", "y", "size", "skew")) > sum(poor[k] for k in ("x", "y", "size", "skew")) + 2


@pytest.mark.parametrize(
    "image_points, image_size, board_size, name",
    [
        ([], SIZE, (COLS, ROWS), "image_points"),
        ("corners", SIZE, (COLS, ROWS), "image_points"),
        ([np.zeros((53, 2))], SIZE, (COLS, ROWS), r"image_points\[0\]"),
        ([grid((10, 10), 20.0), np.zeros((54, 3))], SIZE, (COLS, ROWS), r"image_points\[1\]"),
        ([np.full((54, 2), np.nan)], SIZE, (COLS, ROWS), r"image_points\[0\]"),
        ([np.zeros((54, 2))], SIZE, (COLS, ROWS), r"image_points\[0\]"),  # all corners on one point
        ([grid((10, 10), 20.0)], (640,), (COLS, ROWS), "image_size"),
        ([grid((10, 10), 20.0)], (0, 480), (COLS, ROWS), "image_size"),
        ([grid((10, 10), 20.0)], (640.5, 480), (COLS, ROWS), "image_size"),
        ([grid((10, 10), 20.0)], SIZE, (1, 54), "board_size"),
        ([grid((10, 10), 20.0)], SIZE, None, "board_size"),
    ],
)
def test_bad_input_names_the_argument(image_points: object, image_size: object, board_size: object, name: str) -> None:
    with pytest.raises(ValueError, match=name) as info:
        coverage(image_points, image_size, board_size)  # type: ignore[arg-type]
    assert isinstance(info.value, stereorig.InvalidArgumentError)
