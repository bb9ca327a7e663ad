"""``stereorig record URI [-o OUT] [--bag FILE] [--frames N | --seconds S] [--streams S,...] [--registration]``.

OUT ending in ``.oni`` records natively through OpenNI2 (openni2:// devices only); any other OUT is a folder in
the portable format (16-bit PNG depth and IR, RGB PNG colour, frames.csv with device and host timestamps, and
each stream's intrinsics as ROS camera_info) that any backend can write. ``--bag FILE`` writes a ROS 1 bag with
the topics, camera_info and stamps that ``stereorig-ros-camera`` publishes (stereorig.ros.bag_writer; needs
Debian's python3-rosbag), under ``--namespace`` (default /camera); it can go with a folder OUT, not an .oni.
A progress line shows on a terminal; the summary reports frame sets written and any dropped.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any, Callable, List, Optional

import stereorig
from stereorig.cli.errors import CliError, Parser
from stereorig.cli.snapshot import intrinsics_or_none, start_streams, stream_list


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``record``."""
    p = commands.add_parser(
        "record",
        help="record a camera to .oni or to a portable PNG folder",
        description="Records frame sets of a camera.",
    )
    p.add_argument("uri", metavar="URI", help="device URI, e.g. openni2:// or freenect://0")
    p.add_argument("-o", "--out", metavar="OUT", help="an .oni file (OpenNI2) or a folder")
    p.add_argument("--bag", metavar="FILE", help="a ROS 1 bag with the camera node's topics (replaced if it exists)")
    p.add_argument("--namespace", metavar="NS", help="the bag's topic namespace (default /camera)")
    p.add_argument(
        "--calibration", metavar="FILE_OR_DIR", help="the bag's camera_info source (as stereorig-ros-camera)"
    )
    p.add_argument("--frame-id", metavar="BASE", help="the bag's tf frame base name (default camera)")
    limit = p.add_mutually_exclusive_group()
    limit.add_argument("--frames", type=int, metavar="N", help="frame sets to record (default 100)")
    limit.add_argument("--seconds", type=float, metavar="S", help="seconds to record")
    p.add_argument(
        "--streams",
        type=stream_list,
        default=None,
        metavar="LIST",
        help="comma-separated streams (default: depth and colour)",
    )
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
    if args.out is None and args.bag is None:
        raise CliError("expected -o/--out OUT, --bag FILE or both", 2)
    if args.bag is not None:
        return _record_bag(args, frames_limit)
    for option, value in (
        ("--namespace", args.namespace),
        ("--calibration", args.calibration),
        ("--frame-id", args.frame_id),
    ):
        if value is not None:
            raise CliError(f"{option}: only applies with --bag", 2)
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
    print(f"{args.out}: {count} frame sets in {elapsed:.1f} s ({count / elapsed:.1f}/s), {stats.dropped} dropped")
    return 0


def _record_bag(args: argparse.Namespace, frames_limit: Optional[int]) -> int:
    """--bag (and optionally a folder OUT): frames through stereorig.ros's DeviceSource, as the camera node."""
    if args.out is not None and args.out.lower().endswith(".oni"):
        raise CliError("--bag: goes with a folder -o OUT, not an .oni recording", 2)
    if args.calibration is not None and not os.path.exists(args.calibration):
        raise CliError(f"--calibration: {args.calibration}: no such file or folder")
    try:
        from stereorig.ros.bag_writer import BagWriter, import_rosbag
        from stereorig.ros.device_source import DeviceSource

        import_rosbag()
    except ImportError as error:
        raise CliError(str(error)) from error

    def warn(message: str) -> None:
        sys.stderr.write(f"stereorig: warning: {message}\n")

    try:
        source = DeviceSource(
            args.uri,
            streams=args.streams,
            calibration=args.calibration,
            frame_id=args.frame_id or "camera",
            registration=args.registration,
            timeout=args.timeout,
            warn=warn,
        )
    except ValueError as error:
        raise CliError(str(error)) from error
    with source:
        recorder = None
        if args.out is not None:
            recorder = stereorig.DirectoryRecorder(args.out, overwrite=args.overwrite)
            for name in source.device.active_modes:
                camera = intrinsics_or_none(source.device, name)
                if camera is not None:
                    recorder.set_intrinsics(name, camera)
        bag = BagWriter(args.bag, source, "/camera" if args.namespace is None else args.namespace)
        sinks: List[Callable[[Any], None]] = [bag.write]
        if recorder is not None:
            sinks.append(recorder.write)
        try:
            count, elapsed = _loop(source.first, source.read, sinks, frames_limit, args.seconds)
        finally:
            bag.close()
            if recorder is not None:
                recorder.close()
        stats = source.device.stats
    print(
        f"{args.bag}: {count} frame sets, {bag.messages} messages in {elapsed:.1f} s ({count / elapsed:.1f}/s), "
        f"{stats.dropped} dropped"
    )
    return 0


def _loop(
    first: Any,
    read: Callable[[], Any],
    sinks: List[Callable[[Any], None]],
    frames_limit: Optional[int],
    seconds: Optional[float],
) -> "tuple[int, float]":
    """Hands frame sets to every sink until the limit or the end of the source: (sets, seconds)."""
    count, start = 0, time.monotonic()
    tty = sys.stderr.isatty()
    frames = first
    try:
        while frames is not None and (frames_limit is None or count < frames_limit):
            if seconds is not None and time.monotonic() - start >= seconds:
                break
            for sink in sinks:
                sink(frames)
            count += 1
            if tty:
                total = f"/{frames_limit}" if frames_limit else f" ({time.monotonic() - start:.1f} s)"
                sys.stderr.write(f"\rrecording {count}{total}")
                sys.stderr.flush()
            if frames_limit is None or count < frames_limit:
                frames = read()
    finally:
        if tty:
            sys.stderr.write("\r" + " " * 40 + "\r")
    return count, max(time.monotonic() - start, 1e-9)
