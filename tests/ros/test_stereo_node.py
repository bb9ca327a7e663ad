"""stereorig-ros-stereo against Debian's stereo_image_proc, both fed Middlebury teddy and cones.

The pairs are rectified already, so their camera_info is invented and consistent: f = image width (450 px),
principal point at the image centre, no distortion, R = I, baseline B = 0.16 m (right P[0, 3] = -f B).
stereo_image_proc (block matching, window 15) is set to our disparity range (0..63) before it starts.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
import numpy.typing as npt
import pytest
import rospy
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from stereo_msgs.msg import DisparityImage

import stereorig
from stereorig.ros import camera_model_to_camera_info, numpy_to_image

from .ros_paths import RECEIVE_TIMEOUT, START_TIMEOUT
from .ros_rig import Collector, wait_for_connections

STEREO_IMAGE_PROC = "/usr/lib/stereo_image_proc/stereo_image_proc"
DATA = Path(__file__).resolve().parents[1] / "data" / "middlebury"
THEIRS = "/stereo"  # stereo_image_proc's namespace; our nodes read its inputs through remapping
OURS = "/ours"
NO_FILL = "/ours_nofill"  # our node with hole filling off, so that it leaves invalid pixels
APPROX = "/ours_approx"  # our node with approximate time sync
BASELINE = 0.16  # m
NUM_DISPARITIES = 64


def cameras(width: int, height: int) -> tuple[stereorig.CameraModel, stereorig.CameraModel]:
    f, cx, cy = float(width), width / 2.0, height / 2.0
    K = np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])
    P_left = np.hstack([K, np.zeros((3, 1))])
    P_right = P_left.copy()
    P_right[0, 3] = -f * BASELINE
    return (
        stereorig.CameraModel(K, size=(width, height), model="pinhole", P=P_left),
        stereorig.CameraModel(K, size=(width, height), model="pinhole", P=P_right),
    )


def decode(msg: Image) -> npt.NDArray[Any]:
    """Independent of stereorig.ros: bytes -> array by hand (mono8, mono16, 32FC1)."""
    dtype = {"mono8": np.uint8, "mono16": np.uint16, "32FC1": np.float32}[msg.encoding]
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
    return rows[:, : msg.width * np.dtype(dtype).itemsize].copy().view(dtype)


def grey(rgb: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """OpenCV 4's integer RGB -> gray, 15-bit fixed-point weights (what image_proc and the node compute for an rgb8
    frame), written out here by hand."""
    wide = rgb.astype(np.uint32)
    return ((wide[..., 0] * 9798 + wide[..., 1] * 19235 + wide[..., 2] * 3735 + (1 << 14)) >> 15).astype(np.uint8)


def mono16_of(rgb: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint16]:
    """The grey picture as a 12-bit sensor's mono16 frame: g * 4095 / 255 (g * 16 + g / 16, rounded down).
    Strictly increasing in g, so its census is the 8-bit grey's, and shifted by its 4 bits beyond 8 it is g."""
    g = grey(rgb).astype(np.uint16)
    return (g << 4) | (g >> 4)


