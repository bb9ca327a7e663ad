"""CameraModel from Python: shapes, numbers, NaN policy, copies and errors."""

from __future__ import annotations

import pickle
import threading

import numpy as np
import pytest

import stereorig


def grid(cam: stereorig.CameraModel, step: int = 8) -> np.ndarray:
    w, h = cam.size
    u, v = np.meshgrid(np.arange(0, w, step, dtype=float), np.arange(0, h, step, dtype=float))
    return np.stack([u.ravel(), v.ravel()], axis=1)


def test_lecture_exercise() -> None:
    K = np.array([[525.0, 0, 320], [0, 525, 240], [0, 0, 1]])
    cam = stereorig.CameraModel(K, size=(640, 480), model="pinhole")
    # Camera at the origin.
    np.testing.assert_array_equal(cam.project([1.2, 4.5, 0.6]), [1370.0, 4177.5])
    # Camera moved 0.1 m along +y and 1 m along -z: centre C, cam_from_world = (I, -C).
    C = np.array([0.0, 0.1, -1.0])
    cam_from_world = stereorig.Rigid3(np.eye(3), -C)
    np.testing.assert_allclose(cam.project(cam_from_world.apply([1.2, 4.5, 0.6])), [713.75, 1683.75], atol=1e-12)
    # All points on the ray of a pixel image to that pixel.
    origin, direction = stereorig.pixel_ray(cam, cam_from_world, [713.75, 1683.75])
    np.testing.assert_allclose(origin, C, atol=1e-15)
    for s in (0.1, 1.0, np.linalg.norm([1.2, 4.4, 1.6]), 42.0):
        p = cam.project(cam_from_world.apply(origin + s * direction))
        np.testing.assert_allclose(p, [713.75, 1683.75], atol=1e-9)
    # ... and the point itself lies on that ray.
    along = np.array([1.2, 4.5, 0.6]) - origin
    np.testing.assert_allclose(along / np.linalg.norm(along), direction, atol=1e-12)


def test_round_trip_whole_image(camera: stereorig.CameraModel) -> None:
    px = grid(camera, 4)
    rays = camera.unproject(px)
    assert rays.shape == (len(px), 3)
    assert not np.isnan(rays).any()
    np.testing.assert_array_equal(rays[:, 2], 1.0)
    back = camera.project(rays)
    assert np.abs(back - px).max() < 1e-6


def test_behind_camera_is_nan(camera: stereorig.CameraModel) -> None:
    out = camera.project([[0.1, 0.2, -1.0], [0.0, 0.0, 0.0], [0.1, 0.1, 2.0]])
    assert np.isnan(out[:2]).all() and np.isfinite(out[2]).all()


def test_single_point_keeps_shape(camera: stereorig.CameraModel) -> None:
    assert camera.project([0.1, 0.2, 1.0]).shape == (2,)
    assert camera.unproject([100.0, 50.0]).shape == (3,)
    assert camera.project(np.zeros((0, 3))).shape == (0, 2)


def test_dtypes_and_layouts_give_same_result(camera: stereorig.CameraModel) -> None:
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-1, 1, (50, 2)), rng.uniform(1, 5, 50)])
    ref = camera.project(pts)
    np.testing.assert_array_equal(camera.project(np.asfortranarray(pts)), ref)
    np.testing.assert_array_equal(camera.project(np.hstack([pts, pts])[:, :3]), ref)  # strided view
    np.testing.assert_allclose(
        camera.project(pts.astype(np.float32)), camera.project(pts.astype(np.float32).astype(float))
    )
    np.testing.assert_array_equal(camera.project(pts.tolist()), ref)


