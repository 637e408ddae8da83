"""FRFs from CSV / text exports (pandas based).

Layouts recognised (``layout="auto"`` decides from the header names, the
tokens and the column count):

* ``"complex"`` -- one complex value per line and channel, e.g.
  ``(-0.077+2.7e-08j)`` or ``-0.077+2.7e-08i``; the frequency axis is given
  with ``f=`` (array) or ``f0=``/``df=``, or comes from a first real column.
* ``"real_imag"`` -- frequency, then (real, imaginary) column pairs.
* ``"mag_phase"`` -- frequency, then (magnitude, phase) pairs; phase in
  degrees (``phase_unit="deg"``) or radians.
* ``"real"`` -- frequency, then one real column per channel (coherence,
  e.g. the ``beam_fig4_coherence.csv`` that ``ematk simulate`` writes).  Such
  a file holds no FRF: read it with :func:`read_csv_coherence`
  (:func:`read_csv_frf` refuses it with a message saying so).

A first line that is not numeric is taken as the header row.  ``auto``
picks ``"real"`` when the header names carry no re/im or mag/phase marker
and each data column is one channel (one column per ``<resp>/<ref>`` label,
a name containing ``coh``, or an even column count).

DOF labels from the header
--------------------------
A column name holding a ``<response>/<reference>`` token of two DOF labels,
e.g. ``A 3Z+/1Z+ re`` or ``coherence 7X+/1Z+``, gives the DOFs of its
channel (the format ``ematk simulate`` writes).  When every channel has one
and no ``response=``/``reference=`` is passed, the responses and references
are the distinct labels in column order and the data fill the
(n_f, n_out, n_in) array; (response, reference) pairs without a column are
NaN.  Otherwise channels are labelled ``1+``, ``2+``, ... (one reference
``1+``) as before.
"""

from __future__ import annotations

import io
import os
import re
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from ..dof import DOF
from ..errors import DataError, FormatError
from ..frf import FRF
from ._errors import InputDataError, check_coherence, check_frequency_axis
from ._source import open_input

__all__ = ["read_csv_frf", "read_csv_coherence", "CSVCoherence", "format_csv_frf"]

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
        # numpy reads "1_0" as 10 (digit separators): no number of a lab file holds one
        return v, ~np.isfinite(v) | (np.char.find(arr, "_") >= 0)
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
    sample = [s for s in lines if s.strip() and not s.lstrip().startswith("#")][:5]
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
        raise FormatError(f"{str(col[i])!r} is not a complex number", path=path, line=first_line + i)
    re_part, bad_r = _floats(parts[0].fillna("0").to_numpy(dtype=str))
    im_txt = parts[1].fillna("+0").str.replace(" ", "", regex=False)
    im_txt = im_txt.where(~im_txt.isin(["+", "-"]), im_txt + "1")
    im_part, bad_i = _floats(im_txt.to_numpy(dtype=str))
    bad = bad_r | bad_i
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FormatError(f"{str(col[i])!r} is not a complex number", path=path, line=first_line + i)
    return re_part + 1j * im_part


class _Table(NamedTuple):
    path: str
    cols: list  # one str array per data column
    names: list[str]  # header names as written (stripped), [] without a header
    first_data_line: int  # one-based line number of the first data row
    complex_cols: list[bool]


def _is_header(toks: list[str]) -> bool:
    """True when the first row is a header: no field of it is a number.

    A row that mixes numbers and other text is a data row with a bad value
    (reported with its line), never a header that would silently drop the
    first frequency line.  A single field holding a digit (``(-0.07?+2j)``)
    counts as a damaged value, not as a column name.
    """
    fields = [t for t in toks if t]
    if not fields or any(_is_num(t) or _is_complex_tok(t) for t in fields):
        return False
    return len(fields) > 1 or not any(ch.isdigit() for ch in fields[0])


#: Most fields a row may hold (10,000 channels of real/imaginary pairs); wider rows are refused at once.
MAX_FIELDS = 20_001


