"""The V4L2 backend against a real kernel driver: vivid in the test VM.

Runs INSIDE the VM only (`scripts/v4l2_vm/run --pythonpath build/<you>-site -- pytest -q tests/test_v4l2.py`,
`make test-v4l2`); tests/conftest.py keeps it out of the host's pytest run. Without /dev/video0..2 every test
FAILS (a VM that lost its devices is a broken setup, not a reason to skip).

vivid's webcam input (video0, video1): YUYV and some 70 other formats, sizes 320x180 .. 3840x2160; 640x480 runs
at most at 25 fps, 640x360 at 30 (hence the sizes used below). video2 has an S-Video input: with the NTSC
standard it runs 640x480 at 30000/1001 fps. Its "100% Colorbar" test pattern has eight vertical bars,
white, yellow, cyan, green, magenta, red, blue, black, each W/8 wide: decoded colours are checked at bar
centres.
"""

from __future__ import annotations

import csv
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator
from urllib.parse import quote

import numpy as np
import pytest

import stereorig

DEVICES = ["/dev/video0", "/dev/video1", "/dev/video2"]
URI = "v4l2:///dev/video0"
SVIDEO = "v4l2:///dev/video2"
BARS = np.array(
    [(255, 255, 255), (255, 255, 0), (0, 255, 255), (0, 255, 0), (255, 0, 255), (255, 0, 0), (0, 0, 255), (0, 0, 0)],
    dtype=float,
)


@pytest.fixture(autouse=True, scope="session")
def vivid_devices() -> None:
    missing = [d for d in DEVICES if not os.path.exists(d)]
    assert not missing, f"{missing} missing: this file runs inside the V4L2 VM (scripts/v4l2_vm/run)"


def menu_index(device: stereorig.Device, control: str, item: str) -> int:
    """The value of a menu item, read from the control's description ('0 = 75% Colorbar, 1 = ...')."""
    info = next(c for c in device.controls() if c.name == control)
    found = re.search(r"(\d+) = " + re.escape(item) + r"(,|$)", info.description)
    assert found, f"{control} has no item {item!r}: {info.description}"
    return int(found.group(1))


def colour_bars(device: stereorig.Device) -> None:
    device.set_control("test_pattern", menu_index(device, "test_pattern", "100% Colorbar"))
    device.set_control("osd_text_mode", menu_index(device, "osd_text_mode", "None"))
    device.set_control("horizontal_movement", menu_index(device, "horizontal_movement", "No Movement"))


@pytest.fixture
def cam() -> Iterator[stereorig.Device]:
    device = stereorig.open(URI)
    yield device
    device.close()


