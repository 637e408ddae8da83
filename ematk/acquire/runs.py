"""Time files to runs of impacts, and every run to one averaged FRF.

How records are recognised (the rules ``ematk frf --help`` prints):

* **Force channel**: a time record whose ordinate specific data type is 13
  (excitation force), or whose ordinate unit label is a force (N, kN, lbf
  ...), or whose ordinate axis label contains "force".  Every other time
  record is a response.
* **Runs**: records with the same ``load_case_id`` (record 6) belong to one
  run; all-zero load cases put every record in one run.
* **Impacts**: within a run, a force record and the response records with
  the same ``ver_num`` form one impact; without sequence numbers, the k-th
  force record pairs with the k-th record of each response DOF, in file order.
* **Sample rate** = 1 / abscissa increment; a negative abscissa start is the pre-trigger.
* **Units**: ordinate labels are converted to SI; the FRF kind follows the response unit.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["records_to_runs", "csv_to_runs", "nodes_from_records", "estimate_runs", "frf_output_records"]

_FORCE_LABELS = {"n", "kn", "mn", "lbf", "lb", "kgf", "newton"}


def _unit(label: str) -> tuple[float, tuple[int, int, int]] | None:
    from ..io import UnitParseError, parse_unit

    try:
        return parse_unit(label)
    except UnitParseError:
        return None


def _is_force(h: dict) -> bool:
    if h.get("ordinate_spec_data_type") == 13:
        return True
    lab = str(h.get("ordinate_axis_units_lab") or "").strip()
    u = _unit(lab)
    if u is not None and u[1] == (0, 0, 1):
        return True
    if lab.lower() in _FORCE_LABELS:
        return True
    return "force" in str(h.get("ordinate_axis_lab") or "").lower()


_RESPONSE_KINDS = {(1, -2, 0): "accelerance", (1, -1, 0): "mobility", (1, 0, 0): "receptance"}


def _force_scale(h: dict, source: str, index: int) -> float:
    """SI scale of a force record's unit label: 1 without a label, an error for a label that is no force."""
    from ..io import resolve_unit_label

    lab = str(h.get("ordinate_axis_units_lab") or "").strip()
    if not lab or lab.upper() == "NONE":
        return 1.0
    res = resolve_unit_label(lab, {(0, 0, 1)}, path=source, record=index, what="force unit label")
    return 1.0 if res is None else float(res[0])


def _response_kind(h: dict, source: str, index: int) -> tuple[str, float]:
    lab = str(h.get("ordinate_axis_units_lab") or "").strip()
    kinds = _RESPONSE_KINDS
    if lab and lab.upper() != "NONE":
        # a label that is set must be a known response unit (``g's``, ``V``: an error naming it, not scale 1)
        from ..io import resolve_unit_label

        res = resolve_unit_label(lab, set(kinds), path=source, record=index, what="response unit label")
        if res is not None:
            return kinds[res[1]], float(res[0])
    spec = {12: "accelerance", 11: "mobility", 8: "receptance"}.get(h.get("ordinate_spec_data_type"))
    if spec is not None:
        return spec, 1.0
    raise DataError(
        f"{source}: dataset {index}: cannot tell what the response record measures "
        f"(unit label {lab!r}, specific data type {h.get('ordinate_spec_data_type')})"
    )


def _n_points(r: Any) -> int:
    if r.y is not None:
        return int(np.asarray(r.y).size)
    return int(r.header.get("num_pts") or 0)


