"""``stereorig rectify --calib DIR LEFT RIGHT -o OUT``: rectified images and a side-by-side picture with lines.

DIR is what ``stereorig stereo-calibrate`` wrote (its stereo.yml), or any OpenCV stereo file holding both cameras
and R, T. Writes OUT/left_rect.png, OUT/right_rect.png and OUT/side_by_side.png (horizontal lines every 32 rows:
matching points lie on the same line).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import stereorig
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.cli.outputs import output_file, output_folder
from stereorig.cli.stereo_calibrate import rectification_alpha


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``rectify``."""
    p = commands.add_parser("rectify", help="rectify a stereo pair", description=__doc__.splitlines()[0])
    p.add_argument("--calib", required=True, metavar="DIR|FILE", help="stereo-calibrate's directory or a stereo.yml")
    p.add_argument("left", metavar="LEFT")
    p.add_argument("right", metavar="RIGHT")
    p.add_argument("-o", "--out", required=True, metavar="OUT")
    p.add_argument(
        "--alpha",
        type=rectification_alpha,
        default=-1.0,
        metavar="A",
        help="rectification scaling (see stereo-calibrate)",
    )
    p.set_defaults(func=run)


def load_rig(path: str) -> stereorig.Calibration:
    """The Calibration of a stereo-calibrate directory or file; a CliError unless it has two cameras and R, T."""
    if os.path.isdir(path):
        path = os.path.join(path, "stereo.yml")
    calib = stereorig.load_calibration(require_file(path))
    if len(calib.cameras) < 2 or not calib.cam_from_prev:
        raise CliError(f"{path}: expected two cameras and their R, T (a stereo calibration)")
    return calib


def side_by_side(left: np.ndarray, right: np.ndarray, step: int = 32) -> np.ndarray:
    """Both images next to each other (RGB) with a red line every ``step`` rows."""

    def rgb(a: np.ndarray) -> np.ndarray:
        a = a if a.dtype == np.uint8 else (a / max(1, a.max()) * 255).astype(np.uint8)
        return np.repeat(a[:, :, None], 3, axis=2) if a.ndim == 2 else a[:, :, :3]

    out = np.concatenate([rgb(left), rgb(right)], axis=1).copy()
    out[::step, :, :] = (255, 32, 32)
    return out


def run(args: argparse.Namespace) -> int:
    calib = load_rig(args.calib)
    pose = calib.cam_from_prev[0]
    left_cam, right_cam = calib.cameras[0], calib.cameras[1]
    rect = stereorig.stereo_rectify(left_cam, right_cam, pose.R, pose.t, alpha=args.alpha)
    a = stereorig.imread(require_file(args.left))
    b = stereorig.imread(require_file(args.right))
    for name, img, cam in (("LEFT", a, left_cam), ("RIGHT", b, right_cam)):
        if (img.shape[1], img.shape[0]) != tuple(cam.size):
            raise CliError(f"{name}: image is {img.shape[1]}x{img.shape[0]}, the camera {cam.size[0]}x{cam.size[1]}")
    output_folder(args.out, "-o")
    names = ("left_rect.png", "right_rect.png", "side_by_side.png")
    for name in names:
        output_file(os.path.join(args.out, name), "-o")
    la, rb = rect.rectify(a, b)
    for name, img in (("left_rect.png", la), ("right_rect.png", rb), ("side_by_side.png", side_by_side(la, rb))):
        stereorig.imwrite(os.path.join(args.out, name), img)
        print(f"wrote {os.path.join(args.out, name)}")
    return 0
