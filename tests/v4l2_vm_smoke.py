"""Checks that the V4L2 test VM (scripts/v4l2_vm/run) gives two real, streaming V4L2 capture devices.

Runs INSIDE the VM (`make test-v4l2`, or `scripts/v4l2_vm/run -- pytest -q tests/v4l2_vm_smoke.py`); the file
name lacks the test_ prefix so that the host's `make test-python` does not collect it. Only the standard
library talks to the kernel here (fcntl ioctls with the structures of <linux/videodev2.h> packed by hand), so
a failure points at the VM, never at stereorig's V4L2 backend.
"""

from __future__ import annotations

import fcntl
import mmap
import os
import select
import statistics
import struct
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest

DEVICES = ["/dev/video0", "/dev/video1"]

# ioctl numbers: dir << 30 | size << 16 | type << 8 | nr (asm-generic/ioctl.h); dir 1 = write, 2 = read.
_WRITE, _READ = 1, 2


def _ioc(direction: int, nr: int, size: int) -> int:
    return (direction << 30) | (size << 16) | (ord("V") << 8) | nr


CAPABILITY = struct.Struct("16s32s32sIII12x")  # struct v4l2_capability, 104 bytes
FMTDESC = struct.Struct("III32sII12x")  # struct v4l2_fmtdesc, 64 bytes
FORMAT = struct.Struct("I4x12I152x")  # struct v4l2_format: type, pad to the 8-aligned union, v4l2_pix_format
REQUESTBUFFERS = struct.Struct("IIIIB3x")  # struct v4l2_requestbuffers, 20 bytes
# struct v4l2_buffer on a 64-bit kernel: index type bytesused flags field, pad, timeval (2 x long),
# v4l2_timecode (16 bytes), sequence memory, union m (8 bytes, .offset first), length reserved2 request_fd, pad.
BUFFER = struct.Struct("IIIII4xqq16xIIQIIi4x")
STREAMPARM = struct.Struct("IIIIIII16x160x")  # type + v4l2_captureparm, padded to the 200-byte union
assert (CAPABILITY.size, FMTDESC.size, FORMAT.size, REQUESTBUFFERS.size, BUFFER.size, STREAMPARM.size) == (
    104, 64, 208, 20, 88, 204,
)  # fmt: skip

VIDIOC_QUERYCAP = _ioc(_READ, 0, CAPABILITY.size)
VIDIOC_ENUM_FMT = _ioc(_READ | _WRITE, 2, FMTDESC.size)
VIDIOC_G_FMT = _ioc(_READ | _WRITE, 4, FORMAT.size)
VIDIOC_S_FMT = _ioc(_READ | _WRITE, 5, FORMAT.size)
VIDIOC_REQBUFS = _ioc(_READ | _WRITE, 8, REQUESTBUFFERS.size)
VIDIOC_QUERYBUF = _ioc(_READ | _WRITE, 9, BUFFER.size)
VIDIOC_QBUF = _ioc(_READ | _WRITE, 15, BUFFER.size)
VIDIOC_DQBUF = _ioc(_READ | _WRITE, 17, BUFFER.size)
VIDIOC_STREAMON = _ioc(_WRITE, 18, 4)
VIDIOC_STREAMOFF = _ioc(_WRITE, 19, 4)
VIDIOC_G_PARM = _ioc(_READ | _WRITE, 21, STREAMPARM.size)
VIDIOC_S_PARM = _ioc(_READ | _WRITE, 22, STREAMPARM.size)

CAP_VIDEO_CAPTURE = 0x00000001
CAP_STREAMING = 0x04000000
CAP_TIMEPERFRAME = 0x1000
BUF_TYPE_VIDEO_CAPTURE = 1
MEMORY_MMAP = 1
FIELD_NONE = 1
BUF_FLAG_ERROR = 0x40
BUF_FLAG_TIMESTAMP_MASK = 0xE000
BUF_FLAG_TIMESTAMP_MONOTONIC = 0x2000


def fourcc(code: str) -> int:
    return int.from_bytes(code.encode(), "little")


def fourcc_str(value: int) -> str:
    return struct.pack("<I", value).decode(errors="replace")


def ioctl(fd: int, request: int, layout: struct.Struct, *fields: object) -> tuple[Any, ...]:
    buf = bytearray(layout.pack(*fields))
    fcntl.ioctl(fd, request, buf)
    return layout.unpack(buf)


@dataclass
class Dequeued:
    index: int
    bytesused: int
    flags: int
    sequence: int
    timestamp: float  # seconds, CLOCK_MONOTONIC when flags say so
    dequeued_at: float  # time.clock_gettime(CLOCK_MONOTONIC) right after DQBUF


