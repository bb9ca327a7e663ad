"""Frame sets into a ROS 1 bag (``stereorig record URI --bag FILE``), with the camera node's topics and stamps.

Topics are the node's (:mod:`stereorig.ros.device_topics`) under ``namespace`` (default ``/camera``, as
openni2_launch), each message's bag time is its header stamp (``rosbag play`` then replays the device's pacing).
The stamps use the wall clock as ROS time, as a node without simulated time would.
"""

from __future__ import annotations

import os
import time
from typing import Any

from stereorig._core import check_writable_path
from stereorig.ros.bag import import_rosbag
from stereorig.ros.device_source import DeviceSource
from stereorig.ros.device_topics import stamp_of


class BagWriter:
    """Writes the frame sets of a DeviceSource to ``path``.

    As ``rosbag record`` does, the bag is written as ``path.active`` and renamed to ``path`` when it is closed:
    an existing ``path`` stays as it was until the new bag is complete, and a recording that was killed is left as
    ``path.active`` (``rosbag reindex`` recovers it)."""

    def __init__(self, path: str, source: DeviceSource, namespace: str = "/camera") -> None:
        if not isinstance(namespace, str):
            raise TypeError(f"namespace: expected a str, got {type(namespace).__name__}")
        rosbag = import_rosbag()
        check_writable_path(path, "--bag")
        self._source = source
        self._prefix = "/" + namespace.strip("/") if namespace.strip("/") else ""
        self.path = path
        self._active = path + ".active"
        self._bag = rosbag.Bag(self._active, "w")
        self.messages = 0

    def write(self, frames: Any) -> None:
        ros_minus_host = time.time() - time.monotonic()
        for topic, msg, stamp_ns in self._source.messages.build(frames, ros_minus_host):
            self._bag.write(f"{self._prefix}/{topic}", msg, t=stamp_of(stamp_ns))
            self.messages += 1

    def close(self) -> None:
        self._bag.close()  # writes the index
        with open(self._active, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(self._active, self.path)


__all__ = ["BagWriter", "import_rosbag"]
