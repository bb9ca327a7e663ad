"""Test helper: photo-like chessboard images rendered from a known camera and board pose.

The ground truth for calibration tests. Every pixel is the mean of ``supersample x supersample`` samples of the
board's colour over the pixel's area (a box filter, i.e. exact anti-aliasing in the limit): each sample pixel is
unprojected with ``camera.unproject`` (so the distortion of any ``stereorig.CameraModel`` is honoured exactly as
the library models it), the ray is intersected with the board plane, and the checker colour is looked up there.
Optional Gaussian blur (lens / demosaicing softness) and additive Gaussian noise follow.

Conventions (the same as the calibration API):
- pixel centres at integer coordinates, pixel ``(x, y)`` covers ``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]``;
- board frame: inner corner ``(c, r)`` at ``X = c * square, Y = r * square, Z = 0``, id ``r * cols + c``;
- pose ``cam_from_board``: ``p_cam = R @ p_board + t``;
- the pattern has ``(cols + 1) x (rows + 1)`` squares, the square at the origin corner (board cell
  ``[-square, 0]^2``) is black, and a white margin of ``margin`` squares surrounds it (the "paper"); outside the
  paper, and where a ray misses the board plane or cannot be unprojected, the background grey is seen.

Speed: only the box around the paper's projected outline is evaluated, and there a pixel whose four corners lie in
the same board cell is one colour (cells are convex, so the whole pixel is inside it); only the remaining pixels
(those a board edge crosses, a few percent) are supersampled. ``adaptive=False`` supersamples every pixel instead
(slow, kept to test the shortcut).
"""

from __future__ import annotations

import math
from typing import List, Tuple, Union

import numpy as np
import numpy.typing as npt

import stereorig

FloatArray = npt.NDArray[np.float64]
Seed = Union[int, np.random.Generator]

_BACKGROUND_LABEL = -1


