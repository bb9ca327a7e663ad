"""Stereo rectification with OpenCV's definitions: Bouguet's calibrated method (``cv2.stereoRectify``'s R1 R2 P1 P2
Q, ``alpha``, new size, valid ROIs, zero disparity) and Hartley's uncalibrated one (``cv2.stereoRectifyUncalibrated``).
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._core import Calibration, CameraModel, Rigid3

FloatArray = npt.NDArray[np.float64]


class Rectification:
    """Result of :func:`stereo_rectify`: ``R1 R2`` (3x3), ``P1 P2`` (3x4), ``Q`` (4x4), ``roi1 roi2`` (x, y, w, h),
    ``size`` (w, h), ``vertical``, ``baseline``; ``left_camera``/``right_camera`` carry ROS camera_info's R and P
    (the right P with ``Tx = -fx' B``); ``rectify(left, right)`` remaps a pair (maps built on first use)."""

    def __init__(
        self, raw: _core.StereoRectifyResult, left: CameraModel, right: CameraModel, R: FloatArray, T: FloatArray
    ) -> None:
        self._raw = raw
        self.R1: FloatArray = raw.R1
        self.R2: FloatArray = raw.R2
        self.P1: FloatArray = raw.P1
        self.P2: FloatArray = raw.P2
        self.Q: FloatArray = raw.Q
        self.roi1: Tuple[int, int, int, int] = raw.roi1
        self.roi2: Tuple[int, int, int, int] = raw.roi2
        self.size: Tuple[int, int] = raw.size
        self.vertical: bool = raw.vertical
        self.baseline: float = raw.baseline
        self.left_camera, self.right_camera = _core.ros_rectified_cameras(left, right, raw)
        self._cameras = (left, right)
        self._pose = (np.asarray(R, dtype=np.float64), np.asarray(T, dtype=np.float64).reshape(3))
        self._rectifier: Optional[_core.StereoRectifier] = None

    def rectify(self, left: Any, right: Any) -> Tuple[npt.NDArray[Any], npt.NDArray[Any]]:
        """The rectified pair (same dtype and channels as given; images must have the cameras' size)."""
        if self._rectifier is None:
            self._rectifier = _core.StereoRectifier(self._cameras[0], self._cameras[1], self._raw)
        out: Tuple[npt.NDArray[Any], npt.NDArray[Any]] = self._rectifier(left, right)
        return out

    def calibration(self) -> Calibration:
        """A :class:`Calibration` holding both cameras, right_from_left and this rectification (for
        ``stereorig.save_calibration(..., format="opencv")``: M1 D1 M2 D2 R T R1 R2 P1 P2 Q)."""
        c = Calibration()
        c.cameras = [self._cameras[0], self._cameras[1]]
        c.cam_from_prev = [Rigid3(self._pose[0], self._pose[1])]
        c.rectification = self._raw.rectification
        return c


def stereo_rectify(
    left: CameraModel,
    right: CameraModel,
    R: Any,
    T: Any,
    *,
    alpha: float = -1.0,
    zero_disparity: bool = True,
    new_size: Optional[Tuple[int, int]] = None,
) -> Rectification:
    """Bouguet's rectification of a calibrated pair (R, T = right_from_left), like ``cv2.stereoRectify``:
    ``alpha`` -1 (OpenCV's default scaling), 0 (only valid pixels) .. 1 (every source pixel); ``zero_disparity``
    gives both views one principal point."""
    for name, cam in (("left", left), ("right", right)):
        if not isinstance(cam, CameraModel):
            raise TypeError(f"{name}: expected a stereorig.CameraModel, got {type(cam).__name__}")
    raw = _core.stereo_rectify(left, right, R, T, alpha=alpha, zero_disparity=zero_disparity, new_size=new_size)
    return Rectification(raw, left, right, np.asarray(R, dtype=np.float64), np.asarray(T, dtype=np.float64))


def stereo_rectify_uncalibrated(
    left_points: Any, right_points: Any, F: Any, image_size: Tuple[int, int], threshold: float = 5.0
) -> Tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """Hartley's rectifying homographies (H1, H2) from F and matches, like ``cv2.stereoRectifyUncalibrated``;
    matches farther than ``threshold`` px from their epipolar lines are not used (third value: inlier mask)."""
    out: Tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]] = _core.stereo_rectify_uncalibrated(
        left_points, right_points, F, image_size, threshold
    )
    return out


__all__ = ["Rectification", "stereo_rectify", "stereo_rectify_uncalibrated"]