def records_to_runs(records: Sequence[Any], source: str = "<records>") -> list[dict]:
    """Group the time records of a UFF file into runs of impacts.

    Parameters
    ----------
    records : sequence of ematk.io.UFFRecord
        As returned by :func:`ematk.io.read_uff`.
    source : str
        File name for messages.

    Returns
    -------
    list of dict
        Per run: ``reference`` (DOF label), ``responses`` (DOF labels),
        ``force`` (n_impacts, n) [N], ``response`` (n_impacts, n_resp, n)
        [SI], ``fs`` [Hz], ``pre_trigger`` [s] or None, ``kind``,
        ``load_case``.
    """
    from ..dof import DOF

    times = [(i, r) for i, r in enumerate(records) if r.number == 58 and r.header.get("func_type") == 1]
    if not times:
        kinds = sorted({r.header.get("func_type") for r in records if r.number == 58})
        raise DataError(f"{source}: no time records (dataset 58, function type 1); function types found: {kinds}")
    runs: OrderedDict[int, list] = OrderedDict()
    for i, r in times:
        runs.setdefault(int(r.header.get("load_case_id") or 0), []).append((i, r))
    out = []
    for lc, recs in runs.items():
        forces = [(i, r) for i, r in recs if _is_force(r.header)]
        resps = [(i, r) for i, r in recs if not _is_force(r.header)]
        if not forces:
            raise DataError(f"{source}: run (load case {lc}) has no force record (see `ematk frf --help` for the rule)")
        if not resps:
            raise DataError(f"{source}: run (load case {lc}) has no response record")
        ref_dofs = {DOF.from_uff(int(r.header["rsp_node"]), int(r.header["rsp_dir"])) for _, r in forces}
        if len(ref_dofs) != 1:
            raise DataError(f"{source}: run (load case {lc}) has force records at several DOFs {sorted(map(str, ref_dofs))}")
        ref = next(iter(ref_dofs))
        resp_dofs: OrderedDict[DOF, list] = OrderedDict()
        for i, r in resps:
            resp_dofs.setdefault(DOF.from_uff(int(r.header["rsp_node"]), int(r.header["rsp_dir"])), []).append((i, r))
        seq = [int(r.header.get("ver_num") or 0) for _, r in forces]
        use_seq = all(s > 0 for s in seq) and len(set(seq)) == len(seq)
        if use_seq:
            order = sorted(seq)
            f_by = {int(r.header["ver_num"]): (i, r) for i, r in forces}
            r_by = {d: {int(r.header.get("ver_num") or 0): (i, r) for i, r in lst} for d, lst in resp_dofs.items()}
            for d, mp in r_by.items():
                missing = [s for s in order if s not in mp]
                if missing:
                    raise DataError(f"{source}: run (load case {lc}): response {d} lacks impacts {missing}")
            pairs = [(f_by[s], [r_by[d][s] for d in resp_dofs]) for s in order]
        else:
            counts = {d: len(v) for d, v in resp_dofs.items()}
            if any(c != len(forces) for c in counts.values()):
                raise DataError(
                    f"{source}: run (load case {lc}): {len(forces)} force records but response counts {counts}"
                )
            pairs = [(forces[k], [resp_dofs[d][k] for d in resp_dofs]) for k in range(len(forces))]
        n = _n_points(forces[0][1])
        inc = float(forces[0][1].header.get("abscissa_inc") or 0.0)
        amin = float(forces[0][1].header.get("abscissa_min") or 0.0)
        f_rec, x_rec = [], []
        kind = None
        for (fi, fr), rl in pairs:
            for i, r in [(fi, fr), *rl]:
                h = r.header
                if _n_points(r) != n or not np.isclose(float(h.get("abscissa_inc") or 0.0), inc, rtol=1e-9):
                    raise DataError(f"{source}: dataset {i}: record length or sample interval differs within the run")
                if r.y is None:
                    raise DataError(f"{source}: dataset {i}: no data values")
            f_rec.append(np.asarray(fr.y, dtype=float) * _force_scale(fr.header, source, fi))
            row = []
            for i, r in rl:
                k, scale = _response_kind(r.header, source, i)
                if kind is None:
                    kind = k
                elif k != kind:
                    raise DataError(f"{source}: dataset {i}: responses of mixed kinds ({kind}, {k})")
                row.append(np.asarray(r.y, dtype=float) * scale)
            x_rec.append(row)
        if not inc > 0:
            raise DataError(f"{source}: run (load case {lc}): time records need an even abscissa with increment > 0")
        out.append(
            {
                "load_case": lc,
                "reference": str(ref),
                "responses": [str(d) for d in resp_dofs],
                "force": np.array(f_rec),
                "response": np.array(x_rec),
                "fs": 1.0 / inc,
                "pre_trigger": -amin if amin < 0 else None,
                "kind": kind,
                "accelerometer_mass_kg": _sensor_mass([r for _, rl in pairs for r in rl], source, lc),
            }
        )
    return out


