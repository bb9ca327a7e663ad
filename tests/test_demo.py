"""``python -m stereorig.demo``: the outputs exist and have the right shapes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

import stereorig
from stereorig import demo


def run_demo(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig.demo", *map(str, args)], capture_output=True, text=True, timeout=300
    )


def test_demo_outputs(tmp_path: Path, opencv_data: Path) -> None:
    result = run_demo("--out", tmp_path)
    assert result.returncode == 0, result.stderr
    assert "plumb_bob" in result.stdout and "done in" in result.stdout
    rms = float(result.stdout.split("RMS reprojection error: ")[1].split()[0])
    assert rms <= 0.17  # the bound for opencv-doc's left set
    left_camera = stereorig.load_camera(tmp_path / "left_camera.yaml")
    assert left_camera.model == "plumb_bob" and abs(left_camera.params[0] - 534.0) < 3
    present = [n for n in demo.LEFT_IMAGES if (opencv_data / n).exists()]
    assert len(present) == 13 and "left10.jpg" not in present  # as Debian ships it
    outputs = sorted(p.name for p in (tmp_path / "undistorted").iterdir())
    assert outputs == sorted(Path(n).stem + ".png" for n in present)
    for name in outputs:
        image = stereorig.imread(tmp_path / "undistorted" / name)
        assert image.shape == (480, 640) and image.dtype == np.uint8
        assert str(tmp_path / "undistorted" / name) in result.stdout
    expected = left_camera.undistort(stereorig.imread(opencv_data / "left01.jpg", "gray"))
    np.testing.assert_array_equal(stereorig.imread(tmp_path / "undistorted" / "left01.png"), expected)

    side = stereorig.imread(tmp_path / "side_by_side.png")
    assert side.shape == (480, 2 * 640 + demo.SEPARATOR, 3) and side.dtype == np.uint8
    middle = round(0.5 * 479)
    for x in (5, 640 + demo.SEPARATOR + 5):  # a reference line crosses both halves
        assert tuple(side[middle, x]) == demo.LINE_COLOUR
    right = side[:, 640 + demo.SEPARATOR :, 0]
    assert np.array_equal(right[200:220, 200:220], expected[200:220, 200:220])  # away from the lines


def test_demo_without_data_says_make_deps(tmp_path: Path) -> None:
    result = run_demo("--out", tmp_path / "out", "--data", tmp_path / "no-opencv-doc")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr and len(result.stderr.splitlines()) == 1
    assert "make deps" in result.stderr
    assert not (tmp_path / "out").exists()
