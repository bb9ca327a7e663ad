"""Point-cloud files: PLY (binary little-endian or ASCII) and PCD (binary or ASCII), written by the C++ core.

Points are ``(N, 3)`` or organized ``(H, W, 3)`` (any real dtype, stored as float32, metres); optional ``colors``
of the same leading shape (uint8 RGB, or grey ``(N,)`` / ``(H, W)`` repeated to RGB) and ``normals`` (same shape
as the points). A :class:`stereorig.PointCloud` may be passed instead of the arrays.
"""

from __future__ import annotations

import os
from typing import Any, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from stereorig import _core

PathLike = Union[str, "os.PathLike[str]"]


def _arrays(points: Any, colors: Any, normals: Any) -> Tuple[Any, Any, Any]:
    """(points, colors, normals) with a PointCloud unpacked and grey colours repeated to RGB."""
    if hasattr(points, "points") and hasattr(points, "colors") and hasattr(points, "normals"):
        cloud = points
        points = cloud.points
        colors = cloud.colors if colors is None else colors
        normals = cloud.normals if normals is None else normals
    if colors is not None:
        c = np.asarray(colors)
        p_shape = np.shape(points)
        if c.shape == tuple(p_shape[:-1]):
            c = np.repeat(c[..., None], 3, axis=-1)  # grey
        colors = c
    return points, colors, normals


def write_ply(
    path: PathLike,
    points: Any,
    colors: Optional[npt.ArrayLike] = None,
    normals: Optional[npt.ArrayLike] = None,
    *,
    binary: bool = True,
) -> int:
    """Writes a PLY file (``binary`` little-endian, else ASCII) with vertex properties x y z, then red green blue
    and nx ny nz when given. Points with a non-finite coordinate are skipped. Returns the number written."""
    p, c, n = _arrays(points, colors, normals)
    return int(_core.write_ply(os.fspath(path), p, c, n, binary))


def write_pcd(
    path: PathLike,
    points: Any,
    colors: Optional[npt.ArrayLike] = None,
    normals: Optional[npt.ArrayLike] = None,
    *,
    binary: bool = True,
    organized: bool = True,
) -> int:
    """Writes a PCD v0.7 file (``DATA binary`` or ``ascii``) with FIELDS x y z [rgb] [normal_x normal_y normal_z]
    (rgb packed as 0x00RRGGBB, TYPE U). An (H, W, 3) cloud with ``organized`` keeps its grid and NaN points (PCL's
    organized cloud); otherwise only finite points are written. Returns the number of points stored."""
    p, c, n = _arrays(points, colors, normals)
    return int(_core.write_pcd(os.fspath(path), p, c, n, binary, organized))


def read_ply(path: PathLike) -> npt.NDArray[np.void]:
    """Reads a binary little-endian PLY written by :func:`write_ply` (vertex element, float/uchar properties)
    into a structured array: for tests and quick checks, not a general PLY reader."""
    with open(os.fspath(path), "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    if lines[0] != "ply" or lines[1] != "format binary_little_endian 1.0":
        raise ValueError(f"{os.fspath(path)}: not a binary little-endian PLY")
    count = 0
    fields = []
    for line in lines[2:]:
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            count = int(words[2])
        elif words[0] == "property":
            fields.append((words[2], {"float": "<f4", "uchar": "u1"}[words[1]]))
    return np.frombuffer(data[end:], dtype=fields, count=count)


__all__ = ["write_ply", "write_pcd", "read_ply"]
