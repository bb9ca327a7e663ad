"""Depth-camera calibration (Kinect v1, PrimeSense, Xtion): IR intrinsics, ``color_from_depth``, depth correction.

- :func:`ir_to_8bit`: the dim 16-bit IR frames of these sensors (GRAY16 holding a 10-bit range) stretched to 8 bits
  between two percentiles, so the chessboard detector sees the board's full contrast whatever hot pixels or the IR
  lamp's reflection do; :func:`calibrate_depth_camera` applies it to every IR image, so IR frames go in as they come
  (uint16, float32 or uint8); :func:`calibrate_ir` does the same for the IR camera alone. Cover the speckle
  projector (or light the board with an IR lamp) when taking them.
- :func:`calibrate_depth_camera`: each camera calibrated from all its views (:func:`stereorig.calibrate`), then the
  simultaneous IR + colour pairs jointly (:func:`stereorig.stereo_calibrate` with the IR camera as "left"), so
  ``color_from_depth`` is the rig's ``right_from_left``. The IR and colour images may differ in size.
- ``depth_offset`` (dx, dy) px: the depth image is the IR image shifted by it (what IR pixel (x, y) sees is at
  depth pixel (x + dx, y + dy)); about (-4.8, -3.9) for a Kinect v1 (Smisek et al. 2011), 0 for sensors that align
  them. :meth:`DepthCameraCalibration.depth_model` is the IR model with its principal point moved by the offset:
  unproject depth images with it.
- :func:`fit_depth_correction` / :func:`fit_depth_correction_from_planes`: ``z_true = a + b z + c z^2`` fitted by
  least squares (C++, Eigen) from views of a plane whose pose is known (the chessboard, posed by the IR
  calibration) against the depth measured on it; :func:`apply_depth_correction` applies it. The quadratic term
  (default) is there because the sensor measures disparity: an error in its f*b or reference distance is linear in
  1/Z, i.e. z_true = alpha z / (1 - beta z), whose curvature a line misses (Khoshelham & Oude Elberink 2012;
  Herrera et al. 2012). ``degree=1`` fits offset and scale only.
- :func:`save_depth_calibration` / :func:`load_depth_calibration`: a folder with ``ir.yaml`` and ``color.yaml``
  (ROS camera_info) and ``depth.yaml`` (``color_from_depth``, ``depth_offset``, the correction).

Depth images: uint16 millimetres (0 = no value) or float32 metres (NaN or 0 = no value); depth is the Z coordinate
in the IR (depth) camera frame.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._core import CameraModel, DepthCorrection, Rigid3
from stereorig.calibration import CameraCalibration, calibrate
from stereorig.files import PathLike, _path
from stereorig.stereo_calibration import StereoCalibration

FloatArray = npt.NDArray[np.float64]


def ir_to_8bit(ir: Any, low_percent: float = 0.5, high_percent: float = 99.5) -> npt.NDArray[np.uint8]:
    """A one-channel uint8 / uint16 / float32 IR image stretched to uint8: the ``low_percent`` and ``high_percent``
    percentiles of its values map to 0 and 255, values beyond them clip. Read in place (no copy when rows are
    contiguous), a new uint8 image out; the GIL is released."""
    out: npt.NDArray[np.uint8] = _core.ir_to_8bit(ir, low_percent, high_percent)
    return out


class DepthCorrectionFit:
    """Result of :func:`fit_depth_correction` / :func:`fit_depth_correction_from_planes`.

    ``correction`` (:class:`stereorig.DepthCorrection`, ``z_true = a + b z + c z^2`` in metres), ``degree``,
    ``samples`` (used) and ``rejected`` (outliers), ``rms_before`` / ``rms_after`` (m: the bias the samples show,
    and the fit's residual), ``z_range`` (measured depths the fit saw), ``std`` ({"a", "b", "c"}: one-sigma
    coefficient uncertainty), and per plane view: ``view_samples``, ``view_distance`` (median true Z, m),
    ``view_bias_before`` / ``view_bias_after`` (mean z_true - z, m), ``view_rms_after`` (m).
    """

    def __init__(self, raw: _core.DepthCorrectionFit) -> None:
        self._raw = raw
        self.correction: DepthCorrection = raw.correction
        self.degree: int = raw.degree
        self.samples: int = raw.samples
        self.rejected: int = raw.rejected
        self.rms_before: float = raw.rms_before
        self.rms_after: float = raw.rms_after
        self.z_range: Tuple[float, float] = (raw.z_min, raw.z_max)
        self.covariance: FloatArray = raw.covariance
        self.std: Dict[str, float] = {k: float(np.sqrt(max(self.covariance[i, i], 0.0))) for i, k in enumerate("abc")}
        self.view_samples = np.asarray(raw.view_samples, dtype=np.int64)
        self.view_distance = np.asarray(raw.view_distance)
        self.view_bias_before = np.asarray(raw.view_bias_before)
        self.view_bias_after = np.asarray(raw.view_bias_after)
        self.view_rms_after = np.asarray(raw.view_rms_after)

    def report(self) -> Dict[str, Any]:
        """JSON-ready summary (metres)."""
        c = self.correction
        return {
            "model": "z_true = a + b z + c z^2",
            "a": c.a,
            "b": c.b,
            "c": c.c,
            "degree": self.degree,
            "std": self.std,
            "samples": self.samples,
            "rejected": self.rejected,
            "rms_before_m": self.rms_before,
            "rms_after_m": self.rms_after,
            "z_range_m": list(self.z_range),
            "views": [
                {
                    "distance_m": float(d),
                    "samples": int(n),
                    "bias_before_m": float(b),
                    "bias_after_m": float(a),
                    "rms_after_m": float(r),
                }
                for d, n, b, a, r in zip(
                    self.view_distance,
                    self.view_samples,
                    self.view_bias_before,
                    self.view_bias_after,
                    self.view_rms_after,
                )
            ],
        }

    def __repr__(self) -> str:
        return (
            f"DepthCorrectionFit({self.correction!r}, samples={self.samples}, "
            f"rms {1000 * self.rms_before:.2f} -> {1000 * self.rms_after:.2f} mm)"
        )


def _degree(degree: Any) -> int:
    if not isinstance(degree, (int, np.integer)) or isinstance(degree, bool):
        raise TypeError(f"degree: expected 1 or 2, got {type(degree).__name__}")
    if degree not in (1, 2):
        raise ValueError(f"degree: expected 1 (offset and scale) or 2 (plus a quadratic term), got {degree}")
    return int(degree)


def fit_depth_correction(
    z_measured: Any, z_true: Any, degree: int = 2, *, reject_sigma: float = 3.0
) -> DepthCorrectionFit:
    """Least squares of ``z_true`` (m) against ``z_measured`` (m), same-length arrays: ``z_true = a + b z (+ c z^2)``.
    Samples beyond ``reject_sigma`` robust sigmas are dropped and the fit repeated (0: keep all). Copies the samples
    into C++; the GIL is released."""
    zm = np.asarray(z_measured, dtype=np.float64).ravel()
    zt = np.asarray(z_true, dtype=np.float64).ravel()
    return DepthCorrectionFit(_core.fit_depth_correction(zm, zt, _degree(degree), reject_sigma))


def board_region(board: Any, border: float = 0.0) -> Tuple[float, float, float, float]:
    """(x0, y0, x1, y1), board metres: the rectangle of the target's inner corners grown by ``border`` metres (the
    part of the board that surely is board; its printed margin may be narrower than it looks)."""
    from stereorig.targets import as_target

    t = as_target(board, "board")
    cols, rows = t.grid_size
    return (-border, -border, (cols - 1) * t.square + border, (rows - 1) * t.square + border)


def fit_depth_correction_from_planes(
    depth_images: Sequence[Any],
    ir_from_board: Sequence[Rigid3],
    ir_camera: CameraModel,
    board: Any = None,
    *,
    regions: Optional[Sequence[Tuple[float, float, float, float]]] = None,
    depth_offset: Tuple[float, float] = (0.0, 0.0),
    degree: int = 2,
    reject_sigma: float = 3.0,
) -> DepthCorrectionFit:
    """The depth correction from views of a plane: ``depth_images[i]`` (uint16 mm / float32 m, the IR camera's size)
    saw the board whose pose in the IR frame is ``ir_from_board[i]`` (e.g. :attr:`CameraCalibration.cam_from_board`).
    Every valid depth pixel whose ray meets the board inside its region (``regions[i]`` = (x0, y0, x1, y1) board
    metres, default :func:`board_region` of ``board``) gives a sample (measured Z, the plane's Z along that ray).
    The depth images are read in place; the GIL is released."""
    if not isinstance(ir_camera, CameraModel):
        raise TypeError(f"ir_camera: expected a stereorig.CameraModel, got {type(ir_camera).__name__}")
    if isinstance(depth_images, np.ndarray) or not isinstance(depth_images, (list, tuple)):
        raise TypeError(f"depth_images: expected a list of depth images, got {type(depth_images).__name__}")
    poses = list(ir_from_board)
    for i, p in enumerate(poses):
        if not isinstance(p, Rigid3):
            raise TypeError(f"ir_from_board[{i}]: expected a stereorig.Rigid3, got {type(p).__name__}")
    if regions is None:
        if board is None:
            raise ValueError("board: give the board (or regions) so the depth is compared on the board only")
        regions = [board_region(board)] * len(depth_images)
    return DepthCorrectionFit(
        _core.fit_depth_correction_from_planes(
            list(depth_images), poses, list(regions), ir_camera, depth_offset, _degree(degree), reject_sigma
        )
    )


def apply_depth_correction(depth: Any, correction: Any) -> npt.NDArray[Any]:
    """The corrected depth image, same dtype: uint16 mm (0 stays 0, rounded, clipped to 65535) or float32 m (NaN and
    0 become NaN). ``correction``: a :class:`stereorig.DepthCorrection`, a :class:`DepthCorrectionFit` or a
    :class:`DepthCameraCalibration`. Read in place, a new image out; the GIL is released."""
    if isinstance(correction, (DepthCorrectionFit, DepthCameraCalibration)):
        correction = correction.correction
    if not isinstance(correction, DepthCorrection):
        raise TypeError(f"correction: expected a stereorig.DepthCorrection, got {type(correction).__name__}")
    d = depth if isinstance(depth, np.ndarray) else np.asarray(depth)
    if d.dtype not in (np.uint16, np.float32):
        raise TypeError(f"depth: expected uint16 millimetres or float32 metres, got dtype {d.dtype}")
    if d.ndim != 2:
        raise ValueError(f"depth: expected an (H, W) depth image, got shape {d.shape}")
    out: npt.NDArray[Any] = _core.apply_depth_correction(d, correction)
    return out


class DepthCameraCalibration:
    """A depth camera's calibration: ``ir`` (the IR camera, whose frame is the depth frame), ``color``,
    ``color_from_depth`` (:class:`stereorig.Rigid3`), ``depth_offset`` (dx, dy) px, ``correction``
    (:class:`stereorig.DepthCorrection`, identity unless fitted).

    From :func:`calibrate_depth_camera` it also holds ``ir_calibration`` / ``color_calibration`` (the mono
    calibrations: ``per_view_rms`` ...), ``stereo`` (the joint step, :class:`stereorig.StereoCalibration`:
    ``per_pair_rms``, ``rotation_std`` ...), ``correction_fit`` (:class:`DepthCorrectionFit` or None) and
    ``dropped`` ((pair, reason)), ``pair_points`` ((object, IR, colour) corner lists of the pairs solved jointly);
    :func:`load_depth_calibration` gives the five calibration fields only.
    """

    def __init__(self, raw: Optional[_core.DepthCameraCalibration] = None) -> None:
        raw = raw if raw is not None else _core.DepthCameraCalibration()
        self.ir: CameraModel = raw.ir
        self.color: CameraModel = raw.color
        self.color_from_depth: Rigid3 = raw.color_from_depth
        self.depth_offset: Tuple[float, float] = (raw.depth_offset[0], raw.depth_offset[1])
        self.correction: DepthCorrection = raw.correction
        self.ir_calibration: Optional[CameraCalibration] = None
        self.color_calibration: Optional[CameraCalibration] = None
        self.stereo: Optional[StereoCalibration] = None
        self.correction_fit: Optional[DepthCorrectionFit] = None
        self.dropped: List[Tuple[str, str]] = []
        self.pair_points: Optional[Tuple[List[FloatArray], List[FloatArray], List[FloatArray]]] = None

    def raw(self) -> _core.DepthCameraCalibration:
        """The C++ value (what the files hold)."""
        r = _core.DepthCameraCalibration()
        r.ir, r.color, r.color_from_depth = self.ir, self.color, self.color_from_depth
        r.depth_offset = self.depth_offset
        r.correction = self.correction
        return r

    def depth_model(self) -> CameraModel:
        """The camera of the depth image: the IR model with (cx, cy) moved by ``depth_offset``."""
        model: CameraModel = self.raw().depth_model()
        return model

    def apply_correction(self, depth: Any) -> npt.NDArray[Any]:
        """:func:`apply_depth_correction` with this calibration's correction."""
        return apply_depth_correction(depth, self.correction)

    def save(self, folder: PathLike) -> None:
        """:func:`save_depth_calibration`."""
        save_depth_calibration(self, folder)

    def report(self) -> Dict[str, Any]:
        """JSON-ready summary: extrinsics (R, t m, |t|), offset, correction, and the per-view / per-pair errors."""
        out: Dict[str, Any] = {
            "color_from_depth": {
                "R": self.color_from_depth.R.tolist(),
                "t": self.color_from_depth.t.tolist(),
                "baseline_m": float(np.linalg.norm(self.color_from_depth.t)),
            },
            "depth_offset_px": list(self.depth_offset),
            "correction": {"a": self.correction.a, "b": self.correction.b, "c": self.correction.c},
            "ir": {"model": self.ir.model, "size": list(self.ir.size), "params": list(map(float, self.ir.params))},
            "color": {
                "model": self.color.model,
                "size": list(self.color.size),
                "params": list(map(float, self.color.params)),
            },
            "dropped": [{"pair": n, "reason": r} for n, r in self.dropped],
        }
        if self.ir_calibration is not None:
            out["ir_calibration"] = self.ir_calibration.report()
        if self.color_calibration is not None:
            out["color_calibration"] = self.color_calibration.report()
        if self.stereo is not None:
            out["stereo"] = self.stereo.report()
        if self.correction_fit is not None:
            out["correction_fit"] = self.correction_fit.report()
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DepthCameraCalibration):
            return NotImplemented
        return bool(self.raw() == other.raw())

    def __repr__(self) -> str:
        t = self.color_from_depth.t
        return (
            f"DepthCameraCalibration(ir={self.ir.size}, color={self.color.size}, "
            f"|color_from_depth.t|={1000 * float(np.linalg.norm(t)):.2f} mm, depth_offset={self.depth_offset}, "
            f"{self.correction!r})"
        )


def _load_ir(images: Sequence[Any], low: float, high: float) -> List[npt.NDArray[np.uint8]]:
    from stereorig.images import imread

    out = []
    for i, item in enumerate(images):
        if isinstance(item, (str, os.PathLike)):
            a = imread(item)  # as stored: 16-bit PNGs stay uint16
        elif isinstance(item, np.ndarray):
            a = item
        else:
            raise TypeError(f"ir_images[{i}]: expected a file path or a numpy image, got {type(item).__name__}")
        if a.ndim == 3 and a.shape[2] == 1:
            a = a[:, :, 0]
        if a.ndim != 2:
            raise ValueError(f"ir_images[{i}]: expected a one-channel IR image, got shape {a.shape}")
        if a.dtype not in (np.uint8, np.uint16, np.float32):
            raise TypeError(f"ir_images[{i}]: expected uint8, uint16 or float32, got dtype {a.dtype}")
        out.append(ir_to_8bit(a, low, high))
    return out


def calibrate_ir(
    ir_images: Sequence[Any],
    board: Any,
    model: str = "plumb_bob",
    *,
    low_percent: float = 0.5,
    high_percent: float = 99.5,
    threads: int = 0,
    **options: Any,
) -> CameraCalibration:
    """:func:`stereorig.calibrate` for IR frames as the sensor gives them: uint16 (GRAY16, e.g. a 10-bit range),
    float32 or uint8, paths (16-bit PNGs stay 16-bit) or arrays, each stretched by :func:`ir_to_8bit` before
    detection. ``options`` are those of :func:`stereorig.calibrate`."""
    if isinstance(ir_images, (str, os.PathLike, np.ndarray)) or not isinstance(ir_images, (list, tuple)):
        raise TypeError(f"ir_images: expected a list of file paths or numpy images, got {type(ir_images).__name__}")
    return calibrate(_load_ir(ir_images, low_percent, high_percent), board, model, threads=threads, **options)


def _ids_of(result: CameraCalibration, view: int, board: Any) -> List[int]:
    cols = board.grid_size[0]
    pts = result.object_points[view]
    return [int(round(y / board.square)) * cols + int(round(x / board.square)) for x, y, _ in pts]


def calibrate_depth_camera(
    ir_images: Sequence[Any],
    color_images: Sequence[Any],
    board: Any,
    *,
    ir_model: str = "plumb_bob",
    color_model: str = "plumb_bob",
    depth_images: Optional[Sequence[Any]] = None,
    depth_offset: Tuple[float, float] = (0.0, 0.0),
    correction_degree: int = 2,
    fix_intrinsics: bool = False,
    ir_low_percent: float = 0.5,
    ir_high_percent: float = 99.5,
    threads: int = 0,
    **options: Any,
) -> DepthCameraCalibration:
    """Calibrates a depth camera from chessboard views: ``ir_images[i]`` and ``color_images[i]`` taken at the same
    time (paths or arrays; a ``None`` colour entry marks an IR-only view). IR images may be uint16 (GRAY16), float32
    or uint8: each is stretched by :func:`ir_to_8bit` (``ir_low_percent``, ``ir_high_percent``) before detection.

    Each camera is calibrated from all its views (:func:`stereorig.calibrate`, ``options`` go to both), then the
    pairs with the board in both images jointly, the IR camera as the rig's left camera (``fix_intrinsics`` keeps
    the mono intrinsics): ``color_from_depth`` is its ``right_from_left``. ``depth_images`` (one per IR image, or
    ``None`` entries) add the depth correction, fitted on the board region of each view with the IR calibration's
    board poses (:func:`fit_depth_correction_from_planes`, ``correction_degree``); views at several distances over
    the working range are needed. ``depth_offset`` is stored and used for that fit. Raises
    :class:`stereorig.CalibrationError` when a camera or the pairs cannot be calibrated."""
    from stereorig.targets import as_target

    target = as_target(board, "board")
    for name, seq in (("ir_images", ir_images), ("color_images", color_images)):
        if isinstance(seq, (str, os.PathLike, np.ndarray)) or not isinstance(seq, (list, tuple)):
            raise TypeError(f"{name}: expected a list of file paths or numpy images, got {type(seq).__name__}")
    if len(color_images) != len(ir_images):
        raise ValueError(
            f"color_images: expected one per IR image ({len(ir_images)}, None for an IR-only view), "
            f"got {len(color_images)}"
        )
    if depth_images is not None and (
        not isinstance(depth_images, (list, tuple)) or len(depth_images) != len(ir_images)
    ):
        raise ValueError(
            f"depth_images: expected a list with one entry per IR image ({len(ir_images)}), None where "
            "there is no depth"
        )
    offset = tuple(float(v) for v in depth_offset)
    if len(offset) != 2 or not all(np.isfinite(offset)):
        raise ValueError(f"depth_offset: expected finite (dx, dy) pixels, got {depth_offset!r}")
    _degree(correction_degree)
    ir_cal = calibrate_ir(
        list(ir_images),
        target,
        ir_model,
        low_percent=ir_low_percent,
        high_percent=ir_high_percent,
        threads=threads,
        **options,
    )
    color_index = [i for i, c in enumerate(color_images) if c is not None]
    color_cal = calibrate([color_images[i] for i in color_index], target, color_model, threads=threads, **options)

    ir_view = {n: k for k, n in enumerate(ir_cal.view_names)}  # "image i" -> IR view
    color_view = {n: k for k, n in enumerate(color_cal.view_names)}
    color_names = [
        os.fspath(c) if isinstance(c, (str, os.PathLike)) else f"image {j}"
        for j, c in enumerate(color_images[i] for i in color_index)
    ]
    obj, irp, cp, used, dropped = [], [], [], [], []
    for j, i in enumerate(color_index):
        name = f"pair {i}"
        a, b = ir_view.get(f"image {i}"), color_view.get(color_names[j])
        if a is None or b is None:
            dropped.append((name, f"no board found in the {'IR' if a is None else 'colour'} image"))
            continue
        ids_a, ids_b = _ids_of(ir_cal, a, target), _ids_of(color_cal, b, target)
        common = sorted(set(ids_a) & set(ids_b))
        if len(common) < 4:
            dropped.append((name, f"only {len(common)} corners seen by both cameras"))
            continue
        ia = {c: n for n, c in enumerate(ids_a)}
        ib = {c: n for n, c in enumerate(ids_b)}
        obj.append(target.object_points_of(common))
        irp.append(ir_cal.image_points[a][[ia[c] for c in common]])
        cp.append(color_cal.image_points[b][[ib[c] for c in common]])
        used.append(name)
    if not used:
        raise _core.CalibrationError(
            "no pair has the board in both the IR and the colour image: the cameras must see the board at the same time"
        )
    raw = _core.stereo_calibrate_depth_color(
        obj, irp, cp, ir_cal.camera, color_cal.camera, fix_intrinsics=fix_intrinsics
    )
    stereo = StereoCalibration(raw, used)
    stereo.dropped = dropped + stereo.dropped
    stereo.left_calibration, stereo.right_calibration = ir_cal, color_cal

    result = DepthCameraCalibration()
    result.ir, result.color, result.color_from_depth = raw.left, raw.right, raw.right_from_left
    result.depth_offset = (offset[0], offset[1])
    result.ir_calibration, result.color_calibration, result.stereo = ir_cal, color_cal, stereo
    result.dropped = stereo.dropped
    result.pair_points = (obj, irp, cp)
    if depth_images is not None:
        depths, poses = [], []
        for i, d in enumerate(depth_images):
            k = ir_view.get(f"image {i}")
            if d is None or k is None:
                continue
            depths.append(d)
            poses.append(ir_cal.cam_from_board[k])
        if not depths:
            raise _core.CalibrationError(
                "depth_images: no depth image belongs to a view where the IR camera found the board"
            )
        # The poses and the camera of one solve (the mono IR calibration) describe the planes consistently.
        fit = fit_depth_correction_from_planes(
            depths, poses, ir_cal.camera, target, depth_offset=offset, degree=correction_degree
        )
        result.correction_fit = fit
        result.correction = fit.correction
    return result


def save_depth_calibration(calibration: Any, folder: PathLike) -> None:
    """Writes ``folder``/ir.yaml, color.yaml (ROS camera_info) and depth.yaml (``color_from_depth`` as a rotation
    and a translation in metres, ``depth_offset``, the correction's a, b, c); creates the folder. Exact round trip."""
    if isinstance(calibration, DepthCameraCalibration):
        calibration = calibration.raw()
    if not isinstance(calibration, _core.DepthCameraCalibration):
        raise TypeError(f"calibration: expected a stereorig.DepthCameraCalibration, got {type(calibration).__name__}")
    _core.save_depth_calibration(calibration, _path(folder, "folder"))


def load_depth_calibration(path: PathLike) -> DepthCameraCalibration:
    """Reads a folder written by :func:`save_depth_calibration` (or its depth.yaml). Errors are
    :class:`stereorig.FormatError` naming the file and key."""
    return DepthCameraCalibration(_core.load_depth_calibration(_path(path)))


__all__ = [
    "DepthCameraCalibration",
    "DepthCorrection",
    "DepthCorrectionFit",
    "apply_depth_correction",
    "board_region",
    "calibrate_depth_camera",
    "calibrate_ir",
    "fit_depth_correction",
    "fit_depth_correction_from_planes",
    "ir_to_8bit",
    "load_depth_calibration",
    "save_depth_calibration",
]
