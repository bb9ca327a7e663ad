"""The Kinect v1 backend from Python, through Debian's fakenect: a replay library with libfreenect's soname
that the dynamic loader binds instead of the real one. Each test writes a dump of a known scene
(fakenect_dump.py), replays it in a fresh Python process (fakenect plays one dump per process) and checks what
stereorig returns there against the scene."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

import fakenect_dump as fk


def replay(dump: Path, body: str) -> Any:
    """Runs `body` (which sets `result`) in a subprocess bound to fakenect; returns `result` (JSON)."""
    code = (
        "import json, numpy as np, stereorig, time\nresult = None\n"
        + textwrap.dedent(body)
        + "\nprint('RESULT ' + json.dumps(result))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], env=fk.fakenect_env(dump), capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, proc.stdout + proc.stderr
    return json.loads(lines[-1][len("RESULT ") :])


def test_depth_colour_and_timestamps_match_the_scene(tmp_path: Path) -> None:
    dump = fk.write_standard_dump(tmp_path / "dump", 4)
    np.save(tmp_path / "scene.npy", np.stack([fk.scene_depth_mm(k) for k in range(4)]))
    result = replay(
        dump,
        f"""
        scene = np.load({str(tmp_path / "scene.npy")!r})
        out = []
        with stereorig.open("freenect://0") as cam:
            assert set(cam.streams) >= {{"depth", "color"}}
            cam.start(["depth", "color"])
            for k in range(4):
                fs = cam.read(timeout=5.0)
                d, c = fs.depth, fs.color
                err = np.abs(d.data.astype(float) - scene[k])
                valid = scene[k] > 0
                out.append(dict(index=fs.index, d_index=d.index, ts=d.timestamp, c_ts=c.timestamp,
                                fmt=d.format, shape=list(d.data.shape), cshape=list(c.data.shape),
                                holes_ok=bool((d.data[~valid] == 0).all()),
                                worst_ratio=float((err[valid] / (0.5 + 1.01 * 0.0030711016 / 2 *
                                                  (scene[k][valid] / 1000) ** 2 * 1000)).max()),
                                rgb_sum=int(c.data.astype(np.int64).sum()),
                                writeable=bool(d.data.flags.writeable)))
            end = cam.read(timeout=5.0)
            out.append(end is None)
        result = out
    """,
    )
    assert result[-1] is True  # the end of the dump reads as the end of a recording
    for k, r in enumerate(result[:-1]):
        assert r["index"] == k and r["d_index"] == k
        assert r["fmt"] == "depth_1mm" and r["shape"] == [480, 640] and r["cshape"] == [480, 640, 3]
        assert r["holes_ok"] and r["worst_ratio"] <= 1.0 and not r["writeable"]
        assert r["ts"] == (1_000_000 + k * fk.TICKS_PER_FRAME) / fk.TICKS_PER_SECOND
        assert r["c_ts"] == (1_000_000 + k * fk.TICKS_PER_FRAME + 1000) / fk.TICKS_PER_SECOND
        assert r["rgb_sum"] == int(fk.scene_rgb(k).astype(np.int64).sum())


def test_raw_codes_and_accelerometer(tmp_path: Path) -> None:
    w = fk.DumpWriter(tmp_path / "dump")
    w.tilt(0.9, 0, (0, 819, 0), tilt_half_degrees=-10)  # 1 g along y, tilt -5 degrees
    w.standard_sets(2)
    dump = w.finish()
    raw0 = fk.raw_from_mm(fk.scene_depth_mm(0))
    np.save(tmp_path / "raw0.npy", raw0)
    result = replay(
        dump,
        f"""
        raw0 = np.load({str(tmp_path / "raw0.npy")!r})
        with stereorig.open("freenect://0", depth_format="depth_raw11") as cam:
            cam.start(["depth"])
            fs = cam.read(timeout=5.0)
            names = [c.name for c in cam.controls()]
            result = dict(fmt=fs.depth.format, exact=bool((fs.depth.data == raw0).all()), names=names,
                          ay=cam.get_control("accel_y"), tilt=cam.get_control("tilt_angle"))
    """,
    )
    assert result["fmt"] == "depth_raw11" and result["exact"], result
    assert abs(result["ay"] - 9.80665) < 1e-9  # 819 counts per g
    assert result["tilt"] == -5.0
    assert {"tilt_angle", "led", "accel_x", "accel_y", "accel_z"} <= set(result["names"])


def test_no_device_and_impossible_requests(tmp_path: Path) -> None:
    empty = fk.DumpWriter(tmp_path / "empty").finish()
    result = replay(
        empty,
        """
        try:
            stereorig.open("freenect://0")
            result = "opened"
        except stereorig.DeviceError as e:
            result = [isinstance(e, OSError), str(e)]
    """,
    )
    assert result[0] is True and "freenect://0" in result[1]
    dump = fk.write_standard_dump(tmp_path / "dump", 1)
    result = replay(
        dump,
        """
        with stereorig.open("freenect://0") as cam:
            try:
                cam.start(["color", "ir"])
                result = "started"
            except stereorig.DeviceError as e:
                result = str(e)
    """,
    )
    assert "freenect://0" in result and result != "started"
