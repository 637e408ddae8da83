"""Atomic file writes for the report outputs (temp file + os.replace).

Writes go through the io package's helper (``ematk.io._atomic.atomic_write``)
when it is available; a local equivalent is used otherwise.

Only the report package writes through this helper; it never opens or
modifies an input file.  A file is first written to a temporary file in the
target directory, flushed and fsynced, then moved over the target with
:func:`os.replace`, so a reader never sees a half-written report.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import EmatkError

__all__ = ["atomic_write_bytes", "atomic_write_text"]


def _io_atomic_writer():
    try:
        from ..io._atomic import atomic_write
    except ImportError:
        return None
    return atomic_write


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically.

    Parameters
    ----------
    path : str or PathLike
        Target file; its directory must exist.
    data : bytes
        File content.

    Returns
    -------
    pathlib.Path
        The target path.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise EmatkError(f"{directory}: output directory does not exist")
    io_writer = _io_atomic_writer()
    if io_writer is not None:
        with io_writer(path) as fh:
            fh.write(data)
        return path
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write_bytes`)."""
    return atomic_write_bytes(path, text.encode(encoding))
