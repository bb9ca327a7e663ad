#!/usr/bin/env python3
"""V4L2 capture against a real kernel driver: Debian's kernel with vivid under qemu (TCG), as `make test-v4l2`.

Run on the host, it boots the VM (scripts/v4l2_vm/run) and runs itself inside with --inside, then prints:
  1. capture + decode, 640x480 YUYV at 29.97 fps (vivid's S-Video input, NTSC), 300 frames after a warm-up:
     - stereorig from Python: process CPU time per frame (every thread: our capture thread dequeues and decodes
       to RGB, the Python loop reads and wraps the numpy array), the Python thread's share, frames the driver
       skipped (sequence / timestamp gaps) and frames stereorig dropped (queue overflow: must be 0);
     - the same through our C++ device API and through OpenCV's cv::VideoCapture (CAP_V4L2, YUYV to BGR), in
       C++ (bench_v4l2), one after the other on the same device and mode;
  2. the stereo rig (vivid video0 + video1, 640x360 YUYV at 30 fps, paired by kernel timestamp): pair skew
     (median, 5th / 95th percentile, largest), pairs and unpaired frames over 150 pairs;
  3. how much slower the emulated CPU is: the per-frame decode alone (ours and OpenCV's, bench_v4l2 --decode)
     and two stereorig calls, timed inside the VM and on the host in this run. Per-frame figures divided by the
     slowdown of their own decode are "host equivalent": what the same code would cost on this machine's real
     CPU (TCG emulates every instruction, SIMD ones at very different costs).
The issue's target is under 1 ms of CPU per frame for capture + decode in Python, zero dropped frames.
Usage: v4l2.py [--frames N] [--python PY]   (make build first).  v4l2.py --inside is the part run in the VM.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, List
from urllib.parse import quote

from _binaries import REPO, find_binary  # benchmarks/ is on sys.path when a script here runs

SVIDEO = "/dev/video2"  # scripts/v4l2_vm/run: vivid's S-Video input; NTSC gives 640x480 at 30000/1001 fps
NTSC = 30000 / 1001
WARM_UP = 10  # vivid resyncs (jumps its sequence) once or twice right after STREAMON
RESULT = "v4l2_bench.json"


def cpu_workloads() -> Dict[str, float]:
    """Thread CPU seconds per call of CPU-bound code on 640x480 (run on the host and in the VM: the emulation's
    slowdown): the capture thread's per-frame decode, ours and OpenCV's (bench_v4l2 --decode), and two Python
    calls into stereorig for comparison."""
    import numpy as np

    import stereorig

    out = {}
    decoded = subprocess.run(
        [str(find_binary("bench_v4l2")), "--decode", "640", "480"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    for line in decoded.splitlines():  # "decode <name> ms M"
        words = line.split()
        out[f"decode YUYV, {words[1]}"] = float(words[3]) * 1e-3
    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 256, (480, 640, 3), dtype=np.uint8)
    raw = rng.integers(0, 256, (480, 640), dtype=np.uint8)
    work: Dict[str, Callable[[], Any]] = {
        "rgb_to_grey": lambda: stereorig.colour.rgb_to_grey(rgb),
        "demosaic": lambda: stereorig.colour.demosaic(raw, "rggb"),
    }
    for name, fn in work.items():
        fn()
        times = []
        for _ in range(15):
            t = time.thread_time()
            for _ in range(5):
                fn()
            times.append((time.thread_time() - t) / 5)
        out[name] = statistics.median(times)
    return out


def capture_python(frames: int) -> Dict[str, Any]:
    import numpy as np

    import stereorig

    with stereorig.open(
        f"v4l2://{SVIDEO}", standard="NTSC", width=640, height=480, fps=30, format="YUYV", buffers=8
    ) as cam:
        cam.start()
        mode = cam.active_modes["color"]
        for _ in range(WARM_UP):
            cam.read(2.0)
        index, stamps = [], []
        checksum = 0
        cpu0, py0, wall0 = time.process_time(), time.thread_time(), time.monotonic()
        for _ in range(frames):
            frame = cam.read(2.0).color
            image = frame.data  # (480, 640, 3) uint8, a view of the decoded frame
            checksum += int(image[240, 320, 0])
            index.append(frame.index)
            stamps.append(frame.timestamp)
        cpu, py, wall = time.process_time() - cpu0, time.thread_time() - py0, time.monotonic() - wall0
        stats = cam.stats
    assert image.shape == (480, 640, 3)
    steps = np.diff(index)
    periods = np.diff(stamps) * mode.fps
    return {
        "mode": f"{mode.width}x{mode.height}@{mode.fps:.2f} {mode.format}",
        "frames": frames,
        "cpu_ms": 1e3 * cpu / frames,
        "python_ms": 1e3 * py / frames,
        "wall_s": wall,
        "rate": (index[-1] - index[0]) / (stamps[-1] - stamps[0]),
        "driver_skipped": int((steps - 1).sum()),
        "timestamp_gaps": int(sum(round(p) - 1 for p in periods if p > 1.5)),
        "dropped": int(stats.dropped),
        "checksum": checksum,
    }


def capture_cpp(frames: int) -> Dict[str, Dict[str, float]]:
    binary = find_binary("bench_v4l2")
    out = subprocess.run(
        [str(binary), SVIDEO, "640", "480", "30", str(frames), "standard=NTSC"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if out.returncode != 0:
        raise RuntimeError(f"bench_v4l2 failed: {out.stderr.strip()}")
    rows = {}
    for line in out.stdout.splitlines():
        words = line.split()
        fields = dict(zip(words[1::2], map(float, words[2::2])))
        rows[words[0]] = {
            "cpu_ms": 1e3 * fields["cpu_s"] / fields["frames"],
            "gaps": fields["gaps"],
            "wall_s": fields["wall_s"],
        }
    return rows


def rig(pairs: int) -> Dict[str, Any]:
    import numpy as np

    import stereorig

    side = "width=640&height=360&fps=30&format=YUYV"
    uri = (
        f"stereo://?left={quote(f'v4l2:///dev/video0?{side}', safe='/:')}"
        f"&right={quote(f'v4l2:///dev/video1?{side}', safe='/:')}"
    )
    with stereorig.open(uri) as cam:
        cam.start()
        for _ in range(3):
            cam.read(2.0)
        skews = np.array([cam.read(2.0).skew for _ in range(pairs)]) * 1e3
        stats = cam.stats
    return {
        "pairs": pairs,
        "median_ms": float(np.median(skews)),
        "p5_ms": float(np.percentile(skews, 5)),
        "p95_ms": float(np.percentile(skews, 95)),
        "max_abs_ms": float(np.abs(skews).max()),
        "sets": int(stats.frame_sets),
        "unpaired": int(stats.unpaired),
        "dropped": int(stats.dropped),
    }


def inside(frames: int) -> int:
    result = {
        "workloads": cpu_workloads(),
        "python": capture_python(frames),
        "cpp": capture_cpp(frames),
        "rig": rig(150),
    }
    out = Path(os.environ.get("V4L2_VM_WORKDIR", ".")) / RESULT
    out.write_text(json.dumps(result))
    print(json.dumps(result, indent=1))
    return 0


def newest_result(since: float) -> Path:
    runs = sorted((REPO / "build" / "v4l2-vm" / "runs").glob(f"*/{RESULT}"), key=lambda p: p.stat().st_mtime)
    if not runs or runs[-1].stat().st_mtime < since:
        sys.exit("v4l2.py: the VM run wrote no result")
    return runs[-1]


def report(vm: Dict[str, Any], host: Dict[str, float]) -> None:
    slow = {k: vm["workloads"][k] / host[k] for k in host}
    ours_factor, ocv_factor = slow["decode YUYV, stereorig"], slow["decode YUYV, opencv"]
    print("\nEmulated CPU (TCG) vs this machine's CPU, same code, thread CPU time per call:")
    print(f"  {'call (640x480)':<26}{'VM ms':>9}{'host ms':>9}{'VM / host':>11}")
    for k in host:
        print(f"  {k:<26}{1e3 * vm['workloads'][k]:>9.3f}{1e3 * host[k]:>9.3f}{slow[k]:>11.1f}")
    print(
        "  'host equiv.' below divides each path's VM figure by the slowdown of its own decode (ours: "
        f"{ours_factor:.1f}x, OpenCV's: {ocv_factor:.1f}x); the decode is most of the per-frame work"
    )

    p, cpp = vm["python"], vm["cpp"]
    print(
        f"\nCapture + decode to RGB, vivid S-Video {p['mode']}, {p['frames']} frames "
        f"(driver rate {p['rate']:.3f} fps from kernel timestamps):"
    )
    print(f"  {'path':<37}{'CPU ms/frame (VM)':>19}{'host equiv.':>13}{'VM vs OpenCV':>14}{'gaps':>6}{'dropped':>9}")
    ocv = cpp["opencv"]["cpu_ms"]
    rows = [
        ("stereorig, Python loop", p["cpu_ms"], ours_factor, p["timestamp_gaps"], p["dropped"]),
        ("  of which the Python thread", p["python_ms"], ours_factor, None, None),
        ("stereorig, C++ device API", cpp["stereorig"]["cpu_ms"], ours_factor, cpp["stereorig"]["gaps"], None),
        ("OpenCV VideoCapture (CAP_V4L2), C++", ocv, ocv_factor, cpp["opencv"]["gaps"], None),
    ]
    for name, ms, factor, gaps, dropped in rows:
        g = "" if gaps is None else f"{gaps:.0f}"
        d = "" if dropped is None else f"{dropped}"
        print(f"  {name:<37}{ms:>19.3f}{ms / factor:>13.3f}{ms / ocv:>14.2f}{g:>6}{d:>9}")
    print(
        f"  driver-skipped sequence numbers (stereorig run): {p['driver_skipped']}; 'gaps': frames missing between "
        "buffer timestamps (the emulated vivid thread ran late); 'dropped': frames stereorig lost"
    )
    equiv = p["cpu_ms"] / ours_factor
    target = equiv < 1.0 and p["dropped"] == 0
    print(
        f"  target (under 1 ms per frame, zero dropped): {'met' if target else 'NOT met'} on this machine's CPU "
        f"({equiv:.3f} ms host equivalent); on the emulated CPU itself {p['cpu_ms']:.2f} ms, "
        f"{'under' if p['cpu_ms'] < 1 else 'over'} 1 ms"
    )

    r = vm["rig"]
    print(
        f"\nStereo rig, vivid video0 + video1, 640x360 YUYV 30 fps, {r['pairs']} pairs: skew median "
        f"{r['median_ms']:+.2f} ms, 5-95 % [{r['p5_ms']:+.2f}, {r['p95_ms']:+.2f}] ms, largest |skew| "
        f"{r['max_abs_ms']:.2f} ms (tolerance 16.7 ms); pairs {r['sets']}, unpaired frames {r['unpaired']}, "
        f"dropped {r['dropped']}"
    )


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--python", default=sys.executable, help="interpreter inside the VM (default: this one)")
    parser.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    try:
        import stereorig  # noqa: F401
    except ImportError as e:
        print(f"v4l2.py: stereorig is not importable ({e}): make build", file=sys.stderr)
        return 1
    if args.inside:
        return inside(args.frames)
    find_binary("bench_v4l2")  # fail before booting when it was not built
    host = cpu_workloads()
    started = time.time()
    env = dict(os.environ)
    status = subprocess.run(
        [
            str(REPO / "scripts" / "v4l2_vm" / "run"),
            "--python",
            args.python,
            "--pythonpath",
            env.get("PYTHONPATH", ""),
            "--timeout",
            "600",
            "--",
            "python",
            str(Path(__file__).resolve()),
            "--inside",
            "--frames",
            str(args.frames),
        ],
        stdout=subprocess.DEVNULL,
    ).returncode
    if status != 0:
        print(f"v4l2.py: the VM run failed (status {status})", file=sys.stderr)
        return 1
    report(json.loads(newest_result(started).read_text()), host)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
