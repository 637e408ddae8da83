"""UFF datasets of finite-element and test-setup models: 2412, 2414, 2467, 2400 and 1858.

Each parser takes the body lines of one dataset (bytes, without the
delimiters) and an error function that names file, dataset and line, and
returns ``(header, data)`` for a :class:`~ematk.io.UFFRecord`.

Containers
----------
2412 -- elements (``data``):
    ``element`` element labels (n_elements,); ``fe_descriptor``,
    ``phys_table``, ``mat_table``, ``color``, ``n_nodes`` (n_elements,);
    ``connectivity`` node labels of all elements, concatenated, and
    ``offsets`` (n_elements + 1,): the nodes of element k are
    ``connectivity[offsets[k]:offsets[k + 1]]``; ``beam`` (n_elements, 3)
    orientation node, fore-end and aft-end cross sections of beam elements
    (descriptors 11, 21-24), -1 for the other elements.
2414 -- analysis results, e.g. mode shapes (``header``: ``analysis_dataset_label``,
    ``analysis_dataset_name``, ``dataset_location`` (1 nodes, 2 elements,
    3 nodes on elements), ``id1`` .. ``id5``, ``model_type``,
    ``analysis_type``, ``data_characteristic``, ``result_type``,
    ``data_type`` (1 integer, 2/4 real, 5/6 complex),
    ``number_of_data_values_for_the_data_component``, ``int_values``
    (records 10-11), ``real_values`` (records 12-13) and for the modal and
    frequency-response analysis types (2, 3, 5, 7) the named fields
    ``mode_number``, ``frequency`` [Hz], ``eigenvalue``, ``modal_mass``,
    ``viscous_damping``, ``hysteretic_damping`` and the complex
    ``complex_eigenvalue``, ``modal_a``, ``modal_b``).  ``data`` for data at
    nodes: ``node`` (n_nodes,), ``values`` (n_nodes, n_values) real or
    complex; on elements: ``element``, ``n_values`` (n_elements,),
    ``values`` concatenated and ``offsets``; at nodes on elements:
    ``element``, ``iexp``, ``n_nodes``, ``n_values_per_node`` (n_elements,),
    ``values`` concatenated and ``offsets``.
2467 -- groups (``data``): ``group`` numbers (n_groups,), ``name`` (list of
    str), ``active_sets`` (n_groups, 6) constraint, restraint, load, DOF,
    temperature and contact set numbers, ``n_entities`` (n_groups,) and the
    entities of all groups concatenated: ``entity_type``, ``entity_tag``,
    ``entity_node_leaf``, ``entity_component`` with ``offsets``
    (n_groups + 1,).
2400 -- model header (``header``): ``model_uid``, ``entity_type``,
    ``entity_subtype``, ``version_number``, ``entity_name``,
    ``part_number``, ``status_mask`` (32 ints), ``date``, ``time``,
    ``idm_version_id``, ``idm_item_id``, ``primary_parent_uid``,
    ``optimization_switches``.
1858 -- qualifiers of the dataset 58 that follows (``header``, pyuff's
    names): ``record_num``, ``octave_format``, ``measurement_run``,
    ``weighting_type``, ``window_type``, ``amplitude_units``,
    ``normalization_method``, ``abscissa_data_type_qualifier``,
    ``ordinate_numerator_data_type_qualifier``,
    ``ordinate_denominator_data_type_qualifier``,
    ``z_axis_data_type_qualifier``, ``sampling_type``, ``z_rpm_value``,
    ``z_time_value``, ``z_order_value``, ``num_of_samples``,
    ``user_value_1`` .. ``user_value_4``,
    ``exponential_window_damping_factor``, ``response_direction``,
    ``reference_direction``.

Dataset 2414 "data at points" (location 5) is skipped with a warning.
"""

from __future__ import annotations

import numpy as np

from .._fields import cut, decode_line, to_float, to_int

__all__ = ["FE_DATASETS", "BEAM_DESCRIPTORS"]

#: Datasets this module reads.
FE_DATASETS = (1858, 2400, 2412, 2414, 2467)
#: Element descriptors with the extra beam record (rod, linear / tapered / curved / parabolic beam).
BEAM_DESCRIPTORS = frozenset({11, 21, 22, 23, 24})

_MAX_NODES_PER_ELEMENT = 10_000
_MAX_VALUES = 1_000_000


class SkipDataset(Exception):
    """Raised by a parser for a dataset variant it does not read (the reader skips it with a warning)."""


def _text(lines, i: int) -> str:
    return decode_line(lines[i]).rstrip()


