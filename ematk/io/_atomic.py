"""Atomic file output: write to a temporary file in the target folder, then rename.

A reader never sees a half-written file, and an interrupted write leaves the
previous file (if any) untouched.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from ..errors import DataError

__all__ = [
    "atomic_write",
    "atomic_path",
    "check_not_input",
    "same_file",
    "write_bytes",
    "write_text",
    "make_dir",
    "file_size",
]


def _os_error(path: str | os.PathLike, exc: OSError, what: str = "cannot write") -> DataError:
    """:class:`DataError` naming ``path`` and the operating-system reason of ``exc``."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    return DataError(f"{what} {os.fspath(path)!r}: {reason}")


def make_dir(path: str | os.PathLike) -> Path:
    """Create the folder ``path`` and its parents if missing (``mkdir -p``); return it.

    Parameters
    ----------
    path : path-like
        Folder to create.

    Raises
    ------
    DataError
        When the folder cannot be created (no permission, a file of that
        name, read-only file system ...); the message names the path and the
        operating-system reason.
    """
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _os_error(p, exc, "cannot create folder") from exc
    return p


def file_size(path: str | os.PathLike) -> int:
    """Size of the file ``path`` [bytes]; :class:`DataError` if it cannot be read."""
    try:
        return os.stat(path).st_size
    except OSError as exc:
        raise _os_error(path, exc, "cannot stat") from exc


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when two paths name the same existing file (or the same resolved path)."""
    pa, pb = Path(a), Path(b)
    try:
        if pa.exists() and pb.exists():
            return os.path.samefile(pa, pb)
    except OSError:
        pass
    return pa.resolve() == pb.resolve()


def check_not_input(path: str | os.PathLike, inputs=()) -> None:
    """Raise :class:`DataError` when ``path`` is one of the ``inputs`` files.

    Parameters
    ----------
    path : path-like
        File about to be written.
    inputs : iterable of path-like
        Files that were read to produce the data being written.
    """
    for p in inputs or ():
        if p is not None and same_file(path, p):
            raise DataError(f"refusing to overwrite input file {os.fspath(path)!r}")


def _chmod_like_new_file(tmp: str, target: Path) -> None:
    """Give the temporary file the mode a plain ``open(target, "w")`` would.

    :func:`tempfile.mkstemp` creates files readable by the owner only; an
    output should keep the mode of the file it replaces, or get the usual
    ``0o666`` less the umask.
    """
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    with contextlib.suppress(OSError):
        os.chmod(tmp, mode)


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, *, overwrite: bool = True) -> Iterator[BinaryIO]:
    """Open a temporary binary file next to ``path``; rename it onto ``path`` on success.

    An :class:`OSError` while creating, writing or renaming the file (missing
    folder, no permission, disk full ...) is raised as :class:`DataError`
    naming ``path`` and the operating-system reason.

    Parameters
    ----------
    path : path-like
        Final file name.
    overwrite : bool
        If False and ``path`` exists, raise :class:`DataError` before writing.

    Yields
    ------
    file object
        Binary file handle to write to.  On an exception the temporary file is
        removed and ``path`` is left as it was.
    """
    path = Path(path)
    if not overwrite and path.exists():
        raise DataError(f"{os.fspath(path)!r} exists; pass overwrite=True to replace it")
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise _os_error(path, exc) from exc
    _chmod_like_new_file(tmp, path)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _os_error(path, exc) from exc
        raise


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, *, overwrite: bool = True) -> Iterator[str]:
    """Like :func:`atomic_write` but yields a temporary *path* (for libraries such as h5py).

    The temporary file lives in the target folder and is renamed onto
    ``path`` only when the block finishes without an exception.  An
    :class:`OSError` (from creating the temporary file, from the block or
    from the rename) is raised as :class:`DataError` naming ``path`` and the
    operating-system reason.
    """
    path = Path(path)
    if not overwrite and path.exists():
        raise DataError(f"{os.fspath(path)!r} exists; pass overwrite=True to replace it")
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
        os.close(fd)
    except OSError as exc:
        raise _os_error(path, exc) from exc
    _chmod_like_new_file(tmp, path)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _os_error(path, exc) from exc
        raise


def write_bytes(path: str | os.PathLike, data: bytes, *, inputs=(), overwrite: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    Parameters
    ----------
    path : path-like
        Target file; its folder must exist.
    data : bytes
        File content.
    inputs : sequence of path-like
        Files the content was produced from: writing onto one of them raises
        :class:`DataError` (an input is never modified).
    overwrite : bool
        If False and ``path`` exists, raise :class:`DataError`.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise DataError(f"cannot write {os.fspath(path)!r}: output folder {os.fspath(directory)!r} does not exist")
    check_not_input(path, inputs)
    with atomic_write(path, overwrite=overwrite) as fh:
        fh.write(data)
    return path


def write_text(
    path: str | os.PathLike, text: str, *, encoding: str = "utf-8", inputs=(), overwrite: bool = True
) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`write_bytes`)."""
    return write_bytes(path, text.encode(encoding), inputs=inputs, overwrite=overwrite)
