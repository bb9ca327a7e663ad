"""The files one command writes: checked before any work starts, removed again when the command fails.

A command declares its outputs first (``output_file``, ``output_folder``), so a typo in ``--report`` fails in
a second instead of after a long calibration. Every file is then written atomically (``stereorig.files``);
what did not exist before the run (files, and folders with all they hold) is removed by ``main`` when the command
fails (``remove_created``), so a command that exits 1 leaves no half-made output (a file it replaced keeps its
new, complete contents: the replacement was atomic).
"""

from __future__ import annotations

import os
import shutil
from typing import List, Optional

from stereorig import _core
from stereorig.cli.errors import CliError, describe

# Absolute paths this run is to create, in order (folders before the files in them).
_created: List[str] = []


def begin_run() -> None:
    _created.clear()


def output_folder(path: str, flag: str) -> str:
    """``path`` as an output folder: created (with its parents) if missing, refused if a file is in the way."""
    if os.path.isdir(path):
        if not os.access(path, os.W_OK | os.X_OK):
            raise CliError(f"{flag}: {path}: the folder is not writable")
        return path
    if os.path.lexists(path):
        raise CliError(f"{flag}: {path}: exists and is not a folder")
    missing = []
    head = os.path.abspath(path)
    while head and not os.path.lexists(head):
        missing.append(head)
        head = os.path.dirname(head)
    try:
        os.makedirs(path)
    except OSError as e:
        raise CliError(f"{flag}: {describe(e)}") from e
    _created.extend(reversed(missing))
    return path


def output_file(path: Optional[str], flag: str, make_folder: bool = False) -> Optional[str]:
    """``path`` checked for writing (its folder exists or, with ``make_folder``, is created); None passes."""
    if path is None:
        return None
    if make_folder:
        output_folder(os.path.dirname(os.path.abspath(path)), flag)
    try:
        _core.check_writable_path(path, flag)
    except (OSError, ValueError) as e:
        raise CliError(f"{flag}: {describe(e)}") from e
    if not os.path.lexists(path):
        _created.append(os.path.abspath(path))
    return path


def remove_created() -> List[str]:
    """Removes what this run created: its files, and its folders with everything written into them (they did not
    exist before the run). Returns what it removed."""
    removed = []
    for path in reversed(_created):
        try:
            if os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path)
            elif os.path.lexists(path):
                os.unlink(path)
            else:
                continue
            removed.append(path)
        except OSError:
            pass
    _created.clear()
    return removed


__all__: List[str] = ["begin_run", "output_file", "output_folder", "remove_created"]
