"""Depth processing: depth images to point clouds, RGB-D registration, the depth error model.

Depth images are ``(H, W)`` uint16 in units of ``depth_scale`` metres (millimetres by default; 0 = no value) or
float32 metres (NaN, 0 or negative = no value). Depth is the Z coordinate in the camera frame (what Kinect,
OpenNI and RealSense deliver), not the range along the ray. Output depth is float32 metres, NaN = no value.
Point clouds are organized ``(H, W, 3)`` float32 (NaN where no value) or ``(N, 3)`` float32 (valid points
only), camera frame, metres; colours are uint8 RGB.
"""

from __future__ import annotations

import math
import os
import threading
from dataclasses import dataclass
from typing import Any, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._core import (
    CameraModel,
    DepthColorRegistration,
    DepthErrorModel,
    DepthRayTable,
    InvalidArgumentError,
)
from stereorig.pointcloud import write_pcd, write_ply

FloatArray = npt.NDArray[np.float32]
PathLike = Union[str, "os.PathLike[str]"]

#: Disparity noise (px) assumed for a calibrated stereo rig's matcher when none is given: a typical sub-pixel
#: SGM figure on textured scenes; measure yours for a real comparison.
DEFAULT_STEREO_SIGMA_D = 0.25


@dataclass
class PointCloud:
    """Result of :func:`depth_to_points`: ``points`` (N, 3) or (H, W, 3) float32 metres, ``colors`` uint8 RGB of
    the same leading shape or None, ``normals`` float32 unit vectors towards the camera or None, and for an
    unorganized cloud ``pixels`` (N,) int64, the flat index ``y * W + x`` of each point's depth pixel."""

    points: FloatArray
    colors: Optional[npt.NDArray[np.uint8]] = None
    normals: Optional[FloatArray] = None
    pixels: Optional[npt.NDArray[np.int64]] = None

    @property
    def organized(self) -> bool:
        return self.points.ndim == 3

    def __len__(self) -> int:
        return int(self.points.shape[0]) if not self.organized else int(np.isfinite(self.points[..., 2]).sum())

    def save(self, path: PathLike, *, binary: bool = True) -> int:
        """Writes ``.ply`` or ``.pcd`` (by the extension) with whatever the cloud holds; returns the point count."""
        ext = os.path.splitext(os.fspath(path))[1].lower()
        if ext == ".ply":
            return write_ply(path, self, binary=binary)
        if ext == ".pcd":
            return write_pcd(path, self, binary=binary)
        raise InvalidArgumentError(f"path: expected a .ply or .pcd file name, got {os.fspath(path)!r}")


_ray_cache: List[Tuple[CameraModel, DepthRayTable]] = []
_ray_cache_lock = threading.Lock()


def ray_table(camera: Union[CameraModel, DepthRayTable]) -> DepthRayTable:
    """The :class:`DepthRayTable` of a camera, built once and reused for the last few cameras seen."""
    if isinstance(camera, DepthRayTable):
        return camera
    if not isinstance(camera, CameraModel):
        raise TypeError(f"camera: expected a stereorig.CameraModel or DepthRayTable, got {type(camera).__name__}")
    with _ray_cache_lock:
        for cam, table in _ray_cache:
            if cam == camera:
                return table
    table = DepthRayTable(camera)
    with _ray_cache_lock:
        _ray_cache.insert(0, (camera, table))
        del _ray_cache[4:]
    return table


def depth_to_points(
    depth: Any,
    camera: Union[CameraModel, DepthRayTable],
    *,
    color: Any = None,
    organized: bool = False,
    normals: bool = False,
    depth_scale: float = 0.001,
    min_depth: float = 0.0,
    max_depth: float = math.inf,
    max_relative_jump: float = 0.05,
) -> PointCloud:
    """Point cloud of a depth image seen by ``camera`` (its size must be the image's): each pixel's ray through the
    camera model (distortion exact, rays cached per camera) times its depth.

    ``color``: a colour image registered to the depth image (same H, W; uint8 grey, RGB or RGBA), e.g. from
    :meth:`DepthColorRegistration.color_to_depth`. ``normals``: unit normals from the organized cloud's
    4-neighbours, towards the camera, not across depth jumps above ``max_relative_jump * Z``. Depths outside
    [min_depth, max_depth] count as no value. The depth image is read in place when its rows are contiguous."""
    pts, cols, nrm, idx = _core.depth_to_points(
        ray_table(camera), depth, depth_scale, min_depth, max_depth, color, organized, normals, max_relative_jump
    )
    return PointCloud(pts, cols, nrm, idx)


