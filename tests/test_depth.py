"""Depth processing: depth to points, normals, PLY/PCD files, RGB-D registration, the error model.

References are independent of the C++ code: the camera models' forward equations and a fixed-point inverse in
numpy, a file parser written here, straightforward per-pixel registration in numpy, Monte Carlo noise."""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Dict, Tuple

import numpy as np
import pytest

import stereorig
from stereorig.pointcloud import read_ply


# ---- independent camera maths (numpy) -----------------------------------------------------------------------
def plumb_bob(cam: stereorig.CameraModel, p: np.ndarray) -> np.ndarray:
    """Pixels of camera-frame points (N, 3) with the plumb_bob equations (OpenCV's)."""
    k1, k2, p1, p2, k3 = cam.dist
    x, y = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
    r2 = x * x + y * y
    radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    K = cam.K
    return np.stack([K[0, 0] * xd + K[0, 2], K[1, 1] * yd + K[1, 2]], axis=1)


def plumb_bob_rays(cam: stereorig.CameraModel, uv: np.ndarray, iterations: int = 60) -> np.ndarray:
    """Normalized (x, y) of pixels by the fixed-point inversion OpenCV's undistortPoints uses, run long."""
    k1, k2, p1, p2, k3 = cam.dist
    K = cam.K
    xd, yd = (uv[:, 0] - K[0, 2]) / K[0, 0], (uv[:, 1] - K[1, 2]) / K[1, 1]
    x, y = xd.copy(), yd.copy()
    for _ in range(iterations):
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        x, y = (xd - dx) / radial, (yd - dy) / radial
    return np.stack([x, y], axis=1)


def depth_camera(w: int = 640, h: int = 480) -> stereorig.CameraModel:
    s = w / 640
    K = np.array([[580.0 * s, 0, 319.2 * s], [0, 581.0 * s, 241.3 * s], [0, 0, 1]])
    return stereorig.CameraModel(K, [-0.12, 0.21, 0.0011, -0.0007, -0.08], size=(w, h))


def color_camera(w: int = 640, h: int = 480) -> stereorig.CameraModel:
    s = w / 640
    K = np.array([[525.0 * s, 0, 322.6 * s], [0, 524.0 * s, 236.8 * s], [0, 0, 1]])
    return stereorig.CameraModel(K, [0.18, -0.33, -0.0009, 0.0012, 0.12], size=(w, h))


def pixel_grid(w: int, h: int) -> np.ndarray:
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    return np.stack([u.ravel(), v.ravel()], axis=1)


# ---- depth to points ----------------------------------------------------------------------------------------
def test_points_reproject_onto_their_pixels_with_their_depth() -> None:
    cam = depth_camera()
    rng = np.random.default_rng(1)
    mm = rng.integers(400, 5000, size=(480, 640)).astype(np.uint16)
    mm[rng.random(mm.shape) < 0.1] = 0
    cloud = stereorig.depth_to_points(mm, cam, organized=True)
    assert cloud.points.shape == (480, 640, 3) and cloud.points.dtype == np.float32 and cloud.organized
    valid = mm > 0
    assert np.isnan(cloud.points[~valid]).all()
    np.testing.assert_allclose(cloud.points[valid][:, 2], mm[valid] * 0.001, rtol=1e-6)
    px = plumb_bob(cam, cloud.points[valid].astype(np.float64))
    np.testing.assert_allclose(px, pixel_grid(640, 480)[valid.ravel()], atol=2e-3)
    # The same from float metres, unorganized, with the pixel index of each point.
    flat = stereorig.depth_to_points(np.where(valid, mm * 0.001, np.nan).astype(np.float32), cam)
    assert flat.points.shape == (int(valid.sum()), 3) and flat.pixels is not None
    np.testing.assert_array_equal(flat.pixels, np.flatnonzero(valid))
    np.testing.assert_allclose(flat.points, cloud.points[valid], rtol=1e-6, atol=1e-7)


