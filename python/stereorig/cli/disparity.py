"""``stereorig disparity LEFT RIGHT -o disp.pfm [--png disp.png] [--num-disparities N] [--min-disparity M]
[--paths P] [--block-matcher] [--no-fill] [--calib FILE --cloud cloud.ply]``: dense disparity of a stereo pair.

LEFT and RIGHT are rectified images (or, with --calib, raw images of the calibrated pair: they are rectified
first with its R1/R2 and P1/P2, as OpenCV's stereoRectify defines them). The disparity (float32, NaN where there
is none) goes to -o as PFM (or any float format OpenCV writes: .tif, .exr); --png writes a colour-mapped view
(near warm, far cool, no value black). --cloud reprojects the disparity with the calibration's Q into a coloured
binary PLY (metres when the calibration's baseline is in metres).
"""

from __future__ import annotations

import argparse
from typing import Optional, Tuple

import numpy as np
import numpy.typing as npt

import stereorig
from stereorig.cli.errors import CliError, Parser, require_file
from stereorig.cli.outputs import output_file
from stereorig.colormap import colorize_disparity
from stereorig.pointcloud import write_ply

Image = npt.NDArray[np.generic]


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``disparity``."""
    p = commands.add_parser(
        "disparity",
        help="dense disparity (and a point cloud) of a stereo pair",
        description="Semi-global matching of LEFT and RIGHT into a float disparity map.",
    )
    p.add_argument("left", metavar="LEFT", help="left image")
    p.add_argument("right", metavar="RIGHT", help="right image")
    p.add_argument("-o", "--out", required=True, metavar="FILE", help="disparity output (.pfm, .tif or .exr)")
    p.add_argument("--png", metavar="FILE", help="also write a colour-mapped PNG of the disparity")
    p.add_argument(
        "--num-disparities",
        type=positive_int,
        default=64,
        metavar="N",
        help="number of disparities searched (default 64)",
    )
    p.add_argument("--min-disparity", type=int, default=0, metavar="M", help="smallest disparity (default 0)")
    p.add_argument("--paths", type=int, choices=(4, 5, 8), default=8, help="SGM aggregation paths (default 8)")
    p.add_argument("--block-matcher", action="store_true", help="use the SAD block matcher instead of SGM")
    p.add_argument("--no-fill", action="store_true", help="leave invalid pixels NaN instead of filling them")
    p.add_argument("--calib", metavar="FILE", help="stereo calibration with rectification (R1 R2 P1 P2 Q)")
    p.add_argument("--cloud", metavar="FILE", help="coloured point cloud output (.ply); needs --calib")
    p.set_defaults(func=run)


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got '{text}'") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return v


DISPARITY_FORMATS = (".pfm", ".tif", ".tiff", ".exr")  # the formats that hold float32 disparities


def run(args: argparse.Namespace) -> int:
    """Matches the pair, writes the outputs, prints one line per file."""
    if args.cloud and not args.calib:
        raise CliError("--cloud needs --calib (the reprojection matrix Q comes from the calibration)", 2)
    if not args.out.lower().endswith(DISPARITY_FORMATS):
        raise CliError(f"-o: {args.out}: expected a float image file ({', '.join(DISPARITY_FORMATS)})", 2)
    output_file(args.out, "-o")
    output_file(args.png, "--png")
    output_file(args.cloud, "--cloud")
    left = stereorig.imread(require_file(args.left))
    right = stereorig.imread(require_file(args.right))
    if left.shape != right.shape or left.dtype != right.dtype:
        raise CliError(f"{args.right}: is {describe(right)} but {args.left} is {describe(left)}")
    Q: Optional[npt.NDArray[np.float64]] = None
    if args.calib:
        left, right, Q = rectify_pair(require_file(args.calib), left, right)
    matcher = make_matcher(args)
    disparity = matcher.compute(left, right)
    stereorig.imwrite(args.out, disparity)
    valid = float(np.isfinite(disparity).mean())
    print(f"{args.out}: {disparity.shape[1]} x {disparity.shape[0]} disparity, {100 * valid:.1f}% valid", flush=True)
    if args.png:
        stereorig.imwrite(args.png, colorize_disparity(disparity))
        print(f"{args.png}: colour-mapped disparity", flush=True)
    if args.cloud:
        assert Q is not None
        points = stereorig.reproject_image_to_3d(disparity, Q)
        n = write_ply(args.cloud, points, colours_of(left))
        print(f"{args.cloud}: {n} points", flush=True)
    return 0


def make_matcher(args: argparse.Namespace) -> "stereorig.StereoSGM | stereorig.StereoBlockMatcher":
    """The matcher the options ask for (ValueError naming the option when out of range)."""
    common = dict(min_disparity=args.min_disparity, num_disparities=args.num_disparities, fill=not args.no_fill)
    if args.block_matcher:
        return stereorig.StereoBlockMatcher(**common)
    return stereorig.StereoSGM(paths=args.paths, **common)


def rectify_pair(calib_path: str, left: Image, right: Image) -> Tuple[Image, Image, npt.NDArray[np.float64]]:
    """Both images rectified with the calibration's R1/R2, P1/P2 (output size: the cameras'), and its Q."""
    cal = stereorig.load_calibration(calib_path)
    if len(cal.cameras) < 2:
        raise CliError(f"{calib_path}: holds {len(cal.cameras)} camera(s), a stereo pair needs 2")
    rect = cal.rectification
    if rect is None:
        raise CliError(f"{calib_path}: has no stereo rectification (R1 R2 P1 P2 Q)")
    out = []
    for cam, image, R, P, name in (
        (cal.cameras[0], left, rect.R1, rect.P1, "LEFT"),
        (cal.cameras[1], right, rect.R2, rect.P2, "RIGHT"),
    ):
        h, w = image.shape[:2]
        if (w, h) != tuple(cam.size):
            raise CliError(f"{name}: image is {w} x {h} but the calibration's camera is {cam.size[0]} x {cam.size[1]}")
        out.append(stereorig.Undistorter(cam, new_K=np.asarray(P), R=np.asarray(R))(image))
    return out[0], out[1], np.asarray(rect.Q, dtype=np.float64)


def colours_of(image: Image) -> npt.NDArray[np.uint8]:
    """RGB uint8 colours of an image (grey repeated, 16-bit scaled down)."""
    img: npt.NDArray[np.generic] = image
    if img.dtype == np.uint16:
        img = (img.astype(np.uint32) // 256).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    return np.ascontiguousarray(img[:, :, :3]).astype(np.uint8)


def describe(image: Image) -> str:
    """ "640 x 480 uint8 (3 channels)" and the like."""
    h, w = image.shape[:2]
    c = 1 if image.ndim == 2 else image.shape[2]
    return f"{w} x {h} {image.dtype} ({c} channel{'s' if c > 1 else ''})"


__all__ = ["add_parser", "run", "rectify_pair", "make_matcher"]
