"""Structured-light depth (the Kinect / PrimeSense principle): simulate and decode speckle images.

The projector is a virtual camera whose "image" is the reference image: the pattern as the IR camera sees it
on a fronto-parallel plane at ``z0``. Sign convention: IR camera at the origin, projector ``b`` metres along
its +x axis (b > 0), parallel axes, focal ``f`` px. A dot seen at reference column ``x_ref`` is seen at IR
column ``x`` on a surface at depth Z with::

    d = x - x_ref = f b (1/Z - 1/z0)        1/Z = 1/z0 + d / (f b)

so d > 0 nearer than z0 and d < 0 beyond it (our matchers' convention with the IR image as the left image).

Depth images returned here are float32 metres with NaN where there is no value.

>>> import stereorig.structured_light as sl
>>> scene = sl.Scene().add_plane([0, 0, 1], 2.0)
>>> projector = sl.SpeckleProjector()                       # Kinect-like: VGA, f = 580 px, b = 7.5 cm
>>> frame = sl.simulate_ir(scene, projector)                 # frame.ir, frame.depth (truth), frame.lit
>>> reference = sl.reference_image(projector, z0=1.0)
>>> depth = sl.decode_speckle(frame.ir, reference, f=580, b=0.075, z0=1.0)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from stereorig import _core
from stereorig._core import Scene, SpeckleDecoder, SpeckleProjector

__all__ = [
    "Scene",
    "SpeckleProjector",
    "SpeckleDecoder",
    "SpeckleFrame",
    "simulate_ir",
    "reference_image",
    "decode_speckle",
    "speckle_disparity_from_depth",
    "speckle_depth_from_disparity",
    "speckle_disparity_range",
    "kinect_raw_to_depth",
    "depth_to_kinect_raw",
    "kinect_raw_to_disparity",
    "disparity_to_kinect_raw",
    "KINECT_RAW_C0",
    "KINECT_RAW_C1",
    "KINECT_RAW_INVALID",
]

#: Nicolas Burrus's fit of the Kinect v1 raw 11-bit disparity: Z [m] = 1 / (C1 * raw + C0). It is the
#: triangulation law Z = 8 f b / (doff - raw) (ROS kinect_calibration/technical) with raw in 1/8 px,
#: f b = -1 / (8 C1) (about 40.7 px m) and doff = -C0 / C1 (about 1084.6).
KINECT_RAW_C1: float = _core.KINECT_RAW_C1
KINECT_RAW_C0: float = _core.KINECT_RAW_C0
KINECT_RAW_INVALID = 2047


class SpeckleFrame(NamedTuple):
    """A simulated IR frame: ``ir`` uint8 (H, W); ``depth`` float32 (H, W) ground truth (camera Z, metres,
    NaN where no surface); ``lit`` bool (H, W), True where the pattern reaches the pixel's scene point."""

    ir: np.ndarray
    depth: np.ndarray
    lit: np.ndarray


