"""Degenerate inputs are named, not calibrated into a wrong answer: one camera given as both sides of a rig,
corners outside the image, a rectification that is not a rotation, boards OpenCV cannot detect."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stereorig

DATA = Path("/usr/share/doc/opencv-doc/examples/data")
LEFT = [str(DATA / f"left0{k}.jpg") for k in range(1, 6)]


def test_the_same_images_as_both_sides_are_a_calibration_error() -> None:
    with pytest.raises(stereorig.CalibrationError, match="baseline .* not significantly above zero"):
        stereorig.calibrate_stereo(LEFT, LEFT, stereorig.Chessboard(9, 6, 0.025))


def test_the_cli_says_so_in_one_line(tmp_path: Path) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "stereorig", "stereo-calibrate", "--size", "9x6", "--square", "0.025",
         "--left", *LEFT, "--right", *LEFT, "-o", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 1 and "baseline" in r.stderr and r.stderr.count("\n") == 1, r
    assert not (tmp_path / "out").exists()  # the folder this run created is gone again


def grid(u0: float, v0: float) -> np.ndarray:
    return np.array([[u0 + 20 * c, v0 + 20 * r] for r in range(6) for c in range(9)], np.float64)


def test_corners_outside_image_size_are_a_value_error() -> None:
    board = np.array([[0.025 * c, 0.025 * r, 0.0] for r in range(6) for c in range(9)])
    obj = [board] * 3
    img = [grid(100, 100), grid(120, 90), grid(700, 100)]  # the third runs past x = 639.5
    with pytest.raises(ValueError, match=r"image_points: .*inside image_size 640x480; view 2 point 0 is at \(700"):
        stereorig.calibrate_camera(obj, img, (640, 480))


NOT_ROTATIONS = ["[2, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 1, 0, 0, 0, -1]", "[0, 0, 0, 0, 0, 0, 0, 0, 0]"]


@pytest.mark.parametrize("R", NOT_ROTATIONS)
def test_a_ros_rectification_that_is_not_a_rotation_is_refused(tmp_path: Path, R: str) -> None:
    text = f"""image_width: 640
image_height: 480
camera_name: cam
camera_matrix: {{rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}}
distortion_model: plumb_bob
distortion_coefficients: {{rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}}
rectification_matrix: {{rows: 3, cols: 3, data: {R}}}
"""
    (tmp_path / "cam.yaml").write_text(text)
    with pytest.raises(stereorig.FormatError, match="rectification_matrix: not a rotation"):
        stereorig.load_camera(tmp_path / "cam.yaml")


def test_a_camera_refuses_a_rectification_that_is_not_a_rotation() -> None:
    K = [[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]
    with pytest.raises(ValueError, match="rotation"):
        stereorig.CameraModel(K, size=(640, 480), model="pinhole", R=np.diag([2.0, 1.0, 1.0]))


@pytest.mark.parametrize(
    "cols,rows,error,name",
    [(2, 2, ValueError, "cols"), (9, 2, ValueError, "rows"), (99999999999, 6, ValueError, "cols"),
     (9.5, 6, TypeError, "cols"), (True, 6, TypeError, "cols"), (9, 1001, ValueError, "rows")],
)  # fmt: skip
def test_board_sizes_outside_what_opencv_detects(cols: object, rows: object, error: type, name: str) -> None:
    with pytest.raises(error, match=name):
        stereorig.Chessboard(cols, rows, 0.025)  # type: ignore[arg-type]


def test_numpy_integers_are_sizes() -> None:
    board = stereorig.Chessboard(np.int64(9), np.int32(6), 0.025)
    assert board.grid_size == (9, 6)


@pytest.mark.parametrize("size", ["99999999999x6", "2x2", "9x0", "9x6x2", "axb"])
def test_the_cli_refuses_board_sizes_in_one_line(tmp_path: Path, size: str) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "stereorig", "calibrate", "--size", size, "--square", "0.025", "-o",
         str(tmp_path / "c.yaml"), LEFT[0]],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--size" in r.stderr, r


def test_duplicate_views_are_merged_with_a_warning(tmp_path: Path) -> None:
    import shutil

    copies = []
    for k in range(2):
        copies.append(str(tmp_path / f"again{k}.jpg"))
        shutil.copy(LEFT[0], copies[-1])
    board = stereorig.Chessboard(9, 6, 0.025)
    with pytest.warns(RuntimeWarning) as caught:
        merged = stereorig.calibrate([LEFT[0], *copies, *LEFT[1:4]], board, board_plane_passes=0)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2 and all("skipped: a duplicate of " + LEFT[0] in m for m in messages), messages
    assert [name for name, _ in merged.skipped] == copies
    once = stereorig.calibrate(LEFT[:4], board, board_plane_passes=0)
    assert merged.camera.params[0] == pytest.approx(once.camera.params[0], rel=1e-9)
    assert merged.std["fx"] == pytest.approx(once.std["fx"], rel=1e-9)  # honest: not shrunk by the copies


@pytest.mark.parametrize("size", [(40000, 480), (640, 40000), (100000, 100000)])
def test_an_image_size_over_the_limit_is_refused_before_allocating(size: tuple[int, int]) -> None:
    K = [[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]
    with pytest.raises(ValueError, match="size: .*at most 32768"):
        stereorig.CameraModel(K, size=size, model="pinhole")
    cam = stereorig.CameraModel(K, size=(640, 480), model="pinhole")
    with pytest.raises(ValueError, match="size: .*at most 32768"):
        stereorig.Undistorter(cam, size=size)


def test_near_duplicate_views_given_as_points_are_merged_with_a_warning() -> None:
    board = stereorig.Chessboard(9, 6, 0.025)
    found = [stereorig.detect(stereorig.imread(p, "gray"), board) for p in LEFT[:4]]
    obj = [board.object_points_of(list(d.ids)) for d in found]
    img = [np.asarray(d.points) for d in found]
    nudge = np.random.default_rng(0).uniform(-0.3, 0.3, img[1].shape)  # under half a pixel: the same view
    with pytest.warns(RuntimeWarning) as caught:
        merged = stereorig.calibrate_camera([*obj, obj[1], obj[0]], [*img, img[1] + nudge, img[0]], (640, 480))
    messages = sorted(str(w.message) for w in caught)
    assert messages == [
        "view 4: skipped: a duplicate of view 1 (every corner within 0.5 px)",
        "view 5: skipped: a duplicate of view 0 (every corner within 0.5 px)",
    ], messages
    once = stereorig.calibrate_camera(obj, img, (640, 480))
    assert merged.camera.params[0] == pytest.approx(once.camera.params[0], rel=1e-9)
    assert merged.std["fx"] == pytest.approx(once.std["fx"], rel=1e-9)
    assert len(merged.per_view_rms) == 4 and [name for name, _ in merged.skipped] == ["view 4", "view 5"]
