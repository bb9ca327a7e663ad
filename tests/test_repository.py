"""The clone stands alone: no tracked file reads a folder beside the checkout or a path in someone's
workspace or home. Everything the tests, benchmarks and the demo read is in the repository or in a Debian/PyPI
package that `make deps` installs (paths under /usr, /var/lib/apt, /dev)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# The folder CI lays beside the checkout (reached as a relative path, or joined with pathlib), or absolute paths
# of a workspace, a home folder or a mount. Spelled in pieces so that this file does not name them itself.
SIBLING = "sha" + "red"
WORKSPACES = "|".join(("wo" + "rk", "ho" + "me", "ro" + "ot", "mnt", "srv", "media"))
FORBIDDEN = re.compile(rf"\.\./{SIBLING}\b|\.parent / \"{SIBLING}\"|(?<![\w.~-])/(?:{WORKSPACES})/")


def tracked_text_files() -> list[Path]:
    names = subprocess.run(
        ["git", "-C", str(ROOT), "ls-files", "-z"], check=True, capture_output=True, text=True
    ).stdout.split("\0")
    files = []
    for name in filter(None, names):
        path = ROOT / name
        data = path.read_bytes() if path.is_file() else b""
        if b"\0" not in data[:8192]:  # text, not an image or a data file
            files.append(path)
    return files


def test_no_tracked_file_points_outside_the_repository() -> None:
    files = tracked_text_files()
    assert len(files) > 300
    found = []
    for path in files:
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if FORBIDDEN.search(line):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not found, "paths outside the repository:\n" + "\n".join(found)


def test_the_middlebury_pairs_are_in_the_repository() -> None:
    for pair in ("teddy", "cones"):
        for name in ("left.png", "right.png", "disp2.pgm", "disp6.pgm"):
            assert (ROOT / "tests" / "data" / "middlebury" / pair / name).is_file(), (pair, name)
