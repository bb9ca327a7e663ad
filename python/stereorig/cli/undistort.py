"""``stereorig undistort --camera FILE IMAGE... -o DIR [--gray] [--alpha A]``: undistorted copies of images.

Each IMAGE is undistorted with the camera's model (new_K = K, or optimal_new_K(A) with --alpha), then with
--gray converted to gray with the ITU-R BT.601 weights (0.299 R + 0.587 G + 0.114 B, stereorig.color's
arithmetic: OpenCV's), and written to DIR/<name of IMAGE> (same name and extension; DIR is created if needed). An image
whose size is not the camera's, or an output that would overwrite its input, is an error.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List

import numpy as np
import numpy.typing as npt

import stereorig
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.cli.outputs import output_file, output_folder
from stereorig.cli.progress import Progress


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``undistort``."""
    p = commands.add_parser(
        "undistort",
        help="undistort images (and convert them to grey)",
        description="Writes DIR/<name> for each IMAGE: undistorted with the camera of FILE, "
        "optionally converted to grey (ITU-R BT.601 weights).",
    )
    p.add_argument("--camera", "-c", required=True, metavar="FILE", help="calibration file of the camera")
    p.add_argument(
        "--index", type=camera_index, default=0, metavar="N", help="which camera of FILE (0 = first/left, the default)"
    )
    p.add_argument("images", nargs="+", metavar="IMAGE", help="images taken by that camera")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--gray", action="store_true", help="write gray images (BT.601 weights)")
    p.add_argument("--grey", action=DeprecatedGrey, nargs=0, help=argparse.SUPPRESS)
    p.add_argument(
        "--alpha",
        type=alpha_value,
        metavar="A",
        default=None,
        help="use optimal_new_K(A) as the new camera matrix: 0 keeps only valid pixels, "
        "1 keeps every source pixel (default: keep K)",
    )
    p.set_defaults(func=run)


class DeprecatedGrey(argparse.Action):
    """--grey: the old spelling of --gray, kept one release; it says so."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, *args: object) -> None:
        sys.stderr.write("stereorig: warning: --grey is deprecated: use --gray\n")
        namespace.gray = True


def camera_index(text: str) -> int:
    """argparse type of --index: 0 (the first camera) or more."""
    try:
        i = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a camera number 0, 1, ..., got '{text}'") from None
    if i < 0:
        raise argparse.ArgumentTypeError(f"expected a camera number 0, 1, ..., got {text}")
    return i


def alpha_value(text: str) -> float:
    """argparse type of --alpha: a number in [0, 1]."""
    try:
        a = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got '{text}'") from None
    if not 0.0 <= a <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text}")
    return a


def run(args: argparse.Namespace) -> int:
    """Undistorts every image of ``args.images``; prints one line per image written."""
    cam = stereorig.load_camera(require_file(args.camera), args.index)
    new_K = None if args.alpha is None else cam.optimal_new_K(args.alpha)[0]
    undistorter = stereorig.Undistorter(cam, new_K)  # maps built once for every image
    images: List[str] = [require_file(p) for p in args.images]
    names = [os.path.basename(p) for p in images]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise CliError(f"several images named {', '.join(repeated)}: their outputs would overwrite each other")
    output_folder(args.out, "-o")
    for src in images:
        output_file(output_path(src, args.out), "-o")
    with Progress(len(images)) as progress:
        for src in images:
            progress.step(os.path.basename(src))
            dst = output_path(src, args.out)
            image = undistort_image(undistorter, stereorig.imread(src), gray=args.gray, name=src)
            stereorig.imwrite(dst, image)
            progress.clear()
            print(f"{src} -> {dst} ({describe_image(image)})", flush=True)
    return 0


def undistort_image(
    undistorter: stereorig.Undistorter, image: npt.NDArray[np.generic], gray: bool = False, name: str = "image"
) -> npt.NDArray[np.generic]:
    """``image`` undistorted (then grey if ``gray``); a :class:`CliError` if its size is not the camera's."""
    cam = undistorter.camera
    height, width = image.shape[:2]
    if (width, height) != tuple(cam.size):
        raise CliError(
            f"{name}: image is {width} x {height} but the camera is calibrated for {cam.size[0]} x {cam.size[1]}"
        )
    out: npt.NDArray[np.generic] = undistorter(image)
    return to_gray(out) if gray else out


def to_gray(image: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
    """BT.601 gray of an RGB(A) image (stereorig.color.rgb_to_gray), same dtype; a gray image as is."""
    if image.ndim == 2:
        return image
    if image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"expected a gray, RGB or RGBA image, got shape {image.shape}")
    gray: npt.NDArray[np.generic] = stereorig.color.rgb_to_gray(image[..., :3])
    return gray


def output_path(src: str, out_dir: str) -> str:
    """DIR/<basename of src>; a :class:`CliError` if that is ``src`` itself."""
    dst = os.path.join(out_dir, os.path.basename(src))
    if os.path.exists(dst) and os.path.samefile(src, dst):
        raise CliError(f"{dst}: would overwrite the input image; choose another output directory")
    return dst


def describe_image(image: npt.NDArray[np.generic]) -> str:
    """ "640 x 480 grey uint8" and the like."""
    height, width = image.shape[:2]
    kind = "grey" if image.ndim == 2 else {3: "RGB", 4: "RGBA"}.get(image.shape[2], f"{image.shape[2]}-channel")
    return f"{width} x {height} {kind} {image.dtype}"
