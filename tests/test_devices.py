"""The device API from Python, through the real OpenNI2 stack: Debian's own Dummy driver (opened by the URI
"Dummy"), OpenNI2's recorder and its .oni playback driver. The C++ tests cover the backends' details; these
check what Python users see: numpy frames without copies, timestamps, errors, the GIL, the command line."""

from __future__ import annotations

import csv
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import stereorig

DUMMY = "openni2://Dummy"


def run_cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=120
    )


def test_backends_are_listed() -> None:
    schemes = {b.scheme: b for b in stereorig.device_backends()}
    assert schemes["openni2"].available, schemes["openni2"].detail
    assert schemes["freenect"].available, schemes["freenect"].detail
    assert isinstance(stereorig.list_devices(), list)  # no hardware here: may be empty, must not fail


@pytest.mark.parametrize("uri, error", [("/dev/video0", ValueError), ("nosuch://0", ValueError), (3, TypeError)])
def test_bad_uris(uri: object, error: type) -> None:
    with pytest.raises(error):
        stereorig.open(uri)  # type: ignore[arg-type]


def test_missing_device_is_an_oserror() -> None:
    with pytest.raises(stereorig.DeviceError) as info:
        stereorig.open("openni2://no/such@device")
    assert isinstance(info.value, OSError)
    assert "openni2://no/such@device" in str(info.value)


def test_unknown_option_is_rejected() -> None:
    with pytest.raises(ValueError, match="sped"):
        stereorig.open(DUMMY, sped=2)


def test_dummy_streams_depth_and_colour() -> None:
    with stereorig.open(DUMMY) as cam:
        assert {"depth", "color"} <= set(cam.streams)
        depth_modes = cam.streams["depth"].modes
        assert stereorig.VideoMode(320, 240, 30, "depth_1mm") in depth_modes
        cam.start(["depth", "color"])
        assert cam.active_modes["depth"] == stereorig.VideoMode(320, 240, 30, "depth_1mm")
        sets = [cam.read(timeout=2.0) for _ in range(5)]
        now = time.monotonic()
    previous = None
    for fs in sets:
        assert fs is not None and len(fs) == 2 and "depth" in fs and "ir" not in fs
        d, c = fs.depth, fs.color
        assert d.data.shape == (240, 320) and d.data.dtype == np.uint16 and d.format == "depth_1mm"
        assert c.data.shape == (240, 320, 3) and c.data.dtype == np.uint8 and c.format == "rgb888"
        assert d.depth_scale == 0.001 and c.depth_scale is None
        assert not d.data.flags.writeable  # a view of the driver's buffer
        assert 0 < now - d.host_time < 10
        if previous is not None:
            assert fs.index == previous.index + 1
            assert fs.depth.index > previous.depth.index
            assert fs.depth.timestamp > previous.depth.timestamp
        previous = fs
    assert np.count_nonzero(sets[-1].depth.data) > 0


def test_frames_outlive_the_device_without_copies() -> None:
    cam = stereorig.open(DUMMY)
    cam.start(["depth"])
    fs = cam.read(timeout=2.0)
    view = fs.depth.data
    again = fs.depth.data
    assert np.shares_memory(view, again)  # both are views of the one driver buffer
    expected = view.copy()
    cam.close()
    del fs
    np.testing.assert_array_equal(view, expected)  # the array keeps the buffer alive


def test_iteration_latest_mode_and_stats() -> None:
    with stereorig.open(DUMMY) as cam:
        cam.start(["depth"], latest=True)
        first = cam.read(timeout=2.0)
        time.sleep(0.25)  # ~7 sets arrive at 30 fps; latest mode keeps only the newest
        newest = cam.read(timeout=2.0)
        assert newest.index - first.index >= 4
        assert cam.stats.skipped >= 3 and cam.stats.dropped == 0
        for n, fs in enumerate(cam):
            assert fs.depth is not None
            if n == 2:
                break


