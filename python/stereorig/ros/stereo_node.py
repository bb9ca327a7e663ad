"""``stereorig-ros-stereo``: a drop-in for Debian's stereo_image_proc (ROS 1), matching with stereorig's SGM.

Subscribes, in the node's namespace, ``left/image_raw``, ``left/camera_info``, ``right/image_raw``,
``right/camera_info``, synchronized by exact stamps by default, as stereo_image_proc (``~approximate_sync: true``:
approximate, slop 0.1 s), and publishes with the left input's header (the right images with the right's):
  ``left/image_rect``, ``right/image_rect``  the rectified grey images (mono8)
  ``disparity``  stereo_msgs/DisparityImage, 32FC1, stereo_image_proc's conventions (see stereorig.ros.stereo):
                 invalid = min_disparity - 1, never NaN; f, T, delta_d, min/max disparity, valid_window
  ``points2``    sensor_msgs/PointCloud2, organized, x y z rgb, NaN where no disparity, left optical frame
Each output is computed only while it has subscribers. Matcher parameters are private parameters with
stereorig.StereoSGM's defaults (``~min_disparity``, ``~num_disparities``, ``~paths``, ``~p1``, ``~p2``, ...).
Input encodings (both sides must share one): mono8, rgb8, bgr8, bayer_rggb8/bggr8/gbrg8/grbg8, mono16 and 16UC1.
As stereo_image_proc, Bayer frames are demosaiced (OpenCV's bilinear) to grey for matching and to colour for
points2. 16-bit frames (mono16, 16UC1) are matched at full depth: StereoSGM takes uint16 itself (census on the
16-bit values; its edge-aware penalty looks at the pair shifted right by the bits it uses beyond 8);
``image_rect`` is then mono16 as image_proc passes mono16 through, and points2's grey colour is the rectified
left image shifted by those same used bits (stereorig.ros.debayer.to_8bit).
"""

from __future__ import annotations

import sys
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

# Debian's ROS Python has no type information, and mypy may not see it at all (venvs): typed as Any.
import message_filters  # type: ignore[import-not-found,import-untyped,unused-ignore]
import rospy  # type: ignore[import-not-found,import-untyped,unused-ignore]
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField  # type: ignore[import-not-found,import-untyped,unused-ignore]
from stereo_msgs.msg import DisparityImage  # type: ignore[import-not-found,import-untyped,unused-ignore]

from stereorig import StereoSGM
from stereorig.ros.conversions import image_to_numpy, numpy_to_image
from stereorig.ros.debayer import BAYER, MONO16, to_8bit, to_color, to_gray, used_bits_shift
from stereorig.ros.rectify import CameraInfoRectifier
from stereorig.ros.stereo import (
    disparity_to_ros,
    point_cloud_fields,
    reprojection_matrix,
    stereo_geometry,
    valid_window,
)

INPUT_ENCODINGS = ("mono8", "rgb8", "bgr8") + BAYER + MONO16
# Private parameter -> StereoSGM keyword; absent parameters keep the matcher's own defaults.
MATCHER_PARAMETERS = (
    "min_disparity",
    "num_disparities",
    "paths",
    "p1",
    "p2",
    "p2_gradient",
    "intensity_weight",
    "intensity_truncation",
    "uniqueness",
    "lr_check",
    "subpixel",
    "speckle_size",
    "speckle_range",
    "fill",
    "num_threads",
)
# StereoSGM's sub-pixel disparities are continuous; stereo_image_proc reports OpenCV's 1/16 px steps.
DELTA_D = 1.0 / 16.0


def matcher_from_parameters() -> StereoSGM:
    kwargs = {name: rospy.get_param(f"~{name}") for name in MATCHER_PARAMETERS if rospy.has_param(f"~{name}")}
    if rospy.has_param("~census"):
        kwargs["census"] = tuple(rospy.get_param("~census"))
    return StereoSGM(**kwargs)


def _grey_for_matching(raw: npt.NDArray[Any], encoding: str) -> npt.NDArray[Any]:
    """mono8 of an 8-bit frame (demosaiced if Bayer); a 16-bit one as it is (the matcher takes uint16)."""
    return raw if encoding in MONO16 else to_gray(raw, encoding)


def _colour(rectify: Any, raw: npt.NDArray[Any], rect_gray: npt.NDArray[Any], encoding: str) -> npt.NDArray[np.uint8]:
    """points2's colour: the rectified left image as RGB, or grey for mono frames (16-bit ones reduced to 8)."""
    if encoding in MONO16:
        return to_8bit(rect_gray, used_bits_shift(rect_gray))
    if encoding == "mono8":
        return rect_gray
    # Demosaic before rectifying: remapping a mosaic would blend neighbouring colours into each other.
    colour: npt.NDArray[np.uint8] = rectify(np.ascontiguousarray(to_color(raw, encoding)))
    return colour


