"""Point clouds: a small binary PLY writer (xyz float32 + rgb uint8, little-endian), NaN points skipped."""
from __future__ import annotations

import os
from typing import Optional, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, "os.PathLike[str]"]


def write_ply(path: PathLike, points: npt.ArrayLike, colors: Optional[npt.ArrayLike] = None) -> int:
    """Writes ``points`` ((N, 3) or (H, W, 3), any real dtype, stored as float32) and optional ``colors``
    (same leading shape, 3 channels; uint8, or grey (N,) / (H, W) repeated to RGB) as a binary little-endian
    PLY. Points with a non-finite coordinate are skipped. Returns the number of points written."""
    pts = np.asarray(points, dtype=np.float32)
    if pts.ndim < 2 or pts.shape[-1] != 3:
        raise ValueError(f"points: expected shape (N, 3) or (H, W, 3), got {pts.shape}")
    pts = pts.reshape(-1, 3)
    rgb: Optional[npt.NDArray[np.uint8]] = None
    if colors is not None:
        c = np.asarray(colors)
        if c.shape == np.asarray(points).shape[:-1]:
            c = np.repeat(c[..., None], 3, axis=-1)  # grey
        if c.shape[:-1] != np.asarray(points).shape[:-1] or c.shape[-1] != 3:
            raise ValueError(f"colors: expected shape {np.asarray(points).shape[:-1] + (3,)} to match points, "
                             f"got {c.shape}")
        if c.dtype != np.uint8:
            raise ValueError(f"colors: expected dtype uint8, got {c.dtype}")
        rgb = c.reshape(-1, 3)
    keep = np.isfinite(pts).all(axis=1)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if rgb is not None:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
    vertices = np.empty(int(keep.sum()), dtype=fields)
    for i, name in enumerate("xyz"):
        vertices[name] = pts[keep, i]
    if rgb is not None:
        for i, name in enumerate(("red", "green", "blue")):
            vertices[name] = rgb[keep, i]
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(vertices)}",
              "property float x", "property float y", "property float z"]
    if rgb is not None:
        header += ["property uchar red", "property uchar green", "property uchar blue"]
    header.append("end_header")
    with open(os.fspath(path), "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(vertices.tobytes())
    return len(vertices)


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


__all__ = ["write_ply", "read_ply"]
