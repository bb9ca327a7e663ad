"""The chessboard renderer (tests/render_board.py) shows what its camera and pose say, to a fraction of a pixel.

Checked with means that do not share its code: analytic edge positions of a fronto-parallel pinhole view (the
box filter makes a pixel's grey level its covered area), an independent saddle-point corner estimator, colours at
projected square centres, and a pinhole rendering beside a distorted one.
"""

from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np
import numpy.typing as npt
import pytest
from conftest import make_cameras
from render_board import object_points, paper_outline, random_views, render_board, true_corners

import stereorig

FloatArray = npt.NDArray[np.float64]
COLS, ROWS, SQUARE = 9, 6, 0.025
BLACK, WHITE, GREY = 25.0, 230.0, 128.0


def saddle_corner(image: npt.NDArray[np.uint8], guess: FloatArray, radius: int = 3, iterations: int = 8) -> FloatArray:
    """Sub-pixel X-corner: the saddle point of a Gaussian-weighted quadratic fitted around the nearest pixel.

    Biased towards the window's centre pixel by ~10 % of the fractional offset, unbiased on average.
    """
    img = image.astype(np.float64)
    d = np.arange(-radius, radius + 1, dtype=np.float64)
    dx, dy = (a.ravel() for a in np.meshgrid(d, d))
    sw = np.exp(-0.25 * (dx**2 + dy**2) / (radius / 1.5) ** 2)  # sqrt of the weights
    A = np.stack([dx * dx, dx * dy, dy * dy, dx, dy, np.ones_like(dx)], axis=1) * sw[:, None]
    p = np.asarray(guess, dtype=np.float64).copy()
    for _ in range(iterations):
        c = np.rint(p).astype(int)
        patch = img[c[1] - radius : c[1] + radius + 1, c[0] - radius : c[0] + radius + 1].ravel()
        a, b, cc, gx, gy, _ = np.linalg.lstsq(A, patch * sw, rcond=None)[0]
        hessian = np.array([[2 * a, b], [b, 2 * cc]])
        assert np.linalg.det(hessian) < 0, f"no saddle near {guess}"
        step = np.clip(np.linalg.solve(hessian, -np.array([gx, gy])), -1.0, 1.0)
        p_new = np.asarray(c + step, dtype=np.float64)
        if np.max(np.abs(p_new - p)) < 1e-4:
            return p_new
        p = p_new
    return p


