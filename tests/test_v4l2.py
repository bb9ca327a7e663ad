"""The V4L2 backend against a real kernel driver: vivid in the test VM.

Runs INSIDE the VM only (`scripts/v4l2_vm/run --pythonpath build/<you>-site -- pytest -q tests/test_v4l2.py`,
`make test-v4l2`); tests/conftest.py keeps it out of the host's pytest run. Without /dev/video0 and
/dev/video1 every test FAILS (a VM that lost its devices is a broken setup, not a reason to skip).

vivid's webcam input: YUYV and some 70 other formats, sizes 320x180 .. 3840x2160; 640x480 runs at most at
25 fps, 640x360 at 30 (hence the sizes used below). Its "100% Colorbar" test pattern has eight vertical bars,
white, yellow, cyan, green, magenta, red, blue, black, each W/8 wide: decoded colours are checked at bar
centres.
"""
from __future__ import annotations

import os
import re
import time
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest

import stereorig

DEVICES = ["/dev/video0", "/dev/video1"]
URI = "v4l2:///dev/video0"
BARS = np.array([(255, 255, 255), (255, 255, 0), (0, 255, 255), (0, 255, 0), (255, 0, 255), (255, 0, 0),
                 (0, 0, 255), (0, 0, 0)], dtype=float)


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
    patches = [image[h // 2 - 4:h // 2 + 5, int((i + 0.5) * w / 8) - 4:int((i + 0.5) * w / 8) + 5] for i in range(8)]
    return np.array([p.reshape(-1, p.shape[2] if p.ndim == 3 else 1).mean(axis=0) for p in patches])


def test_enumeration_lists_both_vivid_capture_nodes_with_their_modes() -> None:
    found = {d.uri: d for d in stereorig.list_devices() if d.backend == "v4l2"}
    assert set(found) == {"v4l2:///dev/video0", "v4l2:///dev/video1"}
    info = found[URI]
    assert info.vendor == "vivid" and "vivid" in info.name.lower()
    assert info.serial.startswith("platform:vivid")
    assert set(info.streams) == {"color"}  # colour formats too: one colour stream
    stream = info.streams["color"]
    modes = set(stream.modes)
    for size, fastest in [((320, 180), 60), ((640, 360), 40), ((640, 480), 25), ((1280, 720), 12.5),
                          ((1920, 1080), 5), ((3840, 2160), 2)]:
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
    index = np.array([f.index for f in frames])
    stamps = np.array([f.timestamp for f in frames])
    host = np.array([f.host_time for f in frames])
    steps = np.diff(index)
    period = np.diff(stamps)
    rate = (index[-1] - index[0]) / (stamps[-1] - stamps[0])
    skipped = int((steps - 1).sum())
    print(f"\nvivid 640x360 YUYV: {rate:.3f} fps from kernel timestamps, interval {np.mean(period / steps) * 1e3:.2f}"
          f" ms +- {np.std(period / steps) * 1e3:.2f} ms; arrival - start of exposure "
          f"{np.median(host - stamps) * 1e3:.2f} ms; sequence numbers skipped by the driver: {skipped}")
    # stereorig loses nothing: no set dropped from the read queue, and every frame the driver numbered in
    # between arrived. vivid itself skips sequence numbers when its thread wakes a frame late, which the
    # emulated CPU causes when the host is busy (0 of 60 on an idle host, 7 while the host ran the whole
    # pytest suite): allowed up to 10 %, and only where the kernel timestamps show the same gap.
    assert stats.dropped == 0 and stats.frame_sets >= 64
    assert np.all(steps >= 1) and skipped <= 6, f"sequence {index.tolist()}"
    assert np.all(np.abs(period - steps / 30.0) < 0.5 / 30), (steps.tolist(), period.tolist())
    assert abs(rate - 30.0) < 0.3
    # Kernel timestamps are CLOCK_MONOTONIC, the clock of host_time: each frame arrives after its start of
    # exposure, within about a frame period (vivid delivers it when the period ends).
    assert np.all(host >= stamps) and np.median(host - stamps) < 0.07
    assert host[-1] <= received
    assert frames[0].data.shape == (360, 640, 3) and frames[0].data.dtype == np.uint8


@pytest.mark.parametrize("fmt, tolerance", [("YUYV", 6), ("UYVY", 6), ("RGB3", 1), ("BGR3", 1), ("BA81", 3),
                                            ("GBRG", 3), ("GRBG", 3), ("RGGB", 3)])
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
    rgb = stereorig.colour.demosaic(mosaic.data, "rggb")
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
        with stereorig.open(URI, width=320, height=180, fps=30) as a, \
                stereorig.open("v4l2:///dev/video1", width=320, height=180, fps=30) as b:
            a.start()
            b.start()
            fa, fb = a.read(2.0).color, b.read(2.0).color
            assert abs(fa.timestamp - fb.timestamp) < 1.0
