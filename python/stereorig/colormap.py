"""Colour-mapped disparity images: near is warm, far is cool, no value is black."""

from __future__ import annotations

from typing import Optional

import numpy as np
import numpy.typing as npt

# Control points of the map from far (0) to near (1): dark blue, blue, cyan, green, yellow, red, dark red.
_STOPS = np.array([0.0, 0.15, 0.35, 0.5, 0.65, 0.85, 1.0])
_COLOURS = np.array(
    [[0, 0, 128], [0, 64, 255], [0, 224, 255], [64, 255, 128], [255, 240, 0], [255, 48, 0], [128, 0, 0]],
    dtype=np.float64,
)


def colorize_disparity(
    disparity: npt.ArrayLike, vmin: Optional[float] = None, vmax: Optional[float] = None
) -> npt.NDArray[np.uint8]:
    """(H, W, 3) uint8 RGB of a disparity map; NaN/inf black. The range defaults to the finite values'
    1st..99th percentiles (robust to a few outliers)."""
    d = np.asarray(disparity, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"disparity: expected shape (H, W), got {d.shape}")
    finite = np.isfinite(d)
    out = np.zeros(d.shape + (3,), dtype=np.uint8)
    if not finite.any():
        return out
    lo = float(np.percentile(d[finite], 1)) if vmin is None else float(vmin)
    hi = float(np.percentile(d[finite], 99)) if vmax is None else float(vmax)
    t = np.clip((d[finite] - lo) / (hi - lo if hi > lo else 1.0), 0.0, 1.0)
    rgb = np.stack([np.interp(t, _STOPS, _COLOURS[:, k]) for k in range(3)], axis=-1)
    out[finite] = np.rint(rgb).astype(np.uint8)
    return out


__all__ = ["colorize_disparity"]
