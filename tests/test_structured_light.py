"""stereorig.structured_light: simulator, decoder and Kinect raw conversion against ground truth.

Ground truth is the ray caster's depth (checked itself against closed-form plane depths). The model
sigma_Z = Z^2 sigma_d / (f b) uses a sigma_d measured on a separate calibration scene (tilted plane at 2.5 m,
other pattern and noise seeds); the tests then check the prediction at 1-4 m and on a box scene.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import stereorig
import stereorig.structured_light as sl
from stereorig.depth import depth_uncertainty

F, B, Z0 = 580.0, 0.075, 1.0


def rotation(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    return stereorig.rotation_y(math.radians(yaw_deg)) @ stereorig.rotation_x(math.radians(pitch_deg))


def tilted_plane(z: float, yaw: float = 20.0, pitch: float = 10.0) -> sl.Scene:
    n = rotation(yaw, pitch) @ np.array([0.0, 0.0, 1.0])
    return sl.Scene().add_plane(n, n[2] * z, albedo=0.9)


def box_scene(z_wall: float = 3.0) -> sl.Scene:
    scene = sl.Scene().add_plane([0, 0, 1], z_wall, albedo=0.8)
    scene.add_box([0.4, 0.5, 0.4], center=[-0.35, 0.1, z_wall - 1.2])
    scene.add_box(
        [0.45, 0.35, 0.5], pose=stereorig.Rigid3(rotation(28.6, 17.2), [0.45, -0.15, z_wall - 0.6]), albedo=0.7
    )
    return scene


@pytest.fixture(scope="module")
def kinect():
    projector = sl.SpeckleProjector(seed=7)
    return projector, sl.reference_image(projector, Z0)


def reachable(frame: sl.SpeckleFrame, z_min: float = 0.5, z_max: float = 5.0) -> np.ndarray:
    """Lit by the projector, inside the decoder's depth range, and the matching reference column inside the image."""
    h, w = frame.depth.shape
    with np.errstate(invalid="ignore"):
        d = sl.speckle_disparity_from_depth(frame.depth, F, B, Z0)
        xr = np.arange(w)[None, :] - d
        return frame.lit & (frame.depth >= z_min) & (frame.depth <= z_max) & (xr >= 0) & (xr <= w - 1)


def disparity_rms(depth: np.ndarray, frame: sl.SpeckleFrame) -> float:
    m = reachable(frame) & np.isfinite(depth)
    err = sl.speckle_disparity_from_depth(depth[m], F, B, Z0) - sl.speckle_disparity_from_depth(
        frame.depth[m], F, B, Z0
    )
    return float(np.sqrt(np.mean(err**2)))


@pytest.fixture(scope="module", params=["block", "sgm"])
def calibrated(request):
    """(method, sigma_d) with sigma_d measured on the calibration scene."""
    projector = sl.SpeckleProjector(seed=101)
    reference = sl.reference_image(projector, Z0)
    frame = sl.simulate_ir(tilted_plane(2.5), projector, noise_seed=202)
    depth = sl.decode_speckle(frame.ir, reference, F, B, Z0, method=request.param)
    return request.param, disparity_rms(depth, frame)


def test_render_depth_matches_closed_form_for_any_camera(camera):
    n = rotation(25.0, -10.0) @ np.array([0.0, 0.0, 1.0])
    scene = sl.Scene().add_plane(n, 2.0 * n[2])
    depth = scene.render_depth(camera)
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    ys, xs = np.mgrid[0:480:7, 0:640:5]
    px = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(float)
    rays = camera.unproject(px)  # z = 1: the hit parameter is the depth
    ok = np.all(np.isfinite(rays), axis=1)
    with np.errstate(divide="ignore"):
        truth = 2.0 * n[2] / (rays[ok] @ n)
    truth[truth <= 0] = np.nan  # the plane is behind the camera along wide fisheye rays: no hit
    assert np.isfinite(truth).sum() > 1000
    got = depth[ys.ravel()[ok], xs.ravel()[ok]]
    np.testing.assert_allclose(got, truth, rtol=1e-5)


def test_render_depth_with_pose():
    scene = sl.Scene().add_box([2.0, 2.0, 0.5], center=[0.0, 0.0, 1.75])  # front face at world z = 1.5
    cam = stereorig.CameraModel(
        np.array([[580.0, 0, 319.5], [0, 580.0, 239.5], [0, 0, 1]]), size=(640, 480), model="pinhole"
    )
    depth = scene.render_depth(cam, stereorig.Rigid3(np.eye(3), [0.0, 0.0, 0.5]))  # camera 0.5 m further back
    assert depth[240, 320] == pytest.approx(2.0, abs=1e-6)
    assert np.isnan(depth[0, 0])  # the corner ray passes beside the 2 m face at 2 m


