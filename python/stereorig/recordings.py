"""Recordings in the portable format (``stereorig record``, :class:`stereorig.DirectoryRecorder`) as inputs to
offline work: record a board session on the robot, calibrate on a desk. ``frames.csv`` lists every frame; a stereo
rig's right camera is stored as ``<stream>_1`` (``color/`` and ``color_1/``)."""

from __future__ import annotations

import os
import warnings
from typing import List, Sequence

from stereorig import _core


def is_recording(path: str) -> bool:
    """True for a folder holding a stereorig recording (its frames.csv)."""
    return os.path.isdir(path) and os.path.isfile(os.path.join(path, "frames.csv"))


def recording_images(directory: str, stream: str = "color", sensor: int = 0, every: int = 1) -> List[str]:
    """The image files of one stream of a recording, in recording order: ``stream`` "color" | "ir" | "depth",
    ``sensor`` 0 (or 1 for a rig's right camera), every ``every``-th frame."""
    if not is_recording(directory):
        raise FileNotFoundError(f"{directory}: not a stereorig recording (no frames.csv)")
    if every < 1:
        raise ValueError(f"every: expected a positive integer, got {every}")
    name = stream if sensor == 0 else f"{stream}_{sensor}"
    # The one reader of frames.csv (C++, as playback uses it): paths that leave the recording, non-finite or
    # decreasing timestamps are errors naming the line; a cut last line is dropped with a warning.
    rows, warning = _core.read_recording_index(directory)
    if warning:
        warnings.warn(warning, RuntimeWarning, stacklevel=2)
    files = [row[5] for row in rows if row[1] == name]
    if not files:
        raise ValueError(f"{directory}: the recording has no '{name}' frames")
    return files[::every]


def expand_images(paths: Sequence[str], every: int = 1) -> List[str]:
    """`paths` with each recording folder replaced by its colour images (IR when it has no colour)."""
    out: List[str] = []
    for path in paths:
        if not is_recording(path):
            out.append(path)
            continue
        try:
            out.extend(recording_images(path, "color", 0, every))
        except ValueError:
            out.extend(recording_images(path, "ir", 0, every))
    return out


__all__ = ["is_recording", "recording_images", "expand_images"]