def _sensor_mass(records: list, source: str, lc) -> float | None:
    """Accelerometer mass [kg] from the response records' ID line 4 (``sensor_mass_kg=``), if given.

    The token is the one :func:`ematk.io.uff_frf.processing_line` writes; records of one run must
    agree (one accelerometer per run), otherwise the run is ambiguous and rejected.
    """
    from ..io.uff_frf import parse_processing_line

    masses = {parse_processing_line(str(r.header.get("id4", ""))).get("accelerometer_mass_kg") for _, r in records}
    masses.discard(None)
    if len(masses) > 1:
        raise DataError(f"{source}: run (load case {lc}): response records give different sensor masses {sorted(masses)}")
    return masses.pop() if masses else None


def csv_to_runs(path: str, *, reference: str = "1Z+", response: str = "2Z+") -> list[dict]:
    """One run from a CSV time file: ``t [s]``, then (force [N], acceleration [m/s^2]) column pairs.

    One column pair per impact, SI units, a header row is optional.  The
    file is read by :func:`ematk.io.read_csv_frf` (its "real_imag" pair
    parser: the time column plays the frequency column, force + i
    response the complex value), so no other code opens it.

    Parameters
    ----------
    path : str
        CSV file.
    reference, response : str
        DOF labels of the force and the response.
    """
    from ..io import read_csv_frf

    tab = read_csv_frf(path, layout="real_imag")
    t = np.asarray(tab.f, dtype=float)
    z = np.asarray(tab.data[:, :, 0])
    if t.size < 8:
        raise DataError(f"{path}: a time file needs at least 8 samples, found {t.size}")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0):
        raise DataError(f"{path}: the time column is not evenly spaced")
    return [
        {
            "load_case": 1,
            "reference": reference,
            "responses": [response],
            "force": np.ascontiguousarray(z.real.T),
            "response": np.ascontiguousarray(z.imag.T)[:, None, :],
            "fs": 1.0 / float(dt[0]),
            "pre_trigger": -float(t[0]) if t[0] < 0 else None,
            "kind": "accelerance",
        }
    ]


def nodes_from_records(records: Sequence[Any]) -> dict:
    """``{node: [x, y, z]}`` [m] from datasets 15/2411 (scaled by dataset 164)."""
    lf = 1.0
    for r in records:
        if r.number == 164:
            lf = float(r.header.get("length", 1.0) or 1.0)
    nodes = {}
    for r in records:
        if r.number in (15, 2411) and r.data:
            for nd, p in zip(np.asarray(r.data["node"]).tolist(), np.asarray(r.data["xyz"], dtype=float).tolist()):
                nodes[int(nd)] = [float(v) / lf for v in p]
    return nodes


