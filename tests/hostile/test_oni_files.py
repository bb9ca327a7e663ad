"""OpenNI2 recordings that are not what they seem, and recordings that replace one: a file that is no .oni, or an
.oni cut short, is named or played as far as it goes (never a hang or a crash); `record -o x.oni` replaces an
existing x.oni only once the new recording is finished, and a record killed half-way leaves the old one as it was.

Recordings come from stereorig's OpenNI2 virtual camera through Debian's real libOniFile (each in a subprocess
with a time limit).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import stereorig

PLAY = """
import sys, stereorig
n = 0
try:
    with stereorig.open("openni2://" + sys.argv[1], speed=0) as player:
        player.start(["depth"])
        while player.read(timeout=2.0) is not None:
            n += 1
except stereorig.DeviceError as e:
    print("refused", n, str(e))
else:
    print("played", n)
"""


@pytest.fixture(scope="module")
def tree(tmp_path_factory: pytest.TempPathFactory) -> str:
    return stereorig.virtual_camera.make_openni2_tree(str(tmp_path_factory.mktemp("openni2_tree")))


def record(tree: str, out: Path, frames: int, *options: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "stereorig", "record", stereorig.virtual_camera.URI, "-o", str(out),
               "--frames", str(frames), *options]  # fmt: skip
    env = stereorig.virtual_camera.environment(tree)
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)


def play(tree: str, oni: Path) -> list[str]:
    env = stereorig.virtual_camera.environment(tree)
    r = subprocess.run([sys.executable, "-c", PLAY, str(oni)], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout.split(maxsplit=2)


@pytest.fixture(scope="module")
def recording(tree: str, tmp_path_factory: pytest.TempPathFactory) -> Path:
    oni = tmp_path_factory.mktemp("oni") / "vcam.oni"
    r = record(tree, oni, 10)
    assert r.returncode == 0, r.stderr
    return oni


@pytest.mark.parametrize("content", [b"", b"garbage", bytes(4096)])
def test_a_file_that_is_no_recording_is_named(tree: str, tmp_path: Path, content: bytes) -> None:
    oni = tmp_path / "not.oni"
    oni.write_bytes(content)
    kind, n, message = play(tree, oni)
    assert kind == "refused" and n == "0" and f"openni2://{oni}: not a readable OpenNI2 recording" in message


@pytest.fixture(scope="module")
def whole(tree: str, recording: Path) -> int:
    kind, n = play(tree, recording)[:2]
    assert kind == "played"
    return int(n)


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_a_cut_recording_plays_as_far_as_it_goes(
    tree: str, recording: Path, whole: int, tmp_path: Path, fraction: float
) -> None:
    data = recording.read_bytes()
    cut = tmp_path / "cut.oni"
    cut.write_bytes(data[: int(len(data) * fraction)])
    kind, n, *rest = play(tree, cut)
    assert whole >= 10 and kind in ("played", "refused") and int(n) <= whole, (kind, n, rest, whole)
    if kind == "refused":
        assert str(cut) in rest[0]


def test_record_replaces_an_old_recording_only_when_done(tree: str, recording: Path, tmp_path: Path) -> None:
    old = tmp_path / "take.oni"
    old.write_bytes(recording.read_bytes())
    before = old.read_bytes()
    # A record killed while it writes: the old file is untouched, its partial temporary is hidden beside it.
    command = [sys.executable, "-m", "stereorig", "record", stereorig.virtual_camera.URI, "-o", str(old),
               "--frames", "100000", "--overwrite"]  # fmt: skip
    proc = subprocess.Popen(command, env=stereorig.virtual_camera.environment(tree), stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".take") for p in tmp_path.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert old.read_bytes() == before
    # A record that finishes replaces it, and leaves no temporary.
    for p in tmp_path.glob(".take*"):
        p.unlink()
    r = record(tree, old, 4, "--overwrite")
    assert r.returncode == 0, r.stderr
    assert old.read_bytes() != before and sorted(p.name for p in tmp_path.iterdir()) == ["take.oni"]
    kind, n = play(tree, old)[:2]
    assert kind == "played" and int(n) >= 4
