"""``stereorig stereo-calibrate --size 9x6 --square 0.025 --left L... --right R... -o DIR``: calibrate a stereo rig.

Writes DIR/left.yaml and DIR/right.yaml (ROS camera_info with the rectification R and projection P; the right P
holds Tx = -fx' B), DIR/stereo.yml (OpenCV FileStorage: M1 D1 M2 D2 R T R1 R2 P1 P2 Q) and DIR/report.json (rms,
per_pair_rms, baseline_m, baseline_std_m, rectified_vertical_error_px {rms, max}, dropped pairs).
"""
from __future__ import annotations

import argparse
import json
import os
from typing import Any, Dict

import numpy as np

import stereorig
from stereorig.recordings import recording_images
from stereorig.cli.calibrate import MODELS, board_size, positive
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.stereo_calibration import StereoCalibration


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``stereo-calibrate``."""
    p = commands.add_parser("stereo-calibrate", help="calibrate a stereo rig from pairs of board images",
                            description="Calibrates both cameras and the rig from image pairs, rectifies, and writes "
                                        "ROS camera_info files, an OpenCV stereo.yml and a JSON report.")
    p.add_argument("--left", nargs="+", metavar="L", help="left images")
    p.add_argument("--right", nargs="+", metavar="R", help="right images, in the same order")
    p.add_argument("--recording", metavar="DIR",
                   help="instead of --left/--right: a stereo:// rig recording (stereorig record), its color and "
                        "color_1 frames")
    p.add_argument("--every", type=int, default=1, metavar="N", help="with --recording, every N-th pair")
    p.add_argument("--size", "-s", type=board_size, required=True, metavar="COLSxROWS", help="inner corners (9x6)")
    p.add_argument("--square", "-q", type=positive, required=True, metavar="M", help="square side in metres")
    p.add_argument("--model", "-m", choices=MODELS, default="plumb_bob")
    p.add_argument("--fix-intrinsics", action="store_true", help="keep the mono calibrations, solve the rig only")
    p.add_argument("--alpha", type=float, default=-1.0, metavar="A",
                   help="rectification scaling: -1 OpenCV's default, 0 valid pixels only .. 1 all pixels")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.set_defaults(func=run)


def rectified_vertical_error(result: StereoCalibration, rect: stereorig.Rectification) -> Dict[str, float]:
    """Vertical disparity of the calibration corners after rectification (rows should align)."""
    lc, rc = result.left_calibration, result.right_calibration
    if lc is None or rc is None:
        return {"rms": float("nan"), "max": float("nan")}
    lmap = dict(zip(lc.view_names, lc.image_points))
    rmap = dict(zip(rc.view_names, rc.image_points))
    dy = []
    for name in result.pair_names:
        a, b = name.split("|")
        lp = next(v for k, v in lmap.items() if os.path.basename(k) == a)
        rp = next(v for k, v in rmap.items() if os.path.basename(k) == b)
        if len(lp) != len(rp):
            continue
        yl = result.left.undistort_points(lp, rect.R1, rect.P1)[:, 1]
        yr = result.right.undistort_points(rp, rect.R2, rect.P2)[:, 1]
        dy.append(yl - yr)
    d = np.concatenate(dy) if dy else np.array([np.nan])
    return {"rms": float(np.sqrt(np.mean(d**2))), "max": float(np.max(np.abs(d)))}


def run(args: argparse.Namespace) -> int:
    """Calibrates, rectifies and writes the outputs; prints a summary."""
    if args.recording:
        if args.left or args.right:
            raise CliError("--recording replaces --left/--right: give one or the other", 2)
        if args.every < 1:
            raise CliError("--every: expected a positive integer", 2)
        args.left = recording_images(args.recording, "color", 0, args.every)
        args.right = recording_images(args.recording, "color", 1, args.every)
    elif not args.left or not args.right:
        raise CliError("give --left and --right images, or --recording DIR", 2)
    left = [require_file(p) for p in args.left]
    right = [require_file(p) for p in args.right]
    if len(left) != len(right):
        raise CliError(f"--right: expected one image per --left image ({len(left)}), got {len(right)}")
    model = "equidistant" if args.model == "fisheye" else args.model
    cols, rows = args.size
    result = stereorig.calibrate_stereo(left, right, stereorig.Chessboard(cols, rows, args.square), model,
                                        fix_intrinsics=args.fix_intrinsics)
    rect = stereorig.stereo_rectify(result.left, result.right, result.R, result.T, alpha=args.alpha)
    os.makedirs(args.out, exist_ok=True)
    left_cam, right_cam = rect.left_camera, rect.right_camera
    left_cam.name, right_cam.name = "left", "right"
    stereorig.save_camera(left_cam, os.path.join(args.out, "left.yaml"), "ros")
    stereorig.save_camera(right_cam, os.path.join(args.out, "right.yaml"), "ros")
    stereorig.save_calibration(rect.calibration(), os.path.join(args.out, "stereo.yml"), "opencv")
    report: Dict[str, Any] = result.report()
    report["rectified_vertical_error_px"] = rectified_vertical_error(result, rect)
    with open(os.path.join(args.out, "report.json"), "w", encoding="utf-8") as f:
        json.dump(report, f, indent=2)
    print(f"{len(result.pair_names)} pairs, stereo RMS {result.rms:.4f} px (left {result.rms_left:.4f}, "
          f"right {result.rms_right:.4f})")
    print(f"baseline {1000 * result.baseline:.3f} +- {1000 * result.baseline_std:.3f} mm, "
          f"T = {np.array2string(result.T, precision=5)}")
    v = report["rectified_vertical_error_px"]
    print(f"rectified vertical error of the corners: RMS {v['rms']:.4f} px, max {v['max']:.4f} px")
    for name, reason in result.dropped:
        print(f"dropped {name}: {reason}")
    print(f"wrote {args.out}/left.yaml, right.yaml, stereo.yml, report.json")
    return 0
