"""An opened, started device with its ROS channels planned from its first frame set (no ROS import here).

Both the camera node and ``stereorig record --bag`` read through it, so they publish the same topics, encodings,
camera_info and stamps (see :mod:`stereorig.ros.device_topics`).
"""

from __future__ import annotations

from typing import Any, List, Optional

import stereorig
from stereorig.ros.device_topics import FrameMessages, Warn, attach_camera_info, plan_channels
from stereorig.ros.stamps import StampMapper

STREAMS = ("depth", "color", "ir")


def parse_streams(text: str) -> List[str]:
    """ "depth,color" -> ["depth", "color"]; ValueError naming --streams otherwise."""
    names = [s.strip() for s in str(text).split(",") if s.strip()]
    bad = [n for n in names if n not in STREAMS]
    if not names or bad:
        raise ValueError(f"--streams: expected a comma-separated subset of {','.join(STREAMS)}, got {text!r}")
    return names


def default_streams(device: Any) -> List[str]:
    """Depth and colour when the device has both (Kinect-style devices cannot run colour and IR together)."""
    have = list(device.streams)
    return [s for s in ("depth", "color") if s in have] or have


class DeviceSource:
    """Opens ``uri``, starts ``streams`` and reads the first frame set, which decides the channels."""

    def __init__(
        self,
        uri: str,
        streams: Optional[List[str]] = None,
        calibration: Optional[str] = None,
        frame_id: str = "camera",
        registration: bool = False,
        clock: str = "auto",
        loop: bool = False,
        timeout: float = 5.0,
        warn: Warn = lambda message: None,
    ) -> None:
        if not (isinstance(timeout, (int, float)) and timeout > 0):
            raise ValueError(f"timeout: expected a positive number of seconds, got {timeout!r}")
        self.uri, self.timeout = uri, float(timeout)
        mapper = StampMapper(clock=clock)  # checked before the device opens
        self.device = stereorig.open(uri, loop=True) if loop else stereorig.open(uri)
        try:
            wanted = default_streams(self.device) if streams is None else streams
            missing = [s for s in wanted if s not in self.device.streams]
            if missing:
                raise ValueError(
                    f"--streams: {uri} has no {', '.join(missing)} stream (it has {', '.join(self.device.streams)})"
                )
            self.device.start(wanted, registration=registration)
            first = self.device.read(timeout=self.timeout)
            if first is None:
                raise ValueError(f"{uri}: the recording has no frames")
            self.first: Optional[Any] = first
            self.channels = plan_channels(first, frame_id, registration)
            self.is_rig = any(c.sensor == 1 for c in self.channels)
            attach_camera_info(self.channels, first, self.device, calibration, warn)
            self.messages = FrameMessages(self.channels, mapper)
        except BaseException:
            self.device.close()
            raise

    def read(self) -> Optional[Any]:
        """The next frame set; None at the end of a recording. DeviceError on a timeout or a failed device."""
        return self.device.read(timeout=self.timeout)

    def close(self) -> None:
        self.device.close()

    def __enter__(self) -> "DeviceSource":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


__all__ = ["STREAMS", "DeviceSource", "default_streams", "parse_streams"]