def test_jacobians_match_finite_differences(camera: stereorig.CameraModel) -> None:
    p = np.array([[0.3, -0.2, 2.0], [-0.5, 0.4, 1.5]])
    uv, d_point, d_params = camera.project_jacobians(p)
    np.testing.assert_allclose(uv, camera.project(p))
    assert d_point.shape == (2, 2, 3) and d_params.shape == (2, 2, len(camera.params))
    h = 1e-6
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = h
        fd = (camera.project(p + dp) - camera.project(p - dp)) / (2 * h)
        np.testing.assert_allclose(d_point[:, :, k], fd, rtol=1e-6, atol=1e-4)
    K, dist = camera.K, camera.dist
    for k in range(len(camera.params)):

        def shifted(delta: float) -> np.ndarray:
            params = camera.params.copy()
            params[k] += delta
            Kp = np.array([[params[0], 0, params[2]], [0, params[1], params[3]], [0, 0, 1]])
            return stereorig.CameraModel(Kp, params[4:], size=camera.size, model=camera.model).project(p)

        fd = (shifted(h) - shifted(-h)) / (2 * h)
        np.testing.assert_allclose(d_params[:, :, k], fd, rtol=1e-5, atol=1e-4)
    assert K.shape == (3, 3) and len(dist) == len(camera.params) - 4


def test_undistort_points_with_R_and_P(camera: stereorig.CameraModel) -> None:
    px = grid(camera, 40)
    R = stereorig.rodrigues_to_matrix([0.01, -0.02, 0.005])
    P = np.array([[500.0, 0, 320, -50], [0, 500, 240, 0], [0, 0, 1, 0]])
    out = camera.undistort_points(px, R, P)
    rays = camera.unproject(px) @ R.T
    expected = rays[:, :2] / rays[:, 2:] * 500 + [320, 240]  # P's 4th column does not move rays
    np.testing.assert_allclose(out, expected, atol=1e-9)
    np.testing.assert_allclose(camera.undistort_points(px), camera.unproject(px)[:, :2], atol=1e-15)


def test_maps_invert_undistort_points(camera: stereorig.CameraModel) -> None:
    new_K, roi = camera.optimal_new_K(0.0)
    map_x, map_y = camera.undistort_rectify_map(None, new_K, camera.size)
    assert map_x.dtype == np.float32 and map_x.shape == (camera.size[1], camera.size[0])
    # A map entry is where the new-image pixel comes from: undistorting it lands back on that pixel.
    v, u = 200, 300
    src = np.array([map_x[v, u], map_y[v, u]], dtype=float)
    np.testing.assert_allclose(camera.undistort_points(src, None, new_K), [u, v], atol=2e-3)
    x, y, w, h = roi
    assert 0 <= x and 0 <= y and x + w <= camera.size[0] and y + h <= camera.size[1] and w > 0 and h > 0


def test_undistort_image_keeps_dtype_and_channels(camera: stereorig.CameraModel) -> None:
    w, h = camera.size
    for img in (np.full((h, w), 200, np.uint8), np.full((h, w, 3), 1000, np.uint16), np.ones((h, w), np.float32)):
        out = camera.undistort(img)
        assert out.dtype == img.dtype and out.shape == img.shape
        # The centre is inside the valid area: the constant value survives there.
        assert out[h // 2, w // 2].flat[0] == img[h // 2, w // 2].flat[0]
    with pytest.raises(ValueError, match="image"):
        camera.undistort(np.zeros((h + 1, w), np.uint8))


def test_undistort_accepts_views_without_copy_semantics(left_camera: stereorig.CameraModel) -> None:
    rng = np.random.default_rng(0)
    big = rng.integers(0, 255, (480, 700, 3), dtype=np.uint8)
    view = big[:, 30:670]  # row-strided view: read in place
    np.testing.assert_array_equal(left_camera.undistort(view), left_camera.undistort(np.ascontiguousarray(view)))
    flipped = np.ascontiguousarray(view)[::-1]  # negative strides: copied first
    np.testing.assert_array_equal(left_camera.undistort(flipped), left_camera.undistort(np.ascontiguousarray(flipped)))


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(K=np.eye(2), size=(640, 480)), ValueError, "K"),
        (dict(K=[[500, 1, 320], [0, 500, 240], [0, 0, 1]], size=(640, 480)), ValueError, "skew"),
        (dict(K=[[500, 0, 320], [0, 500, 240], [0, 0, 1]], dist=[0.1, 0.2, 0.3], size=(640, 480)), ValueError, "dist"),
        (dict(K=[[500, 0, 320], [0, 500, 240], [0, 0, 1]], size=(640, 480), model="kb8"), ValueError, "model"),
        (dict(K=[[np.nan, 0, 320], [0, 500, 240], [0, 0, 1]], size=(640, 480)), ValueError, "K"),
        (dict(K=[[0, 0, 320], [0, 500, 240], [0, 0, 1]], size=(640, 480)), ValueError, "focal"),
        (dict(K="abc", size=(640, 480)), TypeError, "K"),
        (dict(K=[[500, 0, 320], [0, 500, 240], [0, 0, 1]], size=(640,)), TypeError, "size"),
        (dict(K=[[500, 0, 320], [0, 500, 240], [0, 0, 1]], size=(-1, 480)), ValueError, "size"),
    ],
)
def test_constructor_errors(kwargs: dict, exc: type, match: str) -> None:
    with pytest.raises(exc, match=match):
        stereorig.CameraModel(**kwargs)


