"""Reading a user's or a pack's file without being stopped by it.

Every file shadergen reads as input (a .sg file and its imports, a pack's manifest.json and
sources) goes through ``read_regular``: it is opened without blocking and refused unless it
is a regular file (a FIFO would block the read forever, a character device such as /dev/zero
never ends), and read only up to its limit (one byte more tells that it is over).
docs/reliability.md lists the limits.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path


class NotRegular(OSError):
    """The path names a FIFO, a device, a socket or a folder: nothing shadergen reads."""


class TooLarge(OSError):
    """The file is larger than the limit it is read under."""


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a folder")):
        if test(mode):
            return name
    return "not a regular file"


def read_regular(path: str | Path, limit: int) -> bytes:
    """The bytes of the regular file at path (symbolic links followed), at most `limit`.
    Raises NotRegular, TooLarge (both OSErrors naming the file) or the open's OSError."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags)        # O_NONBLOCK: opening a FIFO with no writer returns
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotRegular(errno.EINVAL, f"is {_kind(mode)}, not a regular file", str(path))
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    finally:
        os.close(fd)
    if size > limit:
        raise TooLarge(errno.EFBIG, f"is over {limit} bytes, the limit", str(path))
    return b"".join(chunks)


def is_regular(path: str | Path) -> bool:
    """A regular file (after links), without opening it."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False
