"""stereorig.StereoSGM / StereoBlockMatcher from Python: parameters, dtypes, shapes, errors, ground truth."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Tuple

import numpy as np
import numpy.typing as npt
import pytest

import stereorig
from stereorig.pointcloud import read_ply, write_ply

STEREO_DATA = Path(__file__).resolve().parent / "data" / "middlebury"
Pair = Tuple[npt.NDArray[np.generic], npt.NDArray[np.generic], npt.NDArray[np.float64]]


@pytest.fixture(scope="module")
def teddy() -> Pair:
    d = STEREO_DATA / "teddy"
    assert (d / "left.png").is_file(), f"{d} is missing (tests/data/middlebury)"
    gt = stereorig.imread(d / "disp2.pgm").astype(np.float64) / 4.0  # Middlebury 2003: 4 x disparity, 0 unknown
    return stereorig.imread(d / "left.png"), stereorig.imread(d / "right.png"), gt


def scores(disparity: npt.NDArray[np.float32], gt: npt.NDArray[np.float64]) -> Tuple[float, float, float]:
    """(bad-2.0 over GT pixels with invalid counted bad, density over GT pixels, bad-2.0 among valid)."""
    known = gt > 0
    valid = known & np.isfinite(disparity)
    err = np.abs(disparity[valid] - gt[valid])
    bad_valid = float((err > 2.0).sum())
    return ((bad_valid + (known & ~valid).sum()) / known.sum(), valid.sum() / known.sum(), bad_valid / valid.sum())


def textured_pair(shift: int, width: int = 160, height: int = 100, seed: int = 0) -> Tuple[np.ndarray, np.ndarray]:
    """Right = random blocky texture; left = right moved by `shift` px (left x sees right x - shift)."""
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, size=(height, width + 64), dtype=np.int64)
    base = (base + np.roll(base, 1, axis=1) + np.roll(base, 1, axis=0)) // 3
    right = base[:, 32 : 32 + width].astype(np.uint8)
    left = base[:, 32 - shift : 32 - shift + width].astype(np.uint8)
    return left, right


def same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.array_equal(a, b, equal_nan=True))


def test_defaults_and_properties() -> None:
    m = stereorig.StereoSGM()
    assert (m.min_disparity, m.num_disparities, m.paths, m.census) == (0, 64, 8, (9, 7))
    assert m.lr_check == 1.0 and m.subpixel and m.fill and m.p1 < m.p2
    assert "StereoSGM(" in repr(m)
    b = stereorig.StereoBlockMatcher(num_disparities=32, block_size=7)
    assert (b.num_disparities, b.block_size) == (32, 7)
    targets = stereorig.stereo_simd_targets()
    assert targets and targets[-1] in ("scalar", "emu128")


def test_teddy_accuracy_with_and_without_fill(teddy: Pair) -> None:
    left, right, gt = teddy
    bad2, density, _ = scores(stereorig.StereoSGM().compute(left, right), gt)
    assert bad2 < 0.095 and density >= 0.97  # measured 7.5%, 100% (OpenCV SGBM: 22.8%, 81%)
    bad2, density, bad2_valid = scores(stereorig.StereoSGM(fill=False).compute(left, right), gt)
    assert bad2_valid < 0.048 and density > 0.83  # measured 3.7%, 84% (OpenCV: 4.8% at 81%)
    bad2, density, _ = scores(stereorig.StereoBlockMatcher().compute(left, right), gt)
    assert bad2 < 0.20 and density >= 0.97


@pytest.mark.parametrize("shift", [-3, 0, 7])
def test_constant_shift_recovered_including_negative(shift: int) -> None:
    left, right = textured_pair(shift)
    d = stereorig.StereoSGM(min_disparity=-8, num_disparities=20).compute(left, right)
    assert d.shape == left.shape and d.dtype == np.float32
    core = d[10:-10, 20:-20]
    assert np.nanmedian(np.abs(core - shift)) < 0.1
    assert np.mean(np.abs(core - shift) < 0.5) > 0.95


def test_dtypes_and_channels_agree(teddy: Pair) -> None:
    left, right, _ = teddy
    grey_l, grey_r = left[:, :, 1].copy(), right[:, :, 1].copy()
    m = stereorig.StereoSGM(num_threads=2)
    ref = m.compute(grey_l, grey_r)
    assert ref.dtype == np.float32 and ref.shape == grey_l.shape
    assert same(m.compute(grey_l.astype(np.uint16) * 256, grey_r.astype(np.uint16) * 256), ref)
    rgb = m.compute(np.repeat(grey_l[:, :, None], 3, 2), np.repeat(grey_r[:, :, None], 3, 2))
    assert same(rgb, ref)
    assert same(m.compute(grey_l[:, :, None], grey_r[:, :, None]), ref)
    colour = m.compute(left, right)  # real colour: grey by BT.601 weights
    assert colour.shape == grey_l.shape


def test_strided_views_match_copies() -> None:
    left, right = textured_pair(4, width=200, height=120)
    m = stereorig.StereoSGM(num_disparities=16)
    big_l = np.zeros((240, 400), np.uint8)
    big_r = np.zeros((240, 400), np.uint8)
    big_l[::2, ::2], big_r[::2, ::2] = left, right
    assert same(m.compute(big_l[::2, ::2], big_r[::2, ::2]), m.compute(left, right))  # copied views
    assert same(m.compute(big_l[::2, :][:, ::2], big_r[::2, ::2]), m.compute(left, right))


def test_threads_and_simd_levels_identical(teddy: Pair) -> None:
    left, right, _ = teddy
    ref = stereorig.StereoSGM(num_threads=1).compute(left, right)
    assert same(stereorig.StereoSGM(num_threads=2).compute(left, right), ref)
    assert same(stereorig.StereoSGM(simd=stereorig.stereo_simd_targets()[-1]).compute(left, right), ref)


def test_return_confidence(teddy: Pair) -> None:
    left, right, _ = teddy
    d, c = stereorig.StereoSGM(fill=False).compute(left, right, return_confidence=True)
    assert c.shape == d.shape and c.dtype == np.float32
    assert np.all((c >= 0) & (c <= 1))
    assert np.all(c[np.isnan(d)] == 0) and c[np.isfinite(d)].mean() > 0.05
    assert same(d, stereorig.StereoSGM(fill=False).compute(left, right))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"num_disparities": 0}, "num_disparities"),
        ({"paths": 3}, "paths"),
        ({"census": (4, 5)}, "census"),
        ({"census": (9,)}, "census"),
        ({"census": "big"}, "census"),
        ({"p1": 50, "p2": 10}, "p2"),
        ({"uniqueness": 1.0}, "uniqueness"),
        ({"speckle_size": -1}, "speckle_size"),
        ({"speckle_range": float("nan")}, "speckle_range"),
        ({"simd": "avx1024"}, "simd"),
        ({"num_threads": -1}, "num_threads"),
    ],
)
def test_bad_parameters_name_the_argument(kwargs: Dict[str, Any], name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}:"):
        stereorig.StereoSGM(**kwargs)


def test_bad_images_name_the_argument() -> None:
    m = stereorig.StereoSGM(num_disparities=16)
    a = np.zeros((40, 60), np.uint8)
    cases = [  # a dtype the matchers do not take is a TypeError, as for every image argument
        ((a.astype(np.float32), a), "left", TypeError),
        ((a, a.astype(np.float64)), "right", TypeError),
        ((a, np.zeros((40, 61), np.uint8)), "right", ValueError),
        ((a, a.astype(np.uint16)), "right", ValueError),
        ((np.zeros((40, 60, 4), np.uint8), np.zeros((40, 60, 4), np.uint8)), "left", ValueError),
        (("left.png", a), "left", TypeError),
        ((np.zeros((5, 60), np.uint8), np.zeros((5, 60), np.uint8)), "census", ValueError),  # 9x7 window, 5 rows
    ]
    for (left, right), name, error in cases:
        with pytest.raises(error, match=f"^{name}:"):
            m.compute(left, right)
    with pytest.raises(stereorig.InvalidArgumentError, match="^min_disparity:"):
        stereorig.StereoSGM(min_disparity=100).compute(a, a)
    with pytest.raises(ValueError, match="^block_size:"):
        stereorig.StereoBlockMatcher(block_size=4)


def test_reproject_and_ply_round_trip(tmp_path: Path) -> None:
    Q = np.array([[1, 0, 0, -20.0], [0, 1, 0, -10.0], [0, 0, 0, 500.0], [0, 0, 1 / 0.1, 0]])
    d = np.full((20, 40), 25.0, np.float32)
    d[3, 4] = np.nan
    pts = stereorig.reproject_image_to_3d(d, Q)
    assert pts.shape == (20, 40, 3) and pts.dtype == np.float32
    y, x = 7, 30
    w = 25.0 / 0.1
    np.testing.assert_allclose(pts[y, x], [(x - 20) / w, (y - 10) / w, 500 / w], rtol=1e-6)
    assert np.isnan(pts[3, 4]).all()
    colours = np.zeros((20, 40, 3), np.uint8)
    colours[..., 0] = 200
    n = write_ply(tmp_path / "c.ply", pts, colours)
    assert n == 20 * 40 - 1
    v = read_ply(tmp_path / "c.ply")
    assert len(v) == n and np.all(v["red"] == 200)
    np.testing.assert_allclose(v["z"], 2.0, rtol=1e-6)
    with pytest.raises(ValueError, match="^points:"):
        write_ply(tmp_path / "bad.ply", np.zeros((5, 2)))