def _check_width(lines: list[str], first: int, sep: str | None, path: str) -> None:
    """Refuse a row of more than :data:`MAX_FIELDS` fields before the table parser sees it."""
    for i in range(first, len(lines)):
        line = lines[i]
        if len(line) < MAX_FIELDS:  # each field takes at least one character
            continue
        n = line.count(sep) + 1 if sep else len(line.split())
        if n > MAX_FIELDS:
            raise FormatError(
                f"row holds {n} fields, more than the {MAX_FIELDS} a table may have "
                "(is the file a table of one row per frequency line?)",
                path=path,
                line=i + 1,
            )


def _load_table(path: str | os.PathLike, *, max_bytes: int | str | None = None) -> _Table:
    """Read a delimited text file into string columns (header row optional)."""
    src = open_input(path, max_bytes=max_bytes)  # refuse devices and oversize files before anything else
    path_s = src.path
    raw = src.read_bytes()

    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    lines = text.splitlines()
    first = next((i for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")), None)
    if first is None:
        raise FormatError("file holds no data", path=path_s)
    sep = _sniff(lines[first:])
    _check_width(lines, first, sep, path_s)
    toks = [t.strip() for t in _split(lines[first], sep)]
    header = _is_header(toks)
    names = [t.strip().strip('"') for t in toks] if header else []
    import pandas as pd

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
    cols = [frame[c].to_numpy(dtype=str) for c in frame.columns]
    complex_cols = [bool(np.any([_is_complex_tok(t) for t in c[:5]])) for c in cols]
    return _Table(path_s, cols, names, first + 1 + int(header), complex_cols)


_PAIR_MARK = re.compile(r"(?:^|[\s_(\[])(re|real|im|imag|imaginary)(?:$|[\s_)\]])", re.IGNORECASE)


def _dof_pair(name: str) -> tuple[DOF, DOF] | None:
    """``(response, reference)`` from a ``<resp>/<ref>`` token of a column name, else None."""
    for word in name.replace(",", " ").split():
        parts = word.split("/")
        if len(parts) != 2:
            continue
        try:
            return DOF.parse(parts[0]), DOF.parse(parts[1])
        except DataError:
            continue
    return None


def _guess_layout(t: _Table) -> str:
    """Layout of a table (see the module docstring)."""
    names = [n.lower() for n in t.names]
    if any(t.complex_cols):
        return "complex"
    data_names = names[1:]
    if any("phase" in n or n.startswith(("mag", "amp", "abs", "|")) for n in data_names) and not any(
        "real" in n or "imag" in n for n in data_names
    ):
        return "mag_phase"
    if data_names and any(_PAIR_MARK.search(n) for n in data_names):
        return "real_imag"
    if data_names and any("coh" in n for n in data_names):
        return "real"
    pairs = [_dof_pair(n) for n in t.names[1:]]
    if pairs and all(p is not None for p in pairs) and len(set(pairs)) == len(pairs):
        return "real"  # one distinct <resp>/<ref> label per column: one column per channel
    if len(t.cols) >= 2 and (len(t.cols) - 1) % 2:
        return "real"
    return "real_imag"


def _real_col(t: _Table, j: int) -> np.ndarray:
    c = t.cols[j]
    v, bad = _floats(c)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FormatError(
            f"column {j + 1}: {str(c[i])!r} is not a finite number", path=t.path, line=t.first_data_line + i
        )
    return v


def _freq_axis(path_s: str, n: int, f_col, f, f0, df) -> np.ndarray:
    if f is not None:
        if f_col is not None:
            raise DataError(f"{path_s}: the file has a frequency column; do not pass f")
        f_ax = np.asarray(f, dtype=float).reshape(-1)
        if f_ax.size != n:
            raise DataError(f"{path_s}: f has {f_ax.size} values but the file holds {n} lines")
        return f_ax
    if f_col is not None:
        return f_col
    if df is not None:
        return float(f0 or 0.0) + float(df) * np.arange(n)
    raise DataError(f"{path_s}: no frequency column; pass f= or f0=/df=")


def _arrange(
    data: np.ndarray, labels: list, response, reference, fill, path_s: str
) -> tuple[np.ndarray, list, list]:
    """(n_f, n_ch) channels -> (n_f, n_out, n_in) array and DOF lists.

    ``labels`` holds the ``(response, reference)`` pair of each channel's
    column name, or None.  Explicit ``response``/``reference`` win; else the
    header pairs are used when every channel has one; else ``1+``, ``2+`` ...
    """
    n_ch = data.shape[1]
    if response is None and reference is None and labels and all(p is not None for p in labels):
        resp = list(dict.fromkeys(p[0] for p in labels))
        ref = list(dict.fromkeys(p[1] for p in labels))
        if len(set(labels)) != len(labels):
            dup = next(p for p in labels if labels.count(p) > 1)
            raise FormatError(f"two columns hold the channel {dup[0]}/{dup[1]}", path=path_s)
        out = np.full((data.shape[0], len(resp), len(ref)), fill, dtype=data.dtype)
        ri = [resp.index(p[0]) for p in labels]
        fi = [ref.index(p[1]) for p in labels]
        out[:, ri, fi] = data
        return out, resp, ref
    if reference is not None and response is not None and len(_as_list(reference)) == n_ch and len(_as_list(response)) == 1:
        return data[:, None, :], _as_list(response), _as_list(reference)
    resp = _as_list(response) if response is not None else [f"{j + 1}+" for j in range(n_ch)]
    ref = _as_list(reference) if reference is not None else ["1+"]
    return data[:, :, None], resp, ref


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
    max_bytes: int | str | None = None,
) -> FRF:
    """Read an FRF from a CSV or whitespace-separated text export.

    Parameters
    ----------
    path : path-like
        The text file.
    layout : {"auto", "complex", "real_imag", "mag_phase"}
        Column layout (see the module docstring).  A file of one real column
        per channel (layout ``"real"``, e.g. coherence) raises
        :class:`FormatError` pointing to :func:`read_csv_coherence`.
    f : sequence of float, optional
        Frequency axis [Hz] for files without a frequency column.
    f0, df : float, optional
        First frequency and spacing [Hz] (alternative to ``f``).
    phase_unit : {"deg", "rad"}
        Unit of the phase columns of ``"mag_phase"`` files.
    kind : str
        FRF kind of the data (``"receptance"``, ``"mobility"``, ``"accelerance"``).
    response, reference : str or sequence of str, optional
        DOF labels.  Default: the ``<resp>/<ref>`` tokens of the header
        names when every channel has one (see the module docstring), else
        ``"1+"``-style labels numbered per channel and one reference
        ``"1+"``.  With several channels the columns are responses (one
        reference) unless ``reference`` lists several DOFs and ``response``
        one.
    scale : float
        Factor to SI units of ``kind`` (e.g. 9.80665 for data in g/N) [-].
    max_bytes : int or str, optional
        Input-size limit [bytes] (``"4G"`` accepted); default
        ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB.  Pipes and FIFOs are read whole,
        devices refused (:func:`ematk.io.open_input`).

    Returns
    -------
    FRF

    Raises
    ------
    FormatError
        The file is no table of the layout, a row is wider than
        :data:`MAX_FIELDS`, the first column is not finite or not
        increasing (the message names the file and line), or the data cannot
        form an FRF.  A negative first column is accepted: the ``frf``
        command reads time records (with a pre-trigger) through this reader.
    """
    if layout not in ("auto", "complex", "real_imag", "mag_phase"):
        raise DataError(f"unknown layout {layout!r}")
    if phase_unit not in ("deg", "rad"):
        raise DataError(f"phase_unit must be 'deg' or 'rad', got {phase_unit!r}")
    t = _load_table(path, max_bytes=max_bytes)
    path_s = t.path
    cols, complex_cols = t.cols, t.complex_cols
    if layout == "auto":
        layout = _guess_layout(t)
        if layout == "real":
            raise FormatError(
                f"the file holds one real column per channel ({len(cols) - 1} channels, e.g. coherence), "
                "not complex FRFs; read it with ematk.io.read_csv_coherence (or pass layout='real_imag' "
                "for real/imaginary column pairs)",
                path=path_s,
            )

    f_col = None
    if layout == "complex":
        if complex_cols and not complex_cols[0]:
            f_col = _real_col(t, 0)
            chans = [_parse_complex(c, path_s, t.first_data_line) for c in cols[1:]]
            chan_names = t.names[1:]
        else:
            chans = [_parse_complex(c, path_s, t.first_data_line) for c in cols]
            chan_names = t.names
        data = np.column_stack(chans)
        if not np.all(np.isfinite(data)):
            raise FormatError("non-finite complex value", path=path_s)
    else:
        if len(cols) < 3 or (len(cols) - 1) % 2:
            raise FormatError(
                f"{layout} layout needs a frequency column and column pairs, found {len(cols)} columns",
                path=path_s,
            )
        vals = [_real_col(t, j) for j in range(len(cols))]
        f_col = vals[0]
        a = np.column_stack(vals[1::2])
        b = np.column_stack(vals[2::2])
        if layout == "real_imag":
            data = a + 1j * b
        else:
            ph = np.deg2rad(b) if phase_unit == "deg" else b
            data = a * np.exp(1j * ph)
        chan_names = t.names[1::2]
        if t.names:
            for k, (na, nb) in enumerate(zip(t.names[1::2], t.names[2::2])):
                if _dof_pair(na) != _dof_pair(nb):
                    raise FormatError(
                        f"columns {2 * k + 2} and {2 * k + 3} ({na!r}, {nb!r}) name different channels",
                        path=path_s,
                    )
    n = data.shape[0]
    f_ax = _freq_axis(path_s, n, f_col, f, f0, df)
    if f_col is not None:
        check_frequency_axis(f_ax, path=path_s, first_line=t.first_data_line, allow_negative=True)
    data = data * float(scale)
    labels = [_dof_pair(nm) for nm in chan_names] if len(chan_names) == data.shape[1] else []
    data3, resp, ref = _arrange(data, labels, response, reference, np.nan + 0j, path_s)
    names = [nm.lower() for nm in t.names]
    meta: dict[str, Any] = {"source": path_s, "format": "csv", "layout": layout, "columns": names}
    try:
        return FRF(f_ax, data3, resp, ref, kind=kind, metadata=meta, units={"original": {"scale": float(scale)}})
    except DataError as exc:
        raise InputDataError(str(exc), path=path_s) from exc


class CSVCoherence(NamedTuple):
    """Real-valued channels (coherence) of a CSV file, as :func:`read_csv_coherence` returns them.

    Attributes
    ----------
    f : numpy.ndarray
        Frequency axis (n_f,) [Hz].
    coherence : numpy.ndarray
        Values (n_f, n_out, n_in) [-]; NaN for (response, reference) pairs
        without a column.
    response, reference : tuple of DOF
        DOF labels of the second and third axes.
    columns : list of str
        Header names as written ([] without a header).
    """

    f: np.ndarray
    coherence: np.ndarray
    response: tuple
    reference: tuple
    columns: list


def read_csv_coherence(
    path: str | os.PathLike,
    *,
    f: Sequence[float] | None = None,
    f0: float | None = None,
    df: float | None = None,
    response: Sequence[str] | str | None = None,
    reference: Sequence[str] | str | None = None,
    max_bytes: int | str | None = None,
) -> CSVCoherence:
    """Read a CSV of one real column per channel (layout ``"real"``), e.g. coherence.

    The first column is the frequency [Hz] unless the file holds as many
    columns as channels and ``f=`` or ``f0=``/``df=`` is given.  DOF labels
    come from the ``<resp>/<ref>`` tokens of the header (module docstring)
    or from ``response=``/``reference=`` as in :func:`read_csv_frf`.  To
    attach the result to the matching FRF: ``frf.replace(coherence=c.coherence)``
    after checking that ``c.response``/``c.reference`` equal the FRF's.

    Parameters
    ----------
    path : path-like
        The text file.
    f : sequence of float, optional
        Frequency axis [Hz] for files without a frequency column.
    f0, df : float, optional
        First frequency and spacing [Hz] (alternative to ``f``).
    response, reference : str or sequence of str, optional
        DOF labels (see :func:`read_csv_frf`).
    max_bytes : int or str, optional
        Input-size limit [bytes] (see :func:`read_csv_frf`).

    Returns
    -------
    CSVCoherence
        ``(f, coherence, response, reference, columns)``.

    Raises
    ------
    FormatError
        As :func:`read_csv_frf`; also a coherence value outside [0, 1]
        (message names the file and line).
    """
    t = _load_table(path, max_bytes=max_bytes)
    path_s = t.path
    if any(t.complex_cols):
        raise FormatError("the file holds complex values; read it with ematk.io.read_csv_frf", path=path_s)
    vals = [_real_col(t, j) for j in range(len(t.cols))]
    if f is not None or df is not None:
        f_col, chans, chan_names = None, vals, t.names
    else:
        if len(vals) < 2:
            raise FormatError("needs a frequency column and at least one data column", path=path_s)
        f_col, chans, chan_names = vals[0], vals[1:], t.names[1:]
    data = np.column_stack(chans)
    f_ax = _freq_axis(path_s, data.shape[0], f_col, f, f0, df)
    if f_col is not None:
        check_frequency_axis(f_ax, path=path_s, first_line=t.first_data_line, allow_negative=True)
    check_coherence(data, path=path_s, first_line=t.first_data_line)
    labels = [_dof_pair(nm) for nm in chan_names] if len(chan_names) == data.shape[1] else []
    data3, resp, ref = _arrange(data, labels, response, reference, np.nan, path_s)
    return CSVCoherence(
        f_ax, data3, tuple(DOF.parse(r) for r in resp), tuple(DOF.parse(r) for r in ref), list(t.names)
    )


def _as_list(x) -> list:
    return [x] if isinstance(x, str) else list(x)


def format_csv_frf(frf, values: np.ndarray, what: str) -> bytes:
    """CSV bytes that :func:`read_csv_frf` / :func:`read_csv_coherence` read back.

    Parameters
    ----------
    frf : ematk.FRF
        Gives the frequency axis [Hz] and the DOF labels.
    values : ndarray, shape (n_f, n_out, n_in)
        Complex values (an FRF, in the FRF's unit) or real ones (coherence [-]).
    what : str
        Column label prefix (``"A"``, ``"coherence"``).

    Returns
    -------
    bytes
        ASCII: a header ``f_hz, WHAT RESP/REF re, WHAT RESP/REF im, ...`` (one
        column per pair for real values), then one row per line.
    """
    cols = ["f_hz"]
    blocks = [frf.f[:, None]]
    for j, rf in enumerate(frf.reference):
        for i, rs in enumerate(frf.response):
            v = values[:, i, j]
            if np.iscomplexobj(v):
                cols += [f"{what} {rs}/{rf} re", f"{what} {rs}/{rf} im"]
                blocks.append(np.column_stack([v.real, v.imag]))
            else:
                cols.append(f"{what} {rs}/{rf}")
                blocks.append(v[:, None])
    table = np.concatenate(blocks, axis=1)
    fmt = ",".join(["%.6f"] + ["%.6e"] * (table.shape[1] - 1))
    body = "\n".join(fmt % tuple(row) for row in table.tolist())
    return (",".join(cols) + "\n" + body + "\n").encode("ascii")
