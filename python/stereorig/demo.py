"""``python -m stereorig.demo --out DIR``: the built-in demonstration, run by ``make demo``.

Uses Debian opencv-doc's sample data: calibrates the left camera from left01..left14.jpg (printing the table
and writing DIR/left_camera.yaml), undistorts left01..left14.jpg with it (missing ones,
such as left10, are skipped) into DIR/undistorted/leftNN.png and writes DIR/side_by_side.png (left01
original | undistorted, with straight reference lines), then matches opencv-doc's Aloe stereo pair into
DIR/aloe_disparity.png and DIR/aloe_cloud.ply. Each stage is a function of :class:`Demo` listed in
:data:`STEPS`: later stages (calibration, rectification, depth) are added there.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import stereorig
from stereorig.cli.errors import describe
from stereorig.cli.progress import Progress

OPENCV_DATA = Path("/usr/share/doc/opencv-doc/examples/data")
LEFT_IMAGES = tuple(f"left{i:02d}.jpg" for i in range(1, 15))
LINE_COLOUR = (255, 32, 32)
SEPARATOR = 8  # pixels of white between the two halves of the side-by-side image

Image = npt.NDArray[np.generic]  # uint8 here: opencv-doc's images


class DemoError(Exception):
    """A failure the demo reports as one line (missing data, unexpected images)."""


@dataclass
class Demo:
    """State shared by the steps: where to read and write, and what earlier steps produced."""

    out: Path
    data: Path = OPENCV_DATA
    camera: Optional[stereorig.CameraModel] = None
    originals: Dict[str, Image] = field(default_factory=dict)
    undistorted: Dict[str, Image] = field(default_factory=dict)
    written: List[Path] = field(default_factory=list)

    def log(self, message: str = "") -> None:
        """Prints a line of the demo's report."""
        print(message, flush=True)

    def write(self, path: Path, image: npt.ArrayLike) -> None:
        """Writes an image (creating its folder) and records it."""
        path.parent.mkdir(parents=True, exist_ok=True)
        stereorig.imwrite(path, image)
        self.written.append(path)


def require_data(data: Path, names: Sequence[str] = ("left_intrinsics.yml", "left01.jpg")) -> None:
    """A :class:`DemoError` telling the user to run ``make deps`` if opencv-doc's files are absent."""
    missing = [n for n in names if not (data / n).is_file()]
    if missing:
        raise DemoError(
            f"OpenCV sample data not found ({data / missing[0]}): install Debian's opencv-doc with `make deps`"
        )


def calibrate_left_camera(demo: Demo) -> None:
    """Calibrates the camera from opencv-doc's left01..14.jpg (9x6, 25 mm), prints the table, writes
    out/left_camera.yaml (ROS camera_info) and uses that camera for the next steps; compares with the
    left_intrinsics.yml OpenCV's own sample pipeline produced."""
    from stereorig.cli.calibrate import summary

    require_data(demo.data)
    images = [demo.data / n for n in LEFT_IMAGES if (demo.data / n).is_file()]
    result = stereorig.calibrate([str(p) for p in images], stereorig.Chessboard(9, 6, 0.025))
    demo.camera = result.camera
    demo.camera.name = "left"
    path = demo.out / "left_camera.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    stereorig.save_camera(demo.camera, path, "ros")
    demo.written.append(path)
    demo.log(f"calibration of {len(images)} images of opencv-doc's left set:")
    for line in summary(result).splitlines():
        demo.log("  " + line)
    reference = stereorig.load_camera(demo.data / "left_intrinsics.yml")
    demo.log(
        f"  OpenCV's sample result (left_intrinsics.yml): fx {reference.params[0]:.3f} fy {reference.params[1]:.3f} "
        f"cx {reference.params[2]:.3f} cy {reference.params[3]:.3f}"
    )


def undistort_left_images(demo: Demo) -> None:
    """Undistorts every leftNN.jpg present into out/undistorted/leftNN.png."""
    undistort = stereorig.Undistorter(_camera(demo))  # maps built once for all images
    present = [n for n in LEFT_IMAGES if (demo.data / n).is_file()]
    skipped = [n for n in LEFT_IMAGES if n not in present]
    with Progress(len(present)) as progress:
        for name in present:
            progress.step(name)
            image = stereorig.imread(demo.data / name, "gray")
            demo.originals[name] = image
            demo.undistorted[name] = undistort(image)
            demo.write(demo.out / "undistorted" / (Path(name).stem + ".png"), demo.undistorted[name])
    demo.log(
        f"undistorted {len(present)} images into {demo.out / 'undistorted'}"
        + (f" (skipped, not in opencv-doc: {', '.join(skipped)})" if skipped else "")
    )


