"""Universal File Format (UFF / UNV) reader and writer.

Supported datasets
------------------
======  ==========================================================
58      function at nodal DOF, ASCII (time, spectra, FRF, coherence, PSD ...)
58b     the same with binary data: both byte orders, 4/8-byte, real/complex,
        even/uneven abscissa
55      data at nodes (mode shapes, operating shapes), real and complex
15      nodes (single precision)
2411    nodes (double precision)
18      coordinate systems (old)
2420    coordinate systems
82      trace lines
151     header
164     units
======  ==========================================================

Any other dataset is skipped with a :class:`UserWarning` naming its number and
index.  Everything that does not follow the format raises
:class:`ematk.errors.FormatError` naming the file, the dataset index, the line
or byte offset and what was wrong; nothing else escapes and no partial result
is returned.

Record type
-----------
:class:`UFFRecord` ``(number, header, x, y, data)``:

* ``number`` -- dataset number (58 for both 58 and 58b; ``header["binary"]``
  tells which).
* ``header`` -- decoded header fields.  For 58 the names follow the UFF
  record fields (and pyuff's names): ``id1`` .. ``id5``, ``func_type``,
  ``func_id``, ``ver_num``, ``load_case_id``, ``rsp_ent_name``, ``rsp_node``,
  ``rsp_dir``, ``ref_ent_name``, ``ref_node``, ``ref_dir``,
  ``ord_data_type`` (2 real single, 4 real double, 5 complex single,
  6 complex double), ``num_pts``, ``abscissa_spacing`` (1 even, 0 uneven),
  ``abscissa_min``, ``abscissa_inc``, ``z_axis_value`` and for each axis
  ``<axis>_spec_data_type``, ``<axis>_len_unit_exp``,
  ``<axis>_force_unit_exp``, ``<axis>_temp_unit_exp``, ``<axis>_axis_lab``,
  ``<axis>_axis_units_lab`` with ``<axis>`` in ``abscissa``, ``ordinate``,
  ``orddenom``, ``z_axis``; binary files add ``byte_ordering`` (1 little,
  2 big), ``fp_format``, ``n_ascii_lines``, ``n_bytes``.
* ``x`` / ``y`` -- for 58: abscissa (float64) and ordinate (float64 or
  complex128), ``None`` when read with ``headers_only=True``.
* ``data`` -- dict of arrays for the other datasets (e.g. ``node``, ``xyz``
  for 15/2411; ``node``, ``values`` for 55).

Examples
--------
>>> from ematk.io import read_uff                      # doctest: +SKIP
>>> recs = read_uff("measurements/hammer.uff")        # doctest: +SKIP
>>> [r.number for r in recs]                          # doctest: +SKIP
[151, 164, 15, 58, 58]
"""

from __future__ import annotations

import math
import mmap
import os
import re
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, NoReturn

import numpy as np

from ..errors import DataError, FormatError
from ._atomic import atomic_write
from ._fields import cut, cut_bytes, decode_line, parse_fixed, to_float, to_int

__all__ = [
    "UFFRecord",
    "read_uff",
    "write_uff",
    "format_uff",
    "FUNCTION_TYPES",
    "SUPPORTED_DATASETS",
]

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

