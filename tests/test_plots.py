"""stereorig.plots: the four calibration PNGs, drawn from an object with only the CameraCalibration contract."""

from __future__ import annotations

import struct
import sys
from pathlib import Path
from typing import Any, List, Tuple

import numpy as np
import numpy.typing as npt
import pytest
from conftest import make_cameras
from render_board import object_points, random_views, true_corners

import stereorig
from stereorig.plots import save_calibration_plots

FloatArray = npt.NDArray[np.float64]
COLS, ROWS, SQUARE = 9, 6, 0.025
NAMES = ["per_view_error.png", "residuals.png", "coverage.png", "uncertainty.png"]


class FakeCalibration:
    """Exactly the attributes of stereorig.CameraCalibration that the plots read (plots.py), nothing else (slots)."""

    __slots__ = (
        "camera",
        "rms",
        "per_view_rms",
        "image_size",
        "object_points",
        "image_points",
        "residuals",
        "inliers",
        "rvecs",
        "tvecs",
        "param_names",
        "covariance",
        "std",
        "rejected",
        "view_names",
    )

    def __init__(self, views: int = 12, seed: int = 0, rejected_view: int = 1) -> None:
        rng = np.random.default_rng(seed)
        cam = make_cameras()["plumb_bob"]
        self.camera = cam
        self.image_size = cam.size
        poses = random_views(cam, views, seed=seed)
        self.object_points = [object_points(COLS, ROWS, SQUARE) for _ in poses]
        self.image_points = [true_corners(cam, R, t, COLS, ROWS, SQUARE) for R, t in poses]
        self.residuals = [rng.normal(0.0, 0.12, size=(COLS * ROWS, 2)) for _ in poses]
        self.residuals[views - 1] *= 2.5  # one clearly worse view
        self.inliers = [np.ones(COLS * ROWS, dtype=bool) for _ in poses]
        self.rejected: List[Tuple[int, int, float]] = []
        for corner in (5, 17, 30):
            self.residuals[rejected_view][corner] = [2.0, -1.5]
            self.inliers[rejected_view][corner] = False
            self.rejected.append((rejected_view, corner, float(np.hypot(2.0, 1.5))))
        sq = [np.sum(r[m] ** 2, axis=1) for r, m in zip(self.residuals, self.inliers)]
        self.per_view_rms = np.array([np.sqrt(s.mean()) for s in sq])
        self.rms = float(np.sqrt(np.concatenate(sq).mean()))
        self.rvecs = np.array([stereorig.matrix_to_rodrigues(R) for R, _ in poses])
        self.tvecs = np.array([t for _, t in poses])
        self.param_names = ["fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"]
        self.covariance = np.diag(np.full(9, 1e-4))
        self.std = {n: 1e-2 for n in self.param_names}
        self.view_names = [f"/data/left{i + 1:02d}.jpg" for i in range(views)]

    def projection_uncertainty(self, pixels: Any) -> FloatArray:
        """A bowl: 0.25 px at the principal point, growing with the squared radius; NaN in the far corners."""
        p = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        r2 = np.sum((p - self.camera.K[:2, 2]) ** 2, axis=1)
        sigma = np.asarray(0.25 + 2e-5 * r2, dtype=np.float64)
        sigma[r2 > 380.0**2] = np.nan
        return sigma


def png_size(path: Path) -> Tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path.name} is not a PNG"
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    assert data[-8:-4] == b"IEND", f"{path.name} is truncated"
    return int(width), int(height)


def red_pixels(image: npt.NDArray[Any]) -> int:
    rgb = image[..., :3].astype(int)
    return int(np.count_nonzero((rgb[..., 0] > 180) & (rgb[..., 1] < 80) & (rgb[..., 2] < 80)))


def test_writes_four_valid_pngs(tmp_path: Path) -> None:
    out = tmp_path / "plots" / "nested"  # created
    paths = save_calibration_plots(FakeCalibration(), out)
    assert [Path(p).name for p in paths] == NAMES
    for p in map(Path, paths):
        assert p.parent == out and p.stat().st_size > 10_000
        width, height = png_size(p)
        assert 600 <= width <= 2000 and 300 <= height <= 1500
        image = stereorig.imread(str(p))
        assert image.shape[:2] == (height, width)
        assert image[..., :3].std() > 10  # not blank
    per_view = stereorig.imread(paths[0])
    assert red_pixels(per_view) > 200  # the worst view's bar is highlighted
    assert red_pixels(stereorig.imread(paths[1])) > 20  # rejected corners drawn in red


def test_without_rejections_and_with_many_views(tmp_path: Path) -> None:
    result = FakeCalibration(views=45, seed=3)
    result.inliers = [np.ones(COLS * ROWS, dtype=bool) for _ in result.inliers]
    result.rejected = []
    paths = save_calibration_plots(result, str(tmp_path))
    assert all(Path(p).stat().st_size > 10_000 for p in paths)
    assert png_size(Path(paths[0]))[0] > png_size(Path(paths[2]))[0]  # the bar chart widens with many views


def test_inconsistent_result_names_the_attribute(tmp_path: Path) -> None:
    result = FakeCalibration(views=4)
    result.per_view_rms = result.per_view_rms[:3]
    with pytest.raises(ValueError, match="per_view_rms"):
        save_calibration_plots(result, tmp_path)
    result = FakeCalibration(views=4)
    result.inliers[2] = result.inliers[2][:10]
    with pytest.raises(ValueError, match=r"inliers\[2\]"):
        save_calibration_plots(result, tmp_path)


def test_missing_matplotlib_says_how_to_install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.colors", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)  # import of name halted
    with pytest.raises(ImportError, match=r"pip install stereorig\[plots\]"):
        save_calibration_plots(FakeCalibration(views=3), tmp_path)
    assert not list(tmp_path.iterdir())
