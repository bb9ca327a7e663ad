"""``stereorig convert IN OUT --format ros|opencv|kalibr``: rewrites a calibration file in another format.

OpenCV and Kalibr files hold every camera, the poses between them and (OpenCV) the rectification. A ROS
camera_info file holds one camera: a one-camera input is written to OUT as is; with several cameras OUT
must be an existing directory, which receives cam0.yaml, cam1.yaml, ... A directory OUT works for one
camera too (cam0.yaml). ROS has no place for the poses between cameras: a stereo rectification, when the
input has one, is written as each camera's R and P (R1 P1, R2 P2: what ROS stereo drivers publish), unless
the camera has its own; a note on stderr says what is left out.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

import numpy as np

import stereorig
from stereorig.cli.errors import CliError, Parser, require_file

FORMATS = ("ros", "opencv", "kalibr")


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``convert``."""
    p = commands.add_parser(
        "convert",
        help="convert a calibration file to another format",
        description="Reads IN (any supported format) and writes OUT in --format. A ROS file "
        "holds one camera: for several, give an existing directory as OUT "
        "(it receives cam0.yaml, cam1.yaml, ...).",
    )
    p.add_argument("input", metavar="IN", help="calibration file to read")
    p.add_argument("output", metavar="OUT", help="file to write (for ROS and several cameras: a directory)")
    p.add_argument("--format", "-f", required=True, choices=FORMATS, help="format of OUT")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Converts ``args.input`` to ``args.output``; prints one line per file written."""
    calib = stereorig.load_calibration(require_file(args.input))
    for path in convert(calib, args.output, args.format):
        print(f"wrote {path} ({args.format})")
    return 0


def convert(calib: stereorig.Calibration, output: str, format: str) -> List[str]:
    """Writes ``calib`` to ``output`` in ``format``; returns the files written."""
    cameras: List[stereorig.CameraModel] = list(calib.cameras)
    if format != "ros":
        stereorig.save_calibration(calib, output, format)
        return [output]
    if not cameras:
        raise CliError("the input holds no camera (only extrinsics?): a ROS camera_info file needs one")
    if not os.path.isdir(output):
        if len(cameras) > 1:
            raise CliError(
                f"{output}: not a directory: the input has {len(cameras)} cameras and a ROS "
                "camera_info file holds one; give an existing directory to write one file per camera"
            )
        stereorig.save_camera(cameras[0], output, "ros")
        return [output]
    rect = calib.rectification if len(cameras) == 2 else None
    if list(calib.cam_from_prev):
        what = "only the stereo rectification's R and P are" if rect is not None else "cam_from_prev is not"
        sys.stderr.write(f"stereorig: note: ROS camera_info holds no pose between cameras: {what} written\n")
    written = []
    for i, cam in enumerate(cameras):
        path = os.path.join(output, f"cam{i}.yaml")
        stereorig.save_camera(with_rectification(cam, rect, i), path, "ros")
        written.append(path)
    return written


def with_rectification(
    cam: stereorig.CameraModel, rect: Optional[stereorig.StereoRectification], index: int
) -> stereorig.CameraModel:
    """``cam`` with R, P = R1, P1 (index 0) or R2, P2 (index 1) of ``rect`` if its own R and P are default."""
    default = np.array_equal(cam.R, np.eye(3)) and np.array_equal(cam.P, np.hstack([cam.K, np.zeros((3, 1))]))
    if rect is None or not default:
        return cam
    R, P = (rect.R1, rect.P1) if index == 0 else (rect.R2, rect.P2)
    return stereorig.CameraModel(cam.K, cam.dist, size=cam.size, model=cam.model, R=R, P=P, name=cam.name)
