"""A stereorig device's frames as ROS messages: which topics, which encodings, which camera_info, which stamps.

Shared by the camera node (``stereorig-ros-camera``) and ``stereorig record --bag`` so that both publish the
same thing. Topic names follow the ROS 1 drivers', relative to the node's namespace (or the bag's prefix):

  one colour or IR stream       ``image_raw``, ``camera_info``                               (usb_cam)
  a depth camera's streams      ``rgb/``, ``depth/``, ``ir/`` + ``image_raw``, ``camera_info`` (openni2_camera)
                                (``depth_registered/`` when depth is registered to the colour camera)
  a stereo rig                  ``left/``, ``right/`` + ``image_raw``, ``camera_info``; with several streams
                                per camera ``left/rgb/``, ``left/ir/``... (stereo_image_proc's inputs)

Encodings: rgb888 -> rgb8, gray8 -> mono8, gray16 -> mono16, depth in mm -> 16UC1 (REP 118), depth in 100 um ->
32FC1 metres with NaN for no measurement (REP 118), Bayer -> bayer_*8. Frame ids are ``BASE_optical_frame``
for a one-camera device and ``BASE_<namespace>_optical_frame`` otherwise (``camera_rgb_optical_frame``...);
registered depth is in the colour camera's frame, with its camera_info.

Stamps come from one :class:`StampMapper` per device clock, fed by one stream of sensor 0 (a rig's right camera
may have its own clock, and a device's streams may stamp one instant a little apart). A rig pair gets the *left* frame's
stamp on both sides, since stereo_image_proc pairs by
exact stamps; the pair's skew (``FrameSet.skew``) is the caller's to report. Other frames are stamped from their
own device time, so depth and colour of one instant share a stamp.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import stereorig
from stereorig import CameraModel
from stereorig.ros.conversions import camera_model_to_camera_info, numpy_to_image
from stereorig.ros.stamps import MonotonicStamps, StampMapper

STREAM_NAMESPACES = {"color": "rgb", "depth": "depth", "ir": "ir"}
BAYER = {f"bayer_{p}": f"bayer_{p}8" for p in ("rggb", "bggr", "gbrg", "grbg")}
Warn = Callable[[str], None]


def image_of(frame: Any) -> Tuple[npt.NDArray[Any], str]:
    """(array, ROS encoding) of a frame; ValueError for formats ROS images do not carry (JPEG, raw disparity)."""
    fmt, data = frame.format, frame.data
    if fmt == "depth_1mm":
        return data, "16UC1"
    if fmt == "depth_100um":
        metres = data.astype(np.float32) * np.float32(1e-4)
        metres[data == 0] = np.nan
        return metres, "32FC1"
    if fmt == "gray8":
        return data, "mono8"
    if fmt == "gray16":
        return data, "mono16"
    if fmt in BAYER:
        return data, BAYER[fmt]
    if data.dtype == np.uint8 and data.ndim == 3 and data.shape[2] == 3:  # rgb888, and 4:2:2 the backend converted
        return data, "rgb8"
    raise ValueError(
        f"{frame.stream} stream: pixel format {fmt!r} has no ROS image encoding "
        f"(start the stream in an rgb888, gray or depth_1mm mode)"
    )


@dataclass
class Channel:
    """One published camera: a stream of one sensor, its topics, frame id and CameraInfo template."""

    stream: str
    sensor: int
    namespace: str
    frame_id: str
    info: Any = None  # sensor_msgs/CameraInfo, header filled per frame
    stamps: MonotonicStamps = field(default_factory=MonotonicStamps)

    def topic(self, leaf: str) -> str:
        return f"{self.namespace}/{leaf}" if self.namespace else leaf


def plan_channels(frames: Any, frame_id: str = "camera", registered: bool = False) -> List[Channel]:
    """The channels of a device, from its first frame set (a rig shows itself by sensor-1 frames)."""
    if not isinstance(frame_id, str) or not frame_id:
        raise ValueError(f"frame_id: expected a non-empty tf frame name, got {frame_id!r}")
    keys = [(f.stream, int(f.sensor)) for f in frames]
    rig = any(sensor == 1 for _, sensor in keys)
    streams = sorted({s for s, _ in keys}, key=list(STREAM_NAMESPACES).index)
    channels = []
    for stream, sensor in sorted(keys, key=lambda k: (k[1], streams.index(k[0]))):
        ns = STREAM_NAMESPACES[stream]
        if stream == "depth" and registered:
            ns = "depth_registered"
        if rig:
            side = "left" if sensor == 0 else "right" if sensor == 1 else f"camera{sensor}"
            ns = side if len(streams) == 1 else f"{side}/{ns}"
        elif len(streams) == 1 and stream != "depth":
            ns = ""
        tf_part = ns.replace("depth_registered", "rgb").replace("/", "_")  # registered depth: the colour frame
        channels.append(
            Channel(
                stream, sensor, ns, f"{frame_id}_{tf_part}_optical_frame" if tf_part else f"{frame_id}_optical_frame"
            )
        )
    return channels


def _calibration_file(path: str, channel: Channel, channels: Sequence[Channel]) -> Tuple[Optional[str], int]:
    """(file, camera index in it) calibrating ``channel``, or (None, 0) when the folder has none for it."""
    if os.path.isdir(path):
        names = [channel.namespace.replace("/", "_") + ".yaml"] if channel.namespace else []
        names.append(f"{channel.stream}.yaml" if channel.sensor == 0 else f"{channel.stream}_{channel.sensor}.yaml")
        for name in names:
            if os.path.isfile(os.path.join(path, name)):
                return os.path.join(path, name), 0
        return None, 0
    if not os.path.isfile(path):
        raise ValueError(f"calibration: {path}: no such file or folder")
    cameras = {(c.stream, c.sensor) for c in channels if not c.namespace.endswith("depth_registered")}
    if len(cameras) == 1:
        return path, 0
    if len({s for s, _ in cameras}) == 1:  # a rig of one stream: the file's cameras 0 and 1 (stereo.yml, Kalibr)
        return path, channel.sensor
    raise ValueError(
        f"calibration: {path} is one file but the device publishes {len(cameras)} cameras; "
        f"give a folder with one <namespace>.yaml per camera ({', '.join(c.namespace for c in channels)})"
    )


def _uncalibrated_info(width: int, height: int) -> Any:
    """As ROS drivers publish an uncalibrated camera: the size, everything else zero."""
    info = camera_model_to_camera_info(CameraModel(np.eye(3), size=(width, height), model="pinhole"))
    info.K, info.R, info.P, info.D, info.distortion_model = [0.0] * 9, [0.0] * 9, [0.0] * 12, [], ""
    return info


def attach_camera_info(
    channels: Sequence[Channel], frames: Any, device: Any, calibration: Optional[str], warn: Warn
) -> None:
    """Each channel's CameraInfo: the calibration file's (size checked), else the device's, else uncalibrated."""
    sizes = {(f.stream, int(f.sensor)): (int(f.width), int(f.height)) for f in frames}
    by_key = {(c.stream, c.sensor): c for c in channels}
    for channel in channels:
        if channel.namespace.endswith("depth_registered") and ("color", channel.sensor) in by_key:
            continue  # filled from the colour channel below
        width, height = sizes[(channel.stream, channel.sensor)]
        camera = None
        if calibration is not None:
            path, index = _calibration_file(calibration, channel, channels)
            if path is not None:
                camera = stereorig.load_camera(path, index)
                if camera.size != (width, height):
                    raise ValueError(
                        f"calibration: {path} is for {camera.width}x{camera.height} images but the "
                        f"{channel.topic('image_raw')} frames are {width}x{height}"
                    )
        if camera is None and channel.sensor == 0:
            try:
                camera = device.intrinsics(channel.stream)
            except stereorig.DeviceError as error:
                warn(f"{channel.topic('camera_info')}: no calibration ({error})")
            if camera is not None and camera.size != (width, height):
                warn(
                    f"{channel.topic('camera_info')}: the device's intrinsics are for {camera.width}x"
                    f"{camera.height}, not {width}x{height}: published uncalibrated"
                )
                camera = None
        if camera is None:
            warn(f"{channel.topic('camera_info')}: uncalibrated (all-zero K, D, R, P)")
            channel.info = _uncalibrated_info(width, height)
        else:
            channel.info = camera_model_to_camera_info(camera)
        channel.info.header.frame_id = channel.frame_id
    for channel in channels:
        if channel.info is None:  # registered depth: the colour camera's model and frame
            colour = by_key[("color", channel.sensor)]
            channel.info, channel.frame_id = colour.info, colour.frame_id


