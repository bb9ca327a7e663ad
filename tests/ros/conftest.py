"""Fixtures of the ROS 1 tests: a private rosmaster, launched nodes, this process as a rospy node.

Run as `make test-ros` (or `pytest tests/ros`); a run over all of tests/ skips collecting this folder
(`make test-python` must not need ROS), and nothing here imports ROS before a fixture needs it. The folder
is a package so that this conftest does not shadow tests/conftest.py (whose opencv_data fixture is used).
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import xmlrpc.client
from collections.abc import Iterator
from pathlib import Path
from typing import Callable, Optional

import pytest

from .ros_paths import IMAGE_PROC, ROS_PYTHON, START_TIMEOUT, use_ros_python

NODELET_MANIFEST = """<?xml version="1.0"?>
<package format="2">
  <name>nodelet</name>
  <version>1.10.2</version>
  <description>Manifest only, for pluginlib's package lookup.</description>
  <maintainer email="none@example.invalid">none</maintainer>
  <license>BSD</license>
</package>
"""


def pytest_ignore_collect(collection_path: Path, config: pytest.Config) -> Optional[bool]:
    """Collect these tests only when the command line names this folder or a file in it."""
    here = Path(__file__).parent.resolve()
    for arg in config.args:
        asked = (config.invocation_params.dir / arg.split("::")[0]).resolve()
        if asked == here or here in asked.parents:
            use_ros_python()  # before the test modules import rospy
            return None
    return True


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _stop(process: subprocess.Popen[bytes]) -> None:
    """SIGINT first (ROS nodes shut down cleanly on it), then SIGKILL to the whole process group."""
    if process.poll() is None:
        os.killpg(process.pid, 2)
        try:
            process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, 9)
            process.wait(timeout=5)


@pytest.fixture(scope="session")
def ros_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """Environment of a running private rosmaster on a free loopback port (also set in os.environ)."""
    assert Path(IMAGE_PROC).exists(), "Debian's image_proc is missing: run `make deps`"
    root = tmp_path_factory.mktemp("ros")
    site = root / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(f"import sys\nsys.path.append({ROS_PYTHON!r})\n")
    # Debian ships nodelet's library but not its package.xml, and image_proc's nodelet loader (pluginlib)
    # looks the package up through rospack: a bare manifest on ROS_PACKAGE_PATH is all it needs.
    manifest = root / "packages" / "nodelet" / "package.xml"
    manifest.parent.mkdir(parents=True)
    manifest.write_text(NODELET_MANIFEST)
    port = _free_port()
    env = dict(os.environ)
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=str(root / "home"),
               ROS_LOG_DIR=str(root / "log"), ROS_PACKAGE_PATH=f"{root / 'packages'}:/usr/share",
               PYTHONPATH=os.pathsep.join([str(site), *filter(None, [os.environ.get("PYTHONPATH")])]))
    env.pop("ROS_NAMESPACE", None)
    log = open(root / "rosmaster.log", "wb")
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=log,
                              stderr=subprocess.STDOUT, start_new_session=True)
    try:
        proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            assert master.poll() is None, f"rosmaster exited: {(root / 'rosmaster.log').read_text()}"
            try:
                proxy.getPid("/test")
                break
            except OSError:
                assert time.monotonic() < deadline, "rosmaster did not answer"
                time.sleep(0.05)
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        yield env
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    finally:
        _stop(master)
        log.close()


@pytest.fixture(scope="session")
def launch(ros_env: dict[str, str], tmp_path_factory: pytest.TempPathFactory
           ) -> Iterator[Callable[[list[str], str], subprocess.Popen[bytes]]]:
    """Starts a process in a ROS namespace, its output logged; all are stopped at the end of the session."""
    processes: list[subprocess.Popen[bytes]] = []
    logs = tmp_path_factory.mktemp("logs")

    def start(command: list[str], namespace: str) -> subprocess.Popen[bytes]:
        env = dict(ros_env, ROS_NAMESPACE=namespace)
        log = open(logs / f"{Path(command[0]).name}-{namespace}-{len(processes)}.log", "wb")
        process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        log.close()  # the child holds its own descriptor
        processes.append(process)
        return process

    yield start
    for process in processes:
        _stop(process)


@pytest.fixture(scope="session")
def ros_node(ros_env: dict[str, str]) -> Iterator[None]:
    """This process as a rospy node (init_node works once per process, hence the session scope)."""
    use_ros_python()
    import rospy

    rospy.init_node("stereorig_ros_test", anonymous=True, disable_signals=True)
    yield
    rospy.signal_shutdown("tests done")
