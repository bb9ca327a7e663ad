"""Single-camera calibration from planar targets, with OpenCV's calling convention.

:func:`calibrate_camera` takes exactly what ``cv2.calibrateCamera`` takes (lists of ``(N, 3)`` board points and
``(N, 2)`` pixels, one pair per view, plus ``(width, height)``) and returns a :class:`CameraCalibration` with the
camera, RMS, per-view and per-corner errors, board poses, the parameter covariance and standard deviations,
rejected corners, and projection uncertainty anywhere in the image.
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._arguments import real
from stereorig._core import CameraModel, Rigid3

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

ROBUST_LOSSES = ("huber", "cauchy")


def _views(points: Any, k: int, argument: str) -> List[FloatArray]:
    """A list of (N, k) float64 arrays; OpenCV's (N, 1, k) float32 layout is accepted too (copied)."""
    if isinstance(points, np.ndarray) and points.ndim == 2:
        raise TypeError(f"{argument}: expected a list with one (N, {k}) array per view, got a single 2-D array")
    if not isinstance(points, (list, tuple)):
        raise TypeError(f"{argument}: expected a list with one (N, {k}) array per view, got {type(points).__name__}")
    out = []
    for v, p in enumerate(points):
        a = np.asarray(p)
        if not np.issubdtype(a.dtype, np.number) or a.dtype == np.bool_:
            raise TypeError(f"{argument}[{v}]: expected real numbers, got dtype {a.dtype}")
        if a.ndim == 3 and a.shape[1] == 1:
            a = a[:, 0, :]
        if a.ndim != 2 or a.shape[1] != k:
            raise ValueError(f"{argument}[{v}]: expected shape (N, {k}) (or (N, 1, {k})), got {a.shape}")
        out.append(np.ascontiguousarray(a, dtype=np.float64))
    return out


def _size(image_size: Any) -> Tuple[int, int]:
    try:
        w, h = image_size
    except (TypeError, ValueError):
        raise TypeError(f"image_size: expected (width, height), got {image_size!r}") from None
    if not all(isinstance(x, (int, np.integer)) and not isinstance(x, bool) for x in (w, h)):
        raise TypeError(f"image_size: expected two ints (width, height), got {image_size!r}")
    if w <= 0 or h <= 0:
        raise ValueError(f"image_size: expected a positive (width, height), got {image_size!r}")
    return int(w), int(h)


def parse_robust(spec: Optional[str]) -> Tuple[str, float]:
    """``"huber:1.0"`` -> ("huber", 1.0); ``"cauchy"`` -> ("cauchy", 1.0); None -> ("", 1.0)."""
    if spec is None or spec == "" or spec == "none":
        return "", 1.0
    if not isinstance(spec, str):
        raise TypeError(f"robust: expected 'huber[:scale]' or 'cauchy[:scale]', got {type(spec).__name__}")
    name, _, scale = spec.partition(":")
    if name not in ROBUST_LOSSES:
        raise ValueError(f"robust: expected 'huber[:scale]' or 'cauchy[:scale]' (scale in pixels), got {spec!r}")
    try:
        value = float(scale) if scale else 1.0
    except ValueError:
        raise ValueError(f"robust: the scale after ':' must be a number of pixels, got {spec!r}") from None
    if not value > 0:
        raise ValueError(f"robust: the scale must be positive pixels, got {spec!r}")
    return name, value


