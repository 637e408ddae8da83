"""Low-level helpers for fixed-width text records (UFF and friends).

* :func:`decode_line` turns the raw bytes of one line into text.  Unit labels
  such as ``m/s²`` arrive as one Latin-1 byte (``0xB2``) in some files and as
  two UTF-8 bytes in others.  A line that is valid UTF-8 is decoded as UTF-8
  and sliced by characters (the writer counted characters); any other line is
  decoded as Latin-1, one byte per character, so byte-counted fixed-width
  fields line up either way.
* :func:`parse_fixed` converts a block of fixed-width numeric fields to a
  float64 array with numpy (no Python loop over values), checking the number
  of lines and values, blank fields and NaN/Inf tokens.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import NoReturn

import numpy as np

from ._fastfloat import parse_strided

__all__ = ["decode_line", "cut", "cut_bytes", "to_int", "to_float", "parse_fixed", "ErrFn"]

#: ``err(message, line_index=None)`` raises a FormatError; ``line_index`` is
#: relative to the first line of the block being parsed.
ErrFn = Callable[..., NoReturn]

_D_TO_E = bytes.maketrans(b"Dd", b"Ee")
_CHUNK_FIELDS = 16384


def decode_line(raw: bytes) -> str:
    """Decode one line (without or with its end-of-line) as UTF-8, else Latin-1."""
    raw = raw.rstrip(b"\r\n")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def cut(text: str, widths: Sequence[int]) -> list[str]:
    """Split ``text`` into consecutive fields of the given widths (short lines pad blank)."""
    out = []
    pos = 0
    for w in widths:
        out.append(text[pos : pos + w])
        pos += w
    return out


def cut_bytes(raw: bytes, widths: Sequence[int]) -> list[str]:
    """Split raw bytes into fields of the given *byte* widths, each decoded UTF-8 (else Latin-1)."""
    out = []
    pos = 0
    for w in widths:
        b = raw[pos : pos + w]
        try:
            out.append(b.decode("utf-8"))
        except UnicodeDecodeError:
            out.append(b.decode("latin-1"))
        pos += w
    return out


def to_int(s: str, what: str, err: ErrFn, line_index: int | None = None) -> int:
    """Parse an integer field; blank or malformed raises through ``err``."""
    t = s.strip()
    if not t:
        err(f"{what}: blank integer field", line_index)
    if "_" in t:  # int() accepts digit separators ("1_0" == 10); no file format does
        err(f"{what}: {t!r} is not an integer (wrong field width?)", line_index)
    try:
        return int(t)
    except ValueError:
        err(f"{what}: {t!r} is not an integer (wrong field width?)", line_index)


def to_float(s: str, what: str, err: ErrFn, line_index: int | None = None) -> float:
    """Parse a finite real field (Fortran ``D`` exponents accepted)."""
    t = s.strip().replace("D", "E").replace("d", "e")
    if not t:
        err(f"{what}: blank real field", line_index)
    if "_" in t:  # float() accepts digit separators ("1_0" == 10.0); no file format does
        err(f"{what}: {t!r} is not a number (wrong field width?)", line_index)
    try:
        v = float(t)
    except ValueError:
        err(f"{what}: {t!r} is not a number (wrong field width?)", line_index)
    if not np.isfinite(v):
        err(f"{what}: non-finite value {t!r}", line_index)
    return v


def _to_float_array(tokens: np.ndarray, err: ErrFn, k: int, line0: int = 0) -> np.ndarray:
    """``S``-dtype array -> float64, naming the first bad token on failure."""
    try:
        vals = tokens.astype(np.float64)
    except ValueError:
        for i, tok in enumerate(tokens.tolist()):
            try:
                v = float(tok.replace(b"D", b"E").replace(b"d", b"e"))
            except ValueError:
                what = "blank field" if not tok.strip() else f"{tok.decode('latin-1').strip()!r} is not a number"
                err(f"value {i % k + 1} of the line: {what} (wrong field width?)", line0 + i // k)
            del v
        err("unparseable numeric field", line0)
    bad = ~np.isfinite(vals)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        tok = tokens[i].decode("latin-1").strip()
        err(f"value {i % k + 1} of the line is non-finite ({tok!r}); NaN/Inf are not valid data", line0 + i // k)
    return vals


def _parse_matrix(
    buf,
    line_stride: int,
    n_full: int,
    widths: Sequence[int],
    err: ErrFn,
    out: np.ndarray | None = None,
    base: int = 0,
) -> np.ndarray:
    """Values of ``n_full`` full lines starting at ``base`` and every ``line_stride`` bytes of ``buf``.

    ``out`` (optional) receives the ``n_full * len(widths)`` values.
    """
    k = len(widths)
    cw = [0, *itertools.accumulate(widths)]
    out = np.empty((n_full, k)) if out is None else out.reshape(n_full, k)
    if n_full == 0:
        return out.reshape(-1)
    if len(set(widths)) == 1:
        grids = [(0, k, widths[0], list(range(k)))]
    else:
        grids = [(cw[j], 1, w, [j]) for j, w in enumerate(widths)]
    for off, kk, w, fields in grids:
        # blocks of ~16k fields: bounded temporaries, cache-friendly numpy loops
        step = max(1, _CHUNK_FIELDS // kk)
        for l0 in range(0, n_full, step):
            l1 = min(n_full, l0 + step)
            shape = (l1 - l0, kk)
            # field-major grid: numpy's inner loops then run over the lines, not over 4-6 fields
            res = parse_strided(buf, base + off + l0 * line_stride, (kk, l1 - l0), (w, line_stride), w)
            if res is None:
                vals, ok = np.empty(shape), np.zeros(shape, dtype=bool)
            else:
                vals, ok = res[0].T, res[1].T
            if not ok.all():
                A = np.frombuffer(buf, dtype=np.uint8, count=(l1 - l0) * line_stride,
                                  offset=base + l0 * line_stride).reshape(l1 - l0, line_stride)
                bi, bf = np.nonzero(~ok)
                starts = off + bf * w
                toks = np.ascontiguousarray(A[bi[:, None], starts[:, None] + np.arange(w)])
                del A
                toks = toks.view(f"S{w}").ravel()

                def bad_err(msg, li, bi=bi, bf=bf, fields=fields, l0=l0):
                    i = li if li is not None else 0
                    field = fields[int(bf[i])] + 1
                    err(msg.replace("value 1 of the line", f"value {field} of the line"), l0 + int(bi[i]))

                vals[bi, bf] = _to_float_array(toks, bad_err, 1)
            out[l0:l1, fields] = vals
    return out.reshape(-1)


def parse_fixed(
    buf,
    widths: Sequence[int],
    n_values: int | None,
    err: ErrFn,
    start: int = 0,
    end: int | None = None,
) -> np.ndarray:
    """Parse lines of fixed-width numeric fields into a float64 vector.

    Parameters
    ----------
    buf : bytes or mmap
        Buffer holding the data lines at ``buf[start:end]`` (no terminator
        line).  Regular blocks are parsed in place, without a copy.
    widths : sequence of int
        Field widths of one full line, e.g. ``[13] * 6`` or ``[13, 20, 13, 20]``.
    n_values : int or None
        Declared number of values.  Every line but the last must hold
        ``len(widths)`` values, the last the remainder.  ``None`` accepts
        whatever the lines hold (lenient mode).
    err : callable
        ``err(message, line_index)`` raising a FormatError; ``line_index``
        counts from the first line of the block.
    start, end : int
        Byte range of the block in ``buf`` (default: all of it).

    Returns
    -------
    numpy.ndarray
        float64 values in file order.
    """
    k = len(widths)
    W = int(sum(widths))
    cw = [0, *itertools.accumulate(widths)]
    end = len(buf) if end is None else end
    while end > start and buf[end - 1 : end] in (b"\n", b" ", b"\t", b"\r"):
        end -= 1
    size = end - start
    if size <= 0:
        if n_values:
            err(f"data block is empty but {n_values} values are declared", 0)
        return np.empty(0)
    if n_values is not None and size < n_values * min(widths) - (min(widths) - 1):
        err(
            f"data block holds {size} bytes, too few for the {n_values} declared values "
            f"of {min(widths)}+ characters each (point count disagrees with the data)",
            0,
        )
    j = buf.find(b"_", start, end)
    if j >= 0:  # numpy and float() read "1_0" as 10: no number of a file holds one
        err("'_' in a number field is not a number (wrong field width?)", bytes(buf[start:j]).count(b"\n"))
    if buf.find(b"D", start, end) >= 0 or buf.find(b"d", start, end) >= 0:
        # Fortran double-precision exponents: work on a translated copy
        return parse_fixed(bytes(buf[start:end]).translate(_D_TO_E), widths, n_values, err)
    # fast path: every full line holds exactly W characters (+ LF or CR LF)
    A = None
    first_nl = buf.find(b"\n", start, end)
    L = None
    if first_nl - start == W:
        L = W + 1
    elif first_nl - start == W + 1 and buf[start + W : start + W + 1] == b"\r":
        L = W + 2
    if L is not None and size > L:
        n_full = size // L
        last = bytes(buf[start + n_full * L : end])
        if n_full and last.find(b"\n") < 0:
            R = np.frombuffer(buf, dtype=np.uint8, count=n_full * L, offset=start).reshape(n_full, L)
            good = np.all(R[:, L - 1] == 10) and (L == W + 1 or np.all(R[:, W] == 13))
            del R
            if good:
                A = True
                data, data_off, stride = buf, start, L
                last = last.rstrip(b"\r")
    if A is None:
        region = bytes(buf[start:end]).replace(b"\r", b"")
        n_lines = region.count(b"\n") + 1
    else:
        n_lines = n_full + 1
    if n_values is not None:
        need = -(-n_values // k)
        if n_lines != need:
            err(
                f"data block has {n_lines} lines but {n_values} declared values at {k} per line "
                f"need {need} lines (point count disagrees with the data)",
                min(n_lines, need) - 1 if n_lines > need else n_lines - 1,
            )
    n_full = n_lines - 1
    if A is None:
        lines = region.split(b"\n")
        del region
        full = lines[:-1]
        last = lines[-1]
        if set(map(len, full)) - {W}:
            fixed = []
            for i, line in enumerate(full):
                n = len(line)
                if n == W:
                    fixed.append(line)
                elif n > W and not line[W:].strip():
                    fixed.append(line[:W])
                elif n > W:
                    err(f"over-long data line: {len(line.rstrip())} characters, at most {W} expected", i)
                else:
                    err(f"short data line: {n} characters where {k} fields ({W} characters) are expected", i)
            full = fixed
        data, data_off, stride = b"".join(full), 0, W
        del lines, full
    last = last.rstrip()
    n_last = len(last)
    if n_last > W:
        err(f"over-long data line: {n_last} characters, at most {W} expected", n_lines - 1)
    r_found = next(j for j in range(1, k + 1) if n_last <= cw[j])
    if n_values is not None:
        r = n_values - (n_lines - 1) * k
        if r_found != r:
            err(
                f"last data line holds {r_found} values but {r} are needed for the {n_values} "
                "declared values (point count disagrees with the data)",
                n_lines - 1,
            )
    else:
        r = r_found
    last = last.ljust(cw[r])
    result = np.empty(n_full * k + r)
    _parse_matrix(data, stride, n_full, widths, err, out=result[: n_full * k], base=data_off)
    tail = np.array([last[cw[j] : cw[j + 1]] for j in range(r)], dtype=f"S{max(widths)}")
    result[n_full * k :] = _to_float_array(tail, lambda m, li: err(m, n_lines - 1), k)
    return result
