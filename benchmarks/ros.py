#!/usr/bin/env python3
"""ROS 1 nodes, stereorig vs Debian's: added latency per frame, end to end, in one run on one private rosmaster.

Rows: stereorig-ros-undistort vs image_proc on VGA chessboards (opencv-doc left01..03.jpg, 640x480 mono8, the
distortion of left_intrinsics.yml), time to the rectified grey image (ours: image_rect, image_proc: image_rect);
stereorig-ros-stereo vs stereo_image_proc on Aloe halved (641x555 rgb8, already rectified; invented camera_info:
f = 641 px, B = 0.16 m; 128 disparities for both), time to ``disparity`` and to ``points2`` (both subscribed).
Latency = receive time in this process minus the input's stamp (the wall clock just before the
messages are built and published),
so it covers serialization, transport, the node's work and deserialization here. Frames go one at a time (the
next only after every output of the previous arrived), so no queueing is measured; each node runs alone, the
other stopped, so neither steals the other's cores. Median and 90th percentile over --frames frames after
--warmup frames; ratio = Debian's / ours (> 1: ours is faster).

Our nodes run as `python -m stereorig.ros.<module>` with this interpreter: the installed stereorig must contain
stereorig.ros (`make build`), or PYTHONPATH must point at a tree that does.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import numpy.typing as npt

REPO = Path(__file__).resolve().parent.parent
# tests/ros is a package named `ros`, like this script: put tests/ first so that `import ros` finds the package.
sys.path.insert(0, str(REPO / "tests"))
from ros.ros_master import launch, ros_environment, start_master, stop  # noqa: E402
from ros.ros_paths import IMAGE_PROC, START_TIMEOUT, use_ros_python  # noqa: E402

import stereorig  # noqa: E402

STEREO_IMAGE_PROC = "/usr/lib/stereo_image_proc/stereo_image_proc"
OPENCV_DATA = Path("/usr/share/doc/opencv-doc/examples/data")
BASELINE = 0.16  # m
NUM_DISPARITIES = 128  # Aloe at half size reaches about 120 px


class Latencies:
    """Per topic, the latency of each stamp; wait() blocks until a stamp is in on every topic."""

    def __init__(self, topics: dict[str, Any]) -> None:
        import rospy

        self._cond = threading.Condition()
        self.seen: dict[str, dict[Any, float]] = {t: {} for t in topics}
        self._subscribers = [
            rospy.Subscriber(t, m, self._callback(t), queue_size=5, buff_size=1 << 24) for t, m in topics.items()
        ]

    def _callback(self, topic: str) -> Callable[[Any], None]:
        def store(msg: Any) -> None:
            now = time.time()
            with self._cond:
                self.seen[topic][msg.header.stamp] = now - msg.header.stamp.to_sec()
                self._cond.notify_all()

        return store

    def wait(self, stamp: Any, timeout: float) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: all(stamp in s for s in self.seen.values()), timeout=timeout)

    def close(self) -> None:
        for subscriber in self._subscribers:
            subscriber.unregister()


def run_node(
    command: list[str],
    namespace: str,
    env: dict[str, str],
    logs: Path,
    outputs: dict[str, Any],
    send: Callable[[Any], None],
    frames: int,
    warmup: int,
) -> dict[str, npt.NDArray[np.float64]]:
    """Starts a node, sends frames one at a time, returns the latencies (s) per output after the warm-up."""
    import rospy

    process = launch(command, namespace, env, logs / f"{namespace}.log")
    latencies = Latencies({f"/{namespace}/{topic}": msg_type for topic, msg_type in outputs.items()})
    try:
        deadline = time.monotonic() + START_TIMEOUT
        # Lazy nodes subscribe their inputs only once their outputs have subscribers: resend until one frame is out.
        while True:
            if process.poll() is not None:
                sys.exit(f"{command[0]} exited: see {logs / f'{namespace}.log'}")
            stamp = rospy.Time.from_sec(time.time())
            send(stamp)
            if latencies.wait(stamp, 1.0):
                break
            if time.monotonic() > deadline:
                sys.exit(f"{namespace}: no output within {START_TIMEOUT} s")
        stamps = []
        for _ in range(warmup + frames):
            stamp = rospy.Time.from_sec(time.time())
            send(stamp)
            if not latencies.wait(stamp, 30.0):
                sys.exit(f"{namespace}: a frame took over 30 s")
            stamps.append(stamp)
        return {
            topic.rsplit(f"/{namespace}/", 1)[1]: np.array([latencies.seen[topic][s] for s in stamps[warmup:]])
            for topic in latencies.seen
        }
    finally:
        latencies.close()
        stop(process)


def mono_sender(namespace: str, images: list[npt.NDArray[Any]], camera: stereorig.CameraModel) -> Callable[[Any], None]:
    import rospy
    from sensor_msgs.msg import CameraInfo, Image

    from stereorig.ros import camera_model_to_camera_info, numpy_to_image

    image_pub = rospy.Publisher(f"/{namespace}/image_raw", Image, queue_size=2)
    info_pub = rospy.Publisher(f"/{namespace}/camera_info", CameraInfo, queue_size=2)
    count = [0]

    def send(stamp: Any) -> None:
        info = camera_model_to_camera_info(camera, frame_id="cam_optical", stamp=stamp)
        image = numpy_to_image(images[count[0] % len(images)], "mono8", header=info.header)
        count[0] += 1
        info_pub.publish(info)
        image_pub.publish(image)

    return send


def stereo_sender(namespace: str, left: npt.NDArray[Any], right: npt.NDArray[Any]) -> Callable[[Any], None]:
    import rospy
    from sensor_msgs.msg import CameraInfo, Image

    from stereorig.ros import camera_model_to_camera_info, numpy_to_image

    height, width = left.shape[:2]
    K = np.array([[float(width), 0.0, width / 2.0], [0.0, float(width), height / 2.0], [0.0, 0.0, 1.0]])
    P = {"left": np.hstack([K, np.zeros((3, 1))]), "right": np.hstack([K, [[-width * BASELINE], [0.0], [0.0]]])}
    pubs = {
        (side, kind): rospy.Publisher(f"/{namespace}/{side}/{kind}", msg_type, queue_size=2)
        for side in ("left", "right")
        for kind, msg_type in (("image_raw", Image), ("camera_info", CameraInfo))
    }

    def send(stamp: Any) -> None:
        for side, image in (("left", left), ("right", right)):
            camera = stereorig.CameraModel(K, size=(width, height), model="pinhole", P=P[side])
            info = camera_model_to_camera_info(camera, frame_id="stereo_optical", stamp=stamp)
            pubs[(side, "camera_info")].publish(info)
            pubs[(side, "image_raw")].publish(numpy_to_image(image, "rgb8", header=info.header))

    return send


def halve(image: npt.NDArray[Any]) -> npt.NDArray[np.uint8]:
    """2x2 box average (the odd last row/column dropped)."""
    h, w = image.shape[0] // 2 * 2, image.shape[1] // 2 * 2
    blocks = image[:h, :w].astype(np.uint16).reshape(h // 2, 2, w // 2, 2, *image.shape[2:])
    halved: npt.NDArray[np.uint8] = ((blocks.sum(axis=(1, 3)) + 2) // 4).astype(np.uint8)
    return halved


def row(name: str, ours: npt.NDArray[np.float64], theirs: npt.NDArray[np.float64]) -> str:
    o50, o90 = np.percentile(ours, [50, 90]) * 1e3
    t50, t90 = np.percentile(theirs, [50, 90]) * 1e3
    return f"{name:<40} {o50:8.1f} {o90:8.1f} {t50:10.1f} {t90:10.1f} {t50 / o50:8.2f} {t90 / o90:8.2f}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=50)
    parser.add_argument("--warmup", type=int, default=10)
    args = parser.parse_args()
    for path in (IMAGE_PROC, STEREO_IMAGE_PROC):
        if not Path(path).exists():
            sys.exit(f"{path} is missing: run `make deps`")
    use_ros_python()
    with tempfile.TemporaryDirectory(prefix="stereorig-ros-bench-") as tmp:
        root = Path(tmp)
        env = ros_environment(root)
        master = start_master(env, root / "rosmaster.log")
        try:
            os.environ.update(env)
            return measure(env, root, args.frames, args.warmup)
        finally:
            stop(master)


def measure(env: dict[str, str], root: Path, frames: int, warmup: int) -> int:
    import rospy
    from sensor_msgs.msg import Image, PointCloud2
    from stereo_msgs.msg import DisparityImage

    rospy.init_node("stereorig_ros_bench", disable_signals=True)
    python = [sys.executable, "-m"]
    boards = [stereorig.imread(OPENCV_DATA / f"left0{i}.jpg") for i in (1, 2, 3)]
    camera = stereorig.load_camera(OPENCV_DATA / "left_intrinsics.yml")
    left, right = (halve(stereorig.imread(OPENCV_DATA / f"aloe{s}.jpg")) for s in ("L", "R"))
    # stereo_image_proc reads its matcher's defaults from the node's private namespace when it starts.
    rospy.set_param("/theirs_stereo/stereo_image_proc/disparity_range", NUM_DISPARITIES)
    rospy.set_param("/theirs_stereo/stereo_image_proc/min_disparity", 0)
    rospy.set_param("/ours_stereo/stereorig_stereo/num_disparities", NUM_DISPARITIES)
    results: dict[str, dict[str, npt.NDArray[np.float64]]] = {}
    cases = [
        ("ours_undistort", python + ["stereorig.ros.undistort_node"], {"image_rect": Image}),
        ("theirs_undistort", [IMAGE_PROC], {"image_rect": Image}),
        ("ours_stereo", python + ["stereorig.ros.stereo_node"], {"disparity": DisparityImage, "points2": PointCloud2}),
        ("theirs_stereo", [STEREO_IMAGE_PROC], {"disparity": DisparityImage, "points2": PointCloud2}),
    ]
    for namespace, command, outputs in cases:
        send = (
            mono_sender(namespace, boards, camera)
            if namespace.endswith("undistort")
            else stereo_sender(namespace, left, right)
        )
        results[namespace] = run_node(command, namespace, env, root, outputs, send, frames, warmup)
    print(
        f"ROS latency per frame, ms ({frames} frames after {warmup} warm-up, one frame in flight, "
        f"{os.cpu_count()} cores)"
    )
    print(f"{'':<40} {'ours p50':>8} {'ours p90':>8} {'Debian p50':>10} {'Debian p90':>10} {'x p50':>8} {'x p90':>8}")
    print(
        row(
            "undistort 640x480 mono8 (image_proc)",
            results["ours_undistort"]["image_rect"],
            results["theirs_undistort"]["image_rect"],
        )
    )
    for topic in ("disparity", "points2"):
        print(row(f"stereo 641x555 rgb8 -> {topic}", results["ours_stereo"][topic], results["theirs_stereo"][topic]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
