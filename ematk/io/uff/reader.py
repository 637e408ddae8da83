"""Reading universal files: the dataset loop and :func:`read_uff`."""

from __future__ import annotations

import mmap
import os
import warnings

from ...errors import FormatError
from .._fields import cut, decode_line, to_int
from .._source import open_input
from .dataset58 import _read_58
from .datasets import _parse_18, _parse_55, _parse_82, _parse_151, _parse_164, _parse_2420, _parse_nodes
from .fe_datasets import PARSERS as FE_PARSERS
from .fe_datasets import SkipDataset
from .records import (
    READ_DATASETS,
    UFFRecord,
    UFFSkipWarning,
    _block_err,
    _body_lines,
    _Ctx,
    _expect_terminator,
)

__all__ = ["read_uff"]

_LENIENT_HINT_STRAY = (
    "; to skip it and read the rest pass strict=False (ematk info --lenient), which warns"
)

def _parse_uff(buffer, path: str = "<buffer>", *, headers_only: bool = False, strict: bool = True):
    """Parse the datasets of a universal file held in ``buffer`` (bytes or mmap).

    See :func:`read_uff` for the parameters.
    """
    ctx = _Ctx(buffer, str(path), strict)
    records: list[UFFRecord] = []
    pos = 0
    index = 0
    while True:
        # skip blank lines between datasets
        while pos < ctx.n:
            raw, nxt = ctx.line_at(pos)
            if raw.strip():
                break
            pos = nxt
        if pos >= ctx.n:
            break
        raw, nxt = ctx.line_at(pos)
        if raw.strip() != b"-1":
            snippet = raw[:40].decode("latin-1").strip()
            what = "file does not start with" if index == 0 else "expected"
            ctx.fail(f"{what} a '    -1' dataset delimiter, found {snippet!r}", index, pos)
        if nxt >= ctx.n:
            ctx.fail("file ends after a '    -1' delimiter (truncated file)", index, pos)
        id_off = nxt
        id_raw, pos = ctx.line_at(nxt)
        idline = decode_line(id_raw)
        try:
            number = int(idline[:6])
        except ValueError:
            ctx.fail(f"dataset number line {idline[:20].strip()!r} is not an integer", index, id_off)
        binary = len(idline) > 6 and idline[6] in "bB"
        if number < 1:
            if number == -1:
                msg = (
                    f"a stray '    -1' line (line {ctx.lineno(pos)}): the dataset delimiter is followed by "
                    "another delimiter instead of a dataset number"
                )
                if ctx.strict:
                    ctx.fail(msg + _LENIENT_HINT_STRAY, index, pos)
                warnings.warn(f"{ctx.path}: dataset {index}: {msg}; line skipped", stacklevel=3)
                pos = id_off  # the second delimiter starts the next dataset
                continue
            msg = f"dataset number {number} is not valid (dataset numbers are positive)"
            if ctx.strict:
                ctx.fail(msg + _LENIENT_HINT_STRAY, index, id_off)
            pos = (
                _skip_binary(ctx, index, id_off, idline, pos, number)
                if binary
                else ctx.find_end(pos, index, number)[1]
            )
            warnings.warn(f"{ctx.path}: dataset {index}: {msg}; dataset skipped", stacklevel=3)
            index += 1
            continue
        if number == 58:
            rec, pos = _read_58(ctx, index, id_off, idline, pos, headers_only)
            rec.index = index
            records.append(rec)
            index += 1
            continue
        if binary:
            pos = _skip_binary(ctx, index, id_off, idline, pos, number)
            _skip(ctx, number, index, "binary form not supported", "binary UFF dataset")
            index += 1
            continue
        body_end, nxt_pos = ctx.find_end(pos, index, number)
        if number not in READ_DATASETS:
            _skip(ctx, number, index, "not supported")
            pos = nxt_pos
            index += 1
            continue
        lines, offs = _body_lines(ctx, pos, body_end)
        err = _block_err(ctx, index, offs or [pos], f"dataset {number}")
        if number in FE_PARSERS:
            try:
                h, d = FE_PARSERS[number](lines, err)
            except SkipDataset as exc:
                _skip(ctx, number, index, str(exc))
                pos = nxt_pos
                index += 1
                continue
            rec = UFFRecord(number, h, data=d or None)
        elif number in (15, 2411):
            rec = UFFRecord(number, {}, data=_parse_nodes(lines, err, number == 2411))
        elif number == 151:
            rec = UFFRecord(151, _parse_151(lines, err))
        elif number == 164:
            rec = UFFRecord(164, _parse_164(lines, err))
        elif number == 82:
            h, d = _parse_82(lines, err)
            rec = UFFRecord(82, h, data=d)
        elif number == 18:
            rec = UFFRecord(18, {}, data=_parse_18(lines, err))
        elif number == 2420:
            h, d = _parse_2420(lines, err)
            rec = UFFRecord(2420, h, data=d)
        else:  # 55
            h, d = _parse_55(lines, err)
            rec = UFFRecord(55, h, data=d)
        rec.index = index
        records.append(rec)
        pos = nxt_pos
        index += 1
    return records


