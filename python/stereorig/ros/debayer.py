"""image_proc's debayer step without ROS: the grey and colour images of a raw frame of any supported encoding.

* ``to_gray``: mono images pass through (mono16 stays 16-bit, as image_proc passes it); rgb8/bgr8 and the
  demosaiced bayer_* frames become mono8 with OpenCV's integer weights (0.299 R + 0.587 G + 0.114 B).
* ``to_color``: RGB (H, W, 3) uint8 for rgb8, bgr8 and bayer_* (OpenCV's bilinear demosaic, as image_proc's
  default), the grey image itself for mono8.
* ``to_8bit``: 16-bit mono frames brought to 8 bit for consumers that only take bytes (chessboard detection,
  point colours): shifted right by the bits the brighter frame actually uses beyond 8, the rule stereorig's
  matcher applies to its own 16-bit inputs, so a 12-bit sensor in mono16 keeps its 8 most significant used
  bits instead of turning black (a fixed >> 8) or being stretched by noise (a min/max normalization).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from stereorig.color import bgr_to_gray, demosaic, rgb_to_gray

BAYER = ("bayer_rggb8", "bayer_bggr8", "bayer_gbrg8", "bayer_grbg8")
MONO16 = ("mono16", "16UC1")
GRAY_SOURCES = ("mono8", "mono16", "rgb8", "bgr8") + BAYER


def bayer_pattern(encoding: str) -> str:
    """ "bayer_rggb8" -> "rggb" (the mosaic's top-left 2x2 block, row by row)."""
    if encoding not in BAYER:
        raise ValueError(f"encoding: expected one of {BAYER}, got {encoding!r}")
    return encoding[len("bayer_") : -1]


def to_gray(image: npt.NDArray[Any], encoding: str) -> npt.NDArray[Any]:
    """Gray of a raw image as image_proc forms it: cv::cvtColor(..., COLOR_RGB2GRAY / COLOR_BGR2GRAY), which is
    stereorig.color's arithmetic; Bayer mosaics are demosaiced first; mono images unchanged."""
    if encoding in ("mono8", "mono16"):
        return image
    if encoding in BAYER:
        return to_gray(demosaic(image, bayer_pattern(encoding)), "rgb8")
    if encoding not in ("rgb8", "bgr8"):
        raise ValueError(f"encoding: expected one of {GRAY_SOURCES}, got {encoding!r}")
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image: {encoding} expects an (H, W, 3) array, got shape {image.shape}")
    gray = rgb_to_gray(image) if encoding == "rgb8" else bgr_to_gray(image)
    return gray.astype(np.uint8)


def to_color(image: npt.NDArray[Any], encoding: str) -> npt.NDArray[np.uint8]:
    """RGB uint8 of an 8-bit raw image (a view for rgb8 and bgr8); mono8 stays grey (H, W)."""
    if encoding in ("mono8", "rgb8"):
        return image
    if encoding == "bgr8":
        return image[..., ::-1]
    if encoding in BAYER:
        return demosaic(image, bayer_pattern(encoding))
    raise ValueError(f"encoding: expected one of {('mono8', 'rgb8', 'bgr8') + BAYER}, got {encoding!r}")


def used_bits_shift(*images: npt.NDArray[Any]) -> int:
    """Right shift that brings the brightest pixel of ``images`` (uint16) under 256: bits used beyond 8."""
    top = max(int(image.max()) for image in images)
    return max(0, top.bit_length() - 8)


def to_8bit(image: npt.NDArray[Any], shift: int) -> npt.NDArray[np.uint8]:
    """A uint16 image shifted right by ``shift`` (see ``used_bits_shift``) as uint8, saturated at 255."""
    if image.dtype != np.uint16:
        raise ValueError(f"image: expected dtype uint16, got {image.dtype}")
    reduced: npt.NDArray[np.uint8] = np.minimum(image >> shift, 255).astype(np.uint8)
    return reduced


def to_gray8(image: npt.NDArray[Any], encoding: str) -> npt.NDArray[np.uint8]:
    """8-bit grey of one raw frame of any grey-able encoding (16-bit mono frames as ``to_8bit`` of themselves)."""
    if encoding in MONO16:
        return to_8bit(image, used_bits_shift(image))
    return to_gray(image, encoding)
