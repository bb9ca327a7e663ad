"""Which frames of a recording (a bag) are worth calibrating with: those showing the board in a new place.

A bag holds the board still for many frames, and a calibration fed 30 copies of one view weighs that pose 30
times and takes 30 times longer without learning anything. As ROS's camera_calibration does while it collects
samples, a frame is kept only when its board differs from *every* view kept so far (not only the last one, so
coming back to an earlier pose adds nothing). The difference is measured in pixels, where the corners are
seen: the mean displacement of the corners both detections share. For a rig a frame counts as new when any
camera saw its board move more than ``min_motion`` px (a camera that did not see the board says nothing).
Frames without a board (in any camera) are never kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
import numpy.typing as npt

from stereorig.targets import detect_many

MIN_CORNERS = 4  # as stereorig.calibrate: fewer detected corners do not make a view


@dataclass
class Selection:
    """``kept`` frame indices (in order), and how many frames had no board or showed a view already kept."""

    kept: List[int] = field(default_factory=list)
    no_board: int = 0
    repeated: int = 0

    def summary(self, total: int, min_motion: float) -> str:
        return (
            f"{total} frames: {len(self.kept)} views kept, {self.repeated} within {min_motion:g} px of a kept "
            f"view, {self.no_board} without the board"
        )


Corners = Optional[Dict[int, npt.NDArray[np.float64]]]


def _corners(detection: Any) -> Corners:
    """corner id -> (2,) pixel of a detection; None when it does not make a view."""
    if not detection.found or len(detection.ids) < MIN_CORNERS:
        return None
    return {int(i): p for i, p in zip(detection.ids, np.asarray(detection.points, dtype=np.float64))}


def motion(a: Corners, b: Corners) -> float:
    """Mean displacement (px) of the corners two detections of one camera share; infinite when only ``a`` has
    the board or they share fewer than MIN_CORNERS corners, 0 when ``a`` has none (it shows nothing new)."""
    if a is None:
        return 0.0
    if b is None:
        return math.inf
    common = sorted(a.keys() & b.keys())
    if len(common) < MIN_CORNERS:
        return math.inf
    pa, pb = np.array([a[i] for i in common]), np.array([b[i] for i in common])
    return float(np.mean(np.linalg.norm(pa - pb, axis=1)))


def select_views(
    cameras: Sequence[Sequence[npt.NDArray[Any]]], target: Any, min_motion: float, threads: int = 0
) -> Selection:
    """Frames to keep out of ``cameras[c][i]`` (camera c's image of frame i; one list per camera, equally long).
    ``min_motion`` 0 turns the rule off: every frame with a board is kept."""
    if not min_motion >= 0:
        raise ValueError(f"min_motion: expected a non-negative number of pixels, got {min_motion!r}")
    counts = {len(images) for images in cameras}
    if len(counts) != 1:
        raise ValueError(f"cameras: expected one image per frame from every camera, got {sorted(counts)}")
    detections = [[_corners(d) for d in _detect(images, target, threads)] for images in cameras]
    selection = Selection()
    for i in range(counts.pop()):
        view = [per_camera[i] for per_camera in detections]
        if all(c is None for c in view):
            selection.no_board += 1
            continue
        if min_motion == 0 or all(
            max(motion(a, detections[c][k]) for c, a in enumerate(view)) > min_motion for k in selection.kept
        ):
            selection.kept.append(i)
        else:
            selection.repeated += 1
    return selection


def _detect(images: Sequence[npt.NDArray[Any]], target: Any, threads: int) -> List[Any]:
    return detect_many(list(images), target, threads=threads) if images else []
