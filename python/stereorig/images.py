"""Image files as numpy arrays, colour in RGB order."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig.files import PathLike, _path


def imread(path: PathLike, mode: str = "unchanged") -> npt.NDArray[np.generic]:
    """(H, W) grey or (H, W, 3) RGB, uint8/uint16 as stored; ``mode`` "gray" or "color" converts."""
    return _core.imread(_path(path), mode)


def imwrite(path: PathLike, image: npt.ArrayLike) -> None:
    """Writes a grey/RGB/RGBA uint8 or uint16 image; the format follows the extension."""
    _core.imwrite(_path(path), image)