class _Board:
    """Board geometry and colours, evaluated at image positions through the camera."""

    def __init__(
        self,
        camera: stereorig.CameraModel,
        R: npt.ArrayLike,
        t: npt.ArrayLike,
        cols: int,
        rows: int,
        square: float,
        margin: float,
        black: float,
        white: float,
        background: float,
    ) -> None:
        if cols < 2 or rows < 2:
            raise ValueError(f"cols, rows: expected at least 2 inner corners each, got {cols} x {rows}")
        if not square > 0:
            raise ValueError(f"square: expected a positive size in metres, got {square}")
        if not margin >= 1.0:
            raise ValueError(f"margin: expected at least one square of white margin, got {margin}")
        self.camera = camera
        self.R = np.asarray(R, dtype=np.float64).reshape(3, 3)
        self.t = np.asarray(t, dtype=np.float64).reshape(3)
        self.cols, self.rows, self.square, self.margin = cols, rows, float(square), float(margin)
        self.colours = np.array([background, black, white], dtype=np.float64)
        normal = self.R[:, 2]
        self.plane_offset = float(normal @ self.t)  # board plane: normal . p = offset (camera frame)
        if abs(self.plane_offset) < 1e-12:
            raise ValueError("R, t: the camera centre lies in the board plane (the board is seen edge-on)")
        # Cell index stride: cells are indexed from -1 - ceil(margin) to cols + ceil(margin).
        self.stride = cols + 2 * int(math.ceil(margin)) + 3

    def board_coords(self, pixels: FloatArray) -> Tuple[FloatArray, FloatArray]:
        """Board coordinates in squares (u along cols, v along rows) seen at pixels (M, 2); NaN off the board plane."""
        rays = self.camera.unproject(pixels)
        den = rays @ self.R[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = self.plane_offset / den
        s = np.where(np.isfinite(s) & (s > 0), s, np.nan)  # the plane behind the camera or a failed unprojection
        p = rays * s[:, None] - self.t
        u = (p @ self.R[:, 0]) / self.square
        v = (p @ self.R[:, 1]) / self.square
        return u, v

    def labels(self, pixels: FloatArray) -> npt.NDArray[np.int64]:
        """Cell id of the board seen at pixels (M, 2): one id per square / margin cell, -1 outside the paper."""
        u, v = self.board_coords(pixels)
        lo = -1.0 - self.margin
        with np.errstate(invalid="ignore"):
            inside = (u >= lo) & (u < self.cols + self.margin) & (v >= lo) & (v < self.rows + self.margin)
        iu = np.floor(np.where(inside, u, 0.0)).astype(np.int64)
        iv = np.floor(np.where(inside, v, 0.0)).astype(np.int64)
        offset = int(math.ceil(self.margin)) + 1
        return np.where(inside, (iv + offset) * self.stride + (iu + offset), _BACKGROUND_LABEL)

    def colour_of_labels(self, labels: npt.NDArray[np.int64]) -> FloatArray:
        offset = int(math.ceil(self.margin)) + 1
        iu = labels % self.stride - offset
        iv = labels // self.stride - offset
        in_pattern = (iu >= -1) & (iu <= self.cols - 1) & (iv >= -1) & (iv <= self.rows - 1)
        black = in_pattern & ((iu + iv) % 2 == 0)
        index = np.where(labels == _BACKGROUND_LABEL, 0, np.where(black, 1, 2))
        return self.colours[index]


def _subpixel_offsets(supersample: int) -> FloatArray:
    k = (np.arange(supersample, dtype=np.float64) + 0.5) / supersample - 0.5
    ox, oy = np.meshgrid(k, k)
    return np.stack([ox.ravel(), oy.ravel()], axis=1)  # (S*S, 2)


def _supersampled(board: _Board, centres: FloatArray, supersample: int, chunk: int = 1 << 16) -> FloatArray:
    """Mean colour of S x S samples over each pixel of centres (M, 2)."""
    offsets = _subpixel_offsets(supersample)
    out = np.empty(len(centres), dtype=np.float64)
    for start in range(0, len(centres), chunk):
        c = centres[start : start + chunk]
        samples = (c[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
        colours = board.colour_of_labels(board.labels(samples)).reshape(len(c), -1)
        out[start : start + chunk] = colours.mean(axis=1)
    return out


def _gaussian_blur(image: FloatArray, sigma: float) -> FloatArray:
    radius = max(1, int(math.ceil(3.5 * sigma)))
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    kernel = np.exp(-0.5 * (x / sigma) ** 2)
    kernel /= kernel.sum()
    out = image
    for axis in (0, 1):
        pad = [(0, 0), (0, 0)]
        pad[axis] = (radius, radius)
        padded = np.pad(out, pad, mode="edge")
        n = out.shape[axis]
        acc = np.zeros_like(out)
        for k, w in enumerate(kernel):
            acc += w * (padded[k : k + n, :] if axis == 0 else padded[:, k : k + n])
        out = acc
    return out


def _paper_box(board: _Board, width: int, height: int) -> Tuple[int, int, int, int]:
    """Pixel box (x0, x1, y0, y1), inclusive, outside which only background is seen; the whole image if unsure.

    The projected paper outline bounds the paper's image when the whole outline is in front of the camera and
    inside the region where the distortion is invertible (then the paper, convex in normalized coordinates, lies
    inside that region too, where projection is one-to-one).
    """
    whole = (0, width - 1, 0, height - 1)
    outline = paper_outline(board.cols, board.rows, board.square, board.margin, per_edge=128)
    cam_points = outline @ board.R.T + board.t
    if not np.all(cam_points[:, 2] > 0):
        return whole
    px = board.camera.project(cam_points)
    if not np.all(np.isfinite(px)):
        return whole
    rays = board.camera.unproject(px)
    if not np.allclose(rays[:, :2], cam_points[:, :2] / cam_points[:, 2:], atol=1e-7):
        return whole
    lo = np.floor(px.min(axis=0)).astype(int) - 2  # 2 px more: the outline is curved between its samples
    hi = np.ceil(px.max(axis=0)).astype(int) + 2
    return (max(0, int(lo[0])), min(width - 1, int(hi[0])), max(0, int(lo[1])), min(height - 1, int(hi[1])))


def render_board(
    camera: stereorig.CameraModel,
    R: npt.ArrayLike,
    t: npt.ArrayLike,
    cols: int,
    rows: int,
    square: float,
    *,
    margin: float = 1.0,
    supersample: int = 4,
    blur_sigma: float = 0.0,
    noise_sigma: float = 0.0,
    seed: Seed = 0,
    black: float = 25.0,
    white: float = 230.0,
    background: float = 128.0,
    adaptive: bool = True,
) -> npt.NDArray[np.uint8]:
    """Grey uint8 image (height, width) of the board with pose cam_from_board (R, t) seen by camera.

    cols x rows inner corners, square in metres, margin in squares (>= 1). supersample: samples per pixel side.
    blur_sigma in pixels, noise_sigma in grey levels (drawn from numpy's Generator seeded by seed).
    """
    radiance = board_radiance(
        camera, R, t, cols, rows, square, margin=margin, supersample=supersample, blur_sigma=blur_sigma,
        black=black, white=white, background=background, adaptive=adaptive,
    )  # fmt: skip
    return sensor_image(radiance, noise_sigma, seed)


def sensor_image(radiance: FloatArray, noise_sigma: float, seed: Seed = 0) -> npt.NDArray[np.uint8]:
    """What the sensor records of a noise-free image: Gaussian noise of noise_sigma grey levels, rounded to uint8."""
    if noise_sigma < 0:
        raise ValueError(f"noise_sigma: expected >= 0, got {noise_sigma}")
    image = radiance
    if noise_sigma > 0:
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        image = image + rng.normal(0.0, noise_sigma, size=image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def board_radiance(
    camera: stereorig.CameraModel,
    R: npt.ArrayLike,
    t: npt.ArrayLike,
    cols: int,
    rows: int,
    square: float,
    *,
    margin: float = 1.0,
    supersample: int = 4,
    blur_sigma: float = 0.0,
    black: float = 25.0,
    white: float = 230.0,
    background: float = 128.0,
    adaptive: bool = True,
) -> FloatArray:
    """render_board's image before noise and rounding (float64 grey levels): render once, add noise many times."""
    if supersample < 1:
        raise ValueError(f"supersample: expected >= 1 samples per pixel side, got {supersample}")
    if blur_sigma < 0:
        raise ValueError(f"blur_sigma: expected >= 0, got {blur_sigma}")
    board = _Board(camera, R, t, cols, rows, square, margin, black, white, background)
    width, height = camera.size
    if not adaptive:
        gx, gy = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        image = _supersampled(board, centres, supersample).reshape(height, width)
    else:
        image = np.full((height, width), float(background))
        x0, x1, y0, y1 = _paper_box(board, width, height)
        if x1 >= x0 and y1 >= y0:
            # Labels at the pixel corners of the box: a pixel whose four corners lie in one cell is that cell's
            # colour (cells are convex); the others are crossed by an edge and supersampled.
            cx, cy = np.meshgrid(np.arange(x0, x1 + 2) - 0.5, np.arange(y0, y1 + 2) - 0.5)
            corners = board.labels(np.stack([cx.ravel(), cy.ravel()], axis=1)).reshape(cx.shape)
            top_left = corners[:-1, :-1]
            uniform = (top_left == corners[:-1, 1:]) & (top_left == corners[1:, :-1]) & (top_left == corners[1:, 1:])
            box = board.colour_of_labels(top_left)
            my, mx = np.nonzero(~uniform)
            mixed = np.stack([mx + x0, my + y0], axis=1).astype(np.float64)
            box[my, mx] = _supersampled(board, mixed, supersample)
            image[y0 : y1 + 1, x0 : x1 + 1] = box

    if blur_sigma > 0:
        image = _gaussian_blur(image, blur_sigma)
    return image


def object_points(cols: int, rows: int, square: float) -> FloatArray:
    """(cols * rows, 3) board-frame corners, id r * cols + c, X = c * square, Y = r * square, Z = 0."""
    r, c = np.divmod(np.arange(cols * rows), cols)
    return np.stack([c * square, r * square, np.zeros(cols * rows)], axis=1).astype(np.float64)


def true_corners(
    camera: stereorig.CameraModel, R: npt.ArrayLike, t: npt.ArrayLike, cols: int, rows: int, square: float
) -> FloatArray:
    """(cols * rows, 2) exact pixel positions of the inner corners (row-major, id r * cols + c)."""
    Rm = np.asarray(R, dtype=np.float64).reshape(3, 3)
    tv = np.asarray(t, dtype=np.float64).reshape(3)
    return camera.project(object_points(cols, rows, square) @ Rm.T + tv)


def paper_outline(cols: int, rows: int, square: float, margin: float = 1.0, per_edge: int = 16) -> FloatArray:
    """(4 * per_edge, 3) board-frame points along the paper's edge (pattern plus white margin), counter-clockwise."""
    lo = (-1.0 - margin) * square
    x0, y0, x1, y1 = lo, lo, (cols + margin) * square, (rows + margin) * square
    s = np.linspace(0.0, 1.0, per_edge, endpoint=False)
    edges = [
        np.stack([x0 + s * (x1 - x0), np.full_like(s, y0)], 1),
        np.stack([np.full_like(s, x1), y0 + s * (y1 - y0)], 1),
        np.stack([x1 - s * (x1 - x0), np.full_like(s, y1)], 1),
        np.stack([np.full_like(s, x0), y1 - s * (y1 - y0)], 1),
    ]
    xy = np.concatenate(edges)
    return np.concatenate([xy, np.zeros((len(xy), 1))], axis=1)


def _polygon_area(xy: FloatArray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * abs(float(x[:-1] @ y[1:] - y[:-1] @ x[1:] + x[-1] * y[0] - y[-1] * x[0]))


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    a = axis / np.linalg.norm(axis)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.asarray(np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k), dtype=np.float64)


def random_views(
    camera: stereorig.CameraModel,
    n: int,
    seed: Seed = 0,
    *,
    cols: int = 9,
    rows: int = 6,
    square: float = 0.025,
    margin: float = 1.0,
    tilt_deg: Tuple[float, float] = (10.0, 45.0),
    coverage: Tuple[float, float] = (0.2, 0.7),
    roll_deg: float = 15.0,
    edge_px: float = 10.0,
) -> List[Tuple[FloatArray, FloatArray]]:
    """n board poses (R, t) cam_from_board like a careful user's calibration set.

    Each board is tilted by tilt_deg (angle between its normal and the optical axis) about an in-plane axis whose
    direction is spread evenly over the views, turned in its plane by up to roll_deg (small, so the corner order
    stays unambiguous), and placed at a distance where the paper (pattern plus margin) covers a fraction in
    coverage of the image area, the whole paper edge_px inside the image. Directions, sizes and positions are each
    spread evenly over the views (a Latin hypercube), so the set spans the image, the sizes and the tilts.
    """
    if n < 1:
        raise ValueError(f"n: expected at least one view, got {n}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    width, height = camera.size
    outline = paper_outline(cols, rows, square, margin)
    centre_board = np.array([(cols - 1) / 2 * square, (rows - 1) / 2 * square, 0.0])
    paper_area = ((cols + 1 + 2 * margin) * square) * ((rows + 1 + 2 * margin) * square)
    paper_aspect = (cols + 1 + 2 * margin) / (rows + 1 + 2 * margin)
    fx, fy = camera.K[0, 0], camera.K[1, 1]

    def spread(count: int) -> FloatArray:  # one random point in each of count equal bands of [0, 1], shuffled
        return np.asarray(rng.permutation((np.arange(count) + rng.uniform(size=count)) / count), dtype=np.float64)

    # Tilt directions, sizes and positions each spread evenly over the views (a Latin hypercube), so the set spans
    # them all: view k aims at its own size band and its own column and row band of where such a board fits.
    directions, sizes, x_bands, y_bands = 2 * math.pi * spread(n), spread(n), spread(n), spread(n)
    views: List[Tuple[FloatArray, FloatArray]] = []
    for k, phi in enumerate(directions):
        for attempt in range(5000):
            tilt = math.radians(rng.uniform(*tilt_deg))
            roll = math.radians(rng.uniform(-roll_deg, roll_deg))
            R = _axis_angle(np.array([math.cos(phi), math.sin(phi), 0.0]), tilt) @ _axis_angle(
                np.array([0.0, 0.0, 1.0]), roll
            )
            # In its bands first; when no board fits there, pulled towards the image centre and then smaller.
            pull = max(0.0, 1.0 - attempt / 200.0)
            shrink = max(0.0, 1.0 - max(0, attempt - 200) / 800.0)
            fraction = coverage[0] + (coverage[1] - coverage[0]) * sizes[k] * shrink
            target = fraction * width * height
            half_w = 0.5 * math.sqrt(target * paper_aspect)  # the paper's apparent half-extents, seen frontally
            half_h = half_w / paper_aspect
            lo_x, hi_x = half_w + edge_px, width - 1 - half_w - edge_px
            lo_y, hi_y = half_h + edge_px, height - 1 - half_h - edge_px
            bx = 0.5 + (x_bands[k] - 0.5) * pull + rng.uniform(-0.02, 0.02)
            by = 0.5 + (y_bands[k] - 0.5) * pull + rng.uniform(-0.02, 0.02)
            x = lo_x + bx * (hi_x - lo_x) if hi_x > lo_x else (width - 1) / 2
            y = lo_y + by * (hi_y - lo_y) if hi_y > lo_y else (height - 1) / 2
            pixel = np.array([[x, y]])
            ray = camera.unproject(pixel)[0]
            if not np.all(np.isfinite(ray)):
                continue
            ray = ray / np.linalg.norm(ray)
            depth = math.sqrt(fx * fy * paper_area * math.cos(tilt) / target)
            ok = False
            for _ in range(4):  # the pinhole guess, corrected for perspective and distortion
                t = depth * ray - R @ centre_board
                outline_px = camera.project(outline @ R.T + t)
                if not np.all(np.isfinite(outline_px)):
                    break
                depth *= math.sqrt(_polygon_area(outline_px) / target)
                ok = True
            if not ok:
                continue
            t = depth * ray - R @ centre_board
            cam_points = outline @ R.T + t
            outline_px = camera.project(cam_points)
            inside = (
                np.all(np.isfinite(outline_px))
                and np.all(cam_points[:, 2] > 0)
                and np.all(outline_px >= edge_px)
                and np.all(outline_px[:, 0] <= width - 1 - edge_px)
                and np.all(outline_px[:, 1] <= height - 1 - edge_px)
            )
            if not inside:
                continue
            # A pixel past a fold of the distortion (where it stops growing with the angle) comes back inside the
            # image from a wrong ray: unprojecting it does not return the ray, so the view is not usable.
            rays = camera.unproject(outline_px)
            if not np.allclose(rays[:, :2], cam_points[:, :2] / cam_points[:, 2:], atol=1e-6):
                continue
            if abs(_polygon_area(outline_px) / target - 1.0) < 0.05:
                views.append((R, t))
                break
        else:
            raise RuntimeError(f"random_views: no pose fits the image for view {k}; lower coverage or tilt_deg")
    return views