def simulate_ir(scene: Scene, projector: SpeckleProjector, ir_from_world: Any = None, **options: Any) -> SpeckleFrame:
    """IR image of ``scene`` under ``projector``'s speckle pattern, seen by ``projector.camera`` placed by
    ``ir_from_world`` (a :class:`stereorig.Rigid3`; None = identity).

    options: supersampling (3), pattern_level (DN), ambient (DN), blur_sigma (px), falloff (False),
    falloff_distance (m), electrons_per_dn (shot-noise gain; 0 = off), read_noise (DN), noise_seed,
    num_threads. Deterministic for given seeds. The GIL is released while rendering."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: expected a stereorig.structured_light.Scene, got {type(scene).__name__}")
    if not isinstance(projector, SpeckleProjector):
        raise TypeError(f"projector: expected a SpeckleProjector, got {type(projector).__name__}")
    ir, depth, lit = _core.simulate_speckle(scene, projector, ir_from_world, **options)
    return SpeckleFrame(ir, depth, lit.astype(bool))


def reference_image(projector: SpeckleProjector, z0: float = 1.0, noise: bool = False, **options: Any) -> Any:
    """The reference image (uint8 (H, W)): the pattern on a white fronto-parallel plane at ``z0`` metres seen
    by the same camera with the same render options; noise-free unless ``noise`` (a factory reference is the
    average of many frames)."""
    if not isinstance(projector, SpeckleProjector):
        raise TypeError(f"projector: expected a SpeckleProjector, got {type(projector).__name__}")
    return _core.speckle_reference(projector, float(z0), bool(noise), **options)


def decode_speckle(
    ir: Any,
    reference: Any,
    f: float = 580.0,
    b: float = 0.075,
    z0: float = 1.0,
    method: str = "block",
    z_min: float = 0.5,
    z_max: float = 5.0,
    return_disparity: bool = False,
    **options: Any,
) -> Any:
    """Depth (float32 (H, W) metres, NaN where the pattern is not matched) of an IR speckle image.

    Matches ``ir`` against ``reference`` along rows with StereoBlockMatcher (``method="block"``, the fast one)
    or StereoSGM (``"sgm"``) over the disparities of depths [z_min, z_max], then 1/Z = 1/z0 + d/(f b).
    ir, reference: (H, W) uint8/uint16 of one shape (undistorted), read without copying. options:
    block_size, census, paths, p1, p2, uniqueness, lr_check, subpixel, speckle_size, speckle_range,
    normalize_window (local contrast normalization before matching, 15 px; 0 = off), normalize_eps, num_threads. With
    ``return_disparity`` returns (depth, disparity). For a stream build a
    :class:`SpeckleDecoder` once. The GIL is released while matching."""
    if method not in ("block", "sgm"):
        raise ValueError(f'method: expected "block" or "sgm", got {method!r}')
    decoder = SpeckleDecoder(f=f, b=b, z0=z0, method=method, z_min=z_min, z_max=z_max, **options)
    return decoder.decode(ir, reference, return_disparity=return_disparity)


def _check_geometry(f: float, b: float, z0: float) -> None:
    if not (math.isfinite(f) and f > 0):
        raise ValueError(f"f: expected a positive focal length in pixels, got {f}")
    if not (math.isfinite(b) and b != 0):
        raise ValueError(f"b: expected a finite non-zero baseline in metres, got {b}")
    if not (math.isfinite(z0) and z0 > 0):
        raise ValueError(f"z0: expected a positive reference distance in metres, got {z0}")


def speckle_disparity_from_depth(z: Any, f: float = 580.0, b: float = 0.075, z0: float = 1.0) -> Any:
    """d = f b (1/Z - 1/z0) (pixels) for depths Z (metres, scalar or array)."""
    _check_geometry(f, b, z0)
    z = np.asarray(z, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = f * b * (1.0 / z - 1.0 / z0)
    return float(d) if d.ndim == 0 else d


def speckle_depth_from_disparity(d: Any, f: float = 580.0, b: float = 0.075, z0: float = 1.0) -> Any:
    """Z = 1 / (1/z0 + d/(f b)) (metres), NaN where that is not a positive depth."""
    _check_geometry(f, b, z0)
    d = np.asarray(d, dtype=np.float64)
    inv = 1.0 / z0 + d / (f * b)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(inv > 0, 1.0 / inv, np.nan)
    return float(z) if z.ndim == 0 else z


def speckle_disparity_range(
    z_min: float, z_max: float, f: float = 580.0, b: float = 0.075, z0: float = 1.0
) -> tuple[int, int]:
    """(min_disparity, num_disparities) the decoder searches for depths [z_min, z_max]."""
    decoder = SpeckleDecoder(f=f, b=b, z0=z0, z_min=z_min, z_max=z_max)
    return decoder.min_disparity, decoder.num_disparities


def kinect_raw_to_depth(raw: Any) -> Any:
    """Kinect v1 raw 11-bit disparity -> depth in metres, Z = 1 / (C1 raw + C0) (Burrus's fit).

    raw: a number or an integer array (uint16 images are converted in C++); 2047, negative values and values
    at or beyond doff (about 1084.6) give NaN. Returns float (scalar) or float32 array."""
    if np.isscalar(raw):
        if isinstance(raw, (bool, np.bool_)) or not isinstance(raw, (int, float, np.integer, np.floating)):
            raise TypeError(f"raw: expected a number or an integer array, got {type(raw).__name__}")
        return _core.kinect_raw_to_depth_scalar(float(raw))
    a = np.asarray(raw)
    if a.dtype.kind not in "iu":
        raise TypeError(f"raw: expected an integer array (uint16 raw values), got dtype {a.dtype}")
    invalid = (a < 0) | (a > KINECT_RAW_INVALID)
    a16 = np.where(invalid, KINECT_RAW_INVALID, a).astype(np.uint16)
    shape = a16.shape
    out = _core.kinect_raw_to_depth_image(np.ascontiguousarray(a16.reshape(1, -1) if a16.ndim != 2 else a16))
    return out.reshape(shape)


def depth_to_kinect_raw(depth: Any) -> Any:
    """Depth in metres -> Kinect v1 raw 11-bit disparity, round((1/Z - C0) / C1); 2047 where Z is NaN, <= 0 or
    outside the raw range. depth: a number or a real array. Returns int (scalar) or uint16 array."""
    if np.isscalar(depth):
        if isinstance(depth, (bool, np.bool_)) or not isinstance(depth, (int, float, np.integer, np.floating)):
            raise TypeError(f"depth: expected a number or a real array, got {type(depth).__name__}")
        return _core.depth_to_kinect_raw_scalar(float(depth))
    a = np.asarray(depth)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"depth: expected a real array of metres, got dtype {a.dtype}")
    shape = a.shape
    a32 = np.ascontiguousarray(a, dtype=np.float32)
    out = _core.depth_to_kinect_raw_image(a32.reshape(1, -1) if a32.ndim != 2 else a32)
    return out.reshape(shape)


def kinect_raw_to_disparity(raw: Any, z0: float = 1.0) -> Any:
    """Our disparity against a reference at z0 (pixels) of Kinect raw values: d = (raw(z0) - raw) / 8, raw(z0) =
    (1/z0 - C0) / C1, for the fit's geometry f b = -1 / (8 C1). raw counts 1/8 pixel."""
    _check_geometry(1.0, 1.0, z0)
    raw0 = (1.0 / z0 - KINECT_RAW_C0) / KINECT_RAW_C1
    d = (raw0 - np.asarray(raw, dtype=np.float64)) / 8.0
    return float(d) if d.ndim == 0 else d


def disparity_to_kinect_raw(d: Any, z0: float = 1.0) -> Any:
    """Inverse of :func:`kinect_raw_to_disparity` (unrounded raw = raw(z0) - 8 d)."""
    _check_geometry(1.0, 1.0, z0)
    raw0 = (1.0 / z0 - KINECT_RAW_C0) / KINECT_RAW_C1
    r = raw0 - 8.0 * np.asarray(d, dtype=np.float64)
    return float(r) if r.ndim == 0 else r
