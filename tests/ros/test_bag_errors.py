"""Bags that are not what they seem: every failure is one line that names the bag, and the topic and the frame
when one is at fault (cut files, damaged messages, unreadable encodings, files that are no bag at all)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rosbag
import rospy

from stereorig.cli.main import main
from stereorig.ros import numpy_to_image

TOPIC = "/cam/image_raw"
BOARD = ["--size", "9x6", "--square", "0.025"]
START_NS = 1_700_000_000 * 1_000_000_000


def image_message(k: int, encoding: str = "mono8", shape: tuple[int, ...] = (48, 64)) -> Any:
    msg = numpy_to_image(np.full(shape, 10 * k, np.uint8), "mono8")
    msg.encoding = encoding
    msg.header.stamp = rospy.Time(0, START_NS + k * 66_000_000)
    return msg


def write(path: Path, messages: list[Any]) -> Path:
    with rosbag.Bag(str(path), "w", chunk_threshold=64 * 1024) as bag:
        for msg in messages:
            bag.write(TOPIC, msg, t=msg.header.stamp)
    return path


def calibrate(capsys: pytest.CaptureFixture[str], bag: Path, out: Path) -> tuple[int, str]:
    status = main(["calibrate", *BOARD, "--bag", str(bag), "--topic", TOPIC, "-o", str(out / "c.yaml")])
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert not (out / "c.yaml").exists()
    return status, err


def test_a_cut_bag_names_the_file_and_the_way_to_recover(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = write(tmp_path / "cut.bag", [image_message(k, shape=(480, 640)) for k in range(8)])
    data = bag.read_bytes()
    bag.write_bytes(data[: len(data) * 3 // 5])  # the index at the end is gone, and part of the chunks
    status, err = calibrate(capsys, bag, tmp_path)
    assert status == 1 and str(bag) in err and "reindex" in err, err


@pytest.mark.parametrize("content", [b"", b"\x89PNG\r\n\x1a\n" + bytes(200), b"#ROSBAG V2.0\n" + bytes(100)])
def test_a_file_that_is_no_bag_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes) -> None:
    bag = tmp_path / "not.bag"
    bag.write_bytes(content)
    status, err = calibrate(capsys, bag, tmp_path)
    assert status == 1 and f"{bag}: not a readable ROS 1 bag" in err, err


def test_a_damaged_message_names_file_topic_and_frame(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = image_message(1)
    bad.data = bytes(bad.data)[:100]  # step x height says 3072 bytes
    bag = write(tmp_path / "damaged.bag", [image_message(0), bad, image_message(2)])
    status, err = calibrate(capsys, bag, tmp_path)
    assert status == 1 and f"{bag}: topic {TOPIC}: frame {TOPIC}@1700000000.066000000" in err, err


def test_an_unreadable_encoding_names_file_topic_and_frame(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = write(tmp_path / "float.bag", [image_message(0, "32FC1", (48, 16))])
    status, err = calibrate(capsys, bag, tmp_path)
    assert status == 1 and f"{bag}: topic {TOPIC}: frame {TOPIC}@1700000000.000000000" in err, err
    assert "encoding '32FC1'" in err