def test_rays_match_an_independent_inverse() -> None:
    cam = depth_camera()
    rays = stereorig.DepthRayTable(cam).rays.reshape(-1, 2)
    ref = plumb_bob_rays(cam, pixel_grid(640, 480))
    np.testing.assert_allclose(rays, ref, atol=2e-6)


def test_colours_range_and_errors() -> None:
    cam = depth_camera(160, 120)
    depth = np.full((120, 160), 1.5, np.float32)
    depth[0, :10] = 0.2
    depth[1, :10] = 9.0
    rgb = np.zeros((120, 160, 3), np.uint8)
    rgb[..., 0] = np.arange(160, dtype=np.uint8)[None, :]
    rgb[..., 2] = 7
    cloud = stereorig.depth_to_points(depth, cam, color=rgb, min_depth=0.3, max_depth=5.0)
    assert cloud.colors is not None and len(cloud) == 160 * 120 - 20
    assert cloud.pixels is not None
    np.testing.assert_array_equal(cloud.colors[:, 0], cloud.pixels % 160)
    assert (cloud.colors[:, 2] == 7).all()
    grey = stereorig.depth_to_points(depth, cam, color=rgb[..., 0].copy(), organized=True)
    assert grey.colors is not None and (grey.colors[5, 9] == 9).all()
    with pytest.raises(TypeError, match="^depth:"):
        stereorig.depth_to_points(depth.astype(np.float64), cam)
    with pytest.raises(ValueError, match="^depth:.*160x120"):
        stereorig.depth_to_points(depth[:, :100], cam)
    with pytest.raises(ValueError, match="^color:"):
        stereorig.depth_to_points(depth, cam, color=rgb[:60])
    with pytest.raises(TypeError, match="^camera:"):
        stereorig.depth_to_points(depth, "camera.yaml")  # type: ignore[arg-type]


def test_normals_of_tilted_planes_face_the_camera() -> None:
    K = np.array([[400.0, 0, 80], [0, 400.0, 60], [0, 0, 1]])
    cam = stereorig.CameraModel(K, size=(160, 120), model="pinhole")
    n_true = np.array([0.4, -0.3, -1.0]) / np.linalg.norm([0.4, -0.3, -1.0])
    uv = pixel_grid(160, 120)
    rays = np.column_stack([(uv[:, 0] - 80) / 400, (uv[:, 1] - 60) / 400, np.ones(len(uv))])
    z = (-1.2 / (rays @ n_true)).reshape(120, 160).astype(np.float32)  # plane n . X = -1.2
    z[:, 100:] = 3.0  # a fronto-parallel wall behind, with a jump between
    cloud = stereorig.depth_to_points(z, cam, organized=True, normals=True)
    assert cloud.normals is not None
    np.testing.assert_allclose(cloud.normals[:, :100].reshape(-1, 3), np.tile(n_true, (120 * 100, 1)), atol=2e-3)
    np.testing.assert_allclose(cloud.normals[:, 100:].reshape(-1, 3), np.tile([0, 0, -1.0], (120 * 60, 1)), atol=1e-4)
    flat = stereorig.depth_to_points(z, cam, normals=True)
    assert flat.normals is not None and flat.normals.shape == flat.points.shape


