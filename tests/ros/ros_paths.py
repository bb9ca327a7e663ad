"""Where Debian's ROS is, and the rig's time limits. Importing this imports no ROS.

Debian's ROS lives in /usr/lib/python3/dist-packages, next to Debian's NumPy 1: it is put *after* the venv's
site-packages (sys.path here, a sitecustomize for the child processes) so the venv's NumPy 2 wins.
"""

from __future__ import annotations

import sys

ROS_PYTHON = "/usr/lib/python3/dist-packages"
IMAGE_PROC = "/usr/lib/image_proc/image_proc"
START_TIMEOUT = 20.0  # s: master up, nodes connected
RECEIVE_TIMEOUT = 20.0  # s: every output of every frame


def use_ros_python() -> None:
    if ROS_PYTHON not in sys.path:
        sys.path.append(ROS_PYTHON)
