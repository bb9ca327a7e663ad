"""Boot the kernel under qemu's software emulation and follow its serial console.

The console is the only channel back: init.sh prints marker lines `@@v4l2vm:<token>:...@@` (the token is
fresh per run and travels on the kernel command line, so nothing the command prints can fake one). Lines
before the command starts are boot noise, kept in the log and shown only on failure or with `verbose`; the
command's own output is echoed live.
"""

from __future__ import annotations

import os
import re
import secrets
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from kernel import Kernel

QEMU = "qemu-system-x86_64"


@dataclass
class VmResult:
    status: int | None  # the command's exit status; None when it never finished
    reason: str  # why status is None ("timeout after 600 s", "VM setup failed", ...), else ""
    boot_seconds: float | None  # qemu start to command start
    command_seconds: float | None
    qemu_seconds: float
    log_lines: list[str] = field(default_factory=list)


def qemu_command(kernel: Kernel, initramfs: Path, work: Path, token: str, memory_mb: int, cpus: int) -> list[str]:
    append = " ".join(
        [
            "console=ttyS0,115200",
            "quiet",
            "panic=-1",  # a kernel panic reboots at once, and -no-reboot turns that into qemu exiting
            "mitigations=off",  # speculative-execution workarounds only cost emulated time here
            f"v4l2vm.token={token}",
        ]
    )
    virtfs = "local,security_model=none,multidevs=remap"
    return [
        QEMU,
        "-accel", "tcg",
        # Every instruction set TCG emulates (numpy's and OpenCV's SIMD paths run as on the host), but 4-level
        # paging: 5-level (la57) page walks only cost emulated time.
        "-cpu", os.environ.get("V4L2_VM_QEMU_CPU", "max,la57=off"),
        "-smp", str(cpus),
        "-m", f"{memory_mb}M",
        "-nodefaults", "-no-user-config", "-display", "none", "-vga", "none",
        "-serial", "stdio", "-monitor", "none", "-no-reboot",
        "-kernel", str(kernel.vmlinux),  # ELF: qemu enters it through PVH
        "-initrd", str(initramfs),
        "-append", append,
        "-virtfs", f"{virtfs},path=/,mount_tag=hostroot,readonly=on",
        "-virtfs", f"{virtfs},path={work},mount_tag=work",
    ]  # fmt: skip


def boot(
    kernel: Kernel,
    initramfs: Path,
    work: Path,
    *,
    timeout: float,
    memory_mb: int,
    cpus: int,
    verbose: bool,
    console_log: Path,
) -> VmResult:
    token = secrets.token_hex(8)
    marker = re.compile(r"@@v4l2vm:" + token + r":([^@]*)@@")
    cmd = qemu_command(kernel, initramfs, work, token, memory_mb, cpus)
    lines: list[str] = []
    state: dict[str, object] = {}
    finished = threading.Event()

    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)

    def reader() -> None:
        assert proc.stdout is not None
        with console_log.open("w", encoding="utf-8", errors="replace") as log:
            for raw in proc.stdout:
                line = raw.decode("utf-8", errors="replace").rstrip("\r\n").replace("\r", "")
                log.write(f"[{time.monotonic() - t0:7.2f}] {line}\n")  # host clock, for diagnosing slow boots
                log.flush()
                lines.append(line)
                found = marker.search(line)
                if found:
                    before = line[: found.start()]  # output that did not end with a newline
                    if before and (verbose or "start" in state):
                        sys.stdout.write(before + "\n")
                    event = found.group(1)
                    if event.startswith("command-start"):
                        state["start"] = time.monotonic()
                    elif event.startswith("exit="):
                        state["exit"] = time.monotonic()
                        state["status"] = int(event.split()[0][len("exit=") :])
                        finished.set()
                    elif event == "setup-failed":
                        state["setup_failed"] = True
                        finished.set()
                    continue
                if verbose or ("start" in state and "exit" not in state):
                    sys.stdout.write(line + "\n")
                    sys.stdout.flush()
        finished.set()  # qemu closed its output: it has exited

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    reason = ""
    if not finished.wait(timeout):
        reason = f"timeout after {timeout:.0f} s"
    if "status" in state or state.get("setup_failed"):
        try:
            proc.wait(timeout=20)  # init powers the VM off right after the marker
        except subprocess.TimeoutExpired:
            pass
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    thread.join(timeout=5)
    qemu_seconds = time.monotonic() - t0

    status = state.get("status")
    if status is None and not reason:
        if state.get("setup_failed"):
            reason = "VM setup failed (see the console log)"
        else:
            reason = f"qemu exited with code {proc.returncode} before the command finished"
    start = state.get("start")
    end = state.get("exit")
    return VmResult(
        status=status if isinstance(status, int) else None,
        reason=reason,
        boot_seconds=(start - t0) if isinstance(start, float) else None,
        command_seconds=(end - start) if isinstance(start, float) and isinstance(end, float) else None,
        qemu_seconds=qemu_seconds,
        log_lines=lines,
    )