def stamp_of(stamp_ns: int) -> Any:
    import genpy  # type: ignore[import-not-found,import-untyped,unused-ignore]  # ROS 1's Time, imported late

    return genpy.Time(stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000)


class FrameMessages:
    """Frame sets -> (topic, message, stamp ns) for every channel's image_raw and camera_info."""

    def __init__(self, channels: Sequence[Channel], mapper: Optional[StampMapper] = None) -> None:
        self.channels = list(channels)
        self.mapper = mapper or StampMapper()
        self._by_key: Dict[Tuple[str, int], Channel] = {(c.stream, c.sensor): c for c in self.channels}
        self.reference_stream = next((c.stream for c in self.channels if c.sensor == 0), self.channels[0].stream)

    def build(self, frames: Any, ros_minus_host: float) -> List[Tuple[str, Any, int]]:
        """The messages of one frame set; ``ros_minus_host`` = ROS clock minus CLOCK_MONOTONIC, sampled now."""
        own = [f for f in frames if int(f.sensor) == 0]
        # One stream feeds the clock: a device's streams may stamp one instant slightly apart, and the mapper
        # must see its device time only move forward (a step back means the clock restarted).
        reference = next((f for f in own if f.stream == self.reference_stream), None)
        if reference is None and self.mapper.offset_ns is None and own:
            reference = own[0]
        if reference is not None:
            self.mapper.update(reference.timestamp, reference.host_time, ros_minus_host)
        left = {f.stream: f for f in own}
        out = []
        for frame in frames:
            channel = self._by_key.get((frame.stream, int(frame.sensor)))
            if channel is None:
                raise ValueError(
                    f"frame set: a {frame.stream} frame of sensor {frame.sensor} that the first set "
                    f"did not have (the device changed its streams)"
                )
            reference = left.get(frame.stream, frame)  # a rig pair: the left frame's stamp on both sides
            stamp_ns = channel.stamps.next(self.mapper.to_ros_ns(reference.timestamp))
            stamp = stamp_of(stamp_ns)
            array, encoding = image_of(frame)
            info = channel.info
            info.header.stamp = stamp
            image = numpy_to_image(array, encoding)
            image.header.stamp, image.header.frame_id = stamp, channel.frame_id
            out.append((channel.topic("image_raw"), image, stamp_ns))
            out.append((channel.topic("camera_info"), _copy_info(info), stamp_ns))
        return out


def _copy_info(info: Any) -> Any:
    """A CameraInfo of its own (a bag keeps every message; a shared template would change under it)."""
    copy = type(info)()
    for slot in info.__slots__:
        setattr(copy, slot, getattr(info, slot))
    header = type(info.header)()
    header.stamp, header.frame_id = info.header.stamp, info.header.frame_id
    copy.header = header
    return copy


__all__ = ["Channel", "FrameMessages", "attach_camera_info", "image_of", "plan_channels", "stamp_of"]
