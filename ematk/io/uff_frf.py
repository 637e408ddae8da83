"""FRFs from and to universal files: gather 58 datasets into one :class:`ematk.FRF`."""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dof import DOF
from ..errors import DataError, EmatkError, FormatError
from ..frf import FRF, SI_UNITS
from ..windows import check_tau, window_metadata
from ._atomic import check_not_input
from ._errors import InputDataError, check_coherence, check_frequency_axis
from ._units import UnitParseError, kind_from_dims, parse_unit
from .uff import UFFRecord, read_uff, write_uff

__all__ = ["read_frf_uff", "write_frf_uff", "records_to_frf", "frf_to_records", "modes_to_uff55", "uff_scale",
           "modes_to_uff2414", "UFFModes", "records_to_modes", "read_modes_uff", "write_modes_uff"]

FRF_TYPE = 4
COHERENCE_TYPE = 6
# specific data type codes of records 8-11
_SPEC_DIMS = {8: (1, 0, 0), 11: (1, -1, 0), 12: (1, -2, 0), 13: (0, 0, 1), 9: (0, 0, 1)}
_KIND_SPEC = {"receptance": 8, "mobility": 11, "accelerance": 12}
_KIND_LABEL = {"receptance": "m", "mobility": "m/s", "accelerance": "m/s^2"}


#: Keys of the processing line (58 ID line 4) that ematk writes and reads back.
_PROCESSING_KEYS = ("estimator", "averages", "window", "tau_s", "rejected", "sensor_mass_kg")


def processing_line(metadata: dict) -> str:
    """Encode how an FRF was estimated as 58 ID line 4 (80 characters at most).

    ``"estimator=H1 averages=8 window=exp tau_s=0.2 rejected=2"`` from
    the metadata written by :func:`ematk.acquire.estimate_frf`: estimator,
    number of averages, the response window (with its exponential time
    constant [s], which a later fit must account for), the mass [kg] of the
    (roving) accelerometer, ``metadata["accelerometer_mass_kg"]``, as
    ``sensor_mass_kg=0.004`` (a model of the test must load each response
    point with it) and the number of rejected impacts.  Returns ``"NONE"``
    when nothing is known.

    Tokens are never cut: when all of them do not fit in 80 characters, the
    informational ones are left out first (rejected, then averages, then
    estimator); the window and the sensor mass, which change the model a
    fit needs, come first.
    """
    tokens: dict[str, str] = {}
    if metadata.get("estimator"):
        tokens["estimator"] = f"estimator={metadata['estimator']}"
    if metadata.get("averages") is not None:
        tokens["averages"] = f"averages={int(metadata['averages'])}"
    win = metadata.get("window")
    tau = win.get("exponential_tau_s") if isinstance(win, dict) else None
    if tau is not None:
        tokens["window"] = f"window=exp tau_s={float(tau):.9g}"
    elif isinstance(win, dict) and (win.get("type") or win.get("response")):
        tokens["window"] = f"window={str(win.get('type') or win['response']).split()[0]}"
    mass = metadata.get("accelerometer_mass_kg")
    if mass is not None:
        tokens["mass"] = f"sensor_mass_kg={float(mass):.6g}"
    if metadata.get("rejected_impacts") is not None:
        tokens["rejected"] = f"rejected={len(metadata['rejected_impacts'])}"
    keep: set[str] = set()
    length = -1
    for key in ("window", "mass", "estimator", "averages", "rejected"):  # priority
        if key in tokens and length + 1 + len(tokens[key]) <= 80:
            keep.add(key)
            length += 1 + len(tokens[key])
    line = " ".join(tokens[k] for k in ("estimator", "averages", "window", "mass", "rejected") if k in keep)
    return line or "NONE"


def parse_processing_line(line: str) -> dict:
    """Inverse of :func:`processing_line`: metadata entries from ``key=value`` tokens.

    Unknown tokens are ignored (ID lines are free text in files of other
    programs); a malformed number is ignored too rather than guessed.
    """
    tokens = dict(t.split("=", 1) for t in str(line).split() if "=" in t)
    out: dict[str, Any] = {}
    if not any(k in tokens for k in _PROCESSING_KEYS):
        return out
    if "estimator" in tokens:
        out["estimator"] = tokens["estimator"]
    try:
        if "averages" in tokens:
            out["averages"] = int(tokens["averages"])
    except ValueError:
        pass
    window = tokens.get("window")
    if window:
        # the canonical form of ematk.windows.window_metadata: {"type": ..., "exponential_tau_s": ...}
        tau = None
        if window in ("exp", "exponential") and "tau_s" in tokens:
            try:
                tau = check_tau(float(tokens["tau_s"]))
            except (ValueError, EmatkError):
                tau = None
        if tau is not None:
            out["window"] = window_metadata(tau)
        elif window in ("none", "exp", "exponential"):
            out["window"] = {"type": "exponential" if window != "none" else "none", "exponential_tau_s": None}
        else:
            out["window"] = {"type": window, "exponential_tau_s": None}
    try:
        if "rejected" in tokens:
            out["n_rejected_impacts"] = int(tokens["rejected"])
    except ValueError:
        pass
    try:
        if "sensor_mass_kg" in tokens:
            mass = float(tokens["sensor_mass_kg"])
            if np.isfinite(mass) and mass >= 0:
                out["accelerometer_mass_kg"] = mass
    except ValueError:
        pass
    return out


