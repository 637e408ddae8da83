"""UFF datasets other than 58: 55 (data at nodes), 15 / 2411 (nodes), 18 / 2420
(coordinate systems), 82 (trace lines), 151 (header) and 164 (units).

Each parser takes the body lines of one dataset (bytes, without the
delimiters) and an error function that names file, dataset and line.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._fields import cut, decode_line, to_float, to_int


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


