"""image_proc's rectify step without ROS: maps from a CameraInfo, rebuilt only when it changes.

Matches Debian's image_proc (image_geometry + debayer) on purpose, so the node is a drop-in:
maps as cv::initUndistortRectifyMap(K, D, R, P) in fixed point, bilinear remap, black outside, and the
grey image taken *before* rectification with OpenCV's integer RGB->grey weights.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from stereorig import CameraModel, Undistorter
from stereorig.ros.conversions import _field, camera_info_fields, camera_info_to_camera_model
from stereorig.ros.debayer import GRAY_SOURCES, to_gray

__all__ = ["GRAY_SOURCES", "RECTIFIABLE", "CameraInfoRectifier", "to_gray"]

# Encodings whose image_rect_gray the node can form as image_proc does (its debayer step, see
# stereorig.ros.debayer): mono images pass through, colour and Bayer ones become mono8. Depth-like ones
# (16UC1, 32FC1) are rectified only.
RECTIFIABLE = GRAY_SOURCES + ("16UC1", "32FC1")


def _message_key(info: Any) -> tuple[Any, ...]:
    """Every CameraInfo field the camera is built from, as received. Equal keys make equal cameras, and comparing
    them takes microseconds where building the CameraModel to compare its fields took ~0.2 ms on every frame."""
    roi = getattr(info, "roi", None)
    box = None if roi is None else (roi.x_offset, roi.y_offset, roi.width, roi.height)
    return (
        info.width,
        info.height,
        info.distortion_model,
        tuple(_field(info, "D")),
        tuple(_field(info, "K")),
        tuple(_field(info, "R")),
        tuple(_field(info, "P")),
        getattr(info, "binning_x", 0),
        getattr(info, "binning_y", 0),
        box,
    )


class CameraInfoRectifier:
    """Rectifies images of the camera described by the last CameraInfo given to ``update``."""

    def __init__(self) -> None:
        self._key: Optional[tuple[Any, ...]] = None
        self._message_key: Optional[tuple[Any, ...]] = None  # of the last CameraInfo accepted
        self._undistorter: Optional[Undistorter] = None
        self.camera: Optional[CameraModel] = None

    def update(self, info: Any) -> bool:
        """Takes a CameraInfo; rebuilds the maps only when its calibration differs. True when rebuilt.
        Raises ValueError for a CameraInfo that cannot be rectified (uncalibrated, unsupported fields)."""
        message_key = _message_key(info)
        if message_key == self._message_key:  # the usual case: the same calibration as the last frame's
            return False
        camera = camera_info_to_camera_model(info)
        fields = camera_info_fields(camera)
        key = tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in sorted(fields.items()))
        if key == self._key:
            self._message_key = message_key
            return False
        if camera.K[0, 0] == 0.0:
            raise ValueError("info.K: the camera is uncalibrated (fx = 0)")
        # image_geometry copies the raw image when every distortion coefficient is zero, whatever R and P
        # say; doing the same keeps the output identical to image_proc's.
        passthrough = not np.any(camera.dist)
        undistorter = None if passthrough else Undistorter(camera, new_K=camera.P, R=camera.R)
        self._key, self._undistorter, self.camera = key, undistorter, camera
        self._message_key = message_key
        return True

    def rectify(self, image: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """The rectified image (same dtype and channels) of a raw one of the current camera."""
        if self.camera is None:
            raise ValueError("image: no camera_info received yet to rectify it with")
        if image.shape[1] != self.camera.width or image.shape[0] != self.camera.height:
            raise ValueError(
                f"image: size {image.shape[1]}x{image.shape[0]} differs from camera_info's "
                f"{self.camera.width}x{self.camera.height}"
            )
        if self._undistorter is None:
            return np.array(image)
        return self._undistorter(np.ascontiguousarray(image))