def _units_164(records: Sequence[UFFRecord]) -> dict | None:
    for r in records:
        if r.number == 164:
            return r.header
    return None


def _label_set(label: str) -> bool:
    return bool(label.strip()) and label.strip().upper() != "NONE"


def uff_scale(
    header: dict,
    units164: dict | None = None,
    *,
    strict: bool = True,
    path: str | None = None,
    record: int | None = None,
) -> tuple[str, float, dict]:
    """FRF kind and factor to SI of one dataset-58 header.

    The axis unit labels (records 9 and 10) take precedence, as the UFF
    format prescribes; without labels the specific data types and the
    dataset-164 unit factors are used.

    Parameters
    ----------
    header : dict
        A dataset-58 header as returned by :func:`ematk.io.read_uff`.
    units164 : dict, optional
        Header of the file's dataset 164 (unit factors).
    strict : bool
        A unit label that is set but unknown (``g's``, ``V``) or that is no
        FRF unit (``Pa`` over ``N``) raises :class:`FormatError` naming the
        label, file and dataset when True (default); when False it gives a
        warning naming the label and the dataset, and the specific data types
        decide (scale from dataset 164 only).
    path, record : optional
        File name and dataset index for the messages.

    Returns
    -------
    kind : str
        ``"receptance"``, ``"mobility"`` or ``"accelerance"``.
    scale : float
        Multiply the ordinate by this to get SI units of ``kind`` [-].
    original : dict
        The labels as found in the file.
    """
    num = header.get("ordinate_axis_units_lab", "") or ""
    den = header.get("orddenom_axis_units_lab", "") or ""
    original = {"ordinate": num, "denominator": den, "abscissa": header.get("abscissa_axis_units_lab", "")}
    problem = None
    if _label_set(num):
        try:
            s1, d1 = parse_unit(num)
            if _label_set(den):
                try:
                    s2, d2 = parse_unit(den)
                except UnitParseError as exc:
                    raise UnitParseError(f"denominator: {exc}") from None
            else:
                s2, d2 = 1.0, (0, 0, 0)
            dims = tuple(a - b for a, b in zip(d1, d2))
            kind = kind_from_dims(dims)
            if kind is not None:
                return kind, s1 / s2, original
            problem = f"unit label {num!r} / {den!r} is not a receptance, mobility or accelerance unit"
        except UnitParseError as exc:
            problem = f"unit label {num!r} / {den!r}: {exc}"
    if problem is not None:
        if strict:
            raise InputDataError(
                f"{problem}; the scale to SI is unknown (fix the label, pass kind= for SI data, or read "
                "with strict=False / --lenient to use the specific data types)",
                path=path,
                record=record,
            )
        where = f"{path}: dataset {record}" if path is not None else f"dataset {record}"
        warnings.warn(f"{where}: {problem}; using the specific data types instead", stacklevel=3)
    # fall back on the specific data types and the file's unit system
    dn = _SPEC_DIMS.get(header.get("ordinate_spec_data_type"))
    dd = _SPEC_DIMS.get(header.get("orddenom_spec_data_type"))
    if dn is not None and dd == (0, 0, 1):
        kind = kind_from_dims(tuple(a - b for a, b in zip(dn, dd)))
        if kind is not None:
            lf = float(units164["length"]) if units164 else 1.0
            ff = float(units164["force"]) if units164 else 1.0
            # UFF 164: SI value = file value / factor
            return kind, (1.0 / lf) / (1.0 / ff), original
    raise DataError(
        f"cannot tell the FRF kind from the units {num!r} / {den!r} "
        f"(specific data types {header.get('ordinate_spec_data_type')} / "
        f"{header.get('orddenom_spec_data_type')}); pass kind= to read_frf"
    )


def _nodes(records: Sequence[UFFRecord], units164: dict | None) -> dict[int, list[float]]:
    lf = float(units164["length"]) if units164 else 1.0
    out: dict[int, list[float]] = {}
    for r in records:
        if r.number in (15, 2411) and r.data:
            xyz = np.asarray(r.data["xyz"], dtype=float) / lf
            for n, p in zip(r.data["node"].tolist(), xyz.tolist()):
                out[int(n)] = [float(v) for v in p]
    return out


def _where(i: int, r: UFFRecord) -> int:
    """Dataset index in the file (the list position for records built in memory)."""
    return r.index if r.index is not None else i


