#!/usr/bin/env python3
"""Structured-light depth: registration, point clouds, the error model, speckle decoding, depth-camera calibration.

Tables, each a function in TABLES run in order by main() (add a table: write a function taking the parsed
arguments and printing its table, then append it to TABLES):
  registration  VGA (640x480) depth of a synthetic scene (a slanted wall and three boxes, uint16 mm) from a
                Kinect-like IR camera (plumb_bob, f 580 px) into a colour camera (plumb_bob, f 525 px, 2.5 cm to the
                side, slightly rotated): ours (C++ DepthColorRegistration, one thread, called from Python with the
                GIL released) against a straightforward numpy implementation on the same data (per-pixel projection
                with the same camera equations, nearest-pixel splat with np.minimum.at as z-buffer; colour to depth as
                a bilinear remap of the colour image with the same visibility test), and depth to points against
                numpy rays * Z. Columns: median ms per frame (thread CPU time, so other load on the machine does not
                count; wall time beside it), frames per second from the CPU time, numpy / ours, and the share of
                colour pixels inside surfaces left empty (cracks: the nearest-pixel splat leaves them, ours should not).
  error model   sigma_Z of the Kinect-like sensor (f 580 px, b 7.5 cm, sigma_d 0.07 px), its depth quantization step
                (1/8 px disparity), the combined sigma against a Monte Carlo of noisy, quantized disparities, and a
                calibrated stereo rig (f 700 px, B 12 cm, sigma_d 0.25 px) at 0.5 to 5 m.
  decode        simulated speckle scenes at 1-4 m decoded by ours (block matcher, SGM) and OpenCV (StereoBM,
                StereoSGBM) on the same IR / reference pairs: RMS error vs the model's sigma_Z, density, ms and fps
                (benchmarks/_structured_light_decode.py), then the same through the Python API.
  depth calibration  IR intrinsics, color_from_depth and the depth correction on simulated views, against
                cv::stereoCalibrate on the same corners (benchmarks/_depth_calibration_table.py).
Usage: structured_light.py [--frames N] [--only NAME[,NAME...]]   (stereorig must be importable: make build, or
PYTHONPATH=build/<dir>-site). Exit status 0, or 1 when stereorig cannot be imported.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

W, H = 640, 480


# ---- shared scene ---------------------------------------------------------------------------------------------
def cameras() -> Tuple[Any, Any, Any]:
    import stereorig

    depth_cam = stereorig.CameraModel(
        np.array([[580.0, 0, 319.2], [0, 581.0, 241.3], [0, 0, 1]]), [-0.12, 0.21, 0.0011, -0.0007, -0.08], size=(W, H)
    )
    color_cam = stereorig.CameraModel(
        np.array([[525.0, 0, 322.6], [0, 524.0, 236.8], [0, 0, 1]]), [0.18, -0.33, -0.0009, 0.0012, 0.12], size=(W, H)
    )
    pose = stereorig.Rigid3(stereorig.rodrigues_to_matrix([0.004, -0.006, 0.012]), [-0.025, 0.0015, 0.002])
    return depth_cam, color_cam, pose


def scene_depth(depth_cam: Any) -> np.ndarray:
    """uint16 mm: a wall Z = 2.6 + 0.3 x (slanted), three boxes' fronts at 1.0, 1.4 and 1.9 m."""
    import stereorig

    rays = stereorig.DepthRayTable(depth_cam).rays.astype(np.float64)
    x, y = rays[..., 0], rays[..., 1]
    z = 2.6 / (1 - 0.3 * x)  # Z = 2.6 + 0.3 X on the ray (X = x Z)
    for (x0, x1, y0, y1), zb in (
        ((-0.45, -0.15, -0.25, 0.2), 1.0),
        ((0.0, 0.3, -0.3, 0.0), 1.4),
        ((0.1, 0.45, 0.1, 0.35), 1.9),
    ):
        inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        z = np.where(inside, np.minimum(z, zb), z)
    return np.round(z * 1000).astype(np.uint16)


