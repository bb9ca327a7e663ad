"""``stereorig stereo-calibrate --size 9x6 --square 0.025 --left L... --right R... -o DIR``: calibrate a stereo rig.

``stereorig stereo-calibrate ... --bag FILE --left-topic L --right-topic R -o DIR``: the same from a ROS 1 bag,
left and right frames paired by header stamp within --max-skew (median and max skew printed) and thinned to
distinct views of the board (see stereorig.cli.bag_input).

Writes DIR/left.yaml and DIR/right.yaml (ROS camera_info with the rectification R and projection P; the right P
holds Tx = -fx' B), DIR/stereo.yml (OpenCV FileStorage: M1 D1 M2 D2 R T R1 R2 P1 P2 Q) and DIR/report.json (rms,
per_pair_rms, baseline_m, baseline_std_m, rectified_vertical_error_px {rms, max}, dropped pairs).
"""

from __future__ import annotations

import argparse
import json
import os
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

import stereorig
from stereorig.recordings import recording_images
from stereorig.cli.calibrate import MODELS, board_size, positive
from stereorig.cli.bag_input import add_bag_arguments, stereo_views
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.stereo_calibration import StereoCalibration, _pair_name
from stereorig.cli.outputs import output_file, output_folder
from stereorig.files import write_file_atomically