def records_to_frf(
    records: Sequence[UFFRecord],
    *,
    kind: str | None = None,
    source: str = "<records>",
    strict: bool = True,
) -> FRF:
    """Gather the FRF (function type 4) datasets of a record list into one FRF.

    Coherence datasets (function type 6) are paired with the FRFs by
    response and reference DOF.  See :func:`read_frf_uff`; bad data (a
    negative or non-increasing frequency axis, coherence outside [0, 1], an
    unknown unit label in strict mode) raise :class:`FormatError` naming
    ``source`` and the dataset.
    """
    frfs = [(_where(i, r), r) for i, r in enumerate(records) if r.number == 58 and r.header.get("func_type") == FRF_TYPE]
    if not frfs:
        types = sorted({r.header.get("func_type") for r in records if r.number == 58})
        raise DataError(f"{source}: no FRF datasets (function type 4) found; dataset 58 function types: {types}")
    cohs = [
        (_where(i, r), r)
        for i, r in enumerate(records)
        if r.number == 58 and r.header.get("func_type") == COHERENCE_TYPE
    ]
    u164 = _units_164(records)
    x0 = frfs[0][1].x
    if x0 is None:
        raise DataError(f"{source}: records hold no data (read with headers_only=True)")
    check_frequency_axis(x0, path=source, record=frfs[0][0])
    resp: list[DOF] = []
    ref: list[DOF] = []
    entries = {}
    kinds = set()
    original = None
    for i, r in frfs:
        h = r.header
        if r.x.shape != x0.shape or not np.allclose(r.x, x0, rtol=1e-9, atol=0.0):
            raise DataError(f"{source}: dataset {i} has a different frequency axis than dataset {frfs[0][0]}")
        try:
            k, scale, orig = (
                uff_scale(h, u164, strict=strict, path=source, record=i)
                if kind is None
                else _given_kind(h, kind, u164, strict=strict, path=source, record=i)
            )
        except FormatError:
            raise
        except DataError as exc:
            raise DataError(f"{source}: dataset {i}: {exc}") from exc
        kinds.add(k)
        original = original or orig
        rd, fd = _dofs(h, source, i)
        if (rd, fd) in entries:
            raise DataError(f"{source}: datasets {entries[(rd, fd)][0]} and {i} both hold the FRF {rd}/{fd}")
        if rd not in resp:
            resp.append(rd)
        if fd not in ref:
            ref.append(fd)
        entries[(rd, fd)] = (i, np.asarray(r.y) * scale)
    if len(kinds) > 1:
        raise DataError(f"{source}: FRF datasets of different kinds {sorted(kinds)}")
    (k,) = kinds
    n_f = x0.size
    data = np.full((n_f, len(resp), len(ref)), np.nan + 1j * np.nan, dtype=complex)
    for (rd, fd), (_, y) in entries.items():
        data[:, resp.index(rd), ref.index(fd)] = y
    missing = [f"{a}/{b}" for a in resp for b in ref if (a, b) not in entries]
    coherence = None
    if cohs:
        coherence = np.full(data.shape, np.nan)
        for i, r in cohs:
            rd, fd = _dofs(r.header, source, i)
            if rd not in resp or fd not in ref:
                continue
            if r.x.shape != x0.shape or not np.allclose(r.x, x0, rtol=1e-9, atol=0.0):
                raise DataError(f"{source}: coherence dataset {i} has a different frequency axis")
            y = np.asarray(r.y)
            if np.iscomplexobj(y):
                if np.any(y.imag != 0):
                    raise DataError(f"{source}: coherence dataset {i} has non-zero imaginary parts")
                y = y.real
            check_coherence(y, path=source, record=i)
            coherence[:, resp.index(rd), ref.index(fd)] = y
    first = frfs[0][1].header
    meta: dict[str, Any] = {
        "source": source,
        "format": "uff",
        "name": first.get("id1", ""),
        "date": first.get("id3", ""),
        "id_lines": [first.get(f"id{j}", "") for j in range(1, 6)],
        "datasets": [i for i, _ in frfs],
    }
    meta.update(parse_processing_line(first.get("id4", "")))
    if missing:
        meta["missing"] = missing
    for r in records:
        if r.number == 151:
            meta["header_151"] = dict(r.header)
            meta.setdefault("name", r.header.get("model_name", ""))
    if u164:
        meta["units_164"] = dict(u164)
    nodes = _nodes(records, u164)
    if nodes:
        meta["nodes"] = nodes
    abscissa = first.get("abscissa_axis_units_lab", "")
    f = np.asarray(x0, dtype=float)
    if abscissa.strip().lower() not in ("", "none", "hz"):
        try:
            s, dims = parse_unit(abscissa)
        except UnitParseError as exc:
            raise InputDataError(
                f"abscissa unit {abscissa!r} is not a frequency", path=source, record=frfs[0][0]
            ) from exc
        if dims != (0, -1, 0):
            raise InputDataError(f"abscissa unit {abscissa!r} is not a frequency", path=source, record=frfs[0][0])
        f = f * s
    units = {
        "data": SI_UNITS[k],
        "original": original or {},
    }
    try:
        return FRF(f, data, resp, ref, kind=k, coherence=coherence, units=units, metadata=meta)
    except DataError as exc:
        raise InputDataError(str(exc), path=source, record=frfs[0][0]) from exc


