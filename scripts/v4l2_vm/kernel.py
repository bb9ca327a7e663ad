"""Fetch Debian 12's stock kernel and keep only what the VM boots with.

The package (linux-image-6.1.0-N-amd64, the one the `linux-image-amd64` metapackage points at) is downloaded
with `apt-get download`, unpacked with `dpkg -x`, indexed with `depmod -b`, and reduced to the uncompressed
kernel (vmlinux, booted via PVH) plus the modules the VM loads (their dependency closure, in load order).
The result lives in <cache>/kernel/<package>_<version>/ and is reused as long as apt offers the same version,
so a cached run never touches the network. The 70 MB .deb and its 400 MB unpacked tree are deleted afterwards.
"""

from __future__ import annotations

import json
import lzma
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

METAPACKAGE = "linux-image-amd64"

# Module sets, loaded in this order: the first gives the guest its 9p shares, the second the V4L2 test driver.
BOOT_MODULES = ["virtio_pci", "9pnet_virtio", "9p"]
MEDIA_MODULES = ["vivid"]


class KernelError(RuntimeError):
    pass


@dataclass(frozen=True)
class Kernel:
    package: str
    version: str  # Debian package version, the cache key
    release: str  # `uname -r` inside the guest
    directory: Path

    @property
    def vmlinux(self) -> Path:
        return self.directory / "vmlinux"

    @property
    def modules_dir(self) -> Path:
        return self.directory / "modules"

    def load_order(self, group: str) -> list[str]:
        """Module paths (relative to modules_dir) of `group` ("boot" or "media"), dependencies first."""
        order: list[str] = json.loads((self.directory / "load-order.json").read_text())[group]
        return order


def _run(cmd: list[str], cwd: Path | None = None) -> str:
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        raise KernelError(f"`{' '.join(cmd)}` failed ({done.returncode}): {done.stderr.strip()[-2000:]}")
    return done.stdout


def _candidate() -> tuple[str, str] | None:
    """(package, version) apt would install for linux-image-amd64, or None when apt knows no such package."""
    try:
        deps = _run(["apt-cache", "depends", METAPACKAGE])
    except (KernelError, FileNotFoundError):
        return None
    match = re.search(r"Depends:\s*(linux-image-[0-9][^\s]*-amd64)\s*$", deps, re.M)
    if not match:
        return None
    package = match.group(1)
    show = _run(["apt-cache", "show", "--no-all-versions", package])
    version = re.search(r"^Version:\s*(\S+)", show, re.M)
    if not version:
        raise KernelError(f"apt-cache show {package}: no Version field")
    return package, version.group(1)


APT_LISTS = Path("/var/lib/apt/lists")


def _apt_lists_stamp() -> str:
    """Changes whenever `apt-get update` brings new package lists (and so possibly a new kernel)."""
    lists = sorted(APT_LISTS.glob("*_Packages*")) if APT_LISTS.exists() else []
    return ";".join(f"{p.name}:{p.stat().st_mtime_ns}:{p.stat().st_size}" for p in lists)


def _cached_candidate(kernels: Path) -> tuple[str, str] | None:
    """_candidate(), remembered per state of apt's lists: asking apt-cache costs about 2 s."""
    memo = kernels / "candidate.json"
    stamp = _apt_lists_stamp()
    if stamp and memo.exists():
        saved = json.loads(memo.read_text())
        if saved.get("stamp") == stamp:
            return saved["package"], saved["version"]
    candidate = _candidate()
    if candidate is not None and stamp:
        kernels.mkdir(parents=True, exist_ok=True)
        memo.write_text(json.dumps({"stamp": stamp, "package": candidate[0], "version": candidate[1]}))
    return candidate


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.+-]", "_", text)


def _parse_modules_dep(path: Path) -> dict[str, list[str]]:
    deps: dict[str, list[str]] = {}
    for line in path.read_text().splitlines():
        if ":" in line:
            module, rest = line.split(":", 1)
            deps[module.strip()] = rest.split()
    return deps


def _module_name(path: str) -> str:
    return Path(path).name.split(".ko")[0].replace("-", "_")


def load_order(modules_dep: Path, builtin: Path, wanted: list[str], already: set[str]) -> list[str]:
    """Paths of `wanted` modules and their dependencies in an order insmod accepts (each after its deps).

    Built-in modules (modules.builtin) need no loading and are skipped; `already` holds paths loaded earlier.
    """
    deps = _parse_modules_dep(modules_dep)
    by_name = {_module_name(p): p for p in deps}
    builtin_names = {_module_name(p) for p in builtin.read_text().split()}
    order: list[str] = []
    seen = set(already)

    def visit(path: str) -> None:
        if path in seen:
            return
        seen.add(path)
        for dep in deps[path]:
            visit(dep)
        order.append(path)

    for name in wanted:
        if name in builtin_names:
            continue
        if name not in by_name:
            raise KernelError(f"module {name} is neither in modules.dep nor built in")
        visit(by_name[name])
    return order


