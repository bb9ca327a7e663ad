"""A small depth-only recording written by hand (the portable format): the hostile tests' playback source."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import numpy as np

import stereorig

HEADER = "set,stream,index,timestamp,host_time,file"


def index_rows(sets: int) -> List[str]:
    """frames.csv lines (no header) of depth-only sets 0..sets-1 at 30 fps."""
    return [f"{k},depth,{k},{k / 30:.9f},{100 + k / 30:.9f},depth/{k:06d}.png" for k in range(sets)]


def write_depth_recording(directory: Path, sets: int = 3, rows: Optional[List[str]] = None) -> Path:
    """`sets` 4x6 depth PNGs (pixel value 1000 + set) and frames.csv holding `rows` (default: the sets' own)."""
    (directory / "depth").mkdir(parents=True, exist_ok=True)
    for k in range(sets):
        stereorig.imwrite(directory / "depth" / f"{k:06d}.png", np.full((4, 6), 1000 + k, np.uint16))
    lines = index_rows(sets) if rows is None else rows
    (directory / "frames.csv").write_text("\n".join([HEADER, *lines]) + "\n")
    return directory
