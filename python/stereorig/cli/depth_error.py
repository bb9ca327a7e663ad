"""``stereorig depth-error --focal F --baseline B [--sigma-d S] [--step Q] [--rig CALIB [--rig-sigma-d S]]
[--range 0.5:5] -o plot.png``: depth error against distance.

Draws, on one log-scaled axis, the random depth error sigma_Z = Z^2 sigma_d / (f b) and the spacing of the depth
levels (disparity quantization step Q; Kinect: 1/8 px) of a triangulating sensor with focal length F (px) and
baseline B (m); with --rig, also sigma_Z of a calibrated stereo rig (f and B from its rectified P1/P2, the
matcher's sigma_d from --rig-sigma-d). Prints the same numbers as a table at a few distances. Needs matplotlib
for the plot (``pip install stereorig[plots]``); -o is optional when only the table is wanted.
"""

from __future__ import annotations

import argparse
import os
from typing import Any, List, Tuple

import numpy as np

import stereorig
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.cli.outputs import output_file
from stereorig.depth import DEFAULT_STEREO_SIGMA_D, rig_error_model
from stereorig.files import save_figure


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``depth-error``."""
    p = commands.add_parser(
        "depth-error",
        help="plot depth error against distance (sensor and stereo rig)",
        description="Random error and quantization step of depth against distance for a "
        "triangulating depth sensor, optionally beside a calibrated stereo rig.",
    )
    p.add_argument("--focal", type=positive, required=True, metavar="F", help="focal length in pixels (Kinect: 580)")
    p.add_argument("--baseline", type=positive, required=True, metavar="B", help="baseline in metres (Kinect: 0.075)")
    p.add_argument(
        "--sigma-d",
        type=non_negative,
        default=0.07,
        metavar="S",
        help="disparity noise in pixels (default 0.07: ~4 cm at 5 m with Kinect geometry)",
    )
    p.add_argument(
        "--step",
        type=non_negative,
        default=0.125,
        metavar="Q",
        help="disparity quantization step in pixels (default 1/8, the Kinect's; 0 = none)",
    )
    p.add_argument("--rig", metavar="CALIB", help="stereo calibration file (two cameras, rectification optional)")
    p.add_argument(
        "--rig-sigma-d",
        type=non_negative,
        default=DEFAULT_STEREO_SIGMA_D,
        metavar="S",
        help=f"the rig's matcher disparity noise in pixels (default {DEFAULT_STEREO_SIGMA_D})",
    )
    p.add_argument(
        "--range",
        type=distance_range,
        default=(0.5, 5.0),
        metavar="NEAR:FAR",
        help="distances in metres (default 0.5:5)",
    )
    p.add_argument("-o", "--out", metavar="PNG", help="plot file (.png)")
    p.set_defaults(func=run)


def positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got '{text}'") from None
    if not (v > 0 and np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return v


def non_negative(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got '{text}'") from None
    if not (v >= 0 and np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text}")
    return v


def distance_range(text: str) -> Tuple[float, float]:
    parts = text.split(":")
    try:
        near, far = (float(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NEAR:FAR in metres, got '{text}'") from None
    if not (0 < near < far and np.isfinite(far)):
        raise argparse.ArgumentTypeError(f"expected 0 < NEAR < FAR, got '{text}'")
    return near, far


def curves(args: argparse.Namespace) -> Tuple[np.ndarray, List[Tuple[str, np.ndarray, str]]]:
    """(distances, [(label, values in metres, line style)]) of everything drawn."""
    z = np.linspace(args.range[0], args.range[1], 200)
    sensor = stereorig.DepthErrorModel(args.focal, args.baseline, args.sigma_d, args.step)
    lines = [
        (
            f"sensor sigma_Z (f {args.focal:g} px, b {args.baseline * 100:g} cm, sigma_d {args.sigma_d:g} px)",
            np.asarray(sensor.sigma(z)),
            "-",
        )
    ]
    if args.step > 0:
        lines.append(
            (f"sensor quantization step ({args.step:g} px disparity)", np.asarray(sensor.quantization_step(z)), "--")
        )
    if args.rig:
        rig = rig_error_model(require_file(args.rig), args.rig_sigma_d)
        lines.append(
            (
                f"stereo rig sigma_Z (f {rig.focal_px:.0f} px, B {rig.baseline * 100:.1f} cm, "
                f"sigma_d {args.rig_sigma_d:g} px)",
                np.asarray(rig.sigma(z)),
                "-",
            )
        )
    return z, lines


def run(args: argparse.Namespace) -> int:
    """Prints the table and writes the plot."""
    output_file(args.out, "-o")
    z, lines = curves(args)
    table_z = np.unique(np.round(np.linspace(args.range[0], args.range[1], 6), 3))
    headers = ["Z (m)"] + [label.split(" (")[0] + " (mm)" for label, _, _ in lines]
    print("  ".join(f"{h:>28}" if i else f"{h:>6}" for i, h in enumerate(headers)))
    for zt in table_z:
        row = [f"{zt:6.2f}"] + [f"{1000 * float(np.interp(zt, z, v)):28.2f}" for _, v, _ in lines]
        print("  ".join(row))
    if args.out:
        write_plot(args.out, z, lines)
        print(f"{args.out}: depth error plot", flush=True)
    return 0


def write_plot(path: str, z: np.ndarray, lines: List[Tuple[str, np.ndarray, str]]) -> None:
    """PNG on matplotlib's Agg canvas (no pyplot, as stereorig.plots does)."""
    if not path.lower().endswith(".png"):
        raise CliError(f"-o: expected a .png file name, got '{path}'", 2)
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:
        raise CliError("depth-error plots need matplotlib, which is not installed: pip install stereorig[plots]") from e
    fig: Any = Figure(figsize=(7.5, 4.8), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for label, values, style in lines:
        ax.plot(z, values * 1000.0, style, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("distance Z (m)")
    ax.set_ylabel("depth error (mm)")
    ax.set_title("Depth error against distance: sigma_Z = Z^2 sigma_d / (f b)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise CliError(f"-o: directory {directory} does not exist")
    save_figure(fig, path)


__all__: List[str] = ["add_parser", "run"]
