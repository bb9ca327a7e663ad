"""The command line checks every output path before it starts work, and a failing command leaves nothing behind."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path("/usr/share/doc/opencv-doc/examples/data")
LEFT = [str(DATA / f"left0{k}.jpg") for k in range(1, 5)]
CALIBRATE = ["calibrate", "--size", "9x6", "--square", "0.025", *LEFT]
DISPARITY = ["disparity", str(DATA / "aloeL.jpg"), str(DATA / "aloeR.jpg"), "--num-disparities", "16"]


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "stereorig", *args], capture_output=True, text=True, timeout=300)


def files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize(
    "args,flag",
    [
        ([*CALIBRATE, "-o", "{t}/new/cam.yaml", "--report", "{t}/missing/report.json"], "--report"),
        ([*CALIBRATE, "-o", "{t}/cam.yaml", "--plots", "{t}/a_file"], "--plots"),
        ([*CALIBRATE, "-o", "{t}"], "-o"),
        ([*DISPARITY, "-o", "{t}/d.pfm", "--png", "{t}/x/y.png"], "--png"),
        ([*DISPARITY, "-o", "{t}/missing/d.pfm"], "-o"),
        ([*DISPARITY, "-o", "{t}/d.pfm", "--cloud", "{t}/nowhere/c.ply", "--calib", str(DATA / "stereo_calib.xml")],
         "--cloud"),
    ],
    ids=["report-folder", "plots-is-a-file", "out-is-a-folder", "png-folder", "out-folder", "cloud-folder"],
)  # fmt: skip
def test_a_bad_output_fails_before_any_work_and_leaves_nothing(tmp_path: Path, args: list[str], flag: str) -> None:
    (tmp_path / "a_file").write_text("x")
    before = files(tmp_path)
    r = cli(*[a.replace("{t}", str(tmp_path)) for a in args])
    assert r.returncode == 1, r
    assert r.stderr.startswith(f"stereorig: error: {flag}: ") and r.stderr.count("\n") == 1, r.stderr
    assert "wrote" not in r.stdout and "valid" not in r.stdout, r.stdout  # no work was done
    assert files(tmp_path) == before


def test_the_outputs_of_a_good_run_are_all_there(tmp_path: Path) -> None:
    r = cli(*CALIBRATE, "-o", str(tmp_path / "new" / "cam.yaml"), "--report", str(tmp_path / "new" / "r.json"))
    assert r.returncode == 0, r.stderr
    assert files(tmp_path) == ["new", "new/cam.yaml", "new/r.json"]


def test_a_failure_after_the_work_removes_what_the_run_made(tmp_path: Path) -> None:
    # Wrong board size: detection finds nothing, after -o's folder was made.
    r = cli("calibrate", "--size", "8x5", "--square", "0.025", *LEFT, "-o", str(tmp_path / "new" / "cam.yaml"))
    assert r.returncode == 1 and "found in 0 of 4 images" in r.stderr, r
    assert files(tmp_path) == []
