"""Calibration files: ROS camera_info YAML, OpenCV FileStorage YAML/XML, Kalibr camchain.

The format is detected from the content on load. Errors are :class:`stereorig.FormatError` (a
``ValueError``) naming the file, the key and the problem.
"""

from __future__ import annotations

import os
from typing import Any, Union

from stereorig import _core
from stereorig._core import CameraModel, Calibration, StereoRectification

PathLike = Union[str, "os.PathLike[str]"]
FORMATS = ("ros", "opencv", "kalibr")


def _path(path: PathLike, argument: str = "path") -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{argument}: expected a file path (str or os.PathLike), got {type(path).__name__}")
    text = os.fspath(path)
    if isinstance(text, str) and "\0" in text:  # C would read the path only up to it: another file
        raise ValueError(f"{argument}: the path contains a NUL character")
    return text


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


def write_file_atomically(path: PathLike, data: Union[str, bytes]) -> None:
    """Writes ``data`` (a str as UTF-8) in full or not at all: a temporary beside ``path``, fsync, rename.

    On any failure (full disk, missing folder, a directory in the way) an ``OSError``
    (:class:`stereorig.DeviceError`) names the file and the reason, and the old file is untouched. Every
    file stereorig writes goes through this (the C++ writers use the same code).
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise TypeError(f"data: expected str or bytes, got {type(data).__name__}")
    _core.write_file_atomically(_path(path), bytes(data))


def save_figure(fig: Any, path: PathLike, **savefig_kwargs: Any) -> None:
    """A matplotlib figure written atomically; the format follows the extension (as ``savefig``)."""
    import io

    path = _path(path)
    buf = io.BytesIO()
    fmt = os.path.splitext(path)[1].lstrip(".").lower() or None
    fig.savefig(buf, format=fmt, **savefig_kwargs)
    write_file_atomically(path, buf.getvalue())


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
    "write_file_atomically",
    "save_figure",
]
