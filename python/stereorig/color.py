"""Color conversions of camera images, numpy in and out, computed by the library's image layer (OpenCV's cvtColor
arithmetic, the one every part of stereorig uses):

    rgb = stereorig.color.demosaic(raw, "rggb")    # (H, W) Bayer mosaic -> (H, W, 3) RGB, same dtype
    gray = stereorig.color.rgb_to_gray(rgb)        # 0.299 R + 0.587 G + 0.114 B, same dtype
    hsv = stereorig.color.rgb_to_hsv(rgb)          # float32; H degrees in [0, 360), S and V in [0, 1]

``pattern`` names the mosaic's top-left 2x2 block row by row (``"rggb"`` is R G / G B), as V4L2's
``V4L2_PIX_FMT_SRGGB8`` does; ``"bayer_rggb"`` (stereorig's pixel-format name) works too. Demosaicing is
OpenCV's bilinear one. Images are read in place when their rows are contiguous (float64 RGB is copied to
float32); results are new arrays. A wrong dtype raises ``TypeError``, a wrong shape or pattern ``ValueError``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from stereorig import _core

BAYER_PATTERNS = ("rggb", "bggr", "grbg", "gbrg")


def _float64_as_float32(value: Any) -> Any:
    a = np.asarray(value) if not isinstance(value, np.ndarray) else value
    return a.astype(np.float32) if a.dtype == np.float64 else value  # a copy: the conversions take float32


def demosaic(raw: npt.ArrayLike, pattern: str) -> npt.NDArray[Any]:
    """(H, W) uint8 or uint16 Bayer mosaic -> (H, W, 3) RGB of the same dtype."""
    if not isinstance(pattern, str):
        raise TypeError(f"pattern: expected one of {', '.join(BAYER_PATTERNS)}, got {type(pattern).__name__}")
    return np.asarray(_core._demosaic(raw, pattern))


def rgb_to_gray(rgb: npt.ArrayLike) -> npt.NDArray[Any]:
    """(H, W, 3) RGB (uint8, uint16 or float) -> (H, W) luma 0.299 R + 0.587 G + 0.114 B, same dtype
    (float64 input gives float32)."""
    return np.asarray(_core._rgb_to_gray(_float64_as_float32(rgb)))


def bgr_to_gray(bgr: npt.ArrayLike) -> npt.NDArray[Any]:
    """As :func:`rgb_to_gray` for OpenCV's BGR channel order."""
    a = np.asarray(bgr)
    return rgb_to_gray(a[..., ::-1] if a.ndim == 3 else a)


def rgb_to_hsv(rgb: npt.ArrayLike) -> npt.NDArray[np.float32]:
    """(H, W, 3) RGB -> (H, W, 3) float32 HSV: H in degrees [0, 360) (0 where S = 0), S and V in [0, 1].
    uint8 is scaled by 1/255, uint16 by 1/65535; float input must already be in [0, 1]."""
    a = _float64_as_float32(rgb)
    if isinstance(a, np.ndarray) and a.dtype == np.float32 and a.size:
        if not (np.isfinite(a).all() and a.min() >= 0 and a.max() <= 1):
            raise ValueError("rgb: float images must hold finite values in [0, 1]")
    return np.asarray(_core._rgb_to_hsv(a))


__all__ = ["BAYER_PATTERNS", "bgr_to_gray", "demosaic", "rgb_to_gray", "rgb_to_hsv"]
