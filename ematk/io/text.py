"""FRFs from CSV / text exports (pandas based).

Layouts recognised (``layout="auto"`` decides from the header names, the
tokens and the column count):

* ``"complex"`` -- one complex value per line and channel, e.g.
  ``(-0.077+2.7e-08j)`` or ``-0.077+2.7e-08i``; the frequency axis is given
  with ``f=`` (array) or ``f0=``/``df=``, or comes from a first real column.
* ``"real_imag"`` -- frequency, then (real, imaginary) column pairs.
* ``"mag_phase"`` -- frequency, then (magnitude, phase) pairs; phase in
  degrees (``phase_unit="deg"``) or radians.

A first line that is not numeric is taken as the header row.
"""

from __future__ import annotations

import io
import os
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import DataError, FormatError
from ..frf import FRF

__all__ = ["read_csv_frf"]

_NUM = re.compile(r"^\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*$")
_COMPLEX = re.compile(
    r"^\s*\(?\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)?\s*"
    r"(?:([+-]\s*(?:\d+\.?\d*|\.\d+)?(?:[eE][+-]?\d+)?)\s*[ijIJ])?\s*\)?\s*$"
)


def _floats(tokens) -> tuple[np.ndarray, np.ndarray]:
    """Correctly rounded float parse of string tokens; (values, bad mask)."""
    arr = np.asarray(tokens, dtype=str)
    try:
        v = arr.astype(float)
        return v, ~np.isfinite(v)
    except ValueError:
        v = np.full(arr.shape, np.nan)
        for i, t in enumerate(arr.tolist()):  # error path only: find the bad tokens
            try:
                v[i] = float(t)
            except ValueError:
                pass
        return v, ~np.isfinite(v)


def _split(line: str, sep: str | None) -> list[str]:
    return [t for t in (line.split(sep) if sep else line.split())]


def _sniff(lines: list[str]) -> str | None:
    sample = [s for s in lines[:5] if s.strip()]
    for sep in ("\t", ";", ","):
        if sample and all(sep in s for s in sample):
            return sep
    return None


def _is_num(tok: str) -> bool:
    return bool(_NUM.match(tok))


def _is_complex_tok(tok: str) -> bool:
    t = tok.strip()
    return ("j" in t.lower() or "i" in t.lower()) and bool(_COMPLEX.match(t)) and not _is_num(t)


def _parse_complex(col, path: str, first_line: int) -> np.ndarray:
    """Vectorised parse of complex tokens ``(a+bj)`` / ``a+bi`` / ``a``."""
    import pandas as pd

    s = pd.Series(col, dtype="string")
    parts = s.str.extract(_COMPLEX)
    ok = s.str.match(_COMPLEX) & s.str.strip().str.len().gt(0)
    if not ok.all():
        i = int(np.flatnonzero(~ok.to_numpy(dtype=bool, na_value=False))[0])
        raise FormatError(f"{col[i]!r} is not a complex number", path=path, line=first_line + i)
    re_part, bad_r = _floats(parts[0].fillna("0").to_numpy(dtype=str))
    im_txt = parts[1].fillna("+0").str.replace(" ", "", regex=False)
    im_txt = im_txt.where(~im_txt.isin(["+", "-"]), im_txt + "1")
    im_part, bad_i = _floats(im_txt.to_numpy(dtype=str))
    bad = bad_r | bad_i
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FormatError(f"{col[i]!r} is not a complex number", path=path, line=first_line + i)
    return re_part + 1j * im_part


