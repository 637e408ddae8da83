"""Atomic file output: write to a temporary file in the target folder, then rename.

A reader never sees a half-written file, and an interrupted write leaves the
previous file (if any) untouched.  A character device or FIFO given as the
output is written through, never replaced by a regular file; temporary files
(``.<name>.<pid>.<random>.tmp``) left by a killed writer are removed by the
next write of the same file.  :func:`check_not_input` refuses an output that
is one of the inputs (symlinks and hard links included).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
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
    "clean_stale_temporaries",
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


def _real(p: str | os.PathLike) -> str:
    """Absolute path with every symlink resolved (never raises, also for loops)."""
    return os.path.realpath(os.path.abspath(os.fspath(p)))


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when two paths name the same file.

    Existing files are compared by device and inode, so a symlink, a hard
    link, a relative or an absolute name of one file are all the same file;
    names that do not exist (yet) are compared after resolving every symlink
    of their folders.
    """
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return _real(a) == _real(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_not_input(path: str | os.PathLike, inputs=()) -> None:
    """Raise :class:`DataError` when ``path`` is one of the ``inputs`` files.

    The comparison follows symlinks and sees hard links (same device and
    inode, see :func:`same_file`); call it for every file a command writes.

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


# ------------------------------------------------------------ temporary files
# A temporary file is named ``.<name>.<pid>.<random>.tmp`` in the target's
# folder: hidden, with a suffix no reader or glob of ematk picks up, and with
# the writer's process id so that the next run can tell a temporary file left
# by a killed writer (process gone: removed) from one being written right now
# by a concurrent writer (left alone).
_TMP_SUFFIX = ".tmp"


def _tmp_prefix(target: Path) -> str:
    return f".{target.name}.{os.getpid()}."


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    except OSError:
        return True
    return True


def clean_stale_temporaries(target: str | os.PathLike) -> list[str]:
    """Remove the temporary files a killed writer of ``target`` left; return their names.

    Only files named ``.<target name>.<pid>.<random>.tmp``, regular, owned by
    the current user and whose process ``pid`` no longer exists are removed.
    """
    target = Path(target)
    directory = target.parent if str(target.parent) else Path(".")
    head = f".{target.name}."
    removed: list[str] = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    for name in names:
        if not (name.startswith(head) and name.endswith(_TMP_SUFFIX)):
            continue
        parts = name[len(head) :].split(".")  # [pid, random (no dots), "tmp"]
        if len(parts) != 3 or not parts[0].isdigit() or _pid_alive(int(parts[0])):
            continue
        full = directory / name
        try:
            st = os.lstat(full)
            if stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid():
                os.unlink(full)
                removed.append(name)
        except OSError:
            continue
    return removed


def _existing_kind(path: Path) -> str | None:
    """None when ``path`` is missing or a regular file (or a link to one); else what it is."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    if stat.S_ISREG(st.st_mode):
        return None
    if stat.S_ISCHR(st.st_mode):
        return "chr"
    if stat.S_ISFIFO(st.st_mode):
        return "fifo"
    if stat.S_ISDIR(st.st_mode):
        return "a folder"
    if stat.S_ISBLK(st.st_mode):
        return "a block device"
    if stat.S_ISSOCK(st.st_mode):
        return "a socket"
    return "not a regular file"


def _open_through(path: Path) -> int:
    """Write end of an existing character device or FIFO (never blocks on a FIFO without reader)."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise DataError(f"cannot write {os.fspath(path)!r}: the FIFO has no reader") from exc
        raise _os_error(path, exc) from exc
    try:
        st = os.fstat(fd)
        if stat.S_ISREG(st.st_mode):
            raise DataError(f"cannot write {os.fspath(path)!r}: it changed into a regular file")
        flags = fcntl.fcntl(fd, fcntl.F_GETFL)
        fcntl.fcntl(fd, fcntl.F_SETFL, flags & ~os.O_NONBLOCK)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _copy_through(src_fd: int, path: Path) -> None:
    """Copy the finished temporary file ``src_fd`` into the device or FIFO ``path``."""
    out = _open_through(path)
    try:
        os.lseek(src_fd, 0, os.SEEK_SET)
        while True:
            chunk = os.read(src_fd, 1 << 20)
            if not chunk:
                break
            view = memoryview(chunk)
            while view:
                n = os.write(out, view)
                view = view[n:]
    finally:
        os.close(out)


def _refuse_special(path: Path, kind: str) -> DataError:
    return DataError(
        f"cannot write {os.fspath(path)!r}: it is {kind}; ematk writes regular files (and writes "
        "through to character devices and FIFOs)"
    )


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, *, overwrite: bool = True) -> Iterator[BinaryIO]:
    """Open a temporary binary file next to ``path``; rename it onto ``path`` on success.

    An :class:`OSError` while creating, writing or renaming the file (missing
    folder, no permission, disk full ...) is raised as :class:`DataError`
    naming ``path`` and the operating-system reason.

    ``path`` that exists as a character device (``/dev/null``) or a FIFO is
    never replaced: the finished content is written through to it (a FIFO
    without a reader is refused at once).  A folder, block device or socket
    is refused.  Temporary files that a killed writer left next to ``path``
    are removed first (see :func:`clean_stale_temporaries`).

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
    kind = _existing_kind(path)
    if kind is not None and kind not in ("chr", "fifo"):
        raise _refuse_special(path, kind)
    if kind is not None:  # write through: spool to an anonymous temporary file, then copy
        try:
            fh = tempfile.TemporaryFile()
        except OSError as exc:
            raise _os_error(path, exc) from exc
        try:
            with fh:
                yield fh
                fh.flush()
                _copy_through(fh.fileno(), path)
        except OSError as exc:
            raise _os_error(path, exc) from exc
        return
    directory = path.parent if str(path.parent) else Path(".")
    clean_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_tmp_prefix(path), suffix=_TMP_SUFFIX, dir=directory)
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
    operating-system reason.  A character device or FIFO at ``path`` gets
    the finished content written through (never replaced), as with
    :func:`atomic_write`.
    """
    path = Path(path)
    if not overwrite and path.exists():
        raise DataError(f"{os.fspath(path)!r} exists; pass overwrite=True to replace it")
    kind = _existing_kind(path)
    if kind is not None and kind not in ("chr", "fifo"):
        raise _refuse_special(path, kind)
    through = kind is not None
    directory = Path(tempfile.gettempdir()) if through else (path.parent if str(path.parent) else Path("."))
    if not through:
        clean_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_tmp_prefix(path), suffix=_TMP_SUFFIX, dir=directory)
        os.close(fd)
    except OSError as exc:
        raise _os_error(path, exc) from exc
    if not through:
        _chmod_like_new_file(tmp, path)
    try:
        yield tmp
        if through:
            src = os.open(tmp, os.O_RDONLY)
            try:
                _copy_through(src, path)
            finally:
                os.close(src)
            os.unlink(tmp)
        else:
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
