"""The virtual Fig. 4 measurement set in memory: :func:`build_measurement_set`.

What ``ematk simulate`` writes (``measurements/``): the simulated hammer test
(:func:`ematk.simulate.simulate_hammer_test`), its raw time records, the H1
FRFs and coherences estimated from them exactly as ``ematk frf`` does, the
same as CSV bytes, and ``truth.json``.  Nothing here touches a file: the
command writes the returned records and bytes with :mod:`ematk.io`.
"""

from __future__ import annotations

import json

__all__ = ["build_measurement_set"]


def _round_floats(obj, digits: int = 10):
    """Round every float of a nested structure to ``digits`` significant digits (stable JSON)."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _round_floats(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_round_floats(v, digits) for v in obj]
    return obj


def build_measurement_set(seed: int, tau: float | None, f_max: float, setup=None) -> dict:
    """Simulate and assemble every output (records, FRF, CSV bytes, truth) in memory.

    ``setup`` defaults to :func:`ematk.simulate.measurement_setup` (the committed set).
    """
    from .acquire import estimate_runs, frf_output_records, records_to_runs
    from .io import format_csv_frf
    from .simulate import measurement_setup, simulate_hammer_test, time_records

    data = simulate_hammer_test(measurement_setup() if setup is None else setup, seed=seed)
    trecs = time_records(data, note=f"simulated: ematk simulate --seed {seed} (not measured data)")
    runs = records_to_runs(trecs, "beam_fig4_time.uff")
    frf, results = estimate_runs(runs, tau=tau, estimator="H1", f_max=f_max, pre_trigger=None)
    meta = dict(frf.metadata)
    meta["name"] = "beam_fig4"
    meta["source"] = "beam_fig4_time.uff"
    meta["nodes"] = data.nodes
    # the roving accelerometer loads every response point: a model of the test needs its mass
    # (written to UFF 58 ID line 4 as sensor_mass_kg=..., read back by ematk.io)
    meta["accelerometer_mass_kg"] = float(data.setup.accelerometer_mass)
    frf = frf.replace(metadata=meta)
    frecs = frf_output_records(frf, date=data.setup.date, name="beam_fig4")
    truth = data.truth()
    # model outputs to 9 significant digits: stable against last-bit changes of the solvers
    for key in ("modes_bare_structure", "split_poles_hz", "supports"):
        truth[key] = _round_floats(truth[key], 9)
    truth["frf_processing"] = {
        "command": f"ematk frf beam_fig4_time.uff -o beam_fig4_frf.uff --window exp:{tau:g} --f-max {f_max:g}"
        if tau is not None else f"ematk frf beam_fig4_time.uff -o beam_fig4_frf.uff --f-max {f_max:g}",
        "estimator": "H1",
        "exponential_tau_s": tau,
        "added_loss_factor": "2 / (omega_r tau): correct fitted loss factors with "
        "ematk.acquire.correct_exponential_window(f_hz, eta, tau)",
        "averages": [r.n_averages for r in results],
        "rejected": [{"dof": m["responses"][0], "impacts": [d["index"] for d in m["rejected_impacts"]],
                      "codes": [d["codes"] for d in m["rejected_impacts"]]} for m in meta["runs"]],
    }
    return {
        "data": data,
        "time_records": trecs,
        "frf": frf,
        "frf_records": frecs,
        "frf_csv": format_csv_frf(frf, frf.data, "A"),
        "coherence_csv": format_csv_frf(frf, frf.coherence, "coherence"),
        "truth": (json.dumps(truth, indent=2, sort_keys=True) + "\n").encode("utf-8"),
        "results": results,
    }
