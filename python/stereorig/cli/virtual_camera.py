"""``stereorig virtual-camera --tree DIR``: sets up a private OpenNI2 tree with stereorig's virtual camera and
prints the shell line that uses it (``eval "$(stereorig virtual-camera --tree /tmp/oni)"``)."""

from __future__ import annotations

import argparse
import shlex

from stereorig import virtual_camera
from stereorig.cli.errors import Parser


def add_parser(commands: "argparse._SubParsersAction[Parser]") -> None:
    """Registers ``virtual-camera``."""
    p = commands.add_parser(
        "virtual-camera",
        help="make OpenNI2 load stereorig's virtual camera",
        description="Creates a private OpenNI2 tree (symlinks) holding the virtual camera "
        "driver and Debian's drivers, and prints the export line that selects it. "
        f"The camera then opens as {virtual_camera.URI}.",
    )
    p.add_argument("--tree", required=True, metavar="DIR", help="folder for the tree (created)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Creates the tree and prints `export LD_LIBRARY_PATH=...`."""
    tree = virtual_camera.make_openni2_tree(args.tree)
    env = virtual_camera.environment(tree)
    print(f"export LD_LIBRARY_PATH={shlex.quote(env['LD_LIBRARY_PATH'])}")
    return 0