def side_by_side(demo: Demo) -> None:
    """out/side_by_side.png: left01 original | undistorted, both with the same straight lines drawn."""
    name = LEFT_IMAGES[0]
    if name not in demo.undistorted:
        raise DemoError(f"{name} was not undistorted: it is needed for the side-by-side image")
    halves = [with_reference_lines(to_rgb(demo.originals[name])), with_reference_lines(to_rgb(demo.undistorted[name]))]
    height = halves[0].shape[0]
    gap = np.full((height, SEPARATOR, 3), 255, dtype=np.uint8)
    path = demo.out / "side_by_side.png"
    demo.write(path, np.concatenate([halves[0], gap, halves[1]], axis=1))
    demo.log(f"side by side: {path} ({name} original | undistorted; lines are straight)")


# Aloe (Middlebury 2006, in opencv-doc) has no calibration file: a nominal reprojection matrix for the point cloud,
# with the published focal length of the full-size set (3740 px), its 160 mm baseline and the principal point
# at the image centre. The x-offset between the two principal points is not known here (taken as 0), so the
# cloud's shape is right but its depth scale is nominal.
ALOE_FOCAL_PX = 3740.0
ALOE_BASELINE_M = 0.160
ALOE_DISPARITIES = 256  # full size: ground truth reaches 211 px


def aloe_nominal_Q(width: int, height: int) -> npt.NDArray[np.float64]:
    """OpenCV-style Q for Aloe's nominal geometry: (X, Y, Z, W) = Q (x, y, d, 1), Z = f B / d."""
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    return np.array([[1.0, 0, 0, -cx], [0, 1.0, 0, -cy], [0, 0, 0, ALOE_FOCAL_PX], [0, 0, 1.0 / ALOE_BASELINE_M, 0]])


def aloe_disparity(demo: Demo) -> None:
    """Dense disparity of opencv-doc's Aloe pair (SGM defaults, 256 disparities): a colour-mapped PNG, a
    coloured point cloud, and bad-2.0 / density against aloeGT.png."""
    from stereorig.colormap import colorize_disparity
    from stereorig.pointcloud import write_ply

    require_data(demo.data, ("aloeL.jpg", "aloeR.jpg", "aloeGT.png"))
    left = stereorig.imread(demo.data / "aloeL.jpg", "color")
    right = stereorig.imread(demo.data / "aloeR.jpg", "color")
    gt = stereorig.imread(demo.data / "aloeGT.png", "gray").astype(np.float64)  # pixels, 0 = unknown
    matcher = stereorig.StereoSGM(num_disparities=ALOE_DISPARITIES)
    t0 = time.perf_counter()
    disparity = matcher.compute(left, right)
    seconds = time.perf_counter() - t0
    height, width = disparity.shape
    demo.write(demo.out / "aloe_disparity.png", colorize_disparity(disparity))
    cloud = demo.out / "aloe_cloud.ply"
    points = stereorig.reproject_image_to_3d(disparity, aloe_nominal_Q(width, height))
    n = write_ply(cloud, points, left)
    demo.written.append(cloud)
    known = gt > 0
    valid = known & np.isfinite(disparity)
    bad = (known & ~valid).sum() + (np.abs(disparity[valid] - gt[valid]) > 2.0).sum()
    demo.log(
        f"aloe: {width} x {height}, {ALOE_DISPARITIES} disparities, 8-path SGM in {seconds:.2f} s: "
        f"bad-2.0 {100 * bad / known.sum():.1f}% of ground-truth pixels, density {100 * valid.sum() / known.sum():.1f}%"
    )
    demo.log(
        f"aloe: disparity {demo.out / 'aloe_disparity.png'}, point cloud {cloud} ({n} points, nominal Q: "
        f"f = {ALOE_FOCAL_PX:.0f} px, baseline {1000 * ALOE_BASELINE_M:.0f} mm)"
    )


