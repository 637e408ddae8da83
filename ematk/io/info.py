"""Summaries of lab files (what ``ematk info`` prints)."""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np

from ..dof import DOF
from ..errors import DataError, FormatError
from ..frf import FRF
from ._source import Input, open_input
from .formats import file_format
from .mat import read_mat_frf
from .store import load_store
from .text import _guess_layout, _is_complex_tok, _load_table, read_csv_coherence, read_csv_frf
from .uff import FUNCTION_TYPES, UFFRecord, UFFSkipWarning, read_uff

__all__ = ["describe_file", "describe_records"]

_DATASET_NAMES = {
    15: "nodes",
    2411: "nodes",
    18: "coordinate_systems",
    2420: "coordinate_systems",
    82: "trace_lines",
    151: "header",
    164: "units",
    55: "nodal_data",
    2412: "elements",
    2414: "results",
    2467: "groups",
    2400: "model_header",
    1858: "qualifiers",
}


def _y_unit(h: dict) -> str:
    num = (h.get("ordinate_axis_units_lab") or "").strip()
    den = (h.get("orddenom_axis_units_lab") or "").strip()
    num = "" if num.upper() == "NONE" else num
    den = "" if den.upper() == "NONE" else den
    if den:
        return f"{num or '1'}/{den}"
    return num


def _dof(node: int, code: int) -> str | None:
    """DOF label, or None for the "unused" node numbers (< 0) some writers put."""
    if node < 0:
        return None
    return str(DOF.from_uff(node, code))


def _dataset_entry(rec: UFFRecord) -> dict[str, Any]:
    if rec.number == 58:
        h = rec.header
        n = int(h["num_pts"])
        if rec.x is not None and rec.x.size:
            x_min, x_max = float(np.min(rec.x)), float(np.max(rec.x))
        else:
            x_min = float(h["abscissa_min"])
            x_max = x_min + (n - 1) * float(h["abscissa_inc"])
        x_unit = (h.get("abscissa_axis_units_lab") or "").strip()
        return {
            "number": 58,
            "function": FUNCTION_TYPES.get(h["func_type"], f"type {h['func_type']}"),
            "response": _dof(h["rsp_node"], h["rsp_dir"]),
            "reference": _dof(h["ref_node"], h["ref_dir"]),
            "n": n,
            "x_min": x_min,
            "x_max": x_max,
            "x_unit": "" if x_unit.upper() == "NONE" else x_unit,
            "y_unit": _y_unit(h),
        }
    d = rec.data or {}
    if rec.number in (15, 2411, 55):
        n = int(np.asarray(d.get("node", [])).size)
    elif rec.number == 18:
        n = int(np.asarray(d.get("cs_num", [])).size)
    elif rec.number == 2420:
        n = int(np.asarray(d.get("cs_label", [])).size)
    elif rec.number == 82:
        n = int(np.asarray(d.get("nodes", [])).size)
    elif rec.number == 2412:
        n = int(np.asarray(d.get("element", [])).size)
    elif rec.number == 2414:
        n = int(np.asarray(d.get("node", d.get("element", []))).size)
    elif rec.number == 2467:
        n = int(np.asarray(d.get("group", [])).size)
    else:
        n = 1
    return {
        "number": rec.number,
        "function": _DATASET_NAMES.get(rec.number, "other"),
        "response": None,
        "reference": None,
        "n": n,
        "x_min": None,
        "x_max": None,
        "x_unit": None,
        "y_unit": None,
    }


def describe_records(records: list[UFFRecord]) -> list[dict[str, Any]]:
    """One summary dict per record (keys of ``ematk info --json``)."""
    return [_dataset_entry(r) for r in records]


def _describe_frf(frf, number: int | None, x_unit: str = "Hz") -> list[dict[str, Any]]:
    out = []
    for j, fd in enumerate(frf.reference):
        for i, rd in enumerate(frf.response):
            if np.all(np.isnan(frf.data[:, i, j])):
                continue
            out.append(
                {
                    "number": number,
                    "function": "frf",
                    "response": str(rd),
                    "reference": str(fd),
                    "n": int(frf.n_f),
                    "x_min": float(frf.f[0]),
                    "x_max": float(frf.f[-1]),
                    "x_unit": x_unit,
                    "y_unit": frf.units.get("data", ""),
                }
            )
    return out


