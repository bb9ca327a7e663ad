"""Joint stereo calibration with OpenCV's calling convention (``cv2.stereoCalibrate``'s inputs).

:func:`stereo_calibrate` refines both cameras (or, with ``fix_intrinsics``, only the rig) and the rig pose
``right_from_left`` (OpenCV's R, T) on the reprojection error in both images; :func:`calibrate_stereo` detects,
calibrates each camera, pairs the views and calls it.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from stereorig import _core
from stereorig._core import CameraModel, Rigid3
from stereorig.calibration import CameraCalibration, _views, calibrate

FloatArray = npt.NDArray[np.float64]


class StereoCalibration:
    """Result of :func:`stereo_calibrate`.

    ``left``/``right`` (:class:`CameraModel`), ``R`` (3, 3), ``T`` (3,) (right_from_left, metres when the board
    is), ``E``, ``F``, ``rms`` (both images), ``rms_left``, ``rms_right``, ``per_pair_rms``,
    ``per_pair_epipolar_rms`` (px: right ideal points to their epipolar lines), ``pair_names`` (used pairs),
    ``dropped`` ((pair name, reason)), ``baseline`` and ``baseline_std`` (|T|), ``rotation_std`` (rad, angle-axis),
    ``translation_std``, ``param_names``, ``covariance``, ``std`` (name -> value), ``left_from_board``.
    """

    def __init__(self, raw: _core.StereoCalibrationResult, pair_names: Sequence[str]) -> None:
        self._raw = raw
        self.left: CameraModel = raw.left
        self.right: CameraModel = raw.right
        self.right_from_left: Rigid3 = raw.right_from_left
        self.R: FloatArray = raw.R
        self.T: FloatArray = raw.T
        self.E: FloatArray = raw.E
        self.F: FloatArray = raw.F
        self.rms: float = raw.rms
        self.rms_left: float = raw.rms_left
        self.rms_right: float = raw.rms_right
        self.per_pair_rms: FloatArray = np.asarray(raw.per_pair_rms)
        self.per_pair_epipolar_rms: FloatArray = np.asarray(raw.per_pair_epipolar_rms)
        self.pair_names: List[str] = [pair_names[i] for i in raw.pairs]
        self.dropped: List[Tuple[str, str]] = [(pair_names[i], reason) for i, reason in raw.dropped]
        self.baseline: float = float(np.linalg.norm(self.T))
        self.baseline_std: float = raw.baseline_std
        self.rotation_std: FloatArray = raw.rotation_std
        self.translation_std: FloatArray = raw.translation_std
        self.param_names: List[str] = list(raw.param_names)
        self.covariance: FloatArray = raw.covariance
        self.std: Dict[str, float] = {n: float(s) for n, s in zip(self.param_names, raw.std)}
        self.left_from_board: List[Rigid3] = list(raw.left_from_board)
        self.sigma: float = raw.sigma
        self.left_calibration: Optional[CameraCalibration] = None
        self.right_calibration: Optional[CameraCalibration] = None

    def report(self) -> Dict[str, Any]:
        """JSON-ready summary: rms, per_pair_rms (pair -> px), baseline_m, baseline_std_m, dropped, std."""
        return {
            "rms": self.rms,
            "rms_left": self.rms_left,
            "rms_right": self.rms_right,
            "per_pair_rms": {n: float(r) for n, r in zip(self.pair_names, self.per_pair_rms)},
            "per_pair_epipolar_rms": {n: float(r) for n, r in zip(self.pair_names, self.per_pair_epipolar_rms)},
            "baseline_m": self.baseline,
            "baseline_std_m": self.baseline_std,
            "R": self.R.tolist(),
            "T": self.T.tolist(),
            "dropped": [{"pair": n, "reason": r} for n, r in self.dropped],
            "std": self.std,
        }

    def __repr__(self) -> str:
        return (
            f"StereoCalibration(pairs={len(self.pair_names)}, rms={self.rms:.4f} px, "
            f"baseline={self.baseline:.5f}+-{self.baseline_std:.5f})"
        )


def stereo_calibrate(
    object_points: Sequence[Any],
    left_points: Sequence[Any],
    right_points: Sequence[Any],
    left_camera: CameraModel,
    right_camera: CameraModel,
    image_size: Optional[Tuple[int, int]] = None,
    *,
    fix_intrinsics: bool = False,
    fix_principal_point: bool = False,
    fix_aspect_ratio: bool = False,
    zero_tangent_dist: bool = False,
    num_radial: Optional[int] = None,
    max_pair_rotation_deg: float = 5.0,
    pair_names: Optional[Sequence[str]] = None,
) -> StereoCalibration:
    """Joint stereo calibration, like ``cv2.stereoCalibrate`` (which defaults to fixed intrinsics; here the
    cameras are refined unless ``fix_intrinsics``). ``left_camera``/``right_camera`` are the start (e.g. mono
    calibrations). Pairs whose own rotation disagrees with the others by more than ``max_pair_rotation_deg``
    (a board numbered from opposite ends in the two images) are dropped and listed in ``.dropped``. Points are
    copied into C++; the GIL is released while solving."""
    for name, cam in (("left_camera", left_camera), ("right_camera", right_camera)):
        if not isinstance(cam, CameraModel):
            raise TypeError(f"{name}: expected a stereorig.CameraModel, got {type(cam).__name__}")
    if image_size is not None and tuple(image_size) != tuple(left_camera.size):
        raise ValueError(f"image_size: {tuple(image_size)} differs from left_camera's size {tuple(left_camera.size)}")
    obj = _views(object_points, 3, "object_points")
    left = _views(left_points, 2, "left_points")
    right = _views(right_points, 2, "right_points")
    names = list(pair_names) if pair_names is not None else [f"pair {i}" for i in range(len(obj))]
    raw = _core.stereo_calibrate(
        obj,
        left,
        right,
        left_camera,
        right_camera,
        fix_intrinsics=fix_intrinsics,
        fix_principal_point=fix_principal_point,
        fix_aspect_ratio=fix_aspect_ratio,
        zero_tangent_dist=zero_tangent_dist,
        num_radial=-1 if num_radial is None else int(num_radial),
        max_pair_rotation_deg=max_pair_rotation_deg,
    )
    return StereoCalibration(raw, names)


def calibrate_stereo(
    left_images: Sequence[Any],
    right_images: Sequence[Any],
    target: Any,
    model: str = "plumb_bob",
    *,
    threads: int = 0,
    fix_intrinsics: bool = False,
    **options: Any,
) -> StereoCalibration:
    """Calibrates a stereo rig from image pairs (paths or arrays; ``left_images[i]`` and ``right_images[i]`` taken
    together). Each camera is calibrated from all its views (as :func:`stereorig.calibrate`, corners re-localized
    in the board plane), then the pairs where both cameras saw the board are solved jointly. Pairs with a board in
    one image only are dropped with a message (``.dropped``). ``options`` go to both mono calibrations."""
    if len(left_images) != len(right_images):
        raise _core.CalibrationError(
            f"right_images: expected one per left image ({len(left_images)}), got {len(right_images)}"
        )
    names = [_pair_name(a, b, i) for i, (a, b) in enumerate(zip(left_images, right_images))]
    mono = {}
    for side, images in (("left", left_images), ("right", right_images)):
        labelled = list(images)
        mono[side] = calibrate(labelled, target, model, threads=threads, **options)
    lc, rc = mono["left"], mono["right"]
    if tuple(lc.image_size) != tuple(rc.image_size):
        raise _core.CalibrationError(
            f"the left images are {lc.image_size[0]}x{lc.image_size[1]} but the right ones "
            f"{rc.image_size[0]}x{rc.image_size[1]}: a rig needs one image size"
        )
    left_index = {n: i for i, n in enumerate(lc.view_names)}
    right_index = {n: i for i, n in enumerate(rc.view_names)}
    obj, lp, rp, used, dropped = [], [], [], [], []
    board = lc.target
    assert board is not None  # calibrate() records the target it detected
    for k, (a, b) in enumerate(zip(_labels(left_images), _labels(right_images))):
        if a not in left_index or b not in right_index:
            side = "left" if a not in left_index else "right"
            dropped.append((names[k], f"no board found in the {side} image"))
            continue
        i, j = left_index[a], right_index[b]
        # Corners seen in both images (all of a chessboard; the common ids of partial ChArUco views).
        ids_l = _ids_of(lc, i, board)
        ids_r = _ids_of(rc, j, board)
        common = sorted(set(ids_l) & set(ids_r))
        if len(common) < 4:
            dropped.append((names[k], f"only {len(common)} corners seen by both cameras"))
            continue
        li = {c: n for n, c in enumerate(ids_l)}
        ri = {c: n for n, c in enumerate(ids_r)}
        obj.append(board.object_points_of(common))
        lp.append(lc.image_points[i][[li[c] for c in common]])
        rp.append(rc.image_points[j][[ri[c] for c in common]])
        used.append(names[k])
    if not used:
        raise _core.CalibrationError(
            "no pair has the board in both images: the cameras must see the board at the same time"
        )
    result = stereo_calibrate(obj, lp, rp, lc.camera, rc.camera, fix_intrinsics=fix_intrinsics, pair_names=used)
    result.dropped = dropped + result.dropped
    result.left_calibration, result.right_calibration = lc, rc
    return result


def _labels(images: Sequence[Any]) -> List[str]:
    return [os.fspath(x) if isinstance(x, (str, os.PathLike)) else f"image {i}" for i, x in enumerate(images)]


def _pair_name(a: Any, b: Any, i: int) -> str:
    if isinstance(a, (str, os.PathLike)) and isinstance(b, (str, os.PathLike)):
        return f"{os.path.basename(os.fspath(a))}|{os.path.basename(os.fspath(b))}"
    return f"pair {i}"


def _ids_of(result: CameraCalibration, view: int, board: Any) -> List[int]:
    """Corner ids of one view, recovered from its object points (id = r * cols + c)."""
    cols = board.grid_size[0]
    pts = result.object_points[view]
    return [int(round(y / board.square)) * cols + int(round(x / board.square)) for x, y, _ in pts]


__all__ = ["StereoCalibration", "stereo_calibrate", "calibrate_stereo"]
