"""``stereorig calibrate --bag`` and ``stereo-calibrate --bag``: a calibration from a bag equals the one from the
same images as files.

The bags are written with rosbag's Python API (no master needed) from opencv-doc's 9x6 chessboard pairs: every
view is recorded three times (a board held still: the first frame exact, the next two with +-1 grey level of
noise, which moves the corners by a fraction of a pixel), at 15 frames/s, the right camera 3 ms after the left,
plus one left frame that has no right partner. View selection must keep exactly the first frame of every view,
so the calibration sees the very pixels the file-based one reads, in the same order: the same corners, the
same deterministic solver, hence the same numbers. They are compared to 1e-9 relative, which leaves room only
for a different floating-point summation order and fails on any change of a corner (those move the results by
1e-6 and more).
"""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import rosbag
import rospy
from std_msgs.msg import String

import stereorig
from stereorig.cli.main import main
from stereorig.ros import numpy_to_image

DATA = "/usr/share/doc/opencv-doc/examples/data"
BOARD = ["--size", "9x6", "--square", "0.025"]
LEFT, RIGHT = "/rig/left/image_raw", "/rig/right/image_raw"
PERIOD_NS = 1_000_000_000 // 15
SKEW_NS = 3_000_000
REPEATS = 3
START_NS = 1_700_000_000 * 1_000_000_000
RTOL = 1e-9


def images(side: str) -> list[str]:
    left = sorted(glob.glob(f"{DATA}/left[0-9][0-9].jpg"))
    return left if side == "left" else [p.replace("left", "right") for p in left]


def noisy(image: npt.NDArray[np.uint8], seed: int) -> npt.NDArray[np.uint8]:
    noise = np.random.default_rng(seed).integers(-1, 2, image.shape)
    return np.clip(image.astype(np.int16) + noise, 0, 255).astype(np.uint8)


def encode(grey: npt.NDArray[np.uint8], encoding: str) -> tuple[npt.NDArray[Any], str]:
    """The frame as a camera would publish it; mono8, rgb8 and mono16 hold exactly the grey picture."""
    if encoding == "rgb8":
        return np.repeat(grey[..., None], 3, axis=2), encoding
    if encoding == "mono16":  # a 12-bit sensor: the reader's used-bits shift (4) gives the picture back
        return grey.astype(np.uint16) << 4, encoding
    if encoding == "bayer_rggb8":  # a grey scene seen through an RGGB mosaic: every site sees the grey level
        return grey.copy(), encoding
    return grey, "mono8"


def message(image: npt.NDArray[Any], encoding: str, stamp_ns: int) -> Any:
    msg = numpy_to_image(image, encoding)
    msg.header.stamp = rospy.Time(0, stamp_ns)
    msg.header.frame_id = "cam"
    return msg


def write_bag(path: Path, topics: dict[str, tuple[list[str], str, int]], extra_left: bool = False) -> None:
    """``topics``: topic -> (image files, encoding, stamp offset ns); every file recorded REPEATS times."""
    with rosbag.Bag(str(path), "w") as bag:
        for topic, (files, encoding, offset) in topics.items():
            for k, file in enumerate(files):
                grey = stereorig.imread(file, "gray")
                for r in range(REPEATS):
                    frame = grey if r == 0 else noisy(grey, 100 * k + r)
                    stamp = START_NS + (REPEATS * k + r) * PERIOD_NS + offset
                    image, enc = encode(frame, encoding)
                    bag.write(topic, message(image, enc, stamp), t=rospy.Time(0, stamp))
        bag.write("/rig/status", String(data="recording"), t=rospy.Time(0, START_NS))  # not an image topic
        if extra_left:  # half a period after the last left frame: no right frame is within any sane skew
            stamp = START_NS + REPEATS * len(images("left")) * PERIOD_NS + PERIOD_NS // 2
            grey = stereorig.imread(images("left")[0], "gray")
            bag.write(LEFT, message(grey, "mono8", stamp), t=rospy.Time(0, stamp))


