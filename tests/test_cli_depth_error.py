"""``stereorig depth-error``: the table's numbers against the formula, the plot file, the rig, bad options."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

import stereorig


def run_cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=120
    )


def write_rig(path: Path, f: float, baseline: float) -> None:
    K = np.array([[f, 0, 319.5], [0, f, 239.5], [0, 0, 1.0]])
    cal = stereorig.Calibration()
    cal.cameras = [
        stereorig.CameraModel(K, size=(640, 480), model="pinhole", name="left"),
        stereorig.CameraModel(K, size=(640, 480), model="pinhole", name="right"),
    ]
    cal.cam_from_prev = [stereorig.Rigid3(np.eye(3), np.array([-baseline, 0.0, 0.0]))]
    stereorig.save_calibration(cal, path, format="opencv")


def table(stdout: str) -> np.ndarray:
    rows = [line.split() for line in stdout.splitlines() if line.strip() and line.split()[0][0].isdigit()]
    return np.array([[float(x) for x in r] for r in rows])


def test_sensor_table_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "err.png"
    r = run_cli("depth-error", "--focal", 580, "--baseline", 0.075, "--sigma-d", 0.1, "--range", "1:4", "-o", out)
    assert r.returncode == 0, r.stderr
    t = table(r.stdout)
    assert t.shape[1] == 3 and t[0, 0] == 1.0 and t[-1, 0] == 4.0
    z = t[:, 0]
    np.testing.assert_allclose(t[:, 1], 1000 * z**2 * 0.1 / (580 * 0.075), rtol=2e-3, atol=0.01)
    np.testing.assert_allclose(t[:, 2], 1000 * z**2 * 0.125 / (580 * 0.075), rtol=2e-3, atol=0.01)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000


def test_rig_on_the_same_axes(tmp_path: Path) -> None:
    calib = tmp_path / "rig.yml"
    write_rig(calib, 700.0, 0.12)
    r = run_cli(
        "depth-error",
        "--focal",
        580,
        "--baseline",
        0.075,
        "--step",
        0,
        "--rig",
        calib,
        "--rig-sigma-d",
        0.25,
        "--range",
        "0.5:5",
        "-o",
        tmp_path / "e.png",
    )
    assert r.returncode == 0, r.stderr
    t = table(r.stdout)
    assert t.shape[1] == 3  # no quantization column with --step 0; sensor and rig
    np.testing.assert_allclose(t[:, 2], 1000 * t[:, 0] ** 2 * 0.25 / (700 * 0.12), rtol=1e-2, atol=0.01)
    assert (tmp_path / "e.png").stat().st_size > 10000


def test_bad_options() -> None:
    r = run_cli("depth-error", "--focal", -5, "--baseline", 0.075)
    assert r.returncode == 2 and "--focal" in r.stderr
    r = run_cli("depth-error", "--focal", 580, "--baseline", 0.075, "--range", "5:1")
    assert r.returncode == 2 and "--range" in r.stderr
    r = run_cli("depth-error", "--focal", 580, "--baseline", 0.075, "--rig", "/nonexistent/rig.yml")
    assert r.returncode == 1 and "rig.yml" in r.stderr
    r = run_cli("depth-error", "--focal", 580, "--baseline", 0.075, "-o", "plot.jpg")
    assert r.returncode == 2 and "-o" in r.stderr
