"""stereorig-ros-camera and `stereorig record --bag` on recordings written here from OpenCV's chessboard images
(one camera, and a left/right rig) and on the OpenNI2 virtual camera: pixels, stamps, camera_info, frame ids."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
from sensor_msgs.msg import CameraInfo, Image

import stereorig
from stereorig.ros import camera_info_fields, image_to_numpy

from .ros_master import stop
from .ros_paths import RECEIVE_TIMEOUT
from .ros_rig import Collector

HERE = Path(__file__).resolve().parent
FRAMES = 8
T0 = 2.5  # s: the recording's device clock at its first frame
PERIOD = 1 / 30.0
NODE = [sys.executable, "-m", "stereorig.ros.camera_node"]
Launch = Callable[[list[str], str], "subprocess.Popen[bytes]"]


def write_recording(out: Path, sides: list[tuple[str, str]], data: Path) -> list[dict[str, np.ndarray]]:
    """A recording in the portable format (frames.csv + PNGs); returns each set's images by stream folder."""
    rows, sets = ["set,stream,index,timestamp,host_time,file"], []
    for k in range(FRAMES):
        images = {}
        for stream, side in sides:
            image = stereorig.imread(data / f"{side}0{k + 1}.jpg", "color")
            (out / stream).mkdir(parents=True, exist_ok=True)
            stereorig.imwrite(out / stream / f"{k:06d}.png", image)
            # device time with jitter-free 30 fps; host times paced as recorded
            rows.append(f"{k},{stream},{k},{T0 + k * PERIOD:.9f},{100 + k * PERIOD:.9f},{stream}/{k:06d}.png")
            images[stream] = image
        sets.append(images)
    (out / "frames.csv").write_text("\n".join(rows) + "\n")
    return sets


@pytest.fixture(scope="module")
def mono(tmp_path_factory: pytest.TempPathFactory, opencv_data: Path) -> tuple[Path, Path, list[Any]]:
    root = tmp_path_factory.mktemp("mono")
    sets = write_recording(root / "rec", [("color", "left")], opencv_data)
    stereorig.save_camera(stereorig.load_camera(opencv_data / "left_intrinsics.yml"), root / "cam.yaml", "ros")
    return root / "rec", root / "cam.yaml", sets


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory, opencv_data: Path) -> tuple[Path, Path, list[Any]]:
    root = tmp_path_factory.mktemp("rig")
    sets = write_recording(root / "rec", [("color", "left"), ("color_1", "right")], opencv_data)
    left = stereorig.load_camera(opencv_data / "left_intrinsics.yml")
    K = left.K.copy()
    K[0, 2] += 7.0
    right = stereorig.CameraModel(K, left.dist, size=left.size)
    (root / "calib").mkdir()
    stereorig.save_camera(left, root / "calib" / "left.yaml", "ros")
    stereorig.save_camera(right, root / "calib" / "right.yaml", "ros")
    return root / "rec", root / "calib", sets


def wait_count(collector: Collector, topics: list[str], count: int, process: Any) -> None:
    deadline = time.monotonic() + RECEIVE_TIMEOUT
    while any(len(collector.messages[t]) < count for t in topics):
        assert time.monotonic() < deadline, {t: len(collector.messages[t]) for t in topics}
        time.sleep(0.05)
    assert all(len(collector.messages[t]) == count for t in topics)


def by_stamp(collector: Collector, topic: str) -> list[Any]:
    return [collector.messages[topic][s] for s in sorted(collector.messages[topic])]


def ns(stamp: Any) -> int:
    return int(stamp.secs) * 1_000_000_000 + int(stamp.nsecs)


def assert_device_intervals(stamps: list[int], device_steps: list[float]) -> None:
    assert all(b > a for a, b in zip(stamps, stamps[1:])), "stamps not strictly increasing"
    assert np.allclose(np.diff(stamps) * 1e-9, device_steps, atol=1e-3, rtol=0)
    assert (stamps[-1] - stamps[0]) * 1e-9 == pytest.approx(sum(device_steps), abs=1e-3)


def assert_info(msg: Any, camera: stereorig.CameraModel, frame_id: str) -> None:
    expected = camera_info_fields(camera)
    for key, value in expected.items():
        got = getattr(msg, key)
        assert (list(got) == value) if isinstance(value, list) else got == value, key
    assert msg.header.frame_id == frame_id


