"""Fixtures of the ROS 1 tests: a private rosmaster, launched nodes, this process as a rospy node.

Run as `make test-ros` (or `pytest tests/ros`); a run over all of tests/ skips collecting this folder
(`make test-python` must not need ROS), and nothing here imports ROS before a fixture needs it. The folder
is a package so that this conftest does not shadow tests/conftest.py (whose opencv_data fixture is used).
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Callable, Optional

import pytest

from .ros_master import launch as launch_process
from .ros_master import ros_environment, start_master, stop
from .ros_paths import IMAGE_PROC, use_ros_python


def pytest_ignore_collect(collection_path: Path, config: pytest.Config) -> Optional[bool]:
    """Collect these tests only when the command line names this folder or a file in it."""
    here = Path(__file__).parent.resolve()
    for arg in config.args:
        asked = (config.invocation_params.dir / arg.split("::")[0]).resolve()
        if asked == here or here in asked.parents:
            use_ros_python()  # before the test modules import rospy
            return None
    return True


@pytest.fixture(scope="session")
def ros_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """Environment of a running private rosmaster on a free loopback port (also set in os.environ)."""
    assert Path(IMAGE_PROC).exists(), "Debian's image_proc is missing: run `make deps`"
    root = tmp_path_factory.mktemp("ros")
    env = ros_environment(root)
    master = start_master(env, root / "rosmaster.log")
    try:
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        yield env
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    finally:
        stop(master)


@pytest.fixture(scope="session")
def launch(
    ros_env: dict[str, str], tmp_path_factory: pytest.TempPathFactory
) -> Iterator[Callable[[list[str], str], subprocess.Popen[bytes]]]:
    """Starts a process in a ROS namespace, its output logged; all are stopped at the end of the session."""
    processes: list[subprocess.Popen[bytes]] = []
    logs = tmp_path_factory.mktemp("logs")

    def start(command: list[str], namespace: str) -> subprocess.Popen[bytes]:
        log = logs / f"{Path(command[0]).name}-{namespace}-{len(processes)}.log"
        processes.append(launch_process(command, namespace, ros_env, log))
        return processes[-1]

    yield start
    for process in processes:
        stop(process)


@pytest.fixture(scope="session")
def ros_node(ros_env: dict[str, str]) -> Iterator[None]:
    """This process as a rospy node (init_node works once per process, hence the session scope)."""
    use_ros_python()
    import rospy

    rospy.init_node("stereorig_ros_test", anonymous=True, disable_signals=True)
    yield
    rospy.signal_shutdown("tests done")