def plumb_bob(K: np.ndarray, dist: np.ndarray, x: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    k1, k2, p1, p2, k3 = dist
    r2 = x * x + y * y
    radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return K[0, 0] * xd + K[0, 2], K[1, 1] * yd + K[1, 2]


class NumpyRegistration:
    """The straightforward numpy baseline: rays precomputed once (from our table: only per-frame work is timed)."""

    def __init__(self, depth_cam: Any, color_cam: Any, pose: Any) -> None:
        import stereorig

        rays = stereorig.DepthRayTable(depth_cam).rays.reshape(-1, 2).astype(np.float32)
        self.R = pose.R.astype(np.float32)
        self.t = pose.t.astype(np.float32)
        self.a = np.column_stack([rays, np.ones(len(rays), np.float32)]) @ self.R.T  # rotated rays
        self.K, self.dist = color_cam.K, color_cam.dist.astype(np.float32)
        self.cw, self.ch = color_cam.size

    def project(self, depth: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        z = depth.reshape(-1).astype(np.float32) * np.float32(0.001)
        p = self.a * z[:, None] + self.t
        with np.errstate(divide="ignore", invalid="ignore"):
            x, y = p[:, 0] / p[:, 2], p[:, 1] / p[:, 2]
        u, v = plumb_bob(self.K, self.dist, x, y)
        zc = np.where((z > 0) & (p[:, 2] > 0), p[:, 2], np.nan)
        return u, v, zc

    def depth_to_color(self, depth: np.ndarray) -> np.ndarray:
        u, v, zc = self.project(depth)
        ui, vi = np.rint(u), np.rint(v)
        ok = np.isfinite(zc) & (ui >= 0) & (vi >= 0) & (ui < self.cw) & (vi < self.ch)
        out = np.full(self.cw * self.ch, np.inf, np.float32)
        np.minimum.at(out, (vi[ok] * self.cw + ui[ok]).astype(np.int64), zc[ok])
        out[np.isinf(out)] = np.nan
        return out.reshape(self.ch, self.cw)

    def color_to_depth(self, depth: np.ndarray, color: np.ndarray) -> np.ndarray:
        u, v, zc = self.project(depth)
        zbuf = self.depth_to_color(depth).reshape(-1)
        ui, vi = np.rint(u), np.rint(v)
        ok = np.isfinite(zc) & (u >= 0) & (v >= 0) & (u < self.cw - 1) & (v < self.ch - 1)
        near = np.where(ok, vi * self.cw + ui, 0).astype(np.int64)
        ok &= np.abs(zbuf[near] - zc) <= 0.02 * zc
        x0, y0 = np.floor(u[ok]).astype(np.int64), np.floor(v[ok]).astype(np.int64)
        fx, fy = (u[ok] - x0)[:, None], (v[ok] - y0)[:, None]
        c = color.astype(np.float32)
        val = (
            c[y0, x0] * (1 - fx) * (1 - fy)
            + c[y0, x0 + 1] * fx * (1 - fy)
            + c[y0 + 1, x0] * (1 - fx) * fy
            + c[y0 + 1, x0 + 1] * fx * fy
        )
        out = np.zeros((depth.size, color.shape[2]), np.uint8)
        out[ok] = np.clip(val + 0.5, 0, 255).astype(np.uint8)
        return out.reshape(depth.shape + (color.shape[2],))


def timed(fn: Callable[[], Any], frames: int) -> Tuple[float, float]:
    """(median thread-CPU seconds, median wall seconds) per call over `frames` calls after one warm-up."""
    fn()
    cpu, wall = [], []
    for _ in range(frames):
        c0, w0 = time.thread_time(), time.perf_counter()
        fn()
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - w0)
    return statistics.median(cpu), statistics.median(wall)


def crack_share(registered: np.ndarray) -> float:
    """Empty colour pixels whose 4 neighbours all have a value (holes inside a surface, not at its edges)."""
    f = np.isfinite(registered)
    inner = f[:-2, 1:-1] & f[2:, 1:-1] & f[1:-1, :-2] & f[1:-1, 2:]
    return float((~f[1:-1, 1:-1] & inner).sum()) / float(f[1:-1, 1:-1].sum())


# ---- tables ---------------------------------------------------------------------------------------------------
def registration_table(args: argparse.Namespace) -> None:
    import stereorig

    depth_cam, color_cam, pose = cameras()
    depth = scene_depth(depth_cam)
    color = np.random.default_rng(0).integers(0, 256, size=(H, W, 3), dtype=np.uint8)
    ours = stereorig.DepthColorRegistration(depth_cam, color_cam, pose)
    base = NumpyRegistration(depth_cam, color_cam, pose)
    rays = stereorig.DepthRayTable(depth_cam)
    ray_xy = rays.rays.astype(np.float32)
    n = args.frames

    def numpy_points() -> np.ndarray:
        z = np.where(depth > 0, depth * np.float32(0.001), np.nan).astype(np.float32)
        return np.dstack([ray_xy * z[..., None], z])

    rows: List[Tuple[str, Tuple[float, float], Tuple[float, float], str, str]] = [
        (
            "depth -> colour",
            timed(lambda: ours.depth_to_color(depth), n),
            timed(lambda: base.depth_to_color(depth), n),
            f"{100 * crack_share(ours.depth_to_color(depth)):.2f}",
            f"{100 * crack_share(base.depth_to_color(depth)):.2f}",
        ),
        (
            "colour -> depth",
            timed(lambda: ours.color_to_depth(depth, color), n),
            timed(lambda: base.color_to_depth(depth, color), max(3, n // 4)),
            "",
            "",
        ),
        (
            "depth -> points (organized)",
            timed(lambda: stereorig.depth_to_points(depth, rays, organized=True), n),
            timed(numpy_points, n),
            "",
            "",
        ),
        (
            "depth -> points + normals",
            timed(lambda: stereorig.depth_to_points(depth, rays, normals=True), n),
            (float("nan"), float("nan")),
            "",
            "",
        ),
    ]
    print(
        f"\n## registration and point clouds: VGA uint16 depth, {n} frames, 1 thread "
        f"(ours: C++; numpy: the straightforward per-pixel version)"
    )
    print(
        f"| {'step':<28} | ours ms (wall) | ours fps | numpy ms (wall) | numpy / ours | cracks ours % | "
        f"cracks numpy % |"
    )
    print(f"|{'-' * 30}|---------------:|---------:|----------------:|-------------:|--------------:|---------------:|")
    for name, (oc, ow), (bc, bw), co, cb in rows:
        ratio = bc / oc if np.isfinite(bc) else float("nan")
        bcol = f"{1e3 * bc:7.2f} ({1e3 * bw:6.2f})" if np.isfinite(bc) else "-"
        rcol = f"{ratio:.1f}x" if np.isfinite(ratio) else "-"
        print(
            f"| {name:<28} | {1e3 * oc:6.2f} ({1e3 * ow:5.2f}) | {1 / oc:8.0f} | {bcol:>15} | {rcol:>12} | "
            f"{co:>13} | {cb:>14} |"
        )


def error_model_table(args: argparse.Namespace) -> None:
    import stereorig

    sensor = stereorig.DepthErrorModel()  # Kinect-like defaults
    rig = stereorig.DepthErrorModel(700.0, 0.12, 0.25, 0.0)
    fb = sensor.focal_px * sensor.baseline
    rng = np.random.default_rng(1)
    print(
        "\n## error model: Kinect-like sensor (f 580 px, b 7.5 cm, sigma_d 0.07 px, 1/8 px steps) and a stereo rig "
        "(f 700 px, B 12 cm, sigma_d 0.25 px)"
    )
    print(
        "| Z m | sensor sigma_Z mm | quantization step mm | combined mm | Monte Carlo mm | MC / model | "
        "rig sigma_Z mm |"
    )
    print(
        "|----:|------------------:|---------------------:|------------:|---------------:|-----------:|"
        "---------------:|"
    )
    for z in (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0):
        zt = z * (1 + rng.uniform(-0.02, 0.02, 200000))
        d = fb / zt + rng.normal(0.0, sensor.sigma_d, zt.size)
        measured = float(np.std(fb / (np.round(d / sensor.disparity_step) * sensor.disparity_step) - zt))
        total = sensor.total_sigma(z)
        print(
            f"| {z:3.1f} | {1e3 * sensor.sigma(z):17.2f} | {1e3 * sensor.quantization_step(z):20.2f} | "
            f"{1e3 * total:11.2f} | {1e3 * measured:14.2f} | {measured / total:10.3f} | {1e3 * rig.sigma(z):14.2f} |"
        )


def decode_table(args: argparse.Namespace) -> None:
    """Speckle decoding at 1-4 m, ours vs OpenCV (C++, bench_structured_light), then through the Python API."""
    from _structured_light_decode import decode_table as cpp_table, python_table

    if cpp_table([]) != 0:
        raise SystemExit("structured_light.py: bench_structured_light failed")
    python_table()


def depth_calibration_table(args: argparse.Namespace) -> None:
    """Depth-camera calibration on simulated IR + colour views and planes, against cv::stereoCalibrate."""
    from _depth_calibration_table import depth_calibration_table as table

    table()


TABLES: List[Callable[[argparse.Namespace], None]] = [
    registration_table,
    error_model_table,
    decode_table,
    depth_calibration_table,
]


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--frames", type=int, default=100, help="frames per timing (median), default 100")
    parser.add_argument("--only", default="", help="comma-separated table function names (default: all)")
    args = parser.parse_args(argv)
    try:
        import stereorig  # noqa: F401
    except ImportError as e:
        print(f"structured_light.py: cannot import stereorig ({e}): make build, or set PYTHONPATH", file=sys.stderr)
        return 1
    wanted = {s.strip() for s in args.only.split(",") if s.strip()}
    tables: Dict[str, Callable[[argparse.Namespace], None]] = {t.__name__: t for t in TABLES}
    unknown = wanted - set(tables)
    if unknown:
        parser.error(f"--only: unknown table(s) {sorted(unknown)}; known: {sorted(tables)}")
    for name, table in tables.items():
        if not wanted or name in wanted:
            table(args)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
