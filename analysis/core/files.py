"""Every file of the workflow is written whole or not at all: to a temporary name beside it,
unique to the host and the process (several hosts of a cluster may share a campaign folder),
then renamed over it.

Standard library only: Make calls modules that use it before the project's environment exists.
"""

from __future__ import annotations

import contextlib
import os
import socket
from pathlib import Path

__all__ = ["temporary", "write_atomic"]


def _temporary_name(path: Path) -> Path:
    return path.with_name(f"{path.name}.{socket.gethostname()}.{os.getpid()}.tmp")


@contextlib.contextmanager
def temporary(path):
    """A temporary path beside ``path`` (unique to this host and process) to write to; it
    replaces ``path`` when the block ends, and is removed if the block fails."""
    path = Path(path)
    tmp = _temporary_name(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_atomic(path, content) -> Path:
    """Write ``content`` (str or bytes) to ``path`` whole or not at all (:func:`temporary`)."""
    with temporary(path) as tmp:
        if isinstance(content, bytes):
            tmp.write_bytes(content)
        else:
            tmp.write_text(content)
    return Path(path)