def square_centres(cols: int, rows: int, square: float) -> Tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Board-frame centres of all (cols+1) x (rows+1) squares and whether each is black (the origin square is)."""
    grid_u, grid_v = np.meshgrid(np.arange(-1, cols), np.arange(-1, rows))
    iu, iv = grid_u.ravel(), grid_v.ravel()
    pts = np.stack([(iu + 0.5) * square, (iv + 0.5) * square, np.zeros(iu.size)], axis=1)
    return pts, (iu + iv) % 2 == 0


def fronto_camera(width: int = 160, height: int = 120) -> stereorig.CameraModel:
    K = np.array([[400.0, 0, (width - 1) / 2 + 0.13], [0, 400.0, (height - 1) / 2 - 0.21], [0, 0, 1]])
    return stereorig.CameraModel(K, size=(width, height), model="pinhole")


@pytest.mark.parametrize("shift", [0.0, 0.37, 0.5, 0.81])
def test_fronto_parallel_edges_are_where_the_pinhole_projection_puts_them(shift: float) -> None:
    # R = I at depth Z: the vertical edge at board X images at x = fx X / Z + cx + shift. The box filter makes a
    # pixel's grey level its black/white area split, so a row's white area locates the edge to ~1/(2S) px.
    cam = fronto_camera()
    fx, cx, cy = cam.K[0, 0], cam.K[0, 2], cam.K[1, 2]
    Z = 1.0
    t = np.array([shift * Z / fx - (COLS - 1) / 2 * SQUARE, -(ROWS - 1) / 2 * SQUARE, Z])
    image = render_board(cam, np.eye(3), t, COLS, ROWS, SQUARE, supersample=32, black=BLACK, white=WHITE)
    for c in range(1, COLS - 1):  # the edges between square columns c-1 and c (board X = c * square)
        edge_x = fx * (c * SQUARE + t[0]) / Z + cx
        for r in (0, 2, 4):  # a pixel row through the middle of square row r
            y = int(round(cam.K[1, 1] * ((r + 0.5) * SQUARE + t[1]) / Z + cy))
            lo, hi = int(math.floor(edge_x)) - 2, int(math.floor(edge_x)) + 3
            fraction = (image[y, lo : hi + 1].astype(np.float64) - BLACK) / (WHITE - BLACK)
            black_on_left = (c - 1 + r) % 2 == 0
            white_area = fraction.sum() if black_on_left else (1.0 - fraction).sum()
            # Pixels lo..hi cover [lo - 0.5, hi + 0.5]; the white part (on the right) starts at the edge.
            estimated_edge = hi + 0.5 - white_area
            assert estimated_edge == pytest.approx(edge_x, abs=0.03), (c, r)


def test_square_centres_have_their_colour_and_the_margin_is_white(camera: stereorig.CameraModel) -> None:
    for R, t in random_views(camera, 3, seed=11):
        image = render_board(camera, R, t, COLS, ROWS, SQUARE, blur_sigma=0.8, noise_sigma=3.0, seed=5)
        centres, is_black = square_centres(COLS, ROWS, SQUARE)
        px = np.rint(camera.project(centres @ R.T + t)).astype(int)
        values = image[px[:, 1], px[:, 0]].astype(np.float64)
        assert values[is_black].max() < 60 and values[~is_black].min() > 190
        assert is_black.sum() == 35 and (~is_black).sum() == 35  # 10 x 7 squares
        # the white margin, half a square outside the pattern, and the grey background beyond the paper
        lo, hi_u, hi_v = -1.5 * SQUARE, (COLS + 0.5) * SQUARE, (ROWS + 0.5) * SQUARE
        margin = np.array([[lo, lo, 0], [hi_u, lo, 0], [hi_u, hi_v, 0], [lo, hi_v, 0], [4 * SQUARE, lo, 0]])
        mp = np.rint(camera.project(margin @ R.T + t)).astype(int)
        assert image[mp[:, 1], mp[:, 0]].min() > 190
        outside = paper_outline(COLS, ROWS, SQUARE, margin=1.6, per_edge=4)
        op = np.rint(camera.project(outside @ R.T + t)).astype(int)
        keep = (op[:, 0] >= 0) & (op[:, 0] < camera.width) & (op[:, 1] >= 0) & (op[:, 1] < camera.height)
        assert keep.sum() >= 8
        assert np.all(np.abs(image[op[keep, 1], op[keep, 0]].astype(np.float64) - GREY) < 20)


def test_rendered_corners_are_at_true_corners(camera: stereorig.CameraModel) -> None:
    rng = np.random.default_rng(7)
    errors: List[FloatArray] = []
    for R, t in random_views(camera, 4, seed=3):
        image = render_board(camera, R, t, COLS, ROWS, SQUARE, supersample=8, blur_sigma=1.0)
        truth = true_corners(camera, R, t, COLS, ROWS, SQUARE)
        assert truth.shape == (COLS * ROWS, 2)
        estimated = np.array([saddle_corner(image, p + rng.uniform(-0.7, 0.7, 2)) for p in truth])
        errors.append(estimated - truth)
    e = np.concatenate(errors)
    # No systematic offset (a half-pixel convention slip would show as 0.5 px), every corner within 0.2 px
    # (the estimator's own bias is up to ~0.05 px).
    assert np.all(np.abs(e.mean(axis=0)) < 0.02), e.mean(axis=0)
    assert np.max(np.linalg.norm(e, axis=1)) < 0.2


def test_true_corners_follow_the_object_point_convention() -> None:
    cam = make_cameras()["pinhole"]
    R, t = np.eye(3), np.array([0.0, 0.0, 1.0])
    px = true_corners(cam, R, t, COLS, ROWS, SQUARE)
    K = cam.K
    c, r = 4, 3  # id r * cols + c, x along cols
    assert px[r * COLS + c] == pytest.approx([K[0, 2] + K[0, 0] * c * SQUARE, K[1, 2] + K[1, 1] * r * SQUARE])
    assert np.allclose(object_points(COLS, ROWS, SQUARE)[r * COLS + c], [c * SQUARE, r * SQUARE, 0])


def line_deviation(points: FloatArray) -> float:
    """Largest distance of points (N, 2) from their total-least-squares line."""
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred)[2][1]
    return float(np.max(np.abs(centred @ normal)))


def test_distortion_bends_straight_board_lines() -> None:
    cams = make_cameras()
    pinhole, barrel = cams["pinhole"], cams["plumb_bob"]  # same K, k1 = -0.281
    # A large board, fronto-parallel and centred: its top corner row passes far from the principal point.
    R = np.eye(3)
    t = np.array([-(COLS - 1) / 2 * SQUARE, -(ROWS - 1) / 2 * SQUARE, 0.27])
    straight = render_board(pinhole, R, t, COLS, ROWS, SQUARE, blur_sigma=1.0)
    bent = render_board(barrel, R, t, COLS, ROWS, SQUARE, blur_sigma=1.0)
    assert np.mean(straight != bent) > 0.05
    for cam, image, expect_straight in ((pinhole, straight, True), (barrel, bent, False)):
        truth = true_corners(cam, R, t, COLS, ROWS, SQUARE)
        found = np.array([saddle_corner(image, p) for p in truth])
        assert np.max(np.linalg.norm(found - truth, axis=1)) < 0.2
        for r in (0, ROWS - 1):  # the outer rows of corners
            deviation = line_deviation(found[r * COLS : (r + 1) * COLS])
            if expect_straight:
                assert deviation < 0.15
            else:  # bowed by over 2 px, as much as the model says
                assert deviation > 2.0
                assert deviation == pytest.approx(line_deviation(truth[r * COLS : (r + 1) * COLS]), abs=0.15)
    # and the barrel image is smaller: its outer corners are pulled towards the centre
    k = np.array([0, COLS - 1, COLS * ROWS - 1, COLS * (ROWS - 1)])
    centre = pinhole.K[:2, 2]
    r_pin = np.linalg.norm(true_corners(pinhole, R, t, COLS, ROWS, SQUARE)[k] - centre, axis=1)
    r_bar = np.linalg.norm(true_corners(barrel, R, t, COLS, ROWS, SQUARE)[k] - centre, axis=1)
    assert np.all(r_bar < r_pin - 10)


def test_same_seed_same_image_other_seed_other_noise() -> None:
    cam = make_cameras()["rational_polynomial"]
    ((R, t),) = random_views(cam, 1, seed=2)
    a = render_board(cam, R, t, COLS, ROWS, SQUARE, blur_sigma=0.7, noise_sigma=2.0, seed=42)
    b = render_board(cam, R, t, COLS, ROWS, SQUARE, blur_sigma=0.7, noise_sigma=2.0, seed=42)
    c = render_board(cam, R, t, COLS, ROWS, SQUARE, blur_sigma=0.7, noise_sigma=2.0, seed=43)
    g = render_board(cam, R, t, COLS, ROWS, SQUARE, blur_sigma=0.7, noise_sigma=2.0, seed=np.random.default_rng(42))
    assert a.dtype == np.uint8 and a.shape == (cam.height, cam.width)
    assert np.array_equal(a, b) and np.array_equal(a, g)
    assert np.mean(a != c) > 0.3
    noise = a.astype(np.float64) - c.astype(np.float64)
    assert np.std(noise) == pytest.approx(2.0 * math.sqrt(2), rel=0.1)  # two independent sigma-2 fields
    v1 = random_views(cam, 5, seed=9)
    v2 = random_views(cam, 5, seed=9)
    assert all(np.array_equal(p[0], q[0]) and np.array_equal(p[1], q[1]) for p, q in zip(v1, v2))


def test_edge_shortcut_equals_supersampling_every_pixel(camera: stereorig.CameraModel) -> None:
    ((R, t),) = random_views(camera, 1, seed=4)
    # and the same board moved so that the image edge cuts it (a partial view: the paper's box is clipped)
    cut = (R, t + np.array([0.12, 0.05, 0.0]))
    for R_, t_ in ((R, t), cut):
        fast = render_board(camera, R_, t_, COLS, ROWS, SQUARE, supersample=3)
        full = render_board(camera, R_, t_, COLS, ROWS, SQUARE, supersample=3, adaptive=False)
        assert np.mean(fast != round(GREY)) > 0.1  # the board is in the picture
        diff = np.abs(fast.astype(int) - full.astype(int))
        assert np.count_nonzero(diff) <= 4  # at most slivers at the paper's four corners


def test_random_views_are_diverse_and_inside_the_image(camera: stereorig.CameraModel) -> None:
    views = random_views(camera, 20, seed=1)
    assert len(views) == 20
    tilts, directions, covered = [], [], []
    outline = paper_outline(COLS, ROWS, SQUARE)
    for R, t in views:
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.linalg.det(R) == pytest.approx(1.0)
        normal = R[:, 2]
        tilts.append(math.degrees(math.acos(normal[2])))
        directions.append(math.atan2(normal[1], normal[0]))
        px = camera.project(outline @ R.T + t)
        assert np.all(px >= 10) and np.all(px[:, 0] <= camera.width - 11) and np.all(px[:, 1] <= camera.height - 11)
        x, y = px[:, 0], px[:, 1]
        area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))  # shoelace
        covered.append(area / (camera.width * camera.height))
    assert min(tilts) >= 10 - 1e-9 and max(tilts) <= 45 + 1e-9
    assert min(covered) >= 0.19 and max(covered) <= 0.74
    assert max(covered) - min(covered) > 0.2
    quadrants = {int(((d + math.pi) // (math.pi / 2)) % 4) for d in directions}
    assert quadrants == {0, 1, 2, 3}  # tilted towards every side
    middle = np.array([(COLS - 1) / 2 * SQUARE, (ROWS - 1) / 2 * SQUARE, 0.0])
    centres = np.array([camera.project((R @ middle + t)[None])[0] for R, t in views])
    assert np.ptp(centres[:, 0]) > 0.3 * camera.width and np.ptp(centres[:, 1]) > 0.3 * camera.height


def test_bad_arguments_are_named() -> None:
    cam = make_cameras()["pinhole"]
    R, t = np.eye(3), np.array([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="margin"):
        render_board(cam, R, t, COLS, ROWS, SQUARE, margin=0.5)
    with pytest.raises(ValueError, match="supersample"):
        render_board(cam, R, t, COLS, ROWS, SQUARE, supersample=0)
    with pytest.raises(ValueError, match="square"):
        render_board(cam, R, t, COLS, ROWS, 0.0)
