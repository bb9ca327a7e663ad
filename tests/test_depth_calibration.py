"""stereorig.depth_calibration: IR stretch, color_from_depth from rendered IR + colour views, the depth correction from
plane views, the calibration folder, bad input.

Ground truth: the cameras, poses and depth bias the views are rendered / simulated with (tests/render_board.py).
Parity of the extrinsics with cv::stereoCalibrate and of the fit with OpenCV's least squares is tested in C++
(cpp/tests/depth/test_depth_calibration.cpp).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from render_board import random_views, render_board, true_corners

import stereorig

IR = stereorig.CameraModel(
    np.array([[580.0, 0, 319.3], [0, 581.0, 242.6], [0, 0, 1]]), [-0.12, 0.2, 0.0008, -0.0005, -0.08], size=(640, 480)
)
COLOR = stereorig.CameraModel(
    np.array([[650.0, 0, 401.2], [0, 649.0, 298.7], [0, 0, 1]]), [0.07, -0.12, -0.0004, 0.0006, 0.0], size=(800, 600)
)
COLOR_FROM_DEPTH = stereorig.Rigid3(stereorig.rodrigues_to_matrix([0.004, -0.011, 0.003]), [-0.0252, 0.0009, 0.0014])
KINECT_OFFSET = (-4.8, -3.9)
COLS, ROWS, SQUARE = 7, 5, 0.06
BOARD = stereorig.Chessboard(COLS, ROWS, SQUARE)


def bias(z: np.ndarray) -> np.ndarray:
    return 1.02 * z + 0.01


def plane_depth(R: np.ndarray, t: np.ndarray, rng: np.random.Generator, *, float_metres: bool = False) -> np.ndarray:
    """The depth image of the board's plane (its paper only) seen through the depth camera (IR shifted by the Kinect
    offset), measured with bias() plus noise growing as Z^2."""
    cal = stereorig.DepthCameraCalibration()
    cal.ir, cal.depth_offset = IR, KINECT_OFFSET
    cam = cal.depth_model()
    gx, gy = np.meshgrid(np.arange(640.0), np.arange(480.0))
    rays = cam.unproject(np.stack([gx.ravel(), gy.ravel()], 1))
    n = R[:, 2]
    z = (n @ t) / (rays @ n)
    q = (rays * z[:, None] - t) @ R  # board coordinates
    on = (
        (z > 0)
        & (q[:, 0] > -2 * SQUARE)
        & (q[:, 0] < COLS * SQUARE)
        & (q[:, 1] > -2 * SQUARE)
        & (q[:, 1] < ROWS * SQUARE)
    )
    zm = bias(z) + 0.0015 * z * z * rng.normal(size=z.shape)
    if float_metres:
        return np.where(on, zm, np.nan).astype(np.float32).reshape(480, 640)
    return np.where(on, np.rint(zm * 1000), 0).astype(np.uint16).reshape(480, 640)


def fits(camera: stereorig.CameraModel, R: np.ndarray, t: np.ndarray, margin: float = 12.0) -> bool:
    px = true_corners(camera, R, t, COLS, ROWS, SQUARE)
    w, h = camera.size
    return bool(
        np.all(np.isfinite(px))
        and np.all(px >= margin)
        and np.all(px[:, 0] <= w - 1 - margin)
        and np.all(px[:, 1] <= h - 1 - margin)
    )


def as_ir16(image: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A dim GRAY16 IR frame of a 10-bit sensor: the board between about 15 and 140 of 1023, hot pixels at 1023."""
    ir = np.rint(image.astype(np.float64) * 0.6).astype(np.uint16)
    hot = rng.integers(0, ir.size, 40)
    ir.reshape(-1)[hot] = 1023
    return ir


