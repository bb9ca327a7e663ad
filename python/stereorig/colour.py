"""Colour utilities for camera images, numpy in and out, computed by OpenCV:

    rgb = stereorig.colour.demosaic(raw, "rggb")    # (H, W) Bayer mosaic -> (H, W, 3) RGB, same dtype
    grey = stereorig.colour.rgb_to_grey(rgb)        # 0.299 R + 0.587 G + 0.114 B, same dtype
    hsv = stereorig.colour.rgb_to_hsv(rgb)          # float32; H degrees in [0, 360), S and V in [0, 1]

``pattern`` names the mosaic's top-left 2x2 block row by row (``"rggb"`` is R G / G B), as V4L2's
``V4L2_PIX_FMT_SRGGB8`` does; ``"bayer_rggb"`` (stereorig's pixel-format name) works too. Demosaicing is
OpenCV's bilinear one. Images are read in place when their rows are contiguous; results are new arrays.
Bad input (wrong shape or dtype, an unknown pattern) raises ``ValueError``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from stereorig import _core

BAYER_PATTERNS = ("rggb", "bggr", "grbg", "gbrg")


def _image(value: Any, name: str, dtypes: tuple[type, ...]) -> npt.NDArray[Any]:
    a = np.asarray(value)
    if a.dtype == np.float64 and np.float32 in dtypes:
        a = a.astype(np.float32)  # a copy: OpenCV's colour conversions take float32
    if a.dtype.type not in dtypes:
        names = ", ".join(np.dtype(d).name for d in dtypes)
        raise ValueError(f"{name}: expected dtype {names}, got {a.dtype}")
    return a


def demosaic(raw: npt.ArrayLike, pattern: str) -> npt.NDArray[Any]:
    """(H, W) uint8 or uint16 Bayer mosaic -> (H, W, 3) RGB of the same dtype."""
    a = _image(raw, "raw", (np.uint8, np.uint16))
    if a.ndim != 2:
        raise ValueError(f"raw: expected a (H, W) Bayer mosaic, got shape {a.shape}")
    if not isinstance(pattern, str):
        raise ValueError(f"pattern: expected one of {', '.join(BAYER_PATTERNS)}, got {pattern!r}")
    return np.asarray(_core._demosaic(a, pattern))


def rgb_to_grey(rgb: npt.ArrayLike) -> npt.NDArray[Any]:
    """(H, W, 3) RGB (uint8, uint16 or float) -> (H, W) luma 0.299 R + 0.587 G + 0.114 B, same dtype
    (float64 input gives float32)."""
    a = _image(rgb, "rgb", (np.uint8, np.uint16, np.float32))
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"rgb: expected shape (H, W, 3), got {a.shape}")
    return np.asarray(_core._rgb_to_grey(a))


rgb_to_gray = rgb_to_grey


def rgb_to_hsv(rgb: npt.ArrayLike) -> npt.NDArray[np.float32]:
    """(H, W, 3) RGB -> (H, W, 3) float32 HSV: H in degrees [0, 360) (0 where S = 0), S and V in [0, 1].
    uint8 is scaled by 1/255, uint16 by 1/65535; float input must already be in [0, 1]."""
    a = _image(rgb, "rgb", (np.uint8, np.uint16, np.float32))
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"rgb: expected shape (H, W, 3), got {a.shape}")
    if a.dtype == np.float32 and a.size and not (np.isfinite(a).all() and a.min() >= 0 and a.max() <= 1):
        raise ValueError("rgb: float images must hold finite values in [0, 1]")
    return np.asarray(_core._rgb_to_hsv(a))


__all__ = ["BAYER_PATTERNS", "demosaic", "rgb_to_grey", "rgb_to_gray", "rgb_to_hsv"]
