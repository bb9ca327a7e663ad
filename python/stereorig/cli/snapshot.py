"""``stereorig snapshot URI -o DIR [--streams depth,color,ir] [--registration]``: one frame of each stream.

Writes DIR/depth.png (16-bit, the device's depth unit, mm by default), DIR/depth_colormap.png (near warm, far
cool, no measurement black), DIR/color.png (RGB), DIR/ir.png (16-bit), and DIR/<stream>.yaml with each stream's
intrinsics as ROS camera_info.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

import stereorig
from stereorig.cli.errors import CliError, Parser

STREAMS = ("depth", "color", "ir")


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``snapshot``."""
    p = commands.add_parser(
        "snapshot",
        help="save one frame of each stream of a camera",
        description="Saves one frame of each stream, a colour-mapped depth view and the streams' intrinsics.",
    )
    p.add_argument("uri", metavar="URI", help="device URI, e.g. openni2:// or freenect://0")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder (created)")
    p.add_argument(
        "--streams",
        type=stream_list,
        default=None,
        metavar="LIST",
        help="comma-separated streams (default: every stream the device has)",
    )
    p.add_argument("--registration", action="store_true", help="depth registered to the colour camera")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S", help="seconds to wait for frames")
    p.set_defaults(func=run)


def stream_list(text: str) -> List[str]:
    """argparse type: "depth,color" -> ["depth", "color"], each a known stream."""
    names = [s.strip() for s in text.split(",") if s.strip()]
    bad = [n for n in names if n not in STREAMS]
    if not names or bad:
        raise argparse.ArgumentTypeError(f"expected a comma-separated subset of {','.join(STREAMS)}, got '{text}'")
    return names


def start_streams(cam: stereorig.Device, streams: Optional[List[str]], registration: bool = False) -> None:
    """Starts `streams` (default: depth and colour when the device has both, else all it has)."""
    if streams is None:
        have = list(cam.streams)
        # Kinect-style devices cannot run colour and IR together: prefer depth + colour.
        streams = [s for s in ("depth", "color") if s in have] or have
    missing = [s for s in streams if s not in cam.streams]
    if missing:
        raise CliError(f"{cam.uri}: has no {', '.join(missing)} stream (it has {', '.join(cam.streams)})")
    cam.start(streams, registration=registration)


def intrinsics_or_none(cam: stereorig.Device, stream: str) -> Optional[stereorig.CameraModel]:
    """The stream's intrinsics, or None with a note on stderr when the device has neither a calibration nor
    fields of view (OpenNI2's Dummy device): the frames are still worth saving."""
    try:
        return cam.intrinsics(stream)
    except stereorig.DeviceError as e:
        sys.stderr.write(f"stereorig: note: no {stream} intrinsics written: {e}\n")
        return None


def run(args: argparse.Namespace) -> int:
    """Grabs one frame set and writes the files."""
    os.makedirs(args.out, exist_ok=True)
    with stereorig.open(args.uri) as cam:
        start_streams(cam, args.streams, args.registration)
        frames = cam.read(timeout=args.timeout)
        if frames is None:
            raise CliError(f"{args.uri}: the recording has no frames")
        for frame in frames:
            path = os.path.join(args.out, f"{frame.stream}.png")
            stereorig.imwrite(path, frame.data)
            print(path)
            if frame.stream == "depth" and frame.format in ("depth_1mm", "depth_100um"):
                view = os.path.join(args.out, "depth_colormap.png")
                stereorig.imwrite(view, stereorig.colorize_depth(frame.data))
                print(view)
            camera = intrinsics_or_none(cam, frame.stream)
            if camera is not None:
                camera_file = os.path.join(args.out, f"{frame.stream}.yaml")
                stereorig.save_camera(camera, camera_file, "ros")
                print(camera_file)
    return 0