def run_cli(capsys: pytest.CaptureFixture[str], *args: object) -> tuple[int, str, str]:
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.fixture(scope="module")
def file_calibration(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("files")
    status = main(["calibrate", *BOARD, *images("left"), "-o", str(out / "cam.yaml"), "--report", str(out / "r.json")])
    assert status == 0
    return out


def assert_same_camera(a: stereorig.CameraModel, b: stereorig.CameraModel) -> None:
    for field in ("K", "dist", "R", "P"):
        assert np.allclose(getattr(a, field), getattr(b, field), rtol=RTOL, atol=0.0), field


@pytest.mark.parametrize("encoding", ["mono8", "rgb8", "mono16"])
def test_calibration_from_a_bag_equals_calibration_from_the_files(
    file_calibration: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], encoding: str
) -> None:
    bag = tmp_path / "cam.bag"
    write_bag(bag, {LEFT: (images("left"), encoding, 0)})
    status, out, err = run_cli(
        capsys,
        "calibrate",
        *BOARD,
        "--bag",
        bag,
        "--topic",
        LEFT,
        "-o",
        tmp_path / "cam.yaml",
        "--report",
        tmp_path / "r.json",
    )
    assert status == 0, err
    views = len(images("left"))
    assert f"{REPEATS * views} frames: {views} views kept, {(REPEATS - 1) * views} within 10 px" in out
    assert_same_camera(
        stereorig.load_camera(tmp_path / "cam.yaml"), stereorig.load_camera(file_calibration / "cam.yaml")
    )
    ours, theirs = (json.loads((d / "r.json").read_text()) for d in (tmp_path, file_calibration))
    assert ours["rms"] == pytest.approx(theirs["rms"], rel=RTOL)
    assert np.allclose(list(ours["per_view_rms"].values()), list(theirs["per_view_rms"].values()), rtol=RTOL)
    # The views are named by topic and stamp: the first frame of each group of repeats.
    expected = [
        f"{LEFT}@{(START_NS + REPEATS * k * PERIOD_NS) // 10**9}.{(START_NS + REPEATS * k * PERIOD_NS) % 10**9:09d}"
        for k in range(views)
    ]
    assert list(ours["per_view_rms"]) == expected