@pytest.mark.parametrize("z", [0.7, 2.5])
def test_sign_convention(kinect, z):
    projector, reference = kinect
    frame = sl.simulate_ir(sl.Scene().add_plane([0, 0, 1], z), projector)
    depth, disparity = sl.decode_speckle(frame.ir, reference, F, B, Z0, return_disparity=True)
    d = float(np.nanmedian(disparity))
    assert d == pytest.approx(F * B * (1 / z - 1 / Z0), abs=0.1)
    assert (d > 0) == (z < Z0)  # nearer than the reference: positive
    assert float(np.nanmedian(depth)) == pytest.approx(z, rel=0.01)
    assert sl.speckle_depth_from_disparity(d, F, B, Z0) == pytest.approx(1 / (1 / Z0 + d / (F * B)))


@pytest.mark.parametrize("z", [1.0, 2.0, 3.0, 4.0])
def test_decoded_depth_within_model_and_dense(kinect, calibrated, z):
    method, sigma_d = calibrated
    projector, reference = kinect
    frame = sl.simulate_ir(tilted_plane(z), projector, noise_seed=1000 + int(z))
    depth = sl.decode_speckle(frame.ir, reference, F, B, Z0, method=method)
    assert depth.dtype == np.float32 and depth.shape == frame.ir.shape
    m = reachable(frame)
    ok = m & np.isfinite(depth)
    density = ok.sum() / m.sum()
    rms = float(np.sqrt(np.mean((depth[ok] - frame.depth[ok]) ** 2)))
    model = float(np.sqrt(np.mean((frame.depth[ok] ** 2 * sigma_d / (F * B)) ** 2)))
    assert rms <= 1.5 * model, (method, z, rms, model)
    assert density >= 0.95, (method, z, density)


def test_box_scene_shadows_are_holes_and_the_rest_is_dense(kinect, calibrated):
    method, _ = calibrated
    projector, reference = kinect
    frame = sl.simulate_ir(box_scene(), projector, noise_seed=77)
    shadow = ~frame.lit & np.isfinite(frame.depth)
    assert shadow.sum() > 2000  # the boxes shadow the wall
    depth = sl.decode_speckle(frame.ir, reference, F, B, Z0, method=method)
    m = reachable(frame)
    assert (m & np.isfinite(depth)).sum() / m.sum() >= 0.95
    # Shadows, apart from a thin rim the matching window reaches across, are not decoded.
    from numpy.lib.stride_tricks import sliding_window_view

    core = np.zeros_like(shadow)
    core[4:-4, 4:-4] = sliding_window_view(shadow, (9, 9)).all(axis=(2, 3))
    assert core.sum() > 300
    assert np.isfinite(depth[core]).mean() < 0.01


def test_measured_sigma_matches_depth_uncertainty(kinect, calibrated):
    method, sigma_d = calibrated
    projector = sl.SpeckleProjector(seed=11)
    reference = sl.reference_image(projector, Z0)
    decoder = sl.SpeckleDecoder(F, B, Z0, method=method)
    for z in (1.0, 2.0, 3.0, 4.0):
        frame = sl.simulate_ir(tilted_plane(z, 15.0, -8.0), projector, noise_seed=3000 + int(10 * z))
        depth = decoder.decode(frame.ir, reference)
        band = frame.lit & (np.abs(frame.depth - z) <= 0.05 * z) & np.isfinite(depth)
        assert band.sum() > 5000
        measured = float(np.sqrt(np.mean((depth[band] - frame.depth[band]) ** 2)))
        model = float(depth_uncertainty(z, F, B, sigma_d))
        assert measured / model == pytest.approx(1.0, abs=0.2), (method, z, measured, model)


def test_simulator_is_deterministic_and_seeded():
    projector = sl.SpeckleProjector()
    a = sl.simulate_ir(box_scene(), projector, num_threads=1)
    b = sl.simulate_ir(box_scene(), projector, num_threads=2)
    np.testing.assert_array_equal(a.ir, b.ir)
    np.testing.assert_array_equal(a.depth, b.depth)
    c = sl.simulate_ir(box_scene(), projector, noise_seed=5)
    assert np.any(a.ir != c.ir)
    assert np.array_equal(sl.SpeckleProjector(seed=3).pattern, sl.SpeckleProjector(seed=3).pattern)
    assert not np.array_equal(sl.SpeckleProjector(seed=3).pattern, projector.pattern)
    # Kinect-like defaults.
    assert projector.camera.size == (640, 480) if hasattr(projector.camera, "size") else True
    assert projector.focal == 580.0 and projector.baseline == pytest.approx(0.075)
    assert 25_000 < projector.num_dots < 60_000


