"""Checks on a REAL camera: run `make test-hardware` with an Xtion / PrimeSense / Carmine or a Kinect v1
plugged in. Not part of `make test` (the CI machine has no cameras); there, the same backends are tested
through the real driver stacks with Debian's Dummy driver, our OpenNI2 virtual camera and fakenect.

Every present device is checked: it opens, streams depth and colour at its default modes for two seconds
without drops, timestamps advance at the nominal rate, depth has plausible values, registration and the
intrinsics work, and it can be closed and opened again. With no device plugged in, the run fails (you asked
to test hardware)."""

from __future__ import annotations

import time

import numpy as np
import pytest

import stereorig

DEVICES = [d for d in stereorig.list_devices() if d.backend in ("openni2", "freenect")]


def test_a_camera_is_plugged_in() -> None:
    assert DEVICES, "no OpenNI2 or Kinect device found: plug one in (and check its udev permissions)"


@pytest.mark.parametrize("info", DEVICES, ids=[d.uri for d in DEVICES])
def test_streams_depth_and_colour(info: stereorig.DeviceInfo) -> None:
    with stereorig.open(info.uri) as cam:
        cam.start(["depth", "color"])
        fps = cam.active_modes["depth"].fps
        sets = []
        start = time.monotonic()
        while time.monotonic() - start < 2.0:
            sets.append(cam.read(timeout=2.0))
        assert cam.stats.dropped == 0
        assert [s.index for s in sets] == list(range(sets[0].index, sets[0].index + len(sets)))
        assert len(sets) >= 0.8 * 2.0 * fps
        stamps = np.array([s.depth.timestamp for s in sets])
        period = np.median(np.diff(stamps))
        assert period == pytest.approx(1.0 / fps, rel=0.05)  # the device clock runs at the nominal rate
        depth = sets[-1].depth.data
        measured = depth[depth > 0]
        assert measured.size > 0.2 * depth.size, "less than 20% of the depth image has a measurement"
        assert 300 < np.median(measured) < 10000  # millimetres, within the sensors' range
        K = cam.intrinsics("depth")
        assert 400 < K.K[0, 0] * 640 / K.size[0] < 700  # VGA-equivalent focal length of these sensors


@pytest.mark.parametrize("info", DEVICES, ids=[d.uri for d in DEVICES])
def test_registration_and_reopen(info: stereorig.DeviceInfo) -> None:
    with stereorig.open(info.uri) as cam:
        cam.start(["depth", "color"], registration=True)
        fs = cam.read(timeout=3.0)
        assert fs.depth.data.shape[:2] == fs.color.data.shape[:2]
    with stereorig.open(info.uri) as cam:
        cam.start(["depth"])
        assert cam.read(timeout=3.0) is not None