class CameraCalibration:
    """Result of :func:`calibrate_camera`.

    Attributes: ``camera`` (:class:`CameraModel`), ``rms`` (px, over kept corners), ``per_view_rms`` (V,),
    ``residuals`` (list of (N_i, 2): projected - observed, px), ``inliers`` (list of (N_i,) bool),
    ``rvecs``/``tvecs`` (V, 3: ``cam_from_board`` like OpenCV), ``cam_from_board`` (list of :class:`Rigid3`),
    ``param_names``, ``covariance`` (P, P), ``std`` (name -> standard deviation), ``pose_std`` (V, 6),
    ``rejected`` (list of (view, corner index, residual px)), ``image_size``, ``object_points``,
    ``image_points``, ``view_names``, ``sigma`` (residual standard deviation per coordinate).
    """

    def __init__(
        self,
        raw: _core.CameraCalibrationResult,
        object_points: List[FloatArray],
        image_points: List[FloatArray],
        image_size: Tuple[int, int],
        view_names: Optional[Sequence[str]] = None,
    ) -> None:
        self._raw = raw
        self.camera: CameraModel = raw.camera
        self.rms: float = raw.rms
        self.per_view_rms: FloatArray = raw.per_view_rms
        self.residuals: List[FloatArray] = list(raw.residuals)
        self.inliers: List[BoolArray] = list(raw.inliers)
        self.rvecs: FloatArray = raw.rvecs
        self.tvecs: FloatArray = raw.tvecs
        self.cam_from_board: List[Rigid3] = list(raw.cam_from_board)
        self.param_names: List[str] = list(raw.param_names)
        self.covariance: FloatArray = raw.covariance
        std = raw.std[:, 0]
        self.std: Dict[str, float] = {n: float(s) for n, s in zip(self.param_names, std)}
        self.free: Dict[str, bool] = dict(zip(self.param_names, raw.free))
        self.pose_std: FloatArray = raw.pose_std
        self.rejected: List[Tuple[int, int, float]] = [(int(v), int(i), float(r)) for v, i, r in raw.rejected]
        self.sigma: float = raw.sigma
        self.iterations: int = raw.iterations
        self.image_size = image_size
        self.object_points = object_points
        self.image_points = image_points
        names = list(view_names) if view_names is not None else [f"view {i}" for i in range(len(image_points))]
        if len(names) != len(image_points):
            raise ValueError(f"view_names: expected {len(image_points)} names, got {len(names)}")
        self.view_names: List[str] = names
        self.skipped: List[Tuple[str, str]] = []  # (image, reason) of images calibrate() could not use
        self.target: Optional[Any] = None

    def projection_uncertainty(self, pixels: Any) -> FloatArray:
        """One-sigma projection uncertainty in pixels (worst direction) of the rays through ``pixels`` ((N, 2) or
        (2,)), propagating the parameter covariance with each ray held fixed in the camera frame. NaN where a
        pixel cannot be unprojected."""
        out: FloatArray = _core.projection_uncertainty(self._raw, pixels)
        return out

    def worst_views(self, count: int = 3) -> List[Tuple[str, float]]:
        """The ``count`` views with the largest RMS, worst first."""
        order = np.argsort(-self.per_view_rms)[:count]
        return [(self.view_names[i], float(self.per_view_rms[i])) for i in order]

    def report(self) -> Dict[str, Any]:
        """A JSON-ready summary: rms, per_view_rms (view name -> px), rejected, std, camera parameters."""
        return {
            "model": self.camera.model,
            "image_size": list(self.image_size),
            "rms": self.rms,
            "per_view_rms": {n: float(r) for n, r in zip(self.view_names, self.per_view_rms)},
            "rejected": [{"view": self.view_names[v], "corner": i, "residual": r} for v, i, r in self.rejected],
            "std": self.std,
            "params": dict(zip(self.param_names, (float(p) for p in self.camera.params))),
            "sigma": self.sigma,
        }

    def __repr__(self) -> str:
        return (
            f"CameraCalibration(model={self.camera.model!r}, views={len(self.image_points)}, rms={self.rms:.4f} px, "
            f"fx={self.camera.params[0]:.3f}+-{self.std['fx']:.3f})"
        )


def calibrate_camera(
    object_points: Sequence[Any],
    image_points: Sequence[Any],
    image_size: Tuple[int, int],
    model: str = "plumb_bob",
    *,
    fix_principal_point: bool = False,
    fix_aspect_ratio: bool = False,
    zero_tangent_dist: bool = False,
    num_radial: Optional[int] = None,
    fixed: Sequence[str] = (),
    initial: Optional[CameraModel] = None,
    robust: Optional[str] = None,
    reject_outliers: Optional[float] = None,
    max_iterations: int = 200,
    view_names: Optional[Sequence[str]] = None,
) -> CameraCalibration:
    """Calibrates one camera from views of a planar target (z = 0), like ``cv2.calibrateCamera``.

    Zhang's closed-form start, then Levenberg-Marquardt (Ceres, Schur solver) on the reprojection error of every
    corner over intrinsics, distortion and board poses. ``model``: "plumb_bob" (OpenCV's default k1 k2 p1 p2 k3),
    "rational_polynomial", "equidistant" (fisheye) or "pinhole". ``num_radial`` (ROS's ``-k``) limits the radial
    terms; ``fixed`` holds named parameters ("fx", "k3", ...) at ``initial``'s (or the start's) value;
    ``robust`` = "huber:1.0" / "cauchy:0.5" (scale in px); ``reject_outliers`` = k drops corners beyond k sigma
    and re-solves until stable (each is reported in ``.rejected``). The point lists are copied into C++; the GIL
    is released while solving. Raises :class:`stereorig.CalibrationError` (a ValueError) when the views cannot
    determine the camera, saying what to change.
    """
    obj = _views(object_points, 3, "object_points")
    img = _views(image_points, 2, "image_points")
    size = _size(image_size)
    if not isinstance(model, str):
        raise TypeError(f"model: expected a model name, got {type(model).__name__}")
    if num_radial is not None and (not isinstance(num_radial, (int, np.integer)) or isinstance(num_radial, bool)):
        raise TypeError(f"num_radial: expected an int, got {type(num_radial).__name__}")
    if isinstance(fixed, str):
        fixed = [fixed]
    loss, scale = parse_robust(robust)
    k = 0.0 if reject_outliers is None else real(reject_outliers, "reject_outliers")
    if reject_outliers is not None and not k > 0:
        raise ValueError(f"reject_outliers: expected a positive number of sigmas, got {reject_outliers!r}")
    obj, img, view_names, duplicates = _without_duplicates(obj, img, view_names)
    raw = _core.calibrate_camera(
        obj,
        img,
        size,
        model,
        fix_principal_point=fix_principal_point,
        fix_aspect_ratio=fix_aspect_ratio,
        zero_tangent_dist=zero_tangent_dist,
        num_radial=-1 if num_radial is None else int(num_radial),
        fixed=list(fixed),
        initial=initial,
        loss=loss,
        loss_scale=scale,
        reject_outliers=k,
        max_iterations=max_iterations,
    )
    result = CameraCalibration(raw, obj, img, size, view_names)
    result.skipped = duplicates
    return result