def _dofs(h: dict, source: str, i: int) -> tuple[DOF, DOF]:
    try:
        return DOF.from_uff(h["rsp_node"], h["rsp_dir"]), DOF.from_uff(h["ref_node"], h["ref_dir"])
    except DataError as exc:
        raise DataError(f"{source}: dataset {i}: {exc}") from exc


def _given_kind(h: dict, kind: str, u164, **where) -> tuple[str, float, dict]:
    try:
        k, scale, orig = uff_scale(h, u164, **where)
    except FormatError:
        raise
    except DataError:
        orig = {"ordinate": h.get("ordinate_axis_units_lab", ""), "denominator": h.get("orddenom_axis_units_lab", "")}
        return kind, 1.0, orig
    if k != kind:
        raise DataError(f"kind={kind!r} given but the file's units say {k!r}")
    return k, scale, orig


def read_frf_uff(
    path: str | os.PathLike,
    *,
    kind: str | None = None,
    strict: bool = True,
    max_bytes: int | str | None = None,
) -> FRF:
    """Read the FRFs of a universal file into one :class:`ematk.FRF`.

    Parameters
    ----------
    path : path-like
        UFF file with dataset-58 FRFs (function type 4) and optionally
        coherence (function type 6), nodes (15/2411), units (164) and a
        header (151).
    kind : str, optional
        FRF kind when the file's unit labels do not tell it; data are then
        taken as SI.
    strict : bool
        See :func:`ematk.io.read_uff`; also decides whether a unit label
        that is unknown or no FRF unit is an error (True) or a warning, the
        specific data types then giving the kind (see :func:`uff_scale`).
    max_bytes : int or str, optional
        Input-size limit [bytes] (see :func:`ematk.io.read_uff`).

    Returns
    -------
    FRF
        Data in SI units (g -> 9.80665 m/s^2, mm, in, lbf converted), the
        labels of the file in ``units["original"]``; node coordinates [m] in
        ``metadata["nodes"]``.  Missing response/reference pairs are NaN and
        listed in ``metadata["missing"]``.
    """
    records = read_uff(path, strict=strict, max_bytes=max_bytes)
    return records_to_frf(records, kind=kind, source=os.fspath(path), strict=strict)


def frf_to_records(
    frf: FRF, *, precision: str = "double", date: str | None = None, time_of_day: str | None = None
) -> list[UFFRecord]:
    """UFF records (151, 164, 15, 58 FRF and coherence) of an FRF in SI units.

    Parameters
    ----------
    frf : FRF
        Data to export.
    precision : {"double", "single"}
        Ordinate precision of the 58 datasets.
    date, time_of_day : str, optional
        Dates of dataset 151 (``"14-Dec-26"``, ``"13:45:00"``); default the
        current UTC time.  Fix them to get byte-identical files.
    """
    if precision not in ("single", "double"):
        raise DataError(f"precision must be 'single' or 'double', got {precision!r}")
    recs: list[UFFRecord] = []
    meta = frf.metadata or {}
    now = time.gmtime()
    date = date or time.strftime("%d-%b-%y", now)
    clock = time_of_day or time.strftime("%H:%M:%S", now)
    name = str(meta.get("name") or "NONE")[:80] or "NONE"
    recs.append(
        UFFRecord(
            151,
            {
                "model_name": name,
                "description": "NONE",
                "db_app": "NONE",
                "date_db_created": date,
                "time_db_created": clock,
                "version_db1": "0",
                "version_db2": "0",
                "file_type": "0",
                "date_db_saved": date,
                "time_db_saved": clock,
                "program": "ematk",
                "date_file_written": date,
                "time_file_written": clock,
            },
        )
    )
    recs.append(
        UFFRecord(
            164,
            {
                "units_code": 1,
                "units_description": "SI",
                "temp_mode": 2,
                "length": 1.0,
                "force": 1.0,
                "temp": 1.0,
                "temp_offset": 273.15,
            },
        )
    )
    nodes = meta.get("nodes") or {}
    if nodes:
        ids = sorted(int(k) for k in nodes)
        xyz = np.array([nodes[k] if k in nodes else nodes[str(k)] for k in ids], dtype=float).reshape(-1, 3)
        recs.append(UFFRecord(15, {}, data={"node": np.array(ids, dtype=np.int64), "xyz": xyz}))
    t_complex = 6 if precision == "double" else 5
    t_real = 4 if precision == "double" else 2
    base = {
        "id1": name,
        "id3": str(meta.get("date") or "NONE")[:80] or "NONE",
        "id4": processing_line(meta),
        "abscissa_spec_data_type": 18,
        "abscissa_axis_lab": "Frequency",
        "abscissa_axis_units_lab": "Hz",
    }
    spec = _KIND_SPEC[frf.kind]
    for j, fd in enumerate(frf.reference):
        for i, rd in enumerate(frf.response):
            y = frf.data[:, i, j]
            if np.all(np.isnan(y)):
                continue  # missing pair
            h = dict(base)
            h.update(
                id2=f"FRF {rd}/{fd}",
                func_type=FRF_TYPE,
                rsp_node=rd.node,
                rsp_dir=rd.uff_code,
                ref_node=fd.node,
                ref_dir=fd.uff_code,
                ord_data_type=t_complex,
                ordinate_spec_data_type=spec,
                ordinate_axis_lab=frf.kind.capitalize(),
                ordinate_axis_units_lab=_KIND_LABEL[frf.kind],
                orddenom_spec_data_type=13,
                orddenom_axis_lab="Force",
                orddenom_axis_units_lab="N",
            )
            recs.append(UFFRecord(58, h, x=np.array(frf.f), y=np.array(y)))
            if frf.coherence is not None and not np.all(np.isnan(frf.coherence[:, i, j])):
                hc = dict(base)
                hc.update(
                    id2=f"Coherence {rd}/{fd}",
                    func_type=COHERENCE_TYPE,
                    rsp_node=rd.node,
                    rsp_dir=rd.uff_code,
                    ref_node=fd.node,
                    ref_dir=fd.uff_code,
                    ord_data_type=t_real,
                    ordinate_axis_lab="Coherence",
                    ordinate_axis_units_lab="NONE",
                )
                recs.append(UFFRecord(58, hc, x=np.array(frf.f), y=np.array(frf.coherence[:, i, j])))
    return recs