def test_one_camera_recording(ros_node: None, launch: Launch, mono: tuple[Path, Path, list[Any]]) -> None:
    recording, calibration, sets = mono
    collector = Collector()
    subs = [collector.subscribe("/mono/image_raw", Image), collector.subscribe("/mono/camera_info", CameraInfo)]
    node = launch(
        [
            *NODE,
            f"playback://{recording}",
            "--calibration",
            str(calibration),
            "--frame-id",
            "cam",
            "--wait-subscribers",
        ],
        "mono",
    )
    wait_count(collector, ["/mono/image_raw", "/mono/camera_info"], FRAMES, node)
    assert node.wait(timeout=RECEIVE_TIMEOUT) == 0  # the end of the recording ends the node
    images, infos = by_stamp(collector, "/mono/image_raw"), by_stamp(collector, "/mono/camera_info")
    for image, info, recorded in zip(images, infos, sets):
        assert image.encoding == "rgb8" and image.header.frame_id == "cam_optical_frame"
        np.testing.assert_array_equal(image_to_numpy(image), recorded["color"])
        assert info.header.stamp == image.header.stamp
        assert_info(info, stereorig.load_camera(calibration), "cam_optical_frame")
    assert_device_intervals([ns(m.header.stamp) for m in images], [PERIOD] * (FRAMES - 1))
    # on the ROS (wall) clock, about now: not the recording's own clock
    assert abs(ns(images[-1].header.stamp) * 1e-9 - time.time()) < 30
    for sub in subs:
        sub.unregister()


def test_rig_recording_pairs_share_the_left_stamp(
    ros_node: None, launch: Launch, rig: tuple[Path, Path, list[Any]]
) -> None:
    recording, calibration, sets = rig
    topics = [f"/rig/{side}/{leaf}" for side in ("left", "right") for leaf in ("image_raw", "camera_info")]
    collector = Collector()
    subs = [collector.subscribe(t, Image if t.endswith("image_raw") else CameraInfo) for t in topics]
    node = launch([*NODE, f"playback://{recording}", "--calibration", str(calibration), "--wait-subscribers"], "rig")
    wait_count(collector, topics, FRAMES, node)
    assert node.wait(timeout=RECEIVE_TIMEOUT) == 0
    for topic in topics[1:]:  # exact stamps on all four topics, as stereo_image_proc's synchronizer needs
        assert sorted(collector.messages[topic]) == sorted(collector.messages[topics[0]])
    for side, stream in (("left", "color"), ("right", "color_1")):
        images = by_stamp(collector, f"/rig/{side}/image_raw")
        for image, recorded in zip(images, sets):
            assert image.header.frame_id == f"camera_{side}_optical_frame"
            np.testing.assert_array_equal(image_to_numpy(image), recorded[stream])
        assert_device_intervals([ns(m.header.stamp) for m in images], [PERIOD] * (FRAMES - 1))
        for info in by_stamp(collector, f"/rig/{side}/camera_info"):
            assert_info(info, stereorig.load_camera(calibration / f"{side}.yaml"), f"camera_{side}_optical_frame")
    for sub in subs:
        sub.unregister()


def test_virtual_camera_depth_colour_ir(ros_node: None, launch: Launch, tmp_path: Path) -> None:
    sys.path.insert(0, str(HERE.parent))
    import vcam_scene

    tree = stereorig.virtual_camera.make_openni2_tree(str(tmp_path / "tree"))
    library_path = stereorig.virtual_camera.environment(tree)["LD_LIBRARY_PATH"]
    topics = [f"/vcam/{s}/{leaf}" for s in ("depth", "rgb", "ir") for leaf in ("image_raw", "camera_info")]
    collector = Collector()
    subs = [collector.subscribe(t, Image if t.endswith("image_raw") else CameraInfo) for t in topics]
    node = launch(
        [
            "env",
            f"LD_LIBRARY_PATH={library_path}",
            *NODE,
            stereorig.virtual_camera.URI,
            "--streams",
            "depth,color,ir",
            "--wait-subscribers",
        ],
        "vcam",
    )
    wait_count_at_least = 10  # a live camera: it streams on, so the first ten of each topic are compared
    deadline = time.monotonic() + RECEIVE_TIMEOUT
    while any(len(collector.messages[t]) < wait_count_at_least for t in topics):
        assert node.poll() is None, "the node exited"
        assert time.monotonic() < deadline, {t: len(collector.messages[t]) for t in topics}
        time.sleep(0.05)
    stop(node)  # a live camera streams on: it must not load the machine during the other tests
    assert node.returncode == 0  # SIGINT: a clean shutdown
    for sub in subs:
        sub.unregister()
    depth = by_stamp(collector, "/vcam/depth/image_raw")[:wait_count_at_least]
    # which scene frame each image is, from its pixels (the scene is a function of the frame number)
    ks = []
    for msg in depth:
        assert msg.encoding == "16UC1" and msg.header.frame_id == "camera_depth_optical_frame"
        pixels = image_to_numpy(msg)
        found = [
            k
            for k in range(300)
            if np.array_equal(vcam_scene.depth_1mm(msg.width, msg.height, k, 40), pixels[::40, ::40])
        ]
        assert found, "a depth image that is no frame of the scene"
        np.testing.assert_array_equal(pixels, vcam_scene.depth_1mm(msg.width, msg.height, found[0]))
        ks.append(found[0])
    assert_device_intervals([ns(m.header.stamp) for m in depth], [(b - a) * 33333e-6 for a, b in zip(ks, ks[1:])])
    grid = np.array([ns(m.header.stamp) for m in depth])
    for stream in ("rgb", "ir"):
        stamps = np.array([ns(m.header.stamp) for m in by_stamp(collector, f"/vcam/{stream}/image_raw")])
        stamps = stamps[(stamps >= grid[0]) & (stamps <= grid[-1])]
        assert np.all(np.diff(stamps) > 0)
        # on the device's 30 fps grid; a frame of the same instant as a depth frame has its very stamp (the
        # device may pair a colour or IR frame one instant off when the host lags: rare, not the stamps' doing)
        phase = ((stamps - grid[0]) * 1e-9 + PERIOD / 2) % 0.033333 - PERIOD / 2
        assert np.all(np.abs(phase) < 1e-3), stream
        assert np.isin(stamps, grid).mean() >= 0.7, stream
    colour = by_stamp(collector, "/vcam/rgb/image_raw")[0]
    ir = by_stamp(collector, "/vcam/ir/image_raw")[0]
    assert (colour.encoding, ir.encoding) == ("rgb8", "mono16")
    info = by_stamp(collector, "/vcam/depth/camera_info")[0]
    fx, fy = vcam_scene.focal_lengths(info.width, info.height)
    assert info.K[0] == pytest.approx(fx, abs=1e-6) and info.K[4] == pytest.approx(fy, abs=1e-6)  # the device's


