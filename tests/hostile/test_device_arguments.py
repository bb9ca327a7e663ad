"""Device arguments: one clear error naming the argument and its range, numpy numbers accepted."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import stereorig
from recording_files import write_depth_recording


@pytest.fixture
def recording(tmp_path: Path) -> Path:
    return write_depth_recording(tmp_path, sets=4)


@pytest.mark.parametrize(
    "kwargs,error,match",
    [
        ({"queue_size": -1}, ValueError, r"queue_size: expected 1 to 100000, got -1"),
        ({"queue_size": 2**70}, ValueError, "queue_size: expected 1 to 100000"),
        ({"queue_size": "4"}, TypeError, "queue_size: expected an integer, got str"),
        ({"queue_size": 2.5}, TypeError, "queue_size: expected an integer, got float"),
    ],
)
def test_start_arguments(recording: Path, kwargs: dict, error: type, match: str) -> None:
    with stereorig.open(f"playback://{recording}", speed=0) as device:
        with pytest.raises(error, match=match):
            device.start(**kwargs)
        device.start()  # still usable after the refusal
        assert device.read(timeout=5.0) is not None


@pytest.mark.parametrize(
    "timeout,error,match",
    [("1", TypeError, "timeout: expected a number of seconds, got str"), (None, TypeError, "timeout"),
     (True, TypeError, "timeout"), (-1.0, ValueError, "timeout"), (float("nan"), ValueError, "timeout")],
)  # fmt: skip
def test_read_timeouts(recording: Path, timeout: object, error: type, match: str) -> None:
    with stereorig.open(f"playback://{recording}", speed=0) as device:
        device.start()
        with pytest.raises(error, match=match):
            device.read(timeout=timeout)  # type: ignore[arg-type]
        assert device.read(timeout=5.0) is not None  # still usable after the refusal


def test_numpy_numbers_are_accepted(recording: Path) -> None:
    with stereorig.open(f"playback://{recording}", speed=0) as device:
        device.start(queue_size=np.int64(4))
        frames = device.read(timeout=np.float32(5.0))
        assert int(frames.depth.data[0, 0]) == 1000
