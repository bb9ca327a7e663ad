"""Errors the command line reports as one line, and the helpers that raise them."""

from __future__ import annotations

import argparse
import os
from typing import NoReturn

PROG = "stereorig"


class CliError(Exception):
    """A user-facing failure: printed as "stereorig: error: <message>", exit status ``status``."""

    def __init__(self, message: str, status: int = 1) -> None:
        super().__init__(message)
        self.status = status


def one_line(message: str) -> str:
    """``message`` with every run of whitespace (newlines too) collapsed to one space."""
    return " ".join(message.split())


def describe(error: BaseException) -> str:
    """A short, one-line description of ``error`` for the user."""
    if isinstance(error, OSError) and error.strerror and error.filename is not None:
        return one_line(f"{os.fsdecode(error.filename)}: {error.strerror}")
    return one_line(str(error)) or type(error).__name__


def require_file(path: str) -> str:
    """``path`` if it is an existing file, else a :class:`CliError` saying what is wrong."""
    if not os.path.exists(path):
        raise CliError(f"{path}: no such file")
    if os.path.isdir(path):
        raise CliError(f"{path}: is a directory, expected a file")
    return path


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line "stereorig: error: ..." and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{PROG}: error: {one_line(message)}\n")