def _without_duplicates(
    obj: List[Any], img: List[Any], names: Optional[Sequence[str]]
) -> Tuple[List[Any], List[Any], Optional[List[str]], List[Tuple[str, str]]]:
    """The views less those that repeat an earlier one (the same board points, every corner within
    DUPLICATE_PX): a copy adds no information, but would shrink the standard deviations as if it did."""

    def name(k: int) -> str:
        return names[k] if names is not None and k < len(names) else f"view {k}"

    keep: List[int] = []
    skipped: List[Tuple[str, str]] = []
    for i in range(len(img)):
        for j in keep:
            same = obj[j].shape == obj[i].shape and np.array_equal(obj[j], obj[i])
            if same and np.abs(img[j] - img[i]).max() < DUPLICATE_PX:
                reason = f"a duplicate of {name(j)} (every corner within {DUPLICATE_PX} px)"
                warnings.warn(f"{name(i)}: skipped: {reason}", RuntimeWarning, stacklevel=3)
                skipped.append((name(i), reason))
                break
        else:
            keep.append(i)
    if not skipped:
        return obj, img, None if names is None else list(names), skipped
    kept_names = None if names is None else [names[i] for i in keep if i < len(names)]
    return [obj[i] for i in keep], [img[i] for i in keep], kept_names, skipped


def _check_options(model: Any, options: Dict[str, Any]) -> None:
    """What calibrate_camera would refuse in ``options``, raised before any image is read."""
    if not isinstance(model, str):
        raise TypeError(f"model: expected a model name, got {type(model).__name__}")
    fixed = options.get("fixed", ())
    num_radial = options.get("num_radial")
    _core.check_calibrate_options(
        model,
        fix_principal_point=bool(options.get("fix_principal_point", False)),
        fix_aspect_ratio=bool(options.get("fix_aspect_ratio", False)),
        zero_tangent_dist=bool(options.get("zero_tangent_dist", False)),
        num_radial=-1 if num_radial is None else num_radial,
        fixed=[fixed] if isinstance(fixed, str) else list(fixed),
    )
    parse_robust(options.get("robust"))


ProgressCallback = Callable[[int, int, str], None]


def _load_images(images: Sequence[Any]) -> Tuple[List[Any], List[str], List[Tuple[str, str]]]:
    """The images as arrays with their names, and the files that could not be decoded (name, reason)."""
    from stereorig.images import imread

    arrays, names, unreadable = [], [], []
    for i, item in enumerate(images):
        if isinstance(item, (str, os.PathLike)):
            try:
                arrays.append(imread(item, "gray"))
            except _core.FormatError as e:  # truncated or corrupt: skipped like a view without a board
                warnings.warn(f"{os.fspath(item)}: skipped: {e}", RuntimeWarning, stacklevel=3)
                unreadable.append((os.fspath(item), str(e)))
                continue
            names.append(os.fspath(item))
        elif isinstance(item, np.ndarray):
            arrays.append(item)
            names.append(f"image {i}")
        else:
            raise TypeError(f"images[{i}]: expected a file path or a numpy image, got {type(item).__name__}")
    return arrays, names, unreadable


DUPLICATE_PX = 0.5  # views whose corners all lie this close to an earlier view's are one view


