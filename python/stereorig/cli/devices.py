"""``stereorig devices [--json]``: every backend of this build, and every device present with its modes."""

from __future__ import annotations

import argparse
import json
from typing import Any, Dict, List

import stereorig
from stereorig.cli.errors import Parser


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``devices``."""
    p = commands.add_parser(
        "devices",
        help="list cameras and their stream modes",
        description="Lists the device backends of this build and every device present, with its streams and modes.",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def describe_device(info: "stereorig.DeviceInfo") -> Dict[str, Any]:
    """A device as plain data (the --json form)."""
    return {
        "uri": info.uri,
        "backend": info.backend,
        "name": info.name,
        "vendor": info.vendor,
        "serial": info.serial,
        "streams": {
            name: [{"width": m.width, "height": m.height, "fps": m.fps, "format": m.format} for m in s.modes]
            for name, s in info.streams.items()
        },
    }


def run(args: argparse.Namespace) -> int:
    """Prints the backends and devices."""
    backends = stereorig.device_backends()
    devices = stereorig.list_devices()
    if args.json:
        print(
            json.dumps(
                {
                    "backends": [{"scheme": b.scheme, "available": b.available, "detail": b.detail} for b in backends],
                    "devices": [describe_device(d) for d in devices],
                },
                indent=2,
            )
        )
        return 0
    for b in backends:
        print(f"{b.scheme + '://':12s} {'available' if b.available else 'missing  '}  {b.detail}")
    if not devices:
        print("no devices found (OpenNI2's Dummy device and recordings open by URI without being listed)")
    for d in devices:
        print(f"\n{d.uri}  {d.vendor} {d.name}".rstrip() + (f"  serial {d.serial}" if d.serial else ""))
        for name, s in d.streams.items():
            modes: List[str] = [f"{m.width}x{m.height}@{m.fps:g} {m.format}" for m in s.modes]
            print(f"  {name:6s} " + ", ".join(modes))
    return 0