def write_frf_uff(
    path: str | os.PathLike,
    frf: FRF,
    *,
    binary: bool = False,
    precision: str = "double",
    inputs: Sequence[str | os.PathLike] = (),
    overwrite: bool = True,
    date: str | None = None,
    time_of_day: str | None = None,
) -> None:
    """Write an FRF (and its coherence, nodes, units, header) as a universal file.

    Parameters
    ----------
    path : path-like
        Output file (written atomically).
    frf : FRF
        Data to write, SI units.
    binary : bool
        Dataset 58b (binary, little endian) instead of ASCII 58.
    precision : {"double", "single"}
        Ordinate precision (E20.12 / 8-byte or E13.5 / 4-byte).
    inputs : sequence of path-like
        Files the FRF was read from; writing onto one of them raises
        :class:`DataError`.
    overwrite : bool
        If False, an existing ``path`` raises :class:`DataError`.
    date, time_of_day : str, optional
        Dates written to dataset 151 (see :func:`frf_to_records`).
    """
    check_not_input(path, inputs)
    src = (frf.metadata or {}).get("source")
    if isinstance(src, str) and os.path.exists(src):
        check_not_input(path, [src])
    recs = frf_to_records(frf, precision=precision, date=date, time_of_day=time_of_day)
    write_uff(path, recs, binary=binary, overwrite=overwrite)


def modes_to_uff55(
    f_hz: Sequence[float],
    eta: Sequence[float],
    shapes: Any,
    dofs: Sequence[str | DOF],
    *,
    name: str = "NONE",
) -> list[UFFRecord]:
    """Dataset-55 records (complex modes, one per mode) for a modal table.

    Parameters
    ----------
    f_hz : sequence of float
        Natural frequencies f_r [Hz].
    eta : sequence of float
        Loss factors eta_r [-] (lambda_r^2 = omega_r^2 (1 + i eta_r)).
    shapes : array_like, shape (n_dof, n_modes)
        Complex (or real) mode shape coefficients at ``dofs``.
    dofs : sequence of str or DOF
        DOF of each row of ``shapes``; the direction decides the column of
        the 3 translational values per node (scalar DOFs go to X).
    name : str
        ID line 1 of each dataset.

    Returns
    -------
    list of UFFRecord
        One dataset 55 per mode, analysis type 3 (complex eigenvalue), data
        at 3 DOF per node; the eigenvalue field holds
        ``s_r = i omega_r sqrt(1 + i eta_r)`` written as (Re, Im) [rad/s]
        with the e^{+i omega t} convention.
    """
    f_hz = np.asarray(f_hz, dtype=float).reshape(-1)
    eta = np.asarray(eta, dtype=float).reshape(-1)
    shapes = np.asarray(shapes, dtype=complex)
    if shapes.ndim == 1:
        shapes = shapes[:, None]
    dl = [DOF.parse(d) for d in dofs]
    if shapes.shape != (len(dl), f_hz.size) or eta.size != f_hz.size:
        raise DataError(
            f"shapes must be (n_dof={len(dl)}, n_modes={f_hz.size}) and eta (n_modes,), "
            f"got {shapes.shape} and {eta.shape}"
        )
    nodes = sorted({d.node for d in dl})
    col = {"": 0, "X": 0, "Y": 1, "Z": 2}
    recs = []
    for m in range(f_hz.size):
        vals = np.zeros((len(nodes), 3), dtype=complex)
        for r, d in enumerate(dl):
            if d.direction not in col:
                raise DataError(f"dataset 55 export handles translational DOFs only, got {d}")
            vals[nodes.index(d.node), col[d.direction]] = d.sign * shapes[r, m]
        omega = 2 * np.pi * f_hz[m]
        s = 1j * omega * np.sqrt(1 + 1j * eta[m])
        h = {
            "id1": name,
            "id2": f"mode {m + 1}",
            "id3": f"f = {f_hz[m]:.6g} Hz, eta = {eta[m]:.6g}",
            "id4": "NONE",
            "id5": "NONE",
            "model_type": 1,
            "analysis_type": 3,
            "data_ch": 2,
            "spec_data_type": 8,
            "load_case": 0,
            "mode_n": m + 1,
            "eig": complex(s),
            "modal_a": 0j,
            "modal_b": 0j,
        }
        recs.append(UFFRecord(55, h, data={"node": np.array(nodes, dtype=np.int64), "values": vals}))
    return recs