def _skip(ctx: _Ctx, number: int, index: int, reason: str, what: str = "UFF dataset") -> None:
    """Warn that dataset ``index`` (number ``number``) is skipped, with a :class:`UFFSkipWarning`."""
    warnings.warn(
        UFFSkipWarning(
            f"{ctx.path}: skipping {what} {number} (dataset index {index}): {reason}",
            number=number,
            index=index,
            reason=reason,
        ),
        stacklevel=4,
    )


def _skip_binary(ctx: _Ctx, index: int, id_off: int, idline: str, pos: int, number: int) -> int:
    err = _block_err(ctx, index, [id_off], f"binary dataset {number} id line")
    f = cut(idline, [6, 1, 6, 6, 12, 12])
    n_lines = to_int(f[4], "number of ASCII lines", err, 0)
    n_bytes = to_int(f[5], "number of bytes", err, 0)
    if n_lines < 0 or n_bytes < 0:
        err("negative line or byte count", 0)
    _, pos = ctx.lines(pos, n_lines, index, f"dataset {number} header")
    if pos + n_bytes > ctx.n:
        ctx.fail(f"binary data of {n_bytes} bytes runs past the end of the file (truncated)", index, pos)
    return _expect_terminator(ctx, pos + n_bytes, index, f"dataset {number} binary data")


def read_uff(
    path: str | os.PathLike,
    *,
    headers_only: bool = False,
    strict: bool = True,
    max_bytes: int | str | None = None,
) -> list[UFFRecord]:
    """Read every supported dataset of a universal file.

    Parameters
    ----------
    path : path-like
        The ``.uff`` / ``.unv`` file; a pipe or FIFO is read whole (see
        :func:`ematk.io.open_input`), devices are refused.
    headers_only : bool
        If True, decode only the headers of dataset 58 (``x``/``y`` are
        ``None``); the data values are neither parsed nor converted.
    strict : bool
        If True (default), a declared point count that disagrees with the data,
        a stray ``    -1`` line or an invalid dataset number (< 1) raise
        :class:`FormatError`.  If False, the values actually present are used
        with a warning (``header["num_pts_declared"]`` keeps the declared
        count), a 58b byte count that disagrees with the point count is
        accepted when the data are followed by the terminator where the point
        count says, a stray ``    -1`` line is skipped and a dataset with an
        invalid number is skipped, each with a warning.
    max_bytes : int or str, optional
        Input-size limit [bytes] (``"4G"`` accepted); default
        ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB.  A larger file raises
        :class:`FormatError` before anything is read.

    Returns
    -------
    list of UFFRecord
        The datasets in file order (unsupported ones skipped with a warning);
        ``record.index`` is the dataset's index in the file.

    Raises
    ------
    FormatError
        The file does not follow the format (message names file, dataset
        index, line and byte offset), or cannot be read.
    """
    src = open_input(path, max_bytes=max_bytes)
    path = src.path
    if src.data is not None:
        return _parse_uff(src.data, path, headers_only=headers_only, strict=strict)
    fd = src.open_regular()
    try:
        size = os.fstat(fd).st_size
        if size == 0:
            return _parse_uff(b"", path, headers_only=headers_only, strict=strict)
        mm = mmap.mmap(fd, 0, access=mmap.ACCESS_READ)
        try:
            return _parse_uff(mm, path, headers_only=headers_only, strict=strict)
        finally:
            try:
                mm.close()
            except BufferError:  # a traceback still holds a view; freed with it
                pass
    except OSError as exc:
        raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path) from exc
    finally:
        os.close(fd)
