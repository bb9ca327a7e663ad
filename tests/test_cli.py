"""The ``stereorig`` command line, run as a subprocess: ``python -m stereorig`` and the installed script."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
from pathlib import Path
from typing import Callable, List, Sequence, Tuple

import numpy as np
import numpy.typing as npt
import pytest

import stereorig
from stereorig.cli.main import main

Run = Callable[..., "subprocess.CompletedProcess[str]"]
SCRIPT = Path(sysconfig.get_path("scripts")) / "stereorig"
K = np.array([[532.8, 0.0, 342.5], [0.0, 532.9, 233.9], [0.0, 0.0, 1.0]])
DIST_K3_ZERO = [-0.281, 0.0253, 0.0012, -0.00013, 0.0]  # Kalibr's radtan has no k3


def command(kind: str) -> List[str]:
    if kind == "module":
        return [sys.executable, "-m", "stereorig"]
    assert SCRIPT.is_file(), f"{SCRIPT} missing: install the package (make build)"
    return [str(SCRIPT)]


@pytest.fixture(params=["module", "script"])
def cli(request: pytest.FixtureRequest) -> Run:
    base = command(request.param)

    def run(*args: object) -> "subprocess.CompletedProcess[str]":
        return subprocess.run(base + [str(a) for a in args], capture_output=True, text=True, timeout=120)

    return run


def plumb_bob(R: npt.ArrayLike | None = None, P: npt.ArrayLike | None = None) -> stereorig.CameraModel:
    return stereorig.CameraModel(K, DIST_K3_ZERO, size=(640, 480), R=R, P=P, name="cam0")


def stereo_calibration() -> stereorig.Calibration:
    right = stereorig.CameraModel(K + np.diag([1.5, 1.5, 0]), DIST_K3_ZERO, size=(640, 480), name="cam1")
    calib = stereorig.Calibration()
    calib.cameras = [plumb_bob(), right]
    calib.cam_from_prev = [stereorig.Rigid3(stereorig.rotation_y(0.01), [-0.12, 0.0, 0.0])]
    return calib


def bt601(rgb: npt.NDArray[np.uint8]) -> npt.NDArray[np.float64]:
    r, g, b = (rgb[..., i].astype(np.float64) for i in range(3))
    return 0.299 * r + 0.587 * g + 0.114 * b


def colour_image(width: int = 640, height: int = 480) -> npt.NDArray[np.uint8]:
    """A colourful test image with edges, so undistortion and grey conversion both matter."""
    y, x = np.mgrid[0:height, 0:width]
    board = ((x // 40 + y // 40) % 2) * 120
    rgb = np.stack([board + x * 135 // width, board + y * 135 // height, 255 - board - (x + y) % 60], axis=2)
    out: npt.NDArray[np.uint8] = np.clip(rgb, 0, 255).astype(np.uint8)
    return out


def assert_one_line_error(result: "subprocess.CompletedProcess[str]", status: int) -> None:
    assert result.returncode == status, result
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("stereorig: error: "), lines[0]


def field(stdout: str, label: str) -> str:
    """The value of the table row ``label`` (first match)."""
    m = re.search(rf"^\s*{re.escape(label)}\s+(.+)$", stdout, re.MULTILINE)
    assert m, f"no row {label!r} in:\n{stdout}"
    return m.group(1).strip()


# ---- --version, info ---------------------------------------------------------------------------------


def test_version(cli: Run) -> None:
    result = cli("--version")
    assert result.returncode == 0
    assert result.stdout == f"stereorig {stereorig.__version__}\n"


def test_help(cli: Run) -> None:
    result = cli("--help")
    assert result.returncode == 0
    for name in ("info", "convert", "undistort"):
        assert name in result.stdout


def test_info_left_intrinsics(cli: Run, opencv_data: Path, left_camera: stereorig.CameraModel) -> None:
    result = cli("info", opencv_data / "left_intrinsics.yml")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert field(out, "format") == "opencv"
    assert field(out, "cameras") == "1"
    assert field(out, "model") == "plumb_bob"
    assert field(out, "size") == "640 x 480"
    assert [float(v) for v in field(out, "fx fy").split()] == pytest.approx(np.diag(left_camera.K)[:2], abs=1e-4)
    assert [float(v) for v in field(out, "cx cy").split()] == pytest.approx(left_camera.K[:2, 2], abs=1e-4)
    for name, value in zip(("k1", "k2", "p1", "p2", "k3"), left_camera.dist):
        m = re.search(rf"\b{name}\s+(\S+)$", out, re.MULTILINE)
        assert m and float(m.group(1)) == pytest.approx(value, rel=1e-9), name
    assert field(out, "rectification") == "absent"
    assert "poses" not in out
    assert not re.search(r"^\s+[RP]\s+\[", out, re.MULTILINE)  # default R and P are not shown


@pytest.mark.parametrize("fmt", ["ros", "opencv", "kalibr"])
def test_info_on_each_format(cli: Run, tmp_path: Path, fmt: str) -> None:
    path = tmp_path / f"camera.{'xml' if fmt == 'opencv' else 'yaml'}"
    stereorig.save_camera(plumb_bob(), path, fmt)
    result = cli("info", path)
    assert result.returncode == 0, result.stderr
    assert field(result.stdout, "format") == fmt
    assert field(result.stdout, "model") == "plumb_bob"
    assert field(result.stdout, "fx fy") == "532.8000  532.9000"
    assert field(result.stdout, "cx cy") == "342.5000  233.9000"


def test_info_shows_R_and_P_when_set(cli: Run, tmp_path: Path) -> None:
    R = stereorig.rotation_x(0.02)
    P = np.hstack([K, [[-64.0], [0.0], [0.0]]])
    path = tmp_path / "rectified.yaml"
    stereorig.save_camera(plumb_bob(R=R, P=P), path, "ros")
    out = cli("info", path).stdout
    rows = [line for line in out.splitlines() if re.match(r"^\s+(R|P|)\s+\[", line)]
    assert len(rows) == 6, out
    assert [float(v) for v in rows[3].split("[")[1].rstrip("]").split()] == pytest.approx(P[0])


def test_info_stereo_poses(cli: Run, tmp_path: Path) -> None:
    path = tmp_path / "stereo.yml"
    stereorig.save_calibration(stereo_calibration(), path, "opencv")
    result = cli("info", path)
    assert result.returncode == 0, result.stderr
    assert field(result.stdout, "cameras") == "2"
    assert "cam1_from_cam0" in result.stdout
    assert float(field(result.stdout, "baseline").split()[0]) == pytest.approx(0.12, abs=1e-6)
    assert float(field(result.stdout, "rotation").split()[0]) == pytest.approx(np.degrees(0.01), abs=1e-4)


# ---- convert -----------------------------------------------------------------------------------------


def test_convert_round_trip(cli: Run, tmp_path: Path) -> None:
    start = tmp_path / "a.yaml"
    stereorig.save_camera(plumb_bob(), start, "ros")
    reference = stereorig.load_camera(start)
    chain = [
        (start, "opencv", tmp_path / "b.yml"),
        (tmp_path / "b.yml", "kalibr", tmp_path / "c.yaml"),
        (tmp_path / "c.yaml", "ros", tmp_path / "d.yaml"),
    ]
    for src, fmt, dst in chain:
        result = cli("convert", src, dst, "--format", fmt)
        assert result.returncode == 0, result.stderr
        assert result.stdout.strip() == f"wrote {dst} ({fmt})"
        assert stereorig.detect_calibration_format(dst) == fmt
    assert stereorig.load_camera(tmp_path / "d.yaml") == reference


def test_convert_stereo_keeps_extrinsics(cli: Run, tmp_path: Path) -> None:
    calib = stereo_calibration()
    stereorig.save_calibration(calib, tmp_path / "stereo.yml", "opencv")
    assert cli("convert", tmp_path / "stereo.yml", tmp_path / "camchain.yaml", "-f", "kalibr").returncode == 0
    assert cli("convert", tmp_path / "camchain.yaml", tmp_path / "back.yml", "-f", "opencv").returncode == 0
    back = stereorig.load_calibration(tmp_path / "back.yml")
    assert len(back.cameras) == 2
    for a, b in zip(back.cameras, calib.cameras):
        np.testing.assert_array_equal(a.K, b.K)
        np.testing.assert_array_equal(a.dist, b.dist)
    np.testing.assert_allclose(back.cam_from_prev[0].matrix, calib.cam_from_prev[0].matrix, atol=1e-12)


def test_convert_stereo_to_ros(cli: Run, tmp_path: Path) -> None:
    stereorig.save_calibration(stereo_calibration(), tmp_path / "stereo.yml", "opencv")
    result = cli("convert", tmp_path / "stereo.yml", tmp_path / "one.yaml", "--format", "ros")
    assert_one_line_error(result, 1)
    assert "directory" in result.stderr and not (tmp_path / "one.yaml").exists()
    out_dir = tmp_path / "ros"
    out_dir.mkdir()
    result = cli("convert", tmp_path / "stereo.yml", out_dir, "--format", "ros")
    assert result.returncode == 0, result.stderr
    assert "note:" in result.stderr and "error" not in result.stderr
    for i, cam in enumerate(stereo_calibration().cameras):
        np.testing.assert_array_equal(stereorig.load_camera(out_dir / f"cam{i}.yaml").K, cam.K)


# ---- undistort ---------------------------------------------------------------------------------------


def test_undistort_jpegs(cli: Run, tmp_path: Path, opencv_data: Path, left_camera: stereorig.CameraModel) -> None:
    images = [opencv_data / "left01.jpg", opencv_data / "left02.jpg"]
    result = cli("undistort", "--camera", opencv_data / "left_intrinsics.yml", *images, "-o", tmp_path / "out")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress indicator: stderr is not a terminal
    assert len(result.stdout.splitlines()) == 2
    for src in images:
        out = stereorig.imread(tmp_path / "out" / src.name)
        expected = left_camera.undistort(stereorig.imread(src))
        assert out.shape == (480, 640) and out.dtype == np.uint8
        assert np.abs(out.astype(int) - expected).mean() < 2.0  # JPEG written again: lossy


@pytest.fixture
def rgb_png(tmp_path: Path) -> Path:
    path = tmp_path / "in" / "colour.png"
    path.parent.mkdir()
    stereorig.imwrite(path, colour_image())
    return path


def test_undistort_colour_and_gray(
    cli: Run, tmp_path: Path, opencv_data: Path, rgb_png: Path, left_camera: stereorig.CameraModel
) -> None:
    calib = opencv_data / "left_intrinsics.yml"
    colour = left_camera.undistort(stereorig.imread(rgb_png))
    assert cli("undistort", "-c", calib, rgb_png, "-o", tmp_path / "rgb").returncode == 0
    out = stereorig.imread(tmp_path / "rgb" / "colour.png")
    assert out.shape == (480, 640, 3) and out.dtype == np.uint8
    np.testing.assert_array_equal(out, colour)

    result = cli("undistort", "-c", calib, rgb_png, "-o", tmp_path / "grey", "--gray")
    assert result.returncode == 0, result.stderr
    grey = stereorig.imread(tmp_path / "grey" / "colour.png")
    assert grey.shape == (480, 640) and grey.dtype == np.uint8
    assert np.abs(grey.astype(np.float64) - bt601(colour)).max() <= 1.0


def test_undistort_alpha(
    cli: Run, tmp_path: Path, opencv_data: Path, rgb_png: Path, left_camera: stereorig.CameraModel
) -> None:
    result = cli("undistort", "-c", opencv_data / "left_intrinsics.yml", rgb_png, "-o", tmp_path, "--alpha", "0.5")
    assert result.returncode == 0, result.stderr
    new_K, _ = left_camera.optimal_new_K(0.5)
    expected = left_camera.undistort(stereorig.imread(rgb_png), new_K)
    np.testing.assert_array_equal(stereorig.imread(tmp_path / "colour.png"), expected)
    assert not np.array_equal(expected, left_camera.undistort(stereorig.imread(rgb_png)))


def test_undistort_progress_on_a_terminal(tmp_path: Path, opencv_data: Path) -> None:
    pty = pytest.importorskip("pty")  # POSIX only
    master, slave = pty.openpty()
    images = [opencv_data / "left01.jpg", opencv_data / "left02.jpg"]
    args = ["undistort", "-c", opencv_data / "left_intrinsics.yml", *images, "-o", tmp_path]
    with subprocess.Popen(command("module") + [str(a) for a in args], stdout=subprocess.PIPE, stderr=slave) as p:
        os.close(slave)
        stderr = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # EIO: the child closed the terminal
                break
            if not chunk:
                break
            stderr += chunk
        assert p.wait(timeout=120) == 0
    os.close(master)
    assert b"[2/2] left02.jpg" in stderr


# ---- errors ------------------------------------------------------------------------------------------


Args = Callable[[Path, Path], Sequence[object]]  # (tmp_path, opencv data) -> arguments
ERRORS: List[Tuple[str, Args, int]] = [
    ("no command", lambda t, d: [], 2),
    ("unknown command", lambda t, d: ["frobnicate"], 2),
    ("info without file", lambda t, d: ["info"], 2),
    ("info missing file", lambda t, d: ["info", t / "missing.yaml"], 1),
    ("info directory", lambda t, d: ["info", t], 1),
    ("info not calibration", lambda t, d: ["info", t / "notes.txt"], 1),
    ("bad format name", lambda t, d: ["convert", d / "left_intrinsics.yml", t / "o.yaml", "--format", "matlab"], 2),
    ("convert without format", lambda t, d: ["convert", d / "left_intrinsics.yml", t / "o.yaml"], 2),
    ("kalibr cannot hold k3", lambda t, d: ["convert", d / "left_intrinsics.yml", t / "o.yaml", "-f", "kalibr"], 1),
    ("missing image", lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", t / "missing.png", "-o", t / "o"], 1),
    ("missing camera", lambda t, d: ["undistort", "-c", t / "missing.yml", d / "left01.jpg", "-o", t / "o"], 1),
    ("camera not calibration", lambda t, d: ["undistort", "-c", t / "notes.txt", d / "left01.jpg", "-o", t / "o"], 1),
    (
        "no such camera index",
        lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", d / "left01.jpg", "-o", t / "o", "--index", "3"],
        1,
    ),
    (
        "alpha out of range",
        lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", d / "left01.jpg", "-o", t / "o", "--alpha", "2"],
        2,
    ),
    (
        "alpha not a number",
        lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", d / "left01.jpg", "-o", t / "o", "--alpha", "x"],
        2,
    ),
    ("image of another size", lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", t / "small.png", "-o", t], 1),
    ("would overwrite input", lambda t, d: ["undistort", "-c", d / "left_intrinsics.yml", t / "same.png", "-o", t], 1),
]


@pytest.mark.parametrize("args, status", [pytest.param(a, s, id=name) for name, a, s in ERRORS])
def test_errors_are_one_line(cli: Run, tmp_path: Path, opencv_data: Path, args: Args, status: int) -> None:
    (tmp_path / "notes.txt").write_text("not a calibration file\n")
    stereorig.imwrite(tmp_path / "small.png", np.zeros((100, 120), np.uint8))
    stereorig.imwrite(tmp_path / "same.png", np.zeros((480, 640), np.uint8))
    assert_one_line_error(cli(*args(tmp_path, opencv_data)), status)


def test_ctrl_c_exits_130_quietly(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], opencv_data: Path
) -> None:
    def interrupted(path: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(stereorig, "load_calibration", interrupted)
    assert main(["info", str(opencv_data / "left_intrinsics.yml")]) == 130
    assert capsys.readouterr().err == ""