@pytest.fixture(scope="module")
def views() -> dict:
    rng = np.random.default_rng(7)
    poses = []
    for R, t in random_views(IR, 30, 3, cols=COLS, rows=ROWS, square=SQUARE, coverage=(0.15, 0.45)):
        if fits(COLOR, COLOR_FROM_DEPTH.R @ R, COLOR_FROM_DEPTH.R @ t + COLOR_FROM_DEPTH.t) and len(poses) < 14:
            poses.append((R, t))
    # Far views for the depth correction: the board nearly frontal at 1.5-3.5 m.
    centre = np.array([(COLS - 1) * SQUARE / 2, (ROWS - 1) * SQUARE / 2, 0.0])
    for k, z in enumerate((1.5, 2.0, 2.5, 3.0, 3.5)):
        R = stereorig.rodrigues_to_matrix([0.25 * math.cos(k), 0.25 * math.sin(k), 0.05])
        poses.append((R, np.array([0.05 * math.sin(3 * k), 0.04 * math.cos(2 * k), z]) - R @ centre))
    ir, color, depth = [], [], []
    for R, t in poses:
        ir.append(as_ir16(render_board(IR, R, t, COLS, ROWS, SQUARE, blur_sigma=0.6, noise_sigma=1.0, seed=rng), rng))
        Rc, tc = COLOR_FROM_DEPTH.R @ R, COLOR_FROM_DEPTH.R @ t + COLOR_FROM_DEPTH.t
        color.append(render_board(COLOR, Rc, tc, COLS, ROWS, SQUARE, blur_sigma=0.6, noise_sigma=1.0, seed=rng))
        depth.append(plane_depth(R, t, rng))
    return {"ir": ir, "color": color, "depth": depth, "poses": poses}


def bias_rms(correction: stereorig.DepthCorrection) -> tuple[float, float]:
    """RMS over 0.5-4 m of the simulated bias (measured - true) before and after the correction."""
    z = np.linspace(0.5, 4.0, 351)
    zm = bias(z)
    after = np.array([correction(v) for v in zm]) - z
    return float(np.sqrt(np.mean((zm - z) ** 2))), float(np.sqrt(np.mean(after**2)))


def rotation_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(stereorig.matrix_to_rodrigues(a @ b.T))))


def test_ir_to_8bit_stretches_between_percentiles() -> None:
    rng = np.random.default_rng(0)
    ir = rng.integers(40, 160, (120, 160)).astype(np.uint16)
    ir[5, ::7] = 1023  # hot pixels
    out = stereorig.ir_to_8bit(ir, 1.0, 99.0)
    assert out.dtype == np.uint8 and out.shape == ir.shape
    s = np.sort(ir.ravel())
    lo, hi = s[math.ceil(0.01 * s.size) - 1], s[math.ceil(0.99 * s.size) - 1]  # the same percentile definition
    expect = np.clip((ir.astype(np.float64) - lo) * 255.0 / (hi - lo), 0, 255)
    assert np.max(np.abs(out - expect)) <= 0.51
    assert out.max() == 255 and out.min() == 0
    assert np.array_equal(stereorig.ir_to_8bit(ir.astype(np.float32), 1.0, 99.0), out)
    # A strided view is read in place and gives the same result as its copy.
    assert np.array_equal(stereorig.ir_to_8bit(ir[:, ::2]), stereorig.ir_to_8bit(ir[:, ::2].copy()))


def test_calibrate_depth_camera_on_rendered_ir_and_colour(views: dict) -> None:
    # The farthest view is IR-only (no colour image): it still serves the IR calibration and the depth correction.
    color = views["color"][:-1] + [None]
    cal = stereorig.calibrate_depth_camera(
        views["ir"], color, BOARD, depth_images=views["depth"], depth_offset=KINECT_OFFSET
    )
    assert len(cal.stereo.pair_names) == len(views["ir"]) - 1 and not cal.dropped
    assert len(cal.color_calibration.view_names) == len(views["ir"]) - 1
    t_err = np.linalg.norm(cal.color_from_depth.t - COLOR_FROM_DEPTH.t)
    r_err = rotation_deg(cal.color_from_depth.R, COLOR_FROM_DEPTH.R)
    assert t_err < 1e-3, t_err  # the criterion: 1 mm
    assert r_err < 0.1, r_err  # and 0.1 degree
    assert cal.ir.size == (640, 480) and cal.color.size == (800, 600)
    assert abs(cal.ir.K[0, 0] - 580.0) < 2.0 and abs(cal.color.K[0, 2] - 401.2) < 2.0
    # The uint16 IR frames went in directly; the corners were found in all of them.
    assert len(cal.ir_calibration.view_names) == len(views["ir"]) and cal.ir_calibration.rms < 0.2
    # The depth correction from the board planes (0.5-3.5 m) removes at least 90 % of the bias over 0.5-4 m.
    before, after = bias_rms(cal.correction)
    assert after < 0.1 * before, (before, after)
    fit = cal.correction_fit
    assert fit is not None and fit.samples > 50000 and fit.rms_after < fit.rms_before
    assert len(fit.view_samples) == len(views["depth"])
    assert cal.depth_offset == KINECT_OFFSET
    report = cal.report()
    assert {"color_from_depth", "depth_offset_px", "correction", "stereo", "correction_fit", "ir_calibration"} <= set(
        report
    )
    assert len(report["stereo"]["per_pair_rms"]) == len(views["ir"]) - 1
    # Applying it: the far view's board depth comes back to the truth.
    corrected = cal.apply_correction(views["depth"][-1])
    assert corrected.dtype == np.uint16
    raw = views["depth"][-1]
    # The board's centre is 3.5 m away (its median depth within a few mm of that); the bias there is 8 cm.
    assert abs(np.median(raw[raw > 0]) - 3500.0) > 60
    assert abs(np.median(corrected[corrected > 0]) - 3500.0) < 15