def _modes_arrays(f_hz, eta, shapes, dofs) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[DOF]]:
    f_hz = np.asarray(f_hz, dtype=float).reshape(-1)
    eta = np.asarray(eta, dtype=float).reshape(-1)
    shapes = np.asarray(shapes, dtype=complex)
    if shapes.ndim == 1:
        shapes = shapes[:, None]
    dl = [DOF.parse(d) for d in dofs]
    if shapes.shape != (len(dl), f_hz.size) or eta.size != f_hz.size:
        raise DataError(
            f"shapes must be (n_dof={len(dl)}, n_modes={f_hz.size}) and eta (n_modes,), "
            f"got {shapes.shape} and {eta.shape}"
        )
    if not (np.all(np.isfinite(f_hz)) and np.all(f_hz > 0) and np.all(np.isfinite(eta))):
        raise DataError("mode export needs finite frequencies > 0 Hz and finite loss factors")
    if not np.all(np.isfinite(shapes)):
        raise DataError("mode export needs finite mode shape values")
    return f_hz, eta, shapes, dl


def modes_to_uff2414(
    f_hz: Sequence[float],
    eta: Sequence[float],
    shapes: Any,
    dofs: Sequence[str | DOF],
    *,
    name: str = "NONE",
    n_components: int | None = None,
    complex_modes: bool = True,
) -> list[UFFRecord]:
    """Dataset-2414 records (analysis data at nodes, one per mode) for a modal table.

    The layout is pyuff's (:func:`pyuff.prepare_2414`, record names of the
    UFF 2414 specification): dataset location 1 (data at nodes), model type 1
    (structural), result type 8 (displacement), data characteristic 2
    (3 DOF translation, X Y Z) or 3 (6 DOF, X Y Z RX RY RZ).

    Parameters
    ----------
    f_hz : sequence of float
        Natural frequencies f_r [Hz].
    eta : sequence of float
        Loss factors eta_r [-] (``lambda_r^2 = omega_r^2 (1 + i eta_r)``).
    shapes : array_like, shape (n_dof, n_modes)
        Complex (or real) mode shape coefficients at ``dofs``; a DOF's sign
        (``3Z-``) flips its value into the global +Z component.
    dofs : sequence of str or DOF
        DOF of each row of ``shapes``.  Scalar DOFs go to X.
    name : str
        ID line 1 (model identification).
    n_components : {3, 6}, optional
        Values per node; default 6 when a rotational DOF is present, else 3.
    complex_modes : bool
        True (default): analysis type 3 (complex eigenvalue, first order),
        complex data (data type 5); record 13 holds the eigenvalue
        ``s_r = i omega_r sqrt(1 + i eta_r)`` [rad/s] (Re < 0 for a damped
        mode, e^{+i omega t}).  False: analysis type 2 (normal mode), real
        data (data type 2): each shape rotated by the phase of its largest
        value and its real part written.  Both fill record 12 with the
        frequency [Hz], the viscous damping ratio ``zeta_r`` and the
        hysteretic damping (loss factor ``eta_r``); the modal mass and modal
        A/B fields are 0 (the scaling of the shapes is not known here).

    Returns
    -------
    list of UFFRecord
        One 2414 record per mode, node labels sorted.
    """
    f_hz, eta, shapes, dl = _modes_arrays(f_hz, eta, shapes, dofs)
    rot = any(d.direction.startswith("R") for d in dl)
    nc = (6 if rot else 3) if n_components is None else int(n_components)
    if nc not in (3, 6):
        raise DataError(f"n_components must be 3 or 6, got {n_components!r}")
    if rot and nc == 3:
        raise DataError("rotational DOFs need n_components=6")
    col = {"": 0, "X": 0, "Y": 1, "Z": 2, "RX": 3, "RY": 4, "RZ": 5}
    nodes = sorted({d.node for d in dl})
    row_of = {n: i for i, n in enumerate(nodes)}
    recs = []
    for m in range(f_hz.size):
        vals = np.zeros((len(nodes), nc), dtype=complex)
        for r, d in enumerate(dl):
            vals[row_of[d.node], col[d.direction]] = d.sign * shapes[r, m]
        omega_p = 2 * np.pi * f_hz[m] * np.sqrt(1 + 1j * eta[m])
        zeta = float(omega_p.imag / abs(omega_p))
        s = 1j * omega_p
        if not complex_modes:
            flat = vals.reshape(-1)
            k = int(np.argmax(np.abs(flat)))
            phase = flat[k] / abs(flat[k]) if flat[k] != 0 else 1.0
            vals = (vals / phase).real
        h = {
            "analysis_dataset_label": m + 1,
            "analysis_dataset_name": f"mode {m + 1} f = {f_hz[m]:.6g} Hz eta = {eta[m]:.6g}",
            "dataset_location": 1,
            "id1": name,
            "id2": "ematk modal identification",
            "id3": f"mode {m + 1}",
            "id4": "NONE",
            "id5": f"MODE {m + 1:10d} FREQUENCY {f_hz[m]:13.5E}",
            "model_type": 1,
            "analysis_type": 3 if complex_modes else 2,
            "data_characteristic": 2 if nc == 3 else 3,
            "result_type": 8,
            "data_type": 5 if complex_modes else 2,
            "number_of_data_values_for_the_data_component": nc,
            "design_set_id": 1, "iteration_number": 0, "solution_set_id": 1, "boundary_condition": 0,
            "load_set": 1, "mode_number": m + 1, "time_step_number": 0, "frequency_number": 0,
            "creation_option": 0, "number_retained": 0,
            "time": 0.0, "frequency": float(f_hz[m]), "eigenvalue": 0.0 if complex_modes else float(
                (2 * np.pi * f_hz[m]) ** 2), "modal_mass": 0.0,
            "viscous_damping": zeta, "hysteretic_damping": float(eta[m]),
            "complex_eigenvalue": complex(s) if complex_modes else 0j, "modal_a": 0j, "modal_b": 0j,
        }
        recs.append(UFFRecord(2414, h, data={"node": np.array(nodes, dtype=np.int64), "values": vals}))
    return recs