def rectification_alpha(text: str) -> float:
    """argparse type of --alpha: -1 (OpenCV's default) or a number in [0, 1]."""
    try:
        a = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected -1 or a number in [0, 1], got '{text}'") from None
    if not (a == -1.0 or 0.0 <= a <= 1.0):
        raise argparse.ArgumentTypeError(f"expected -1 or a number in [0, 1], got {text}")
    return a


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``stereo-calibrate``."""
    p = commands.add_parser(
        "stereo-calibrate",
        help="calibrate a stereo rig from pairs of board images",
        description="Calibrates both cameras and the rig from image pairs, rectifies, and writes "
        "ROS camera_info files, an OpenCV stereo.yml and a JSON report.",
    )
    p.add_argument("--left", nargs="+", metavar="L", help="left images")
    p.add_argument("--right", nargs="+", metavar="R", help="right images, in the same order")
    p.add_argument(
        "--recording",
        metavar="DIR",
        help="instead of --left/--right: a stereo:// rig recording (stereorig record), its color and color_1 frames",
    )
    p.add_argument("--every", type=int, default=1, metavar="N", help="with --recording or --bag, every N-th pair")
    add_bag_arguments(p, stereo=True)
    p.add_argument("--size", "-s", type=board_size, required=True, metavar="COLSxROWS", help="inner corners (9x6)")
    p.add_argument("--square", "-q", type=positive, required=True, metavar="M", help="square side in metres")
    p.add_argument("--model", "-m", choices=MODELS, default="plumb_bob")
    p.add_argument("--fix-intrinsics", action="store_true", help="keep the mono calibrations, solve the rig only")
    p.add_argument(
        "--alpha",
        type=rectification_alpha,
        default=-1.0,
        metavar="A",
        help="rectification scaling: -1 OpenCV's default, 0 valid pixels only .. 1 all pixels",
    )
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.set_defaults(func=run)


def rectified_vertical_error(
    result: StereoCalibration, rect: stereorig.Rectification, pair_views: Dict[str, Tuple[str, str]]
) -> Dict[str, float]:
    """Vertical disparity of the calibration corners after rectification (rows should align); ``pair_views``:
    pair name -> (left view name, right view name)."""
    lc, rc = result.left_calibration, result.right_calibration
    if lc is None or rc is None:
        return {"rms": float("nan"), "max": float("nan")}
    lmap = dict(zip(lc.view_names, lc.image_points))
    rmap = dict(zip(rc.view_names, rc.image_points))
    dy = []
    for name in result.pair_names:
        a, b = pair_views[name]
        lp, rp = lmap[a], rmap[b]
        if len(lp) != len(rp):
            continue
        yl = result.left.undistort_points(lp, rect.R1, rect.P1)[:, 1]
        yr = result.right.undistort_points(rp, rect.R2, rect.P2)[:, 1]
        dy.append(yl - yr)
    d = np.concatenate(dy) if dy else np.array([np.nan])
    return {"rms": float(np.sqrt(np.mean(d**2))), "max": float(np.max(np.abs(d)))}


def name_views(result: StereoCalibration, left: Sequence[str], right: Sequence[str]) -> Dict[str, Tuple[str, str]]:
    """Gives the views and pairs of in-memory images (stereorig.calibrate_stereo names them "image i" and
    "pair i") the labels ``left[i]``, ``right[i]`` and "left|right"; returns pair name -> (left, right) view."""
    lc, rc = result.left_calibration, result.right_calibration
    for calibration, labels in ((lc, left), (rc, right)):
        if calibration is not None:
            names = {f"image {i}": label for i, label in enumerate(labels)}
            calibration.view_names = [names.get(n, n) for n in calibration.view_names]
            calibration.skipped = [(names.get(n, n), reason) for n, reason in calibration.skipped]
    pairs = {f"pair {i}": f"{a}|{b}" for i, (a, b) in enumerate(zip(left, right))}
    result.pair_names = [pairs.get(n, n) for n in result.pair_names]
    result.dropped = [(pairs.get(n, n), reason) for n, reason in result.dropped]
    return {f"{a}|{b}": (a, b) for a, b in zip(left, right)}


def file_pairs(left: Sequence[str], right: Sequence[str]) -> Dict[str, Tuple[str, str]]:
    """Pair name (stereorig.calibrate_stereo's "left basename|right basename") -> (left path, right path)."""
    return {_pair_name(a, b, i): (a, b) for i, (a, b) in enumerate(zip(left, right))}


def run(args: argparse.Namespace) -> int:
    """Calibrates, rectifies and writes the outputs; prints a summary."""
    if args.every < 1:
        raise CliError("--every: expected a positive integer", 2)
    cols, rows = args.size
    target = stereorig.Chessboard(cols, rows, args.square)
    left: List[Any]
    right: List[Any]
    if args.bag:
        if args.left or args.right or args.recording:
            raise CliError("--bag replaces --left/--right and --recording: give one of them", 2)
        views = stereo_views(args, target)
        left, right = views.images
        left_labels, right_labels = views.labels
    elif args.left_topic or args.right_topic:
        raise CliError("--left-topic/--right-topic: only with --bag FILE", 2)
    elif args.recording:
        if args.left or args.right:
            raise CliError("--recording replaces --left/--right: give one or the other", 2)
        args.left = recording_images(args.recording, "color", 0, args.every)
        args.right = recording_images(args.recording, "color", 1, args.every)
    elif not args.left or not args.right:
        raise CliError("give --left and --right images, --recording DIR or --bag FILE", 2)
    if not args.bag:
        left = [require_file(p) for p in args.left]
        right = [require_file(p) for p in args.right]
        if len(left) != len(right):
            raise CliError(f"--right: expected one image per --left image ({len(left)}), got {len(right)}")
    output_folder(args.out, "-o")
    for name in ("left.yaml", "right.yaml", "stereo.yml", "report.json"):
        output_file(os.path.join(args.out, name), "-o")
    model = "equidistant" if args.model == "fisheye" else args.model
    result = stereorig.calibrate_stereo(left, right, target, model, fix_intrinsics=args.fix_intrinsics)
    pair_views = name_views(result, left_labels, right_labels) if args.bag else file_pairs(left, right)
    rect = stereorig.stereo_rectify(result.left, result.right, result.R, result.T, alpha=args.alpha)
    left_cam, right_cam = rect.left_camera, rect.right_camera
    left_cam.name, right_cam.name = "left", "right"
    stereorig.save_camera(left_cam, os.path.join(args.out, "left.yaml"), "ros")
    stereorig.save_camera(right_cam, os.path.join(args.out, "right.yaml"), "ros")
    stereorig.save_calibration(rect.calibration(), os.path.join(args.out, "stereo.yml"), "opencv")
    report: Dict[str, Any] = result.report()
    report["rectified_vertical_error_px"] = rectified_vertical_error(result, rect, pair_views)
    write_file_atomically(os.path.join(args.out, "report.json"), json.dumps(report, indent=2))
    print(
        f"{len(result.pair_names)} pairs, stereo RMS {result.rms:.4f} px (left {result.rms_left:.4f}, "
        f"right {result.rms_right:.4f})"
    )
    print(
        f"baseline {1000 * result.baseline:.3f} +- {1000 * result.baseline_std:.3f} mm, "
        f"T = {np.array2string(result.T, precision=5)}"
    )
    v = report["rectified_vertical_error_px"]
    print(f"rectified vertical error of the corners: RMS {v['rms']:.4f} px, max {v['max']:.4f} px")
    for name, reason in result.dropped:
        print(f"dropped {name}: {reason}")
    print(f"wrote {args.out}/left.yaml, right.yaml, stereo.yml, report.json")
    return 0
