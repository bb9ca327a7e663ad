"""Structured-light decoding tables (H-sl's part of benchmarks/structured_light.py).

decode_table(): runs the C++ binary bench_structured_light and passes its table through: per simulated scene
(tilted planes at 1, 2, 3, 4 m and a box scene at 3 m; Kinect-like VGA, f = 580 px, b = 7.5 cm, z0 = 1 m) and per
decoder (stereorig block matcher and SGM, OpenCV StereoBM and StereoSGBM 3-way on the same IR / reference pair,
same thread count): RMS depth error against the ray caster's truth, the model sigma_Z = Z^2 sigma_d / (f b) with
sigma_d measured on a separate calibration scene, their ratio, density on the pixels the pattern reaches, decode
time (median ms) and fps, and ours/OpenCV time and error ratios.
python_table(): the same decoding through the Python API (stereorig.structured_light), per distance: RMS error,
model sigma_Z, ratio, density, and the Python-level decode time.
The binary is looked up like the other benchmarks (first argument, $STEREORIG_BENCH_STRUCTURED_LIGHT, build trees).
"""

from __future__ import annotations

import sys
import time

from _binaries import run_passthrough  # benchmarks/ is on sys.path when a script here runs


def decode_table(argv: list[str] | None = None) -> int:
    """The C++ table (ours vs OpenCV); returns the binary's exit status."""
    return run_passthrough(
        "bench_structured_light", "STEREORIG_BENCH_STRUCTURED_LIGHT", list(argv or []), __doc__ or ""
    )


def python_table(threads: int = 2, repeats: int = 10) -> None:
    """Decoding through the Python facade: accuracy per distance and decode time with the GIL released."""
    import numpy as np

    import stereorig.structured_light as sl

    f, b, z0 = 580.0, 0.075, 1.0

    def plane(z: float) -> sl.Scene:
        yaw, pitch = np.radians(20.0), np.radians(10.0)
        ry = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
        rx = np.array([[1, 0, 0], [0, np.cos(pitch), -np.sin(pitch)], [0, np.sin(pitch), np.cos(pitch)]])
        n = ry @ rx @ np.array([0.0, 0.0, 1.0])
        return sl.Scene().add_plane(n, n[2] * z, albedo=0.9)

    def reach(frame: sl.SpeckleFrame) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            xr = np.arange(frame.depth.shape[1])[None, :] - sl.speckle_disparity_from_depth(frame.depth, f, b, z0)
            return (
                frame.lit & (frame.depth >= 0.5) & (frame.depth <= 5.0) & (xr >= 0) & (xr <= frame.depth.shape[1] - 1)
            )

    print(f"# stereorig.structured_light from Python, VGA, {threads} threads")
    print(f"{'method':7} {'Z [m]':>5} {'rms [m]':>9} {'model [m]':>9} {'ratio':>6} {'density':>8} {'ms':>7} {'fps':>6}")
    for method in ("block", "sgm"):
        cal = sl.SpeckleProjector(seed=101)
        frame = sl.simulate_ir(plane(2.5), cal, noise_seed=202)
        decoder = sl.SpeckleDecoder(f, b, z0, method=method, num_threads=threads)
        depth = decoder.decode(frame.ir, sl.reference_image(cal, z0))
        m = reach(frame) & np.isfinite(depth)
        sigma_d = float(
            np.sqrt(
                np.mean(
                    (
                        sl.speckle_disparity_from_depth(depth[m], f, b, z0)
                        - sl.speckle_disparity_from_depth(frame.depth[m], f, b, z0)
                    )
                    ** 2
                )
            )
        )
        projector = sl.SpeckleProjector(seed=7)
        reference = sl.reference_image(projector, z0)
        for z in (1.0, 2.0, 3.0, 4.0):
            frame = sl.simulate_ir(plane(z), projector, noise_seed=1000 + int(z))
            depth = decoder.decode(frame.ir, reference)
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                decoder.decode(frame.ir, reference)
                times.append(time.perf_counter() - t0)
            ms = 1e3 * sorted(times)[len(times) // 2]
            r = reach(frame)
            ok = r & np.isfinite(depth)
            rms = float(np.sqrt(np.mean((depth[ok] - frame.depth[ok]) ** 2)))
            model = float(np.sqrt(np.mean((frame.depth[ok] ** 2 * sigma_d / (f * b)) ** 2)))
            print(
                f"{method:7} {z:5.1f} {rms:9.5f} {model:9.5f} {rms / model:6.3f} {ok.sum() / r.sum():8.4f} "
                f"{ms:7.2f} {1e3 / ms:6.1f}"
            )
        print(f"{method:7} sigma_d (calibration scene, 2.5 m) = {sigma_d:.4f} px")


if __name__ == "__main__":
    status = decode_table(sys.argv[1:])
    python_table()
    sys.exit(status)
