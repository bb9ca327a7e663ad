"""Two-view geometry: fundamental and essential matrices, epipolar lines, relative pose, triangulation."""

from __future__ import annotations

from typing import Any, List, Tuple

import numpy as np
import numpy.typing as npt

from stereorig import _core

FloatArray = npt.NDArray[np.float64]
Mask = npt.NDArray[np.bool_]


def find_fundamental(
    left_points: Any,
    right_points: Any,
    method: str = "ransac",
    threshold: float = 1.0,
    confidence: float = 0.999,
    max_iterations: int = 10000,
    seed: int = 0,
) -> Tuple[FloatArray, Mask]:
    """(F, inlier mask) from matched pixels, like ``cv2.findFundamentalMat``: "ransac" (LO-RANSAC, Sampson
    distance ``threshold`` in px, then refined on the inliers) or "8point" (normalized, all matches)."""
    out: Tuple[FloatArray, Mask] = _core.find_fundamental(
        left_points, right_points, method, threshold, confidence, max_iterations, seed
    )
    return out


def epilines(points: Any, which_image: int, F: Any) -> FloatArray:
    """Epipolar lines (a, b, c) with a^2 + b^2 = 1 in the other image, like ``cv2.computeCorrespondEpilines``."""
    out: FloatArray = _core.epilines(points, which_image, F)
    return out


def triangulate(P1: Any, P2: Any, left_points: Any, right_points: Any, method: str = "optimal") -> FloatArray:
    """(N, 3) points from two 3x4 projections and matched pixels: "optimal" (minimal 2-view reprojection
    correction first) or "dlt" (linear)."""
    out: FloatArray = _core.triangulate(P1, P2, left_points, right_points, method)
    return out


def essential_from_fundamental(F: Any, K_left: Any, K_right: Any) -> FloatArray:
    """E = K_right^T F K_left, projected onto the essential matrices."""
    out: FloatArray = _core.essential_from_fundamental(F, K_left, K_right)
    return out


def recover_pose(
    E: Any, left_points: Any, right_points: Any, K_left: Any, K_right: Any, max_depth: float = 50.0
) -> Tuple[FloatArray, FloatArray, Mask]:
    """(R, t with |t| = 1, mask of matches in front of both cameras) of the four decompositions of E, chosen by
    the cheirality test, like ``cv2.recoverPose``."""
    out: Tuple[FloatArray, FloatArray, Mask] = _core.recover_pose(
        E, left_points, right_points, K_left, K_right, max_depth
    )
    return out


def depth_resolution(depth: float, focal_px: float, baseline: float, disparity_step: float = 1.0) -> float:
    """Depth change for one disparity step at ``depth``: Z^2 step / (f B)."""
    return float(_core.depth_resolution(depth, focal_px, baseline, disparity_step))


__all__: List[str] = [
    "find_fundamental",
    "epilines",
    "triangulate",
    "essential_from_fundamental",
    "recover_pose",
    "depth_resolution",
]
