"""What marks a file as a sealed pack (robograde.pack), without the machinery that reads one.

Commands that refuse a pack (``solve``) or route to it (``check``) ask :func:`is_pack` first;
this module imports nothing heavy, so asking costs nothing when the file is a problem.
"""

from __future__ import annotations

import os
import stat

__all__ = ["FORMAT", "GZIP_MAGIC", "NO_KEY", "is_pack"]

FORMAT = "robograde-pack"
GZIP_MAGIC = b"\x1f\x8b"
NO_KEY = "this pack holds no answer key"


def is_pack(path: str | os.PathLike) -> bool:
    """Whether ``path`` is meant as a pack: named ``*.rgpack`` (``.rgpack.gz``), gzip data, or JSON
    whose first bytes say ``robograde-pack``."""
    name = os.fspath(path)
    if name.endswith((".rgpack", ".rgpack.gz")):
        return True
    try:  # only a regular file is looked into: a FIFO or device would block or never end
        if not stat.S_ISREG(os.stat(name).st_mode):
            return False
        with open(name, "rb") as handle:
            head = handle.read(4096)  # as far as spec.py looks for the marker (a pack given to another command)
    except OSError:
        return False
    return head.startswith(GZIP_MAGIC) or (head.lstrip().startswith(b"{") and FORMAT.encode() in head)
