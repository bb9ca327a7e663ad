from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import stereorig

OPENCV_DATA = Path("/usr/share/doc/opencv-doc/examples/data")


@pytest.fixture(scope="session")
def opencv_data() -> Path:
    # Installed by `make deps` (Debian's opencv-doc); its absence is a broken setup, not a skip.
    assert (OPENCV_DATA / "left_intrinsics.yml").exists(), "Debian opencv-doc is missing: run `make deps`"
    return OPENCV_DATA


@pytest.fixture(scope="session")
def left_camera(opencv_data: Path) -> stereorig.CameraModel:
    return stereorig.load_camera(opencv_data / "left_intrinsics.yml")


def make_cameras() -> dict[str, stereorig.CameraModel]:
    K = np.array([[532.8, 0, 342.5], [0, 532.9, 233.9], [0, 0, 1.0]])
    return {
        "pinhole": stereorig.CameraModel(K, size=(640, 480), model="pinhole"),
        "plumb_bob": stereorig.CameraModel(K, [-0.281, 0.0253, 0.0012, -0.00013, 0.16], size=(640, 480)),
        "rational_polynomial": stereorig.CameraModel(
            K, [0.3, -0.1, 0.001, -0.0005, 0.02, 0.6, -0.05, 0.04], size=(640, 480), model="rational_polynomial"
        ),
        "equidistant": stereorig.CameraModel(
            np.array([[290.0, 0, 320.5], [0, 291.0, 240.2], [0, 0, 1]]),
            [0.02, -0.005, 0.001, -0.0002],
            size=(640, 480),
            model="equidistant",
        ),
    }


@pytest.fixture(params=["pinhole", "plumb_bob", "rational_polynomial", "equidistant"])
def camera(request: pytest.FixtureRequest) -> stereorig.CameraModel:
    return make_cameras()[request.param]


# tests/hardware needs a real camera: `make test-hardware` runs it; `make test` does not collect it.
collect_ignore = ["hardware", "test_v4l2.py"]
