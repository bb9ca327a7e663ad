"""stereo_image_proc's outputs without ROS: Q from the rectified P matrices, DisparityImage and PointCloud2 fields.

Conventions follow Debian's stereo_image_proc (1.17) so the node is a drop-in:
  * A DisparityImage stores d = (matched disparity) - (cx_left - cx_right), so that Z = f * T / d.
  * Invalid pixels hold min_disparity - 1 (minus the same cx offset): stereo_image_proc converts OpenCV's
    invalid value (min_disparity - 1) * 16 with that scale and offset. They are never NaN, and consumers
    test ``d < min_disparity`` as the message definition says.
  * points2 is organized (H x W), fields x y z rgb (float32; rgb is 0x00RRGGBB reinterpreted as a float),
    x y z NaN where there is no disparity, in the left camera's optical frame.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
import numpy.typing as npt

from stereorig import reproject_image_to_3d

POINT_FIELDS = (("x", 0), ("y", 4), ("z", 8), ("rgb", 12))
POINT_STEP = 16


def _projection(P: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    matrix = np.asarray(P, dtype=np.float64).reshape(-1)
    if matrix.size != 12:
        raise ValueError(f"{name}: expected a 3x4 projection matrix (12 numbers), got {matrix.size}")
    return matrix.reshape(3, 4)


def stereo_geometry(P_left: npt.ArrayLike, P_right: npt.ArrayLike) -> tuple[float, float, float]:
    """(f, baseline T in P's units, cx_left - cx_right) of a rectified pair; the right P has P[0, 3] = -fx * T."""
    left, right = _projection(P_left, "P_left"), _projection(P_right, "P_right")
    fx = float(right[0, 0])
    if fx <= 0.0 or left[0, 0] <= 0.0:
        raise ValueError("P_left/P_right: the pair is uncalibrated (fx <= 0)")
    baseline = -float(right[0, 3]) / fx
    if baseline == 0.0:
        raise ValueError("P_right: P[0, 3] is 0, so this is not the right camera of a stereo pair (no baseline)")
    return fx, baseline, float(left[0, 2] - right[0, 2])


def reprojection_matrix(P_left: npt.ArrayLike, P_right: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Q of a DisparityImage's d (offset already removed): [X Y Z W] = Q [u v d 1], so that
    Z = fx T / d, X = (u - cx) Z / fx, Y = (v - cy) Z / fy, in the left camera's optical frame."""
    left = _projection(P_left, "P_left")
    fx, baseline, _ = stereo_geometry(P_left, P_right)
    fy, cx, cy = float(left[1, 1]), float(left[0, 2]), float(left[1, 2])
    # Scaled by fy so that Y carries fx / fy (non-square pixels), as image_geometry's Q does.
    return np.array(
        [
            [fy * baseline, 0.0, 0.0, -fy * cx * baseline],
            [0.0, fx * baseline, 0.0, -fx * cy * baseline],
            [0.0, 0.0, 0.0, fx * fy * baseline],
            [0.0, 0.0, fy, 0.0],
        ]
    )


def disparity_to_ros(
    disparity: npt.NDArray[np.float32], min_disparity: int, cx_offset: float
) -> npt.NDArray[np.float32]:
    """The DisparityImage image of a disparity with the offset removed and NaN invalid: a copy whose invalid
    pixels hold min_disparity - 1 - cx_offset."""
    ros = np.array(disparity, dtype=np.float32)
    ros[np.isnan(ros)] = np.float32(min_disparity - 1 - cx_offset)
    return ros


def valid_window(disparity: npt.NDArray[np.float32]) -> tuple[int, int, int, int]:
    """(x, y, width, height) of the smallest box holding every finite disparity; all zeros for none."""
    finite = np.isfinite(disparity)
    rows, cols = np.flatnonzero(finite.any(axis=1)), np.flatnonzero(finite.any(axis=0))
    if rows.size == 0:
        return 0, 0, 0, 0
    return int(cols[0]), int(rows[0]), int(cols[-1] - cols[0] + 1), int(rows[-1] - rows[0] + 1)


def pack_rgb(colour: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
    """(H, W) float32 whose bits are 0x00RRGGBB of an (H, W, 3) RGB or (H, W) grey image (PCL's packed rgb)."""
    rgb = colour.astype(np.uint32)
    if rgb.ndim == 2:
        rgb = np.repeat(rgb[..., None], 3, axis=2)
    packed = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    return packed.view(np.float32)


def point_cloud_fields(
    disparity: npt.NDArray[np.float32], Q: npt.NDArray[np.float64], colour: npt.NDArray[np.uint8]
) -> dict[str, Any]:
    """PointCloud2 fields (no header, ``fields`` as (name, offset) pairs of FLOAT32) of a disparity with NaN
    invalid (offset removed, see ``disparity_to_ros``) and the rectified left image it belongs to."""
    if colour.shape[:2] != disparity.shape:
        raise ValueError(f"colour: shape {colour.shape} differs from the disparity's {disparity.shape}")
    height, width = disparity.shape
    cloud = np.empty((height, width, 4), np.float32)
    cloud[..., :3] = reproject_image_to_3d(np.ascontiguousarray(disparity, dtype=np.float32), Q)
    cloud[..., 3] = pack_rgb(colour)
    return {
        "height": height,
        "width": width,
        "fields": POINT_FIELDS,
        "is_bigendian": sys.byteorder == "big",
        "point_step": POINT_STEP,
        "row_step": POINT_STEP * width,
        "data": cloud.tobytes(),
        "is_dense": False,
    }