def run_cli(*args: object) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, "-m", "stereorig", *map(str, args)], capture_output=True, text=True, timeout=120
    )


def test_record_bag(mono: tuple[Path, Path, list[Any]], tmp_path: Path) -> None:
    import rosbag

    recording, calibration, sets = mono
    bag_path = tmp_path / "out.bag"
    proc = run_cli("record", f"playback://{recording}", "--bag", bag_path, "--calibration", calibration)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bag"]  # written as out.bag.active, then renamed
    with rosbag.Bag(str(bag_path)) as bag:
        assert bag.get_type_and_topic_info().topics.keys() == {"/camera/image_raw", "/camera/camera_info"}
        messages = list(bag.read_messages())
    images = [(m.message, m.timestamp) for m in messages if m.topic == "/camera/image_raw"]
    infos = [m.message for m in messages if m.topic == "/camera/camera_info"]
    assert len(images) == len(infos) == FRAMES
    for (image, bag_time), info, recorded in zip(images, infos, sets):
        np.testing.assert_array_equal(image_to_numpy(image), recorded["color"])
        assert bag_time == image.header.stamp == info.header.stamp
        assert_info(info, stereorig.load_camera(calibration), "camera_optical_frame")
    assert_device_intervals([ns(m.header.stamp) for m, _ in images], [PERIOD] * (FRAMES - 1))


def test_bad_input(ros_env: dict[str, str], mono: tuple[Path, Path, list[Any]], tmp_path: Path) -> None:
    recording, calibration, _ = mono
    small = stereorig.load_camera(calibration)
    K = small.K * np.array([[0.5], [0.5], [1.0]])
    stereorig.save_camera(stereorig.CameraModel(K, small.dist, size=(320, 240)), tmp_path / "small.yaml", "ros")
    bad = subprocess.run(
        [*NODE, f"playback://{recording}", "--calibration", str(tmp_path / "small.yaml")],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 1 and "calibration" in bad.stderr and "320x240" in bad.stderr, bad.stderr
    missing = subprocess.run(
        [*NODE, f"playback://{tmp_path / 'nothing'}"], env=ros_env, capture_output=True, text=True, timeout=60
    )
    assert missing.returncode == 1 and "no such recording" in missing.stderr, missing.stderr
    rec = run_cli("record", "nosuch://0", "--bag", tmp_path / "x.bag")
    assert rec.returncode == 1 and "nosuch" in rec.stderr and not (tmp_path / "x.bag").exists(), rec.stderr
    rec = run_cli(
        "record", f"playback://{recording}", "--bag", tmp_path / "y.bag", "--calibration", tmp_path / "small.yaml"
    )
    assert rec.returncode == 1 and "320x240" in rec.stderr, rec.stderr
    neither = run_cli("record", f"playback://{recording}")
    assert neither.returncode == 2 and "--bag" in neither.stderr