# ---- files --------------------------------------------------------------------------------------------------
def parse_ply(path: Path) -> Dict[str, np.ndarray]:
    """A PLY reader written for this test: header, then ASCII or binary little-endian vertex records."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    assert header[0] == "ply"
    fmt = header[1].split()[1]
    count = next(int(line.split()[2]) for line in header if line.startswith("element vertex"))
    props = [(line.split()[2], line.split()[1]) for line in header if line.startswith("property")]
    if fmt == "ascii":
        rows = [line.split() for line in data[end:].decode("ascii").splitlines()]
        assert len(rows) == count
        return {name: np.array([float(r[i]) for r in rows]) for i, (name, _) in enumerate(props)}
    assert fmt == "binary_little_endian"
    codes = {"float": "f", "uchar": "B"}
    rec = "<" + "".join(codes[t] for _, t in props)
    size = struct.calcsize(rec)
    assert len(data) - end == count * size
    values = list(struct.iter_unpack(rec, data[end:]))
    return {name: np.array([v[i] for v in values], dtype=float) for i, (name, _) in enumerate(props)}


def parse_pcd(path: Path) -> Tuple[Dict[str, str], np.ndarray]:
    """A PCD v0.7 reader written for this test: (header fields, (points, fields) float64 array; rgb as uint32)."""
    data = path.read_bytes()
    header: Dict[str, str] = {}
    pos = 0
    while True:
        nl = data.index(b"\n", pos)
        line = data[pos:nl].decode("ascii")
        pos = nl + 1
        if line.startswith("#"):
            continue
        key, _, value = line.partition(" ")
        header[key] = value
        if key == "DATA":
            break
    fields, types = header["FIELDS"].split(), header["TYPE"].split()
    n = int(header["POINTS"])
    if header["DATA"] == "ascii":
        rows = data[pos:].decode("ascii").split("\n")[:-1]
        assert len(rows) == n
        return header, np.array([[float(x) for x in r.split()] for r in rows]).reshape(n, len(fields))
    rec = "<" + "".join("f" if t == "F" else "I" for t in types)
    assert len(data) - pos == n * struct.calcsize(rec)
    return header, np.array(list(struct.iter_unpack(rec, data[pos:])), dtype=np.float64).reshape(n, len(fields))


@pytest.fixture()
def small_cloud() -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(5)
    pts = rng.normal(size=(4, 5, 3)).astype(np.float32) * np.float32(3.7)
    pts[1, 2] = np.nan
    rgb = rng.integers(0, 256, size=(4, 5, 3)).astype(np.uint8)
    nrm = rng.normal(size=(4, 5, 3)).astype(np.float32)
    return pts, rgb, nrm


@pytest.mark.parametrize("binary", [True, False])
def test_ply_round_trip(tmp_path: Path, small_cloud: Tuple[np.ndarray, np.ndarray, np.ndarray], binary: bool) -> None:
    pts, rgb, nrm = small_cloud
    path = tmp_path / "c.ply"
    assert stereorig.write_ply(path, pts, rgb, nrm, binary=binary) == 19
    got = parse_ply(path)
    keep = np.isfinite(pts).all(axis=2).ravel()
    for i, k in enumerate("xyz"):
        np.testing.assert_array_equal(got[k].astype(np.float32), pts.reshape(-1, 3)[keep, i])  # exact float32
        np.testing.assert_array_equal(got["n" + k].astype(np.float32), nrm.reshape(-1, 3)[keep, i])
    for i, k in enumerate(("red", "green", "blue")):
        np.testing.assert_array_equal(got[k], rgb.reshape(-1, 3)[keep, i])


@pytest.mark.parametrize("binary", [True, False])
def test_pcd_round_trip_organized_and_not(
    tmp_path: Path, small_cloud: Tuple[np.ndarray, np.ndarray, np.ndarray], binary: bool
) -> None:
    pts, rgb, nrm = small_cloud
    path = tmp_path / "c.pcd"
    assert stereorig.write_pcd(path, pts, rgb, nrm, binary=binary) == 20
    header, values = parse_pcd(path)
    assert header["FIELDS"] == "x y z rgb normal_x normal_y normal_z"
    assert (header["WIDTH"], header["HEIGHT"], header["VERSION"]) == ("5", "4", "0.7")
    np.testing.assert_array_equal(values[:, :3].astype(np.float32), pts.reshape(-1, 3))  # NaN kept in place
    packed = rgb.reshape(-1, 3).astype(np.uint32)
    np.testing.assert_array_equal(values[:, 3], (packed[:, 0] << 16) | (packed[:, 1] << 8) | packed[:, 2])
    np.testing.assert_array_equal(values[:, 4:].astype(np.float32), nrm.reshape(-1, 3))
    assert stereorig.write_pcd(path, pts, organized=False, binary=binary) == 19
    header, values = parse_pcd(path)
    assert (header["WIDTH"], header["HEIGHT"], header["FIELDS"]) == ("19", "1", "x y z")
    assert np.isfinite(values).all()


def test_existing_write_ply_callers_and_errors(tmp_path: Path) -> None:
    pts = np.arange(30, dtype=np.float64).reshape(10, 3)
    grey = np.arange(10, dtype=np.uint8)
    assert stereorig.write_ply(tmp_path / "g.ply", pts, grey) == 10
    v = read_ply(tmp_path / "g.ply")
    np.testing.assert_array_equal(v["green"], grey)
    np.testing.assert_array_equal(v["z"], pts[:, 2])
    cloud = stereorig.depth_to_points(np.full((12, 16), 2.0, np.float32), depth_camera(16, 12), normals=True)
    assert cloud.save(tmp_path / "c.pcd") == 192 and cloud.save(tmp_path / "c.ply", binary=False) == 192
    assert len(parse_ply(tmp_path / "c.ply")["nz"]) == 192
    with pytest.raises(ValueError, match="^points:"):
        stereorig.write_ply(tmp_path / "bad.ply", np.zeros((5, 2)))
    with pytest.raises(TypeError, match="^colors:"):
        stereorig.write_ply(tmp_path / "bad.ply", pts, np.zeros((10, 3), np.float32))
    with pytest.raises(ValueError, match="^normals:"):
        stereorig.write_pcd(tmp_path / "bad.pcd", pts, normals=np.zeros((9, 3)))
    with pytest.raises(OSError):
        stereorig.write_ply(tmp_path / "missing" / "x.ply", pts)
    with pytest.raises(ValueError, match="^path:"):
        cloud.save(tmp_path / "c.xyz")


# ---- registration -------------------------------------------------------------------------------------------
def reference_depth_to_color(
    depth: np.ndarray, dcam: stereorig.CameraModel, ccam: stereorig.CameraModel, R: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """Per-pixel forward splat in numpy: each depth pixel's square (its 4 corners unprojected at its depth) is
    projected into the colour camera; the colour pixel centres inside the corners' bounding box take the nearest Z."""
    h, w = depth.shape
    cw, ch = ccam.size
    z = depth.ravel().astype(np.float64)
    uv = pixel_grid(w, h)
    out = np.full(ch * cw, np.inf)
    lo = np.full((len(z), 2), np.inf)
    hi = np.full((len(z), 2), -np.inf)
    for du, dv in ((-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)):
        r = plumb_bob_rays(dcam, uv + [du, dv])
        p = np.column_stack([r * z[:, None], z]) @ R.T + t
        c = plumb_bob(ccam, p)
        lo, hi = np.minimum(lo, c), np.maximum(hi, c)
    centre = np.column_stack([plumb_bob_rays(dcam, uv) * z[:, None], z]) @ R.T + t
    zc = centre[:, 2]
    ok = np.isfinite(z) & (z > 0) & np.isfinite(lo).all(axis=1)
    x0, x1 = np.ceil(lo[:, 0]).astype(int), np.floor(hi[:, 0]).astype(int)
    y0, y1 = np.ceil(lo[:, 1]).astype(int), np.floor(hi[:, 1]).astype(int)
    for dy in range(3):
        for dx in range(3):
            x, y = x0 + dx, y0 + dy
            m = ok & (x <= x1) & (y <= y1) & (x >= 0) & (y >= 0) & (x < cw) & (y < ch)
            np.minimum.at(out, y[m] * cw + x[m], zc[m])
    out[np.isinf(out)] = np.nan
    return out.reshape(ch, cw)