class Capture:
    """Just enough of the V4L2 mmap streaming I/O protocol to prove the driver works."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.fd = os.open(path, os.O_RDWR | os.O_NONBLOCK)
        self.maps: list[mmap.mmap] = []

    def close(self) -> None:
        if self.maps:
            fcntl.ioctl(self.fd, VIDIOC_STREAMOFF, struct.pack("I", BUF_TYPE_VIDEO_CAPTURE))
            for m in self.maps:
                m.close()
            self.maps = []
            ioctl(self.fd, VIDIOC_REQBUFS, REQUESTBUFFERS, 0, BUF_TYPE_VIDEO_CAPTURE, MEMORY_MMAP, 0, 0)
        os.close(self.fd)

    def set_format(self, code: str, width: int, height: int) -> tuple[int, ...]:
        pix = [width, height, fourcc(code), FIELD_NONE] + [0] * 8
        ioctl(self.fd, VIDIOC_S_FMT, FORMAT, BUF_TYPE_VIDEO_CAPTURE, *pix)
        return ioctl(self.fd, VIDIOC_G_FMT, FORMAT, BUF_TYPE_VIDEO_CAPTURE, *[0] * 12)[1:]

    def set_fps(self, fps: int) -> tuple[int, int, int]:
        ioctl(self.fd, VIDIOC_S_PARM, STREAMPARM, BUF_TYPE_VIDEO_CAPTURE, 0, 0, 1, fps, 0, 0)
        _, capability, _, num, den, _, _ = ioctl(self.fd, VIDIOC_G_PARM, STREAMPARM, BUF_TYPE_VIDEO_CAPTURE, *[0] * 6)
        return capability, num, den

    def start(self, count: int) -> None:
        granted = ioctl(self.fd, VIDIOC_REQBUFS, REQUESTBUFFERS, count, BUF_TYPE_VIDEO_CAPTURE, MEMORY_MMAP, 0, 0)[0]
        assert granted >= 2, f"{self.path}: REQBUFS granted {granted} buffers"
        for index in range(granted):
            info = ioctl(self.fd, VIDIOC_QUERYBUF, BUFFER, index, BUF_TYPE_VIDEO_CAPTURE, *[0] * 11)
            offset, length = info[9], info[10]
            self.maps.append(mmap.mmap(self.fd, length, mmap.MAP_SHARED, mmap.PROT_READ, offset=offset))
            self.queue(index)
        fcntl.ioctl(self.fd, VIDIOC_STREAMON, struct.pack("I", BUF_TYPE_VIDEO_CAPTURE))

    def queue(self, index: int) -> None:
        ioctl(self.fd, VIDIOC_QBUF, BUFFER, index, BUF_TYPE_VIDEO_CAPTURE, 0, 0, 0, 0, 0, 0, MEMORY_MMAP, 0, 0, 0, 0)

    def dequeue(self, timeout: float = 2.0) -> Dequeued:
        ready, _, _ = select.select([self.fd], [], [], timeout)
        assert ready, f"{self.path}: no frame within {timeout} s"
        fields = ioctl(self.fd, VIDIOC_DQBUF, BUFFER, 0, BUF_TYPE_VIDEO_CAPTURE, *[0] * 6, MEMORY_MMAP, *[0] * 4)
        now = time.clock_gettime(time.CLOCK_MONOTONIC)
        index, _, bytesused, flags, _, sec, usec, sequence = fields[:8]
        return Dequeued(index, bytesused, flags, sequence, sec + usec * 1e-6, now)


@pytest.fixture(params=DEVICES)
def device(request: pytest.FixtureRequest) -> Iterator[Capture]:
    cap = Capture(request.param)
    yield cap
    cap.close()


def test_two_vivid_capture_devices() -> None:
    seen = []
    for path in DEVICES:
        fd = os.open(path, os.O_RDWR)
        try:
            driver, card, bus, _, caps, device_caps = ioctl(fd, VIDIOC_QUERYCAP, CAPABILITY, *[b""] * 3, 0, 0, 0)
        finally:
            os.close(fd)
        assert driver.rstrip(b"\0") == b"vivid", path
        assert device_caps & CAP_VIDEO_CAPTURE and device_caps & CAP_STREAMING, hex(device_caps)
        assert caps & device_caps == device_caps
        seen.append((card.rstrip(b"\0"), bus.rstrip(b"\0")))
    assert len(set(seen)) == 2, f"both nodes are the same device: {seen}"


def test_formats_for_the_decoders(device: Capture) -> None:
    codes = set()
    for index in range(200):
        try:
            desc = ioctl(device.fd, VIDIOC_ENUM_FMT, FMTDESC, index, BUF_TYPE_VIDEO_CAPTURE, 0, b"", 0, 0)
        except OSError:
            break  # EINVAL ends the list
        codes.add(fourcc_str(desc[4]))
    # YUYV UYVY GREY Y16 RGB24 BGR24 and the four 8-bit Bayer layouts (vivid has no compressed formats).
    wanted = {"YUYV", "UYVY", "GREY", "Y16 ", "RGB3", "BGR3", "BA81", "GBRG", "GRBG", "RGGB"}
    assert wanted <= codes, f"missing {sorted(wanted - codes)}; offered {sorted(codes)}"


def test_yuyv_640x480_and_frame_rate_are_applied(device: Capture) -> None:
    width, height, pixelformat, field, bytesperline, sizeimage = device.set_format("YUYV", 640, 480)[:6]
    assert (width, height, fourcc_str(pixelformat), field) == (640, 480, "YUYV", FIELD_NONE)
    assert (bytesperline, sizeimage) == (1280, 1280 * 480)
    capability, num, den = device.set_fps(25)
    assert capability & CAP_TIMEPERFRAME
    assert (num, den) == (1, 25)
    # vivid's webcam input offers at most 25 fps at 640x480 (6.1 kernel): 30 is clamped, as a real webcam
    # might do; a backend must read the rate back (VIDIOC_G_PARM) and warn.
    assert device.set_fps(30)[1:] == (1, 25)
    device.set_format("YUYV", 640, 360)
    assert device.set_fps(30)[1:] == (1, 30)


@pytest.mark.parametrize("width,height,fps", [(640, 480, 25), (640, 360, 30)])
def test_mmap_streaming_with_monotonic_timestamps(device: Capture, width: int, height: int, fps: int) -> None:
    assert device.set_format("YUYV", width, height)[:2] == (width, height)
    assert device.set_fps(fps)[1:] == (1, fps)
    period = 1 / fps
    device.start(4)
    frames = []
    for _ in range(30):
        frame = device.dequeue()
        pixels = bytes(device.maps[frame.index][: width * 2])  # first row, copied before the buffer is requeued
        device.queue(frame.index)
        frames.append((frame, pixels))

    for frame, pixels in frames:
        assert frame.bytesused == width * height * 2
        assert not frame.flags & BUF_FLAG_ERROR
        assert frame.flags & BUF_FLAG_TIMESTAMP_MASK == BUF_FLAG_TIMESTAMP_MONOTONIC, hex(frame.flags)
        # A CLOCK_MONOTONIC stamp close to our own reading of that clock. With vivid's default "Timestamp
        # Source" (End of Frame) it lies up to about one frame period AFTER the moment the buffer is dequeued.
        assert -1.5 * period < frame.dequeued_at - frame.timestamp < 1.0
        assert len(set(pixels)) > 4, "blank frame: vivid draws a test pattern"
    stamps = [f.timestamp for f, _ in frames]
    sequences = [f.sequence for f, _ in frames]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), stamps
    # vivid's capture thread counts frames in jiffies (HZ=250): at 30 fps (8.33 jiffies per frame) a late tick
    # now and then delivers two buffers with the same sequence number, about 20 ms apart. Never a step back.
    steps = [b - a for a, b in zip(sequences, sequences[1:])]
    assert min(steps) >= 0 and steps.count(0) <= 2, list(zip(sequences, stamps))
    intervals = [b - a for a, b in zip(stamps, stamps[1:])]
    # The stamps are taken when the (emulated) thread runs, so they jitter by several ms; the median does not
    # drift, and over the whole run the rate per sequence step is exact.
    assert statistics.median(intervals) == pytest.approx(period, rel=0.15), intervals
    per_step = (stamps[-1] - stamps[0]) / (sequences[-1] - sequences[0])
    assert per_step == pytest.approx(period, rel=0.05), list(zip(sequences, stamps))


def test_both_devices_stream_at_once() -> None:
    caps = [Capture(path) for path in DEVICES]
    try:
        for cap in caps:
            cap.set_format("YUYV", 640, 360)
            cap.set_fps(30)
            cap.start(4)
        counts = {cap.path: 0 for cap in caps}
        last = {cap.path: 0.0 for cap in caps}
        deadline = time.monotonic() + 10
        while min(counts.values()) < 20:
            assert time.monotonic() < deadline, f"frames after 10 s: {counts}"
            ready, _, _ = select.select([c.fd for c in caps], [], [], 2.0)
            assert ready, "neither device delivered a frame within 2 s"
            for cap in caps:
                if cap.fd in ready:
                    frame = cap.dequeue()
                    cap.queue(frame.index)
                    assert frame.timestamp > last[cap.path]
                    last[cap.path] = frame.timestamp
                    counts[cap.path] += 1
        # Both run on the same clock: their newest frames are at most a few frame periods apart.
        assert abs(last[DEVICES[0]] - last[DEVICES[1]]) < 0.2
    finally:
        for cap in caps:
            cap.close()
