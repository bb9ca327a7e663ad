"""List what the VM's V4L2 devices offer: formats, frame sizes, frame intervals, inputs and controls.

    scripts/v4l2_vm/run -- python scripts/v4l2_vm/probe.py [/dev/videoN ...]

Standard library only (ioctls on <linux/videodev2.h> structures packed by hand), so it runs with any python.
"""

from __future__ import annotations

import fcntl
import os
import struct
import sys
from typing import Any


def _ioc(direction: int, nr: int, size: int) -> int:
    return (direction << 30) | (size << 16) | (ord("V") << 8) | nr


FMTDESC = struct.Struct("III32sII12x")
FRMSIZE = struct.Struct("IIIIIIIII8x")  # index pixel_format type + discrete/stepwise union (6 u32) + reserved
FRMIVAL = struct.Struct("IIIIIIIIIII8x")  # index pixel_format width height type + union (6 u32) + reserved
QUERYCTRL = struct.Struct("II32siiiiI8x")  # struct v4l2_queryctrl, 68 bytes
INPUT = struct.Struct("I32sIIIQII16x")  # struct v4l2_input, 80 bytes
ENUM_FMT, ENUM_FRAMESIZES, ENUM_FRAMEINTERVALS = _ioc(3, 2, 64), _ioc(3, 74, 44), _ioc(3, 75, 52)
QUERYCTRL_IOC, ENUMINPUT = _ioc(3, 36, 68), _ioc(3, 26, 80)
CTRL_FLAG_NEXT_CTRL, CTRL_FLAG_DISABLED = 0x80000000, 0x0001
CTRL_TYPES = {
    1: "int", 2: "bool", 3: "menu", 4: "button", 5: "int64", 6: "class", 7: "string", 8: "bitmask", 9: "intmenu",
}  # fmt: skip
INPUT_TYPES = {1: "tuner", 2: "camera", 3: "touch"}


def query(fd: int, request: int, layout: struct.Struct, *fields: object) -> tuple[Any, ...] | None:
    buf = bytearray(layout.pack(*fields))
    try:
        fcntl.ioctl(fd, request, buf)
    except OSError:
        return None
    return layout.unpack(buf)


def text(raw: bytes) -> str:
    return raw.split(b"\0")[0].decode(errors="replace")


def fourcc(value: int) -> str:
    return struct.pack("<I", value).decode(errors="replace")


def intervals(fd: int, pixfmt: int, width: int, height: int) -> str:
    rates = []
    for i in range(64):
        r = query(fd, ENUM_FRAMEINTERVALS, FRMIVAL, i, pixfmt, width, height, *[0] * 7)
        if r is None:
            break
        if r[4] != 1:  # continuous / stepwise
            return f"stepwise {r[5]}/{r[6]} .. {r[7]}/{r[8]} s"
        rates.append(f"{r[6] / r[5]:g}")
    return "fps " + " ".join(rates)


def probe(path: str) -> None:
    fd = os.open(path, os.O_RDWR)
    print(f"== {path}")
    for i in range(16):
        r = query(fd, ENUMINPUT, INPUT, i, b"", 0, 0, 0, 0, 0, 0)
        if r is None:
            break
        print(f"input {i}: {text(r[1])} ({INPUT_TYPES.get(r[2], r[2])})")
    for i in range(200):
        f = query(fd, ENUM_FMT, FMTDESC, i, 1, 0, b"", 0, 0)
        if f is None:
            break
        print(f"format {fourcc(f[4])} {text(f[3])}")
        if i > 0:
            continue  # sizes and rates are the same for every format in vivid: list them once
        for j in range(64):
            s = query(fd, ENUM_FRAMESIZES, FRMSIZE, j, f[4], *[0] * 7)
            if s is None:
                break
            if s[2] != 1:
                print(f"  sizes stepwise {s[3]}..{s[4]} x {s[6]}..{s[7]}")
                break
            print(f"  {s[3]}x{s[4]}: {intervals(fd, f[4], s[3], s[4])}")
    cid = CTRL_FLAG_NEXT_CTRL
    while True:
        c = query(fd, QUERYCTRL_IOC, QUERYCTRL, cid, 0, b"", 0, 0, 0, 0, 0)
        if c is None:
            break
        ident, kind, name, lo, hi, step, default, flags = c
        if kind != 6 and not flags & CTRL_FLAG_DISABLED:
            kind_name = CTRL_TYPES.get(kind, kind)
            print(f"control 0x{ident:08x} {text(name)!r} {kind_name} [{lo}, {hi}] step {step} default {default}")
        cid = ident | CTRL_FLAG_NEXT_CTRL
    os.close(fd)


if __name__ == "__main__":
    for device in sys.argv[1:] or ["/dev/video0"]:
        probe(device)
