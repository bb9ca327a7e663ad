"""Recordings survive their recorder: SIGKILL, a cut index, overwrite; playback refuses indices that lie."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import stereorig
from recording_files import index_rows, write_depth_recording


def record(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "stereorig", "record", "openni2://Dummy", "-o", str(out), *extra],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def replay(directory: Path) -> int:
    with stereorig.open(f"playback://{directory}", speed=0) as player:
        player.start()
        return sum(1 for _ in player)


def wait_for_sets(out: Path, n: int, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        csv = out / "frames.csv"
        if csv.exists() and csv.read_text().count("\n") > n * 2:
            return
        time.sleep(0.05)
    raise AssertionError(f"{out}: fewer than {n} sets after {timeout} s")


def test_a_killed_recorder_leaves_every_complete_set_replayable(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    proc = record(out)
    wait_for_sets(out, 5)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    text = (out / "frames.csv").read_text()
    complete = len({line.split(",")[0] for line in text.splitlines()[1:] if line.count(",") == 5})
    assert complete >= 5
    n = replay(out)
    assert n >= complete - 1  # at most the set being written when the kill came


def complete_recording(tmp_path: Path, frames: int = 6) -> Path:
    out = tmp_path / "rec"
    r = subprocess.run(
        [sys.executable, "-m", "stereorig", "record", "openni2://Dummy", "-o", str(out), "--frames", str(frames)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    return out


def test_a_cut_last_line_is_dropped_with_a_warning(tmp_path: Path) -> None:
    out = complete_recording(tmp_path)
    csv = out / "frames.csv"
    text = csv.read_text()
    sets = len({line.split(",")[0] for line in text.splitlines()[1:]})
    csv.write_text(text[: len(text) - 7])  # into the last line
    with pytest.warns(RuntimeWarning, match=r"cut .* replaying the \d+ complete frame sets"):
        n = replay(out)
    assert n == sets - 1
    with pytest.warns(RuntimeWarning, match="cut"):
        files = stereorig.recordings.recording_images(str(out), "depth")
    assert len(files) == sets - 1


def test_overwrite_keeps_the_old_recording_until_the_first_new_set(tmp_path: Path) -> None:
    out = complete_recording(tmp_path, frames=10)
    old = sorted(p.relative_to(out) for p in out.rglob("*.png"))
    rec = stereorig.DirectoryRecorder(str(out), overwrite=True)
    assert replay(out) == 10  # still whole while the new one has no set
    rec.close()
    assert replay(out) == 10 and sorted(p.relative_to(out) for p in out.rglob("*.png")) == old
    assert [p.name for p in tmp_path.iterdir()] == ["rec"]  # the unfinished new recording is gone

    with stereorig.open(f"playback://{out}", speed=0) as player:
        player.start()
        first_two = [player.read(timeout=5) for _ in range(2)]
    with stereorig.DirectoryRecorder(str(out), overwrite=True) as rec:
        for frames in first_two:
            rec.write(frames)
    assert replay(out) == 2
    names = {p.name for p in out.rglob("*.png")}
    assert names == {"000000.png", "000001.png"}  # no stale frame of the old recording
    assert [p.name for p in tmp_path.iterdir()] == ["rec"]


GOOD = index_rows(3)
BAD = {
    "parent path": ("2,depth,2,0.1,100.1,../../etc/passwd", "not a path inside the recording"),
    "absolute path": ("2,depth,2,0.1,100.1,/etc/passwd", "not a path inside the recording"),
    "NaN timestamp": ("2,depth,2,nan,100.1,depth/000002.png", "finite"),
    "inf host time": ("2,depth,2,0.1,inf,depth/000002.png", "finite"),
    "decreasing timestamp": ("2,depth,2,0.01,100.1,depth/000002.png", "earlier than the one before"),
    "absurd set number": ("1e300,depth,2,0.1,100.1,depth/000002.png", "set: expected an integer"),
    "negative set number": ("-5,depth,2,0.1,100.1,depth/000002.png", "set: expected an integer"),
    "huge set number": ("99999999999999999999,depth,2,0.1,100.1,depth/000002.png", "set: expected an integer"),
    "fractional index": ("2,depth,2.5,0.1,100.1,depth/000002.png", "index: expected an integer"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_playback_refuses_an_index_that_lies(tmp_path: Path, case: str) -> None:
    line, message = BAD[case]
    write_depth_recording(tmp_path, rows=[*GOOD[:2], line])
    with pytest.raises(stereorig.DeviceError, match=message) as info:
        stereorig.open(f"playback://{tmp_path}", speed=0)
    assert "frames.csv:4" in str(info.value)  # names the line
    with pytest.raises(OSError, match=message):
        stereorig.recordings.recording_images(str(tmp_path), "depth")


def test_a_fifo_index_is_refused_at_once(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "frames.csv")
    t0 = time.monotonic()
    with pytest.raises(stereorig.DeviceError, match="not a regular file"):
        stereorig.open(f"playback://{tmp_path}", speed=0)
    assert time.monotonic() - t0 < 5


def test_the_good_index_plays(tmp_path: Path) -> None:
    write_depth_recording(tmp_path)
    assert replay(tmp_path) == 3
