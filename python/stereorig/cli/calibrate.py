"""``stereorig calibrate --size 9x6 --square 0.025 IMAGE... -o camera.yaml``: calibrate one camera.

``stereorig calibrate ... --bag FILE --topic T -o camera.yaml``: the same from a ROS 1 bag's image topic, its
frames thinned to distinct views of the board (see stereorig.cli.bag_input).

Detects the board in every IMAGE (in parallel; images without a board are listed and skipped), calibrates with
Zhang's start and Levenberg-Marquardt, prints a summary (RMS, worst views flagged, standard deviations,
coverage), writes the camera file (--format ros | opencv | kalibr), and optionally a JSON report and PNG plots.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

import stereorig
from stereorig.recordings import expand_images
from stereorig.calibration import CameraCalibration, parse_robust
from stereorig.cli.bag_input import add_bag_arguments, mono_views
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.cli.progress import Progress
from stereorig.cli.outputs import output_file, output_folder
from stereorig.files import write_file_atomically

MODELS = ("plumb_bob", "rational_polynomial", "equidistant", "fisheye", "pinhole")
FLAG_FACTOR = 1.5  # a view whose RMS exceeds this times the overall RMS is flagged


def board_size(text: str) -> Tuple[int, int]:
    """argparse type of --size: ``COLSxROWS``, e.g. 9x6."""
    parts = text.lower().split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected COLSxROWS such as 9x6, got '{text}'") from None
    if not (3 <= cols <= 1000 and 3 <= rows <= 1000):
        raise argparse.ArgumentTypeError(f"expected 3 to 1000 inner corners per direction (such as 9x6), got '{text}'")
    return cols, rows


def positive(text: str) -> float:
    """argparse type: a positive number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got '{text}'") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a positive number, got '{text}'")
    return value


