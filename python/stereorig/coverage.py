"""How well a set of board views covers what calibration needs: ROS camera_calibration's X / Y / size / skew.

Each view is summarised by four numbers in [0, 1]:

- ``x``, ``y``: where the board's centroid is, across the image. The image is first shrunk on every side by half
  the board's apparent size, so a large board that fills the image can still reach 0 and 1;
- ``size``: ``sqrt(area of the outer-corner quadrilateral / image area)``;
- ``skew``: how far the quadrilateral's corner angles are from right angles: ``min(1, 2 |90 deg - angle|)`` in
  radians, averaged over its four corners (ROS takes one corner; the average treats a board tilted towards any
  side alike and is the same for the usual trapezoids and parallelograms).

Over the set, each parameter's progress is the range the views span divided by a range that calibrates well
(0.7 of the image for x and y, 0.4 for size, 0.5 for skew, clipped to 1). For size and skew the range starts at
0: close and strongly tilted views are what is missing, small and frontal ones do not count as variety.
"""

from __future__ import annotations

import math
from typing import Any, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

from stereorig._core import InvalidArgumentError

__all__ = ["Coverage", "coverage", "view_parameters", "GOOD_RANGES"]

#: Range of x, y, size and skew over the views at which each parameter's progress reaches 1.
GOOD_RANGES: Tuple[float, float, float, float] = (0.7, 0.7, 0.4, 0.5)


class Coverage(TypedDict):
    """Progress of each parameter in [0, 1], and the per-view parameters (V, 4): columns x, y, size, skew."""

    x: float
    y: float
    size: float
    skew: float
    per_view: npt.NDArray[np.float64]


def _outer_quadrilateral(points: npt.NDArray[np.float64], cols: int, rows: int) -> npt.NDArray[np.float64]:
    """Outer inner corners (4, 2) in order around the board: first, end of first row, last, start of last row."""
    return points[[0, cols - 1, cols * rows - 1, cols * (rows - 1)]]


def _quad_area(q: npt.NDArray[np.float64]) -> float:
    # Half the cross product of the diagonals: the area of any simple quadrilateral, either orientation.
    d1 = q[2] - q[0]
    d2 = q[3] - q[1]
    return 0.5 * abs(float(d1[0] * d2[1] - d1[1] * d2[0]))


def _skew(q: npt.NDArray[np.float64]) -> float:
    total = 0.0
    for k in range(4):
        a = q[k - 1] - q[k]
        b = q[(k + 1) % 4] - q[k]
        cos = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
        total += abs(math.pi / 2 - math.acos(min(1.0, max(-1.0, cos))))
    return min(1.0, 2.0 * total / 4.0)


def view_parameters(
    points: npt.NDArray[np.float64], image_size: Tuple[int, int], board_size: Tuple[int, int]
) -> npt.NDArray[np.float64]:
    """(x, y, size, skew) of one view's corners (cols * rows, 2), row-major as detected. Inputs are not checked."""
    width, height = image_size
    cols, rows = board_size
    q = _outer_quadrilateral(points, cols, rows)
    area = _quad_area(q)
    side = math.sqrt(area)  # the board's apparent size
    centroid = points.mean(axis=0)
    x = (centroid[0] - side / 2) / (width - side) if width > side else 0.5
    y = (centroid[1] - side / 2) / (height - side) if height > side else 0.5
    size = math.sqrt(area / (width * height))
    return np.array([min(1.0, max(0.0, x)), min(1.0, max(0.0, y)), min(1.0, size), _skew(q)], dtype=np.float64)


def _pair_of_positive_ints(value: object, name: str, what: str, minimum: int) -> Tuple[int, int]:
    try:
        items = list(value)  # type: ignore[call-overload]
    except TypeError:
        items = []

    def integral(v: object) -> bool:
        if isinstance(v, bool):
            return False
        if isinstance(v, (int, np.integer)):
            return True
        return isinstance(v, (float, np.floating)) and math.isfinite(v) and float(v).is_integer()

    if len(items) != 2 or not all(integral(v) for v in items):
        raise InvalidArgumentError(f"{name}: expected {what} as two integers, got {value!r}")
    a, b = int(items[0]), int(items[1])
    if a < minimum or b < minimum:
        raise InvalidArgumentError(f"{name}: expected {what} of at least {minimum} each, got {value!r}")
    return a, b


def coverage(
    image_points: Union[Sequence[npt.ArrayLike], npt.NDArray[Any]],
    image_size: Tuple[int, int],
    board_size: Tuple[int, int],
) -> Coverage:
    """Coverage of a calibration set, like ROS camera_calibration's X / Y / size / skew bars.

    image_points: one (cols * rows, 2) array of pixel corners per view, row-major (id r * cols + c) as
    ``detect_chessboard`` returns them ((N, 1, 2) and a (V, N, 2) array also do). image_size: (width, height).
    board_size: (cols, rows) inner corners.
    Raises ``InvalidArgumentError`` (a ``ValueError``) naming the argument on bad input.
    """
    width, height = _pair_of_positive_ints(image_size, "image_size", "(width, height) in pixels", 1)
    cols, rows = _pair_of_positive_ints(board_size, "board_size", "(cols, rows) inner corners", 2)
    if isinstance(image_points, (str, bytes)) or not hasattr(image_points, "__len__"):
        raise InvalidArgumentError(
            f"image_points: expected a list of (N, 2) corner arrays, one per view, got {type(image_points).__name__}"
        )
    if len(image_points) == 0:
        raise InvalidArgumentError("image_points: expected at least one view, got an empty list")
    n = cols * rows
    per_view = np.empty((len(image_points), 4), dtype=np.float64)
    for i, view in enumerate(image_points):
        try:
            pts = np.asarray(view, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidArgumentError(f"image_points[{i}]: expected an ({n}, 2) array of pixels") from None
        if pts.ndim == 3 and pts.shape[1] == 1:  # OpenCV's (N, 1, 2)
            pts = pts[:, 0, :]
        if pts.shape != (n, 2):
            raise InvalidArgumentError(
                f"image_points[{i}]: expected ({n}, 2) corners for a {cols}x{rows} board, got shape {pts.shape}"
            )
        if not np.all(np.isfinite(pts)):
            raise InvalidArgumentError(f"image_points[{i}]: corners must be finite (found NaN or inf)")
        q = _outer_quadrilateral(pts, cols, rows)
        if _quad_area(q) <= 0 or np.min(np.linalg.norm(q - np.roll(q, 1, axis=0), axis=1)) <= 0:
            raise InvalidArgumentError(f"image_points[{i}]: the board's outer corners are degenerate (zero area)")
        per_view[i] = view_parameters(pts, (width, height), (cols, rows))
    lo = per_view.min(axis=0)
    hi = per_view.max(axis=0)
    lo[2:] = 0.0  # size and skew: ranges start at 0 (small, frontal views are no variety)
    progress = np.minimum((hi - lo) / np.asarray(GOOD_RANGES), 1.0)
    return Coverage(
        x=float(progress[0]), y=float(progress[1]), size=float(progress[2]), skew=float(progress[3]), per_view=per_view
    )
