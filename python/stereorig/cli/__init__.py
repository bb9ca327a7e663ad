"""The ``stereorig`` command line: ``stereorig info|convert|undistort`` (see :mod:`stereorig.cli.main`)."""

from __future__ import annotations

from stereorig.cli.main import main

__all__ = ["main"]