def test_read_releases_the_gil() -> None:
    with stereorig.open(DUMMY) as cam:
        cam.start(["depth"])
        ticks = 0
        stop = threading.Event()

        def spin() -> None:
            nonlocal ticks
            while not stop.is_set():
                ticks += 1

        t = threading.Thread(target=spin)
        t.start()
        try:
            start = time.monotonic()
            for _ in range(6):
                cam.read(timeout=2.0)
            elapsed = time.monotonic() - start
        finally:
            stop.set()
            t.join()
        assert elapsed > 0.1  # reads waited for the camera...
        assert ticks > 1000  # ...while the other Python thread kept running


def test_errors_after_stop_and_reopen() -> None:
    cam = stereorig.open(DUMMY)
    with pytest.raises(stereorig.DeviceError, match="not streaming"):
        cam.read(timeout=0.1)
    cam.start(["depth"])
    assert cam.read(timeout=2.0) is not None
    cam.stop()
    cam.stop()  # idempotent
    with pytest.raises(stereorig.DeviceError):
        cam.read(timeout=0.1)
    with pytest.raises(stereorig.DeviceError, match="unsupported depth mode"):
        cam.start(["depth"], modes={"depth": (1234, 567)})
    with pytest.raises(ValueError):
        cam.start(["depth"], modes={"color": (320, 240)})
    with pytest.raises(TypeError):
        cam.start("depth")
    cam.close()
    with stereorig.open(DUMMY) as again:
        again.start(["depth"])
        assert again.read(timeout=2.0) is not None


def test_intrinsics_without_field_of_view_fail_loudly() -> None:
    # Debian's Dummy driver reports no field of view and OpenNI2 carries no calibration: no made-up camera.
    with stereorig.open(DUMMY) as cam:
        cam.start(["depth"])
        with pytest.raises(stereorig.DeviceError, match="field of view"):
            cam.intrinsics("depth")
        with pytest.raises(ValueError):
            cam.intrinsics("sonar")


def test_directory_recording_is_lossless(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    with stereorig.open(DUMMY) as cam, stereorig.DirectoryRecorder(str(out)) as rec:
        cam.start(["depth", "color"])
        kept = []
        for _ in range(4):
            fs = cam.read(timeout=2.0)
            rec.write(fs)
            kept.append((fs.depth.data.copy(), fs.color.data.copy(), fs.depth.timestamp, fs.depth.index))
    rows = list(csv.DictReader(open(out / "frames.csv")))
    assert len(rows) == 8
    for i, (depth, colour, stamp, index) in enumerate(kept):
        d_row = next(r for r in rows if r["set"] == str(i) and r["stream"] == "depth")
        assert float(d_row["timestamp"]) == pytest.approx(stamp, abs=1e-9)
        assert int(d_row["index"]) == index
        np.testing.assert_array_equal(stereorig.imread(out / d_row["file"]), depth)
        np.testing.assert_array_equal(stereorig.imread(out / f"color/{i:06d}.png"), colour)


def test_cli_snapshot_and_record(tmp_path: Path) -> None:
    # .oni recording and playback are tested with the virtual camera (test_devices_virtual_camera.py).
    snap = run_cli("snapshot", DUMMY, "-o", tmp_path / "snap")
    assert snap.returncode == 0, snap.stderr
    for name in ("depth.png", "depth_colormap.png", "color.png"):
        assert (tmp_path / "snap" / name).is_file(), name
    assert stereorig.imread(tmp_path / "snap" / "depth.png").dtype == np.uint16
    assert "no depth intrinsics" in snap.stderr  # Dummy has no field of view (the virtual camera test has)

    rec = run_cli("record", DUMMY, "-o", tmp_path / "dir", "--frames", 5)
    assert rec.returncode == 0, rec.stderr
    assert "5 frame sets" in rec.stdout and "0 dropped" in rec.stdout
    assert len(list(csv.DictReader(open(tmp_path / "dir" / "frames.csv")))) == 10
    again = run_cli("record", DUMMY, "-o", tmp_path / "dir", "--frames", 1)
    assert again.returncode == 1 and "already" in again.stderr

    listing = run_cli("devices")
    assert listing.returncode == 0 and "openni2://" in listing.stdout
    bad = run_cli("record", DUMMY, "-o", tmp_path / "x", "--streams", "depth,sonar")
    assert bad.returncode == 2 and "sonar" in bad.stderr