def _describe_real(c) -> list[dict[str, Any]]:
    """Entries of a :class:`ematk.io.CSVCoherence` (one per channel with data)."""
    out = []
    for j, fd in enumerate(c.reference):
        for i, rd in enumerate(c.response):
            if np.all(np.isnan(c.coherence[:, i, j])):
                continue
            out.append(
                {
                    "number": None,
                    "function": "coherence",
                    "response": str(rd),
                    "reference": str(fd),
                    "n": int(c.f.size),
                    "x_min": float(c.f[0]),
                    "x_max": float(c.f[-1]),
                    "x_unit": "Hz",
                    "y_unit": "",
                }
            )
    return out


def describe_file(
    path: str | os.PathLike, *, strict: bool = True, max_bytes: int | str | None = None
) -> dict[str, Any]:
    """Summary of every dataset of a lab file.

    Parameters
    ----------
    path : path-like
        UFF, CSV/text, MAT or HDF5 store file; a pipe or FIFO is read once
        and whole (``ematk info <(cat file.uff)``), devices are refused.
    strict : bool
        UFF only: see :func:`ematk.io.read_uff` (False accepts point and
        byte counts that disagree with the data, with a warning).
    max_bytes : int or str, optional
        Input-size limit [bytes] (``"4G"`` accepted); default
        ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB.

    Returns
    -------
    dict
        ``{"file": str, "datasets": [{"number", "function",
        "response", "reference", "n", "x_min", "x_max", "x_unit",
        "y_unit"}, ...], "skipped": [{"index", "number", "reason"}, ...]}``.
        ``skipped`` lists every UFF dataset that was not read (its index in
        the file, its number and why); it is empty for the other formats.
        For UFF files only the headers are decoded unless an uneven abscissa
        needs the data for its range.
    """
    p = os.fspath(path)
    if not os.path.exists(p):
        raise DataError(f"{p}: no such file")
    src = open_input(p, max_bytes=max_bytes)
    fmt = file_format(src)
    skipped: list[dict[str, Any]] = []
    if fmt == "uff":
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            recs = read_uff(src, headers_only=True, strict=strict)
            if not strict or any(r.number == 58 and r.header.get("abscissa_spacing") == 0 for r in recs):
                caught.clear()
                recs = read_uff(src, strict=strict)  # the actual point counts / abscissa range need the data
        for w in caught:  # hand them on (ematk info prints them as notes), once each
            if isinstance(w.message, UFFSkipWarning):
                skipped.append({"index": w.message.index, "number": w.message.number, "reason": w.message.reason})
            warnings.warn(w.message, stacklevel=2)
        datasets = describe_records(recs)
    elif fmt == "text":
        if _guess_layout(_load_table(src)) == "real":  # one real column per channel (coherence)
            datasets = _describe_real(read_csv_coherence(src))
        elif _needs_axis(src):  # bare complex values: the abscissa is the line index
            datasets = _describe_frf(read_csv_frf(src, f0=0.0, df=1.0), None, x_unit="line")
        else:
            datasets = _describe_frf(read_csv_frf(src), None)
    elif fmt == "mat":
        datasets = _describe_frf(read_mat_frf(src), None)
    else:
        if src.is_stream:
            raise FormatError("an HDF5 store cannot be read from a pipe; save it to a file first", path=p)
        datasets = []
        for _name, obj in load_store(p).items():
            if isinstance(obj, FRF):
                datasets += _describe_frf(obj, None)
            else:
                datasets.append(
                    {
                        "number": None,
                        "function": type(obj).__name__,
                        "response": None,
                        "reference": None,
                        "n": None,
                        "x_min": None,
                        "x_max": None,
                        "x_unit": None,
                        "y_unit": None,
                    }
                )
    return {"file": p, "datasets": datasets, "skipped": skipped}


def _needs_axis(src: Input) -> bool:
    """True for a text file of bare complex values (no frequency column)."""
    text = src.head(1 << 20).decode("utf-8", errors="replace")
    for line in text.splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            toks = line.replace(",", " ").replace(";", " ").split()
            return len(toks) >= 1 and _is_complex_tok(toks[0])
    return False