def random_blocks(h: int, w: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    blocks = rng.uniform(0.6, 4.0, size=(h // 6 + 1, w // 6 + 1))
    blocks[rng.random(blocks.shape) < 0.15] = 0.0
    return np.kron(blocks, np.ones((6, 6)))[:h, :w].astype(np.float32)


def test_depth_to_color_matches_a_per_pixel_reference_on_random_data() -> None:
    dcam, ccam = depth_camera(160, 120), color_camera(200, 150)
    R = stereorig.rodrigues_to_matrix([0.01, -0.02, 0.015])
    t = np.array([-0.025, 0.002, 0.001])
    depth = random_blocks(120, 160, 3)
    reg = stereorig.DepthColorRegistration(dcam, ccam, stereorig.Rigid3(R, t), splat_margin=0.0)
    ours = reg.depth_to_color(depth)
    ref = reference_depth_to_color(depth, dcam, ccam, R, t)
    assert ours.shape == (150, 200) and ours.dtype == np.float32
    both = np.isfinite(ours) & np.isfinite(ref)
    differ_mask = np.isfinite(ours) != np.isfinite(ref)
    assert both.mean() > 0.5
    assert differ_mask.mean() < 0.01, differ_mask.mean()  # footprint borders: Jacobian box vs exact corners
    same = np.isclose(ours[both], ref[both], rtol=1e-5)
    assert same.mean() > 0.99, same.mean()
    # Where they differ, both are real samples of the scene (a neighbour's depth), never a blend.
    levels = np.unique(depth[depth > 0])
    zc_lo, zc_hi = levels.min() * 0.95, levels.max() * 1.05
    assert ((ours[np.isfinite(ours)] > zc_lo) & (ours[np.isfinite(ours)] < zc_hi)).all()


def test_color_to_depth_on_a_wall_and_a_block() -> None:
    dcam, ccam = depth_camera(160, 120), color_camera(160, 120)
    pose = stereorig.Rigid3(np.eye(3), [-0.05, 0.0, 0.0])
    depth = np.full((120, 160), 2000, np.uint16)
    depth[40:80, 60:100] = 800  # a block in front
    colour = np.zeros((120, 160, 3), np.uint8)
    colour[..., 0] = np.arange(160, dtype=np.uint8)[None, :]
    colour[..., 1] = np.arange(120, dtype=np.uint8)[:, None]
    reg = stereorig.DepthColorRegistration(dcam, ccam, pose)
    rgb, valid = reg.color_to_depth(depth, colour)
    assert rgb.shape == (120, 160, 3) and valid.dtype == bool
    # Independent projection of each depth pixel into the colour camera; the expected colour is that position.
    z = depth.ravel() * 0.001
    p = np.column_stack([plumb_bob_rays(dcam, pixel_grid(160, 120)) * z[:, None], z]) + [-0.05, 0, 0]
    c = plumb_bob(ccam, p).reshape(120, 160, 2)
    inside = (c[..., 0] > 1) & (c[..., 0] < 158) & (c[..., 1] > 1) & (c[..., 1] < 118)
    block = depth == 800
    ok = inside & block
    ok[40:42] = ok[78:80] = False  # block border rows / columns: bilinear support straddles the silhouette
    ok[:, 60:62] = ok[:, 98:100] = False
    assert valid[ok].all()
    np.testing.assert_allclose(rgb[ok][:, 0], c[ok][:, 0], atol=0.6)
    np.testing.assert_allclose(rgb[ok][:, 1], c[ok][:, 1], atol=0.6)
    # Wall pixels whose colour-camera position falls on the block's image: hidden behind it, no colour.
    wall_hidden = np.zeros_like(valid)
    for col in range(160):
        if not block[60, col]:
            b = c[60, 60:100, 0]
            if b.min() + 1 < c[60, col, 0] < b.max() - 1:
                wall_hidden[45:75, col] = True
    assert wall_hidden.sum() > 30
    assert not valid[wall_hidden].any()
    with pytest.raises(ValueError, match="^color:"):
        reg.color_to_depth(depth, colour[:100])
    with pytest.raises(TypeError, match="^depth:"):
        reg.depth_to_color(depth.astype(np.int32))


# ---- error model --------------------------------------------------------------------------------------------
def test_depth_uncertainty_formula_and_normalization() -> None:
    z = np.array([1.0, 2.0, np.nan, 4.0])
    s = stereorig.depth_uncertainty(z, 580.0, 0.075, 0.1)
    np.testing.assert_allclose(s[[0, 1, 3]], z[[0, 1, 3]] ** 2 * 0.1 / (580 * 0.075), rtol=1e-12)
    assert np.isnan(s[2])
    assert stereorig.depth_uncertainty(3.0, 580, 0.075, 0.8, disparity_scale=1 / 8) == pytest.approx(
        stereorig.depth_uncertainty(3.0, 580, 0.075, 0.1)
    )
    assert stereorig.depth_quantization_step(4.0, 600, 0.2, 1.0) == pytest.approx(
        stereorig.depth_resolution(4.0, 600, 0.2)
    )
    with pytest.raises(ValueError, match="^z:"):
        stereorig.depth_uncertainty(-1.0, 580, 0.075, 0.1)
    with pytest.raises(ValueError, match="^baseline:"):
        stereorig.depth_uncertainty(1.0, 580, 0.0, 0.1)
    with pytest.raises(ValueError, match="^sigma_d:"):
        stereorig.DepthErrorModel(sigma_d=-1)


def test_simulated_kinect_noise_is_within_20_percent_of_the_model() -> None:
    model = stereorig.DepthErrorModel()  # Kinect: 580 px, 7.5 cm, sigma_d 0.07 px, 1/8 px steps
    fb = model.focal_px * model.baseline
    rng = np.random.default_rng(11)
    for z in (1.0, 1.5, 2.0, 3.0, 4.0):
        zt = z * (1 + rng.uniform(-0.02, 0.02, 200000))  # surfaces around z, at every phase of the quantizer
        d = fb / zt + rng.normal(0, model.sigma_d, zt.size)
        dq = np.round(d / model.disparity_step) * model.disparity_step
        err = fb / dq - zt
        assert np.std(err) == pytest.approx(model.total_sigma(z), rel=0.2), z
    # Without quantization: exactly the first-order sigma (to Monte Carlo precision).
    for z in (1.0, 4.0):
        err = fb / (fb / z + rng.normal(0, 0.07, 200000)) - z
        assert np.std(err) == pytest.approx(stereorig.depth_uncertainty(z, 580, 0.075, 0.07), rel=0.03)


def test_uncertainty_maps_and_the_rig_model() -> None:
    model = stereorig.DepthErrorModel(580, 0.075, 0.1, 0.125)
    mm = np.array([[0, 1000], [2500, 4000]], np.uint16)
    sigma, step = model.uncertainty_map(mm)
    assert np.isnan(sigma[0, 0]) and np.isnan(step[0, 0])
    np.testing.assert_allclose(sigma[mm > 0], model.sigma(mm[mm > 0] / 1000.0), rtol=1e-6)
    np.testing.assert_allclose(step[mm > 0], (mm[mm > 0] / 1000.0) ** 2 * 0.125 / 43.5, rtol=1e-6)
    # A rig with a 12 cm baseline and f = 700 px, rectified here: f and B come back from P1/P2.
    K = np.array([[700.0, 0, 320], [0, 700.0, 240], [0, 0, 1]])
    left = stereorig.CameraModel(K, [0.01, 0, 0, 0, 0], size=(640, 480))
    right = stereorig.CameraModel(K, [-0.01, 0, 0, 0, 0], size=(640, 480))
    rect = stereorig.stereo_rectify(left, right, stereorig.rotation_y(0.01), [-0.12, 0.0, 0.001], alpha=0.0)
    rig = stereorig.rig_error_model(rect, sigma_d=0.25)
    assert rig.baseline == pytest.approx(np.hypot(0.12, 0.001), rel=1e-6)
    assert rig.focal_px == pytest.approx(rect.P1[0, 0])
    assert rig.sigma(3.0) == pytest.approx(9 * 0.25 / (rect.P1[0, 0] * rig.baseline))
    with pytest.raises(TypeError, match="^rig:"):
        stereorig.rig_error_model(42)