@dataclass
class UFFModes:
    """Mode shapes read from UFF 55 or 2414 datasets.

    Attributes
    ----------
    f_hz : ndarray, shape (n_modes,)
        Natural frequencies [Hz].
    eta : ndarray, shape (n_modes,)
        Loss factors [-] (NaN when the file does not tell).
    shapes : ndarray of complex, shape (n_dof, n_modes)
        Shape values at ``dofs`` (one row per node and non-zero direction).
    dofs : list of str
        DOF labels (``"3Z+"``) of the rows.
    dataset : int
        55 or 2414.
    """

    f_hz: Any
    eta: Any
    shapes: Any
    dofs: list
    dataset: int


def _lambda2_from_header(number: int, h: dict) -> tuple[float, float]:
    """(f [Hz], eta) of one 55 / 2414 mode header.

    The frequency and hysteretic-damping fields (7 digits as ematk writes
    them) when set; else the complex eigenvalue ``s = i omega_p`` (types 3
    and 7); else the viscous damping ratio converted to a loss factor.
    """
    at = int(h.get("analysis_type", 0))
    eig = h.get("eig") if number == 55 else h.get("complex_eigenvalue")
    f_e = eta_e = np.nan
    if at in (3, 7) and eig is not None and complex(eig) != 0:
        lam2 = (-1j * complex(eig)) ** 2  # s = i omega_p, lambda^2 = omega_p^2
        if lam2.real > 0:
            f_e, eta_e = float(np.sqrt(lam2.real) / (2 * np.pi)), float(lam2.imag / lam2.real)
    f = h.get("f_hz") if number == 55 else h.get("frequency")
    eta = h.get("modal_damp_his") if number == 55 else h.get("hysteretic_damping")
    zeta = h.get("modal_damp_vis") if number == 55 else h.get("viscous_damping")
    f = float(f) if f is not None and float(f) > 0 else f_e
    if eta is not None and float(eta) != 0.0:
        eta = float(eta)
    elif np.isfinite(eta_e):
        eta = eta_e
    elif zeta:
        z = float(zeta)  # omega_p = omega_n (-i... ): eta = 2 z sqrt(1 - z^2) / (1 - 2 z^2)
        eta = 2 * z * np.sqrt(1 - z * z) / (1 - 2 * z * z) if 0 <= z < np.sqrt(0.5) else np.nan
    else:
        eta = 0.0 if eta is not None else np.nan
    return float(f), float(eta)