def read_csv_frf(
    path: str | os.PathLike,
    *,
    layout: str = "auto",
    f: Sequence[float] | None = None,
    f0: float | None = None,
    df: float | None = None,
    phase_unit: str = "deg",
    kind: str = "accelerance",
    response: Sequence[str] | str | None = None,
    reference: Sequence[str] | str | None = None,
    scale: float = 1.0,
) -> FRF:
    """Read an FRF from a CSV or whitespace-separated text export.

    Parameters
    ----------
    path : path-like
        The text file.
    layout : {"auto", "complex", "real_imag", "mag_phase"}
        Column layout (see the module docstring).
    f : sequence of float, optional
        Frequency axis [Hz] for files without a frequency column.
    f0, df : float, optional
        First frequency and spacing [Hz] (alternative to ``f``).
    phase_unit : {"deg", "rad"}
        Unit of the phase columns of ``"mag_phase"`` files.
    kind : str
        FRF kind of the data (``"receptance"``, ``"mobility"``, ``"accelerance"``).
    response, reference : str or sequence of str, optional
        DOF labels; default ``"1+"``-style labels numbered per channel and
        one reference ``"1+"``.  With several channels the columns are
        responses (one reference) unless ``reference`` lists several DOFs and
        ``response`` one.
    scale : float
        Factor to SI units of ``kind`` (e.g. 9.80665 for data in g/N) [-].

    Returns
    -------
    FRF
    """
    import pandas as pd

    path_s = os.fspath(path)
    if layout not in ("auto", "complex", "real_imag", "mag_phase"):
        raise DataError(f"unknown layout {layout!r}")
    if phase_unit not in ("deg", "rad"):
        raise DataError(f"phase_unit must be 'deg' or 'rad', got {phase_unit!r}")
    try:
        with open(path_s, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise FormatError(f"cannot read file: {exc.strerror or exc}", path=path_s) from exc
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    lines = text.splitlines()
    first = next((i for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")), None)
    if first is None:
        raise FormatError("file holds no data", path=path_s)
    sep = _sniff(lines[first:])
    toks = [t.strip() for t in _split(lines[first], sep)]
    header = not all(_is_num(t) or _is_complex_tok(t) for t in toks if t)
    names = [t.strip().strip('"').lower() for t in toks] if header else []
    try:
        frame = pd.read_csv(
            io.StringIO(text),
            sep=sep if sep else r"\s+",
            header=None,
            skiprows=first + (1 if header else 0),
            comment="#",
            dtype=str,
            engine="c" if sep else "python",
            skip_blank_lines=True,
        )
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise FormatError(f"cannot parse table: {exc}", path=path_s) from exc
    frame = frame.dropna(axis=1, how="all")
    if frame.shape[0] == 0:
        raise FormatError("file holds a header but no data rows", path=path_s)
    if frame.isna().any().any():
        r = int(np.flatnonzero(frame.isna().any(axis=1).to_numpy())[0])
        raise FormatError("row has missing values (short line)", path=path_s, line=first + 1 + int(header) + r)
    first_data_line = first + 1 + int(header)
    cols = [frame[c].to_numpy(dtype=str) for c in frame.columns]
    complex_cols = [bool(np.any([_is_complex_tok(t) for t in c[:5]])) for c in cols]
    if layout == "auto":
        if any(complex_cols):
            layout = "complex"
        elif any("phase" in n or n.startswith(("mag", "amp", "abs", "|")) for n in names) and not any(
            "real" in n or "imag" in n for n in names
        ):
            layout = "mag_phase"
        else:
            layout = "real_imag"

    def real_col(c, j):
        v, bad = _floats(c)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise FormatError(
                f"column {j + 1}: {c[i]!r} is not a finite number", path=path_s, line=first_data_line + i
            )
        return v

    f_col = None
    if layout == "complex":
        if complex_cols and not complex_cols[0]:
            f_col = real_col(cols[0], 0)
            chans = [_parse_complex(c, path_s, first_data_line) for c in cols[1:]]
        else:
            chans = [_parse_complex(c, path_s, first_data_line) for c in cols]
        data = np.column_stack(chans)
        if not np.all(np.isfinite(data)):
            raise FormatError("non-finite complex value", path=path_s)
    else:
        if len(cols) < 3 or (len(cols) - 1) % 2:
            raise FormatError(
                f"{layout} layout needs a frequency column and column pairs, found {len(cols)} columns",
                path=path_s,
            )
        vals = [real_col(c, j) for j, c in enumerate(cols)]
        f_col = vals[0]
        a = np.column_stack(vals[1::2])
        b = np.column_stack(vals[2::2])
        if layout == "real_imag":
            data = a + 1j * b
        else:
            ph = np.deg2rad(b) if phase_unit == "deg" else b
            data = a * np.exp(1j * ph)
    n = data.shape[0]
    if f is not None:
        if f_col is not None:
            raise DataError("the file has a frequency column; do not pass f")
        f_ax = np.asarray(f, dtype=float).reshape(-1)
        if f_ax.size != n:
            raise DataError(f"f has {f_ax.size} values but the file holds {n} lines")
    elif f_col is not None:
        f_ax = f_col
    elif df is not None:
        f_ax = float(f0 or 0.0) + float(df) * np.arange(n)
    else:
        raise DataError(f"{path_s}: no frequency column; pass f= or f0=/df=")
    n_ch = data.shape[1]
    data = data * float(scale)
    if reference is not None and response is not None and len(_as_list(reference)) == n_ch and len(_as_list(response)) == 1:
        data3 = data[:, None, :]
        resp, ref = _as_list(response), _as_list(reference)
    else:
        data3 = data[:, :, None]
        resp = _as_list(response) if response is not None else [f"{j + 1}+" for j in range(n_ch)]
        ref = _as_list(reference) if reference is not None else ["1+"]
    meta: dict[str, Any] = {"source": path_s, "format": "csv", "layout": layout, "columns": names}
    return FRF(f_ax, data3, resp, ref, kind=kind, metadata=meta, units={"original": {"scale": float(scale)}})


def _as_list(x) -> list:
    return [x] if isinstance(x, str) else list(x)
