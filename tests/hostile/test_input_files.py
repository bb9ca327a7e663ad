"""Input files that are not what they seem: FIFOs, NUL bytes in paths, cut images, formats that cannot hold a dtype.

Cases that could hang run in a subprocess with a time limit.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stereorig
from recording_files import write_depth_recording

DATA = Path("/usr/share/doc/opencv-doc/examples/data")


def run(code: str, timeout: float = 30) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize(
    "call,error,message",
    [
        ("stereorig.load_camera(p)", "stereorig.FormatError", "not a regular file"),
        ("stereorig.imread(p)", "stereorig.DeviceError", "not a regular file"),
        ("stereorig.detect_calibration_format(p)", "stereorig.FormatError", "not a regular file"),
    ],
)
def test_a_fifo_is_refused_at_once(tmp_path: Path, call: str, error: str, message: str) -> None:
    fifo = tmp_path / "cam.yaml"
    os.mkfifo(fifo)
    r = run(
        f"import stereorig\np = {str(fifo)!r}\n"
        f"try:\n    {call}\nexcept {error} as e:\n    assert {message!r} in str(e), e\n    print('refused')\n"
    )
    assert r.returncode == 0 and r.stdout.strip() == "refused", r


def test_the_cli_refuses_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "cam.yaml"
    os.mkfifo(fifo)
    command = [sys.executable, "-m", "stereorig", "info", str(fifo)]
    r = subprocess.run(command, capture_output=True, text=True, timeout=30)
    assert r.returncode == 1 and "not a regular file" in r.stderr and r.stderr.count("\n") == 1, r


@pytest.mark.parametrize(
    "call",
    [
        lambda p: stereorig.load_camera(p),
        lambda p: stereorig.imread(p),
        lambda p: stereorig.imwrite(p + ".png", np.zeros((4, 4), np.uint8)),
        lambda p: stereorig.save_camera(stereorig.CameraModel(np.eye(3), size=(4, 4), model="pinhole"), p),
        lambda p: stereorig.write_file_atomically(p, b"x"),
    ],
    ids=["load_camera", "imread", "imwrite", "save_camera", "write_file_atomically"],
)
def test_a_nul_in_a_path_is_a_value_error(tmp_path: Path, call) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "a").write_text("the file the path would be cut to")
    with pytest.raises(ValueError, match="NUL"):
        call(str(tmp_path / "a") + "\0b")
    assert (tmp_path / "a").read_text() == "the file the path would be cut to"


@pytest.mark.parametrize("name,keep", [("left01.jpg", 0.6), ("left01.jpg", 0.98)])
def test_a_cut_jpeg_is_a_format_error(tmp_path: Path, name: str, keep: float) -> None:
    data = (DATA / name).read_bytes()
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(stereorig.FormatError, match="cut short"):
        stereorig.imread(cut)


def test_a_cut_png_is_a_format_error(tmp_path: Path) -> None:
    stereorig.imwrite(tmp_path / "whole.png", np.random.default_rng(0).integers(0, 255, (64, 64), dtype=np.uint8))
    data = (tmp_path / "whole.png").read_bytes()
    assert stereorig.imread(tmp_path / "whole.png").shape == (64, 64)
    (tmp_path / "cut.png").write_bytes(data[:-20])
    with pytest.raises(stereorig.FormatError, match="cut short"):
        stereorig.imread(tmp_path / "cut.png")


def test_calibration_skips_a_cut_image_with_a_warning(tmp_path: Path) -> None:
    images = []
    for k in ("01", "02", "03", "04"):
        shutil.copy(DATA / f"left{k}.jpg", tmp_path / f"left{k}.jpg")
        images.append(str(tmp_path / f"left{k}.jpg"))
    data = (DATA / "left05.jpg").read_bytes()
    (tmp_path / "left05.jpg").write_bytes(data[: len(data) // 2])
    images.append(str(tmp_path / "left05.jpg"))
    with pytest.warns(RuntimeWarning, match="left05.jpg: skipped"):
        result = stereorig.calibrate(images, stereorig.Chessboard(9, 6, 0.025), board_plane_passes=0)
    assert [name for name, _ in result.skipped] == [images[-1]]
    assert len(result.per_view_rms) == 4


@pytest.mark.parametrize("ext", [".jpg", ".jpeg", ".webp", ".bmp"])
def test_uint16_into_an_8_bit_format_raises(tmp_path: Path, ext: str) -> None:
    with pytest.raises(ValueError, match="16-bit format"):
        stereorig.imwrite(tmp_path / f"depth{ext}", np.full((4, 4), 4000, np.uint16))
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("ext", [".png", ".tif", ".pgm"])
def test_uint16_round_trips_where_the_format_holds_it(tmp_path: Path, ext: str) -> None:
    depth = np.arange(16, dtype=np.uint16).reshape(4, 4) * 4000
    stereorig.imwrite(tmp_path / f"depth{ext}", depth)
    np.testing.assert_array_equal(stereorig.imread(tmp_path / f"depth{ext}"), depth)


def test_a_huge_read_timeout_still_returns_frames(tmp_path: Path) -> None:
    write_depth_recording(tmp_path)
    code = (
        "import stereorig\n"
        f"with stereorig.open('playback://{tmp_path}', speed=0) as p:\n"
        "    p.start()\n"
        "    print(int(p.read(timeout=1e20).depth.data[0, 0]))\n"
    )
    r = run(code, timeout=30)
    assert r.returncode == 0 and r.stdout.strip() == "1000", r


def upscale(path: Path, width: int, height: int) -> np.ndarray:
    """Bilinear, as a camera of that resolution would see the scene (smooth edges, no pixel staircase)."""
    img = stereorig.imread(path, "gray").astype(np.float64)
    y = np.clip((np.arange(height) + 0.5) * img.shape[0] / height - 0.5, 0, img.shape[0] - 1)
    x = np.clip((np.arange(width) + 0.5) * img.shape[1] / width - 0.5, 0, img.shape[1] - 1)
    y0, x0 = np.minimum(y.astype(int), img.shape[0] - 2), np.minimum(x.astype(int), img.shape[1] - 2)
    fy, fx = (y - y0)[:, None], (x - x0)[None, :]
    rows = img[y0] * (1 - fy) + img[y0 + 1] * fy
    out = rows[:, x0] * (1 - fx) + rows[:, x0 + 1] * fx
    return np.ascontiguousarray(np.rint(out).astype(np.uint8))


def test_a_large_image_is_searched_reduced_and_refined_at_full_resolution() -> None:
    image = upscale(DATA / "left01.jpg", 2400, 1800)  # searched at 1/2
    board = stereorig.Chessboard(9, 6, 0.025)
    reduced = stereorig.detect(image, board)
    full = stereorig.detect(image, board, max_search_side=2400)
    assert reduced.found and full.found and "found at 1/2" in reduced.message
    assert list(reduced.ids) == list(full.ids)
    assert np.abs(reduced.points - full.points).max() < 1e-3  # the refinement, not the search, fixes the corners


def test_a_12_megapixel_image_without_a_board_answers_quickly() -> None:
    # A time limit, not a benchmark: before the reduced search this took over 90 s (benchmarks/calibration.py
    # has the figures).
    code = (
        "import numpy as np, stereorig\n"
        f"img = stereorig.imread({str(DATA / 'aloeL.jpg')!r}, 'gray')\n"
        "big = np.ascontiguousarray(np.repeat(np.repeat(img, 7, 0), 7, 1)[:3000, :4000])\n"
        "print(stereorig.detect(big, stereorig.Chessboard(9, 6, 0.025)).found)\n"
    )
    r = run(code, timeout=30)
    assert r.returncode == 0 and r.stdout.strip() == "False", r
