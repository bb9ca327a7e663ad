"""``stereorig-ros-camera URI``: any stereorig device as a ROS 1 camera driver.

    stereorig-ros-camera URI [--calibration FILE_OR_DIR] [--frame-id BASE] [--streams depth,color,ir]
                             [--registration] [--wait-subscribers] [--loop] [--clock auto|device|host]

Publishes ``image_raw`` and ``camera_info`` per camera in the node's namespace, with the ROS drivers' topic
names (``image_raw``; ``rgb/``, ``depth/``, ``ir/``; ``left/``, ``right/``), encodings and frame ids, as
described in :mod:`stereorig.ros.device_topics`. The same private parameters are read when the options are not
given: ``~calibration`` (``~camera_info_url``, ``file://`` or a plain path), ``~frame_id``, ``~streams``,
``~registration``, ``~clock``.

camera_info comes from ``--calibration`` (a file for a one-camera device or a two-camera rig file; a folder with
``<namespace>.yaml`` or ``<stream>.yaml`` per camera, e.g. ``stereorig stereo-calibrate``'s left.yaml/right.yaml);
a camera it does not cover uses the device's own intrinsics, else an all-zero uncalibrated CameraInfo with a
warning. A calibration whose image size differs from the frames' is an error.

Header stamps map device time to ROS time (:mod:`stereorig.ros.stamps`): the device's own intervals, the
lowest-latency offset, strictly increasing per topic. A rig's right image carries the left image's stamp.

``--wait-subscribers`` holds the first frame set until every topic has a subscriber (replaying a
recording into a pipeline without losing its first frames). The node exits 0 at the end of a recording (loop
it with ``--loop`` or ``loop=1`` in the URI) and 1 with the reason on a device error.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

# Debian's ROS Python has no type information, and mypy may not see it at all (venvs): typed as Any.
import rospy  # type: ignore[import-not-found,import-untyped,unused-ignore]
from sensor_msgs.msg import CameraInfo, Image  # type: ignore[import-not-found,import-untyped,unused-ignore]

import stereorig
from stereorig.ros.device_source import DeviceSource, parse_streams
from stereorig.ros.stamps import CLOCKS


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="stereorig-ros-camera", description="Publishes a stereorig device on ROS 1.")
    p.add_argument(
        "uri", metavar="URI", help="device URI: openni2://, freenect://0, v4l2://..., stereo://..., playback:///DIR"
    )
    p.add_argument("--calibration", metavar="FILE_OR_DIR", help="camera_info source (default ~calibration)")
    p.add_argument("--frame-id", metavar="BASE", help="tf frame base name (default ~frame_id or 'camera')")
    p.add_argument("--streams", type=parse_streams, metavar="LIST", help="comma-separated streams to start")
    p.add_argument("--registration", action="store_true", default=None, help="depth registered to colour")
    p.add_argument("--wait-subscribers", action="store_true", help="hold the first frames until subscribed")
    p.add_argument("--loop", action="store_true", help="replay a recording forever")
    p.add_argument("--clock", choices=CLOCKS, help="device clock: auto, device, or host CLOCK_MONOTONIC")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S", help="seconds to wait for each frame set")
    p.add_argument(
        "--queue-size", type=int, default=None, metavar="N", help="publisher queues (default ~queue_size or 30)"
    )
    return p.parse_args(argv)


def _param(value: Any, name: str, default: Any) -> Any:
    """The command-line value, else the private parameter, else the default."""
    return value if value is not None else rospy.get_param(f"~{name}", default)


def _calibration_param(value: Optional[str]) -> Optional[str]:
    url = value if value is not None else rospy.get_param("~calibration", rospy.get_param("~camera_info_url", ""))
    url = str(url)
    return (url[len("file://") :] if url.startswith("file://") else url) or None


class CameraNode:
    def __init__(self, source: DeviceSource, wait_subscribers: bool, queue_size: int = 30) -> None:
        # queue_size: rospy drops what does not fit; 30 (about a second) holds the device's own queue (16 sets),
        # which arrives in one burst after --wait-subscribers.
        self._source = source
        self._publishers: Dict[str, Any] = {}
        for channel in source.channels:
            for leaf, kind in (("image_raw", Image), ("camera_info", CameraInfo)):
                topic = channel.topic(leaf)
                self._publishers[topic] = rospy.Publisher(topic, kind, queue_size=queue_size)
        if wait_subscribers:
            while not rospy.is_shutdown() and any(p.get_num_connections() == 0 for p in self._publishers.values()):
                time.sleep(0.02)

    def publish(self, frames: Any) -> None:
        ros_minus_host = rospy.get_rostime().to_sec() - time.monotonic()
        for topic, msg, _ in self._source.messages.build(frames, ros_minus_host):
            self._publishers[topic].publish(msg)
        skew = getattr(frames, "skew", 0.0)
        if abs(skew) > 0.0 and self._source.is_rig:
            rospy.logdebug_throttle(
                5.0, f"stereorig-ros-camera: right - left skew {skew * 1e3:.2f} ms (both published with the left stamp)"
            )

    def run(self) -> int:
        frames = self._source.first
        while frames is not None and not rospy.is_shutdown():
            self.publish(frames)
            frames = self._source.read()
        if frames is None:
            rospy.loginfo(
                f"stereorig-ros-camera: {self._source.uri}: end of the recording "
                f"({self._source.device.stats.frame_sets} frame sets)"
            )
        return 0


def main(argv: Optional[Sequence[str]] = None) -> None:
    args_in = list(sys.argv if argv is None else argv)
    rospy.init_node("stereorig_camera", argv=args_in)
    args = parse_args(rospy.myargv(argv=args_in)[1:])
    streams: Optional[List[str]] = args.streams
    if streams is None and rospy.has_param("~streams"):
        streams = parse_streams(str(rospy.get_param("~streams")))
    try:
        with DeviceSource(
            args.uri,
            streams=streams,
            calibration=_calibration_param(args.calibration),
            frame_id=str(_param(args.frame_id, "frame_id", "camera")),
            registration=bool(_param(args.registration, "registration", False)),
            clock=str(_param(args.clock, "clock", "auto")),
            loop=args.loop,
            timeout=args.timeout,
            warn=rospy.logwarn,
        ) as source:
            queue_size = int(_param(args.queue_size, "queue_size", 30))
            if queue_size < 1:
                raise ValueError(f"--queue-size: expected at least 1, got {queue_size}")
            status = CameraNode(source, args.wait_subscribers, queue_size).run()
    except KeyboardInterrupt:  # rospy's SIGINT handler shuts down, then chains to Python's, which raises this
        status = 0
    except (stereorig.DeviceError, ValueError, TypeError) as error:
        rospy.logfatal(f"stereorig-ros-camera: {error}")
        sys.stderr.write(f"stereorig-ros-camera: error: {error}\n")
        sys.exit(1)
    sys.exit(status)


if __name__ == "__main__":
    main()