def records_to_modes(records: Sequence[UFFRecord], *, source: str = "<records>") -> UFFModes:
    """The modes of the 2414 (analysis types 2, 3, 5, 7, data at nodes) or else 55 records of a file.

    Frequency and loss factor come from the complex eigenvalue (types 3 and
    7, ``s_r = i omega_r sqrt(1 + i eta_r)``), else from the frequency and
    the hysteretic (or viscous) damping fields.  Every direction that is
    non-zero in some mode becomes a DOF row ``<node><X|Y|Z|RX|RY|RZ>+``.
    """
    modes = [r for r in records if r.number == 2414 and r.header.get("dataset_location") == 1
             and r.header.get("analysis_type") in (2, 3, 5, 7) and r.data]
    number = 2414
    if not modes:
        modes = [r for r in records if r.number == 55 and r.data]
        number = 55
    if not modes:
        raise DataError(f"{source}: no mode shapes (dataset 2414 at nodes or dataset 55)")
    names = ("X", "Y", "Z", "RX", "RY", "RZ")
    nodes = sorted({int(n) for r in modes for n in np.asarray(r.data["node"]).tolist()})
    row = {n: i for i, n in enumerate(nodes)}
    big = np.zeros((len(nodes), 6, len(modes)), dtype=complex)
    f, eta = [], []
    for m, r in enumerate(modes):
        v = np.asarray(r.data["values"])
        v = v.reshape(v.shape[0], -1)
        nc = min(v.shape[1], 6)
        idx = [row[int(n)] for n in np.asarray(r.data["node"]).tolist()]
        big[idx, :nc, m] = v[:, :nc]
        fm, em = _lambda2_from_header(number, r.header)
        f.append(fm)
        eta.append(em)
    used = np.any(big != 0, axis=2)
    keep = np.argwhere(used)
    dofs = [f"{nodes[i]}{names[c]}+" for i, c in keep.tolist()]
    shapes = big[keep[:, 0], keep[:, 1], :] if keep.size else np.zeros((0, len(modes)), complex)
    return UFFModes(np.array(f, float), np.array(eta, float), shapes, dofs, number)


def read_modes_uff(path: str | os.PathLike, *, strict: bool = True,
                   max_bytes: int | str | None = None) -> UFFModes:
    """Mode shapes of a universal file (2414 or 55), see :func:`records_to_modes`."""
    return records_to_modes(read_uff(path, strict=strict, max_bytes=max_bytes), source=os.fspath(path))


def write_modes_uff(
    path: str | os.PathLike,
    f_hz: Sequence[float],
    eta: Sequence[float],
    shapes: Any,
    dofs: Sequence[str | DOF],
    *,
    dataset: int = 2414,
    geometry: Any = None,
    inputs: Sequence[str | os.PathLike] = (),
    name: str = "NONE",
    overwrite: bool = True,
) -> None:
    """Write identified modes as a universal file: dataset 2414 (default) or 55, atomically.

    Parameters
    ----------
    path : path-like
        Output file; never one of ``inputs`` (:func:`check_not_input`).
    f_hz, eta, shapes, dofs
        As :func:`modes_to_uff2414`.
    dataset : {2414, 55}
        2414 (:func:`modes_to_uff2414`, complex modes) or 55
        (:func:`modes_to_uff55`).
    geometry : ematk.io.Geometry or dict, optional
        Nodes written first as dataset 2411 (coordinates [m]; a
        ``{node: [x, y, z]}`` dict is accepted, e.g. ``FRF.metadata["nodes"]``),
        and with a :class:`~ematk.io.Geometry` its lines as 2412 rod
        elements, so that other tools draw the shapes on it.
    inputs : sequence of path-like
        Files the modes came from.
    name : str
        ID line 1.
    overwrite : bool
        If False, an existing ``path`` raises :class:`DataError`.
    """
    check_not_input(path, inputs)
    if int(dataset) == 2414:
        recs = modes_to_uff2414(f_hz, eta, shapes, dofs, name=name)
    elif int(dataset) == 55:
        _modes_arrays(f_hz, eta, shapes, dofs)
        recs = modes_to_uff55(f_hz, eta, shapes, dofs, name=name)
    else:
        raise DataError(f"modes can be written as dataset 55 or 2414, got {dataset!r}")
    recs = _geometry_records(geometry) + recs
    write_uff(path, recs, overwrite=overwrite)


def _geometry_records(geometry: Any) -> list[UFFRecord]:
    if geometry is None:
        return []
    if isinstance(geometry, dict):
        if not geometry:
            return []
        items = sorted((int(k), v) for k, v in geometry.items())
        node = np.array([k for k, _ in items], dtype=np.int64)
        xyz = np.array([list(map(float, v)) for _, v in items], dtype=float).reshape(-1, 3)
        lines = np.zeros((0, 2), dtype=np.int64)
    else:
        node, xyz, lines = geometry.node, geometry.xyz, geometry.lines
    recs = [UFFRecord(2411, {}, data={"node": np.asarray(node, np.int64), "xyz": np.asarray(xyz, float)})]
    if len(lines):
        m = len(lines)
        recs.append(UFFRecord(2412, {}, data={
            "element": np.arange(1, m + 1, dtype=np.int64), "fe_descriptor": np.full(m, 11, np.int64),
            "connectivity": np.asarray(lines, np.int64).reshape(-1), "offsets": np.arange(0, 2 * m + 1, 2),
            "n_nodes": np.full(m, 2, np.int64), "beam": np.zeros((m, 3), np.int64)}))
    return recs
