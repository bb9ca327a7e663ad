"""stereorig.ros.undistort_node.PixelImage: the same bytes on the wire as genpy's Image, for every encoding."""

from __future__ import annotations

import io
import zlib

import numpy as np
import pytest
import rospy
from rospy.msg import serialize_message  # what rospy.Publisher.publish writes to each connection
from sensor_msgs.msg import Image  # on the path from conftest

from stereorig.ros import ENCODINGS, image_to_numpy, numpy_to_image
from stereorig.ros.undistort_node import PixelImage, pixel_image


def wire(msg: Image, seq: int = 7) -> bytes:
    buff = io.BytesIO()
    serialize_message(buff, seq, msg)
    return buff.getvalue()


@pytest.mark.parametrize("encoding", sorted(ENCODINGS))
def test_same_wire_bytes_as_genpy(encoding: str) -> None:
    dtype, channels = ENCODINGS[encoding]
    rng = np.random.default_rng(zlib.crc32(encoding.encode()))
    shape = (6, 9) if channels == 1 else (6, 9, channels)
    array = (rng.normal(size=shape) * 1000).astype(dtype)
    header = numpy_to_image(array, encoding).header
    header.stamp, header.frame_id = rospy.Time(12, 345), "cam_optical"
    ours = pixel_image(array, encoding, header)
    expected = wire(numpy_to_image(array, encoding, header=header))
    assert wire(ours) == expected
    assert wire(ours) == expected  # again: serializing leaves the message as it was
    decoded = Image().deserialize(expected[4:])
    np.testing.assert_array_equal(image_to_numpy(decoded), array)
    assert isinstance(ours, Image) and ours._md5sum == Image._md5sum and ours._type == "sensor_msgs/Image"


def test_a_strided_array_is_packed_first() -> None:
    array = np.arange(8 * 10, dtype=np.uint8).reshape(8, 10)[::2, 1::3]  # neither rows nor pixels contiguous
    header = numpy_to_image(array, "mono8").header
    assert wire(pixel_image(array, "mono8", header)) == wire(numpy_to_image(array, "mono8", header=header))


def test_bytes_data_still_serializes_as_genpy() -> None:
    array = np.full((2, 3), 9, np.uint8)
    msg = PixelImage()
    for key in ("height", "width", "encoding", "step", "data"):
        setattr(msg, key, getattr(numpy_to_image(array, "mono8"), key))
    assert wire(msg) == wire(numpy_to_image(array, "mono8", header=msg.header))


def test_bad_arrays_are_typed_errors() -> None:
    header = numpy_to_image(np.zeros((2, 2), np.uint8), "mono8").header
    with pytest.raises(TypeError, match="dtype"):
        pixel_image(np.zeros((2, 2), np.float32), "mono8", header)
    with pytest.raises(ValueError, match="shape"):
        pixel_image(np.zeros((2, 2), np.uint8), "rgb8", header)
