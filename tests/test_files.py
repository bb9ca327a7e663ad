"""Calibration files from Python: round trips, other readers, real files, malformed input, fuzzing."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stereorig
from conftest import make_cameras

FORMAT_MODELS = {
    "ros": ["pinhole", "plumb_bob", "rational_polynomial", "equidistant"],
    "opencv": ["pinhole", "plumb_bob", "rational_polynomial", "equidistant"],
    "kalibr": ["pinhole", "equidistant"],
}


def odd_camera(model: str) -> stereorig.CameraModel:
    """A camera whose numbers need all 17 significant digits."""
    cam = make_cameras()[model]
    K = cam.K
    K[0, 0] = 1 / 3 * 1600
    K[1, 2] = np.nextafter(233.9, 300)
    dist = cam.dist * (1 + 1e-13)
    return stereorig.CameraModel(K, dist, size=cam.size, model=cam.model, name="cam_" + model)


@pytest.mark.parametrize("fmt, model", [(f, m) for f, ms in FORMAT_MODELS.items() for m in ms])
def test_round_trip_is_exact(tmp_path: Path, fmt: str, model: str) -> None:
    cam = odd_camera(model)
    path = tmp_path / ("camera.xml" if fmt == "opencv" else "camera.yaml")
    stereorig.save_camera(cam, path, format=fmt)
    assert stereorig.detect_calibration_format(path) == fmt
    back = stereorig.load_camera(path)
    np.testing.assert_array_equal(back.params, cam.params)
    assert back.model == cam.model and back.size == cam.size


def test_kalibr_radtan_round_trip_with_zero_k3(tmp_path: Path) -> None:
    K = np.array([[458.654, 0, 367.215], [0, 457.296, 248.375], [0, 0, 1]])
    cam = stereorig.CameraModel(K, [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05], size=(752, 480))
    stereorig.save_camera(cam, tmp_path / "camchain.yaml", format="kalibr")
    back = stereorig.load_camera(tmp_path / "camchain.yaml")
    np.testing.assert_array_equal(back.params, cam.params)
    bad = stereorig.CameraModel(K, [-0.28, 0.07, 0.0, 0.0, 0.01], size=(752, 480))
    with pytest.raises(stereorig.FormatError, match="k3"):
        stereorig.save_camera(bad, tmp_path / "bad.yaml", format="kalibr")


def test_ros_file_has_ros_keys_and_types(tmp_path: Path) -> None:
    cam = make_cameras()["plumb_bob"]
    cam.name = "left"
    stereorig.save_camera(cam, tmp_path / "left.yaml", format="ros")
    doc = yaml.safe_load((tmp_path / "left.yaml").read_text())
    assert doc["image_width"] == 640 and doc["image_height"] == 480
    assert isinstance(doc["image_width"], int) and doc["camera_name"] == "left"
    assert doc["distortion_model"] == "plumb_bob"
    for key, (rows, cols) in {
        "camera_matrix": (3, 3),
        "distortion_coefficients": (1, 5),
        "rectification_matrix": (3, 3),
        "projection_matrix": (3, 4),
    }.items():
        m = doc[key]
        assert (m["rows"], m["cols"]) == (rows, cols), key
        assert len(m["data"]) == rows * cols and all(isinstance(x, float) for x in m["data"]), key
    np.testing.assert_array_equal(np.reshape(doc["camera_matrix"]["data"], (3, 3)), cam.K)
    np.testing.assert_array_equal(doc["distortion_coefficients"]["data"], cam.dist)


def test_ros_R_and_P_survive(tmp_path: Path) -> None:
    R = stereorig.rodrigues_to_matrix([0.01, 0.02, -0.01])
    P = np.array([[500.0, 0, 320, -500 * 0.12], [0, 500, 240, 0], [0, 0, 1, 0]])
    cam = stereorig.CameraModel(make_cameras()["plumb_bob"].K, [0.1, 0.01, 0, 0, 0], size=(640, 480), R=R, P=P)
    stereorig.save_camera(cam, tmp_path / "right.yaml", format="ros")
    back = stereorig.load_camera(tmp_path / "right.yaml")
    np.testing.assert_array_equal(back.R, R)
    np.testing.assert_array_equal(back.P, P)


def test_debian_opencv_doc_files_load(opencv_data: Path) -> None:
    cam = stereorig.load_camera(opencv_data / "left_intrinsics.yml")
    assert cam.model == "plumb_bob" and cam.size == (640, 480)
    assert 500 < cam.K[0, 0] < 560 and 300 < cam.K[0, 2] < 360
    text = (opencv_data / "left_intrinsics.yml").read_text()
    assert "camera_matrix" in text


def test_stereo_calibration_round_trip(tmp_path: Path) -> None:
    cams = make_cameras()
    calib = stereorig.Calibration()
    calib.cameras = [cams["plumb_bob"], cams["rational_polynomial"]]
    calib.cam_from_prev = [stereorig.Rigid3.from_rvec([0.001, -0.02, 0.003], [-0.12, 0.001, 0.002])]
    for fmt, name in (("opencv", "stereo.yml"), ("kalibr", "camchain.yaml")):
        if fmt == "kalibr":
            calib.cameras = [cams["equidistant"], cams["equidistant"]]
        stereorig.save_calibration(calib, tmp_path / name, format=fmt)
        back = stereorig.load_calibration(tmp_path / name)
        assert len(back.cameras) == 2 and back.format == fmt
        for a, b in zip(back.cameras, calib.cameras):
            np.testing.assert_array_equal(a.params, b.params)
        np.testing.assert_array_equal(back.cam_from_prev[0].R, calib.cam_from_prev[0].R)
        np.testing.assert_array_equal(back.cam_from_prev[0].t, calib.cam_from_prev[0].t)
    with pytest.raises(stereorig.FormatError):
        stereorig.save_calibration(calib, tmp_path / "two.yaml", format="ros")


VALID_ROS = """image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0.001, 0.002, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [500.0, 0.0, 320.0, 0.0, 0.0, 500.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]
"""


@pytest.mark.parametrize(
    "mutate, key",
    [
        (
            lambda s: s.replace("data: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0]", "data: [500.0, 0.0]"),
            "camera_matrix",
        ),
        (lambda s: s.replace("distortion_model: plumb_bob", "distortion_model: kb8"), "distortion_model"),
        (lambda s: s.replace("data: [0.1, -0.2", "data: [.nan, -0.2"), "distortion_coefficients"),
        (lambda s: s.replace("image_width: 640", "image_width: wide"), "image_width"),
        (lambda s: s.replace("image_width: 640\n", ""), "image_width"),
        (lambda s: s.replace("  rows: 1\n  cols: 5", "  rows: 1\n  cols: 4"), "distortion_coefficients"),
        (lambda s: s[: len(s) // 3], "distortion_coefficients"),  # cut short: a required key is gone
    ],
)
def test_malformed_ros_names_file_and_key(tmp_path: Path, mutate, key: str) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "broken.yaml"
    path.write_text(mutate(VALID_ROS))
    with pytest.raises(stereorig.FormatError) as info:
        stereorig.load_camera(path)
    assert "broken.yaml" in str(info.value) and key in str(info.value)


def test_missing_and_empty_files(tmp_path: Path) -> None:
    with pytest.raises(stereorig.FormatError, match="nothing_here.yaml"):
        stereorig.load_camera(tmp_path / "nothing_here.yaml")
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(stereorig.FormatError, match="empty.yaml"):
        stereorig.load_camera(tmp_path / "empty.yaml")
    with pytest.raises(TypeError, match="path"):
        stereorig.load_camera(42)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="format"):
        stereorig.save_camera(make_cameras()["pinhole"], tmp_path / "x.yaml", format="json")


def seeds(tmp_path_factory: pytest.TempPathFactory) -> list[bytes]:
    d = tmp_path_factory.mktemp("seeds")
    out = [VALID_ROS.encode()]
    cams = make_cameras()
    for fmt, name in (("opencv", "c.yml"), ("opencv", "c.xml"), ("kalibr", "k.yaml")):
        stereorig.save_camera(cams["equidistant"], d / name, format=fmt)
        out.append((d / name).read_bytes())
    return out


@pytest.fixture(scope="module")
def seed_files(tmp_path_factory: pytest.TempPathFactory) -> list[bytes]:
    return seeds(tmp_path_factory)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_loaders_never_crash(tmp_path: Path, seed_files: list[bytes], data: st.DataObject) -> None:
    """Mutated valid files and random bytes: a camera or a FormatError, nothing else, never a crash."""
    seed = data.draw(st.sampled_from(seed_files))
    kind = data.draw(st.sampled_from(["flip", "cut", "insert", "random"]))
    b = bytearray(seed)
    if kind == "random":
        b = bytearray(data.draw(st.binary(max_size=400)))
    elif kind == "cut":
        b = b[: data.draw(st.integers(0, len(b)))]
    else:
        for _ in range(data.draw(st.integers(1, 8))):
            i = data.draw(st.integers(0, len(b) - 1))
            c = data.draw(st.sampled_from(list(b"[]{}:-,.\n 0123456789eE!%<>/\"'&*#|\x00\xff")))
            if kind == "flip":
                b[i] = c
            else:
                b.insert(i, c)
    path = tmp_path / "fuzz.yaml"
    path.write_bytes(bytes(b))
    try:
        cam = stereorig.load_camera(path)
    except stereorig.FormatError:
        return
    assert isinstance(cam, stereorig.CameraModel) and np.isfinite(cam.params).all()


def test_deep_nesting_is_rejected_not_a_stack_overflow(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text("camera_matrix: " + "[" * 100_000)
    with pytest.raises(stereorig.FormatError):
        stereorig.load_camera(path)
    assert os.path.exists(path)
