"""UFF file structure: the :class:`UFFRecord` type and the scanner primitives.

The buffer context (:class:`_Ctx`: lines, byte offsets, line numbers, errors
naming file / dataset / line / byte), the ``    -1`` delimiter and terminator
searches and the error helpers that every dataset parser uses.  The dataset
loop itself is in :mod:`ematk.io.uff.reader`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NoReturn

import numpy as np

from ...errors import FormatError
from .._fields import decode_line

__all__ = ["UFFRecord", "FUNCTION_TYPES", "SUPPORTED_DATASETS", "READ_DATASETS", "UFFSkipWarning"]

#: UFF 58 function types (record 6 field 1) and short names.
FUNCTION_TYPES: dict[int, str] = {
    0: "general",
    1: "time",
    2: "autospectrum",
    3: "crossspectrum",
    4: "frf",
    5: "transmissibility",
    6: "coherence",
    7: "autocorrelation",
    8: "crosscorrelation",
    9: "psd",
    10: "esd",
    11: "pdf",
    12: "spectrum",
    13: "cumulative_frequency_distribution",
    14: "peaks_valley",
    15: "stress_cycles",
    16: "strain_cycles",
    17: "orbit",
    18: "mif",
    19: "force_pattern",
    20: "partial_power",
    21: "partial_coherence",
    22: "eigenvalue",
    23: "eigenvector",
    24: "shock_response_spectrum",
    25: "fir_filter",
    26: "multiple_coherence",
    27: "order_function",
}

#: Datasets ematk reads and writes.
SUPPORTED_DATASETS = (15, 18, 55, 58, 82, 151, 164, 2411, 2420)
#: Datasets ematk reads (the FE-model datasets 1858, 2400, 2412, 2414, 2467 are read only).
READ_DATASETS = (*SUPPORTED_DATASETS, 1858, 2400, 2412, 2414, 2467)


class UFFSkipWarning(UserWarning):
    """A dataset was skipped; ``number``, ``index`` (in the file) and ``reason`` say which and why."""

    def __init__(self, message: str, *, number: int, index: int, reason: str) -> None:
        super().__init__(message)
        self.number = number
        self.index = index
        self.reason = reason

_AXES = ("abscissa", "ordinate", "orddenom", "z_axis")
# ord_data_type -> (is_complex, itemsize)
_ORD_TYPES = {2: (False, 4), 4: (False, 8), 5: (True, 4), 6: (True, 8)}
_END_RE = re.compile(rb"\n[ \t]*-1[ \t\r]*(?=\n|\Z)")


@dataclass(eq=False)
class UFFRecord:
    """One dataset of a universal file.

    Parameters
    ----------
    number : int
        Dataset number (58 for 58 and 58b).
    header : dict
        Decoded header fields (see the module docstring for the names).
    x : numpy.ndarray or None
        Dataset 58: abscissa values (e.g. frequency [Hz] or time [s], in the
        file's abscissa unit), float64 of length ``num_pts``.
    y : numpy.ndarray or None
        Dataset 58: ordinate values (float64 or complex128) in the file's
        ordinate unit.
    data : dict or None
        Arrays of the other datasets.
    index : int or None
        Zero-based index of the dataset in the file it was read from (None
        for records built in memory); error messages about the record name it.
    """

    number: int
    header: dict = field(default_factory=dict)
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    data: dict | None = None
    index: int | None = None

    def __repr__(self) -> str:
        extra = ""
        if self.number == 58:
            h = self.header
            extra = (
                f" {FUNCTION_TYPES.get(h.get('func_type'), h.get('func_type'))}"
                f" rsp={h.get('rsp_node')}:{h.get('rsp_dir')} ref={h.get('ref_node')}:{h.get('ref_dir')}"
                f" n={h.get('num_pts')}"
            )
        return f"UFFRecord({self.number}{extra})"


class _Ctx:
    """File-level parsing context: the buffer, the file name, error helpers."""

    def __init__(self, buf, path: str, strict: bool) -> None:
        self.buf = buf
        self.n = len(buf)
        self.path = path
        self.strict = strict

    def lineno(self, offset: int) -> int:
        """One-based line number of byte ``offset``."""
        offset = max(0, min(offset, self.n))
        return bytes(self.buf[:offset]).count(b"\n") + 1

    def fail(self, msg: str, index: int | None, offset: int | None) -> NoReturn:
        line = self.lineno(offset) if offset is not None else None
        raise FormatError(msg, path=self.path, record=index, line=line, offset=offset)

    def line_at(self, pos: int) -> tuple[bytes, int]:
        """Raw line starting at ``pos`` (without ``\\n``) and the start of the next line."""
        j = self.buf.find(b"\n", pos)
        if j < 0:
            return bytes(self.buf[pos:]), self.n
        return bytes(self.buf[pos:j]), j + 1

    def lines(self, pos: int, count: int, index: int, what: str) -> tuple[list[tuple[bytes, int]], int]:
        """``count`` raw lines from ``pos`` as ``(bytes, offset)``; EOF raises."""
        out: list[tuple[bytes, int]] = []
        size = 96 * count + 64
        while True:
            chunk = bytes(self.buf[pos : pos + size])
            parts = chunk.split(b"\n", count)
            if len(parts) > count or pos + len(chunk) >= self.n:
                break
            size *= 4
        off = pos
        for raw in parts[:count]:
            if off >= self.n:
                self.fail(f"file ends inside the {what} (truncated file)", index, off)
            out.append((raw, off))
            off += len(raw) + 1
        if len(out) < count:
            self.fail(f"file ends inside the {what} (truncated file)", index, min(off, self.n))
        return out, min(off, self.n)

    def find_end(self, pos: int, index: int, number: int) -> tuple[int, int]:
        """Locate the ``    -1`` line that ends the dataset whose body starts at ``pos``.

        Returns ``(body_end, next_pos)``: the body is ``buf[pos:body_end]``.
        """
        start = max(pos - 1, 0)
        j = self.buf.find(b"\n    -1", start)
        if j >= 0:
            e = j + 7
            k = self.buf.find(b"\n", e)
            rest = self.buf[e : (k if k >= 0 else self.n)]
            if not rest.strip():
                return max(j, pos), (k + 1 if k >= 0 else self.n)
        m = _END_RE.search(self.buf, start)
        if m is None:
            self.fail(f"dataset {number} has no closing '    -1' line (truncated file)", index, pos)
        return max(m.start(), pos), m.end()


def _block_err(ctx: _Ctx, index: int, offsets: Sequence[int], what: str):
    """Error function for a block of lines whose start offsets are ``offsets``."""

    def err(msg: str, line_index: int | None = None) -> NoReturn:
        off = None
        if offsets:
            li = 0 if line_index is None else max(0, min(line_index, len(offsets) - 1))
            off = offsets[li]
        ctx.fail(f"{what}: {msg}", index, off)

    return err


def _region_line_offsets(region_start: int, region: bytes) -> list[int]:
    starts = [region_start]
    pos = region.find(b"\n")
    while pos >= 0:
        starts.append(region_start + pos + 1)
        pos = region.find(b"\n", pos + 1)
    return starts


def _data_err(ctx: _Ctx, index: int, region_start: int, region_end: int, what: str):
    """Error function for a data region; line offsets computed only on failure."""

    def err(msg: str, line_index: int | None = None) -> NoReturn:
        offs = _region_line_offsets(region_start, bytes(ctx.buf[region_start:region_end]))
        li = 0 if line_index is None else max(0, min(line_index, len(offs) - 1))
        ctx.fail(f"{what}: {msg}", index, offs[li])

    return err


def _text_line(raw: bytes, err, li: int, max_len: int = 80) -> str:
    text = decode_line(raw)
    if len(text.rstrip()) > max_len:
        err(f"line is {len(text.rstrip())} characters long, at most {max_len} allowed", li)
    return text



def _terminator_at(ctx: _Ctx, pos: int) -> bool:
    if pos > ctx.n:
        return False
    p = pos
    while p < ctx.n and ctx.buf[p : p + 1] in (b"\r", b"\n"):
        p += 1
    raw, _ = ctx.line_at(p)
    return raw.strip() == b"-1"


def _expect_terminator(ctx: _Ctx, pos: int, index: int, what: str) -> int:
    p = pos
    while p < ctx.n and ctx.buf[p : p + 1] in (b"\r", b"\n"):
        p += 1
    if p >= ctx.n:
        ctx.fail(f"file ends after the {what} without the closing '    -1' line (truncated file)", index, p)
    raw, nxt = ctx.line_at(p)
    if raw.strip() != b"-1":
        ctx.fail(
            f"{what} is not followed by the closing '    -1' line (byte count disagrees with the data)",
            index,
            p,
        )
    return nxt


# ------------------------------------------------------------ other datasets
def _body_lines(ctx: _Ctx, pos: int, end: int) -> tuple[list[bytes], list[int]]:
    region = bytes(ctx.buf[pos:end])
    if not region:
        return [], []
    raw = region.split(b"\n")
    offs = _region_line_offsets(pos, region)
    return [r.rstrip(b"\r") for r in raw], offs