def test_call_errors(camera: stereorig.CameraModel) -> None:
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\)"):
        camera.project(np.zeros((4, 2)))
    with pytest.raises(TypeError, match="points"):
        camera.project(None)
    with pytest.raises(TypeError, match="points"):
        camera.project(np.array(["a", "b", "c"]))
    with pytest.raises(ValueError, match="pixels"):
        camera.unproject(np.zeros((3, 3)))
    with pytest.raises(TypeError, match="image"):
        camera.undistort(np.zeros((4, 4), np.int64))
    with pytest.raises(ValueError, match="image"):
        camera.undistort(np.zeros((4, 4, 2), np.uint8))
    with pytest.raises(ValueError, match="alpha"):
        camera.optimal_new_K(1.5)
    with pytest.raises(ValueError, match="new_K"):
        camera.undistort_rectify_map(None, np.zeros((3, 3)))
    assert issubclass(stereorig.FormatError, ValueError) and issubclass(stereorig.DeviceError, OSError)


def test_pickle_equality_and_repr(camera: stereorig.CameraModel) -> None:
    again = pickle.loads(pickle.dumps(camera))
    assert again == camera and not (again != camera)
    assert camera.model in repr(camera)


def test_fisheye_alias() -> None:
    cam = stereorig.CameraModel(
        np.eye(3) * [300, 300, 1] + [[0, 0, 320], [0, 0, 240], [0, 0, 0]],
        [0.0, 0.0, 0.0, 0.0],
        size=(640, 480),
        model="fisheye",
    )
    assert cam.model == "equidistant"


def test_gil_released_during_long_calls(left_camera: stereorig.CameraModel) -> None:
    # While a large unproject runs in a thread, this thread keeps running Python code.
    px = np.random.default_rng(0).uniform([0, 0], [639, 479], (400_000, 2))
    done = threading.Event()
    ticks = 0

    def work() -> None:
        left_camera.unproject(px)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    t.join()
    assert ticks > 5


def test_undistorter_equals_undistort_and_its_maps(camera: stereorig.CameraModel) -> None:
    rng = np.random.default_rng(3)
    w, h = camera.size
    new_K, _ = camera.optimal_new_K(0.5)
    u = stereorig.Undistorter(camera, new_K)
    assert u.size == (w, h) and u.camera == camera
    np.testing.assert_array_equal(u.new_K, new_K)
    map_x, map_y = camera.undistort_rectify_map(None, new_K)
    np.testing.assert_array_equal(u.map_x, map_x)
    np.testing.assert_array_equal(u.map_y, map_y)
    for img in (rng.integers(0, 255, (h, w), dtype=np.uint8), rng.integers(0, 65535, (h, w, 3), dtype=np.uint16)):
        np.testing.assert_array_equal(u(img), camera.undistort(img, new_K))
    with pytest.raises(ValueError, match="image"):
        u(np.zeros((h, w + 1), np.uint8))
