"""Calibration files: ROS camera_info YAML, OpenCV FileStorage YAML/XML, Kalibr camchain.

The format is detected from the content on load. Errors are :class:`stereorig.FormatError` (a
``ValueError``) naming the file, the key and the problem.
"""

from __future__ import annotations

import os
from typing import Union

from stereorig import _core
from stereorig._core import CameraModel, Calibration, StereoRectification

PathLike = Union[str, "os.PathLike[str]"]
FORMATS = ("ros", "opencv", "kalibr")


def _path(path: PathLike, argument: str = "path") -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{argument}: expected a file path (str or os.PathLike), got {type(path).__name__}")
    return os.fspath(path)


def _format(format: str) -> str:
    if not isinstance(format, str):
        raise TypeError(f"format: expected one of {', '.join(FORMATS)}, got {type(format).__name__}")
    return format


def load_camera(path: PathLike, index: int = 0) -> CameraModel:
    """The camera at ``index`` (0 = the first or left camera) of a calibration file of any supported format."""
    return _core.load_camera(_path(path), index)


def load_calibration(path: PathLike) -> Calibration:
    """Everything in a calibration file: cameras, poses between them, stereo rectification."""
    return _core.load_calibration(_path(path))


def save_camera(camera: CameraModel, path: PathLike, format: str = "auto") -> None:
    """Writes one camera as ``format`` = "ros" | "opencv" | "kalibr" ("auto": OpenCV for .xml, else ROS)."""
    if not isinstance(camera, CameraModel):
        raise TypeError(f"camera: expected a stereorig.CameraModel, got {type(camera).__name__}")
    _core.save_camera(camera, _path(path), _format(format))


def save_calibration(calibration: Calibration, path: PathLike, format: str = "auto") -> None:
    """Writes a :class:`Calibration` (several cameras, extrinsics, rectification)."""
    if not isinstance(calibration, Calibration):
        raise TypeError(f"calibration: expected a stereorig.Calibration, got {type(calibration).__name__}")
    _core.save_calibration(calibration, _path(path), _format(format))


def detect_calibration_format(path: PathLike) -> str:
    """ "ros", "opencv" or "kalibr", from the file's content."""
    return _core.detect_calibration_format(_path(path))


__all__ = [
    "Calibration",
    "StereoRectification",
    "load_camera",
    "load_calibration",
    "save_camera",
    "save_calibration",
    "detect_calibration_format",
]
