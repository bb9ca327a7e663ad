"""``stereorig info FILE``: a readable table of a calibration file."""

from __future__ import annotations

import argparse
import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import stereorig
from stereorig.cli.errors import Parser, require_file

# Distortion coefficient names per model, in OpenCV/ROS order.
DIST_NAMES: Dict[str, Tuple[str, ...]] = {
    "pinhole": (),
    "plumb_bob": ("k1", "k2", "p1", "p2", "k3"),
    "rational_polynomial": ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"),
    "equidistant": ("k1", "k2", "k3", "k4"),
}
LABEL = 16  # width of the label column


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``info``."""
    p = commands.add_parser(
        "info",
        help="show a calibration file as a table",
        description="Shows the cameras, poses and rectification of a calibration file "
        "(ROS camera_info, OpenCV FileStorage YAML/XML or Kalibr camchain).",
    )
    p.add_argument("file", metavar="FILE", help="calibration file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Prints the table of ``args.file``."""
    path: str = require_file(args.file)
    print(format_calibration(stereorig.load_calibration(path), path))
    return 0


def format_calibration(calib: stereorig.Calibration, path: Optional[str] = None) -> str:
    """The whole table: header, each camera, the poses between cameras, the rectification."""
    cameras: List[stereorig.CameraModel] = list(calib.cameras)
    poses: List[stereorig.Rigid3] = list(calib.cam_from_prev)
    lines: List[str] = []
    if path is not None:
        lines.append(row("file", path, indent=0))
    lines.append(row("format", calib.format, indent=0))
    lines.append(row("cameras", str(len(cameras)), indent=0))
    for i, cam in enumerate(cameras):
        lines.append("")
        lines.extend(format_camera(cam, i))
    if poses:
        lines.append("")
        lines.append("poses (cam_from_prev)")
        names = [camera_label(cameras, k) for k in range(len(poses) + 1)]
        for k, pose in enumerate(poses):
            lines.extend(format_pose(pose, f"{names[k + 1]}_from_{names[k]}"))
    lines.append("")
    lines.append(row("rectification", format_rectification(calib.rectification), indent=0))
    return "\n".join(lines)


def format_camera(cam: stereorig.CameraModel, index: int = 0) -> List[str]:
    """The rows of one camera: name, model, size, intrinsics, distortion, and R, P when not default."""
    K = cam.K
    width, height = cam.size
    lines = [f"camera {index}"]
    lines.append(row("name", cam.name or "(none)"))
    lines.append(row("model", cam.model))
    lines.append(row("size", f"{width} x {height}"))
    lines.append(row("fx fy", f"{K[0, 0]:.4f}  {K[1, 1]:.4f}"))
    lines.append(row("cx cy", f"{K[0, 2]:.4f}  {K[1, 2]:.4f}"))
    dist = [float(d) for d in cam.dist]
    if not dist:
        lines.append(row("distortion", "none"))
    names = dist_names(cam.model, len(dist))
    for j, (name, value) in enumerate(zip(names, dist)):
        lines.append(row("distortion" if j == 0 else "", f"{name:<3} {value: .10g}"))
    if not np.array_equal(cam.R, np.eye(3)):
        lines.extend(matrix_rows("R", cam.R))
    if not np.array_equal(cam.P, np.hstack([K, np.zeros((3, 1))])):
        lines.extend(matrix_rows("P", cam.P))
    return lines


def format_pose(pose: stereorig.Rigid3, label: str) -> List[str]:
    """Rows of one pose b_from_a: baseline |t| (metres), rotation angle (degrees), t, axis-angle."""
    t = pose.t
    rvec = pose.rvec
    angle = math.degrees(float(np.linalg.norm(rvec)))
    return [
        f"  {label}",
        row("baseline", f"{float(np.linalg.norm(t)):.6f} m", indent=4),
        row("rotation", f"{angle:.4f} deg", indent=4),
        row("t", f"{vector(t)} m", indent=4),
        row("rvec", f"{vector(rvec)} rad", indent=4),
    ]


def format_rectification(rect: Optional[stereorig.StereoRectification]) -> str:
    """ "absent", or "present (...)" with the rectified baseline read from P2."""
    if rect is None:
        return "absent"
    P2 = np.asarray(rect.P2, dtype=np.float64)
    text = "present (R1 R2 P1 P2 Q)"
    if P2[0, 0] != 0:
        text += f", rectified baseline {math.hypot(P2[0, 3], P2[1, 3]) / P2[0, 0]:.6f} m"
    return text


def dist_names(model: str, count: int) -> Sequence[str]:
    """Names of ``count`` coefficients of ``model`` (d0, d1, ... for an unknown model or extra ones)."""
    names = DIST_NAMES.get(model, ())
    return [names[i] if i < len(names) else f"d{i}" for i in range(count)]


def camera_label(cameras: Sequence[stereorig.CameraModel], k: int) -> str:
    """The name of camera ``k``, or cam<k> when it has none (or is not in the file)."""
    if k < len(cameras) and cameras[k].name and cameras[k].name.isidentifier():
        return cameras[k].name
    return f"cam{k}"


def row(label: str, value: str, indent: int = 2) -> str:
    """One "label   value" row of the table."""
    return f"{' ' * indent}{label:<{LABEL - indent}}{value}"


def matrix_rows(label: str, m: npt.ArrayLike) -> List[str]:
    """A matrix as rows of the table, the label on the first."""
    a = np.asarray(m, dtype=np.float64)
    return [row(label if i == 0 else "", vector(r, width=13)) for i, r in enumerate(a)]


def vector(v: npt.ArrayLike, width: int = 0) -> str:
    """ "[a b c]" with up to 8 significant digits."""
    return "[" + " ".join(f"{float(x):>{width}.8g}" for x in np.asarray(v).ravel()) + "]"