def bar_samples(image: np.ndarray) -> np.ndarray:
    """Mean colour of a 9x9 patch at the centre of each of the eight bars, (8, C)."""
    h, w = image.shape[:2]
    patches = [
        image[h // 2 - 4 : h // 2 + 5, int((i + 0.5) * w / 8) - 4 : int((i + 0.5) * w / 8) + 5] for i in range(8)
    ]
    return np.array([p.reshape(-1, p.shape[2] if p.ndim == 3 else 1).mean(axis=0) for p in patches])


def test_enumeration_lists_both_vivid_capture_nodes_with_their_modes() -> None:
    found = {d.uri: d for d in stereorig.list_devices() if d.backend == "v4l2"}
    assert set(found) == {"v4l2:///dev/video0", "v4l2:///dev/video1", SVIDEO}
    info = found[URI]
    assert info.vendor == "vivid" and "vivid" in info.name.lower()
    assert info.serial.startswith("platform:vivid")
    assert set(info.streams) == {"color"}  # colour formats too: one colour stream
    stream = info.streams["color"]
    modes = set(stream.modes)
    for size, fastest in [
        ((320, 180), 60),
        ((640, 360), 40),
        ((640, 480), 25),
        ((1280, 720), 12.5),
        ((1920, 1080), 5),
        ((3840, 2160), 2),
    ]:
        rates = [m.fps for m in stream.modes if (m.width, m.height) == size and m.format == "yuyv"]
        assert rates and rates[0] == fastest and rates == sorted(rates, reverse=True), (size, rates)
    for fmt in ["yuyv", "yuv422", "rgb888", "gray8", "gray16", "bayer_bggr", "bayer_gbrg", "bayer_grbg", "bayer_rggb"]:
        assert stereorig.VideoMode(640, 480, 25, fmt) in modes, fmt
    assert not any(m.format == "jpeg" for m in modes)  # vivid has no MJPEG
    assert stream.default_mode == stereorig.VideoMode(640, 480, 25, "yuyv")  # 640x480 YUYV, fastest rate
    assert any(b.scheme == "v4l2" and b.available for b in stereorig.device_backends())
    with stereorig.open("v4l2://") as first, stereorig.open("v4l2://1") as second:  # first node; by number
        assert (first.info.uri, second.info.uri) == (URI, "v4l2:///dev/video1")


def test_format_negotiation_reports_what_the_driver_applied() -> None:
    with stereorig.open(URI, width=640, height=360, fps=30, format="YUYV") as d:
        assert d.info.streams["color"].default_mode == stereorig.VideoMode(640, 360, 30, "yuyv")
        d.start()
        assert d.active_modes == {"color": stereorig.VideoMode(640, 360, 30, "yuyv")}
        d.stop()
        assert d.active_modes == {}
        d.start(modes={"color": (320, 180, 15, "yuv422")})  # the call's request wins over the URI's
        assert d.active_modes["color"] == stereorig.VideoMode(320, 180, 15, "yuv422")
        frame = d.read(2.0).color
        assert frame.data.shape == (180, 320, 3) and frame.format == "rgb888"
        d.stop()
        with pytest.raises(stereorig.DeviceError, match=r"640x480@30.*offers.*640x480@25 yuyv"):
            d.start(modes={"color": (640, 480, 30, "yuyv")})  # 640x480 tops out at 25 fps on vivid
        assert not d.is_streaming
        with pytest.raises(stereorig.DeviceError, match="no depth stream"):
            d.start(["depth"])


def kernel_rate(frames: "list[stereorig.Frame]") -> "tuple[float, np.ndarray, np.ndarray]":
    """(rate from kernel timestamps, sequence steps, timestamp steps) of consecutive frames."""
    index = np.array([f.index for f in frames])
    stamps = np.array([f.timestamp for f in frames])
    return (index[-1] - index[0]) / (stamps[-1] - stamps[0]), np.diff(index), np.diff(stamps)


def check_driver_sequence(frames: "list[stereorig.Frame]", max_skipped: int) -> "tuple[np.ndarray, np.ndarray]":
    """Assert that stereorig delivered each dequeued buffer once, in order, and return the (steps, periods) of
    the driver's sequence numbers and kernel stamps where the driver advanced.

    vivid derives a buffer's sequence number and its timestamp from jiffies. When its thread overruns under the
    emulated CPU (the guest kernel logs "schedule_timeout: wrong timeout value"), it fills the next buffer at
    once and gives it the same sequence number and the same stamp (seen in CI: ..., 13, 14, 14, 15, ...). Those
    are the driver's repeats, not ours: allowed, rare, and only with an identical stamp. Each frame's host
    arrival time is ours and must increase strictly: no buffer is returned twice.
    """
    _, steps, period = kernel_rate(frames)
    host = np.array([f.host_time for f in frames])
    assert np.all(np.diff(host) > 0), "a frame was delivered twice"
    repeats = steps == 0
    assert np.all(steps >= 0), f"sequence went backwards: {[f.index for f in frames]}"
    assert np.all(period[repeats] == 0), "a repeated sequence number with a different kernel stamp"
    assert repeats.sum() <= 2, f"vivid repeated {repeats.sum()} sequence numbers: {[f.index for f in frames]}"
    skipped = int((steps[~repeats] - 1).sum())
    assert skipped <= max_skipped, f"sequence {[f.index for f in frames]}"
    return steps[~repeats], period[~repeats]


def test_streaming_yuyv_at_30_fps_with_kernel_timestamps_and_no_drops() -> None:
    with stereorig.open(URI, width=640, height=360, fps=30, format="YUYV", buffers=8) as d:
        # vivid stamps a buffer with the end of its frame period by default, which lies after its delivery;
        # the start of exposure comes before it, as on a real camera.
        d.set_control("timestamp_source", menu_index(d, "timestamp_source", "Start of Exposure"))
        d.start()
        # Warm-up: vivid's capture thread may resync once at stream start under the VM's emulated CPU, and
        # then restarts its sequence count (seen: 0, 0, 1, 2, ...).
        for _ in range(3):
            d.read(2.0)
        frames = [d.read(2.0).color for _ in range(61)]
        received = time.monotonic()
        stats = d.stats
    rate, _, _ = kernel_rate(frames)
    stamps = np.array([f.timestamp for f in frames])
    host = np.array([f.host_time for f in frames])
    # stereorig loses nothing: no set dropped from the read queue, and every frame the driver numbered in
    # between arrived. vivid itself skips sequence numbers when its thread wakes a frame late, which the
    # emulated CPU causes when the host is busy (0 of 60 on an idle host, 7 while the host ran the whole
    # pytest suite): allowed up to 10 %, and only where the kernel timestamps show the same gap.
    assert stats.dropped == 0 and stats.frame_sets >= 64
    steps, period = check_driver_sequence(frames, max_skipped=6)
    print(
        f"\nvivid 640x360 YUYV: {rate:.3f} fps from kernel timestamps, interval {np.mean(period / steps) * 1e3:.2f}"
        f" ms +- {np.std(period / steps) * 1e3:.2f} ms; arrival - start of exposure "
        f"{np.median(host - stamps) * 1e3:.2f} ms; sequence numbers skipped by the driver: {int((steps - 1).sum())}"
    )
    assert np.all(np.abs(period - steps / 30.0) < 0.5 / 30), (steps.tolist(), period.tolist())
    assert abs(rate - 30.0) < 0.3
    # Kernel timestamps are CLOCK_MONOTONIC, the clock of host_time: each frame arrives after its start of
    # exposure, within about a frame period (vivid delivers it when the period ends).
    assert np.all(host >= stamps) and np.median(host - stamps) < 0.07
    assert host[-1] <= received
    assert frames[0].data.shape == (360, 640, 3) and frames[0].data.dtype == np.uint8


@pytest.mark.parametrize(
    "fmt, tolerance",
    [("YUYV", 6), ("UYVY", 6), ("RGB3", 1), ("BGR3", 1), ("BA81", 3), ("GBRG", 3), ("GRBG", 3), ("RGGB", 3)],
)
def test_colour_formats_decode_vivid_colour_bars(fmt: str, tolerance: float) -> None:
    with stereorig.open(URI, width=640, height=360, fps=30, format=fmt) as d:
        colour_bars(d)
        d.start()
        d.read(2.0)
        frame = d.read(2.0).color
    assert frame.format == "rgb888" and frame.data.shape == (360, 640, 3)
    got = bar_samples(frame.data)
    assert np.abs(got - BARS).max() <= tolerance, f"{fmt}: bars {np.round(got).tolist()}"


def test_grey_formats_carry_the_bars_luma() -> None:
    # vivid forms its grey formats with the Rec. 709 luma weights, full range (white 254, yellow 235, ...).
    luma = BARS @ np.array([0.2126, 0.7152, 0.0722])
    with stereorig.open(URI, width=640, height=360, fps=30, format="GREY") as d:
        colour_bars(d)
        d.start()
        d.read(2.0)
        grey8 = d.read(2.0).color
    with stereorig.open(URI, width=640, height=360, fps=30, format="Y16") as d:
        colour_bars(d)
        d.start()
        d.read(2.0)
        grey16 = d.read(2.0).color
    assert grey8.format == "gray8" and grey8.data.shape == (360, 640) and grey8.data.dtype == np.uint8
    assert grey16.format == "gray16" and grey16.data.dtype == np.uint16
    g8 = bar_samples(grey8.data)[:, 0]
    g16 = bar_samples(grey16.data)[:, 0]
    assert np.abs(g8 - luma).max() <= 3, g8.tolist()
    # Y16 holds the same luma in the high byte.
    assert np.abs(g16 / 256 - luma).max() <= 3, g16.tolist()


def test_raw_option_delivers_the_undecoded_bytes() -> None:
    with stereorig.open(URI, width=640, height=360, fps=30, format="YUYV", raw=True) as d:
        colour_bars(d)
        d.start()
        d.read(2.0)
        raw = d.read(2.0).color
    assert raw.format == "yuyv" and raw.data.shape == (360, 640, 2)
    with stereorig.open(URI, width=640, height=360, fps=30, format="RGGB", raw=True) as d:
        colour_bars(d)
        d.start()
        d.read(2.0)
        mosaic = d.read(2.0).color
    assert mosaic.format == "bayer_rggb" and mosaic.data.shape == (360, 640)
    # The Python colour utilities demosaic it like the backend does.
    rgb = stereorig.color.demosaic(mosaic.data, "rggb")
    assert np.abs(bar_samples(rgb) - BARS).max() <= 3


def test_yuv_range_follows_vivid_quantization_control() -> None:
    # vivid encodes full-range Y'CbCr when asked; the backend reads the quantization from the format.
    with stereorig.open(URI, width=640, height=360, fps=30, format="YUYV") as d:
        colour_bars(d)
        d.set_control("quantization", menu_index(d, "quantization", "Full Range"))
        d.start()
        d.read(2.0)
        frame = d.read(2.0).color
        d.stop()
        d.set_control("quantization", menu_index(d, "quantization", "Default"))
    assert np.abs(bar_samples(frame.data) - BARS).max() <= 6
    with stereorig.open(URI, width=640, height=360, fps=30, format="YUYV", raw=True) as d:
        colour_bars(d)
        d.set_control("quantization", menu_index(d, "quantization", "Full Range"))
        d.start()
        d.read(2.0)
        raw_y = d.read(2.0).color.data[180, 40, 0]  # white bar's Y'
        d.set_control("quantization", menu_index(d, "quantization", "Default"))
    assert raw_y >= 250  # full range: white is Y' 255, not 235


def test_latest_mode_returns_the_newest_frame() -> None:
    with stereorig.open(URI, width=320, height=180, fps=60, format="YUYV") as d:
        d.start(latest=True)
        d.read(2.0)
        time.sleep(0.3)
        before = time.monotonic()
        frame = d.read(2.0).color
        assert frame.host_time <= before  # it was waiting: no new frame needed
        assert before - frame.host_time < 0.1  # and it is the newest (60 fps: at most a frame period or two old)
        assert d.stats.skipped >= 10  # 0.3 s at 60 fps, all but the newest discarded
        nxt = d.read(2.0).color
        assert nxt.index > frame.index


def test_controls_list_set_and_read_back(cam: stereorig.Device) -> None:
    controls = {c.name: c for c in cam.controls()}
    for name in ["brightness", "contrast", "saturation", "hue", "gain", "auto_gain", "test_pattern"]:
        assert name in controls, name
    b = controls["brightness"]
    assert (b.minimum, b.maximum, b.step, b.default, b.read_only) == (0, 255, 1, 128, False)
    assert (controls["hue"].minimum, controls["hue"].maximum) == (-128, 128)
    assert "75% Colorbar" in controls["test_pattern"].description
    assert controls["read_only_integer_32_bits"].read_only
    cam.set_control("brightness", 200)
    assert cam.get_control("brightness") == 200
    cam.set_control("hue", -20)
    assert cam.get_control("hue") == -20
    cam.set_control("auto_gain", 0)
    cam.set_control("gain", 42)
    assert cam.get_control("gain") == 42
    with pytest.raises(ValueError, match="brightness"):
        cam.set_control("brightness", 256)
    with pytest.raises(ValueError, match="read-only"):
        cam.set_control("read_only_integer_32_bits", 1)
    with pytest.raises(ValueError, match="expected one of"):
        cam.get_control("exposure_time_that_is_not_there")
    # A control changes the stream: brightness raises vivid's image level.
    colour_bars(cam)
    means = []
    cam.start(modes={"color": (320, 180, 30, "rgb888")})
    for value in (60, 200):
        cam.set_control("brightness", value)
        cam.read(2.0)
        cam.read(2.0)
        means.append(cam.read(2.0).color.data.astype(float).mean())
    cam.stop()
    assert means[1] > means[0] + 20, means
    cam.set_control("brightness", 128)
    cam.set_control("hue", 0)
    cam.set_control("auto_gain", 1)


def test_errors_bad_format_bad_path_timeout() -> None:
    with pytest.raises(ValueError, match="format"):
        stereorig.open(URI, format="NV13")
    with pytest.raises(stereorig.DeviceError, match="unsupported color mode.*jpeg"):
        stereorig.open(URI, format="MJPG")  # decodable, but vivid does not offer it
    with pytest.raises(stereorig.DeviceError, match="no such device node"):
        stereorig.open("v4l2:///dev/video7")
    with pytest.raises(ValueError, match="sped"):
        stereorig.open(URI, sped=2)
    with stereorig.open(URI, width=320, height=180, fps=1, format="YUYV") as d:
        d.start()
        d.read(3.0)  # the first frame comes at once, the next one a second later
        with pytest.raises(stereorig.DeviceError, match="timeout after 0.05 s"):
            d.read(0.05)
        assert d.read(3.0).color.data.shape == (180, 320, 3)  # still usable after a timeout


def test_intrinsics_need_a_calibration(tmp_path: Path) -> None:
    with stereorig.open(URI) as d:
        with pytest.raises(stereorig.DeviceError, match="calibrate"):
            d.intrinsics("color")
    K = np.array([[500.0, 0, 319.5], [0, 500.0, 179.5], [0, 0, 1]])
    path = tmp_path / "webcam.yaml"
    stereorig.save_camera(stereorig.CameraModel(K, [0.1, -0.2, 0, 0, 0], size=(640, 360)), str(path), format="ros")
    with stereorig.open(URI, width=640, height=360, fps=30, calibration=str(path)) as d:
        np.testing.assert_allclose(d.intrinsics("color").K, K)
        with pytest.raises(stereorig.DeviceError, match="640x360"):
            d.start(modes={"color": (320, 180, 30, "yuyv")})
            d.intrinsics("color")


def test_fatal_streaming_error_raises_and_the_device_reopens() -> None:
    d = stereorig.open(URI, width=320, height=180, fps=30, format="YUYV")
    d.start()
    d.read(2.0)
    d.set_control("inject_fatal_streaming_error", 1)
    with pytest.raises(stereorig.DeviceError, match="device lost"):
        for _ in range(30):
            d.read(2.0)
    d.stop()
    d.close()
    d.close()  # idempotent
    with stereorig.open(URI, width=320, height=180, fps=30, format="YUYV") as again:
        again.start()
        assert again.read(2.0).color is not None


def test_disconnect_raises_and_the_device_comes_back_after_close() -> None:
    d = stereorig.open(URI, width=320, height=180, fps=30, format="YUYV")
    d.start()
    d.read(2.0)
    d.set_control("disconnect", 1)  # vivid acts unplugged until every file handle is closed
    with pytest.raises(stereorig.DeviceError, match="device lost"):
        for _ in range(30):
            d.read(2.0)
    d.close()
    with stereorig.open(URI, width=320, height=180, fps=30, format="YUYV") as again:
        again.start()
        assert again.read(2.0).color.data.shape == (180, 320, 3)


def test_two_devices_stream_together_and_reopen_repeatedly() -> None:
    for _ in range(3):
        with (
            stereorig.open(URI, width=320, height=180, fps=30) as a,
            stereorig.open("v4l2:///dev/video1", width=320, height=180, fps=30) as b,
        ):
            a.start()
            b.start()
            fa, fb = a.read(2.0).color, b.read(2.0).color
            assert abs(fa.timestamp - fb.timestamp) < 1.0


def test_svideo_input_with_the_ntsc_standard_streams_640x480_yuyv_at_29_97_fps() -> None:
    ntsc = 30000 / 1001
    with stereorig.open(SVIDEO, standard="NTSC", width=640, height=480, fps=30, format="YUYV", buffers=8) as d:
        d.set_control("timestamp_source", menu_index(d, "timestamp_source", "Start of Exposure"))
        # fps=30 selects the standard's 29.97 (a rate matches within 0.5 %), and the driver applies it.
        assert d.info.streams["color"].default_mode == stereorig.VideoMode(640, 480, ntsc, "yuyv")
        d.start()
        assert d.active_modes["color"] == stereorig.VideoMode(640, 480, ntsc, "yuyv")
        for _ in range(10):  # warm-up: vivid resyncs (jumps its sequence) once or twice after the start here
            d.read(2.0)
        frames = [d.read(2.0).color for _ in range(61)]
        stats = d.stats
    rate, _, _ = kernel_rate(frames)
    # Generating interlaced 640x480 frames is the emulated CPU's heaviest vivid load: the driver skips sequence
    # numbers when its thread is late (up to a fifth under a busy host). stereorig drops none, and every gap
    # is one the kernel timestamps show too.
    assert stats.dropped == 0
    steps, period = check_driver_sequence(frames, max_skipped=12)
    print(
        f"\nvivid S-Video NTSC 640x480 YUYV: {rate:.3f} fps from kernel timestamps, "
        f"sequence numbers skipped by the driver: {int((steps - 1).sum())}"
    )
    # The emulated CPU makes vivid's frame timing jitter by a few ms (its thread wakes late): most periods lie
    # near 1001/30000 s, and the rate over the run is NTSC's.
    per_frame = period / steps
    assert np.mean(np.abs(per_frame - 1 / ntsc) < 0.25 / ntsc) >= 0.9, per_frame.tolist()
    assert abs(rate - ntsc) < 0.3
    assert frames[0].data.shape == (480, 640, 3)


def test_input_and_standard_options_fail_clearly() -> None:
    with pytest.raises(ValueError, match="standard: expected one of NTSC"):
        stereorig.open(SVIDEO, standard="NTCS")
    with pytest.raises(stereorig.DeviceError, match=r"cannot select input 3.*0: S-Video 0"):
        stereorig.open(SVIDEO, input=3)
    with pytest.raises(stereorig.DeviceError, match="no analogue standards"):
        stereorig.open(URI, standard="PAL")  # a webcam input
    with stereorig.open(SVIDEO, input=0, standard="PAL") as pal:  # the 25 fps standard
        assert pal.info.streams["color"].default_mode.fps == 25
    with stereorig.open(SVIDEO, standard="ntsc") as ntsc:  # it stays set in the driver; names in any case
        assert ntsc.info.streams["color"].default_mode.fps == pytest.approx(30000 / 1001)


RIG_SIDE = {"width": "640", "height": "360", "fps": "30", "format": "YUYV"}


def rig_uri(**options: str) -> str:
    """stereo:// over video0 (left) and video1 (right) at 640x360 YUYV 30 fps, the side URIs percent-encoded."""
    side = "&".join(f"{k}={v}" for k, v in RIG_SIDE.items())
    query = {"left": f"v4l2:///dev/video0?{side}", "right": f"v4l2:///dev/video1?{side}", **options}
    return "stereo://?" + "&".join(f"{k}={quote(v, safe='/:')}" for k, v in query.items())


def test_rig_pairs_the_two_cameras_by_kernel_timestamp_and_reports_the_skew() -> None:
    with stereorig.open(rig_uri()) as rig:
        assert set(rig.streams) == {"color"}
        rig.start()
        for _ in range(3):
            rig.read(2.0)
        pairs = [rig.read(2.0) for _ in range(45)]
        stats = rig.stats
    skews = np.array([p.skew for p in pairs])
    print(
        f"\nrig video0+video1 640x360@30: skew {np.median(skews) * 1e3:+.2f} ms "
        f"(min {skews.min() * 1e3:+.2f}, max {skews.max() * 1e3:+.2f} ms; "
        "vivid's timing jitters under the emulated CPU), "
        f"pairs {stats.frame_sets}, unpaired frames {stats.unpaired}"
    )
    for p in pairs:
        assert (p.left.sensor, p.right.sensor) == (0, 1)
        assert p.skew == pytest.approx(p.right.timestamp - p.left.timestamp, abs=1e-9)
        assert abs(p.skew) <= 0.5 / 30 + 1e-6  # the default tolerance: half a frame period
        assert p.left.data.shape == p.right.data.shape == (360, 640, 3)
    # Each camera's frames come in order, each at most once, and a pair never reuses a frame.
    for side in ("left", "right"):
        check_driver_sequence([getattr(p, side) for p in pairs], max_skipped=len(pairs))
    # Under the emulated CPU each vivid instance's frame timing jitters by up to a period on its own, so the
    # skew wanders across the tolerance and many frames find no partner (counted, not paired).
    assert np.all(np.diff([p.left.timestamp for p in pairs]) >= 0)
    assert stats.dropped == 0 and stats.frame_sets >= 48


def test_rig_with_a_tight_tolerance_drops_the_frames_without_a_partner() -> None:
    with stereorig.open(rig_uri(tolerance="0.004")) as rig:
        rig.start()
        got = []
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline and len(got) < 10:
            try:
                got.append(rig.read(0.5))
            except stereorig.DeviceTimeout:
                pass
        stats = rig.stats
    # Either the phase happens to lie within 4 ms (pairs, every one within the tolerance) or no frame has a
    # partner (every frame counted as unpaired): nothing outside the tolerance is ever paired.
    assert all(abs(p.skew) <= 0.004 + 1e-9 for p in got)
    if not got:
        assert stats.unpaired >= 20
    assert stats.dropped == 0


def test_rig_recording_plays_back_the_same_pairs(tmp_path: Path) -> None:
    out = tmp_path / "rig"
    live = []
    with stereorig.open(rig_uri()) as rig, stereorig.DirectoryRecorder(str(out)) as recorder:
        rig.start()
        for _ in range(3):
            rig.read(2.0)
        for _ in range(12):
            pair = rig.read(2.0)
            recorder.write(pair)
            live.append(
                (pair.left.timestamp, pair.right.timestamp, pair.skew, pair.left.data.copy(), pair.right.data.copy())
            )
    assert sorted(p.name for p in out.iterdir()) == ["color", "color_1", "frames.csv"]
    with stereorig.open(f"playback://{out}", speed=0) as player:
        player.start()
        replayed = list(player)
    assert len(replayed) == len(live)
    for (lt, rt, skew, left, right), p in zip(live, replayed):
        assert (p.left.timestamp, p.right.timestamp) == (pytest.approx(lt, abs=1e-6), pytest.approx(rt, abs=1e-6))
        assert p.skew == pytest.approx(skew, abs=2e-6)
        np.testing.assert_array_equal(p.left.data, left)
        np.testing.assert_array_equal(p.right.data, right)


def test_record_command_records_the_rig(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "stereorig",
            "record",
            rig_uri(),
            "-o",
            str(out),
            "--frames",
            "20",
            "--streams",
            "color",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader(open(out / "frames.csv")))
    assert len(rows) == 40 and {r["stream"] for r in rows} == {"color", "color_1"}
    with stereorig.open(f"playback://{out}", speed=0) as player:
        player.start()
        pairs = list(player)
    assert len(pairs) == 20 and all(abs(p.skew) <= 0.5 / 30 for p in pairs)


# An ioctl interposer (LD_PRELOAD) that fails the first VIDIOC_STREAMON with ENOSPC, as uvcvideo does when the
# USB controller cannot reserve the isochronous bandwidth (two webcams on one bus). vivid cannot run out of
# bandwidth, so this is how the real driver's error reaches the backend here.
ENOSPC_SHIM = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdarg.h>
#include <linux/videodev2.h>
static int failed;
int ioctl(int fd, unsigned long request, ...) {
  va_list ap; va_start(ap, request); void* arg = va_arg(ap, void*); va_end(ap);
  static int (*real)(int, unsigned long, void*);
  if (!real) real = (int (*)(int, unsigned long, void*))dlsym(RTLD_NEXT, "ioctl");
  if (request == VIDIOC_STREAMON && !failed) { failed = 1; errno = ENOSPC; return -1; }
  return real(fd, request, arg);
}
"""

ENOSPC_CHILD = r"""
import stereorig
cam = stereorig.open("v4l2:///dev/video0", width=640, height=360, fps=30, format="YUYV")
try:
    cam.start()
except stereorig.DeviceError as e:
    print("ERROR:", e)
assert not cam.is_streaming
cam.start()  # the bus has room again: the same device streams
print("FRAME", cam.read(2.0).color.data.shape)
"""


def test_enospc_on_streamon_is_a_device_error_with_advice(tmp_path: Path) -> None:
    (tmp_path / "shim.c").write_text(ENOSPC_SHIM)
    cc = subprocess.run(
        ["cc", "-shared", "-fPIC", "-O1", "-o", str(tmp_path / "shim.so"), str(tmp_path / "shim.c"), "-ldl"],
        capture_output=True,
        text=True,
    )
    assert cc.returncode == 0, cc.stderr
    proc = subprocess.run(
        [sys.executable, "-c", ENOSPC_CHILD],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "LD_PRELOAD": str(tmp_path / "shim.so")},
    )
    assert proc.returncode == 0, proc.stderr
    error = next(line for line in proc.stdout.splitlines() if line.startswith("ERROR:"))
    for advice in ["No space left on device", "bandwidth", "format=MJPG", "lower resolution", "lower frame rate"]:
        assert advice in error, error
    assert "FRAME (360, 640, 3)" in proc.stdout
