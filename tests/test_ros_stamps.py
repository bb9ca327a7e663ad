"""stereorig.ros.stamps without ROS: simulated device clocks with latency jitter, drift, restarts and the host
clock, checked against the stamps the design promises (device intervals, lowest-latency offset, monotonic)."""

from __future__ import annotations

import numpy as np
import pytest

from stereorig.ros.stamps import MonotonicStamps, StampMapper

ROS_MINUS_HOST = 1.7e9  # the wall clock minus CLOCK_MONOTONIC, as on a machine up for a while
TRUE_OFFSET = 5000.0  # host monotonic - device clock


def simulate(mapper: StampMapper, device: np.ndarray, latency: np.ndarray, rate: float = 1.0) -> np.ndarray:
    """Stamps (ns) of frames taken at device times `device`, arriving `latency` s later (host clock runs `rate`x)."""
    out = []
    for t, lat in zip(device, latency):
        mapper.update(float(t), TRUE_OFFSET + rate * float(t) + float(lat), ROS_MINUS_HOST)
        out.append(mapper.to_ros_ns(float(t)))
    return np.array(out, dtype=np.int64)


def test_intervals_are_the_device_ones_despite_jitter() -> None:
    rng = np.random.default_rng(1)
    device = np.arange(300) / 30.0
    latency = 0.004 + rng.exponential(0.003, device.size)  # arrival jitter of several ms
    stamps = simulate(StampMapper(), device, latency)
    intervals = np.diff(stamps) * 1e-9
    # the offset only slews (<= 1e-3 s/s): each interval within 0.1 % of the device's, never the jitter
    assert np.all(np.abs(intervals - 1 / 30.0) <= 1e-3 / 30.0 + 2e-9)
    assert np.all(np.diff(stamps) > 0)
    # converged to the lowest latency seen, not the mean; never earlier than the true capture instant
    final = stamps[-1] * 1e-9 - (ROS_MINUS_HOST + TRUE_OFFSET + device[-1])
    assert latency.min() - 1e-6 <= final <= latency[:1].max() + 1e-6
    assert final < np.median(latency)


def test_a_late_first_frame_is_corrected_by_slewing() -> None:
    device = np.arange(600) / 30.0  # 20 s
    latency = np.full(device.size, 0.002)
    latency[0] = 0.030  # the first frame came 28 ms later than the rest
    stamps = simulate(StampMapper(slew=1e-2), device, latency)
    error = stamps * 1e-9 - (ROS_MINUS_HOST + TRUE_OFFSET + device)
    assert error[0] == pytest.approx(0.030, abs=1e-6)
    assert error[-1] == pytest.approx(0.002, abs=1e-6)  # 28 ms at 10 ms/s: gone after ~3 s
    assert np.all(np.diff(stamps) > 0)


def test_follows_drift_through_the_window() -> None:
    device = np.arange(0, 120, 1 / 30.0)
    rate = 1 + 50e-6  # the host clock gains 50 ppm on the device's
    stamps = simulate(StampMapper(window=5.0), device, np.full(device.size, 0.003), rate)
    expected = ROS_MINUS_HOST + TRUE_OFFSET + rate * device + 0.003  # arrival instants, host clock
    assert np.max(np.abs(stamps[300:] * 1e-9 - expected[300:])) < 5 * 50e-6 + 1e-6  # <= window x drift


def test_device_clock_restart_and_big_jumps_restart_the_window() -> None:
    mapper = StampMapper()
    first = simulate(mapper, np.arange(10) / 30.0, np.full(10, 0.002))
    # a looped recording: the device clock starts over while host time goes on
    for k, t in enumerate(np.arange(10) / 30.0):
        mapper.update(float(t), TRUE_OFFSET + 1.0 + float(t) + 0.002, ROS_MINUS_HOST)
        if k == 0:
            assert mapper.resets == 1
        assert mapper.to_ros_ns(float(t)) * 1e-9 == pytest.approx(
            ROS_MINUS_HOST + TRUE_OFFSET + 1.0 + t + 0.002, abs=1e-6
        )
    assert mapper.to_ros_ns(0.0) > first[-1]
    before = mapper.offset_ns
    mapper.update(10 / 30.0, TRUE_OFFSET + 1.0 + 10 / 30.0 + 0.5, ROS_MINUS_HOST)  # half a second late: only latency
    assert mapper.offset_ns == before and mapper.resets == 1
    mapper.update(11 / 30.0, TRUE_OFFSET + 1.0 + 11 / 30.0 + 0.002, ROS_MINUS_HOST - 0.5)  # the ROS clock set back
    assert mapper.resets == 2  # more than max_step: taken at once, not slewed
    assert mapper.offset_ns is not None and mapper.offset_ns * 1e-9 == pytest.approx(
        ROS_MINUS_HOST - 0.5 + TRUE_OFFSET + 1.002, abs=1e-6
    )


def test_host_clock_devices_map_without_latency() -> None:
    mapper = StampMapper()  # auto: a V4L2 kernel stamp is CLOCK_MONOTONIC, shortly before arrival
    mapper.update(7000.0, 7000.012, ROS_MINUS_HOST)
    assert mapper.clock == "host"
    assert mapper.to_ros_ns(7000.0) * 1e-9 == pytest.approx(ROS_MINUS_HOST + 7000.0, abs=1e-6)
    forced = StampMapper(clock="device")
    forced.update(7000.0, 7000.012, ROS_MINUS_HOST)
    assert forced.to_ros_ns(7000.0) * 1e-9 == pytest.approx(ROS_MINUS_HOST + 7000.012, abs=1e-6)
    assert StampMapper().clock == "auto"
    other = StampMapper()
    other.update(3.0, 7000.0, ROS_MINUS_HOST)  # a camera's own clock from its start
    assert other.clock == "device"


def test_monotonic_stamps() -> None:
    guard = MonotonicStamps()
    assert [guard.next(s) for s in (10, 20, 20, 15, 30)] == [10, 20, 21, 22, 30]
    assert guard.adjusted == 2


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="window"):
        StampMapper(window=0)
    with pytest.raises(ValueError, match="slew"):
        StampMapper(slew=-1)
    with pytest.raises(ValueError, match="clock"):
        StampMapper(clock="gps")
    with pytest.raises(ValueError, match="device_time"):
        StampMapper().update(float("nan"), 1.0, 0.0)
    with pytest.raises(RuntimeError, match="update"):
        StampMapper().to_ros_ns(1.0)