def bayer_rggb_of(rgb: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """The RGGB mosaic a Bayer sensor would record of the scene: R G / G B in every 2x2 block."""
    mosaic = rgb[..., 1].copy()
    mosaic[0::2, 0::2] = rgb[0::2, 0::2, 0]
    mosaic[1::2, 1::2] = rgb[1::2, 1::2, 2]
    return mosaic


ENCODE = {"rgb8": lambda rgb: rgb, "mono16": mono16_of, "bayer_rggb8": bayer_rggb_of}


class Rig:
    def __init__(self) -> None:
        self.collector = Collector()
        self.topics = {
            "theirs": f"{THEIRS}/disparity",
            "ours": f"{OURS}/disparity",
            "nofill": f"{NO_FILL}/disparity",
            "approx": f"{APPROX}/disparity",
            "points": f"{OURS}/points2",
            "nofill_points": f"{NO_FILL}/points2",
            "left_rect": f"{OURS}/left/image_rect",
            "right_rect": f"{OURS}/right/image_rect",
            "their_left_rect": f"{THEIRS}/left/image_rect",
        }
        types = {
            "points": PointCloud2,
            "nofill_points": PointCloud2,
            "left_rect": Image,
            "right_rect": Image,
            "their_left_rect": Image,
        }
        self.subscribers = [self.collector.subscribe(t, types.get(k, DisparityImage)) for k, t in self.topics.items()]
        self.publishers = {
            f"{side}/{kind}": rospy.Publisher(f"{THEIRS}/{side}/{kind}", msg_type, queue_size=10)
            for side in ("left", "right")
            for kind, msg_type in (("image_raw", Image), ("camera_info", CameraInfo))
        }
        self.next_stamp = 2000

    def send(
        self,
        left: npt.NDArray[Any],
        right: npt.NDArray[Any],
        timeout: float = RECEIVE_TIMEOUT,
        right_delay_ns: int = 0,
        keys: Optional[list[str]] = None,
        encoding: str = "rgb8",
    ) -> Any:
        """Publishes an RGB pair (as ``encoding``, see ENCODE; the right one stamped ``right_delay_ns`` later)
        and waits for the outputs of the left stamp on every topic (or those of ``keys``)."""
        self.next_stamp += 1
        stamp = rospy.Time(self.next_stamp, 250000000)
        left_camera, right_camera = cameras(left.shape[1], left.shape[0])
        for side, image, camera, delay in (
            ("left", left, left_camera, 0),
            ("right", right, right_camera, right_delay_ns),
        ):
            # One frame for both: image_geometry (stereo_image_proc) asserts the two infos share it.
            info = camera_model_to_camera_info(
                camera, frame_id="stereo_left_optical", stamp=stamp + rospy.Duration(0, delay)
            )
            self.publishers[f"{side}/camera_info"].publish(info)
            self.publishers[f"{side}/image_raw"].publish(
                numpy_to_image(ENCODE[encoding](image), encoding, header=info.header)
            )
        self.collector.wait([stamp], timeout, None if keys is None else [self.topics[k] for k in keys])
        return stamp

    def get(self, key: str, stamp: Any) -> Any:
        return self.collector.messages[self.topics[key]][stamp]


@pytest.fixture(scope="module")
def rig(ros_node: None, launch: Callable[[list[str], str], Any]) -> Rig:
    # stereo_image_proc's disparity nodelet takes the node's name, and reads its dynamic_reconfigure
    # defaults from that private namespace when it starts.
    rospy.set_param(f"{THEIRS}/stereo_image_proc/disparity_range", NUM_DISPARITIES)
    rospy.set_param(f"{THEIRS}/stereo_image_proc/min_disparity", 0)
    rospy.set_param(f"{NO_FILL}/stereorig_stereo/fill", False)
    rospy.set_param(f"{APPROX}/stereorig_stereo/approximate_sync", True)
    remaps = [
        f"{side}/{kind}:={THEIRS}/{side}/{kind}" for side in ("left", "right") for kind in ("image_raw", "camera_info")
    ]
    processes = [
        launch([STEREO_IMAGE_PROC], THEIRS.strip("/")),
        launch([sys.executable, "-m", "stereorig.ros.stereo_node", *remaps], OURS.strip("/")),
        launch([sys.executable, "-m", "stereorig.ros.stereo_node", *remaps], NO_FILL.strip("/")),
        launch([sys.executable, "-m", "stereorig.ros.stereo_node", *remaps], APPROX.strip("/")),
    ]
    rig = Rig()
    for publisher in rig.publishers.values():
        wait_for_connections(publisher, 4)  # stereo_image_proc and our three nodes
    # stereo_image_proc's nodelets subscribe lazily, one after the other: warm up until a pair comes out everywhere.
    deadline = time.monotonic() + START_TIMEOUT
    warm = stereorig.imread(DATA / "teddy" / "left.png")
    while True:
        assert all(p.poll() is None for p in processes), "a node exited: see the logs under pytest's tmp dir"
        try:
            rig.send(warm, warm, timeout=1.5)
            return rig
        except AssertionError:
            assert time.monotonic() < deadline, "no pair made it through every node"


def bad_and_density(msg: DisparityImage, truth: npt.NDArray[np.float64]) -> tuple[float, float]:
    """(bad-2.0, density) over the ground-truth pixels; an invalid disparity (< min_disparity) counts as bad."""
    disparity = decode(msg.image).astype(np.float64)
    known = truth > 0
    valid = disparity >= msg.min_disparity
    good = valid & (np.abs(disparity - truth) <= 2.0)
    return 1.0 - float(good[known].mean()), float(valid[known].mean())


@pytest.mark.parametrize("scene", ["teddy", "cones"])
def test_denser_and_more_accurate_than_stereo_image_proc(rig: Rig, scene: str) -> None:
    left, right = (stereorig.imread(DATA / scene / f"{side}.png") for side in ("left", "right"))
    truth = stereorig.imread(DATA / scene / "disp2.pgm").astype(np.float64) / 4.0
    stamp = rig.send(left, right)
    ours, theirs = rig.get("ours", stamp), rig.get("theirs", stamp)
    assert ours.header.stamp == stamp and ours.header.frame_id == "stereo_left_optical"
    bad_ours, dense_ours = bad_and_density(ours, truth)
    bad_theirs, dense_theirs = bad_and_density(theirs, truth)
    print(
        f"\n{scene}: stereorig SGM bad-2.0 {bad_ours:.3f} density {dense_ours:.3f}; "
        f"stereo_image_proc BM bad-2.0 {bad_theirs:.3f} density {dense_theirs:.3f}"
    )
    assert dense_ours > dense_theirs and bad_ours < bad_theirs
    assert bad_ours < 0.2  # and good in absolute terms, not merely better than BM


def test_disparity_message_follows_stereo_image_proc(rig: Rig) -> None:
    left, right = (stereorig.imread(DATA / "cones" / f"{side}.png") for side in ("left", "right"))
    stamp = rig.send(left, right)
    theirs = rig.get("theirs", stamp)
    for key in ("ours", "nofill"):
        msg = rig.get(key, stamp)
        assert msg.image.encoding == "32FC1" and msg.image.header.stamp == stamp
        assert (msg.image.width, msg.image.height) == (left.shape[1], left.shape[0])
        # The same geometry and range fields as stereo_image_proc's for the same inputs.
        for field in ("f", "T", "min_disparity", "max_disparity"):
            assert getattr(msg, field) == pytest.approx(getattr(theirs, field)), field
        assert msg.f == pytest.approx(450.0) and msg.T == pytest.approx(BASELINE)
        assert (msg.min_disparity, msg.max_disparity) == (0.0, NUM_DISPARITIES - 1.0)
        assert msg.delta_d == pytest.approx(theirs.delta_d)
    nofill = decode(rig.get("nofill", stamp).image)
    assert not np.isnan(nofill).any()
    invalid = nofill < 0
    # Invalid pixels hold min_disparity - 1, as stereo_image_proc marks them (its own invalid value too).
    assert 0.01 < invalid.mean() < 0.5 and np.all(nofill[invalid] == -1.0)
    assert np.all(decode(theirs.image)[decode(theirs.image) < 0] == -1.0)
    window = rig.get("nofill", stamp).valid_window
    rows, cols = np.flatnonzero((~invalid).any(axis=1)), np.flatnonzero((~invalid).any(axis=0))
    assert (window.x_offset, window.y_offset, window.width, window.height) == (
        cols[0],
        rows[0],
        cols[-1] - cols[0] + 1,
        rows[-1] - rows[0] + 1,
    )


def cloud(msg: PointCloud2) -> npt.NDArray[np.float32]:
    """(H, W, 4) x y z rgb of an organized cloud, read by hand."""
    assert [(f.name, f.offset, f.datatype, f.count) for f in msg.fields] == [
        ("x", 0, 7, 1),
        ("y", 4, 7, 1),
        ("z", 8, 7, 1),
        ("rgb", 12, 7, 1),
    ]
    assert msg.point_step == 16 and msg.row_step == 16 * msg.width and not msg.is_dense
    return np.frombuffer(msg.data, np.float32).reshape(msg.height, msg.width, 4)


@pytest.mark.parametrize("key", ["ours", "nofill"])
def test_points2_is_the_reprojected_disparity(rig: Rig, key: str) -> None:
    left, right = (stereorig.imread(DATA / "teddy" / f"{side}.png") for side in ("left", "right"))
    stamp = rig.send(left, right)
    points_msg = rig.get("points" if key == "ours" else "nofill_points", stamp)
    assert points_msg.header.stamp == stamp and points_msg.header.frame_id == "stereo_left_optical"
    points = cloud(points_msg)
    disparity = decode(rig.get(key, stamp).image).astype(np.float64)
    height, width = disparity.shape
    assert points.shape == (height, width, 4)
    f, cx, cy = float(width), width / 2.0, height / 2.0
    valid = disparity >= 0
    rng = np.random.default_rng(9)
    samples = np.flatnonzero(valid)[rng.choice(np.count_nonzero(valid), 500, replace=False)]
    v, u = np.unravel_index(samples, disparity.shape)
    z = f * BASELINE / disparity[v, u]
    expected = np.stack([(u - cx) * z / f, (v - cy) * z / f, z], axis=1)
    assert np.allclose(points[v, u, :3], expected, rtol=1e-4, atol=1e-6)
    assert np.all(np.isnan(points[~valid][:, :3]))
    assert np.all(np.isfinite(points[valid & (disparity > 0)][:, :3]))
    rgb = points[v, u, 3].copy().view(np.uint32)
    packed = (left[v, u, 0].astype(np.uint32) << 16) | (left[v, u, 1].astype(np.uint32) << 8) | left[v, u, 2]
    assert np.array_equal(rgb, packed)
    if key == "nofill":
        assert not valid.all()  # the NaN check above saw invalid pixels


def test_rectified_images_are_the_grey_inputs(rig: Rig) -> None:
    left, right = (stereorig.imread(DATA / "cones" / f"{side}.png") for side in ("left", "right"))
    stamp = rig.send(left, right)
    ours_left, ours_right = rig.get("left_rect", stamp), rig.get("right_rect", stamp)
    assert ours_left.encoding == ours_right.encoding == "mono8"
    assert ours_left.header.stamp == ours_right.header.stamp == stamp
    assert ours_left.header.frame_id == ours_right.header.frame_id == "stereo_left_optical"
    # Already rectified, no distortion: image_proc passes the grey image through, and so do we. Its grey differs
    # from ours (OpenCV's fixed-point weights) by one level where the two round a tie differently (0.2 %).
    diff = np.abs(decode(ours_left).astype(int) - decode(rig.get("their_left_rect", stamp)))
    assert diff.max() <= 1 and diff.mean() < 0.005
    grey = left.astype(np.float64) @ [0.299, 0.587, 0.114]
    assert np.abs(decode(ours_left) - grey).max() <= 1.0
    grey_right = right.astype(np.float64) @ [0.299, 0.587, 0.114]
    assert np.abs(decode(ours_right) - grey_right).max() <= 1.0


def test_approximate_sync_pairs_close_stamps(rig: Rig) -> None:
    left, right = (stereorig.imread(DATA / "teddy" / f"{side}.png") for side in ("left", "right"))
    stamp = rig.send(left, right, right_delay_ns=20_000_000, keys=["approx"])
    msg = rig.get("approx", stamp)
    assert msg.header.stamp == stamp  # the left image's header
    # Exact sync (the default, as stereo_image_proc's) pairs nothing: the same pair without the delay does.
    time.sleep(0.5)
    assert all(stamp not in rig.collector.messages[rig.topics[k]] for k in ("ours", "nofill", "theirs"))
    exact = rig.send(left, right)
    assert np.array_equal(decode(rig.get("ours", exact).image), decode(msg.image))


def test_mono16_is_matched_at_full_depth_like_its_8_bit_grey(rig: Rig) -> None:
    left, right = (stereorig.imread(DATA / "teddy" / f"{side}.png") for side in ("left", "right"))
    truth = stereorig.imread(DATA / "teddy" / "disp2.pgm").astype(np.float64) / 4.0
    keys = ["ours", "left_rect", "points"]
    eight = rig.send(left, right, keys=keys)
    sixteen = rig.send(left, right, keys=keys, encoding="mono16")
    # The census of the 16-bit frames is the 8-bit grey's, and the edge-aware penalty sees the same grey after
    # the matcher's used-bits shift: the disparity of the rgb8 frames (matched as their grey) exactly.
    ours = rig.get("ours", sixteen)
    assert np.array_equal(decode(ours.image), decode(rig.get("ours", eight).image))
    bad, density = bad_and_density(ours, truth)
    assert bad < 0.2 and density > 0.9
    # image_rect stays 16-bit (image_proc passes mono16 through); points2's grey is its used 8 bits.
    rect = rig.get("left_rect", sixteen)
    assert rect.encoding == "mono16" and np.array_equal(decode(rect), mono16_of(left))
    rgb = cloud(rig.get("points", sixteen))[..., 3].copy().view(np.uint32)
    g = grey(left).astype(np.uint32)
    assert np.array_equal(rgb, (g << 16) | (g << 8) | g)


def test_bayer_frames_are_demosaiced_for_matching_and_colour(rig: Rig) -> None:
    left, right = (stereorig.imread(DATA / "teddy" / f"{side}.png") for side in ("left", "right"))
    truth = stereorig.imread(DATA / "teddy" / "disp2.pgm").astype(np.float64) / 4.0
    eight = rig.send(left, right, keys=["ours"])
    bayer = rig.send(left, right, keys=["ours", "theirs", "left_rect", "points"], encoding="bayer_rggb8")
    bad, density = bad_and_density(rig.get("ours", bayer), truth)
    bad_rgb, density_rgb = bad_and_density(rig.get("ours", eight), truth)
    bad_theirs, _ = bad_and_density(rig.get("theirs", bayer), truth)
    print(
        f"\nteddy bayer_rggb8: bad-2.0 {bad:.3f} density {density:.3f}; rgb8 {bad_rgb:.3f} {density_rgb:.3f}; "
        f"stereo_image_proc on the Bayer frames {bad_theirs:.3f}"
    )
    # A mosaic of this small (450 px) picture loses detail (3 points of bad-2.0 here): close to the full-colour
    # frames, still good outright and better than stereo_image_proc on the same Bayer frames.
    assert bad < bad_rgb + 0.05 and density > density_rgb - 0.02 and bad < 0.15 and bad < bad_theirs
    # Matched on grey (mono8 image_rect), coloured with the demosaiced RGB: close to the scene's own colours.
    rect = rig.get("left_rect", bayer)
    assert rect.encoding == "mono8"
    grey_error = np.abs(decode(rect).astype(int) - grey(left))
    rgb = cloud(rig.get("points", bayer))[..., 3].copy().view(np.uint32)
    colour = np.stack([(rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255], axis=2).astype(int)
    colour_error = np.abs(colour - left)
    print(f"demosaic error: grey {grey_error.mean():.2f}, colour {colour_error.mean():.2f} levels")
    assert 0 < grey_error.mean() < 4 and colour_error.mean() < 6
    # The mosaic's own sites keep what the sensor recorded there (red on R sites, blue on B sites); OpenCV
    # replicates the outermost ring of sites from its neighbours, hence the border is left out.
    assert np.array_equal(colour[2:-2:2, 2:-2:2, 0], left[2:-2:2, 2:-2:2, 0])
    assert np.array_equal(colour[3:-2:2, 3:-2:2, 2], left[3:-2:2, 3:-2:2, 2])
