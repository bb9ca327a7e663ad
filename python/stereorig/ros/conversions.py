"""stereorig.CameraModel <-> sensor_msgs/CameraInfo and numpy <-> sensor_msgs/Image.

The readers (``camera_info_to_camera_model``, ``image_to_numpy``) only read plain message fields
(``height``, ``width``, ``K``/``k``, ``data``...), so they accept ROS 1 messages, ROS 2 messages (lowercase
``k d r p``) or any object with those attributes. The writers build the fields themselves and fill a message
of ``message_type`` (default: ROS 1's ``sensor_msgs.msg`` class, imported only then); pass ROS 2's class to
reuse them there. Only ROS 1 (Debian 12) is tested. cv_bridge is not used: Debian's breaks with NumPy 2.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from stereorig import CameraModel

# ROS distortion_model name -> (stereorig model, number of coefficients ROS defines for it).
_ROS_TO_MODEL = {
    "plumb_bob": ("plumb_bob", 5),
    "rational_polynomial": ("rational_polynomial", 8),
    "equidistant": ("equidistant", 4),
}

# encoding -> (numpy dtype, channels). Bayer images are single-channel mosaics, stored as such.
ENCODINGS: dict[str, tuple[np.dtype[Any], int]] = {
    "mono8": (np.dtype(np.uint8), 1),
    "mono16": (np.dtype(np.uint16), 1),
    "rgb8": (np.dtype(np.uint8), 3),
    "bgr8": (np.dtype(np.uint8), 3),
    "bayer_rggb8": (np.dtype(np.uint8), 1),
    "bayer_bggr8": (np.dtype(np.uint8), 1),
    "bayer_gbrg8": (np.dtype(np.uint8), 1),
    "bayer_grbg8": (np.dtype(np.uint8), 1),
    "16UC1": (np.dtype(np.uint16), 1),
    "32FC1": (np.dtype(np.float32), 1),
}


def _ros1_message(name: str) -> Any:
    """ROS 1's message class, imported only when a message is built (the readers need no ROS at all)."""
    return getattr(importlib.import_module("sensor_msgs.msg"), name)


def _field(msg: Any, name: str) -> Any:
    """ROS 1 spells the matrices K D R P, ROS 2 k d r p."""
    for candidate in (name, name.lower()):
        if hasattr(msg, candidate):
            return getattr(msg, candidate)
    raise TypeError(f"msg: expected a CameraInfo-like object with field {name!r}, got {type(msg).__name__}")


def _set_field(msg: Any, name: str, value: Any) -> None:
    setattr(msg, name if hasattr(msg, name) else name.lower(), value)


def _matrix(msg: Any, name: str, rows: int, cols: int) -> npt.NDArray[np.float64]:
    values = np.asarray(list(_field(msg, name)), dtype=np.float64)
    if values.size != rows * cols:
        raise ValueError(f"msg.{name}: expected {rows * cols} numbers, got {values.size}")
    return values.reshape(rows, cols)


def _require_full_frame(msg: Any, width: int, height: int) -> None:
    """Binning and ROI change which pixels K refers to; rather than guess, only full frames are accepted."""
    for axis in ("binning_x", "binning_y"):
        binning = int(getattr(msg, axis, 0))
        if binning not in (0, 1):
            raise ValueError(f"msg.{axis}: binning {binning} is not supported (expected 0 or 1)")
    roi = getattr(msg, "roi", None)
    if roi is None:
        return
    box = (int(roi.x_offset), int(roi.y_offset), int(roi.width), int(roi.height))
    if box != (0, 0, 0, 0) and box != (0, 0, width, height):
        raise ValueError(
            f"msg.roi: a region of interest {box} (x, y, w, h) is not supported "
            f"(expected all zeros or the full {width}x{height} frame)"
        )


def camera_info_to_camera_model(msg: Any, name: str = "") -> CameraModel:
    """The CameraModel of a CameraInfo message, carrying its R and P.

    Raises ValueError for an unknown distortion_model, a coefficient count the model does not take,
    binning or a region of interest (neither is supported), or a non-positive image size.
    """
    width, height = int(msg.width), int(msg.height)
    if width <= 0 or height <= 0:
        raise ValueError(f"msg.width/height: expected a positive image size, got {width}x{height}")
    _require_full_frame(msg, width, height)
    dist = np.asarray(list(_field(msg, "D")), dtype=np.float64)
    ros_model = str(msg.distortion_model)
    if ros_model == "" and dist.size == 0:
        model = "pinhole"
    elif ros_model in _ROS_TO_MODEL:
        model, count = _ROS_TO_MODEL[ros_model]
        if dist.size != count:
            raise ValueError(f"msg.D: distortion_model {ros_model!r} takes {count} coefficients, got {dist.size}")
    else:
        raise ValueError(f"msg.distortion_model: expected one of {sorted(_ROS_TO_MODEL)}, got {ros_model!r}")
    return CameraModel(
        _matrix(msg, "K", 3, 3),
        dist,
        size=(width, height),
        model=model,
        R=_matrix(msg, "R", 3, 3),
        P=_matrix(msg, "P", 3, 4),
        name=name,
    )


