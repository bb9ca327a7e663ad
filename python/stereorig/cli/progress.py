"""A one-line progress indicator on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Optional, TextIO, Type


class Progress:
    """``with Progress(n) as p: p.step(label)`` redraws "[k/n] label" in place; silent unless a TTY."""

    def __init__(self, total: int, stream: Optional[TextIO] = None) -> None:
        self.total = total
        self.done = 0
        self.stream = sys.stderr if stream is None else stream
        self.enabled = total > 1 and _isatty(self.stream)
        self._width = 0

    def step(self, label: str) -> None:
        """Marks the start of item ``label`` (the next of ``total``)."""
        self.done += 1
        if self.enabled:
            text = f"[{self.done}/{self.total}] {label}"
            self.stream.write("\r" + text.ljust(self._width))
            self.stream.flush()
            self._width = len(text)

    def clear(self) -> None:
        """Erases the indicator so that ordinary output starts on a clean line."""
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
            self._width = 0

    def __enter__(self) -> "Progress":
        return self

    def __exit__(
        self,
        exc_type: Optional[Type[BaseException]],
        exc: Optional[BaseException],
        tb: Optional[TracebackType],
    ) -> None:
        self.clear()


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
