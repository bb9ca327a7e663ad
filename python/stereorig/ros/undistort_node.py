"""``stereorig-ros-undistort``: a drop-in for image_proc's rectify step (ROS 1).

Subscribes ``image_raw`` and ``camera_info`` (exact-time synchronized) in the node's namespace and
publishes, with the input's header:
  ``image_rect``        the rectified image, same encoding as the input (image_proc's ``image_rect_color``);
                        Bayer frames (bayer_rggb8, ...) are demosaiced first and published as bgr8, as
                        image_proc's debayer step makes them
  ``image_rect_gray``   the rectified grey image (image_proc's ``image_rect``): mono8 for mono8/rgb8/bgr8/bayer_*,
                        mono16 for mono16 as image_proc passes mono images through; not published for
                        16UC1/32FC1, which are rectified into ``image_rect`` only
  ``camera_info_rect``  the rectified camera: K = P[:3, :3], no distortion, R = I, the same P
Each image is computed only while it has subscribers.
"""

from __future__ import annotations

import ctypes
import struct
import sys
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

# Debian's ROS Python has no type information, and mypy may not see it at all (venvs): typed as Any.
import rospy  # type: ignore[import-not-found,import-untyped,unused-ignore]
from sensor_msgs.msg import CameraInfo, Image  # type: ignore[import-not-found,import-untyped,unused-ignore]

from stereorig import CameraModel
from stereorig.ros.conversions import camera_model_to_camera_info, image_fields, image_to_numpy
from stereorig.ros.debayer import BAYER, to_color
from stereorig.ros.rectify import GRAY_SOURCES, RECTIFIABLE, CameraInfoRectifier, to_gray
from stereorig.ros.sync import ExactTimeSynchronizer


class PixelImage(Image):  # type: ignore[misc]  # Image is Any to mypy (see above)
    """A sensor_msgs/Image whose ``data`` is a packed numpy array (``image_fields(..., copy=False)``), written to the
    wire straight from its buffer. genpy's serializer takes uint8[] only as bytes, which cost two more copies of
    every frame (tobytes, then struct.pack). The same type and md5sum: subscribers get the very same message.
    (No ``__slots__`` of its own: genpy reads the fields' names from ``self.__slots__``.)"""

    data: Any  # bytes, as genpy's, or the packed array

    def serialize(self, buff: Any) -> None:
        pixels = self.data
        if isinstance(pixels, (bytes, bytearray)):
            super().serialize(buff)
            return
        self.data = b""
        try:
            super().serialize(buff)  # every field, ``data`` (the last one) as its length 0 alone
        finally:
            self.data = pixels
        view = memoryview(pixels).cast("B")
        buff.seek(buff.tell() - 4)
        buff.write(struct.pack("<I", len(view)))
        buff.write(view)


def pixel_image(array: npt.NDArray[Any], encoding: str, header: Any) -> PixelImage:
    """A PixelImage of ``array``: what numpy_to_image makes, validated the same way, without copying the pixels."""
    msg = PixelImage()
    for key, value in image_fields(array, encoding, copy=False).items():
        setattr(msg, key, value)
    msg.header = header
    return msg


def rectified_camera(camera: CameraModel) -> CameraModel:
    """The camera the rectified image is seen with: P's intrinsics, no distortion, the same P."""
    return CameraModel(camera.P[:, :3], size=camera.size, model="pinhole", P=camera.P)


