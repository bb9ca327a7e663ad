"""Writes fakenect dump folders from a known scene, exactly as Debian's fakenect (libfreenect 0.5.3) reads
them: the Python twin of cpp/tests/devices/fakenect_dump_writer.h (same format, scene and formula).

Replaying a dump needs a fresh process started with LD_LIBRARY_PATH=FAKENECT_LIBDIR (so the dynamic loader
binds libfreenect.so.0.5 to fakenect) and FAKENECT_PATH=<dump folder>; fakenect reads INDEX.txt once, on the
first event it processes, and plays one dump per process. ``fakenect_env(folder)`` builds that environment.

Format: INDEX.txt lists one file name per line, ``TYPE-RECTIME-TIMESTAMP.ext``, in playback order (RECTIME:
host seconds of the recording, which paces the replay; TIMESTAMP: the Kinect's 32-bit 60 MHz frame clock).
``d`` (.pgm): ``P5 640 480 65535\\n`` + 640x480 native-endian uint16 11-bit codes; ``r`` (.ppm):
``P6 640 480 255\\n`` + 640x480 RGB; ``a`` (.dump): the 12 bytes of a freenect_raw_tilt_state (int16
accelerometer x, y, z in counts of 1/819 g; int8 tilt angle in half degrees; a pad byte; int32 status).
"""

from __future__ import annotations

import glob
import os
import struct
from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 640, 480
TICKS_PER_SECOND = 60e6
TICKS_PER_FRAME = 2_000_000  # 30 fps
# The freenect backend's documented depth formula z[m] = 1 / (C1 * raw + C0) (cpp/src/devices/freenect/README.md).
C1 = -0.0030711016
C0 = 3.3309495161
NO_MEASUREMENT = 2047
GRAVITY = 9.80665
COUNTS_PER_G = 819.0


def fakenect_libdir() -> str:
    """The folder holding fakenect's libfreenect.so.0.5 (Debian: /usr/lib/<triplet>/fakenect)."""
    found = sorted(glob.glob("/usr/lib/*/fakenect/libfreenect.so.0*"))
    assert found, "fakenect is missing: install Debian's libfreenect-dev"
    return str(Path(found[0]).parent)


def fakenect_env(dump: Path | str) -> dict[str, str]:
    """os.environ plus what a subprocess needs to open ``freenect://0`` as a replay of ``dump``."""
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = fakenect_libdir()
    env["FAKENECT_PATH"] = str(dump)
    return env


def raw_from_mm(mm: np.ndarray) -> np.ndarray:
    """The 11-bit codes of depths in millimetres (<= 0: no measurement, 2047)."""
    mm = np.asarray(mm, dtype=np.float64)
    with np.errstate(divide="ignore"):
        raw = np.rint((1000.0 / mm - C0) / C1)
    return np.where(mm > 0, raw, NO_MEASUREMENT).astype(np.uint16)


def quantization_bound_mm(mm: np.ndarray) -> np.ndarray:
    """How far the backend's depth_1mm may be from the true depth: half a code step plus 0.5 mm rounding."""
    z = np.asarray(mm, dtype=np.float64) / 1000.0
    return 0.5 + 1.01 * abs(C1) / 2.0 * z * z * 1000.0


def scene_depth_mm(k: int) -> np.ndarray:
    """Frame k: a wall z = 2000 + 0.5 x mm, a box at 1200 mm (x in [200+8k, 400+8k), y in [150, 330)), and
    no measurement (0) for x < 40."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    depth = 2000.0 + 0.5 * x
    depth[(x >= 200 + 8 * k) & (x < 400 + 8 * k) & (y >= 150) & (y < 330)] = 1200.0
    depth[x < 40] = 0.0
    return depth


def scene_rgb(k: int) -> np.ndarray:
    """A deterministic HxWx3 uint8 pattern that differs per pixel and per frame."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    rgb = np.empty((HEIGHT, WIDTH, 3), np.uint8)
    rgb[..., 0] = (x + 3 * k) & 255
    rgb[..., 1] = (2 * y + x // 4) & 255
    rgb[..., 2] = ((x ^ y) + 7 * k) & 255
    return rgb


class DumpWriter:
    """Appends files to a dump folder; ``finish()`` writes INDEX.txt."""

    def __init__(self, folder: Path | str) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.lines: list[str] = []

    @staticmethod
    def file_name(kind: str, rectime: float, timestamp: int, ext: str) -> str:
        return f"{kind}-{rectime:.6f}-{timestamp}.{ext}"

    def _write(self, kind: str, rectime: float, timestamp: int, ext: str, header: bytes, payload: bytes) -> None:
        name = self.file_name(kind, rectime, timestamp, ext)
        (self.folder / name).write_bytes(header + payload)
        self.lines.append(name)

    def depth(self, rectime: float, timestamp: int, raw: np.ndarray) -> None:
        raw = np.ascontiguousarray(raw, dtype=np.uint16)  # native byte order, as fakenect copies it
        assert raw.shape == (HEIGHT, WIDTH)
        self._write("d", rectime, timestamp, "pgm", b"P5 640 480 65535\n", raw.tobytes())

    def rgb(self, rectime: float, timestamp: int, rgb: np.ndarray) -> None:
        rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
        assert rgb.shape == (HEIGHT, WIDTH, 3)
        self._write("r", rectime, timestamp, "ppm", b"P6 640 480 255\n", rgb.tobytes())

    def tilt(
        self,
        rectime: float,
        timestamp: int,
        accel_counts: tuple[int, int, int],
        tilt_half_degrees: int,
        status: int = 0,
    ) -> None:
        """accel_counts: raw accelerometer counts (819 per g); status 0 stopped, 1 at limit, 4 moving."""
        payload = struct.pack("=hhhbxi", *accel_counts, tilt_half_degrees, status)
        assert len(payload) == 12
        self._write("a", rectime, timestamp, "dump", b"", payload)

    def index_line(self, line: str) -> None:
        self.lines.append(line)

    def standard_sets(self, sets: int, first_ts: int = 1_000_000, first_rectime: float = 1.0, first_k: int = 0) -> None:
        """``sets`` frame sets of the scene, 1/30 s apart: depth k at first_ts + k * 2,000,000 ticks, its
        colour 1000 ticks (and 1 ms of RECTIME) later."""
        for i in range(sets):
            k = first_k + i
            t = first_rectime + i / 30.0
            ts = first_ts + i * TICKS_PER_FRAME
            self.depth(t, ts, raw_from_mm(scene_depth_mm(k)))
            self.rgb(t + 0.001, ts + 1000, scene_rgb(k))

    def finish(self) -> Path:
        (self.folder / "INDEX.txt").write_text("".join(line + "\n" for line in self.lines))
        return self.folder


def write_standard_dump(folder: Path | str, sets: int, first_ts: int = 1_000_000) -> Path:
    w = DumpWriter(folder)
    w.standard_sets(sets, first_ts)
    return w.finish()