def test_calibrate_ir_takes_uint16_frames(views: dict) -> None:
    result = stereorig.calibrate_ir(views["ir"][:8], BOARD)
    assert len(result.view_names) == 8 and not result.skipped
    assert abs(result.camera.K[0, 0] - 580.0) < 3.0 and result.rms < 0.2


def test_fit_from_known_planes_and_apply_float_depth() -> None:
    rng = np.random.default_rng(1)
    depths, poses = [], []
    for k, z in enumerate(np.arange(0.5, 4.01, 0.5)):
        R = stereorig.rodrigues_to_matrix([0.2 * math.cos(2 * k), 0.2 * math.sin(2 * k), 0.0])
        t = np.array([0.0, 0.0, z]) - R @ np.array([0.18, 0.12, 0.0])
        depths.append(plane_depth(R, t, rng, float_metres=True))
        poses.append(stereorig.Rigid3(R, t))
    for degree in (1, 2):
        fit = stereorig.fit_depth_correction_from_planes(
            depths, poses, IR, BOARD, depth_offset=KINECT_OFFSET, degree=degree
        )
        before, after = bias_rms(fit.correction)
        assert after < 0.1 * before and after < 0.01 * before, (degree, before, after)
        assert abs(fit.correction.b - 1 / 1.02) < 3e-3
        assert fit.view_distance[0] == pytest.approx(0.5, abs=0.05)
        assert fit.z_range[0] < 0.6 and fit.z_range[1] > 3.9
    out = stereorig.apply_depth_correction(depths[0], fit)
    assert out.dtype == np.float32 and np.array_equal(np.isnan(out), np.isnan(depths[0]))
    valid = ~np.isnan(depths[0])
    c = fit.correction
    z = depths[0][valid].astype(np.float64)
    np.testing.assert_allclose(out[valid], c.a + c.b * z + c.c * z * z, rtol=1e-6)
    # Samples directly: an independent least squares agrees (numpy's lstsq).
    zt = rng.uniform(0.5, 4, 500)
    zm = bias(zt) + rng.normal(0, 0.002, 500)
    f = stereorig.fit_depth_correction(zm, zt, degree=2, reject_sigma=0)
    coef = np.linalg.lstsq(np.stack([np.ones_like(zm), zm, zm * zm], 1), zt, rcond=None)[0]
    np.testing.assert_allclose([f.correction.a, f.correction.b, f.correction.c], coef, rtol=1e-8, atol=1e-10)
    assert f.std["a"] > 0 and f.report()["samples"] == 500


def test_save_load_round_trip(tmp_path) -> None:
    cal = stereorig.DepthCameraCalibration()
    cal.ir, cal.color, cal.color_from_depth = IR, COLOR, COLOR_FROM_DEPTH
    cal.depth_offset = KINECT_OFFSET
    cal.correction = stereorig.DepthCorrection(-0.0098039215686274508, 0.98039215686274506, 1.5e-4)
    folder = tmp_path / "kinect"
    stereorig.save_depth_calibration(cal, folder)
    assert sorted(p.name for p in folder.iterdir()) == ["color.yaml", "depth.yaml", "ir.yaml"]
    back = stereorig.load_depth_calibration(folder)
    assert back == cal
    assert stereorig.load_depth_calibration(folder / "depth.yaml") == cal
    np.testing.assert_array_equal(back.color_from_depth.R, COLOR_FROM_DEPTH.R)
    assert back.depth_offset == KINECT_OFFSET
    assert stereorig.load_camera(folder / "ir.yaml") == IR  # plain ROS camera_info
    assert stereorig.detect_calibration_format(folder / "color.yaml") == "ros"
    model = back.depth_model()
    assert model.K[0, 2] == pytest.approx(IR.K[0, 2] - 4.8) and model.K[1, 2] == pytest.approx(IR.K[1, 2] - 3.9)


