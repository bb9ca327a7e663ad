"""Calibration targets and corner detection.

Corner ids are shared by every target kind: ``id = r * cols + c`` over the inner-corner grid, board point
``(c * square, r * square, 0)`` in metres, so detections, object points and stereo pairs agree.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._arguments import integer, real
from stereorig._core import Detection, Target

FloatArray = npt.NDArray[np.float64]


def Chessboard(cols: int, rows: int, square: float = 1.0) -> Target:
    """A chessboard with ``cols`` x ``rows`` INNER corners (OpenCV's and ROS's ``--size 9x6``), squares of
    ``square`` metres."""
    return Target.chessboard(integer(cols, "cols", 3, 1000), integer(rows, "rows", 3, 1000), real(square, "square"))


def Charuco(squares_x: int, squares_y: int, square: float, marker: float, dictionary: str = "DICT_4X4_50") -> Target:
    """A ChArUco board of ``squares_x`` x ``squares_y`` SQUARES (OpenCV's CharucoBoard convention; its inner
    corner grid is one smaller each way), square and marker sides in metres, an OpenCV aruco dictionary name."""
    return Target.charuco(
        integer(squares_x, "squares_x", 3, 1001),
        integer(squares_y, "squares_y", 3, 1001),
        real(square, "square"),
        real(marker, "marker"),
        dictionary,
    )


TargetLike = Union[Target, Tuple[int, int]]


def as_target(target: Any, argument: str = "target") -> Target:
    """A :class:`Target`, or a ``(cols, rows)`` chessboard with unit squares."""
    if isinstance(target, Target):
        return target
    if isinstance(target, (tuple, list)) and len(target) == 2:
        cols, rows = target
        if not all(isinstance(x, (int, np.integer)) and not isinstance(x, bool) for x in (cols, rows)):
            raise TypeError(f"{argument}: expected (cols, rows) ints, got {target!r}")
        return Chessboard(int(cols), int(rows))
    raise TypeError(f"{argument}: expected a stereorig.Chessboard/Charuco or (cols, rows), got {type(target).__name__}")


def detect(
    image: Any, target: TargetLike, *, refine: bool = True, window_fraction: float = 0.7, max_search_side: int = 1280
) -> Detection:
    """Finds ``target`` in an 8/16-bit grey or RGB image (no copy when rows are contiguous; the GIL is released).
    Returns a :class:`Detection` (``.found``, ``.points`` (N, 2), ``.ids``, ``.method``, ``.message``).
    A chessboard in an image larger than ``max_search_side`` pixels is searched for at a reduced size, then
    refined at full resolution (a 12-megapixel image answers in about a second)."""
    return _core.detect(
        image, as_target(target), refine=refine, window_fraction=window_fraction, max_search_side=max_search_side
    )


def detect_many(images: Sequence[Any], target: TargetLike, *, threads: int = 0, refine: bool = True) -> List[Detection]:
    """:func:`detect` over many images in parallel (``threads`` = 0: every core). Images without a board give
    ``found = False`` with a message; nothing raises for them. A (N, H, W[, C]) array counts as N images."""
    if isinstance(images, (str, bytes)) or (isinstance(images, np.ndarray) and images.ndim < 3):
        raise TypeError(
            "images: expected a list of images (numpy arrays), got "
            + (f"one {images.ndim}-D array" if isinstance(images, np.ndarray) else type(images).__name__)
        )
    return list(_core.detect_many(list(images), as_target(target), refine=refine, threads=threads))


def detect_chessboard(image: Any, pattern_size: Tuple[int, int]) -> Optional[FloatArray]:
    """Like ``cv2.findChessboardCorners`` + refinement: the ``(cols * rows, 2)`` corners of a chessboard with
    ``pattern_size = (cols, rows)`` inner corners in id order, or None when it is not (fully) found."""
    d = detect(image, as_target(pattern_size, "pattern_size"))
    if not d.found or len(d.ids) != pattern_size[0] * pattern_size[1]:
        return None
    out = np.empty((len(d.ids), 2))
    out[d.ids] = d.points
    return out


__all__ = ["Chessboard", "Charuco", "Target", "Detection", "detect", "detect_many", "detect_chessboard", "as_target"]
