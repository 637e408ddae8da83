"""Opening input files safely: regular files, pipes and FIFOs, an input-size limit.

Every reader of :mod:`ematk.io` opens its input through :func:`open_input`:

* a **regular file** is checked against the size limit before anything is
  read (a 6 GB sparse file is refused at once); the reader then opens or
  memory-maps it;
* a **pipe or FIFO** (``ematk info <(cat file.uff)``, ``mkfifo``) is opened
  with ``O_NONBLOCK`` so that a FIFO without a writer is refused at once
  instead of blocking for ever; with a writer the whole stream is read into
  memory (at most the size limit) and kept, so that the format sniffing and
  the reader see the same bytes (nothing is consumed twice);
* **character and block devices** (``/dev/zero``, ``/dev/urandom``, disks),
  folders and sockets are refused with a :class:`FormatError`.

The size limit is ``max_bytes`` when given, else the environment variable
``EMATK_MAX_INPUT_BYTES`` (a byte count or a size such as ``4G``, ``500M``),
else :data:`DEFAULT_MAX_BYTES` (2 GiB).
"""

from __future__ import annotations

import fcntl
import os
import re
import stat

from ..errors import DataError, FormatError

__all__ = ["DEFAULT_MAX_BYTES", "MAX_BYTES_ENV", "Input", "open_input", "max_input_bytes", "parse_size"]

#: Default input-size limit [bytes] (2 GiB).
DEFAULT_MAX_BYTES = 2 * 1024**3
#: Environment variable that overrides :data:`DEFAULT_MAX_BYTES`.
MAX_BYTES_ENV = "EMATK_MAX_INPUT_BYTES"

_SIZE_RE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([kmgt]?)(i?b?)\s*$", re.IGNORECASE)
_CHUNK = 1 << 20


def parse_size(text: str | int) -> int:
    """Byte count of ``"2G"``, ``"500M"``, ``"64k"``, ``"1.5GiB"`` or ``"1024"`` (powers of 1024).

    Raises
    ------
    DataError
        Not a positive size.
    """
    if isinstance(text, int) and not isinstance(text, bool):
        n = text
    else:
        m = _SIZE_RE.match(str(text))
        if m is None:
            raise DataError(f"input size {text!r} is not a size (e.g. 2G, 500M, 1048576)")
        n = int(float(m.group(1)) * 1024 ** " kmgt".index((m.group(2) or " ").lower()))
    if n <= 0:
        raise DataError(f"input size {text!r} must be positive")
    return n


def max_input_bytes(max_bytes: int | str | None = None) -> int:
    """The input-size limit [bytes]: ``max_bytes``, else ``$EMATK_MAX_INPUT_BYTES``, else 2 GiB."""
    if max_bytes is not None:
        return parse_size(max_bytes)
    env = os.environ.get(MAX_BYTES_ENV, "").strip()
    if env:
        try:
            return parse_size(env)
        except DataError as exc:
            raise DataError(f"environment variable {MAX_BYTES_ENV}: {exc}") from None
    return DEFAULT_MAX_BYTES


def _too_big(path: str, size: int | None, limit: int) -> FormatError:
    what = f"is {size} bytes" if size is not None else "holds more"
    return FormatError(
        f"input {what}, more than the input-size limit of {limit} bytes; pass max_bytes= "
        f"(ematk: --max-input-size) or set {MAX_BYTES_ENV} to read larger files",
        path=path,
    )


def _kind_name(mode: int) -> str | None:
    """What a non-readable file type is called, or None for regular files and FIFOs."""
    if stat.S_ISREG(mode) or stat.S_ISFIFO(mode):
        return None
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


