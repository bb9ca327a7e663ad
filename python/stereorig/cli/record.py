"""``stereorig record URI -o OUT [--frames N | --seconds S] [--streams depth,color,ir] [--registration]``.

OUT ending in ``.oni`` records natively through OpenNI2 (openni2:// devices only); any other OUT is a folder in
the portable format (16-bit PNG depth and IR, RGB PNG colour, frames.csv with device and host timestamps, and
each stream's intrinsics as ROS camera_info) that any backend can write. A progress line shows on a terminal;
the summary reports frame sets written and any dropped.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import stereorig
from stereorig.cli.errors import CliError, Parser
from stereorig.cli.snapshot import intrinsics_or_none, start_streams, stream_list


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``record``."""
    p = commands.add_parser("record", help="record a camera to .oni or to a portable PNG folder",
                            description="Records frame sets of a camera.")
    p.add_argument("uri", metavar="URI", help="device URI, e.g. openni2:// or freenect://0")
    p.add_argument("-o", "--out", required=True, metavar="OUT", help="an .oni file (OpenNI2) or a folder")
    limit = p.add_mutually_exclusive_group()
    limit.add_argument("--frames", type=int, metavar="N", help="frame sets to record (default 100)")
    limit.add_argument("--seconds", type=float, metavar="S", help="seconds to record")
    p.add_argument("--streams", type=stream_list, default=None, metavar="LIST",
                   help="comma-separated streams (default: depth and colour)")
    p.add_argument("--registration", action="store_true", help="depth registered to the colour camera")
    p.add_argument("--overwrite", action="store_true", help="replace a recording already in OUT")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S", help="seconds to wait for each frame set")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Records until the frame or time limit, or the end of the source."""
    frames_limit = args.frames if args.frames is not None else (None if args.seconds is not None else 100)
    if frames_limit is not None and frames_limit < 1:
        raise CliError("--frames: expected at least 1", 2)
    if args.seconds is not None and not args.seconds > 0:
        raise CliError("--seconds: expected a positive number", 2)
    native = args.out.lower().endswith(".oni")
    if native and os.path.exists(args.out) and not args.overwrite:
        raise CliError(f"{args.out}: exists (use --overwrite)")
    with stereorig.open(args.uri) as cam:
        start_streams(cam, args.streams, args.registration)
        recorder = None
        if native:
            cam.start_recording(args.out)
        else:
            recorder = stereorig.DirectoryRecorder(args.out, overwrite=args.overwrite)
            for name in cam.active_modes:
                camera = intrinsics_or_none(cam, name)
                if camera is not None:
                    recorder.set_intrinsics(name, camera)
        count, start = 0, time.monotonic()
        tty = sys.stderr.isatty()
        try:
            while frames_limit is None or count < frames_limit:
                if args.seconds is not None and time.monotonic() - start >= args.seconds:
                    break
                frames = cam.read(timeout=args.timeout)
                if frames is None:
                    break  # end of a recording
                if recorder is not None:
                    recorder.write(frames)
                count += 1
                if tty:
                    total = f"/{frames_limit}" if frames_limit else f" ({time.monotonic() - start:.1f} s)"
                    sys.stderr.write(f"\rrecording {count}{total}")
                    sys.stderr.flush()
        finally:
            if tty:
                sys.stderr.write("\r" + " " * 40 + "\r")
            if native:
                cam.stop()  # OpenNI2: streams stop before the recorder goes (it can deadlock otherwise)
                cam.stop_recording()
            if recorder is not None:
                recorder.close()
        elapsed = max(time.monotonic() - start, 1e-9)
        stats = cam.stats
    print(f"{args.out}: {count} frame sets in {elapsed:.1f} s ({count / elapsed:.1f}/s), "
          f"{stats.dropped} dropped")
    return 0
