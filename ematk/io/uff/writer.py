"""Writing universal files: :func:`format_uff` and :func:`write_uff` (atomic)."""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ...errors import DataError
from .._atomic import atomic_write
from .datasets import _55_NAMES
from .records import _AXES, _ORD_TYPES, SUPPORTED_DATASETS, UFFRecord

__all__ = ["format_uff", "write_uff", "WRITE_DATASETS"]

#: Datasets ematk writes: every read-write dataset and the elements (2412) and analysis results (2414).
WRITE_DATASETS = (*SUPPORTED_DATASETS, 2412, 2414)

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
    elif n == 2412:
        out += _encode_2412_lines(d)
    elif n == 2414:
        out += _encode_2414_lines(h, d)
    else:
        raise DataError(f"writing UFF dataset {n} is not supported (supported: {WRITE_DATASETS})")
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


def _encode_2412_lines(d: dict) -> list[str]:
    """Dataset 2412 (elements) from the container of :mod:`ematk.io.uff.fe_datasets`."""
    from .fe_datasets import BEAM_DESCRIPTORS

    missing = [k for k in ("element", "fe_descriptor", "connectivity", "offsets") if k not in d]
    if missing:
        raise DataError(f"dataset 2412 record lacks {missing} (see ematk.io.uff.fe_datasets)")
    label = np.asarray(d["element"], dtype=np.int64).reshape(-1)
    m = label.size
    desc = np.asarray(d["fe_descriptor"], dtype=np.int64).reshape(-1)
    conn = np.asarray(d["connectivity"], dtype=np.int64).reshape(-1)
    off = np.asarray(d["offsets"], dtype=np.int64).reshape(-1)
    if desc.size != m or off.size != m + 1 or off[0] != 0 or off[-1] != conn.size or np.any(np.diff(off) < 1):
        raise DataError("dataset 2412: element, fe_descriptor and offsets (n_elements + 1, from 0 to the "
                        "connectivity length, increasing) do not agree")
    zeros = np.zeros(m, dtype=np.int64)
    phys = np.asarray(d.get("phys_table", zeros + 1), dtype=np.int64).reshape(-1)
    mat = np.asarray(d.get("mat_table", zeros + 1), dtype=np.int64).reshape(-1)
    color = np.asarray(d.get("color", zeros + 7), dtype=np.int64).reshape(-1)
    beam = np.asarray(d.get("beam", np.zeros((m, 3), dtype=np.int64)), dtype=np.int64).reshape(m, 3)
    out = []
    for k in range(m):
        nodes = conn[off[k]:off[k + 1]]
        out.append("".join(_i(v, 10, "dataset 2412 record 1")
                           for v in (label[k], desc[k], phys[k], mat[k], color[k], nodes.size)))
        if int(desc[k]) in BEAM_DESCRIPTORS:
            out.append("".join(_i(max(int(v), 0), 10, "dataset 2412 beam record") for v in beam[k]))
        for s in range(0, nodes.size, 8):
            out.append("".join(_i(v, 10, "dataset 2412 node label") for v in nodes[s:s + 8]))
    return out


_2414_INT_KEYS = ("design_set_id", "iteration_number", "solution_set_id", "boundary_condition", "load_set",
                  "mode_number", "time_step_number", "frequency_number", "creation_option", "number_retained")
_2414_REAL_KEYS = ("time", "frequency", "eigenvalue", "modal_mass", "viscous_damping", "hysteretic_damping")


