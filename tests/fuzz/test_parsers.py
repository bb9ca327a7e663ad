"""Fuzzing every parser that reads a file from outside: camera files (ROS, OpenCV YAML/XML, Kalibr), a recording's
frames.csv, PFM images, PLY clouds and ROS image messages.

Inputs are the seed files in tests/fuzz/corpus/ mutated by hypothesis (bytes flipped, cut, repeated, numbers
made huge, NaN or negative). Every call must return or raise one of the library's typed errors (ValueError,
TypeError, OSError and their stereorig subclasses) within the time limit: anything else (KeyError, IndexError,
UnicodeDecodeError, a crash, a hang) is a finding. ``make test`` runs a short, time-boxed pass
(STEREORIG_FUZZ_EXAMPLES, default 150 per parser); ``make fuzz`` a long one.
"""

from __future__ import annotations

import faulthandler
import os
import types
from pathlib import Path
from typing import Callable, Iterator

import numpy as np
import pytest

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stereorig
import stereorig.pointcloud
from stereorig.ros.conversions import image_to_numpy

CORPUS = Path(__file__).parent / "corpus"
EXAMPLES = int(os.environ.get("STEREORIG_FUZZ_EXAMPLES", "150"))
TYPED = (ValueError, TypeError, OSError)
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,  # the hang guard below is per example and kills the worker instead
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=os.environ.get("STEREORIG_FUZZ_RANDOM") is None,  # make test: the same cases every run
)

NASTY = [
    b"nan",
    b"-1",
    b"0",
    b"1e308",
    b"-1e308",
    b"99999999999999999999",
    b"inf",
    b"",
    b"\x00",
    b"\xff\xfe",
    b"[",
    b"{",
]


def seeds(kind: str) -> list[bytes]:
    files = sorted((CORPUS / kind).iterdir())
    assert files, f"no seed files in {CORPUS / kind}"
    return [f.read_bytes() for f in files]


@st.composite
def mutated(draw: st.DrawFn, kind: str) -> bytes:
    data = bytearray(draw(st.sampled_from(seeds(kind))))
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "cut", "insert", "repeat", "number", "delete"]))
        i = draw(st.integers(0, max(0, len(data) - 1)))
        if op == "flip" and data:
            data[i] ^= 1 << draw(st.integers(0, 7))
        elif op == "cut":
            del data[i:]
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "repeat":
            j = draw(st.integers(i, min(len(data), i + 64)))
            data[i:i] = data[i:j] * draw(st.integers(1, 4))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 16))]
        else:  # a number replaced by a nasty token
            digits = [k for k, c in enumerate(data) if chr(c).isdigit()]
            if digits:
                k = draw(st.sampled_from(digits))
                data[k : k + 1] = draw(st.sampled_from(NASTY))
    return bytes(data)


@pytest.fixture(autouse=True)
def hang_guard() -> Iterator[None]:
    # A parser that never returns ends the worker with a traceback (a hang is a finding, not a stuck suite).
    faulthandler.dump_traceback_later(120, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


def expect_typed(call: Callable[[], object]) -> None:
    try:
        call()
    except TYPED:
        pass


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".xml"])
@FUZZ
@given(data=mutated("camera"))
def test_camera_files(tmp_path: Path, suffix: str, data: bytes) -> None:
    path = tmp_path / f"cam{suffix}"
    path.write_bytes(data)
    expect_typed(lambda: stereorig.load_calibration(path))
    expect_typed(lambda: stereorig.load_camera(path))


@FUZZ
@given(data=mutated("recording"))
def test_recording_index(tmp_path: Path, data: bytes) -> None:
    directory = tmp_path / "rec"
    for stream in ("depth", "color", "color_1"):
        (directory / stream).mkdir(parents=True, exist_ok=True)
        for k in range(3):
            (directory / stream / f"{k:06d}.png").write_bytes(b"")
    (directory / "frames.csv").write_bytes(data)
    expect_typed(lambda: stereorig._core.read_recording_index(str(directory)))


@FUZZ
@given(data=mutated("pfm"))
def test_pfm_images(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "d.pfm"
    path.write_bytes(data)
    expect_typed(lambda: stereorig.imread(path))


@FUZZ
@given(data=mutated("ply"))
def test_ply_clouds(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "c.ply"
    path.write_bytes(data)
    expect_typed(lambda: stereorig.pointcloud.read_ply(path))


@FUZZ
@given(
    height=st.integers(-2, 70000),
    width=st.integers(-2, 70000),
    step=st.integers(-2, 300000),
    encoding=st.sampled_from(["mono8", "mono16", "rgb8", "bgr8", "bayer_rggb8", "16UC1", "32FC1", "yuv422", "x"]),
    bigendian=st.integers(0, 2),
    size=st.integers(0, 4096),
)
def test_ros_image_messages(height: int, width: int, step: int, encoding: str, bigendian: int, size: int) -> None:
    msg = types.SimpleNamespace(
        height=height, width=width, step=step, encoding=encoding, is_bigendian=bigendian, data=bytes(size)
    )
    expect_typed(lambda: image_to_numpy(msg))


def test_the_seed_files_parse() -> None:
    # The corpus itself must be valid: a mutation of garbage would test nothing.
    for name in sorted((CORPUS / "camera").iterdir()):
        assert stereorig.load_camera(name).size == (640, 480)
    for name in sorted((CORPUS / "pfm").iterdir()):
        assert stereorig.imread(name).dtype == np.float32
    assert len(stereorig.pointcloud.read_ply(CORPUS / "ply" / "points.ply")) == 5
