"""Build the VM's initramfs: busybox-static, the init script and the kernel modules it loads.

The archive is a plain (uncompressed) newc cpio written here, so no cpio tool is needed and the guest spends
no emulated time decompressing. It is cached next to the kernel under a name that hashes everything that goes
into it (init script, busybox binary, module list), so editing init.sh rebuilds it and nothing else does.
"""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

from kernel import Kernel

HERE = Path(__file__).resolve().parent
INIT_SCRIPT = HERE / "init.sh"
BUSYBOX = Path("/bin/busybox")  # Debian's busybox-static


class InitramfsError(RuntimeError):
    pass


class _Newc:
    """Minimal writer of the SVR4 "newc" cpio format the kernel unpacks into its rootfs."""

    def __init__(self) -> None:
        self.chunks: list[bytes] = []
        self.inode = 1

    def _entry(self, name: str, mode: int, data: bytes = b"", rdev: tuple[int, int] = (0, 0)) -> None:
        fields = [self.inode, mode, 0, 0, 1, 0, len(data), 0, 0, rdev[0], rdev[1], len(name) + 1, 0]
        header = b"070701" + b"".join(b"%08X" % f for f in fields)
        self.inode += 1
        blob = header + name.encode() + b"\0"
        blob += b"\0" * (-len(blob) % 4)
        blob += data + b"\0" * (-len(data) % 4)
        self.chunks.append(blob)

    def directory(self, name: str) -> None:
        self._entry(name, stat.S_IFDIR | 0o755)

    def file(self, name: str, data: bytes, mode: int = 0o644) -> None:
        self._entry(name, stat.S_IFREG | mode, data)

    def char_device(self, name: str, major: int, minor: int) -> None:
        self._entry(name, stat.S_IFCHR | 0o600, rdev=(major, minor))

    def finish(self) -> bytes:
        self._entry("TRAILER!!!", 0)
        return b"".join(self.chunks)


def _parents(path: str) -> list[str]:
    parts = path.split("/")[:-1]
    return ["/".join(parts[: i + 1]) for i in range(len(parts))]


def ensure_initramfs(kernel: Kernel) -> Path:
    if not BUSYBOX.exists():
        raise InitramfsError(f"{BUSYBOX} is missing: install busybox-static (`make deps`)")
    boot, media = kernel.load_order("boot"), kernel.load_order("media")
    init = INIT_SCRIPT.read_bytes()
    busybox = BUSYBOX.read_bytes()
    key = hashlib.sha256()
    for part in (init, busybox, "\n".join(boot + ["--"] + media).encode()):
        key.update(hashlib.sha256(part).digest())
    target = kernel.directory / f"initramfs-{key.hexdigest()[:16]}.cpio"
    if target.exists():
        return target

    archive = _Newc()
    dirs: set[str] = set()

    def mkdirs(path: str) -> None:
        for d in _parents(path):
            if d not in dirs:
                dirs.add(d)
                archive.directory(d)

    for d in ("bin", "dev", "proc", "sys", "tmp", "host", "job", "etc"):
        mkdirs(d + "/x")
    # The kernel opens /dev/console for init before anything can mount devtmpfs.
    archive.char_device("dev/console", 5, 1)
    archive.file("bin/busybox", busybox, 0o755)
    archive.file("init", init, 0o755)
    prefix = f"lib/modules/{kernel.release}/"
    for rel in boot + media:
        mkdirs(prefix + rel)
        archive.file(prefix + rel, (kernel.modules_dir / rel).read_bytes())
    archive.file("etc/modules.boot", "".join(prefix + r + "\n" for r in boot).encode())
    archive.file("etc/modules.media", "".join(prefix + r + "\n" for r in media).encode())

    for old in kernel.directory.glob("initramfs-*.cpio"):
        old.unlink()
    tmp = target.with_suffix(f".tmp{os.getpid()}")  # concurrent runs each write their own, then rename
    tmp.write_bytes(archive.finish())
    os.replace(tmp, target)
    return target
