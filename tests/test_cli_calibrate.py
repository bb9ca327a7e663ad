"""``stereorig calibrate``: outputs, report keys, plots, and one-line errors."""

from __future__ import annotations

import glob
import json
import subprocess
import sys
from pathlib import Path

import stereorig

DATA = "/usr/share/doc/opencv-doc/examples/data"


def cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=300
    )


def left_images() -> list[str]:
    return sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))


def test_calibrate_writes_camera_report_and_plots(tmp_path: Path) -> None:
    out = tmp_path / "left.yaml"
    r = cli(
        "calibrate",
        "--size",
        "9x6",
        "--square",
        "0.025",
        *left_images(),
        "-o",
        out,
        "--report",
        tmp_path / "report.json",
        "--plots",
        tmp_path / "plots",
        "--name",
        "left",
    )
    assert r.returncode == 0, r.stderr
    assert "RMS reprojection error" in r.stdout and "<- worst" in r.stdout and "coverage (ROS)" in r.stdout
    camera = stereorig.load_camera(out)
    assert camera.model == "plumb_bob" and camera.name == "left" and stereorig.detect_calibration_format(out) == "ros"
    report = json.loads((tmp_path / "report.json").read_text())
    assert {"rms", "per_view_rms", "rejected", "std"} <= set(report)
    assert report["rms"] <= 0.17 and len(report["per_view_rms"]) == 13 and report["rejected"] == []
    assert set(report["per_view_rms"]) == set(left_images())
    assert report["std"]["fx"] > 0
    pngs = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert pngs == ["coverage.png", "per_view_error.png", "residuals.png", "uncertainty.png"]


def test_calibrate_options_and_formats(tmp_path: Path) -> None:
    out = tmp_path / "cam.yml"
    r = cli(
        "calibrate",
        "-s",
        "9x6",
        "-q",
        "0.025",
        *left_images()[:8],
        "-o",
        out,
        "--format",
        "opencv",
        "--zero-tangent-dist",
        "-k",
        "2",
        "--fix-aspect-ratio",
        "--robust",
        "huber:1.0",
        "--reject-outliers",
        "4",
    )
    assert r.returncode == 0, r.stderr
    cam = stereorig.load_camera(out)
    assert cam.params[0] == cam.params[1] and list(cam.params[6:]) == [0.0, 0.0, 0.0]
    assert "(held)" in r.stdout


def test_calibrate_errors_are_one_line(tmp_path: Path) -> None:
    r = cli("calibrate", "--size", "7x5", "--square", "0.025", *left_images()[:4], "-o", tmp_path / "x.yaml")
    assert r.returncode == 1 and len(r.stderr.splitlines()) == 1 and "found in 0 of 4" in r.stderr
    r = cli("calibrate", "--size", "9x6", "--square", "0.025", *left_images()[:2], "-o", tmp_path / "x.yaml")
    assert r.returncode == 1 and "at least 3" in r.stderr and "Traceback" not in r.stderr
    r = cli("calibrate", "--size", "nine", "--square", "0.025", left_images()[0], "-o", tmp_path / "x.yaml")
    assert r.returncode == 2 and "COLSxROWS" in r.stderr
    r = cli("calibrate", "--size", "9x6", "--square", "0.025", "--robust", "tukey", left_images()[0], "-o", "x")
    assert r.returncode == 2
    r = cli("calibrate", "--size", "9x6", "--square", "0.025", tmp_path / "missing.jpg", "-o", "x")
    assert r.returncode == 1 and "no such file" in r.stderr
    assert not (tmp_path / "x.yaml").exists()
