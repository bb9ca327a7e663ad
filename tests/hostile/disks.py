"""The small_disk fixture: tmpfs disks of a chosen size (a module, not a conftest.py, which would shadow
tests/conftest.py for the modules that import from it)."""

from __future__ import annotations

import os
import subprocess
import uuid
from pathlib import Path
from typing import Callable, Iterator

import pytest


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Callable[[str], Path]]:
    """mount(size) -> a fresh tmpfs of that size ("1m"), unmounted after the test. Needs root, as CI runs;
    elsewhere the test skips, saying why."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (CI runs as root)")
    mounts: list[Path] = []

    def mount(size: str = "1m") -> Path:
        path = tmp_path / f"disk-{uuid.uuid4().hex[:8]}"
        path.mkdir()
        subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], check=True)
        mounts.append(path)
        return path

    try:
        yield mount
    finally:
        for path in mounts:
            subprocess.run(["umount", "-l", str(path)], check=True)