def camera_info_fields(
    camera: CameraModel, R: Optional[npt.ArrayLike] = None, P: Optional[npt.ArrayLike] = None
) -> dict[str, Any]:
    """Plain CameraInfo fields (uppercase matrix names, flat lists) of a camera; R and P default to the camera's.

    A pinhole camera becomes "plumb_bob" with five zeros, as ROS drivers publish it. For the right camera
    of a rectified pair pass (or carry) its P, whose P[0, 3] = -fx' * B.
    """
    if not isinstance(camera, CameraModel):
        raise TypeError(f"camera: expected a stereorig.CameraModel, got {type(camera).__name__}")
    rotation = np.asarray(camera.R if R is None else R, dtype=np.float64)
    projection = np.asarray(camera.P if P is None else P, dtype=np.float64)
    if rotation.shape != (3, 3):
        raise ValueError(f"R: expected a 3x3 matrix, got shape {rotation.shape}")
    if projection.shape != (3, 4):
        raise ValueError(f"P: expected a 3x4 matrix, got shape {projection.shape}")
    model = "equidistant" if camera.model == "fisheye" else camera.model
    dist = [float(d) for d in camera.dist]
    if model == "pinhole":
        model, dist = "plumb_bob", [0.0] * 5
    elif model == "plumb_bob":
        dist = (dist + [0.0] * 5)[:5]  # stereorig takes 0 or 4 coefficients too; ROS wants all five
    return {
        "width": camera.width,
        "height": camera.height,
        "distortion_model": model,
        "D": dist,
        "K": [float(v) for v in camera.K.ravel()],
        "R": [float(v) for v in rotation.ravel()],
        "P": [float(v) for v in projection.ravel()],
        "binning_x": 0,
        "binning_y": 0,
    }


def camera_model_to_camera_info(
    camera: CameraModel,
    frame_id: str = "",
    stamp: Any = None,
    R: Optional[npt.ArrayLike] = None,
    P: Optional[npt.ArrayLike] = None,
    message_type: Any = None,
) -> Any:
    """A CameraInfo message of a camera (see ``camera_info_fields``); the ROI is left all zeros (full frame)."""
    msg = (message_type or _ros1_message("CameraInfo"))()
    for key, value in camera_info_fields(camera, R=R, P=P).items():
        _set_field(msg, key, value)
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


def image_to_numpy(msg: Any) -> npt.NDArray[Any]:
    """(H, W) or (H, W, C) array of an Image message.

    A zero-copy, read-only view of ``msg.data`` (row padding in ``step`` skipped by strides) when the data's
    byte order is the machine's; a native-order copy otherwise (``is_bigendian`` differs).
    """
    encoding = str(msg.encoding)
    if encoding not in ENCODINGS:
        raise ValueError(f"msg.encoding: expected one of {sorted(ENCODINGS)}, got {encoding!r}")
    dtype, channels = ENCODINGS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    row_bytes = width * channels * dtype.itemsize
    if height <= 0 or width <= 0:
        raise ValueError(f"msg.width/height: expected a positive image size, got {width}x{height}")
    if step < row_bytes:
        raise ValueError(
            f"msg.step: expected at least {row_bytes} bytes per row for {width} px of {encoding}, got {step}"
        )
    data = memoryview(msg.data).cast("B") if not isinstance(msg.data, (bytes, bytearray)) else msg.data
    needed = step * (height - 1) + row_bytes
    if len(data) < needed:
        raise ValueError(
            f"msg.data: expected at least {needed} bytes for {height} rows of step {step}, got {len(data)}"
        )
    # The machine's own order as "=": a '<u2' that merely equals it is rejected by some consumers (pybind11).
    swapped = bool(msg.is_bigendian) != (sys.byteorder == "big") and dtype.itemsize > 1
    view_dtype = dtype.newbyteorder("S") if swapped else dtype
    shape = (height, width) if channels == 1 else (height, width, channels)
    strides = (step, dtype.itemsize) if channels == 1 else (step, channels * dtype.itemsize, dtype.itemsize)
    array: npt.NDArray[Any] = np.ndarray(shape, dtype=view_dtype, buffer=data, strides=strides)
    array.flags.writeable = False
    if not swapped:
        return array
    return array.astype(dtype)  # swaps the bytes into a fresh native array


def image_fields(array: npt.NDArray[Any], encoding: str, copy: bool = True) -> dict[str, Any]:
    """Plain Image fields (no header) of an array: tightly packed rows in the machine's byte order.

    ``data`` is bytes; with ``copy=False`` it is the packed array itself (``array`` when already packed), for a
    serializer that writes buffers (genpy's own takes only bytes)."""
    if not isinstance(array, np.ndarray):
        raise TypeError(f"array: expected a numpy.ndarray, got {type(array).__name__}")
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding: expected one of {sorted(ENCODINGS)}, got {encoding!r}")
    dtype, channels = ENCODINGS[encoding]
    if array.dtype.newbyteorder("=") != dtype:
        raise TypeError(f"array: encoding {encoding!r} expects dtype {dtype}, got {array.dtype}")
    expected = "(H, W)" if channels == 1 else f"(H, W, {channels})"
    shape_ok = (
        (array.ndim == 2 or (array.ndim == 3 and array.shape[2] == 1))
        if channels == 1
        else (array.ndim == 3 and array.shape[2] == channels)
    )
    if not shape_ok or array.shape[0] == 0 or array.shape[1] == 0:
        raise ValueError(f"array: encoding {encoding!r} expects a non-empty {expected} array, got shape {array.shape}")
    native = np.ascontiguousarray(array, dtype=dtype)
    return {
        "height": int(array.shape[0]),
        "width": int(array.shape[1]),
        "encoding": encoding,
        "is_bigendian": int(sys.byteorder == "big"),
        "step": int(array.shape[1] * channels * dtype.itemsize),
        "data": native.tobytes() if copy else native,
    }


def numpy_to_image(array: npt.NDArray[Any], encoding: str, header: Any = None, message_type: Any = None) -> Any:
    """An Image message of an array (see ``image_fields``). The pixels are copied once, into ``data``
    (messages own their bytes); a non-contiguous or byte-swapped array is packed in the same pass."""
    fields = image_fields(array, encoding)
    msg = (message_type or _ros1_message("Image"))()
    for key, value in fields.items():
        setattr(msg, key, value)
    if header is not None:
        msg.header = header
    return msg