def _encode_2414_lines(h: dict, d: dict) -> list[str]:
    """Dataset 2414 (analysis data) at nodes (location 1) or on elements (2, 3).

    ``header`` as :mod:`ematk.io.uff.fe_datasets` reads it; records 10-13
    come from ``int_values`` / ``real_values`` when given, else (analysis
    types 2, 3, 5, 7) from the named fields (``mode_number``, ``frequency``
    [Hz], ``viscous_damping``, ``hysteretic_damping``, the complex
    ``complex_eigenvalue``, ``modal_a``, ``modal_b`` ...).  Reals are written
    in 13 columns (``E13.6`` where it fits, as dataset 55), 6 to a line.
    """
    loc = int(h.get("dataset_location", 1))
    need = ("node", "values") if loc == 1 else ("element", "values", "offsets")
    missing = [k for k in need if k not in d]
    if missing:
        raise DataError(f"dataset 2414 record lacks {missing} (see ematk.io.uff.fe_datasets)")
    values = np.asarray(d["values"])
    cplx = np.iscomplexobj(values)
    dtype = int(h.get("data_type", 5 if cplx else 2))
    if dtype not in (1, 2, 4, 5, 6) or (dtype in (5, 6)) != cplx:
        raise DataError(f"dataset 2414: data type {dtype} does not fit {'complex' if cplx else 'real'} values")
    if loc == 1:
        if values.ndim == 1:
            values = values[:, None]
        nv = values.shape[1]
    else:
        nv = int(h.get("number_of_data_values_for_the_data_component", 1))
    ints = h.get("int_values")
    if ints is None:
        ints = [int(h.get(k, 0)) for k in _2414_INT_KEYS]
    reals = h.get("real_values")
    if reals is None:
        reals = [float(h.get(k, 0.0)) for k in _2414_REAL_KEYS]
        for key in ("complex_eigenvalue", "modal_a", "modal_b"):
            c = complex(h.get(key, 0.0))
            reals += [c.real, c.imag]
    ints = list(ints) + [0] * max(0, 10 - len(ints))
    reals = list(reals) + [0.0] * max(0, 12 - len(reals))
    data_char = int(h.get("data_characteristic", {1: 1, 3: 2, 6: 3}.get(nv, 0)))
    out = [
        _i(h.get("analysis_dataset_label", 1), 10, "dataset 2414 record 1"),
        _fmt_text(h.get("analysis_dataset_name", "NONE"), 80, "analysis_dataset_name").rstrip() or "NONE",
        _i(loc, 10, "dataset 2414 record 3"),
    ]
    out += [_fmt_text(h.get(f"id{i}", "NONE"), 80, f"id{i}").rstrip() or "NONE" for i in range(1, 6)]
    out.append("".join(_i(v, 10, "dataset 2414 record 9") for v in (
        h.get("model_type", 1), h.get("analysis_type", 0), data_char, h.get("result_type", 8), dtype, nv)))
    out.append("".join(_i(v, 10, "dataset 2414 record 10") for v in ints[:8]))
    out.append("".join(_i(v, 10, "dataset 2414 record 11") for v in ints[8:10]))
    out.append("".join(_e13s(v) for v in reals[:6]))
    out.append("".join(_e13s(v) for v in reals[6:12]))

    def rows(vals) -> list[str]:
        flat = np.ascontiguousarray(vals, dtype=complex).view(float) if cplx else np.asarray(vals, float)
        if dtype == 1:
            return ["".join(_i(v, 10, "dataset 2414 value") for v in flat[s:s + 8]) for s in range(0, flat.size, 8)]
        return ["".join(_e13s(v) for v in flat[s:s + 6]) for s in range(0, flat.size, 6)]

    if loc == 1:
        nodes = np.asarray(d["node"], dtype=np.int64).reshape(-1)
        if values.shape[0] != nodes.size:
            raise DataError("dataset 2414: values must have one row per node")
        for k in range(nodes.size):
            out.append(_i(nodes[k], 10, "dataset 2414 node"))
            out += rows(values[k])
        return out
    if loc not in (2, 3):
        raise DataError(f"dataset 2414: writing dataset location {loc} is not supported (1, 2 or 3)")
    elems = np.asarray(d["element"], dtype=np.int64).reshape(-1)
    off = np.asarray(d["offsets"], dtype=np.int64).reshape(-1)
    flat_vals = values.reshape(-1)
    if off.size != elems.size + 1 or off[-1] != flat_vals.size:
        raise DataError("dataset 2414: element values and offsets do not agree")
    for k in range(elems.size):
        n = int(off[k + 1] - off[k])
        if loc == 2:
            out.append(_i(elems[k], 10, "element") + _i(n, 10, "NDVAL"))
            out += rows(flat_vals[off[k]:off[k + 1]])
        else:
            iexp = int(np.asarray(d["iexp"])[k])
            nn, nvl = int(np.asarray(d["n_nodes"])[k]), int(np.asarray(d["n_values_per_node"])[k])
            out.append("".join(_i(v, 10, "dataset 2414 record 14") for v in (elems[k], iexp, nn, nvl)))
            seg = flat_vals[off[k]:off[k + 1]]
            for s in range(0, seg.size, max(nvl, 1)):
                out += rows(seg[s:s + nvl])
    return out


def _e13s(v: float) -> str:
    """A real in 13 columns that always starts with a blank (readers that split on blanks read it).

    ``E13.6`` (7 significant digits) for values >= 0, ``E13.5`` for negative ones.
    """
    v = float(v)
    if np.isfinite(v) and v >= 0:
        s = f"{v:13.6E}"
        if len(s) == 13:
            return s
    return _e(v, 13, 5)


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


