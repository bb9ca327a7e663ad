"""Recordings as calibration input: a rig recording in the portable format, written here by hand from OpenCV's
stereo chessboard pairs (left -> color/, right -> color_1/, frames.csv), calibrates exactly like the same images
given directly, and plays back through playback:// as left/right pairs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stereorig

PAIRS = ["01", "02", "03", "04", "05", "06", "07", "08"]


@pytest.fixture(scope="module")
def rig_recording(tmp_path_factory: pytest.TempPathFactory, opencv_data: Path) -> Path:
    out = tmp_path_factory.mktemp("rig") / "session"
    rows = ["set,stream,index,timestamp,host_time,file"]
    for k, pair in enumerate(PAIRS):
        for stream, side in (("color", "left"), ("color_1", "right")):
            image = stereorig.imread(opencv_data / f"{side}{pair}.jpg", "color")
            (out / stream).mkdir(parents=True, exist_ok=True)
            stereorig.imwrite(out / stream / f"{k:06d}.png", image)
            rows.append(f"{k},{stream},{k},{k / 30:.9f},{100 + k / 30:.9f},{stream}/{k:06d}.png")
    (out / "frames.csv").write_text("\n".join(rows) + "\n")
    return out


def run_cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=300
    )


def test_recording_images_lists_one_camera(rig_recording: Path) -> None:
    left = stereorig.recordings.recording_images(str(rig_recording))
    right = stereorig.recordings.recording_images(str(rig_recording), sensor=1)
    assert len(left) == len(right) == len(PAIRS)
    assert all("/color/" in p for p in left) and all("/color_1/" in p for p in right)
    assert len(stereorig.recordings.recording_images(str(rig_recording), every=3)) == 3
    with pytest.raises(ValueError, match="'ir'"):
        stereorig.recordings.recording_images(str(rig_recording), "ir")


def test_stereo_calibrate_from_a_recording_matches_the_images(
    rig_recording: Path, opencv_data: Path, tmp_path: Path
) -> None:
    from_rec = run_cli(
        "stereo-calibrate", "--size", "9x6", "--square", 0.025, "--recording", rig_recording, "-o", tmp_path / "a"
    )
    assert from_rec.returncode == 0, from_rec.stderr
    left = [opencv_data / f"left{p}.jpg" for p in PAIRS]
    right = [opencv_data / f"right{p}.jpg" for p in PAIRS]
    from_images = run_cli(
        "stereo-calibrate", "--size", "9x6", "--square", 0.025, "--left", *left, "--right", *right, "-o", tmp_path / "b"
    )
    assert from_images.returncode == 0, from_images.stderr
    a = json.loads((tmp_path / "a" / "report.json").read_text())
    b = json.loads((tmp_path / "b" / "report.json").read_text())
    assert a["rms"] == pytest.approx(b["rms"], abs=1e-9)  # PNG is lossless: the same pixels, the same result
    assert a["baseline_m"] == pytest.approx(b["baseline_m"], abs=1e-12)
    bad = run_cli(
        "stereo-calibrate",
        "--size",
        "9x6",
        "--square",
        0.025,
        "--recording",
        rig_recording,
        "--left",
        *left,
        "-o",
        tmp_path / "c",
    )
    assert bad.returncode == 2 and "--recording" in bad.stderr


def test_calibrate_accepts_a_recording_folder(rig_recording: Path, tmp_path: Path) -> None:
    proc = run_cli(
        "calibrate", "--size", "9x6", "--square", 0.025, rig_recording, "--every", 2, "-o", tmp_path / "left.yaml"
    )
    assert proc.returncode == 0, proc.stderr
    assert stereorig.load_camera(tmp_path / "left.yaml").size == (640, 480)


def test_a_rig_recording_plays_back_as_pairs(rig_recording: Path, opencv_data: Path) -> None:
    with stereorig.open(f"playback://{rig_recording}", speed=0) as player:
        player.start()
        pairs = list(player)
    assert len(pairs) == len(PAIRS)
    for k, p in enumerate(pairs):
        assert p.left.sensor == 0 and p.right.sensor == 1 and p.skew == 0.0
        np.testing.assert_array_equal(p.right.data, stereorig.imread(opencv_data / f"right{PAIRS[k]}.jpg", "color"))
