"""Full disk: every writer raises naming the file and the cause, and the file that was there stays as it was.

Runs on a 1 MiB tmpfs mounted by the test (CI runs as root; elsewhere the cases skip, saying why). The disk is
filled with a filler file after the old outputs are written, so each new write runs out of space part way.
"""

from __future__ import annotations

import os
import subprocess
import sys
import uuid
from pathlib import Path
from typing import Callable, Iterator

import numpy as np
import pytest

import stereorig

DATA = Path("/usr/share/doc/opencv-doc/examples/data")
CAMERA = stereorig.CameraModel([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]], [0.1, -0.05, 0, 0, 0], size=(640, 480))


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Callable[[str], Path]]:
    """mount(size) -> a fresh tmpfs of that size ("1m"), unmounted after the test. Needs root, as CI runs;
    elsewhere the test skips, saying why."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (CI runs as root)")
    mounts: list[Path] = []

    def mount(size: str = "1m") -> Path:
        path = tmp_path / f"disk-{uuid.uuid4().hex[:8]}"
        path.mkdir()
        subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], check=True)
        mounts.append(path)
        return path

    try:
        yield mount
    finally:
        for path in mounts:
            subprocess.run(["umount", "-l", str(path)], check=True)


@pytest.fixture
def disk(small_disk: Callable[[str], Path]) -> Path:
    return small_disk("1m")


def fill(disk: Path) -> None:
    with open(disk / "filler", "wb", buffering=0) as f:  # unbuffered: close() has nothing left to fail on
        for size in (65536, 4096, 512, 1):
            try:
                while True:
                    f.write(b"\0" * size)
            except OSError:
                pass


def noise(h: int, w: int, dtype: type = np.uint8) -> np.ndarray:  # incompressible: PNG cannot shrink it
    rng = np.random.default_rng(1)
    if dtype is np.float32:
        return rng.random((h, w), dtype=np.float32)
    return rng.integers(0, np.iinfo(dtype).max, (h, w), dtype=dtype)


Writer = Callable[[Path], None]
WRITERS: dict[str, tuple[str, Writer]] = {
    "camera yaml": ("cam.yaml", lambda p: stereorig.save_camera(CAMERA, p)),
    "camera xml": ("cam.xml", lambda p: stereorig.save_camera(CAMERA, p, "opencv")),
    "png": ("img.png", lambda p: stereorig.imwrite(p, noise(480, 640))),
    "png 16-bit": ("depth.png", lambda p: stereorig.imwrite(p, noise(480, 640, np.uint16))),
    "pfm": ("disp.pfm", lambda p: stereorig.imwrite(p, noise(480, 640, np.float32))),
    "tiff float": ("disp.tif", lambda p: stereorig.imwrite(p, noise(480, 640, np.float32))),
    "ply": ("cloud.ply", lambda p: stereorig.write_ply(p, np.random.default_rng(2).random((100000, 3)))),
    "pcd": ("cloud.pcd", lambda p: stereorig.write_pcd(p, np.random.default_rng(3).random((100000, 3)))),
    "bytes": ("blob.bin", lambda p: stereorig.write_file_atomically(p, os.urandom(300000))),
}


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_a_full_disk_leaves_the_old_file_and_names_the_cause(disk: Path, kind: str) -> None:
    name, write = WRITERS[kind]
    target = disk / name
    target.write_bytes(b"the user's old file\n")
    fill(disk)
    with pytest.raises(OSError) as info:
        write(target)
    message = str(info.value)
    assert name in message and "No space left on device" in message, message
    assert target.read_bytes() == b"the user's old file\n"
    assert sorted(p.name for p in disk.iterdir()) == sorted([name, "filler"])  # no temporary left


def test_a_full_disk_fails_the_command_and_keeps_the_old_camera_file(disk: Path, tmp_path: Path) -> None:
    src = tmp_path / "in.yaml"
    stereorig.save_camera(CAMERA, src)
    out = disk / "cam.yaml"
    out.write_text("old\n")
    fill(disk)
    command = [sys.executable, "-m", "stereorig", "convert", str(src), str(out), "-f", "ros"]
    r = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, r
    assert r.stderr.count("\n") == 1 and "No space left on device" in r.stderr, r.stderr
    assert out.read_text() == "old\n"


def test_a_full_disk_leaves_no_disparity_file_behind(disk: Path) -> None:
    fill(disk)
    out = disk / "d.pfm"
    left, right = DATA / "aloeL.jpg", DATA / "aloeR.jpg"
    r = subprocess.run(
        [sys.executable, "-m", "stereorig", "disparity", str(left), str(right), "-o", str(out), "--num-disparities"]
        + ["16"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 1, r
    assert "No space left on device" in r.stderr and "valid" not in r.stdout, (r.stdout, r.stderr)
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_a_recording_that_runs_out_of_space_fails_and_keeps_its_complete_sets(
    small_disk: Callable[[str], Path],
) -> None:
    out = small_disk("512k") / "rec"  # fills after about 40 sets of the Dummy device (30 per second)
    command = [sys.executable, "-m", "stereorig", "record", "openni2://Dummy", "-o", str(out), "--frames", "1000"]
    r = subprocess.run(command, capture_output=True, text=True, timeout=120)
    errors = [line for line in r.stderr.splitlines() if not line.startswith("stereorig: note:")]
    assert r.returncode == 1 and len(errors) == 1 and "No space left on device" in errors[0], r.stderr
    with stereorig.open(f"playback://{out}", speed=0) as player:
        player.start()
        replayed = sum(1 for _ in player)
    listed = {line.split(",")[0] for line in (out / "frames.csv").read_text().splitlines()[1:]}
    assert replayed >= 1 and replayed == len(listed), (replayed, len(listed))
