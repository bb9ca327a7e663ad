"""``stereorig disparity``: outputs, options, errors, and the rectify + point cloud path with a calibration."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import List

import numpy as np
import pytest

import stereorig
from stereorig.cli.main import main
from stereorig.pointcloud import read_ply

STEREO_DATA = Path(__file__).resolve().parent / "data" / "middlebury"
TEDDY = STEREO_DATA / "teddy"


def run_cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=120
    )


def test_disparity_pfm_and_png(tmp_path: Path) -> None:
    r = run_cli(
        "disparity", TEDDY / "left.png", TEDDY / "right.png", "-o", tmp_path / "d.pfm", "--png", tmp_path / "d.png"
    )
    assert r.returncode == 0, r.stderr
    d = stereorig.imread(tmp_path / "d.pfm")
    assert d.shape == (375, 450) and d.dtype == np.float32
    expected = stereorig.StereoSGM().compute(
        stereorig.imread(TEDDY / "left.png"), stereorig.imread(TEDDY / "right.png")
    )
    np.testing.assert_array_equal(d, expected)
    png = stereorig.imread(tmp_path / "d.png")
    assert png.shape == (375, 450, 3) and png.dtype == np.uint8
    assert "100.0% valid" in r.stdout and str(tmp_path / "d.png") in r.stdout


def test_options_reach_the_matcher(tmp_path: Path) -> None:
    out = tmp_path / "d.pfm"
    assert (
        main(
            [
                "disparity",
                str(TEDDY / "left.png"),
                str(TEDDY / "right.png"),
                "-o",
                str(out),
                "--num-disparities",
                "48",
                "--min-disparity",
                "8",
                "--paths",
                "4",
                "--no-fill",
            ]
        )
        == 0
    )
    d = stereorig.imread(out)
    ref = stereorig.StereoSGM(min_disparity=8, num_disparities=48, paths=4, fill=False).compute(
        stereorig.imread(TEDDY / "left.png"), stereorig.imread(TEDDY / "right.png")
    )
    np.testing.assert_array_equal(d, ref)
    assert np.isnan(d).any() and np.nanmin(d) >= 8 - 0.5


@pytest.mark.parametrize(
    "args, status, message",
    [
        (["--paths", "6"], 2, "invalid choice"),
        (["--num-disparities", "0"], 2, "positive integer"),
        (["--cloud", "c.ply"], 2, "--cloud needs --calib"),
    ],
)
def test_usage_errors(tmp_path: Path, args: List[str], status: int, message: str) -> None:
    r = run_cli("disparity", TEDDY / "left.png", TEDDY / "right.png", "-o", tmp_path / "d.pfm", *args)
    assert r.returncode == status and message in r.stderr and "Traceback" not in r.stderr


def test_missing_and_mismatched_inputs(tmp_path: Path) -> None:
    r = run_cli("disparity", tmp_path / "none.png", TEDDY / "right.png", "-o", tmp_path / "d.pfm")
    assert r.returncode == 1 and "no such file" in r.stderr
    small = tmp_path / "small.png"
    stereorig.imwrite(small, np.zeros((20, 30), np.uint8))
    r = run_cli("disparity", TEDDY / "left.png", small, "-o", tmp_path / "d.pfm")
    assert r.returncode == 1 and "small.png" in r.stderr and len(r.stderr.splitlines()) == 1


def write_stereo_calibration(path: Path, width: int, height: int, f: float, baseline: float) -> np.ndarray:
    """An ideal rectified pair (pinhole, identity rotations) saved with its rectification; returns Q."""
    K = np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])
    cal = stereorig.Calibration()
    cal.cameras = [
        stereorig.CameraModel(K, size=(width, height), model="pinhole", name="left"),
        stereorig.CameraModel(K, size=(width, height), model="pinhole", name="right"),
    ]
    cal.cam_from_prev = [stereorig.Rigid3(np.eye(3), np.array([-baseline, 0.0, 0.0]))]
    rect = stereorig.StereoRectification()
    rect.R1 = np.eye(3)
    rect.R2 = np.eye(3)
    rect.P1 = np.hstack([K, np.zeros((3, 1))])
    rect.P2 = np.hstack([K, np.array([[-f * baseline], [0], [0]])])
    Q = np.array([[1, 0, 0, -K[0, 2]], [0, 1, 0, -K[1, 2]], [0, 0, 0, f], [0, 0, 1 / baseline, 0]])
    rect.Q = Q
    cal.rectification = rect
    stereorig.save_calibration(cal, path, format="opencv")
    return Q


def test_calib_rectifies_and_writes_cloud(tmp_path: Path) -> None:
    # A fronto-parallel textured plane at disparity 12: with f = 400 px and a 0.1 m baseline, Z = 3.33 m.
    rng = np.random.default_rng(1)
    tex = rng.integers(0, 256, size=(120, 224), dtype=np.int64)
    tex = ((tex + np.roll(tex, 1, 1) + np.roll(tex, 1, 0)) // 3).astype(np.uint8)
    right, left = tex[:, 16:176], tex[:, 4:164]
    stereorig.imwrite(tmp_path / "l.png", left)
    stereorig.imwrite(tmp_path / "r.png", right)
    calib = tmp_path / "stereo.yml"
    write_stereo_calibration(calib, 160, 120, 400.0, 0.1)
    r = run_cli(
        "disparity",
        tmp_path / "l.png",
        tmp_path / "r.png",
        "-o",
        tmp_path / "d.pfm",
        "--calib",
        calib,
        "--cloud",
        tmp_path / "c.ply",
        "--num-disparities",
        "32",
    )
    assert r.returncode == 0, r.stderr
    v = read_ply(tmp_path / "c.ply")
    assert len(v) > 0.9 * 160 * 120 and f"{len(v)} points" in r.stdout
    assert abs(np.median(v["z"]) - 400.0 * 0.1 / 12.0) < 0.02
    assert {"red", "green", "blue"} <= set(v.dtype.names or ())


def test_calib_size_mismatch(tmp_path: Path) -> None:
    calib = tmp_path / "stereo.yml"
    write_stereo_calibration(calib, 640, 480, 500.0, 0.1)
    r = run_cli("disparity", TEDDY / "left.png", TEDDY / "right.png", "-o", tmp_path / "d.pfm", "--calib", calib)
    assert r.returncode == 1 and "640 x 480" in r.stderr
