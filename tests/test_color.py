"""stereorig.color against independent implementations: numpy formulas, OpenCV's cvtColor and Python's colorsys;
the deprecated stereorig.colour alias."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest

import stereorig
from stereorig import color

RNG = np.random.default_rng(7)


def mosaic(rgb: np.ndarray, pattern: str) -> np.ndarray:
    """The Bayer mosaic a sensor with this 2x2 layout (row by row from the top-left) would record."""
    h, w, _ = rgb.shape
    out = np.empty((h, w), dtype=rgb.dtype)
    for dy in range(2):
        for dx in range(2):
            out[dy::2, dx::2] = rgb[dy::2, dx::2, "rgb".index(pattern[2 * dy + dx])]
    return out


def bilinear_demosaic(raw: np.ndarray, pattern: str) -> np.ndarray:
    """Textbook bilinear demosaic in float64: each missing sample is the mean of its nearest same-colour
    neighbours (a normalized convolution), known samples kept."""
    h, w = raw.shape
    out = np.zeros((h, w, 3))
    pad = lambda a: np.pad(a, 1)  # noqa: E731
    for c, name in enumerate("rgb"):
        mask = np.zeros((h, w))
        for dy in range(2):
            for dx in range(2):
                if pattern[2 * dy + dx] == name:
                    mask[dy::2, dx::2] = 1
        values = pad(raw * mask)
        weights = pad(mask)
        kernel = np.array([[1, 2, 1], [2, 4, 2], [1, 2, 1]], dtype=float)
        if name == "g":
            kernel = np.array([[0, 1, 0], [1, 4, 1], [0, 1, 0]], dtype=float)
        num = sum(kernel[i, j] * values[i : i + h, j : j + w] for i in range(3) for j in range(3))
        den = sum(kernel[i, j] * weights[i : i + h, j : j + w] for i in range(3) for j in range(3))
        out[..., c] = np.where(mask > 0, raw, num / den)
    return out


@pytest.mark.parametrize("pattern", color.BAYER_PATTERNS)
def test_demosaic_matches_textbook_bilinear(pattern: str) -> None:
    rgb = RNG.integers(0, 256, size=(40, 48, 3)).astype(np.uint8)
    raw = mosaic(rgb, pattern)
    got = color.demosaic(raw, pattern)
    assert got.shape == (40, 48, 3) and got.dtype == np.uint8
    want = bilinear_demosaic(raw.astype(float), pattern)
    inner = (slice(2, -2), slice(2, -2))  # OpenCV replicates borders its own way
    assert np.abs(got[inner].astype(float) - want[inner]).max() <= 1.0
    # Every pixel's own sample comes through unchanged.
    for dy in range(2):
        for dx in range(2):
            c = "rgb".index(pattern[2 * dy + dx])
            np.testing.assert_array_equal(
                got[2 + dy : -2 : 2, 2 + dx : -2 : 2, c], raw[2 + dy : -2 : 2, 2 + dx : -2 : 2]
            )


@pytest.mark.parametrize("pattern", color.BAYER_PATTERNS)
def test_demosaic_restores_flat_colour_exactly_in_uint16_too(pattern: str) -> None:
    rgb = np.empty((16, 16, 3), dtype=np.uint16)
    rgb[:] = (41000, 9000, 1200)
    got = color.demosaic(mosaic(rgb, pattern), "bayer_" + pattern)
    assert got.dtype == np.uint16
    np.testing.assert_array_equal(got[2:-2, 2:-2], rgb[2:-2, 2:-2])


def test_rgb_to_gray_is_bt601_luma() -> None:
    rgb = RNG.integers(0, 256, size=(30, 20, 3)).astype(np.uint8)
    want = rgb @ np.array([0.299, 0.587, 0.114])
    got = color.rgb_to_gray(rgb)
    assert got.shape == (30, 20) and got.dtype == np.uint8
    assert np.abs(got - want).max() <= 0.51  # rounded to nearest (OpenCV: 15-bit fixed-point weights)
    f = (rgb / 255.0).astype(np.float32)
    np.testing.assert_allclose(color.rgb_to_gray(f), want / 255.0, atol=1e-5)
    u16 = rgb.astype(np.uint16) * 257
    assert np.abs(color.rgb_to_gray(u16) - want * 257).max() <= 2.0  # 16-bit fixed-point weights
    # Non-contiguous views (a crop) are read correctly.
    np.testing.assert_array_equal(color.rgb_to_gray(rgb[5:25, 3:17]), got[5:25, 3:17])


def test_rgb_to_hsv_matches_colorsys() -> None:
    rgb = RNG.integers(0, 256, size=(24, 32, 3)).astype(np.uint8)
    rgb[0, :8] = [
        (255, 0, 0),
        (0, 255, 0),
        (0, 0, 255),
        (255, 255, 0),
        (128, 128, 128),
        (0, 0, 0),
        (255, 255, 255),
        (255, 0, 1),
    ]  # primaries, grey (H = 0 by convention), black, white, a hue just below 360
    hsv = color.rgb_to_hsv(rgb)
    assert hsv.shape == rgb.shape and hsv.dtype == np.float32
    want = np.array([[colorsys.rgb_to_hsv(*(px / 255.0)) for px in row] for row in rgb])
    want[..., 0] *= 360.0
    dh = np.abs(hsv[..., 0] - want[..., 0])
    dh = np.minimum(dh, 360 - dh)  # the circle
    assert dh.max() < 0.01
    np.testing.assert_allclose(hsv[..., 1:], want[..., 1:], atol=1e-5)
    assert hsv[..., 0].min() >= 0 and hsv[..., 0].max() < 360
    np.testing.assert_allclose(hsv[0, :4, 0], [0, 120, 240, 60], atol=1e-3)
    assert hsv[0, 4, 1] == 0 and hsv[0, 4, 0] == 0
    assert 359 < hsv[0, 7, 0] < 360
    np.testing.assert_allclose(color.rgb_to_hsv(rgb.astype(np.float64) / 255), hsv, atol=1e-4)
    np.testing.assert_allclose(color.rgb_to_hsv(rgb.astype(np.uint16) * 257), hsv, atol=1e-4)


def test_bad_input_raises_typed_errors() -> None:
    rgb = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ValueError, match="pattern"):
        color.demosaic(np.zeros((4, 4), np.uint8), "rgbg")
    with pytest.raises(ValueError, match="raw"):
        color.demosaic(rgb, "rggb")
    with pytest.raises(TypeError, match="raw"):  # a wrong dtype is a TypeError, as for every image argument
        color.demosaic(np.zeros((4, 4), np.float32), "rggb")
    with pytest.raises(ValueError, match="2x2"):
        color.demosaic(np.zeros((1, 4), np.uint8), "rggb")
    with pytest.raises(ValueError, match="rgb"):
        color.rgb_to_gray(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="rgb"):
        color.rgb_to_hsv(np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(TypeError, match="dtype"):
        color.rgb_to_hsv(np.zeros((4, 4, 3), np.int64))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        color.rgb_to_hsv(np.full((2, 2, 3), 2.0))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        color.rgb_to_hsv(np.full((2, 2, 3), np.nan, np.float32))
    assert stereorig.color is color


def test_one_gray_arithmetic_opencvs_fixed_point() -> None:
    # OpenCV 4's RGB2GRAY for 8-bit: 15-bit fixed-point BT.601 weights, rounded (written out here independently).
    rgb = RNG.integers(0, 256, size=(37, 53, 3)).astype(np.uint8)
    c = rgb.astype(np.uint32)
    want = ((c[..., 0] * 9798 + c[..., 1] * 19235 + c[..., 2] * 3735 + (1 << 14)) >> 15).astype(np.uint8)
    np.testing.assert_array_equal(color.rgb_to_gray(rgb), want)
    np.testing.assert_array_equal(color.bgr_to_gray(rgb[..., ::-1]), want)
    # The matcher grays color input with the same arithmetic: matching RGB equals matching its gray.
    left = RNG.integers(0, 256, size=(48, 96, 3)).astype(np.uint8)
    right = np.roll(left, -4, axis=1)
    sgm = stereorig.StereoSGM(num_disparities=16)
    a = sgm.compute(left, right)
    b = sgm.compute(color.rgb_to_gray(left), color.rgb_to_gray(right))
    np.testing.assert_array_equal(a, b)


def test_the_old_names_warn_and_give_the_same_results() -> None:
    rgb = RNG.integers(0, 256, size=(8, 8, 3)).astype(np.uint8)
    with pytest.warns(DeprecationWarning, match="stereorig.color.rgb_to_gray"):
        old = stereorig.colour.rgb_to_grey
    np.testing.assert_array_equal(old(rgb), color.rgb_to_gray(rgb))
    with pytest.warns(DeprecationWarning, match="stereorig.color.demosaic"):
        assert stereorig.colour.demosaic is color.demosaic
