"""stereorig's OpenNI2 virtual camera from Python, through Debian's real OpenNI2 runtime: a private driver tree
(stereorig.virtual_camera.make_openni2_tree) selected by LD_LIBRARY_PATH in a fresh process, as a user would.
Pixels are checked against vcam_scene.py, a separate numpy evaluation of the scene; timestamps and indices
against the camera's definition (frame k at k * 33333 us); recording and playback through Debian's libOniFile."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

import stereorig

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def tree(tmp_path_factory: pytest.TempPathFactory) -> str:
    return stereorig.virtual_camera.make_openni2_tree(str(tmp_path_factory.mktemp("openni2_tree")))


def run_with_tree(tree: str, body: str) -> Any:
    code = (
        (
            "import json, sys, numpy as np, stereorig, time\nsys.path.insert(0, %r)\nimport vcam_scene\n"
            "result = None\n" % str(HERE)
        )
        + textwrap.dedent(body)
        + "\nprint('RESULT ' + json.dumps(result))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        env=stereorig.virtual_camera.environment(tree),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, proc.stdout + proc.stderr
    return json.loads(lines[-1][len("RESULT ") :])


def test_listed_with_its_modes(tree: str) -> None:
    result = run_with_tree(
        tree,
        """
        found = [d for d in stereorig.list_devices() if d.uri == stereorig.virtual_camera.URI]
        result = {name: sorted({(m.width, m.height, m.fps, m.format) for m in s.modes})
                  for name, s in found[0].streams.items()} if found else None
    """,
    )
    assert result is not None, "the virtual camera is not enumerated"
    assert [640, 480, 30, "depth_1mm"] in result["depth"] and [320, 240, 30, "depth_100um"] in result["depth"]
    assert [640, 480, 30, "rgb888"] in result["color"] and [640, 480, 30, "yuv422"] in result["color"]
    assert [640, 480, 30, "gray16"] in result["ir"]


def test_frames_equal_the_scene(tree: str) -> None:
    result = run_with_tree(
        tree,
        """
        out = []
        with stereorig.open(stereorig.virtual_camera.URI) as cam:
            cam.start(["depth", "color"], modes={"depth": (640, 480, 30, "depth_1mm")}, registration=True)
            K = cam.intrinsics("depth")
            fx, fy = vcam_scene.focal_lengths(640, 480)
            intr = [K.K[0, 0] - fx, K.K[1, 1] - fy, K.K[0, 2] - 319.5, K.K[1, 2] - 239.5]
            reg = cam.get_control("registration")
            for _ in range(3):
                fs = cam.read(timeout=2.0)
                d = fs.depth
                k = d.index
                expected = vcam_scene.depth_1mm(640, 480, k)
                out.append(dict(k=k, ts=d.timestamp, cts=fs.color.timestamp, cidx=fs.color.index,
                                mismatches=int((d.data != expected).sum()), max_diff=int(np.abs(
                                d.data.astype(int) - expected.astype(int)).max())))
        result = dict(frames=out, intrinsics=intr, registration=reg)
    """,
    )
    assert result["registration"] == 1
    assert max(abs(v) for v in result["intrinsics"]) < 1e-9
    ks = [f["k"] for f in result["frames"]]
    assert ks == list(range(ks[0], ks[0] + 3))
    for f in result["frames"]:
        assert f["mismatches"] == 0, f
        assert round(f["ts"] * 1e6) == f["k"] * 33333  # microseconds, exactly
        assert f["cidx"] == f["k"] and f["cts"] == f["ts"]


def test_oni_round_trip_and_fast_playback(tree: str, tmp_path: Path) -> None:
    oni = tmp_path / "vcam.oni"
    rec = subprocess.run(
        [sys.executable, "-m", "stereorig", "record", stereorig.virtual_camera.URI, "-o", str(oni), "--frames", "12"],
        env=stereorig.virtual_camera.environment(tree),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert rec.returncode == 0, rec.stderr
    result = run_with_tree(
        tree,
        f"""
        n, mismatches, stamps = 0, 0, []
        with stereorig.open("openni2://{oni}", speed=0) as player:
            player.start(["depth"])
            while True:
                fs = player.read(timeout=2.0)
                if fs is None:
                    break
                n += 1
                stamps.append(fs.depth.timestamp)
                # the recorder renumbers from 1; the scene's frame is identified by its content
                d = fs.depth.data
                candidates = [k for k in range(0, 150) if (vcam_scene.depth_1mm(640, 480, k, 40) ==
                                                           d[::40, ::40]).all()]
                mismatches += 0 if candidates and (vcam_scene.depth_1mm(640, 480, candidates[0]) == d).all() else 1
            stats = player.stats
        result = dict(n=n, mismatches=mismatches, dropped=stats.dropped, stamps=stamps)
    """,
    )
    assert result["n"] >= 12 and result["mismatches"] == 0 and result["dropped"] == 0
    steps = [b - a for a, b in zip(result["stamps"], result["stamps"][1:])]
    assert all(abs(s - 33333e-6) < 2e-6 for s in steps), steps


def test_virtual_camera_cli_prints_the_environment(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "stereorig", "virtual-camera", "--tree", str(tmp_path / "t")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("export LD_LIBRARY_PATH=") and str(tmp_path / "t") in proc.stdout
    assert (tmp_path / "t" / "OpenNI2" / "Drivers" / stereorig.virtual_camera.DRIVER_NAME).exists()
