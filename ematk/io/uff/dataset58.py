"""UFF dataset 58 / 58b (function at a nodal DOF): header records 1-11 and the data block.

ASCII data in the fixed Fortran fields of the ordinate type, binary 58b data
in either byte order, 4 or 8 bytes, real or complex, even or uneven abscissa.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from ...errors import FormatError
from .._fields import cut, cut_bytes, parse_fixed, to_float, to_int
from .records import (
    _AXES,
    _ORD_TYPES,
    UFFRecord,
    _block_err,
    _Ctx,
    _data_err,
    _expect_terminator,
    _terminator_at,
    _text_line,
)


def _fast_58_header(lines: list[tuple[bytes, int]]) -> dict | None:
    """Records 1-11 of a well-formed ASCII header with plain slicing; None if anything is unusual.

    The detailed parser (:func:`_parse_58_header`) then runs and names the problem.
    """
    try:
        texts = [raw.rstrip(b"\r").decode("ascii") for raw, _ in lines]
    except UnicodeDecodeError:
        return None
    if any("_" in t for t in texts[5:]):  # int()/float() accept digit separators: let the detailed parser refuse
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
    regular = body_end is not None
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
        if ctx.strict and not regular:
            # the block does not end where the declared count says: count the values (strict
            # mode never lists a dataset whose point count disagrees with its data)
            derr = _data_err(ctx, index, pos, body_end, "dataset 58 data")
            try:
                parse_fixed(ctx.buf, _ascii_widths(h), n_vals, derr, start=pos, end=body_end)
            except FormatError as exc:
                if "disagrees" in exc.reason:
                    raise FormatError(
                        exc.reason + _LENIENT_HINT, path=exc.path, record=exc.record, line=exc.line,
                        offset=exc.offset,
                    ) from None
                raise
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