class Side:
    """One camera's rectification and its rectified grey output."""

    def __init__(self, name: str, queue_size: int) -> None:
        self.name = name
        self.rectifier = CameraInfoRectifier()
        self.publisher = rospy.Publisher(f"{name}/image_rect", Image, queue_size=queue_size)
        # Large receive buffers: rospy's default (64 KiB) makes big images lag behind on TCP.
        self.subscribers = [
            message_filters.Subscriber(f"{name}/image_raw", Image, queue_size=queue_size, buff_size=1 << 24),
            message_filters.Subscriber(f"{name}/camera_info", CameraInfo, queue_size=queue_size),
        ]

    def rectified_gray(self, image_msg: Image, info_msg: CameraInfo) -> tuple[npt.NDArray[Any], npt.NDArray[Any]]:
        """(raw, rectified grey: mono8, or uint16 for 16-bit input) of a frame; publishes the grey one if anyone
        listens."""
        if image_msg.encoding not in INPUT_ENCODINGS:
            raise ValueError(
                f"{self.name}/image_raw.encoding: expected one of {INPUT_ENCODINGS}, got {image_msg.encoding!r}"
            )
        self.rectifier.update(info_msg)
        raw = image_to_numpy(image_msg)
        gray = self.rectifier.rectify(_grey_for_matching(raw, image_msg.encoding))
        if self.publisher.get_num_connections() > 0:
            encoding = "mono16" if gray.dtype == np.uint16 else "mono8"
            self.publisher.publish(numpy_to_image(gray, encoding, header=image_msg.header))
        return raw, gray


class StereoNode:
    def __init__(self, matcher: StereoSGM, approximate_sync: bool = False, queue_size: int = 5) -> None:
        self._matcher = matcher
        self._left, self._right = Side("left", queue_size), Side("right", queue_size)
        self._pub_disparity = rospy.Publisher("disparity", DisparityImage, queue_size=queue_size)
        self._pub_points = rospy.Publisher("points2", PointCloud2, queue_size=queue_size)
        inputs = self._left.subscribers + self._right.subscribers
        if approximate_sync:
            self._sync = message_filters.ApproximateTimeSynchronizer(inputs, queue_size, slop=0.1)
        else:
            self._sync = message_filters.TimeSynchronizer(inputs, queue_size)
        self._sync.registerCallback(self._on_frames)

    def _on_frames(self, left_image: Image, left_info: CameraInfo, right_image: Image, right_info: CameraInfo) -> None:
        try:
            self._process(left_image, left_info, right_image, right_info)
        except (ValueError, TypeError) as error:  # bad input must not kill the node; say why, not too often
            rospy.logerr_throttle(5.0, f"stereorig-ros-stereo: dropping frames: {error}")

    def _process(self, left_image: Image, left_info: CameraInfo, right_image: Image, right_info: CameraInfo) -> None:
        raw_left, gray_left = self._left.rectified_gray(left_image, left_info)
        _, gray_right = self._right.rectified_gray(right_image, right_info)
        want_disparity = self._pub_disparity.get_num_connections() > 0
        want_points = self._pub_points.get_num_connections() > 0
        if not (want_disparity or want_points):
            return
        if gray_left.shape != gray_right.shape:
            raise ValueError(
                f"right/image_raw: size {gray_right.shape[::-1]} differs from the left's {gray_left.shape[::-1]}"
            )
        if gray_left.dtype != gray_right.dtype:  # the matcher compares intensities: one depth for both
            raise ValueError(
                f"right/image_raw.encoding: {right_image.encoding!r} has another bit depth than the "
                f"left's {left_image.encoding!r}"
            )
        f, baseline, cx_offset = stereo_geometry(left_info.P, right_info.P)
        disparity = self._matcher.compute(gray_left, gray_right)
        disparity -= np.float32(cx_offset)  # NaN stays NaN
        if want_disparity:
            self._pub_disparity.publish(self._disparity_msg(disparity, cx_offset, f, baseline, left_image.header))
        if want_points:
            colour = _colour(self._left.rectifier.rectify, raw_left, gray_left, left_image.encoding)
            self._pub_points.publish(self._points_msg(disparity, colour, left_info, right_info, left_image.header))

    def _disparity_msg(
        self, disparity: npt.NDArray[np.float32], cx_offset: float, f: float, baseline: float, header: Any
    ) -> DisparityImage:
        msg = DisparityImage()
        msg.header = header
        low = self._matcher.min_disparity
        msg.image = numpy_to_image(disparity_to_ros(disparity, low, cx_offset), "32FC1", header=header)
        msg.f, msg.T, msg.delta_d = f, baseline, DELTA_D
        msg.min_disparity = float(low)
        msg.max_disparity = float(low + self._matcher.num_disparities - 1)
        x, y, width, height = valid_window(disparity)
        msg.valid_window.x_offset, msg.valid_window.y_offset = x, y
        msg.valid_window.width, msg.valid_window.height = width, height
        return msg

    @staticmethod
    def _points_msg(
        disparity: npt.NDArray[np.float32],
        colour: npt.NDArray[np.uint8],
        left_info: CameraInfo,
        right_info: CameraInfo,
        header: Any,
    ) -> PointCloud2:
        fields = point_cloud_fields(disparity, reprojection_matrix(left_info.P, right_info.P), colour)
        msg = PointCloud2()
        msg.header = header
        msg.fields = [
            PointField(name=name, offset=offset, datatype=PointField.FLOAT32, count=1)
            for name, offset in fields.pop("fields")
        ]
        for key, value in fields.items():
            setattr(msg, key, value)
        return msg


def main(argv: Optional[Sequence[str]] = None) -> None:
    args = list(sys.argv if argv is None else argv)
    rospy.init_node("stereorig_stereo", argv=args)
    StereoNode(
        matcher_from_parameters(),
        approximate_sync=bool(rospy.get_param("~approximate_sync", False)),
        queue_size=int(rospy.get_param("~queue_size", 5)),
    )
    rospy.spin()


if __name__ == "__main__":
    main()
