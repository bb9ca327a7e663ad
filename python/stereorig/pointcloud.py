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


_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2", "int16": "<i2", "ushort": "<u2",
    "uint16": "<u2", "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4", "float": "<f4", "float32": "<f4",
    "double": "<f8", "float64": "<f8",
}  # fmt: skip


def read_ply(path: PathLike) -> npt.NDArray[np.void]:
    """Reads the vertices of a binary little-endian PLY (such as :func:`write_ply`'s) into a structured array.

    Scalar properties of any PLY type; a vertex element with list properties, other formats, or a file cut short
    are a :class:`stereorig.FormatError` naming the file and, for the header, the line."""
    name = os.fspath(path)
    with open(name, "rb") as f:
        data = f.read()
    marker = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or marker < 0:
        raise _core.FormatError(f"{name}: not a PLY file (no 'ply' ... 'end_header' header)")
    end = marker + len(b"end_header\n")
    try:
        lines = data[:end].decode("ascii").splitlines()
    except UnicodeDecodeError as e:
        raise _core.FormatError(f"{name}: the PLY header is not ASCII (byte {e.start})") from None
    if lines[1:2] != ["format binary_little_endian 1.0"]:
        raise _core.FormatError(f"{name}:2: expected 'format binary_little_endian 1.0', got {lines[1:2]}")
    count, fields, element, offset_ok = None, [], None, True
    for number, line in enumerate(lines[2:-1], start=3):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "element" and len(words) == 3:
            if element == "vertex":
                break  # the vertices come first in the body; later elements are not read
            element = words[1]
            if element == "vertex":
                if not words[2].isdigit():
                    raise _core.FormatError(f"{name}:{number}: vertex count: expected an integer, got {words[2]!r}")
                count = int(words[2])
            else:
                offset_ok = False  # another element before the vertices: their offset is unknown
        elif words[0] == "property" and element == "vertex":
            if len(words) != 3:
                raise _core.FormatError(f"{name}:{number}: only scalar vertex properties are supported: {line!r}")
            if words[1] not in _PLY_TYPES:
                raise _core.FormatError(f"{name}:{number}: unknown property type {words[1]!r}")
            fields.append((words[2], _PLY_TYPES[words[1]]))
        elif words[0] not in ("property",):
            raise _core.FormatError(f"{name}:{number}: unexpected header line {line!r}")
    if count is None or not fields:
        raise _core.FormatError(f"{name}: no vertex element with properties")
    if not offset_ok:
        raise _core.FormatError(f"{name}: elements before 'vertex' are not supported")
    try:
        dtype = np.dtype(fields)
    except (ValueError, TypeError) as e:
        raise _core.FormatError(f"{name}: bad vertex properties ({e})") from None
    if count * dtype.itemsize > len(data) - end:
        raise _core.FormatError(
            f"{name}: cut short: {count} vertices need {count * dtype.itemsize} bytes, the file has {len(data) - end}"
        )
    return np.frombuffer(data, dtype=dtype, count=count, offset=end)


__all__ = ["write_ply", "write_pcd", "read_ply"]