def robust(text: str) -> str:
    """argparse type of --robust: ``huber[:SCALE]`` or ``cauchy[:SCALE]`` (pixels)."""
    try:
        parse_robust(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e).replace("robust: ", "")) from None
    return text


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``calibrate``."""
    p = commands.add_parser(
        "calibrate",
        help="calibrate a camera from chessboard or ChArUco images",
        description="Detects the board in every IMAGE, calibrates, prints a summary and writes the camera file.",
    )
    p.add_argument(
        "images",
        nargs="*",
        metavar="IMAGE",
        help="pictures of the board, or recording folders (stereorig record) whose colour frames are used",
    )
    p.add_argument(
        "--every",
        type=int,
        default=1,
        metavar="N",
        help="from recordings or a bag, use every N-th frame (default 1: all)",
    )
    add_bag_arguments(p, stereo=False)
    p.add_argument(
        "--size",
        "-s",
        type=board_size,
        required=True,
        metavar="COLSxROWS",
        help="chessboard: inner corners (9x6); charuco: squares (5x7)",
    )
    p.add_argument("--square", "-q", type=positive, required=True, metavar="M", help="square side in metres")
    p.add_argument("--pattern", choices=("chessboard", "charuco"), default="chessboard")
    p.add_argument("--marker", type=positive, metavar="M", help="charuco: marker side in metres (default 0.7 square)")
    p.add_argument("--dictionary", default="DICT_4X4_50", metavar="NAME", help="charuco: aruco dictionary")
    p.add_argument("--model", "-m", choices=MODELS, default="plumb_bob", help="camera model (default plumb_bob)")
    p.add_argument("--fix-principal-point", action="store_true", help="hold cx, cy at the image centre")
    p.add_argument("--fix-aspect-ratio", action="store_true", help="hold fx / fy at 1")
    p.add_argument("--zero-tangent-dist", action="store_true", help="hold p1 = p2 = 0")
    p.add_argument(
        "-k",
        "--radial",
        dest="num_radial",  # the library's name: its errors then name this option
        type=int,
        default=None,
        metavar="N",
        help="number of radial coefficients to estimate (ROS's -k; default: all of the model's)",
    )
    p.add_argument(
        "--fix",
        action="append",
        default=[],
        metavar="NAME",
        help="hold one parameter (fx, fy, cx, cy, k1, ...) at its initial value; repeatable",
    )
    p.add_argument(
        "--robust",
        type=robust,
        default=None,
        metavar="LOSS[:PX]",
        help="robust loss: huber:1.0 or cauchy:0.5 (scale in pixels)",
    )
    p.add_argument(
        "--reject-outliers",
        type=positive,
        default=None,
        metavar="K",
        help="drop corners beyond K sigma and re-solve (each is reported)",
    )
    p.add_argument("-o", "--out", required=True, metavar="FILE", help="camera file to write")
    p.add_argument(
        "--format",
        choices=("ros", "opencv", "kalibr"),
        default=None,
        help="file format (default: opencv for .xml/.json, else ros)",
    )
    p.add_argument("--name", default="camera", help="camera name stored in the file (default 'camera')")
    p.add_argument("--report", metavar="FILE", help="write a JSON report (rms, per_view_rms, rejected, std, ...)")
    p.add_argument("--plots", metavar="DIR", help="write PNG plots (needs matplotlib: pip install stereorig[plots])")
    p.add_argument("--threads", type=int, default=0, metavar="N", help="detection threads (default: all cores)")
    p.set_defaults(func=run)


def make_target(args: argparse.Namespace) -> stereorig.Target:
    cols, rows = args.size
    if args.pattern == "charuco":
        marker = args.marker if args.marker is not None else 0.7 * args.square
        return stereorig.Charuco(cols, rows, args.square, marker, args.dictionary)
    return stereorig.Chessboard(cols, rows, args.square)


def run(args: argparse.Namespace) -> int:
    """Calibrates from ``args.images`` and writes the outputs; prints the summary on stdout."""
    if args.every < 1:
        raise CliError("--every: expected a positive integer", 2)
    target = make_target(args)
    output_file(args.out, "-o", make_folder=True)
    output_file(args.report, "--report")
    if args.plots:
        output_folder(args.plots, "--plots")
    images: List[Any]
    if args.bag:
        if args.images:
            raise CliError("--bag replaces IMAGE...: give one or the other", 2)
        views = mono_views(args, target)
        images, labels = views.images[0], views.labels[0]
    elif args.topic:
        raise CliError("--topic: only with --bag FILE", 2)
    elif not args.images:
        raise CliError("give IMAGE... (or --bag FILE --topic T)", 2)
    else:
        images = [require_file(p) for p in expand_images(args.images, args.every)]
        labels = images
    options: Dict[str, Any] = dict(
        fix_principal_point=args.fix_principal_point,
        fix_aspect_ratio=args.fix_aspect_ratio,
        zero_tangent_dist=args.zero_tangent_dist,
        num_radial=args.num_radial,
        fixed=args.fix,
        robust=args.robust,
        reject_outliers=args.reject_outliers,
    )
    model = "equidistant" if args.model == "fisheye" else args.model
    with Progress(len(images)) as bar:

        def progress(done: int, total: int, name: str) -> None:
            while bar.done < done:
                bar.step(f"detecting {os.path.basename(name)}")

        result = stereorig.calibrate(images, target, model, threads=args.threads, progress=progress, **options)
        bar.clear()
    name_views(result, labels)
    camera = result.camera
    camera.name = args.name
    fmt = args.format or ("opencv" if args.out.lower().endswith((".xml", ".json")) else "ros")
    stereorig.save_camera(camera, args.out, fmt)
    print(summary(result))
    print(f"wrote {args.out} ({fmt})")
    if args.report:
        write_file_atomically(args.report, json.dumps(report(result), indent=2))
        print(f"wrote {args.report}")
    if args.plots:
        try:
            from stereorig.plots import save_calibration_plots

            written = save_calibration_plots(result, args.plots)
        except ImportError as e:
            raise CliError(str(e)) from None
        print(f"wrote {len(written)} plots to {args.plots}")
    return 0


def name_views(result: CameraCalibration, labels: List[str]) -> None:
    """Gives the views of in-memory images (named "image i" by stereorig.calibrate) their labels."""
    names = {f"image {i}": label for i, label in enumerate(labels)}
    result.view_names = [names.get(n, n) for n in result.view_names]
    result.skipped = [(names.get(n, n), reason) for n, reason in result.skipped]


def coverage_scores(result: CameraCalibration) -> Optional[Dict[str, float]]:
    """ROS-style X / Y / size / skew coverage, from the views where the whole board was seen."""
    from stereorig.coverage import coverage

    target = result.target
    if target is None:
        return None
    cols, rows = target.grid_size
    full = [p for p in result.image_points if len(p) == cols * rows]
    if not full:
        return None
    c = coverage(full, result.image_size, (cols, rows))
    return {"x": float(c["x"]), "y": float(c["y"]), "size": float(c["size"]), "skew": float(c["skew"])}


def report(result: CameraCalibration) -> Dict[str, Any]:
    """The JSON report: rms, per_view_rms (image -> px), rejected, std, params, skipped, coverage."""
    out = result.report()
    out["skipped"] = [{"image": n, "reason": r} for n, r in result.skipped]
    out["coverage"] = coverage_scores(result)
    return out


def summary(result: CameraCalibration) -> str:
    """The table printed after calibrating."""
    lines: List[str] = []
    cam = result.camera
    n_corners = sum(len(p) for p in result.image_points)
    lines.append(
        f"model {cam.model}, {result.image_size[0]}x{result.image_size[1]}, {len(result.image_points)} views, "
        f"{n_corners} corners, {len(result.rejected)} rejected"
    )
    lines.append(f"RMS reprojection error: {result.rms:.4f} px")
    lines.append("")
    lines.append(f"{'parameter':<10} {'value':>14} {'std':>12}")
    for name, value in zip(result.param_names, cam.params):
        std = result.std[name]
        held = "" if result.free.get(name, True) else "  (held)"
        lines.append(f"{name:<10} {value:>14.6f} {std:>12.6f}{held}")
    lines.append("")
    lines.append(f"{'view':<40} {'RMS px':>8}")
    limit = FLAG_FACTOR * result.rms
    for name, rms in zip(_display_names(result.view_names), result.per_view_rms):
        flag = "  <- worst" if rms == float(np.max(result.per_view_rms)) else ("  <- high" if rms > limit else "")
        lines.append(f"{_short(name, 40):<40} {rms:>8.4f}{flag}")
    for name, reason in result.skipped:
        lines.append(f"{_short(name, 40):<40} {'skipped':>8}  ({reason})")
    cov = coverage_scores(result)
    if cov is not None:
        lines.append("")
        lines.append("coverage (ROS): " + "  ".join(f"{k} {v:.2f}" for k, v in cov.items()))
    w, h = result.image_size
    u = result.projection_uncertainty(np.array([[(w - 1) / 2, (h - 1) / 2], [0, (h - 1) / 2], [0, 0]]))
    lines.append(
        f"projection uncertainty (1 sigma): centre {u[0]:.3f} px, left edge {u[1]:.3f} px, corner {u[2]:.3f} px"
    )
    return "\n".join(lines)


def _display_names(names: List[str]) -> List[str]:
    """File names without their folder when that keeps them unique."""
    base = [os.path.basename(n) for n in names]
    return base if len(set(base)) == len(base) else names


def _short(text: str, width: int) -> str:
    return text if len(text) <= width else "..." + text[-(width - 3) :]