class UndistortNode:
    def __init__(self, queue_size: int = 5) -> None:
        self._rectifier = CameraInfoRectifier()
        self._rect_info: Optional[CameraInfo] = None
        # tcp_nodelay: a frame leaves whole as soon as it is published; Nagle would hold back its last partial
        # segment until the previous ones are acknowledged, and batching buys nothing on messages this large.
        self._pub_rect = rospy.Publisher("image_rect", Image, queue_size=queue_size, tcp_nodelay=True)
        self._pub_gray = rospy.Publisher("image_rect_gray", Image, queue_size=queue_size, tcp_nodelay=True)
        self._pub_info = rospy.Publisher("camera_info_rect", CameraInfo, queue_size=queue_size, tcp_nodelay=True)
        # message_filters.TimeSynchronizer's semantics (exact stamps, bounded queues) for less per message.
        self._sync = ExactTimeSynchronizer(2, queue_size, self._on_frame)
        # Large receive buffers: rospy's default (64 KiB) makes big images lag behind on TCP. tcp_nodelay: the
        # publisher sends each message as soon as it is written instead of holding back its last partial
        # segment (Nagle) until the previous ones are acknowledged; a latency cost on every frame otherwise.
        self._subscribers = [
            rospy.Subscriber(
                "image_raw", Image, self._sync.input(0), queue_size=queue_size, buff_size=1 << 24, tcp_nodelay=True
            ),
            rospy.Subscriber("camera_info", CameraInfo, self._sync.input(1), queue_size=queue_size, tcp_nodelay=True),
        ]

    def _on_frame(self, image_msg: Image, info_msg: CameraInfo) -> None:
        try:
            self._process(image_msg, info_msg)
        except (ValueError, TypeError) as error:  # bad input must not kill the node; say why, not too often
            rospy.logerr_throttle(5.0, f"stereorig-ros-undistort: dropping frame: {error}")

    def _process(self, image_msg: Image, info_msg: CameraInfo) -> None:
        encoding = image_msg.encoding
        if encoding not in RECTIFIABLE:
            raise ValueError(f"image_raw.encoding: expected one of {RECTIFIABLE}, got {encoding!r}")
        if self._rectifier.update(info_msg):
            assert self._rectifier.camera is not None
            self._rect_info = camera_model_to_camera_info(rectified_camera(self._rectifier.camera))
        raw = image_to_numpy(image_msg)
        # Like image_proc, only outputs somebody listens to are computed; a mono image is its own grey one,
        # so it is rectified once for both.
        rect = None
        if self._pub_rect.get_num_connections() > 0:
            if encoding in BAYER:  # remapping the mosaic itself would blend neighbouring colours into each other
                bgr = np.ascontiguousarray(to_color(raw, encoding)[..., ::-1])
                self._pub_rect.publish(pixel_image(self._rectifier.rectify(bgr), "bgr8", image_msg.header))
            else:
                rect = self._rectifier.rectify(raw)
                self._pub_rect.publish(pixel_image(rect, encoding, image_msg.header))
        if encoding in GRAY_SOURCES and self._pub_gray.get_num_connections() > 0:
            mono = encoding in ("mono8", "mono16")
            gray = rect if mono and rect is not None else self._rectifier.rectify(to_gray(raw, encoding))
            gray_encoding = "mono16" if gray.dtype == np.uint16 else "mono8"
            self._pub_gray.publish(pixel_image(gray, gray_encoding, image_msg.header))
        assert self._rect_info is not None
        self._rect_info.header = info_msg.header
        self._pub_info.publish(self._rect_info)


# glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3


def keep_frame_buffers_in_heap() -> bool:
    """Makes glibc serve the per-frame buffers (rospy's 16 MiB socket reads, images, serialized messages) from
    its heap instead of fresh mmap()s. By default every allocation above its mmap threshold, which only ever
    rises to the size of a freed block (a shrunk 16 MiB read: a few 100 KiB), is mapped anew, and each of its
    pages faults in again: about 0.2 ms per received VGA frame. The heap then keeps up to 64 MiB of freed memory.
    False where the C library has no mallopt (not glibc) or refuses the values; the node works the same, slower."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except AttributeError:
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    # 32 MiB is the largest mmap threshold glibc accepts; trimming only beyond 64 MiB free at the heap's top.
    return bool(mallopt(_M_MMAP_THRESHOLD, 32 << 20)) and bool(mallopt(_M_TRIM_THRESHOLD, 64 << 20))


def main(argv: Optional[Sequence[str]] = None) -> None:
    args = list(sys.argv if argv is None else argv)
    keep_frame_buffers_in_heap()
    rospy.init_node("stereorig_undistort", argv=args)
    UndistortNode(queue_size=int(rospy.get_param("~queue_size", 5)))
    rospy.spin()


if __name__ == "__main__":
    main()
