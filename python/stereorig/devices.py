"""Cameras through one API, whatever the backend: ``openni2://`` (Xtion, PrimeSense, Carmine, ``.oni`` files),
``freenect://`` (Kinect v1), ``playback:///DIR`` (recordings in the portable PNG + frames.csv format that
``stereorig record`` and :class:`DirectoryRecorder` write) and ``stereo://`` (two devices paired by timestamp).

    with stereorig.open("openni2://") as cam:
        cam.start(["depth", "color"], registration=True)
        for frames in cam:                      # or cam.read(timeout=1.0)
            depth = frames.depth.data           # uint16 (H, W), millimetres, 0 = no measurement
            rgb = frames.color.data             # uint8 (H, W, 3), RGB
            t = frames.depth.timestamp          # device clock, seconds

Frames are numpy views of the driver's buffers (no copy; each array keeps its buffer alive); they are
read-only, ``.copy()`` them to modify. ``read()`` waits without holding the GIL. Faults (device missing or
unplugged, timeout, a mode the device does not offer) raise :class:`stereorig.DeviceError`, an ``OSError``
naming the URI; the device can be closed and opened again.
"""

from __future__ import annotations

import warnings
from typing import Dict, List, Union

import numpy as np
import numpy.typing as npt

from stereorig._core import (
    BackendInfo,
    ControlInfo,
    Device,
    DeviceInfo,
    DeviceStats,
    DirectoryRecorder,
    Frame,
    FrameSet,
    StreamInfo,
    VideoMode,
    _list_devices,
    _open_device,
    device_backends,
)
from stereorig.colormap import colorize_disparity

OptionValue = Union[bool, int, float, str]


def list_devices() -> List[DeviceInfo]:
    """Every device of every backend in this build that is present now, with its streams and modes.
    Devices that are only opened by name (OpenNI2's ``Dummy``, files) are not listed."""
    return list(_list_devices())


def open(uri: str, **options: OptionValue) -> Device:  # stereorig.open, like gzip.open
    """Opens a device by URI: ``openni2://`` (the first device), ``openni2://<device uri>``,
    ``openni2:///path/file.oni`` (options ``speed=1.0`` real time, ``0`` as fast as possible; ``loop=True``),
    ``freenect://0``, ``playback:///path/DIR`` (``speed``, ``loop``), ``stereo://`` with ``left=URI, right=URI``
    (``tolerance`` seconds, ``clock="device"|"host"``, ``calibration=FILE`` for rectified pairs; a pair's frames
    are ``frames.left`` / ``frames.right``, their offset ``frames.skew``). Options may also be given in the URI's query
    (``?speed=0&loop=1``); keyword arguments win.
    Unknown options raise ValueError; a missing device raises DeviceError."""
    if not isinstance(uri, str):
        raise TypeError(f"uri: expected a str such as 'openni2://', got {type(uri).__name__}")
    text: Dict[str, str] = {}
    for name, value in options.items():
        if isinstance(value, bool):
            text[name] = "1" if value else "0"
        elif isinstance(value, (int, float, str)):
            text[name] = str(value)
        else:
            raise TypeError(f"{name}: device options must be bool, int, float or str, got {type(value).__name__}")
    device = _open_device(uri, text)
    for message in device.info.warnings:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return device


def colorize_depth(depth: npt.ArrayLike) -> npt.NDArray[np.uint8]:
    """(H, W, 3) uint8 RGB view of a depth image (any unit): near warm, far cool, no measurement (0) black.
    Colours follow inverse depth, so they spread like disparity and near detail stays visible."""
    d = np.asarray(depth, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"depth: expected shape (H, W), got {d.shape}")
    with np.errstate(divide="ignore"):
        inverse = np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0), np.nan)
    return colorize_disparity(inverse)


__all__: List[str] = [
    "BackendInfo",
    "ControlInfo",
    "Device",
    "DeviceInfo",
    "DeviceStats",
    "DirectoryRecorder",
    "Frame",
    "FrameSet",
    "StreamInfo",
    "VideoMode",
    "colorize_depth",
    "device_backends",
    "list_devices",
    "open",
]
