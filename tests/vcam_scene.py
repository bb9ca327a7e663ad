"""A numpy port of the virtual camera's analytic scene (cpp/src/devices/openni2/virtual_camera/scene.h), written
separately from the driver so that Python tests check the pixels the driver streams against an independent
evaluation: a wall z = z0 / (1 - 0.25 y) with z0 = 2500 + 2 (k % 250), a sphere of radius 350 mm at
(-300 + 4 (k % 150), 100, 1500), and no measurement in the leftmost width/32 columns."""

from __future__ import annotations

import math

import numpy as np

HFOV = float(np.float32(58.0 * math.pi / 180.0))  # the driver reports float fields of view
VFOV = float(np.float32(45.0 * math.pi / 180.0))


def focal_lengths(width: int, height: int) -> tuple[float, float]:
    return (width / 2.0) / math.tan(HFOV / 2.0), (height / 2.0) / math.tan(VFOV / 2.0)


def depth_mm(width: int, height: int, k: int, step: int = 1) -> np.ndarray:
    """Float depth in mm of frame k at every `step`-th row and column of the (height, width) image;
    0 = no measurement."""
    fx, fy = focal_lengths(width, height)
    v, u = np.mgrid[0:height:step, 0:width:step].astype(np.float64)
    x = (u - (width - 1) / 2.0) / fx
    y = (v - (height - 1) / 2.0) / fy
    z = (2500.0 + 2.0 * (k % 250)) / (1.0 - 0.25 * y)
    cx, cy, cz = -300.0 + 4.0 * (k % 150), 100.0, 1500.0
    a = x * x + y * y + 1.0
    b = -2.0 * (x * cx + y * cy + cz)
    c = cx * cx + cy * cy + cz * cz - 350.0 * 350.0
    disc = b * b - 4.0 * a * c
    t = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2.0 * a)
    hit = (disc >= 0.0) & (t > 0.0) & (t < z)
    z = np.where(hit, t, z)
    z[u < width // 32] = 0.0
    return z


def depth_1mm(width: int, height: int, k: int, step: int = 1) -> np.ndarray:
    """The DEPTH_1_MM pixels: depth rounded half away from zero (C's llround)."""
    return np.floor(depth_mm(width, height, k, step) + 0.5).astype(np.uint16)
