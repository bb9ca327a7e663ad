"""playback:// and stereo:// from Python: a recording made from Debian's OpenNI2 Dummy camera with
`stereorig record` replays the recorded pixels and timestamps; two recordings pair into a stereo rig."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stereorig


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rec") / "dummy"
    proc = subprocess.run(
        [sys.executable, "-m", "stereorig", "record", "openni2://Dummy", "-o", str(out), "--frames", "8"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    return out


def test_replays_the_recorded_frames(recording: Path) -> None:
    rows = list(csv.DictReader(open(recording / "frames.csv")))
    with stereorig.open(f"playback://{recording}", speed=0) as player:
        assert set(player.streams) == {"depth", "color"}
        mode = player.streams["depth"].default_mode
        assert (mode.width, mode.height, mode.format) == (320, 240, "depth_1mm")
        stamps = sorted(float(r["timestamp"]) for r in rows if r["stream"] == "depth")
        assert mode.fps == pytest.approx(1.0 / float(np.median(np.diff(stamps))), abs=0.01)  # the recorded rate
        player.start()
        sets = list(player)  # iteration ends with the recording
    assert len(sets) == 8 and [s.index for s in sets] == list(range(8))
    for s in sets:
        for frame in s:
            row = next(r for r in rows if int(r["set"]) == s.index and r["stream"] == frame.stream)
            assert frame.timestamp == pytest.approx(float(row["timestamp"]), abs=1e-9)
            assert frame.index == int(row["index"])
            np.testing.assert_array_equal(frame.data, stereorig.imread(recording / row["file"]))


def test_real_time_pacing(recording: Path) -> None:
    with stereorig.open(f"playback://{recording}") as player:  # speed 1: as recorded, about 30 sets/s
        player.start(["depth"])
        first = player.read(timeout=2.0)
        for _ in range(6):
            last = player.read(timeout=2.0)
        wall = last.depth.host_time - first.depth.host_time
        recorded = last.depth.timestamp - first.depth.timestamp
    assert wall == pytest.approx(recorded, abs=0.05)


def test_a_rig_of_two_recordings(recording: Path) -> None:
    uri = f"playback://{recording}?speed=0"
    with stereorig.open("stereo://", left=uri, right=uri) as rig:
        rig.start(["color"])
        pairs = list(rig)
    assert len(pairs) == 8
    for p in pairs:
        assert p.skew == 0.0 and p.left.sensor == 0 and p.right.sensor == 1
        np.testing.assert_array_equal(p.left.data, p.right.data)


def test_errors(recording: Path, tmp_path: Path) -> None:
    with pytest.raises(stereorig.DeviceError, match="no such recording"):
        stereorig.open(f"playback://{tmp_path / 'nothing'}")
    with pytest.raises(ValueError, match="loops"):
        stereorig.open(f"playback://{recording}", loops=True)
    with stereorig.open(f"playback://{recording}") as player:
        with pytest.raises(stereorig.DeviceError, match="no ir stream"):
            player.start(["ir"])
    with stereorig.open("openni2://Dummy") as cam:
        cam.start(["depth"])
        cam.read(timeout=2.0)
        with pytest.raises(stereorig.DeviceTimeout) as info:
            cam.read(timeout=0.0)  # nothing is queued this instant
        assert isinstance(info.value, TimeoutError) and isinstance(info.value, stereorig.DeviceError)