def stereo_rig(demo: Demo) -> None:
    """Calibrates opencv-doc's stereo set (left/rightNN.jpg), rectifies pair 01 and writes
    out/stereo/{left.yaml, right.yaml, stereo.yml, report.json} and out/stereo/rectified_01.png (lines every
    32 rows: matching points share a row)."""
    from stereorig.cli.rectify import side_by_side
    from stereorig.cli.stereo_calibrate import file_pairs, rectified_vertical_error

    lefts = [demo.data / n for n in LEFT_IMAGES if (demo.data / n).is_file()]
    rights = [demo.data / n.name.replace("left", "right") for n in lefts]
    result = stereorig.calibrate_stereo(
        [str(p) for p in lefts], [str(p) for p in rights], stereorig.Chessboard(9, 6, 0.025)
    )
    rect = stereorig.stereo_rectify(result.left, result.right, result.R, result.T)
    out = demo.out / "stereo"
    out.mkdir(parents=True, exist_ok=True)
    rect.left_camera.name, rect.right_camera.name = "left", "right"
    stereorig.save_camera(rect.left_camera, out / "left.yaml", "ros")
    stereorig.save_camera(rect.right_camera, out / "right.yaml", "ros")
    stereorig.save_calibration(rect.calibration(), out / "stereo.yml", "opencv")
    demo.written += [out / "left.yaml", out / "right.yaml", out / "stereo.yml"]
    vertical = rectified_vertical_error(result, rect, file_pairs([str(p) for p in lefts], [str(p) for p in rights]))
    a = stereorig.imread(lefts[0], "gray")
    b = stereorig.imread(rights[0], "gray")
    la, rb = rect.rectify(a, b)
    demo.write(out / "rectified_01.png", side_by_side(la, rb))
    demo.log(
        f"stereo: {len(result.pair_names)} pairs, RMS {result.rms:.4f} px (OpenCV's sample: 0.444), baseline "
        f"{1000 * result.baseline:.2f} +- {1000 * result.baseline_std:.2f} mm"
    )
    demo.log(
        f"stereo: rectified corners' vertical error RMS {vertical['rms']:.4f} px, max {vertical['max']:.4f} px; "
        f"{out / 'rectified_01.png'}"
    )


STEPS: Tuple[Tuple[str, Callable[[Demo], None]], ...] = (
    ("calibrate", calibrate_left_camera),
    ("undistort", undistort_left_images),
    ("side by side", side_by_side),
    ("stereo rig", stereo_rig),
    ("aloe disparity", aloe_disparity),
)


def run(out: Path, data: Path = OPENCV_DATA, steps: Sequence[Tuple[str, Callable[[Demo], None]]] = STEPS) -> Demo:
    """Runs ``steps`` in order and prints the report; returns the final state."""
    demo = Demo(out=out, data=data)
    start = time.perf_counter()
    for title, step in steps:
        t0 = time.perf_counter()
        step(demo)
        demo.log(f"[{title}: {time.perf_counter() - t0:.2f} s]")
        demo.log()
    demo.log(f"wrote {len(demo.written)} files:")
    for path in demo.written:
        demo.log(f"  {path}")
    demo.log(f"done in {time.perf_counter() - start:.2f} s")
    return demo


def to_rgb(image: Image) -> Image:
    """A grey image as RGB (RGB is returned as is)."""
    return np.repeat(image[:, :, None], 3, axis=2) if image.ndim == 2 else image.copy()


def with_reference_lines(image: Image, fractions: Sequence[float] = (0.1, 0.5, 0.9), thickness: int = 2) -> Image:
    """``image`` (RGB) with horizontal and vertical lines at ``fractions`` of its size, drawn in place."""
    height, width = image.shape[:2]
    for f in fractions:
        y, x = round(f * (height - 1)), round(f * (width - 1))
        draw_line(image, (0, y), (width - 1, y), LINE_COLOUR, thickness)
        draw_line(image, (x, 0), (x, height - 1), LINE_COLOUR, thickness)
    return image


def draw_line(
    image: Image, p0: Tuple[int, int], p1: Tuple[int, int], colour: Tuple[int, int, int], thickness: int = 1
) -> None:
    """Draws the segment p0-p1 (pixel (x, y) ends) into an RGB image, clipped to it."""
    n = max(abs(p1[0] - p0[0]), abs(p1[1] - p0[1])) + 1
    xs = np.rint(np.linspace(p0[0], p1[0], n)).astype(np.intp)
    ys = np.rint(np.linspace(p0[1], p1[1], n)).astype(np.intp)
    height, width = image.shape[:2]
    for d in range(-(thickness // 2), thickness - thickness // 2):
        for x, y in ((xs + d, ys), (xs, ys + d)):
            keep = (x >= 0) & (x < width) & (y >= 0) & (y < height)
            image[y[keep], x[keep]] = colour


def _camera(demo: Demo) -> stereorig.CameraModel:
    if demo.camera is None:
        raise DemoError("no camera loaded: the 'camera' step must run first")
    return demo.camera


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line of the demo; exit status 0, 1 on error, 130 on Ctrl-C."""
    parser = argparse.ArgumentParser(
        prog="python -m stereorig.demo", description="The stereorig demo on OpenCV's sample images."
    )
    parser.add_argument(
        "--out", type=Path, default=Path("out/demo"), metavar="DIR", help="output directory (default: out/demo)"
    )
    parser.add_argument(
        "--data",
        type=Path,
        default=OPENCV_DATA,
        metavar="DIR",
        help=f"OpenCV sample data (default: {OPENCV_DATA}, from Debian's opencv-doc)",
    )
    args = parser.parse_args(argv)
    try:
        run(args.out, args.data)
    except KeyboardInterrupt:
        return 130
    except (DemoError, stereorig.Error, ValueError, OSError) as e:
        sys.stderr.write(f"stereorig demo: error: {describe(e)}\n")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
