#!/usr/bin/env python3
"""Frame delivery from depth cameras, stereorig vs the `openni` package (PrimeSense's ctypes bindings of OpenNI2, the
usual way to read an Xtion from Python) and vs our own C++ loop, on the same data in the same run.

The source is stereorig's OpenNI2 virtual camera (640x480 depth_1mm + RGB888 at 30 fps, through Debian's real
libOpenNI2, loaded from a private driver tree) and a 300-set .oni recording of it, played by Debian's libOniFile:
  1. live at 30 fps: frame sets per second, drops (index gaps and the queue's count), and the delay from a frame's
     arrival in stereorig (Frame.host_time) to Python holding both numpy arrays (median and 99th percentile);
  2. playback as fast as possible: sets per second for the C++ loop (bench_devices), our Python loop and the
     `openni` package's loop (numpy arrays from its frame buffers), and the Python overhead per set over C++.
The `openni` package comes from PyPI into build/bench-site on first use. Targets (issue 6): under 1 ms of Python
overhead per frame set, zero drops.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path
from typing import Any, Dict, List

from _binaries import REPO, find_binary  # benchmarks/ is on sys.path when a script here runs

SETS = 300
LIVE_SETS = 150
PEER_SITE = REPO / "build" / "bench-site"


def peer_site() -> Path:
    """A private site with the `openni` package (installed once from PyPI)."""
    if not (PEER_SITE / "openni").is_dir():
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "-q", "--target", str(PEER_SITE), "openni==2.3.0"], check=True
        )
    return PEER_SITE


def live(uri: str) -> Dict[str, Any]:
    import numpy as np

    import stereorig

    delays: List[float] = []
    with stereorig.open(uri) as cam:
        cam.start(["depth", "color"], modes={"depth": (640, 480, 30, "depth_1mm"), "color": (640, 480, 30, "rgb888")})
        indices = []
        start = 0.0
        for i in range(LIVE_SETS):
            fs = cam.read(timeout=2.0)
            if i == 0:
                start = time.monotonic()  # the rate counts from the first set (start-up excluded)
            d, c = fs.depth.data, fs.color.data
            delays.append(time.monotonic() - max(fs.depth.host_time, fs.color.host_time))
            indices.append(fs.depth.index)
            assert d.shape == (480, 640) and c.shape == (480, 640, 3)
        elapsed = time.monotonic() - start
        stats = cam.stats
    gaps = sum(b - a - 1 for a, b in zip(indices, indices[1:]))
    ms = np.array(delays) * 1e3
    return dict(
        fps=(LIVE_SETS - 1) / elapsed,
        dropped=stats.dropped + gaps,
        median_ms=float(np.median(ms)),
        p99_ms=float(np.percentile(ms, 99)),
    )


def record(uri: str, path: str) -> None:
    import stereorig

    with stereorig.open(uri) as cam:
        cam.start(["depth", "color"], modes={"depth": (640, 480, 30, "depth_1mm"), "color": (640, 480, 30, "rgb888")})
        cam.start_recording(path)
        for _ in range(SETS + 2):
            cam.read(timeout=2.0)
        cam.stop()
        cam.stop_recording()


def ours_playback(path: str) -> Dict[str, Any]:
    import stereorig

    best = None
    for _ in range(3):
        with stereorig.open(f"openni2://{path}", speed=0) as player:
            player.start(["depth", "color"])
            n, start = 0, time.perf_counter()
            while True:
                fs = player.read(timeout=5.0)
                if fs is None:
                    break
                d, c = fs.depth.data, fs.color.data
                _ = int(d[0, 0]) + int(c[0, 0, 0])
                n += 1
            seconds = time.perf_counter() - start
            dropped = player.stats.dropped
        if best is None or seconds / n < best["seconds"] / best["sets"]:
            best = dict(sets=n, seconds=seconds, dropped=dropped)
    return best


PEER = """
import sys, time, json
sys.path.insert(0, {site!r})
import numpy as np
from openni import openni2
openni2.initialize({tree!r})
best = None
for _ in range(3):
    dev = openni2.Device.open_file({path!r}.encode())
    dev.playback.set_speed(-1.0)  # as fast as possible
    depth, color = dev.create_depth_stream(), dev.create_color_stream()
    depth.start(); color.start()
    n, indices, start = 0, [], time.perf_counter()
    total = dev.playback.get_number_of_frames(depth)
    while n < total - 1:
        fd, fc = depth.read_frame(), color.read_frame()
        d = np.frombuffer(fd.get_buffer_as_uint16(), dtype=np.uint16).reshape(fd.height, fd.width)
        c = np.frombuffer(fc.get_buffer_as_triplet(), dtype=np.uint8).reshape(fc.height, fc.width, 3)
        _ = int(d[0, 0]) + int(c[0, 0, 0])
        indices.append(fd.frameIndex)
        n += 1
        if fd.frameIndex >= total:
            break
    seconds = time.perf_counter() - start
    depth.stop(); color.stop()
    dropped = sum(b - a - 1 for a, b in zip(indices, indices[1:]))
    if best is None or seconds / n < best["seconds"] / best["sets"]:
        best = dict(sets=n, seconds=seconds, dropped=dropped)