def estimate_runs(runs: list[dict], *, tau: float | None, estimator: str, f_max: float | None,
                  pre_trigger: float | None, reject: bool = True, gates=None) -> tuple[Any, list]:
    """Run :func:`ematk.acquire.estimate_frf` on every run and assemble one FRF.

    Parameters
    ----------
    f_max : float or None
        Highest line [Hz]; None: ``fs / 2.56``.

    Returns
    -------
    frf : ematk.FRF
        ``(n_f, n_out, 1)`` for a roving accelerometer (one reference) or
        ``(n_f, 1, n_in)`` for a roving hammer (one response).
    results : list of ematk.acquire.AcquisitionResult
    """
    from ..frf import FRF
    from .estimate import estimate_frf

    results = []
    for run in runs:
        pt = run["pre_trigger"] if run["pre_trigger"] is not None else pre_trigger
        fm = run["fs"] / 2.56 if f_max is None else f_max
        results.append(
            estimate_frf(run["force"], run["response"], run["fs"], pre_trigger=pt, estimator=estimator,
                         tau=tau, f_max=fm, reject=reject, gates=gates, response_dofs=run["responses"],
                         reference_dof=run["reference"], kind=run["kind"])
        )
    f0 = results[0].frf.f
    for r in results[1:]:
        if r.frf.f.shape != f0.shape or not np.allclose(r.frf.f, f0):
            raise DataError("runs have different frequency lines (sample rate or record length differ)")
    refs = {str(r.frf.reference[0]) for r in results}
    run_meta = [
        {"load_case": run["load_case"], "reference": run["reference"], "responses": run["responses"],
         "averages": r.n_averages, "impacts": len(r.checks),
         "rejected_impacts": r.frf.metadata["rejected_impacts"]}
        for run, r in zip(runs, results)
    ]
    meta = dict(results[0].frf.metadata)
    # one number per file (the smallest count of any run), per-run details under "runs"
    meta["averages"] = int(min(r.n_averages for r in results))
    meta["averages_per_run"] = [r.n_averages for r in results]
    meta["impacts"] = int(sum(len(r.checks) for r in results))
    meta["rejected_impacts"] = [
        dict(d, run=m["load_case"], dof=m["responses"][0] if len(refs) == 1 else m["reference"])
        for m in run_meta
        for d in m["rejected_impacts"]
    ]
    meta["runs"] = run_meta
    masses = {run.get("accelerometer_mass_kg") for run in runs}
    if len(masses) == 1 and None not in masses:
        meta["accelerometer_mass_kg"] = masses.pop()  # the same roving accelerometer in every run
    if len(refs) == 1:
        data = np.concatenate([r.frf.data for r in results], axis=1)
        coh = np.concatenate([r.frf.coherence for r in results], axis=1)
        resp = [d for r in results for d in r.frf.response]
        ref = [results[0].frf.reference[0]]
    else:
        resps = {str(d) for r in results for d in r.frf.response}
        if len(resps) != 1:
            raise DataError(
                "runs differ in both reference and response DOFs; expected a roving accelerometer "
                "(one force DOF) or a roving hammer (one response DOF)"
            )
        data = np.concatenate([r.frf.data for r in results], axis=2)
        coh = np.concatenate([r.frf.coherence for r in results], axis=2)
        resp = [results[0].frf.response[0]]
        ref = [r.frf.reference[0] for r in results]
    frf = FRF(f0, data, resp, ref, kind=results[0].frf.kind, coherence=coh, metadata=meta)
    return frf, results


def frf_output_records(frf, *, date: str | None = None, time_of_day: str = "00:00:00", name: str | None = None,
                       precision: str = "single"):
    """UFF records (151, 164, 15, 58 FRF + coherence) of an FRF via :func:`ematk.io.frf_to_records`.

    ``date`` (e.g. ``"14-Dec-26"``) fixes the dates of the header dataset
    151, so that the same data give the same file byte for byte.
    ``precision="single"`` (E13.5, 6 significant digits, as most analysers
    export) is far below the random error of measured FRFs and makes the
    file insensitive to last-bit differences of floating point libraries.
    """
    from ..io import frf_to_records

    recs = frf_to_records(frf, precision=precision)
    for r in recs:
        if r.number == 151:
            h = dict(r.header)
            if name is not None:
                h["model_name"] = name[:80]
            if date is not None:
                for k in ("date_db_created", "date_db_saved", "date_file_written"):
                    h[k] = date
                for k in ("time_db_created", "time_db_saved", "time_file_written"):
                    h[k] = time_of_day
            r.header = h
    return recs
