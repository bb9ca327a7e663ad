"""stereorig-ros-undistort against Debian's image_proc, both fed the same real chessboard frames."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
import numpy.typing as npt
import pytest
import rospy
from sensor_msgs.msg import CameraInfo, Image

import stereorig
from stereorig.ros import camera_model_to_camera_info, numpy_to_image

from .ros_paths import IMAGE_PROC, RECEIVE_TIMEOUT, START_TIMEOUT
from .ros_rig import Collector, wait_for_connections

BORDER = 4  # px left out of the comparison at the image edges
OURS = "/ours"
THEIRS = "/cam"  # image_proc's namespace; our node reads its inputs through remapping


def decode(msg: Image) -> npt.NDArray[Any]:
    """Independent of stereorig.ros: bytes -> array by hand."""
    dtype = {"mono8": np.uint8, "rgb8": np.uint8, "bgr8": np.uint8, "mono16": np.uint16}[msg.encoding]
    channels = 3 if msg.encoding in ("rgb8", "bgr8") else 1
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
    pixels = rows[:, : msg.width * channels * np.dtype(dtype).itemsize].copy().view(dtype)
    return (
        pixels.reshape(msg.height, msg.width, channels).squeeze(axis=2)
        if channels == 1
        else pixels.reshape(msg.height, msg.width, 3)
    )


class Rig:
    def __init__(self) -> None:
        self.collector = Collector()
        self.subscribers = [
            self.collector.subscribe(f"{THEIRS}/image_rect_color", Image),
            self.collector.subscribe(f"{THEIRS}/image_rect", Image),
            self.collector.subscribe(f"{OURS}/image_rect", Image),
            self.collector.subscribe(f"{OURS}/image_rect_gray", Image),
            self.collector.subscribe(f"{OURS}/camera_info_rect", CameraInfo),
        ]
        self.image_pub = rospy.Publisher(f"{THEIRS}/image_raw", Image, queue_size=20)
        self.info_pub = rospy.Publisher(f"{THEIRS}/camera_info", CameraInfo, queue_size=20)
        self.next_stamp = 1000

    def send(
        self,
        images: list[npt.NDArray[Any]],
        encoding: str,
        camera: stereorig.CameraModel,
        timeout: float = RECEIVE_TIMEOUT,
        topics: Optional[list[str]] = None,
    ) -> list[Any]:
        stamps = []
        for image in images:
            self.next_stamp += 1
            stamp = rospy.Time(self.next_stamp, 123456789)
            info = camera_model_to_camera_info(camera, frame_id="cam_optical", stamp=stamp)
            msg = numpy_to_image(image, encoding, header=info.header)
            self.info_pub.publish(info)
            self.image_pub.publish(msg)
            stamps.append(stamp)
            time.sleep(0.15)  # both consumers keep up: nothing falls out of a synchronizer queue
        self.collector.wait(stamps, timeout, topics)
        return stamps

    def ours(self, topic: str, stamp: Any) -> Any:
        return self.collector.messages[f"{OURS}/{topic}"][stamp]

    def theirs(self, topic: str, stamp: Any) -> Any:
        return self.collector.messages[f"{THEIRS}/{topic}"][stamp]


@pytest.fixture(scope="module")
def rig(ros_node: None, launch: Callable[[list[str], str], Any], camera: stereorig.CameraModel) -> Rig:
    ours = launch(
        [
            sys.executable,
            "-m",
            "stereorig.ros.undistort_node",
            f"image_raw:={THEIRS}/image_raw",
            f"camera_info:={THEIRS}/camera_info",
        ],
        OURS.strip("/"),
    )
    theirs = launch([IMAGE_PROC], THEIRS.strip("/"))
    rig = Rig()
    wait_for_connections(rig.image_pub, 2)  # our node and image_proc (one connection per process)
    wait_for_connections(rig.info_pub, 2)
    # image_proc's nodelets subscribe lazily, one after the other, as their outputs get subscribers: warm up
    # with frames until one comes out everywhere, so that no test frame is lost to that chain.
    deadline = time.monotonic() + START_TIMEOUT
    warm = np.zeros((camera.height, camera.width), np.uint8)
    while True:
        assert ours.poll() is None and theirs.poll() is None, "a node exited: see the logs under pytest's tmp dir"
        try:
            rig.send([warm], "mono8", camera, timeout=1.0)
            return rig
        except AssertionError:
            assert time.monotonic() < deadline, "no frame made it through both nodes"


@pytest.fixture(scope="module")
def chessboards(opencv_data: Path) -> list[npt.NDArray[np.uint8]]:
    return [stereorig.imread(opencv_data / f"left0{i}.jpg") for i in (1, 2, 3)]


@pytest.fixture(scope="module")
def camera(opencv_data: Path) -> stereorig.CameraModel:
    return stereorig.load_camera(opencv_data / "left_intrinsics.yml")


def assert_close(ours: npt.NDArray[Any], theirs: npt.NDArray[Any], level: int = 1) -> None:
    """Equal within ``level`` away from the image border. Both remap with maps rounded to 1/32 px
    (cv::remap's fixed point); where our float maps and image_geometry's double ones round to neighbouring
    steps, a pixel on a sharp edge moves by one step: allowed on at most 0.01 % of the pixels, and only as
    far as two steps along the local gradient can explain."""
    assert ours.shape == theirs.shape and ours.dtype == theirs.dtype
    inner = (slice(BORDER, -BORDER), slice(BORDER, -BORDER))
    a, b = ours.astype(np.int64), theirs.astype(np.int64)
    diff = np.abs(a - b)[inner]
    gradient = np.zeros_like(b)
    for axis in (0, 1):
        step = np.abs(np.diff(b, axis=axis))
        lo = [slice(None)] * b.ndim
        hi = [slice(None)] * b.ndim
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        gradient[tuple(lo)] = np.maximum(gradient[tuple(lo)], step)
        gradient[tuple(hi)] = np.maximum(gradient[tuple(hi)], step)
    off = diff > level
    assert np.count_nonzero(off) <= diff.size // 10000, (
        f"{np.count_nonzero(off)} of {diff.size} values differ by more than {level} (max {diff.max()})"
    )
    excess = diff[off] - level
    assert np.all(excess <= 2 * gradient[inner][off] / 32 + level), (
        f"differences {diff[off]} not explained by a 1/32 px step on gradients {gradient[inner][off]}"
    )


def test_mono8_matches_image_proc(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel
) -> None:
    stamps = rig.send(chessboards, "mono8", camera)
    for stamp, raw in zip(stamps, chessboards):
        rect = rig.ours("image_rect", stamp)
        assert rect.encoding == "mono8" and rect.header.stamp == stamp and rect.header.frame_id == "cam_optical"
        assert_close(decode(rect), decode(rig.theirs("image_rect_color", stamp)))
        assert_close(decode(rig.ours("image_rect_gray", stamp)), decode(rig.theirs("image_rect", stamp)))
        # The comparison can fail: the rectified image really differs from the raw one.
        assert np.abs(decode(rect).astype(int) - raw).mean() > 5


@pytest.mark.parametrize("encoding", ["bgr8", "rgb8"])
def test_colour_matches_image_proc(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel, encoding: str
) -> None:
    # Three different boards as the three channels: a swapped channel or grey weight shows.
    colour = np.stack([chessboards[0], chessboards[1], chessboards[2]], axis=2)
    stamps = rig.send([colour, colour[::-1].copy()], encoding, camera)
    for stamp in stamps:
        rect = rig.ours("image_rect", stamp)
        gray = rig.ours("image_rect_gray", stamp)
        assert rect.encoding == encoding and gray.encoding == "mono8"
        assert rect.header.stamp == stamp and gray.header.stamp == stamp
        assert_close(decode(rect), decode(rig.theirs("image_rect_color", stamp)))
        assert_close(decode(gray), decode(rig.theirs("image_rect", stamp)))


def test_mono16_matches_image_proc(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel
) -> None:
    deep = chessboards[0].astype(np.uint16) * 257
    (stamp,) = rig.send([deep], "mono16", camera)
    for ours, theirs in (("image_rect", "image_rect_color"), ("image_rect_gray", "image_rect")):
        msg = rig.ours(ours, stamp)
        assert msg.encoding == "mono16"
        # The same 1 grey level as 8-bit images, in 16-bit units.
        assert_close(decode(msg), decode(rig.theirs(theirs, stamp)), level=257)


def test_new_camera_info_rebuilds_maps(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel
) -> None:
    K = camera.K
    wider = K.copy()
    wider[0, 0] *= 0.8
    wider[1, 1] *= 0.8
    other = stereorig.CameraModel(K, camera.dist * 0.5, size=camera.size, P=np.hstack([wider, np.zeros((3, 1))]))
    stamps = rig.send([chessboards[0]], "mono8", camera) + rig.send([chessboards[0]], "mono8", other)
    first, second = (decode(rig.ours("image_rect", s)) for s in stamps)
    assert np.abs(first.astype(int) - second).mean() > 5  # the second frame used new maps
    assert_close(second, decode(rig.theirs("image_rect_color", stamps[1])))
    info = rig.ours("camera_info_rect", stamps[1])
    assert info.header.stamp == stamps[1]
    assert np.allclose(np.reshape(info.K, (3, 3)), wider) and np.allclose(np.reshape(info.P, (3, 4))[:, :3], wider)
    assert list(info.D) == [0.0] * 5 and np.allclose(np.reshape(info.R, (3, 3)), np.eye(3))


def test_unsupported_frame_is_dropped_and_the_node_goes_on(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel
) -> None:
    # A YUYV (yuv422) frame: not an encoding the node rectifies, so it must drop it, not die.
    rig.next_stamp += 1
    bad = rospy.Time(rig.next_stamp, 0)
    info = camera_model_to_camera_info(camera, frame_id="cam_optical", stamp=bad)
    msg = numpy_to_image(np.zeros((camera.height, 2 * camera.width), np.uint8), "mono8", header=info.header)
    msg.encoding, msg.width = "yuv422", camera.width  # the step stays two bytes per pixel, as YUYV's
    rig.info_pub.publish(info)
    rig.image_pub.publish(msg)
    time.sleep(0.15)
    # Frames are handled in order: once the next one is out, the bad one has been dealt with.
    (mono,) = rig.send([chessboards[1]], "mono8", camera)
    assert all(bad not in rig.collector.messages[f"{OURS}/{t}"] for t in ("image_rect", "image_rect_gray"))
    assert_close(decode(rig.ours("image_rect", mono)), decode(rig.theirs("image_rect_color", mono)))


def test_bayer_is_demosaiced_as_image_proc_does(
    rig: Rig, chessboards: list[npt.NDArray[np.uint8]], camera: stereorig.CameraModel
) -> None:
    # An RGGB mosaic of three different boards as the R, G and B sites: a wrong pattern or channel order shows.
    mosaic = chessboards[1].copy()
    mosaic[0::2, 0::2] = chessboards[0][0::2, 0::2]
    mosaic[1::2, 1::2] = chessboards[2][1::2, 1::2]
    (stamp,) = rig.send([mosaic], "bayer_rggb8", camera)
    rect, gray = rig.ours("image_rect", stamp), rig.ours("image_rect_gray", stamp)
    # image_proc's debayer step makes Bayer frames bgr8 (bilinear), and its grey output mono8.
    assert rect.encoding == "bgr8" and gray.encoding == "mono8" and rect.header.stamp == stamp
    assert_close(decode(rect), decode(rig.theirs("image_rect_color", stamp)))
    # image_proc turns the mosaic into grey in one step (COLOR_BayerRG2GRAY), we demosaic and then weight the
    # channels: two roundings instead of one, so up to 2 levels apart.
    assert_close(decode(gray), decode(rig.theirs("image_rect", stamp)), level=2)