def _duplicate_of(d: Any, ids: List[List[int]], points: List[Any], names: List[str]) -> Optional[str]:
    """The name of an earlier kept view showing the same corners within DUPLICATE_PX, else None."""
    mine = np.asarray(d.points)
    for other_ids, other, name in zip(ids, points, names):
        if list(d.ids) == other_ids and np.abs(np.asarray(other) - mine).max() < DUPLICATE_PX:
            return name
    return None


def calibrate(
    images: Sequence[Any],
    target: Any,
    model: str = "plumb_bob",
    *,
    threads: int = 0,
    progress: Optional[ProgressCallback] = None,
    board_plane_passes: int = 1,
    **options: Any,
) -> CameraCalibration:
    """Detects ``target`` in every image (file paths or numpy arrays, in parallel) and calibrates.

    Images without a (usable) board are skipped and listed in ``.skipped`` as (name, reason); all images must
    have one size. ``options`` are those of :func:`calibrate_camera`. ``progress(done, total, name)`` is called
    as detection advances. ``board_plane_passes`` times, the corners are then re-localized in a fronto-parallel,
    undistorted resampling of each view made with the current calibration (Datta et al. 2009: lens curvature and
    perspective no longer bias the refiner) and the camera is calibrated again; 0 keeps the image-space corners. Raises
    :class:`stereorig.CalibrationError` when fewer than 3 images show the board.
    """
    from stereorig.targets import as_target, detect_many

    board = as_target(target)
    _check_options(model, options)
    if isinstance(images, (str, os.PathLike)) or not isinstance(images, (list, tuple)):
        raise TypeError(f"images: expected a list of file paths or numpy images, got {type(images).__name__}")
    if not images:
        raise _core.CalibrationError("images: no images given")
    arrays, names, unreadable = _load_images(images)
    if not arrays:
        raise _core.CalibrationError(f"images: none of the {len(images)} images could be read ({unreadable[0][1]})")
    shapes = [(a.shape[1], a.shape[0]) for a in arrays]
    width, height = max(set(shapes), key=shapes.count)
    odd = [f"{n} is {w}x{h}" for n, (w, h) in zip(names, shapes) if (w, h) != (width, height)]
    if odd:
        shown = ", ".join(odd[:5]) + (f" and {len(odd) - 5} more" if len(odd) > 5 else "")
        raise _core.CalibrationError(
            f"images: all images must have one size; {shapes.count((width, height))} are {width}x{height} but {shown}"
        )
    detections = []
    chunk = max(2, 2 * (threads or os.cpu_count() or 1))
    for start in range(0, len(arrays), chunk):
        detections += detect_many(arrays[start : start + chunk], board, threads=threads)
        if progress is not None:
            done = min(start + chunk, len(arrays))
            progress(done, len(arrays), names[done - 1])
    obj: List[Any] = []
    img: List[Any] = []
    used: List[str] = []
    ids: List[List[int]] = []
    pictures: List[Any] = []
    skipped = list(unreadable)
    for name, picture, d in zip(names, arrays, detections):
        if not d.found or len(d.ids) < 4:
            skipped.append((name, d.message or "no board found"))
            continue
        twin = _duplicate_of(d, ids, img, used)
        if twin is not None:
            # The same picture twice adds no information but would shrink every standard deviation.
            reason = f"a duplicate of {twin} (every corner within {DUPLICATE_PX} px)"
            warnings.warn(f"{name}: skipped: {reason}", RuntimeWarning, stacklevel=2)
            skipped.append((name, reason))
            continue
        obj.append(board.object_points_of(list(d.ids)))
        img.append(d.points)
        used.append(name)
        ids.append(list(d.ids))
        pictures.append(picture)
    if len(used) < 3:
        cols, rows = board.grid_size
        raise _core.CalibrationError(
            f"the target ({cols}x{rows} inner corners) was found in {len(used)} of {len(names)} images; at least 3 "
            "are needed: check the board size (inner corners, e.g. --size 9x6) and the pictures"
        )
    result = calibrate_camera(obj, img, (width, height), model, view_names=used, **options)
    if not isinstance(board_plane_passes, int) or board_plane_passes < 0:
        raise ValueError(f"board_plane_passes: expected a count >= 0, got {board_plane_passes!r}")
    for _ in range(board_plane_passes):
        img = [
            _core.refine_in_board_plane(picture, result.camera, pose, board, view_ids, points)
            for picture, pose, view_ids, points in zip(pictures, result.cam_from_board, ids, img)
        ]
        result = calibrate_camera(obj, img, (width, height), model, view_names=used, **options)
    result.skipped = skipped
    result.target = board
    return result


__all__ = ["CameraCalibration", "calibrate_camera", "calibrate", "parse_robust"]