def extract_vmlinux(bzimage: bytes) -> bytes:
    """The uncompressed ELF kernel inside Debian's xz-compressed bzImage.

    qemu boots an ELF kernel through its PVH entry point (CONFIG_PVH=y), skipping the real-mode setup and the
    in-guest xz decompression, which under TCG alone take about 4.5 s.
    """
    start = bzimage.find(b"\xfd7zXZ\x00")
    if start < 0:
        raise KernelError("vmlinuz: no xz payload found (is CONFIG_KERNEL_XZ still Debian's choice?)")
    elf = lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(bzimage[start:])
    if not elf.startswith(b"\x7fELF"):
        raise KernelError("vmlinuz: the xz payload is not an ELF image")
    return elf


def _build(package: str, version: str, target: Path, scratch_parent: Path) -> None:
    scratch_parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="kernel-", dir=scratch_parent) as scratch_name:
        scratch = Path(scratch_name)
        # APT::Sandbox::User=root: the download dir is root's; without it apt warns about the _apt user.
        _run(["apt-get", "download", "-q", "-o", "APT::Sandbox::User=root", f"{package}={version}"], cwd=scratch)
        debs = list(scratch.glob("*.deb"))
        if len(debs) != 1:
            raise KernelError(f"apt-get download {package}={version} produced {debs}")
        deb_size = debs[0].stat().st_size
        root = scratch / "root"
        _run(["dpkg", "-x", str(debs[0]), str(root)])
        debs[0].unlink()
        releases = [p.name for p in (root / "lib/modules").iterdir()]
        if len(releases) != 1:
            raise KernelError(f"{package}: expected one module tree, found {releases}")
        release = releases[0]
        _run(["depmod", "-b", str(root), release])
        mod_root = root / "lib/modules" / release
        boot = load_order(mod_root / "modules.dep", mod_root / "modules.builtin", BOOT_MODULES, set())
        media = load_order(mod_root / "modules.dep", mod_root / "modules.builtin", MEDIA_MODULES, set(boot))

        staging = scratch / "out"
        (staging / "modules").mkdir(parents=True)
        (staging / "vmlinux").write_bytes(extract_vmlinux((root / "boot" / f"vmlinuz-{release}").read_bytes()))
        for rel in boot + media:
            dest = staging / "modules" / rel
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(mod_root / rel, dest)
        (staging / "load-order.json").write_text(json.dumps({"boot": boot, "media": media}, indent=1))
        (staging / "kernel.json").write_text(
            json.dumps({"package": package, "version": version, "release": release, "deb_bytes": deb_size})
        )
        if (target / "kernel.json").exists():
            return  # a concurrent run finished first; keep its copy, which may be in use
        if target.exists():
            shutil.rmtree(target)  # leftover of an interrupted run (kernel.json is written last)
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            staging.rename(target)  # atomic: a half-built cache entry is never visible
        except OSError:
            if not (target / "kernel.json").exists():
                raise


def _from_dir(directory: Path) -> Kernel:
    meta = json.loads((directory / "kernel.json").read_text())
    return Kernel(meta["package"], meta["version"], meta["release"], directory)


def ensure_kernel(cache: Path, log: Callable[[str], None]) -> Kernel:
    """The cached kernel for apt's current candidate, fetching it first when it is not cached yet."""
    kernels = cache / "kernel"
    candidate = _cached_candidate(kernels)
    cached_any = kernels.exists() and any(kernels.glob("*/kernel.json"))
    if candidate is None and not cached_any and os.geteuid() == 0:
        log("kernel: apt has no package lists yet; running apt-get update")
        _run(["apt-get", "update", "-qq"])
        candidate = _cached_candidate(kernels)
    if candidate is None:
        cached = sorted(kernels.glob("*/kernel.json")) if kernels.exists() else []
        if cached:
            log(f"kernel: apt knows no {METAPACKAGE}; using cached {cached[-1].parent.name}")
            return _from_dir(cached[-1].parent)
        raise KernelError(f"apt knows no {METAPACKAGE} candidate: run `apt-get update` (or `make deps`) first")
    package, version = candidate
    directory = kernels / f"{package}_{_safe(version)}"
    if (directory / "kernel.json").exists():
        return _from_dir(directory)
    log(f"kernel: fetching {package} {version} (apt-get download + dpkg -x, ~70 MB)")
    _build(package, version, directory, cache / "tmp")
    for other in kernels.iterdir():  # a newer kernel replaced them
        if other != directory and other.is_dir():
            shutil.rmtree(other, ignore_errors=True)
    return _from_dir(directory)