def organized_normals(points: Any, max_relative_jump: float = 0.05) -> FloatArray:
    """Unit normals (H, W, 3) of an organized cloud from its 4-neighbours, towards the camera; NaN where none."""
    out: FloatArray = _core.organized_normals(points, max_relative_jump)
    return out


def depth_uncertainty(z: Any, f: float, b: float, sigma_d: float, disparity_scale: float = 1.0) -> Any:
    """sigma_Z = Z^2 m sigma_d / (f b) in metres, for depth ``z`` (m, float or array; NaN stays NaN), focal length
    ``f`` (px), baseline ``b`` (m) and disparity noise ``sigma_d``. ``disparity_scale`` is Khoshelham & Oude
    Elberink (2012)'s m in d = m d' + n: 1 for sigma_d in pixels, 1/8 for sigma_d in Kinect raw disparity units."""
    return _core.depth_uncertainty(z, f, b, sigma_d, disparity_scale)


def depth_quantization_step(z: Any, f: float, b: float, disparity_step: float = 0.125) -> Any:
    """Spacing (m) of the depth levels at ``z`` of a sensor reporting disparities in steps of ``disparity_step`` px
    (Kinect: 1/8): Z^2 q / (f b), the same first-order relation as :func:`stereorig.depth_resolution`."""
    return _core.depth_quantization_step(z, f, b, disparity_step)


def rig_error_model(rig: Any, sigma_d: float = DEFAULT_STEREO_SIGMA_D, disparity_step: float = 0.0) -> DepthErrorModel:
    """The :class:`DepthErrorModel` of a calibrated stereo rig: f and B from its rectified projections (f = P1[0,0],
    B = -P2[0,3] / P2[0,0], or the vertical counterparts), with the matcher's disparity noise ``sigma_d`` (px) and
    quantization ``disparity_step`` (px, 0 for a float sub-pixel matcher like ours).

    ``rig``: a :class:`Rectification` / ``StereoRectification`` (anything with P1 and P2), a
    :class:`StereoCalibration` (rectified here with OpenCV's default alpha), a :class:`Calibration` or a path to a
    calibration file holding two cameras (and their rectification, if saved)."""
    P1, P2 = _projections(rig)
    vertical = abs(P2[1, 3]) > abs(P2[0, 3])
    axis = 1 if vertical else 0
    f = float(P1[axis, axis])
    if not (f > 0 and P2[axis, axis] > 0):
        raise InvalidArgumentError("rig: P1/P2 have no positive focal length")
    B = abs(float(P2[axis, 3]) / float(P2[axis, axis]))
    if not B > 0:
        raise InvalidArgumentError("rig: P2 has no baseline (P2[0, 3] and P2[1, 3] are 0)")
    return DepthErrorModel(f, B, sigma_d, disparity_step)


def _projections(rig: Any) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    from stereorig.files import load_calibration
    from stereorig.rectification import stereo_rectify

    if isinstance(rig, (str, os.PathLike)):
        rig = load_calibration(rig)
    if hasattr(rig, "P1") and hasattr(rig, "P2"):
        return np.asarray(rig.P1, np.float64), np.asarray(rig.P2, np.float64)
    if hasattr(rig, "cameras") and hasattr(rig, "rectification"):  # a Calibration
        if rig.rectification is not None:
            return _projections(rig.rectification)
        if len(rig.cameras) < 2 or len(rig.cam_from_prev) < 1:
            raise InvalidArgumentError(f"rig: a stereo calibration needs 2 cameras, got {len(rig.cameras)}")
        pose = rig.cam_from_prev[0]  # right_from_left
        rect = stereo_rectify(rig.cameras[0], rig.cameras[1], pose.R, pose.t)
        return rect.P1, rect.P2
    if hasattr(rig, "left") and hasattr(rig, "right") and hasattr(rig, "R") and hasattr(rig, "T"):
        rect = stereo_rectify(rig.left, rig.right, rig.R, rig.T)
        return rect.P1, rect.P2
    raise TypeError(
        f"rig: expected a Rectification, StereoCalibration, Calibration or a calibration file, got {type(rig).__name__}"
    )


__all__ = [
    "PointCloud",
    "DepthRayTable",
    "DepthColorRegistration",
    "DepthErrorModel",
    "DEFAULT_STEREO_SIGMA_D",
    "ray_table",
    "depth_to_points",
    "organized_normals",
    "depth_uncertainty",
    "depth_quantization_step",
    "rig_error_model",
    "write_ply",
    "write_pcd",
]
