"""stereorig.ros.conversions against hand-made bytes, the calibration file's numbers and genpy's wire format."""

from __future__ import annotations

import io
import re
import struct
import subprocess
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sensor_msgs.msg import Image  # on the path from conftest

import stereorig
from stereorig.ros import (
    ENCODINGS,
    camera_info_to_camera_model,
    camera_model_to_camera_info,
    image_to_numpy,
    numpy_to_image,
)

K = np.array([[532.8, 0, 342.5], [0, 532.9, 233.9], [0, 0, 1.0]])


def sample(encoding: str, shape: tuple[int, int] = (5, 7)) -> np.ndarray:
    dtype, channels = ENCODINGS[encoding]
    rng = np.random.default_rng(zlib.crc32(encoding.encode()))  # fixed per encoding, unlike hash()
    full = shape if channels == 1 else (*shape, channels)
    if dtype == np.float32:
        return rng.normal(size=full).astype(np.float32)
    return rng.integers(0, np.iinfo(dtype).max, size=full, endpoint=True).astype(dtype)


def wire_round_trip(msg: Any) -> Any:
    """Through rospy's serialization, as a subscriber would get it."""
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return type(msg)().deserialize(buffer.getvalue())


def yaml_numbers(path: Path, key: str) -> list[float]:
    """The data list of an OpenCV YAML matrix, read independently of stereorig."""
    match = re.search(key + r":.*?data:\s*\[(.*?)\]", path.read_text(), re.S)
    assert match, key
    return [float(v) for v in match.group(1).split(",")]


@pytest.mark.parametrize("encoding", sorted(ENCODINGS))
def test_image_round_trip_every_encoding(encoding: str) -> None:
    array = sample(encoding)
    msg = wire_round_trip(numpy_to_image(array, encoding))
    back = image_to_numpy(msg)
    assert msg.encoding == encoding and back.dtype == array.dtype and back.shape == array.shape
    assert np.array_equal(back, array)


def test_image_byte_layout_matches_manual_bytes() -> None:
    mono16 = numpy_to_image(np.array([[1, 258, 65535]], np.uint16), "mono16")
    assert (mono16.height, mono16.width, mono16.step, mono16.is_bigendian) == (1, 3, 6, 0)
    assert mono16.data == struct.pack("<3H", 1, 258, 65535)
    rgb = numpy_to_image(np.array([[[1, 2, 3], [4, 5, 6]]], np.uint8), "rgb8")
    assert rgb.step == 6 and rgb.data == bytes([1, 2, 3, 4, 5, 6])
    depth = numpy_to_image(np.array([[1.5], [-2.25]], np.float32), "32FC1")
    assert depth.step == 4 and depth.data == struct.pack("<2f", 1.5, -2.25)
    # A non-contiguous view is packed, not written with its strides.
    strided = np.arange(12, dtype=np.uint8).reshape(3, 4)[:, ::2]
    assert numpy_to_image(strided, "mono8").data == bytes([0, 2, 4, 6, 8, 10])


def test_image_to_numpy_skips_step_padding_without_copying() -> None:
    rows = [struct.pack("<2H", 10 * r, 10 * r + 1) + b"\xee" * 3 for r in range(3)]  # 4 px bytes + 3 padding
    data = bytearray(b"".join(rows))
    msg = Image(height=3, width=2, encoding="16UC1", is_bigendian=0, step=7, data=data)
    array = image_to_numpy(msg)
    assert array.tolist() == [[0, 1], [10, 11], [20, 21]] and not array.flags.writeable
    data[7:9] = struct.pack("<H", 999)  # row 1, pixel 0 of the message's buffer
    assert array[1, 0] == 999  # a view, not a copy


def test_image_to_numpy_big_endian() -> None:
    msg = Image(height=1, width=2, encoding="mono16", is_bigendian=1, step=4, data=struct.pack(">2H", 1, 513))
    array = image_to_numpy(msg)
    assert array.tolist() == [[1, 513]] and array.dtype.isnative
    floats = Image(height=1, width=1, encoding="32FC1", is_bigendian=1, step=4, data=struct.pack(">f", 3.5))
    assert image_to_numpy(floats).tolist() == [[3.5]]


def test_image_errors_are_typed_and_named() -> None:
    with pytest.raises(ValueError, match="encoding"):
        numpy_to_image(np.zeros((2, 2), np.uint8), "yuv422")
    with pytest.raises(TypeError, match="array.*uint16"):
        numpy_to_image(np.zeros((2, 2), np.uint8), "mono16")
    with pytest.raises(ValueError, match=r"array.*\(H, W, 3\)"):
        numpy_to_image(np.zeros((2, 2), np.uint8), "bgr8")
    with pytest.raises(TypeError, match="array.*ndarray"):
        numpy_to_image([[1, 2]], "mono8")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="msg.step"):
        image_to_numpy(Image(height=2, width=4, encoding="mono16", step=4, data=bytes(16)))
    with pytest.raises(ValueError, match="msg.data"):
        image_to_numpy(Image(height=2, width=4, encoding="mono8", step=4, data=bytes(7)))
    with pytest.raises(ValueError, match="msg.encoding"):
        image_to_numpy(Image(height=1, width=1, encoding="yuv422", step=2, data=bytes(2)))


