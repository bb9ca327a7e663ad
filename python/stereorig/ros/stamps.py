"""Device time -> ROS time for header stamps (pure Python: no ROS import, unit-tested without ROS).

A frame carries its device timestamp ``t_dev`` (the camera's clock, seconds) and ``t_host``, the host's
CLOCK_MONOTONIC when it arrived. ROS wants stamps on the ROS clock, so each frame gives one sample of the
offset between the clocks:

    sample = (t_host + (ros_now - monotonic_now)) - t_dev  =  true offset + transfer latency >= true offset

Latency is never negative, so the *minimum* sample over a sliding window (``window`` seconds of host time) is
the lowest-latency frame's estimate: it does not follow arrival jitter, and as old samples leave the window it
follows drift between the two clocks. The stamp is ``t_dev + offset``: differences between stamps are the
device's own differences, not the host's arrival jitter.

The applied offset moves towards that minimum at most ``slew`` seconds per second of device time (default
1e-3: intervals between stamps stay within 0.1 % of the device's), so a new lowest-latency sample never makes
the stamps step; a difference over ``max_step`` seconds (the device clock restarted, a replayed recording
looped, the ROS clock was set) is taken at once and the window restarts. The device clock going backwards also
restarts it. An offset that grows (the ROS clock set forward) can only show once the window has forgotten the
older, lower samples: up to ``window`` seconds later. Per-stream strict monotonicity is :class:`MonotonicStamps`'
job. The estimate assumes the device clock runs at about the host's rate; a recording replayed faster than
real time (``speed=0``) does not, and its stamps bunch up (still strictly increasing).

When the device clock *is* the host's CLOCK_MONOTONIC (V4L2 kernel stamps, a ``stereo://`` rig on the host
clock), the sample is just ``ros_now - monotonic_now``: no latency is estimated, the stamps are the capture
instants. ``clock="auto"`` takes that case when the first frame's device time is within ``HOST_CLOCK_MATCH``
seconds before its arrival; ``clock="device"`` or ``"host"`` forces either.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Deque, Optional, Tuple

CLOCKS = ("auto", "device", "host")
HOST_CLOCK_MATCH = 1.0  # s: a device stamp this close before arrival is taken for CLOCK_MONOTONIC


def seconds_to_ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


class StampMapper:
    """One device clock's offset to the ROS clock (see the module docstring)."""

    def __init__(self, window: float = 10.0, slew: float = 1e-3, max_step: float = 0.1, clock: str = "auto") -> None:
        for name, value in (("window", window), ("max_step", max_step)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a positive number of seconds, got {value!r}")
        if not (isinstance(slew, (int, float)) and math.isfinite(slew) and slew >= 0):
            raise ValueError(f"slew: expected a non-negative rate (s/s), got {slew!r}")
        if clock not in CLOCKS:
            raise ValueError(f"clock: expected one of {', '.join(CLOCKS)}, got {clock!r}")
        self.window, self.slew, self.max_step, self.clock = float(window), float(slew), float(max_step), clock
        self._samples: Deque[Tuple[float, int]] = deque()  # (host time, offset ns), offsets increasing
        self._offset_ns: Optional[int] = None
        self._last_device: Optional[float] = None
        self.resets = 0  # times the window restarted after the first frame

    @property
    def offset_ns(self) -> Optional[int]:
        """The applied offset (ROS - device) in nanoseconds; None before the first update."""
        return self._offset_ns

    def update(self, device_time: float, host_time: float, ros_minus_host: float) -> None:
        """One frame's sample: its device and arrival (CLOCK_MONOTONIC) times, and ROS minus monotonic now."""
        for name, value in (("device_time", device_time), ("host_time", host_time), ("ros_minus_host", ros_minus_host)):
            if not math.isfinite(value):
                raise ValueError(f"{name}: expected a finite number of seconds, got {value!r}")
        if self.clock == "auto":
            self.clock = "host" if 0.0 <= host_time - device_time < HOST_CLOCK_MATCH else "device"
        sample = seconds_to_ns(ros_minus_host if self.clock == "host" else host_time + ros_minus_host - device_time)
        went_back = self._last_device is not None and device_time < self._last_device
        if went_back:
            self._restart()
        elapsed = 0.0 if self._last_device is None else device_time - self._last_device
        self._last_device = device_time
        # Sliding minimum: samples that can never be the minimum again (a lower one came later) are dropped.
        while self._samples and self._samples[-1][1] >= sample:
            self._samples.pop()
        self._samples.append((host_time, sample))
        while self._samples[0][0] < host_time - self.window:
            self._samples.popleft()
        target = self._samples[0][1]
        if self._offset_ns is None or abs(target - self._offset_ns) > seconds_to_ns(self.max_step):
            if self._offset_ns is not None and not went_back:
                self._restart()
                self._samples.append((host_time, sample))
                target = sample
            self._offset_ns = target
            return
        limit = seconds_to_ns(self.slew * elapsed)
        self._offset_ns += max(-limit, min(limit, target - self._offset_ns))

    def _restart(self) -> None:
        self._samples.clear()
        self._offset_ns = None
        self.resets += 1

    def to_ros_ns(self, device_time: float) -> int:
        """ROS time in nanoseconds of a device time (after at least one update)."""
        if self._offset_ns is None:
            raise RuntimeError("StampMapper.to_ros_ns: no frame seen yet (call update first)")
        return seconds_to_ns(device_time) + self._offset_ns


class MonotonicStamps:
    """Strictly increasing stamps for one topic: a stamp not after the previous one becomes previous + 1 ns."""

    def __init__(self) -> None:
        self._last: Optional[int] = None
        self.adjusted = 0  # stamps that had to be moved

    def next(self, stamp_ns: int) -> int:
        if self._last is not None and stamp_ns <= self._last:
            stamp_ns = self._last + 1
            self.adjusted += 1
        self._last = stamp_ns
        return stamp_ns


__all__ = ["CLOCKS", "HOST_CLOCK_MATCH", "MonotonicStamps", "StampMapper", "seconds_to_ns"]