def test_bayer_bag_calibrates_like_the_files(
    file_calibration: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Demosaicing blurs a grey mosaic a little, so the corners (and numbers) are close to, not equal to, the files'.
    bag = tmp_path / "bayer.bag"
    write_bag(bag, {LEFT: (images("left"), "bayer_rggb8", 0)})
    status, out, err = run_cli(capsys, "calibrate", *BOARD, "--bag", bag, "--topic", LEFT, "-o", tmp_path / "c.yaml")
    assert status == 0, err
    ours, theirs = stereorig.load_camera(tmp_path / "c.yaml"), stereorig.load_camera(file_calibration / "cam.yaml")
    assert np.allclose(ours.K, theirs.K, rtol=0.01) and not np.allclose(ours.K, theirs.K, rtol=RTOL, atol=0.0)


def test_every_and_min_motion_choose_the_frames(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "cam.bag"
    write_bag(bag, {LEFT: (images("left")[:4], "mono8", 0)})
    status, out, err = run_cli(
        capsys,
        "calibrate",
        *BOARD,
        "--bag",
        bag,
        "--topic",
        LEFT,
        "--min-motion",
        "0",
        "-o",
        tmp_path / "a.yaml",
        "--report",
        tmp_path / "a.json",
    )
    assert status == 0, err
    assert "12 frames: 12 views kept, 0 within 0 px" in out  # 0: every frame with the board
    status, out, err = run_cli(
        capsys, "calibrate", *BOARD, "--bag", bag, "--topic", LEFT, "--every", "3", "-o", tmp_path / "b.yaml"
    )
    assert status == 0, err
    assert "4 frames: 4 views kept, 0 within 10 px" in out  # every 3rd frame: the first of each view
    # A threshold above the distance between two of the views drops the later one too.
    status, out, err = run_cli(
        capsys, "calibrate", *BOARD, "--bag", bag, "--topic", LEFT, "--min-motion", "1000", "-o", tmp_path / "c.yaml"
    )
    assert status == 1 and "1 views kept" in out and "at least 3" in err


def test_stereo_calibration_from_a_bag_equals_calibration_from_the_files(tmp_path: Path) -> None:
    bag = tmp_path / "rig.bag"
    # The right camera publishes rgb8, 3 ms late; one left frame has no partner.
    write_bag(bag, {LEFT: (images("left"), "mono8", 0), RIGHT: (images("right"), "rgb8", SKEW_NS)}, extra_left=True)
    # A separate process from the venv's Python without ROS on its path: the CLI finds Debian's rosbag itself.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    command = [sys.executable, "-m", "stereorig", "stereo-calibrate", *BOARD]
    from_bag = subprocess.run(
        [*command, "--bag", str(bag), "--left-topic", LEFT, "--right-topic", RIGHT, "-o", str(tmp_path / "bag")],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert from_bag.returncode == 0, from_bag.stderr
    views = len(images("left"))
    assert f"{REPEATS * views} pairs, skew median 3.000 ms, max 3.000 ms; unpaired: 1 left, 0 right" in from_bag.stdout
    assert f"{REPEATS * views} frames: {views} views kept" in from_bag.stdout
    from_files = subprocess.run(
        [*command, "--left", *images("left"), "--right", *images("right"), "-o", str(tmp_path / "files")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert from_files.returncode == 0, from_files.stderr
    for name in ("left.yaml", "right.yaml"):
        assert_same_camera(
            stereorig.load_camera(tmp_path / "bag" / name), stereorig.load_camera(tmp_path / "files" / name)
        )
    ours, theirs = (json.loads((tmp_path / d / "report.json").read_text()) for d in ("bag", "files"))
    for key in ("rms", "rms_left", "rms_right", "baseline_m", "baseline_std_m"):
        assert ours[key] == pytest.approx(theirs[key], rel=RTOL), key
    assert np.allclose(ours["T"], theirs["T"], rtol=RTOL) and np.allclose(ours["R"], theirs["R"], rtol=RTOL, atol=1e-15)
    assert np.allclose(list(ours["per_pair_rms"].values()), list(theirs["per_pair_rms"].values()), rtol=RTOL)
    for key in ("rms", "max"):
        assert ours["rectified_vertical_error_px"][key] == pytest.approx(
            theirs["rectified_vertical_error_px"][key], rel=RTOL
        )
    first = next(iter(ours["per_pair_rms"]))
    assert first.startswith(f"{LEFT}@") and f"|{RIGHT}@" in first


@pytest.fixture(scope="module")
def rig_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    bag = tmp_path_factory.mktemp("bags") / "rig.bag"
    write_bag(bag, {LEFT: (images("left")[:4], "mono8", 0), RIGHT: (images("right")[:4], "mono8", SKEW_NS)})
    return bag


def test_a_missing_topic_names_the_bag_topics(
    rig_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, _, err = run_cli(
        capsys, "calibrate", *BOARD, "--bag", rig_bag, "--topic", "/cam/image_raw", "-o", tmp_path / "c.yaml"
    )
    assert status == 1 and len(err.splitlines()) == 1
    assert f"--topic: {rig_bag}: no topic '/cam/image_raw'" in err
    assert f"{LEFT} (sensor_msgs/Image, 12 messages), {RIGHT} (sensor_msgs/Image, 12 messages)" in err
    status, _, err = run_cli(
        capsys,
        "stereo-calibrate",
        *BOARD,
        "--bag",
        rig_bag,
        "--left-topic",
        LEFT,
        "--right-topic",
        "/rig/status",
        "-o",
        tmp_path / "rig",
    )
    assert (
        status == 1
        and f"--right-topic: {rig_bag}: topic '/rig/status'" in err
        and "holds std_msgs/String, expected sensor_msgs/Image" in err
    )
    status, _, err = run_cli(capsys, "calibrate", *BOARD, "--bag", rig_bag, "-o", tmp_path / "c.yaml")
    assert status == 2 and "--topic" in err
    status, _, err = run_cli(
        capsys, "calibrate", *BOARD, "--bag", tmp_path / "none.bag", "--topic", LEFT, "-o", tmp_path / "c.yaml"
    )
    assert status == 1 and "none.bag: no such file" in err
    assert not (tmp_path / "c.yaml").exists()


def test_no_pair_within_the_skew_is_a_clear_error(
    rig_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, err = run_cli(
        capsys,
        "stereo-calibrate",
        *BOARD,
        "--bag",
        rig_bag,
        "--left-topic",
        LEFT,
        "--right-topic",
        RIGHT,
        "--max-skew",
        "0.002",
        "-o",
        tmp_path / "rig",
    )
    assert status == 1 and len(err.splitlines()) == 1
    assert "--max-skew: no frame of /rig/left/image_raw (12) has one of /rig/right/image_raw (12) within 2 ms" in err
    assert "the closest are 3.000 ms apart" in err
    assert "0 pairs" in out and "unpaired: 12 left, 12 right" in out
    assert not (tmp_path / "rig").exists()


def test_pairing_is_mutual_nearest_within_the_skew() -> None:
    from stereorig.ros.pairing import pair_by_stamp

    ms = 1_000_000
    left = [0, 100 * ms, 200 * ms, 300 * ms, 300 * ms]  # the last one repeated: one frame
    # The right camera lost its 100 ms frame and has two near 200 ms: only the nearer one pairs, and the loss
    # does not shift the frames after it onto the wrong partners.
    right = [2 * ms, 196 * ms, 203 * ms, 301 * ms, 500 * ms]
    pairing = pair_by_stamp(left, right, 0.005)
    assert pairing.pairs == [(0, 2 * ms), (200 * ms, 203 * ms), (300 * ms, 301 * ms)]
    assert pairing.unpaired_left == [100 * ms] and pairing.unpaired_right == [196 * ms, 500 * ms]
    assert pairing.summary() == "3 pairs, skew median 2.000 ms, max 3.000 ms; unpaired: 1 left, 2 right"
    assert pair_by_stamp(left, right, 0.0).pairs == []
    with pytest.raises(ValueError, match="max_skew"):
        pair_by_stamp(left, right, -1.0)
