"""Entry point of the ``stereorig`` command: argument parsing, dispatch and error reporting.

Exit status: 0 success, 1 runtime error (missing or unreadable file, bad content), 2 usage error
(unknown option or value), 130 interrupted (Ctrl-C). Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from typing import Callable, Dict, List, Optional, Sequence

import stereorig
from stereorig.cli import (
    calibrate,
    convert,
    devices,
    disparity,
    info,
    record,
    rectify,
    snapshot,
    stereo_calibrate,
    undistort,
    virtual_camera,
)
from stereorig.cli import depth_error, outputs
from stereorig.cli.errors import PROG, CliError, Parser, describe

Command = Callable[[argparse.Namespace], int]


def build_parser() -> Parser:
    """The parser of the whole command line, one subparser per subcommand."""
    parser = Parser(prog=PROG, description="Calibrated, rectified, metric depth from cameras, for robots.")
    parser.add_argument("--version", action="version", version=f"{PROG} {stereorig.__version__}")
    commands = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND", parser_class=Parser)
    commands.required = True
    for module in (
        info,
        convert,
        undistort,
        calibrate,
        stereo_calibrate,
        rectify,
        disparity,
        devices,
        record,
        snapshot,
        virtual_camera,
        depth_error,
    ):
        module.add_parser(commands)
    return parser


# Library argument names the commands pass on under the same name as their option (--num-disparities goes to
# num_disparities): an error naming one is reported under the option's name. Generic names are left as they are
# (a library "size" is an image size, not --size).
GENERIC_NAMES = {"size", "out", "images", "image", "left", "right", "format", "name", "command", "func"}


def run(argv: Optional[Sequence[str]] = None, options: Optional[Dict[str, str]] = None) -> int:
    """Parses ``argv`` (default: ``sys.argv[1:]``) and runs the subcommand; errors propagate. ``options`` receives
    the subcommand's option names by argument name (num_disparities -> --num-disparities)."""
    parser = build_parser()
    args = parser.parse_args(None if argv is None else list(argv))
    if options is not None:
        sub = _subparser(parser, args.command)
        for action in sub._actions if sub is not None else []:
            longest = max(action.option_strings, key=len, default="")
            if longest.startswith("--") and action.dest not in GENERIC_NAMES:
                options[action.dest] = longest
    command: Command = args.func
    outputs.begin_run()
    status = 1
    try:
        status = command(args)
    finally:
        if status != 0:  # an exception, Ctrl-C or a failure status: nothing half-made stays behind
            outputs.remove_created()
    return status


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line and returns its exit status (see the module docstring)."""
    options: Dict[str, str] = {}
    try:
        return run(argv, options)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        _silence_stdout()
        return 1
    except CliError as e:
        return _fail(describe(e), e.status)
    except (stereorig.Error, ValueError, OSError) as e:
        return _fail(_as_option(describe(e), options), 1)


def _subparser(parser: argparse.ArgumentParser, command: str) -> Optional[argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found: Optional[argparse.ArgumentParser] = action.choices.get(command)
            return found
    return None


def _as_option(message: str, options: Dict[str, str]) -> str:
    """ "num_disparities: expected ..." -> "--num-disparities: expected ..." when the command has that option."""
    match = re.match(r"([a-z_][a-z0-9_]*): ", message)
    if match and match.group(1) in options:
        return options[match.group(1)] + message[match.end(1) :]
    return message


def _fail(message: str, status: int) -> int:
    sys.stderr.write(f"{PROG}: error: {message}\n")
    return status


def _silence_stdout() -> None:
    # The reader went away (`stereorig info f | head`): no "Exception ignored" noise at exit.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


__all__: List[str] = ["main", "run", "build_parser"]