def test_camera_info_matches_the_calibration_file(opencv_data: Path) -> None:
    path = opencv_data / "left_intrinsics.yml"
    info = wire_round_trip(camera_model_to_camera_info(stereorig.load_camera(path), frame_id="left", stamp=None))
    K_file = yaml_numbers(path, "camera_matrix")
    assert list(info.K) == K_file and list(info.D) == yaml_numbers(path, "distortion_coefficients")
    assert list(info.P) == K_file[0:3] + [0.0] + K_file[3:6] + [0.0] + K_file[6:9] + [0.0]
    assert list(info.R) == [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    assert (info.width, info.height, info.distortion_model) == (640, 480, "plumb_bob")
    assert info.header.frame_id == "left"


@pytest.mark.parametrize(
    "model, ros_name, count",
    [
        ("plumb_bob", "plumb_bob", 5),
        ("rational_polynomial", "rational_polynomial", 8),
        ("equidistant", "equidistant", 4),
    ],
)
def test_camera_round_trip_every_model(model: str, ros_name: str, count: int) -> None:
    dist = [0.01 * (i + 1) * (-1) ** i for i in range(count)]
    R = stereorig.rotation_y(0.02)
    P = np.hstack([K * 0.9, np.zeros((3, 1))])
    P[2, 2] = 1.0
    camera = stereorig.CameraModel(K, dist, size=(640, 480), model=model, R=R, P=P)
    info = wire_round_trip(camera_model_to_camera_info(camera))
    assert info.distortion_model == ros_name and list(info.D) == dist
    assert list(info.R) == R.ravel().tolist() and list(info.P) == P.ravel().tolist()
    back = camera_info_to_camera_model(info)
    assert back.model == model and np.array_equal(back.dist, dist) and np.array_equal(back.K, K)
    assert np.array_equal(back.R, R) and np.array_equal(back.P, P) and back.size == (640, 480)


def test_pinhole_becomes_plumb_bob_with_zeros() -> None:
    info = camera_model_to_camera_info(stereorig.CameraModel(K, size=(640, 480), model="pinhole"))
    assert info.distortion_model == "plumb_bob" and list(info.D) == [0.0] * 5


def test_rectified_right_camera_projection_carries_the_baseline() -> None:
    camera = stereorig.CameraModel(K, [-0.2, 0.05, 0, 0, 0], size=(640, 480))
    rect = stereorig.stereo_rectify(camera, camera, stereorig.rotation_y(0.01), [-0.12, 0.001, 0.002])
    info = camera_model_to_camera_info(rect.right_camera)
    baseline = float(np.linalg.norm([-0.12, 0.001, 0.002]))
    assert info.P[3] == pytest.approx(-info.P[0] * baseline, rel=1e-9) and info.P[0] > 0
    assert camera_model_to_camera_info(rect.left_camera).P[3] == 0.0


def test_camera_info_errors_are_typed_and_named() -> None:
    good = camera_model_to_camera_info(stereorig.CameraModel(K, [0.1, 0, 0, 0, 0], size=(640, 480)))
    cases: list[tuple[dict[str, Any], str]] = [
        ({"D": [0.1, 0, 0, 0]}, "msg.D.*5"),
        ({"distortion_model": "kannala"}, "msg.distortion_model"),
        ({"binning_x": 2}, "msg.binning_x"),
        ({"K": [1.0] * 8}, "msg.K"),
        ({"width": 0}, "msg.width"),
    ]
    for change, pattern in cases:
        msg = wire_round_trip(good)
        for key, value in change.items():
            setattr(msg, key, value)
        with pytest.raises(ValueError, match=pattern):
            camera_info_to_camera_model(msg)
    roi = wire_round_trip(good)
    roi.roi.x_offset, roi.roi.width, roi.roi.height = 10, 320, 240
    with pytest.raises(ValueError, match="msg.roi"):
        camera_info_to_camera_model(roi)
    roi.roi.x_offset, roi.roi.width, roi.roi.height = 0, 640, 480  # the full frame is fine
    assert camera_info_to_camera_model(roi).size == (640, 480)
    with pytest.raises(TypeError, match="camera"):
        camera_model_to_camera_info("left.yaml")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="P: expected a 3x4"):
        camera_model_to_camera_info(stereorig.CameraModel(K, size=(640, 480)), P=np.eye(3))


def test_import_stereorig_does_not_import_ros() -> None:
    # The child sees ROS (rospy importable, checked), yet stereorig alone must not pull it in.
    code = (
        "import sys; sys.path.append('/usr/lib/python3/dist-packages'); import stereorig; "
        "print('rospy' in sys.modules, 'stereorig.ros' in sys.modules); import rospy"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.split() == ["False", "False"]