print("RESULT " + json.dumps(best))
"""


def peer_playback(tree: str, path: str) -> Dict[str, Any]:
    code = PEER.format(site=str(peer_site()), tree=tree, path=path)
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env=os.environ.copy(),
    )
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"the openni package's loop failed: {proc.stderr.strip()[-400:]}")
    return json.loads(lines[-1][7:])


def cpp_playback(path: str) -> Dict[str, Any]:
    best = None
    for _ in range(3):
        out = subprocess.run(
            [str(find_binary("bench_devices")), f"openni2://{path}?speed=0"], check=True, capture_output=True, text=True
        ).stdout
        v = dict(line.split(" ", 1) for line in out.splitlines())
        r = dict(sets=int(v["sets"]), seconds=float(v["seconds"]), dropped=int(v["dropped"]))
        if best is None or r["seconds"] / r["sets"] < best["seconds"] / best["sets"]:
            best = r
    return best


def main() -> int:
    import stereorig

    if "STEREORIG_BENCH_TREE" not in os.environ:
        # Debian's OpenNI2 reads drivers beside the libOpenNI2.so.0 the process loaded: re-run in a private tree.
        tmp = tempfile.mkdtemp(prefix="stereorig-bench-oni-")
        tree = stereorig.virtual_camera.make_openni2_tree(tmp)
        os.symlink(os.path.join(tree, "libOpenNI2.so.0"), os.path.join(tree, "libOpenNI2.so"))  # for `openni`
        env = stereorig.virtual_camera.environment(tree)
        env["STEREORIG_BENCH_TREE"] = tree
        return subprocess.run([sys.executable, *sys.argv], env=env).returncode
    tree = os.environ["STEREORIG_BENCH_TREE"]
    uri = stereorig.virtual_camera.URI
    path = os.path.join(tree, "vcam.oni")

    print("Depth-camera frame delivery: stereorig virtual camera through Debian's OpenNI2, 640x480 depth + RGB")
    lv = live(uri)
    print(f"\n1. live at 30 fps, {LIVE_SETS} sets (stereorig)")
    print(
        f"   {lv['fps']:.1f} sets/s, {lv['dropped']} dropped, arrival -> numpy arrays in Python: "
        f"median {lv['median_ms']:.3f} ms, p99 {lv['p99_ms']:.3f} ms"
    )

    record(uri, path)
    cpp, ours = cpp_playback(path), ours_playback(path)
    try:
        peer = peer_playback(tree, path)
    except (RuntimeError, subprocess.CalledProcessError) as e:
        peer = None
        print(f"   (peer not run: {e})")
    print(f"\n2. .oni playback as fast as possible ({cpp['sets']} sets, best of 3)")
    print(f"   {'loop':<50} {'sets/s':>9} {'ms/set':>8} {'dropped':>8} {'vs ours':>8}")
    ours_ms = 1e3 * ours["seconds"] / ours["sets"]
    rows = [("C++ Device::Read (bench_devices)", cpp), ("stereorig Python (read + .data)", ours)]
    if peer is not None:
        rows.append(("openni 2.3.0 package (read_frame + np.frombuffer)", peer))
    for label, r in rows:
        ms = 1e3 * r["seconds"] / r["sets"]
        print(f"   {label:<50} {r['sets'] / r['seconds']:>9.0f} {ms:>8.3f} {r['dropped']:>8d} {ms / ours_ms:>7.2f}x")
    overhead = ours_ms - 1e3 * cpp["seconds"] / cpp["sets"]
    print(f"\n   Python overhead per frame set over C++: {overhead:.3f} ms (target < 1 ms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
