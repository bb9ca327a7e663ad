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
    others = sorted(
        (p for p in (REPO / "build").glob(f"*/cpp/benchmarks/{name}") if p.is_file()),
        key=lambda p: p.stat().st_mtime,
        reverse=True,
    )
    if not others:
        sys.exit(f"{name} not found: run `make build-bench` (or `make bench`) first")
    return others[0]


def run_passthrough(name: str, env_var: str, argv: list[str], doc: str) -> int:
    """Runs benchmark binary NAME with argv and lets its table stream through; returns the exit status.

    The binary is the first argument if it is not an option, else $ENV_VAR, else find_binary(NAME)."""
    import os
    import subprocess

    script = Path(sys.argv[0]).name
    if argv and argv[0] in ("-h", "--help"):
        print(doc)
        return 0
    if argv and not argv[0].startswith("-"):
        binary, args = Path(argv[0]), argv[1:]
    elif os.environ.get(env_var):
        binary, args = Path(os.environ[env_var]), argv
    else:
        binary, args = find_binary(name), argv
    if not (binary.is_file() and os.access(binary, os.X_OK)):
        print(f"{script}: {binary} is not an executable file", file=sys.stderr)
        return 1
    print(f"# {binary}", flush=True)
    try:
        result = subprocess.run([str(binary), *args], check=False)
    except OSError as e:
        print(f"{script}: cannot run {binary}: {e}", file=sys.stderr)
        return 1
    if result.returncode != 0:
        print(f"{script}: {binary.name} failed with exit status {result.returncode}", file=sys.stderr)
        return result.returncode if result.returncode > 0 else 1
    return 0
