"""Where the C++ benchmark binaries are: the `make build` tree first, else the newest other build/*/ tree."""
from __future__ import annotations

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def find_binary(name: str) -> Path:
    """build/wheel/cpp/benchmarks/NAME, else the newest build/*/cpp/benchmarks/NAME; exits with a hint if none."""
    default = REPO / "build" / "wheel" / "cpp" / "benchmarks" / name
    if default.is_file():
        return default
    others = sorted((p for p in (REPO / "build").glob(f"*/cpp/benchmarks/{name}") if p.is_file()),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    if not others:
        sys.exit(f"{name} not found: run `make build` first")
    return others[0]