def test_shot_noise_scales_with_gain():
    projector = sl.SpeckleProjector()
    scene = sl.Scene().add_plane([0, 0, 1], 2.0)
    clean = sl.simulate_ir(scene, projector, electrons_per_dn=0).ir.astype(float)
    for gain in (2.0, 8.0):
        noisy = sl.simulate_ir(scene, projector, electrons_per_dn=gain).ir.astype(float)
        # Poisson: variance of (noisy - clean) = mean(clean) / gain, plus 1/12 from rounding.
        var = np.var(noisy - clean)
        assert var == pytest.approx(clean.mean() / gain + 1 / 12, rel=0.15)


def test_kinect_raw_against_published_formula():
    raw = np.arange(0, 1084)
    published = 1.0 / (raw * -0.0030711016 + 3.3309495161)
    depth = sl.kinect_raw_to_depth(raw.astype(np.uint16))
    assert depth.dtype == np.float32
    np.testing.assert_allclose(depth, published, rtol=1e-6)
    assert sl.kinect_raw_to_depth(600) == pytest.approx(0.6720, abs=1e-4)
    np.testing.assert_array_equal(sl.depth_to_kinect_raw(published), raw)  # round trip
    assert all(sl.depth_to_kinect_raw(float(z)) == r for z, r in zip(published[::97], raw[::97]))
    assert math.isnan(sl.kinect_raw_to_depth(2047))
    assert np.isnan(sl.kinect_raw_to_depth(np.array([2047, 3000, 1090]))).all()
    assert sl.depth_to_kinect_raw(float("nan")) == 2047
    np.testing.assert_array_equal(sl.depth_to_kinect_raw(np.array([[np.nan, 0.0, -1.0]], np.float32)), [[2047] * 3])


def test_kinect_raw_is_eighth_pixel_disparity():
    fb = -1.0 / (8 * sl.KINECT_RAW_C1)  # the fit's f b
    for raw in (300, 550, 800, 1000):
        d = sl.kinect_raw_to_disparity(raw, z0=1.2)
        assert 1.0 / (1.0 / 1.2 + d / fb) == pytest.approx(1.0 / (raw * -0.0030711016 + 3.3309495161), rel=1e-9)
        assert sl.disparity_to_kinect_raw(d, z0=1.2) == pytest.approx(raw)
    assert sl.kinect_raw_to_disparity(808) - sl.kinect_raw_to_disparity(800) == pytest.approx(-1.0)


def test_bad_input_names_the_argument(kinect):
    projector, reference = kinect
    with pytest.raises(ValueError, match="method"):
        sl.decode_speckle(reference, reference, method="census")
    with pytest.raises(TypeError, match="ir"):
        sl.decode_speckle(reference.astype(np.float32), reference)
    with pytest.raises(ValueError, match="reference"):
        sl.decode_speckle(reference, reference[:, :320].copy())
    with pytest.raises(ValueError, match="z_max"):
        sl.decode_speckle(reference, reference, z_min=2.0, z_max=1.0)
    with pytest.raises(ValueError, match="b"):
        sl.decode_speckle(reference, reference, b=0.0)
    for window in (4, 1, 183):
        with pytest.raises(ValueError, match="normalize_window"):
            sl.SpeckleDecoder(normalize_window=window)
    with pytest.raises(ValueError, match="normal"):
        sl.Scene().add_plane([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="size"):
        sl.Scene().add_box([0.1, -0.1, 0.1])
    with pytest.raises(ValueError, match="z0"):
        sl.reference_image(projector, z0=-1.0)
    with pytest.raises(ValueError, match="supersampling"):
        sl.simulate_ir(sl.Scene(), projector, supersampling=0)
    with pytest.raises(TypeError, match="scene"):
        sl.simulate_ir("wall", projector)
    with pytest.raises(TypeError, match="raw"):
        sl.kinect_raw_to_depth(np.array([1.5, 2.5]))


def test_decode_releases_the_gil(kinect):
    """Python code runs in the middle of a decode on another thread: impossible if the GIL were held."""
    import time

    projector, reference = kinect
    frame = sl.simulate_ir(sl.Scene().add_plane([0, 0, 1], 2.0), projector)
    decoder = sl.SpeckleDecoder(method="block", num_threads=1)
    calls = []

    def work():
        for _ in range(3):
            t0 = time.perf_counter()
            decoder.decode(frame.ir, reference)
            calls.append((t0, time.perf_counter()))

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    ticks = np.array(ticks)
    inside = sum(int(((ticks > a + 0.005) & (ticks < b - 0.005)).sum()) for a, b in calls)
    assert inside > 10, (inside, calls)
