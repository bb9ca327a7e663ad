"""``stereorig stereo-calibrate`` and ``stereorig rectify``: files written, report keys, errors."""

from __future__ import annotations

import glob
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=600
    )


def test_stereo_calibrate_then_rectify(tmp_path: Path) -> None:
    left = sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))
    right = [p.replace("left", "right") for p in left]
    out = tmp_path / "rig"
    r = cli("stereo-calibrate", "--size", "9x6", "--square", "0.025", "--left", *left, "--right", *right, "-o", out)
    assert r.returncode == 0, r.stderr
    report = json.loads((out / "report.json").read_text())
    assert {"rms", "per_pair_rms", "baseline_m", "baseline_std_m", "rectified_vertical_error_px"} <= set(report)
    assert report["rms"] <= 0.19 and report["rectified_vertical_error_px"]["rms"] < 0.2
    assert stereorig.detect_calibration_format(out / "stereo.yml") == "opencv"
    rig = stereorig.load_calibration(out / "stereo.yml")
    assert len(rig.cameras) == 2 and rig.rectification is not None
    right_cam = stereorig.load_camera(out / "right.yaml")
    assert right_cam.P[0, 3] < 0  # Tx = -fx' B
    rect_out = tmp_path / "rect"
    r = cli("rectify", "--calib", out, left[0], right[0], "-o", rect_out)
    assert r.returncode == 0, r.stderr
    pair = stereorig.imread(rect_out / "side_by_side.png")
    assert pair.shape == (480, 1280, 3)
    assert np.array_equal(pair[0, 10], [255, 32, 32])


def test_stereo_cli_errors(tmp_path: Path) -> None:
    left = sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))
    right = [p.replace("left", "right") for p in left]
    r = cli("stereo-calibrate", "-s", "9x6", "-q", "0.025", "--left", *left[:4], "--right", *right[:3], "-o", tmp_path)
    assert r.returncode == 1 and "one image per --left image" in r.stderr and len(r.stderr.splitlines()) == 1
    r = cli("rectify", "--calib", tmp_path / "nothing", left[0], right[0], "-o", tmp_path / "o")
    assert r.returncode == 1 and "Traceback" not in r.stderr
