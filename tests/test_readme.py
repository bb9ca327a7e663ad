"""The README's examples run as written.

Every ```sh and ```python block of README.md runs, line by line (shell) or block after block in one interpreter
(Python, as a reader follows the page), in a scratch folder that holds opencv-doc's data, against the installed
package and its command line. Device lines run against stereorig's virtual camera, the only OpenNI2 device
here (so ``openni2://`` opens it). The few lines that need hardware, a ROS bag or a V4L2 device are listed in
NOT_RUN with the reason and the suite that runs them instead; a NOT_RUN entry that matches no README line fails,
so the list cannot go stale. The ```cmake block is built by `make test-examples` (scripts/build_cpp_example.py).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Tuple

import pytest

import stereorig

README = Path(__file__).resolve().parents[1] / "README.md"
OPENCV_DATA = Path("/usr/share/doc/opencv-doc/examples/data")

# README line fragment -> why the line is not run here, and what runs it instead.
NOT_RUN = {
    "make demo": "the README's set-up command itself (`make test`, which runs this file, covers its steps)",
    "make test": "the README's set-up command itself: this file runs inside it",
    "stereorig record v4l2:///dev/video0": "needs a V4L2 device and ROS: tests/test_v4l2.py records vivid's "
    "devices in the VM (make test-v4l2), tests/ros/test_bag_calibration.py writes bags (make test-ros)",
    "--bag board.bag": "needs a ROS bag of board views: tests/ros/test_bag_calibration.py (make test-ros)",
    "stereorig-ros-camera": "a ROS node that runs until it is stopped: tests/ros/test_camera_node.py (make test-ros)",
    "stereorig snapshot freenect://0": "needs a Kinect: tests/test_devices.py runs `snapshot` on OpenNI2's Dummy "
    "device, tests/test_devices_freenect.py the freenect backend on fakenect",
}


def blocks(language: str) -> List[Tuple[int, str]]:
    """(first line number, text) of every fenced block in that language."""
    text = README.read_text(encoding="utf-8")
    found = []
    for match in re.finditer(r"^```" + language + r"\n(.*?)^```", text, flags=re.S | re.M):
        found.append((text.count("\n", 0, match.start(1)) + 1, match.group(1)))
    return found


def not_run_reason(line: str) -> str:
    return next((why for key, why in NOT_RUN.items() if key in line), "")


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Tuple[Path, Dict[str, str]]:
    """A folder with opencv-doc's data files linked in, and an environment with the venv's commands and the
    virtual camera's OpenNI2 tree."""
    if not OPENCV_DATA.is_dir():
        pytest.fail(f"{OPENCV_DATA} is missing: `make deps` installs opencv-doc")
    folder = tmp_path_factory.mktemp("readme")
    for f in OPENCV_DATA.iterdir():
        if f.is_file():
            (folder / f.name).symlink_to(f)
    tree = stereorig.virtual_camera.make_openni2_tree(str(tmp_path_factory.mktemp("oni-tree")))
    env = stereorig.virtual_camera.environment(tree)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["MPLBACKEND"] = "Agg"
    return folder, env


def test_not_run_entries_name_readme_lines() -> None:
    lines = [line for _, block in blocks("sh") for line in block.splitlines()]
    for key in NOT_RUN:
        assert any(key in line for line in lines), f"NOT_RUN entry {key!r} matches no line of README.md"


def test_shell_examples_run_as_written(scratch: Tuple[Path, Dict[str, str]]) -> None:
    folder, env = scratch
    ran = 0
    for first, block in blocks("sh"):
        for offset, line in enumerate(block.splitlines()):
            if not line.strip() or line.lstrip().startswith("#") or not_run_reason(line):
                continue
            result = subprocess.run(
                ["bash", "-c", line], cwd=folder, env=env, capture_output=True, text=True, timeout=600
            )
            assert result.returncode == 0, (
                f"README.md:{first + offset}: `{line}` exited {result.returncode}\n{result.stdout}\n{result.stderr}"
            )
            ran += 1
    assert ran >= 9, f"only {ran} README shell lines ran"
    # What the lines promised is there.
    for output in ("left.yaml", "report.json", "rig", "rectified/left_rect.png", "disp.pfm", "disp.png", "run.oni"):
        assert (folder / output).exists(), output


def test_python_examples_run_as_written(scratch: Tuple[Path, Dict[str, str]]) -> None:
    folder, env = scratch
    found = blocks("python")
    assert len(found) >= 4
    # One interpreter, the blocks in page order; a marker before each names its README line on failure.
    script = "\n".join(f"print('README block at line {first}', flush=True)\n{block}" for first, block in found)
    result = subprocess.run(
        [sys.executable, "-c", script], cwd=folder, env=env, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, f"{result.stdout}\n{result.stderr}"
    assert (folder / "cloud.ply").stat().st_size > 0