def _ints(text: str, width: int, n: int | None, what: str, err, li: int) -> list[int]:
    """Integers of a ``nI<width>`` record: fixed fields, or whitespace-separated tokens.

    ``n`` is the count the record must hold (None: as many as present).
    """
    s = text.rstrip()
    k = n if n is not None else -(-len(s) // width)
    fields = cut(s, [width] * k)
    if all(f.strip() for f in fields) and not s[k * width :].strip() and "_" not in s:
        try:
            return [int(f) for f in fields]
        except ValueError:
            pass
    tokens = s.split()
    if n is not None and len(tokens) != n:
        err(f"{what}: {len(tokens)} integers where {n} are expected", li)
    return [to_int(t, what, err, li) for t in tokens]


def _reals(text: str, what: str, err, li: int) -> list[float]:
    """Reals of an ``E13.5`` / ``E20.12`` / free-format line (D exponents accepted, finite only)."""
    s = text.rstrip()
    tokens = s.split()
    if any("_" in t for t in tokens):
        err(f"{what}: {next(t for t in tokens if '_' in t)!r} is not a number", li)
    try:
        vals = [float(t.replace("D", "E").replace("d", "e")) for t in tokens]
    except ValueError:
        return _fixed_reals(s, what, err, li)
    bad = [t for t, v in zip(tokens, vals) if not np.isfinite(v)]
    if bad:
        err(f"{what}: non-finite value {bad[0]!r}", li)
    return vals


def _fixed_reals(s: str, what: str, err, li: int) -> list[float]:
    for width in (13, 20, 25, 15):
        if s and len(s) % width == 0:
            fields = cut(s, [width] * (len(s) // width))
            if all(f.strip() for f in fields):
                return [to_float(f, what, err, li) for f in fields]
    tokens = s.split()
    return [to_float(t, what, err, li) for t in tokens]  # names the bad token


def _body(lines) -> list[bytes]:
    body = list(lines)
    while body and not body[-1].strip():
        body.pop()
    return body


# ---------------------------------------------------------------- 2412
def _parse_2412(lines, err) -> tuple[dict, dict]:
    lines = _body(lines)
    label, desc, phys, mat, color, n_nodes, beams, conn, offsets = [], [], [], [], [], [], [], [], [0]
    i = 0
    while i < len(lines):
        r1 = _ints(decode_line(lines[i]), 10, 6, "record 1", err, i)
        nn = r1[5]
        if not 1 <= nn <= _MAX_NODES_PER_ELEMENT:
            err(f"element {r1[0]}: {nn} nodes (1..{_MAX_NODES_PER_ELEMENT} allowed)", i)
        i += 1
        if r1[1] in BEAM_DESCRIPTORS:
            if i >= len(lines):
                err(f"element {r1[0]}: the beam record 2 is missing", i - 1)
            beams.append(_ints(decode_line(lines[i]), 10, 3, "beam record 2", err, i))
            i += 1
        else:
            beams.append([-1, -1, -1])
        nodes: list[int] = []
        while len(nodes) < nn:
            if i >= len(lines):
                err(f"element {r1[0]}: the data end after {len(nodes)} of its {nn} node labels", len(lines) - 1)
            k = min(8, nn - len(nodes))
            nodes += _ints(decode_line(lines[i]), 10, k, f"element {r1[0]} node labels", err, i)
            i += 1
        label.append(r1[0])
        desc.append(r1[1])
        phys.append(r1[2])
        mat.append(r1[3])
        color.append(r1[4])
        n_nodes.append(nn)
        conn += nodes
        offsets.append(len(conn))
    i64 = np.int64
    data = {
        "element": np.array(label, dtype=i64),
        "fe_descriptor": np.array(desc, dtype=i64),
        "phys_table": np.array(phys, dtype=i64),
        "mat_table": np.array(mat, dtype=i64),
        "color": np.array(color, dtype=i64),
        "n_nodes": np.array(n_nodes, dtype=i64),
        "connectivity": np.array(conn, dtype=i64),
        "offsets": np.array(offsets, dtype=i64),
        "beam": np.array(beams, dtype=i64).reshape(-1, 3),
    }
    return {}, data


# ---------------------------------------------------------------- 2414
_MODAL_TYPES = (2, 3, 5, 7)


def _values(lines, i: int, count: int, what: str, err) -> tuple[list[float], int]:
    """``count`` reals from ``lines[i:]`` (as many lines as they take); returns them and the next line."""
    vals: list[float] = []
    while len(vals) < count:
        if i >= len(lines):
            err(f"{what}: the data end after {len(vals)} of {count} values", len(lines) - 1)
        vals += _reals(decode_line(lines[i]), what, err, i)
        i += 1
    if len(vals) != count:
        err(f"{what}: {len(vals)} values where {count} are expected", i - 1)
    return vals, i


def _parse_2414(lines, err) -> tuple[dict, dict]:
    lines = _body(lines)
    if len(lines) < 13:
        err(f"dataset 2414 header has {len(lines)} lines, 13 expected", max(len(lines) - 1, 0))
    h: dict = {"analysis_dataset_label": _ints(_text(lines, 0), 10, 1, "record 1", err, 0)[0]}
    h["analysis_dataset_name"] = _text(lines, 1)
    h["dataset_location"] = _ints(_text(lines, 2), 10, 1, "record 3", err, 2)[0]
    for k in range(5):
        h[f"id{k + 1}"] = _text(lines, 3 + k)
    r9 = _ints(_text(lines, 8), 10, 6, "record 9", err, 8)
    keys = ("model_type", "analysis_type", "data_characteristic", "result_type", "data_type",
            "number_of_data_values_for_the_data_component")
    h.update(zip(keys, r9))
    ints = _ints(_text(lines, 9), 10, None, "record 10", err, 9) + _ints(_text(lines, 10), 10, None, "record 11",
                                                                         err, 10)
    reals = _reals(_text(lines, 11), "record 12", err, 11) + _reals(_text(lines, 12), "record 13", err, 12)
    h["int_values"], h["real_values"] = ints, reals
    if h["analysis_type"] in _MODAL_TYPES and len(ints) >= 8 and len(reals) >= 12:
        h["mode_number"] = ints[5]
        h["time_step_number"], h["frequency_number"] = ints[6], ints[7]
        h.update(zip(("time", "frequency", "eigenvalue", "modal_mass", "viscous_damping", "hysteretic_damping"),
                     reals[:6]))
        h["complex_eigenvalue"] = complex(reals[6], reals[7])
        h["modal_a"] = complex(reals[8], reals[9])
        h["modal_b"] = complex(reals[10], reals[11])
    dtype = h["data_type"]
    if dtype not in (1, 2, 4, 5, 6):
        err(f"record 9 data type {dtype} is not 1, 2, 4, 5 or 6", 8)
    cplx = dtype in (5, 6)
    per = 2 if cplx else 1
    loc = h["dataset_location"]
    i = 13
    if loc == 1:
        nv = h["number_of_data_values_for_the_data_component"]
        if not 1 <= nv <= 1000:
            err(f"record 9: {nv} data values per node (1..1000 allowed)", 8)
        nodes, rows = [], []
        while i < len(lines):
            node = _ints(_text(lines, i), 10, None, "record 14", err, i)
            if len(node) < 1:
                err("record 14: node number missing", i)
            vals, i = _values(lines, i + 1, nv * per, f"node {node[0]} values", err)
            nodes.append(node[0])
            rows.append(vals)
        v = np.array(rows, dtype=float).reshape(len(nodes), nv * per)
        values = np.ascontiguousarray(v).view(np.complex128) if cplx else v
        return h, {"node": np.array(nodes, dtype=np.int64), "values": values}
    if loc in (2, 3):
        elems, counts, flat, offsets = [], [], [], [0]
        extra: dict[str, list[int]] = {"iexp": [], "n_nodes": [], "n_values_per_node": []}
        while i < len(lines):
            if loc == 2:
                r14 = _ints(_text(lines, i), 10, 2, "record 14", err, i)
                n = r14[1]
            else:
                r14 = _ints(_text(lines, i), 10, 4, "record 14", err, i)
                if r14[1] not in (1, 2):
                    err(f"record 14: data expansion code {r14[1]} is not 1 or 2", i)
                n = r14[3] * (r14[2] if r14[1] == 1 else 1)
                extra["iexp"].append(r14[1])
                extra["n_nodes"].append(r14[2])
                extra["n_values_per_node"].append(r14[3])
            if not 0 <= n <= _MAX_VALUES:
                err(f"record 14: {n} data values (0..{_MAX_VALUES} allowed)", i)
            vals, i = _values(lines, i + 1, n * per, f"element {r14[0]} values", err)
            elems.append(r14[0])
            counts.append(n)
            flat += vals
            offsets.append(offsets[-1] + n)
        v = np.array(flat, dtype=float)
        values = v.view(np.complex128) if cplx else v
        data = {"element": np.array(elems, dtype=np.int64), "values": values,
                "offsets": np.array(offsets, dtype=np.int64)}
        if loc == 2:
            data["n_values"] = np.array(counts, dtype=np.int64)
        else:
            data.update({k: np.array(x, dtype=np.int64) for k, x in extra.items()})
        return h, data
    raise SkipDataset(f"dataset location {loc} (data at points) is not supported" if loc == 5
                      else f"dataset location {loc} is not 1, 2, 3 or 5")


# ---------------------------------------------------------------- 2467
def _parse_2467(lines, err) -> tuple[dict, dict]:
    lines = _body(lines)
    groups, names, sets, counts, offsets = [], [], [], [], [0]
    ent: list[list[int]] = [[], [], [], []]
    i = 0
    while i < len(lines):
        r1 = _ints(_text(lines, i), 10, 8, "record 1", err, i)
        n = r1[7]
        if not 0 <= n <= _MAX_VALUES:
            err(f"group {r1[0]}: {n} entities (0..{_MAX_VALUES} allowed)", i)
        if i + 1 >= len(lines):
            err(f"group {r1[0]}: the group name (record 2) is missing", i)
        names.append(_text(lines, i + 1).strip())
        i += 2
        vals: list[int] = []
        while len(vals) < 4 * n:
            if i >= len(lines):
                err(f"group {r1[0]}: the data end after {len(vals) // 4} of its {n} entities", len(lines) - 1)
            k = min(8, 4 * n - len(vals))
            vals += _ints(_text(lines, i), 10, k, f"group {r1[0]} entities", err, i)
            i += 1
        for c in range(4):
            ent[c] += vals[c::4]
        groups.append(r1[0])
        sets.append(r1[1:7])
        counts.append(n)
        offsets.append(offsets[-1] + n)
    i64 = np.int64
    return {}, {
        "group": np.array(groups, dtype=i64),
        "name": names,
        "active_sets": np.array(sets, dtype=i64).reshape(-1, 6),
        "n_entities": np.array(counts, dtype=i64),
        "entity_type": np.array(ent[0], dtype=i64),
        "entity_tag": np.array(ent[1], dtype=i64),
        "entity_node_leaf": np.array(ent[2], dtype=i64),
        "entity_component": np.array(ent[3], dtype=i64),
        "offsets": np.array(offsets, dtype=i64),
    }


# ---------------------------------------------------------------- 2400
def _parse_2400(lines, err) -> tuple[dict, dict]:
    lines = _body(lines)
    if len(lines) < 6:
        err(f"dataset 2400 has {len(lines)} lines, 6 expected", max(len(lines) - 1, 0))
    f = cut(_text(lines, 0), [12, 6, 6, 12])
    h: dict = {k: to_int(v, f"record 1 {k}", err, 0) if v.strip() else 0
               for k, v in zip(("model_uid", "entity_type", "entity_subtype", "version_number"), f)}
    h["entity_name"] = _text(lines, 1)
    h["part_number"] = _text(lines, 2)
    mask = cut(_text(lines, 3), [2] * 32)
    h["status_mask"] = [to_int(m, "record 4 status mask", err, 3) if m.strip() else 0 for m in mask]
    f = cut(_text(lines, 4), [10, 10, 12, 12, 12])
    h["date"], h["time"] = f[0].strip(), f[1].strip()
    for k, v in zip(("idm_version_id", "idm_item_id", "primary_parent_uid"), f[2:]):
        h[k] = to_int(v, f"record 5 {k}", err, 4) if v.strip() else 0
    s = _text(lines, 5)
    h["optimization_switches"] = to_int(s[:12], "record 6", err, 5) if s[:12].strip() else 0
    if len(lines) > 6:
        err("dataset 2400 has extra lines after record 6", 6)
    return h, {}


# ---------------------------------------------------------------- 1858
def _parse_1858(lines, err) -> tuple[dict, dict]:
    lines = _body(lines)
    if len(lines) < 6:
        err(f"dataset 1858 has {len(lines)} lines, at least 6 expected", max(len(lines) - 1, 0))
    h: dict = {}
    r1 = _ints(_text(lines, 0), 12, None, "record 1", err, 0)
    if len(r1) < 3:
        err("record 1 holds fewer than 3 integers", 0)
    h.update(zip(("record_num", "octave_format", "measurement_run"), r1[:3]))
    r2 = _ints(_text(lines, 1), 6, None, "record 2", err, 1)
    if len(r2) < 9:
        err("record 2 holds fewer than 9 integers", 1)
    h.update(zip(("weighting_type", "window_type", "amplitude_units", "normalization_method",
                  "abscissa_data_type_qualifier", "ordinate_numerator_data_type_qualifier",
                  "ordinate_denominator_data_type_qualifier", "z_axis_data_type_qualifier", "sampling_type"),
                 r2[:9]))
    r3 = _reals(_text(lines, 2), "record 3", err, 2)
    r4 = _reals(_text(lines, 3), "record 4", err, 3)
    if len(r3) < 4 or len(r4) < 5:
        err("records 3 and 4 need 4 and 5 reals", 2 if len(r3) < 4 else 3)
    h.update(zip(("z_rpm_value", "z_time_value", "z_order_value", "num_of_samples"), r3[:4]))
    h.update(zip(("user_value_1", "user_value_2", "user_value_3", "user_value_4",
                  "exponential_window_damping_factor"), r4[:5]))
    r6 = _text(lines, 5)
    h["response_direction"] = r6[0:4].strip()
    h["reference_direction"] = r6[6:10].strip()
    return h, {}


PARSERS = {1858: _parse_1858, 2400: _parse_2400, 2412: _parse_2412, 2414: _parse_2414, 2467: _parse_2467}