class Input(os.PathLike):
    """An input file, opened and checked by :func:`open_input`.

    Attributes
    ----------
    path : str
        The name as given (used in every message).
    data : bytes or None
        The whole content of a pipe or FIFO; None for a regular file (the
        reader opens it itself, see :meth:`open_regular`).
    size : int
        Size [bytes] at the time of the check.
    limit : int
        The input-size limit [bytes] in force.
    """

    __slots__ = ("path", "data", "size", "limit")

    def __init__(self, path: str, data: bytes | None, size: int, limit: int) -> None:
        self.path = path
        self.data = data
        self.size = size
        self.limit = limit

    def __fspath__(self) -> str:
        return self.path

    def __repr__(self) -> str:
        kind = "stream" if self.data is not None else "file"
        return f"Input({self.path!r}, {kind}, {self.size} bytes)"

    @property
    def is_stream(self) -> bool:
        """True for a pipe or FIFO (content held in :attr:`data`)."""
        return self.data is not None

    def open_regular(self) -> int:
        """A read-only file descriptor of the regular file, re-checked (type and size).

        The caller closes it.  Raises :class:`FormatError` if the file was
        replaced by something else or grew past the limit since the check.
        """
        try:
            fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
        except OSError as exc:
            raise FormatError(f"cannot read file: {exc.strerror or exc}", path=self.path) from exc
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise FormatError("file changed into a non-regular file while being read", path=self.path)
            if st.st_size > self.limit:
                raise _too_big(self.path, st.st_size, self.limit)
        except BaseException:
            os.close(fd)
            raise
        return fd

    def read_bytes(self) -> bytes:
        """The whole content (a stream's held bytes, or the regular file read now)."""
        if self.data is not None:
            return self.data
        fd = self.open_regular()
        try:
            with os.fdopen(fd, "rb", closefd=False) as fh:
                data = fh.read(self.limit + 1)
        except OSError as exc:
            raise FormatError(f"cannot read file: {exc.strerror or exc}", path=self.path) from exc
        finally:
            os.close(fd)
        if len(data) > self.limit:
            raise _too_big(self.path, None, self.limit)
        return data

    def head(self, n: int) -> bytes:
        """The first ``n`` bytes (never consumes a stream)."""
        if self.data is not None:
            return self.data[:n]
        fd = self.open_regular()
        try:
            return os.read(fd, n)
        except OSError as exc:
            raise FormatError(f"cannot read file: {exc.strerror or exc}", path=self.path) from exc
        finally:
            os.close(fd)


# The last stream read, keyed by its (device, inode): a pipe can be read only
# once, so a second open of the same drained pipe (format sniffing, then the
# reader; ``info`` reading headers, then data) gets the same bytes.
_last_stream: dict[tuple[int, int], tuple[str, bytes]] = {}


def _read_stream(fd: int, path: str, limit: int, key: tuple[int, int]) -> bytes:
    try:
        first = os.read(fd, _CHUNK)
        writer = True
    except BlockingIOError:  # a writer holds the FIFO open but has written nothing yet
        first, writer = b"", True
    else:
        writer = bool(first)
    if not writer:
        cached = _last_stream.get(key)
        if cached is not None:
            return cached[1]
        raise FormatError(
            "the pipe/FIFO has no writer (or nothing was written to it); ematk does not wait for one",
            path=path,
        )
    flags = fcntl.fcntl(fd, fcntl.F_GETFL)
    fcntl.fcntl(fd, fcntl.F_SETFL, flags & ~os.O_NONBLOCK)
    parts = [first]
    total = len(first)
    while True:
        if total > limit:
            raise _too_big(path, None, limit)
        chunk = os.read(fd, min(_CHUNK, limit + 1 - total) or 1)
        if not chunk:
            break
        parts.append(chunk)
        total += len(chunk)
    data = b"".join(parts)
    _last_stream.clear()
    _last_stream[key] = (path, data)
    return data


def open_input(path: str | os.PathLike | Input, *, max_bytes: int | str | None = None) -> Input:
    """Check an input file and return an :class:`Input` (see the module docstring).

    Parameters
    ----------
    path : path-like or Input
        The file to read (an :class:`Input` is returned as it is).
    max_bytes : int or str, optional
        Input-size limit [bytes] (``"4G"`` style accepted); default
        ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB.

    Raises
    ------
    FormatError
        Missing or unreadable file, a device, folder or socket, a FIFO
        without a writer, or an input larger than the limit; the message
        names the file.
    """
    if isinstance(path, Input):
        if max_bytes is None:
            return path
        limit = max_input_bytes(max_bytes)
        if path.size > limit:
            raise _too_big(path.path, path.size, limit)
        return Input(path.path, path.data, path.size, limit)
    path_s = os.fspath(path)
    limit = max_input_bytes(max_bytes)
    try:
        st = os.stat(path_s)
    except OSError as exc:
        raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path_s) from exc
    kind = _kind_name(st.st_mode)
    if kind is not None:
        raise FormatError(
            f"is {kind}, not a file; ematk reads regular files, pipes and FIFOs", path=path_s
        )
    if stat.S_ISREG(st.st_mode):
        if st.st_size > limit:
            raise _too_big(path_s, st.st_size, limit)
        return Input(path_s, None, st.st_size, limit)
    # a pipe or FIFO: never block on open, read it whole (bounded)
    try:
        fd = os.open(path_s, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path_s) from exc
    try:
        st = os.fstat(fd)
        kind = _kind_name(st.st_mode)
        if kind is not None:
            raise FormatError(f"is {kind}, not a file; ematk reads regular files, pipes and FIFOs", path=path_s)
        if stat.S_ISREG(st.st_mode):  # replaced by a regular file between stat and open
            if st.st_size > limit:
                raise _too_big(path_s, st.st_size, limit)
            return Input(path_s, None, st.st_size, limit)
        try:
            data = _read_stream(fd, path_s, limit, (st.st_dev, st.st_ino))
        except OSError as exc:
            raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path_s) from exc
    finally:
        os.close(fd)
    return Input(path_s, data, len(data), limit)