def test_bad_input(tmp_path, views: dict) -> None:
    with pytest.raises(TypeError, match="ir"):
        stereorig.ir_to_8bit(np.zeros((4, 4), np.float64))
    with pytest.raises(ValueError, match="ir"):
        stereorig.ir_to_8bit(np.zeros((4, 4, 3), np.uint16))
    with pytest.raises(ValueError, match="low_percent"):
        stereorig.ir_to_8bit(np.zeros((4, 4), np.uint16), 60, 40)
    with pytest.raises(ValueError, match="color_images"):
        stereorig.calibrate_depth_camera(views["ir"], views["color"][:-1], BOARD)
    with pytest.raises(TypeError, match="ir_images"):
        stereorig.calibrate_depth_camera(views["ir"][0], views["color"], BOARD)
    with pytest.raises(ValueError, match="ir_images\\[0\\]"):
        stereorig.calibrate_depth_camera([np.zeros((4, 4, 3), np.uint16)], [None], BOARD)
    with pytest.raises(ValueError, match="depth_images"):
        stereorig.calibrate_depth_camera(views["ir"], views["color"], BOARD, depth_images=views["depth"][:2])
    with pytest.raises(ValueError, match="depth_offset"):
        stereorig.calibrate_depth_camera(views["ir"], views["color"], BOARD, depth_offset=(1.0, float("nan")))
    # No colour image shows the board: nothing to pair.
    blank = [np.full((600, 800), 128, np.uint8)] * len(views["ir"])
    with pytest.raises(stereorig.CalibrationError):
        stereorig.calibrate_depth_camera(views["ir"], blank, BOARD)
    with pytest.raises(ValueError, match="degree"):
        stereorig.fit_depth_correction([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0], degree=3)
    with pytest.raises(ValueError, match="z_true"):
        stereorig.fit_depth_correction([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="z_measured"):
        stereorig.fit_depth_correction([1.0, -2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0])
    with pytest.raises(stereorig.CalibrationError):
        stereorig.fit_depth_correction([2.0] * 10, np.linspace(1, 3, 10))
    pose = stereorig.Rigid3(np.eye(3), [0, 0, 1.0])
    with pytest.raises(ValueError, match=r"views\[0\]\.depth"):
        stereorig.fit_depth_correction_from_planes([np.zeros((10, 10), np.uint16)], [pose], IR, BOARD)
    with pytest.raises(TypeError, match=r"ir_from_board\[0\]"):
        stereorig.fit_depth_correction_from_planes([views["depth"][0]], [np.eye(4)], IR, BOARD)
    with pytest.raises(ValueError, match="ir_from_board"):
        stereorig.fit_depth_correction_from_planes(views["depth"][:2], [pose], IR, BOARD)
    with pytest.raises(ValueError, match="board"):
        stereorig.fit_depth_correction_from_planes([views["depth"][0]], [pose], IR)
    with pytest.raises(TypeError, match="depth"):
        stereorig.apply_depth_correction(np.zeros((4, 4), np.int32), stereorig.DepthCorrection())
    with pytest.raises(TypeError, match="correction"):
        stereorig.apply_depth_correction(np.zeros((4, 4), np.uint16), (0.0, 1.0, 0.0))
    with pytest.raises(TypeError, match="calibration"):
        stereorig.save_depth_calibration("not a calibration", tmp_path / "x")
    with pytest.raises(stereorig.FormatError, match="depth.yaml"):
        stereorig.load_depth_calibration(tmp_path)
    (tmp_path / "depth.yaml").write_text("stereorig_depth_calibration: 1\nir_camera: /etc/passwd\n")
    with pytest.raises(stereorig.FormatError, match="ir_camera"):
        stereorig.load_depth_calibration(tmp_path)