SUPPORTED_DATASETS = (15, 18, 55, 58, 82, 151, 164, 2411, 2420)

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
    """

    number: int
    header: dict = field(default_factory=dict)
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    data: dict | None = None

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


# =====================================================================  reading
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


# ---------------------------------------------------------------- dataset 58
def _fast_58_header(lines: list[tuple[bytes, int]]) -> dict | None:
    """Records 1-11 of a well-formed ASCII header with plain slicing; None if anything is unusual.

    The detailed parser (:func:`_parse_58_header`) then runs and names the problem.
    """
    try:
        texts = [raw.rstrip(b"\r").decode("ascii") for raw, _ in lines]
    except UnicodeDecodeError:
        return None
    if any(len(t.rstrip()) > 80 for t in texts):
        return None
    t6, t7 = texts[5], texts[6]
    try:
        h: dict[str, Any] = {f"id{i + 1}": texts[i].rstrip() for i in range(5)}
        h.update(
            func_type=int(t6[0:5]), func_id=int(t6[5:15]), ver_num=int(t6[15:20]), load_case_id=int(t6[20:30]),
            rsp_ent_name=t6[30:41].strip(), rsp_node=int(t6[41:51]), rsp_dir=int(t6[51:55]),
            ref_ent_name=t6[55:66].strip(), ref_node=int(t6[66:76]), ref_dir=int(t6[76:80]),
            ord_data_type=int(t7[0:10]), num_pts=int(t7[10:20]), abscissa_spacing=int(t7[20:30]),
            abscissa_min=float(t7[30:43]), abscissa_inc=float(t7[43:56]), z_axis_value=float(t7[56:69]),
        )
        for j, axis in enumerate(_AXES):
            t = texts[7 + j]
            h[f"{axis}_spec_data_type"] = int(t[0:10])
            h[f"{axis}_len_unit_exp"] = int(t[10:15])
            h[f"{axis}_force_unit_exp"] = int(t[15:20])
            h[f"{axis}_temp_unit_exp"] = int(t[20:25])
            h[f"{axis}_axis_lab"] = t[25:46].strip()
            h[f"{axis}_axis_units_lab"] = t[46:].strip()
    except (ValueError, IndexError):
        return None
    if (
        h["ord_data_type"] not in _ORD_TYPES
        or h["num_pts"] < 1
        or h["abscissa_spacing"] not in (0, 1)
        or abs(h["rsp_dir"]) > 6
        or abs(h["ref_dir"]) > 6
        or not all(math.isfinite(h[k]) for k in ("abscissa_min", "abscissa_inc", "z_axis_value"))
    ):
        return None
    return h


def _parse_58_header(lines: list[tuple[bytes, int]], err) -> dict:
    fast = _fast_58_header(lines)
    if fast is not None:
        return fast
    h: dict[str, Any] = {}
    texts = [_text_line(raw, err, i) for i, (raw, _) in enumerate(lines)]
    for i in range(5):
        h[f"id{i + 1}"] = texts[i].rstrip()
    w6 = [5, 10, 5, 10, 11, 10, 4, 11, 10, 4]
    try:
        h.update(_record6(cut(texts[5], w6), err))
    except FormatError:
        raw6 = lines[5][0].rstrip(b"\r\n")
        if len(raw6) == len(texts[5]):
            raise
        # a UTF-8 entity name padded by bytes, not characters: cut the bytes
        h.update(_record6(cut_bytes(raw6, w6), err))
    f7 = cut(texts[6], [10, 10, 10, 13, 13, 13])
    h["ord_data_type"] = to_int(f7[0], "record 7 ordinate data type", err, 6)
    if h["ord_data_type"] not in _ORD_TYPES:
        err(f"record 7 ordinate data type {h['ord_data_type']} is not 2, 4, 5 or 6", 6)
    h["num_pts"] = to_int(f7[1], "record 7 number of points", err, 6)
    if h["num_pts"] < 1:
        err(f"record 7 number of points {h['num_pts']} < 1", 6)
    h["abscissa_spacing"] = to_int(f7[2], "record 7 abscissa spacing", err, 6)
    if h["abscissa_spacing"] not in (0, 1):
        err(f"record 7 abscissa spacing {h['abscissa_spacing']} is not 0 or 1", 6)
    h["abscissa_min"] = to_float(f7[3], "record 7 abscissa minimum", err, 6)
    h["abscissa_inc"] = to_float(f7[4], "record 7 abscissa increment", err, 6)
    h["z_axis_value"] = to_float(f7[5], "record 7 z-axis value", err, 6) if f7[5].strip() else 0.0
    for j, axis in enumerate(_AXES):
        li = 7 + j
        f = cut(texts[li], [10, 5, 5, 5, 21, 21])
        rec = f"record {8 + j}"
        h[f"{axis}_spec_data_type"] = to_int(f[0], f"{rec} specific data type", err, li)
        for k, name in ((1, "len"), (2, "force"), (3, "temp")):
            h[f"{axis}_{name}_unit_exp"] = (
                to_int(f[k], f"{rec} {name} unit exponent", err, li) if f[k].strip() else 0
            )
        h[f"{axis}_axis_lab"] = f[4].strip()
        h[f"{axis}_axis_units_lab"] = (f[5] + texts[li][66:]).strip()
    return h


def _record6(f6: list[str], err) -> dict:
    h: dict[str, Any] = {}
    h["func_type"] = to_int(f6[0], "record 6 function type", err, 5)
    h["func_id"] = to_int(f6[1], "record 6 function id", err, 5) if f6[1].strip() else 0
    h["ver_num"] = to_int(f6[2], "record 6 version number", err, 5) if f6[2].strip() else 0
    h["load_case_id"] = to_int(f6[3], "record 6 load case", err, 5) if f6[3].strip() else 0
    h["rsp_ent_name"] = f6[4].strip()
    h["rsp_node"] = to_int(f6[5], "record 6 response node", err, 5)
    h["rsp_dir"] = to_int(f6[6], "record 6 response direction", err, 5)
    h["ref_ent_name"] = f6[7].strip()
    if f6[8].strip() or f6[9].strip():
        h["ref_node"] = to_int(f6[8], "record 6 reference node", err, 5)
        h["ref_dir"] = to_int(f6[9], "record 6 reference direction", err, 5)
    else:
        h["ref_node"], h["ref_dir"] = 0, 0
    for key in ("rsp_dir", "ref_dir"):
        if abs(h[key]) > 6:
            err(f"record 6 {key}: direction code {h[key]} outside -6..6", 5)
    return h


def _values_per_point(h: dict) -> int:
    is_complex, _ = _ORD_TYPES[h["ord_data_type"]]
    return (2 if is_complex else 1) + (0 if h["abscissa_spacing"] == 1 else 1)


def _ascii_widths(h: dict) -> list[int]:
    t, even = h["ord_data_type"], h["abscissa_spacing"] == 1
    if t in (2, 5):
        return [13] * 6
    if even:
        return [20] * 4
    return [13, 20, 13, 20] if t == 4 else [13, 20, 20]


def _assemble_58(h: dict, vals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = len(vals) // _values_per_point(h)
    is_complex, _ = _ORD_TYPES[h["ord_data_type"]]
    even = h["abscissa_spacing"] == 1
    if even:
        x = h["abscissa_min"] + np.arange(n) * h["abscissa_inc"]
        y = vals.view(np.complex128) if is_complex else vals  # vals is a fresh array: no copy
    else:
        v = vals.reshape(n, 3 if is_complex else 2)
        x = v[:, 0].copy()
        y = np.ascontiguousarray(v[:, 1:]).view(np.complex128).ravel() if is_complex else v[:, 1].copy()
    return x, y


def _parse_58_binary_id(idline: str, err) -> dict:
    f = cut(idline, [6, 1, 6, 6, 12, 12, 6, 6, 12, 12])
    h = {"binary": True}
    h["byte_ordering"] = to_int(f[2], "58b id line byte ordering", err, 0)
    h["fp_format"] = to_int(f[3], "58b id line floating-point format", err, 0)
    h["n_ascii_lines"] = to_int(f[4], "58b id line number of ASCII lines", err, 0)
    h["n_bytes"] = to_int(f[5], "58b id line number of bytes", err, 0)
    if h["byte_ordering"] not in (1, 2):
        err(f"58b byte ordering {h['byte_ordering']} is not 1 (little) or 2 (big endian)", 0)
    if h["fp_format"] != 2:
        err(f"58b floating-point format {h['fp_format']} is not supported (only 2 = IEEE 754)", 0)
    if h["n_ascii_lines"] != 11:
        err(f"58b declares {h['n_ascii_lines']} ASCII header lines, dataset 58 has 11", 0)
    if h["n_bytes"] < 0:
        err(f"58b declares a negative byte count {h['n_bytes']}", 0)
    return h


_LENIENT_HINT = (
    "; to read the file anyway pass strict=False (ematk info --lenient), which trusts the data "
    "actually present and warns"
)
_LENIENT_HINT_58B = (
    "; to read the file anyway pass strict=False (ematk info --lenient), which uses the point count "
    "when the data end there, and warns"
)


def _read_58(ctx: _Ctx, index: int, id_off: int, idline: str, pos: int, headers_only: bool):
    binary = len(idline) > 6 and idline[6] in "bB"
    id_err = _block_err(ctx, index, [id_off], "dataset 58 id line")
    h: dict[str, Any] = _parse_58_binary_id(idline, id_err) if binary else {"binary": False}
    hlines, pos = ctx.lines(pos, 11, index, "dataset 58 header")
    err = _block_err(ctx, index, [o for _, o in hlines], "dataset 58 header")
    h.update(_parse_58_header(hlines, err))
    is_complex, itemsize = _ORD_TYPES[h["ord_data_type"]]
    n_vals = h["num_pts"] * _values_per_point(h)
    if binary:
        expected = n_vals * itemsize
        n_bytes = h["n_bytes"]
        if n_bytes != expected:
            ok = False
            if not ctx.strict:
                # some writers (pyuff for complex data) put a wrong count; trust
                # the point count if the terminator follows the computed data
                ok = _terminator_at(ctx, pos + expected)
                if ok:
                    warnings.warn(
                        f"{ctx.path}: dataset {index}: 58b header declares {n_bytes} bytes, "
                        f"{h['num_pts']} points need {expected}; using the point count",
                        stacklevel=4,
                    )
                    n_bytes = expected
            if not ok:
                ctx.fail(
                    f"58b header declares {n_bytes} data bytes but {h['num_pts']} points of ordinate "
                    f"type {h['ord_data_type']} need {expected} (byte count disagrees with the header)"
                    + ("" if not ctx.strict else _LENIENT_HINT_58B),
                    index,
                    id_off,
                )
        if pos + n_bytes > ctx.n:
            ctx.fail(
                f"58b binary data of {n_bytes} bytes runs past the end of the file "
                f"({ctx.n - pos} bytes left; truncated file)",
                index,
                pos,
            )
        end = pos + n_bytes
        nxt = _expect_terminator(ctx, end, index, "58b binary data")
        if headers_only:
            return UFFRecord(58, h), nxt
        order = "<" if h["byte_ordering"] == 1 else ">"
        dt = np.dtype(f"{order}f{itemsize}")
        vals = np.frombuffer(ctx.buf, dtype=dt, count=n_vals, offset=pos).astype(np.float64)
        bad = ~np.isfinite(vals)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            ctx.fail(f"58b binary value {i} is non-finite ({vals[i]})", index, pos + i * itemsize)
        x, y = _assemble_58(h, vals)
        return UFFRecord(58, h, x, y), nxt
    body_end, nxt = _guess_end(ctx, pos, h, n_vals)
    if body_end is None:
        body_end, nxt = ctx.find_end(pos, index, 58)
    if headers_only:
        # cheap plausibility check, no parsing of the values
        if ctx.strict and body_end - pos < n_vals * 13 - 12:
            ctx.fail(
                f"data block of {body_end - pos} bytes is too small for the {h['num_pts']} declared points "
                "(point count disagrees with the data)" + _LENIENT_HINT,
                index,
                pos,
            )
        return UFFRecord(58, h), nxt
    derr = _data_err(ctx, index, pos, body_end, "dataset 58 data")
    widths = _ascii_widths(h)
    try:
        vals = parse_fixed(ctx.buf, widths, n_vals, derr, start=pos, end=body_end)
    except FormatError as exc:
        if ctx.strict:
            if "disagrees" in exc.reason:
                raise FormatError(
                    exc.reason + _LENIENT_HINT, path=exc.path, record=exc.record, line=exc.line, offset=exc.offset
                ) from None
            raise
        vals = parse_fixed(ctx.buf, widths, None, derr, start=pos, end=body_end)
        p = _values_per_point(h)
        if len(vals) % p:
            raise
        warnings.warn(
            f"{ctx.path}: dataset {index}: header declares {h['num_pts']} points, the data block "
            f"holds {len(vals) // p}; using the data (strict=False)",
            stacklevel=4,
        )
        h["num_pts_declared"] = h["num_pts"]
        h["num_pts"] = len(vals) // p
    x, y = _assemble_58(h, vals)
    return UFFRecord(58, h, x, y), nxt


def _guess_end(ctx: _Ctx, pos: int, h: dict, n_vals: int) -> tuple[int | None, int]:
    """End of a regular ASCII data block computed from the layout, if the terminator is there.

    Saves scanning the block for ``    -1`` when every line is exactly full
    (the common case); anything else falls back to the scan.
    """
    widths = _ascii_widths(h)
    k, W = len(widths), sum(widths)
    n_lines = -(-n_vals // k)
    r = n_vals - (n_lines - 1) * k
    end = pos + (n_lines - 1) * (W + 1) + sum(widths[:r])
    if end + 7 > ctx.n or ctx.buf[end : end + 7] != b"\n    -1":
        return None, 0
    j = ctx.buf.find(b"\n", end + 7, end + 200)
    stop = j if j >= 0 else min(ctx.n, end + 200)
    if (j < 0 and stop != ctx.n) or ctx.buf[end + 7 : stop].strip():
        return None, 0
    return end, (j + 1 if j >= 0 else ctx.n)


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


def _floats(text: str, widths: Sequence[int], what: str, err, li: int) -> list[float]:
    return [to_float(s, what, err, li) for s in cut(text, widths)]


def _split_floats(text: str, n: int, what: str, err, li: int, width: int) -> list[float]:
    """``n`` reals from fixed fields of ``width``, or whitespace-separated (D exponents ok)."""
    fields = cut(text, [width] * n)
    if all(f.strip() for f in fields) and not text[n * width :].strip():
        return [to_float(s, what, err, li) for s in fields]
    tokens = text.split()
    if len(tokens) != n:
        err(f"{what}: {len(tokens)} values where {n} are expected", li)
    return [to_float(s, what, err, li) for s in tokens]


def _parse_nodes(lines, err, double: bool) -> dict:
    nodes, cs, xyz = [], [], []
    if double:
        if len(lines) % 2:
            err("dataset 2411 needs two lines per node (odd number of lines)", len(lines) - 1)
        for i in range(0, len(lines), 2):
            t = decode_line(lines[i])
            f = cut(t, [10, 10, 10, 10])
            nodes.append(to_int(f[0], "node label", err, i))
            cs.append([to_int(s, "node field", err, i) for s in f[1:]])
            xyz.append(_split_floats(decode_line(lines[i + 1]), 3, "node coordinate", err, i + 1, 25))
    else:
        for i, raw in enumerate(lines):
            t = decode_line(raw)
            if len(t.rstrip()) > 79:
                err(f"over-long line ({len(t.rstrip())} characters, at most 79)", i)
            f = cut(t, [10, 10, 10, 10, 13, 13, 13])
            nodes.append(to_int(f[0], "node label", err, i))
            cs.append([to_int(s, "node field", err, i) for s in f[1:4]])
            xyz.append([to_float(s, "node coordinate", err, i) for s in f[4:]])
    cs_a = np.array(cs, dtype=np.int64).reshape(-1, 3)
    return {
        "node": np.array(nodes, dtype=np.int64),
        "def_cs": cs_a[:, 0].copy(),
        "disp_cs": cs_a[:, 1].copy(),
        "color": cs_a[:, 2].copy(),
        "xyz": np.array(xyz, dtype=float).reshape(-1, 3),
    }


def _parse_151(lines, err) -> dict:
    if len(lines) < 7:
        err(f"dataset 151 has {len(lines)} lines, 7 expected", max(len(lines) - 1, 0))
    t = [decode_line(x) for x in lines]
    for i, s in enumerate(t):
        if len(s.rstrip()) > 80:
            err(f"line is {len(s.rstrip())} characters long, at most 80 allowed", i)
    h = {"model_name": t[0].rstrip(), "description": t[1].rstrip(), "db_app": t[2].rstrip()}
    f = cut(t[3], [10, 10, 10, 10, 10])
    h.update(
        date_db_created=f[0].strip(),
        time_db_created=f[1].strip(),
        version_db1=f[2].strip(),
        version_db2=f[3].strip(),
        file_type=f[4].strip(),
    )
    f = cut(t[4], [10, 10])
    h.update(date_db_saved=f[0].strip(), time_db_saved=f[1].strip())
    h["program"] = t[5].rstrip()
    f = cut(t[6], [10, 10])
    h.update(date_file_written=f[0].strip(), time_file_written=f[1].strip())
    if len(t) > 7 and any(s.strip() for s in t[7:]):
        err("dataset 151 has extra lines after record 7", 7)
    return h


def _parse_164(lines, err) -> dict:
    if len(lines) < 3:
        err(f"dataset 164 has {len(lines)} lines, 3 expected", max(len(lines) - 1, 0))
    t = [decode_line(x) for x in lines]
    f = cut(t[0], [10, 20, 10])
    h = {
        "units_code": to_int(f[0], "units code", err, 0),
        "units_description": f[1].strip(),
        "temp_mode": to_int(f[2], "temperature mode", err, 0) if f[2].strip() else 0,
    }
    v = _split_floats(t[1], 3, "unit factor", err, 1, 25)
    h.update(length=v[0], force=v[1], temp=v[2])
    h["temp_offset"] = _split_floats(t[2], 1, "temperature offset", err, 2, 25)[0]
    if h["length"] <= 0 or h["force"] <= 0:
        err("unit factors for length and force must be positive", 1)
    if len(t) > 3 and any(s.strip() for s in t[3:]):
        err("dataset 164 has extra lines", 3)
    return h


def _parse_82(lines, err) -> tuple[dict, dict]:
    if len(lines) < 2:
        err("dataset 82 needs at least 2 lines", 0)
    t0 = decode_line(lines[0])
    f = cut(t0, [10, 10, 10])
    h = {
        "trace_num": to_int(f[0], "trace number", err, 0),
        "n_nodes": to_int(f[1], "number of nodes", err, 0),
        "color": to_int(f[2], "color", err, 0),
        "id": decode_line(lines[1]).rstrip(),
    }
    vals = []
    for i, raw in enumerate(lines[2:], start=2):
        t = decode_line(raw)
        if len(t.rstrip()) > 80:
            err("over-long line", i)
        n = -(-len(t.rstrip()) // 10)
        vals.extend(to_int(s, "trace node", err, i) for s in cut(t, [10] * n))
    n = h["n_nodes"]
    if n < 0 or len(vals) < n or any(v != 0 for v in vals[n:]):
        err(f"dataset 82 declares {n} trace nodes, the data holds {len(vals)}", len(lines) - 1)
    return h, {"nodes": np.array(vals[:n], dtype=np.int64)}


def _parse_18(lines, err) -> dict:
    if len(lines) % 4:
        err("dataset 18 needs 4 lines per coordinate system", len(lines) - 1)
    out: dict[str, list] = {k: [] for k in ("cs_num", "cs_type", "ref_cs_num", "color", "method")}
    names, origin, xp, xzp = [], [], [], []
    for i in range(0, len(lines), 4):
        f = cut(decode_line(lines[i]), [10] * 5)
        for key, s in zip(out, f):
            out[key].append(to_int(s, f"dataset 18 {key}", err, i))
        names.append(decode_line(lines[i + 1]).rstrip())
        v = _floats(decode_line(lines[i + 2]), [13] * 6, "dataset 18 point", err, i + 2)
        origin.append(v[:3])
        xp.append(v[3:])
        xzp.append(_floats(decode_line(lines[i + 3]), [13] * 3, "dataset 18 point", err, i + 3))
    d = {k: np.array(v, dtype=np.int64) for k, v in out.items()}
    d.update(
        name=names,
        origin=np.array(origin, float).reshape(-1, 3),
        x_point=np.array(xp, float).reshape(-1, 3),
        xz_point=np.array(xzp, float).reshape(-1, 3),
    )
    return d


def _parse_2420(lines, err) -> tuple[dict, dict]:
    if len(lines) < 2 or (len(lines) - 2) % 6:
        err("dataset 2420 needs 2 header lines and 6 lines per coordinate system", max(len(lines) - 1, 0))
    h = {
        "part_uid": to_int(decode_line(lines[0])[:10], "part UID", err, 0),
        "part_name": decode_line(lines[1]).rstrip(),
    }
    labels, types, colors, names, mats = [], [], [], [], []
    for i in range(2, len(lines), 6):
        f = cut(decode_line(lines[i]), [10, 10, 10])
        labels.append(to_int(f[0], "CS label", err, i))
        types.append(to_int(f[1], "CS type", err, i))
        colors.append(to_int(f[2], "CS color", err, i))
        names.append(decode_line(lines[i + 1]).rstrip())
        mats.append(
            [_split_floats(decode_line(lines[i + 2 + r]), 3, "CS matrix", err, i + 2 + r, 25) for r in range(4)]
        )
    d = {
        "cs_label": np.array(labels, dtype=np.int64),
        "cs_type": np.array(types, dtype=np.int64),
        "cs_color": np.array(colors, dtype=np.int64),
        "name": names,
        "matrix": np.array(mats, dtype=float).reshape(-1, 4, 3),
    }
    return h, d


_55_NAMES = {
    1: (["load_case", "time_step"], ["time"]),  # static (older use)
    2: (["load_case", "mode_n"], ["f_hz", "modal_m", "modal_damp_vis", "modal_damp_his"]),
    3: (["load_case", "mode_n"], ["eig_r", "eig_i", "modal_a_r", "modal_a_i", "modal_b_r", "modal_b_i"]),
    4: (["load_case", "time_step"], ["time"]),
    5: (["load_case", "f_step_n"], ["f_hz"]),
    7: (["load_case", "mode_n"], ["eig_r", "eig_i", "modal_a_r", "modal_a_i", "modal_b_r", "modal_b_i"]),
}


def _reals_lines(lines, start: int, n: int, err, what: str) -> tuple[list[float], int]:
    """Read ``n`` E13.5 reals, 6 per line, from ``lines[start:]``."""
    vals: list[float] = []
    i = start
    while len(vals) < n:
        if i >= len(lines):
            err(f"{what}: file data ends after {len(vals)} of {n} values", len(lines) - 1)
        t = decode_line(lines[i])
        k = min(6, n - len(vals))
        if len(t.rstrip()) > 13 * k or len(t.rstrip()) <= 13 * (k - 1):
            err(f"{what}: line holds the wrong number of 13-character fields ({k} expected)", i)
        vals.extend(_floats(t, [13] * k, what, err, i))
        i += 1
    return vals, i


def _parse_55(lines, err) -> tuple[dict, dict]:
    if len(lines) < 8:
        err(f"dataset 55 header has {len(lines)} lines, at least 8 expected", max(len(lines) - 1, 0))
    t = [decode_line(x) for x in lines[:8]]
    h: dict[str, Any] = {f"id{i + 1}": t[i].rstrip() for i in range(5)}
    f = cut(t[5], [10] * 6)
    for key, s in zip(
        ["model_type", "analysis_type", "data_ch", "spec_data_type", "data_type", "n_data_per_node"], f
    ):
        h[key] = to_int(s, f"record 6 {key}", err, 5)
    if h["data_type"] not in (2, 5):
        err(f"record 6 data type {h['data_type']} is not 2 (real) or 5 (complex)", 5)
    ndv = h["n_data_per_node"]
    if not 1 <= ndv <= 1000:
        err(f"record 6 number of data values per node {ndv} is not in 1..1000", 5)
    f7 = cut(t[6], [10] * 8)
    n_int = to_int(f7[0], "record 7 number of integers", err, 6)
    n_real = to_int(f7[1], "record 7 number of reals", err, 6)
    if not (0 <= n_int <= 6 and 0 <= n_real <= 1000):
        err(f"record 7 counts of integer ({n_int}) / real ({n_real}) values are implausible", 6)
    ints = [to_int(s, "record 7 integer", err, 6) for s in f7[2 : 2 + n_int]]
    reals, i = _reals_lines(lines, 7, n_real, err, "record 8")
    h["int_values"] = ints
    h["real_values"] = reals
    inames, rnames = _55_NAMES.get(h["analysis_type"], ([], []))
    h.update(zip(inames, ints))
    h.update(zip(rnames, reals))
    if "eig_r" in h:
        h["eig"] = complex(h.get("eig_r", 0.0), h.get("eig_i", 0.0))
        h["modal_a"] = complex(h.get("modal_a_r", 0.0), h.get("modal_a_i", 0.0))
        h["modal_b"] = complex(h.get("modal_b_r", 0.0), h.get("modal_b_i", 0.0))
    is_complex = h["data_type"] == 5
    nv = ndv * (2 if is_complex else 1)
    per_node = 1 + -(-nv // 6)
    body = lines[i:]
    while body and not body[-1].strip():
        body = body[:-1]
    if len(body) % per_node:
        err(
            f"dataset 55 data: {len(body)} lines is not a multiple of the {per_node} lines per node "
            f"({ndv} {'complex' if is_complex else 'real'} values per node)",
            len(lines) - 1,
        )
    n_nodes = len(body) // per_node
    nodes = np.empty(n_nodes, dtype=np.int64)
    vals = np.empty((n_nodes, nv))
    for k in range(n_nodes):
        j = i + k * per_node
        tn = decode_line(lines[j])
        if len(tn.split()) != 1:
            err("node line must hold exactly one node number", j)
        nodes[k] = to_int(tn, "node number", err, j)
        vals[k], _ = _reals_lines(lines, j + 1, nv, err, f"node {nodes[k]} values")
    values = np.ascontiguousarray(vals).view(np.complex128) if is_complex else vals
    return h, {"node": nodes, "values": values}


# ------------------------------------------------------------------- driver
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
        if number == 58:
            rec, pos = _read_58(ctx, index, id_off, idline, pos, headers_only)
            records.append(rec)
            index += 1
            continue
        binary = len(idline) > 6 and idline[6] in "bB"
        if binary:
            pos = _skip_binary(ctx, index, id_off, idline, pos, number)
            warnings.warn(
                f"{ctx.path}: skipping binary UFF dataset {number} (dataset index {index}): not supported",
                stacklevel=3,
            )
            index += 1
            continue
        body_end, nxt_pos = ctx.find_end(pos, index, number)
        if number not in SUPPORTED_DATASETS:
            warnings.warn(
                f"{ctx.path}: skipping UFF dataset {number} (dataset index {index}): not supported",
                stacklevel=3,
            )
            pos = nxt_pos
            index += 1
            continue
        lines, offs = _body_lines(ctx, pos, body_end)
        err = _block_err(ctx, index, offs or [pos], f"dataset {number}")
        if number in (15, 2411):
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
        records.append(rec)
        pos = nxt_pos
        index += 1
    return records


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
    path: str | os.PathLike, *, headers_only: bool = False, strict: bool = True
) -> list[UFFRecord]:
    """Read every supported dataset of a universal file.

    Parameters
    ----------
    path : path-like
        The ``.uff`` / ``.unv`` file.
    headers_only : bool
        If True, decode only the headers of dataset 58 (``x``/``y`` are
        ``None``); the data values are neither parsed nor converted.
    strict : bool
        If True (default), a declared point count that disagrees with the data
        raises :class:`FormatError`.  If False, the values actually present
        are used with a warning (``header["num_pts_declared"]`` keeps the
        declared count), and a 58b byte count that disagrees with the point
        count is accepted when the data are followed by the terminator where
        the point count says.

    Returns
    -------
    list of UFFRecord
        The datasets in file order (unsupported ones skipped with a warning).

    Raises
    ------
    FormatError
        The file does not follow the format (message names file, dataset
        index, line and byte offset).
    """
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            if size == 0:
                return _parse_uff(b"", path, headers_only=headers_only, strict=strict)
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
            try:
                return _parse_uff(mm, path, headers_only=headers_only, strict=strict)
            finally:
                try:
                    mm.close()
                except BufferError:  # a traceback still holds a view; freed with it
                    pass
    except OSError as exc:
        raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path) from exc


# =====================================================================  writing
def _fmt_text(value: Any, width: int, what: str) -> str:
    s = "" if value is None else str(value)
    if "\n" in s or "\r" in s:
        raise DataError(f"{what}: text must be one line, got {s!r}")
    if len(s) > width:
        raise DataError(f"{what}: {s!r} is longer than {width} characters")
    return s.ljust(width)


def _e(v: float, width: int, prec: int) -> str:
    v = float(v)
    if not np.isfinite(v):
        raise DataError(f"non-finite value {v} cannot be written to a universal file")
    s = f"{v:{width}.{prec}E}"
    if len(s) > width:
        raise DataError(f"value {v!r} does not fit the E{width}.{prec} field")
    return s


def _i(v: Any, width: int, what: str) -> str:
    s = f"{int(v):{width}d}"
    if len(s) > width:
        raise DataError(f"{what}: integer {v} does not fit {width} columns")
    return s


def _format_values(vals: np.ndarray, widths: Sequence[int], precs: Sequence[int]) -> str:
    """Fixed-width lines of ``vals`` (float64) -- the Fortran layout of UFF."""
    if not np.all(np.isfinite(vals)):
        raise DataError("NaN or Inf values cannot be written to a universal file")
    k = len(widths)
    fmts = [f"%{w}.{p}E" for w, p in zip(widths, precs)]
    n_full = len(vals) // k
    line = "".join(fmts) + "\n"
    out = (line * n_full) % tuple(vals[: n_full * k].tolist())
    r = len(vals) - n_full * k
    if r:
        out += ("".join(fmts[:r]) + "\n") % tuple(vals[n_full * k :].tolist())
    expected = n_full * (sum(widths) + 1) + (sum(widths[:r]) + 1 if r else 0)
    if len(out) != expected:
        raise DataError("a value does not fit its fixed-width field (exponent beyond +-99?)")
    return out


_58_DEFAULTS: dict[str, Any] = {
    "id1": "NONE",
    "id2": "NONE",
    "id3": "NONE",
    "id4": "NONE",
    "id5": "NONE",
    "func_type": 0,
    "func_id": 0,
    "ver_num": 0,
    "load_case_id": 0,
    "rsp_ent_name": "NONE",
    "rsp_node": 0,
    "rsp_dir": 0,
    "ref_ent_name": "NONE",
    "ref_node": 0,
    "ref_dir": 0,
    "z_axis_value": 0.0,
}
for _ax in _AXES:
    _58_DEFAULTS.update(
        {
            f"{_ax}_spec_data_type": 0,
            f"{_ax}_len_unit_exp": 0,
            f"{_ax}_force_unit_exp": 0,
            f"{_ax}_temp_unit_exp": 0,
            f"{_ax}_axis_lab": "NONE",
            f"{_ax}_axis_units_lab": "NONE",
        }
    )


def _even_params(x: np.ndarray) -> tuple[float, float] | None:
    """(min, inc) as printed in E13.5 if they reproduce ``x`` (to 4 ulp), else None.

    Record 7 holds the abscissa minimum and increment with 6 significant
    digits only; an axis they cannot reproduce is written uneven instead.
    """
    if x.size == 0:
        return None
    amin = float(_e(x[0], 13, 5))
    if x.size == 1:
        return (amin, 0.0) if amin == x[0] else None
    inc = float(_e((x[-1] - x[0]) / (x.size - 1), 13, 5))
    if inc <= 0:
        return None
    recon = amin + np.arange(x.size) * inc
    tol = 4 * np.finfo(float).eps * float(np.max(np.abs(x)))
    if np.max(np.abs(recon - x)) <= tol:
        return amin, inc
    return None


def _encode_58(rec: UFFRecord, binary: bool | None, byte_order: str | None) -> bytes:
    h = dict(_58_DEFAULTS)
    h.update({k: v for k, v in rec.header.items() if v is not None})
    if rec.y is None:
        raise DataError("dataset 58 record has no ordinate data (read with headers_only=True?)")
    y = np.asarray(rec.y).reshape(-1)
    n = y.size
    if n < 1:
        raise DataError("dataset 58 needs at least one point")
    is_complex = np.iscomplexobj(y)
    t = int(h.get("ord_data_type") or (6 if is_complex else 4))
    if t not in _ORD_TYPES:
        raise DataError(f"ord_data_type {t} is not 2, 4, 5 or 6")
    if _ORD_TYPES[t][0] != is_complex:
        if is_complex:
            raise DataError(f"complex ordinate data cannot be written with real ord_data_type {t}")
        t = {5: 2, 6: 4}[t]
    is_double = _ORD_TYPES[t][1] == 8
    x = None if rec.x is None else np.asarray(rec.x, dtype=float).reshape(-1)
    if x is None:
        if "abscissa_min" not in h or "abscissa_inc" not in h:
            raise DataError("dataset 58 record needs x or abscissa_min/abscissa_inc")
        spacing = 1
        amin, ainc = float(h["abscissa_min"]), float(h["abscissa_inc"])
    else:
        if x.size != n:
            raise DataError(f"x has {x.size} values, y has {n}")
        spacing = h.get("abscissa_spacing")
        even = _even_params(x)
        if spacing is None:
            spacing = 1 if even is not None else 0
        if spacing == 1 and even is None:
            warnings.warn(
                "dataset 58: abscissa_spacing=1 (even) but the E13.5 minimum/increment cannot "
                "reproduce x; writing the abscissa values (uneven spacing) instead",
                stacklevel=4,
            )
            spacing = 0
        if spacing == 1:
            amin, ainc = even
        else:
            amin, ainc = 0.0, 0.0
    binary = bool(h.get("binary", False)) if binary is None else binary
    if binary:
        order = byte_order or ({1: "<", 2: ">"}.get(h.get("byte_ordering"), "<"))
        if order not in ("<", ">"):
            raise DataError(f"byte_order must be '<' or '>', got {order!r}")
    values_per_point = (2 if is_complex else 1) + (0 if spacing == 1 else 1)
    itemsize = 8 if is_double else 4
    cols = [] if spacing == 1 else [x]
    cols += [y.real, y.imag] if is_complex else [y]
    vals = np.column_stack(cols).reshape(-1) if len(cols) > 1 else np.asarray(cols[0], dtype=float)
    vals = np.ascontiguousarray(vals, dtype=float)
    if not np.all(np.isfinite(vals)):
        raise DataError("NaN or Inf values cannot be written to a universal file")
    lines = []
    if binary:
        n_bytes = n * values_per_point * itemsize
        lines.append(
            f"{58:6d}b{1 if order == '<' else 2:6d}{2:6d}{11:12d}{n_bytes:12d}{0:6d}{0:6d}{0:12d}{0:12d}"
        )
    else:
        lines.append(f"{58:6d}")
    for i in range(1, 6):
        lines.append(_fmt_text(h[f"id{i}"], 80, f"id{i}").rstrip())
    lines.append(
        _i(h["func_type"], 5, "func_type")
        + _i(h["func_id"], 10, "func_id")
        + _i(h["ver_num"], 5, "ver_num")
        + _i(h["load_case_id"], 10, "load_case_id")
        + " "
        + _fmt_text(h["rsp_ent_name"], 10, "rsp_ent_name")
        + _i(h["rsp_node"], 10, "rsp_node")
        + _i(h["rsp_dir"], 4, "rsp_dir")
        + " "
        + _fmt_text(h["ref_ent_name"], 10, "ref_ent_name")
        + _i(h["ref_node"], 10, "ref_node")
        + _i(h["ref_dir"], 4, "ref_dir")
    )
    lines.append(
        _i(t, 10, "ord_data_type")
        + _i(n, 10, "num_pts")
        + _i(spacing, 10, "abscissa_spacing")
        + _e(amin, 13, 5)
        + _e(ainc, 13, 5)
        + _e(h["z_axis_value"], 13, 5)
    )
    for ax in _AXES:
        lines.append(
            _i(h[f"{ax}_spec_data_type"], 10, f"{ax}_spec_data_type")
            + _i(h[f"{ax}_len_unit_exp"], 5, "unit exponent")
            + _i(h[f"{ax}_force_unit_exp"], 5, "unit exponent")
            + _i(h[f"{ax}_temp_unit_exp"], 5, "unit exponent")
            + " "
            + _fmt_text(h[f"{ax}_axis_lab"], 20, f"{ax}_axis_lab")
            + " "
            + _fmt_text(h[f"{ax}_axis_units_lab"], 20, f"{ax}_axis_units_lab")
        )
    head = ("\n".join(lines) + "\n").encode("utf-8")
    if binary:
        dt = np.dtype(f"{order}f{itemsize}")
        if not is_double:
            big = np.abs(vals) > np.finfo(np.float32).max
            if big.any():
                raise DataError("value beyond the single-precision range in a 4-byte 58b record")
        return head + vals.astype(dt).tobytes()
    if is_double:
        widths = [20] * 4 if spacing == 1 else ([13, 20, 13, 20] if not is_complex else [13, 20, 20])
    else:
        widths = [13] * 6
    precs = [5 if w == 13 else 12 for w in widths]
    return head + _format_values(vals, widths, precs).encode("ascii")


def _lines_block(number: int, lines: Iterable[str]) -> bytes:
    return (f"{number:6d}\n" + "".join(s + "\n" for s in lines)).encode("utf-8")


def _encode_other(rec: UFFRecord) -> bytes:
    n = rec.number
    h = rec.header or {}
    d = rec.data or {}
    out: list[str] = []
    if n in (15, 2411):
        node = np.asarray(d["node"], dtype=np.int64).reshape(-1)
        xyz = np.asarray(d["xyz"], dtype=float).reshape(-1, 3)
        m = node.size
        if xyz.shape[0] != m:
            raise DataError("node and xyz lengths differ")
        def_cs = np.asarray(d.get("def_cs", np.zeros(m)), dtype=np.int64)
        disp_cs = np.asarray(d.get("disp_cs", np.zeros(m)), dtype=np.int64)
        color = np.asarray(d.get("color", np.zeros(m)), dtype=np.int64)
        for k in range(m):
            ints = (
                _i(node[k], 10, "node")
                + _i(def_cs[k], 10, "def_cs")
                + _i(disp_cs[k], 10, "disp_cs")
                + _i(color[k], 10, "color")
            )
            if n == 15:
                out.append(ints + "".join(_e(v, 13, 5) for v in xyz[k]))
            else:
                out.append(ints)
                out.append("".join(_e(v, 25, 16) for v in xyz[k]))
    elif n == 151:
        out += [_fmt_text(h.get(k, "NONE"), 80, k).rstrip() for k in ("model_name", "description", "db_app")]
        out.append(
            (
                _fmt_text(h.get("date_db_created", ""), 10, "date")
                + _fmt_text(h.get("time_db_created", ""), 10, "time")
                + _fmt_text(h.get("version_db1", "0"), 10, "version_db1").strip().rjust(10)
                + _fmt_text(h.get("version_db2", "0"), 10, "version_db2").strip().rjust(10)
                + _fmt_text(h.get("file_type", "0"), 10, "file_type").strip().rjust(10)
            ).rstrip()
        )
        out.append((_fmt_text(h.get("date_db_saved", ""), 10, "date") + h.get("time_db_saved", "")).rstrip())
        out.append(_fmt_text(h.get("program", "ematk"), 80, "program").rstrip())
        out.append(
            (_fmt_text(h.get("date_file_written", ""), 10, "date") + h.get("time_file_written", "")).rstrip()
        )
    elif n == 164:
        out.append(
            _i(h.get("units_code", 1), 10, "units_code")
            + _fmt_text(h.get("units_description", "SI"), 20, "units_description")
            + _i(h.get("temp_mode", 2), 10, "temp_mode")
        )
        out.append("".join(_e(h.get(k, 1.0), 25, 16) for k in ("length", "force", "temp")))
        out.append(_e(h.get("temp_offset", 273.15), 25, 16))
    elif n == 82:
        nodes = np.asarray(d["nodes"], dtype=np.int64).reshape(-1)
        out.append(
            _i(h.get("trace_num", 1), 10, "trace_num")
            + _i(nodes.size, 10, "n_nodes")
            + _i(h.get("color", 0), 10, "color")
        )
        out.append(_fmt_text(h.get("id", "NONE"), 80, "id").rstrip())
        for s in range(0, nodes.size, 8):
            out.append("".join(_i(v, 10, "trace node") for v in nodes[s : s + 8]))
    elif n == 18:
        m = len(d["cs_num"])
        for k in range(m):
            out.append("".join(_i(d[key][k], 10, key) for key in ("cs_num", "cs_type", "ref_cs_num", "color", "method")))
            out.append(_fmt_text(d["name"][k], 80, "cs name").rstrip())
            out.append("".join(_e(v, 13, 5) for v in list(d["origin"][k]) + list(d["x_point"][k])))
            out.append("".join(_e(v, 13, 5) for v in d["xz_point"][k]))
    elif n == 2420:
        out.append(_i(h.get("part_uid", 1), 10, "part_uid"))
        out.append(_fmt_text(h.get("part_name", "NONE"), 80, "part_name").rstrip())
        for k in range(len(d["cs_label"])):
            out.append(
                _i(d["cs_label"][k], 10, "cs_label")
                + _i(d["cs_type"][k], 10, "cs_type")
                + _i(d["cs_color"][k], 10, "cs_color")
            )
            out.append(_fmt_text(d["name"][k], 80, "cs name").rstrip())
            for r in range(4):
                out.append("".join(_e(v, 25, 16) for v in d["matrix"][k][r]))
    elif n == 55:
        out += _encode_55_lines(h, d)
    else:
        raise DataError(f"writing UFF dataset {n} is not supported (supported: {SUPPORTED_DATASETS})")
    return _lines_block(n, out)


def _encode_55_lines(h: dict, d: dict) -> list[str]:
    values = np.asarray(d["values"])
    if values.ndim == 1:
        values = values[:, None]
    nodes = np.asarray(d["node"], dtype=np.int64).reshape(-1)
    if values.shape[0] != nodes.size:
        raise DataError("dataset 55: values must have one row per node")
    is_complex = np.iscomplexobj(values)
    ndv = values.shape[1]
    at = int(h.get("analysis_type", 2))
    inames, rnames = _55_NAMES.get(at, ([], []))
    hh = dict(h)
    if "eig" in hh and at in (3, 7):
        for key in ("eig", "modal_a", "modal_b"):
            c = complex(hh.get(key, 0.0))
            hh[f"{key}_r"], hh[f"{key}_i"] = c.real, c.imag
    ints = list(h.get("int_values") or [int(hh.get(k, 0)) for k in inames] or [1, 1])
    reals = list(h.get("real_values") or [float(hh.get(k, 0.0)) for k in rnames])
    if "int_values" not in h and inames:
        ints = [int(hh.get(k, 0)) for k in inames]
    if "real_values" not in h and rnames:
        reals = [float(hh.get(k, 0.0)) for k in rnames]
    out = [_fmt_text(h.get(f"id{i}", "NONE"), 80, f"id{i}").rstrip() for i in range(1, 6)]
    out.append(
        "".join(
            _i(v, 10, "record 6")
            for v in (
                h.get("model_type", 1),
                at,
                h.get("data_ch", 2 if ndv == 3 else 3 if ndv == 6 else 1),
                h.get("spec_data_type", 8),
                5 if is_complex else 2,
                ndv,
            )
        )
    )
    out.append("".join(_i(v, 10, "record 7") for v in [len(ints), len(reals), *ints]))
    for s in range(0, len(reals), 6):
        out.append("".join(_e13(v) for v in reals[s : s + 6]))
    flat = np.ascontiguousarray(values).view(float) if is_complex else np.asarray(values, dtype=float)
    for k in range(nodes.size):
        out.append(_i(nodes[k], 10, "node"))
        row = flat[k]
        for s in range(0, row.size, 6):
            out.append("".join(_e13(v) for v in row[s : s + 6]))
    return out


def _e13(v: float) -> str:
    """A dataset-55 real in its 13-column field with 7 significant digits when they fit.

    ``E13.6`` fills the 13 columns exactly for negative values with a
    two-digit exponent (``-1.111111E-01``, no blank before it), as the
    third-party writers do; fixed-width readers (the UFF ``6E13.5`` read
    format, pyuff, ematk) read it.  Values whose ``E13.6`` form is wider
    (three-digit exponents) fall back to ``E13.5``.
    """
    v = float(v)
    if np.isfinite(v):
        s = f"{v:13.6E}"
        if len(s) == 13:
            return s
    return _e(v, 13, 5)


def format_uff(
    records: Iterable[UFFRecord], *, binary: bool | None = None, byte_order: str | None = None
) -> bytes:
    """Encode records as the bytes of a universal file.

    Parameters
    ----------
    records : iterable of UFFRecord
        Datasets to write (numbers in :data:`SUPPORTED_DATASETS`).
    binary : bool, optional
        Force dataset 58 to binary (58b, True) or ASCII (False); default:
        each record's ``header["binary"]`` (ASCII when absent).
    byte_order : {"<", ">"}, optional
        Byte order of 58b data; default the record's ``byte_ordering`` or
        little endian.
    """
    parts = []
    for rec in records:
        body = _encode_58(rec, binary, byte_order) if rec.number == 58 else _encode_other(rec)
        parts.append(b"    -1\n")
        parts.append(body)
        parts.append(b"    -1\n")
    return b"".join(parts)


def write_uff(
    path: str | os.PathLike,
    records: Iterable[UFFRecord],
    *,
    binary: bool | None = None,
    byte_order: str | None = None,
    overwrite: bool = True,
) -> None:
    """Write records to a universal file, atomically (temporary file + rename).

    Parameters
    ----------
    path : path-like
        Output file.
    records : iterable of UFFRecord
        Datasets to write.
    binary, byte_order
        See :func:`format_uff`.
    overwrite : bool
        If False, an existing ``path`` raises :class:`DataError`.

    Notes
    -----
    ASCII 58 data are written with the UFF formats: ``E13.5`` for single
    precision and for the abscissa of uneven data, ``E20.12`` for double
    precision; the abscissa minimum and increment of even data are written
    ``E13.5`` (6 significant digits) as the format prescribes.  Binary 58b
    data hold every value (abscissa included) at the ordinate precision.
    Dataset 55 reals fill their 13-column fields with ``E13.6`` (7
    significant digits, as third-party writers do) and fall back to
    ``E13.5`` where that is wider than 13 columns.
    """
    blob = format_uff(records, binary=binary, byte_order=byte_order)
    with atomic_write(path, overwrite=overwrite) as fh:
        fh.write(blob)

