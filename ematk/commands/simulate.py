"""``ematk simulate --seed N --out DIR``: the virtual Fig. 4 hammer test as lab files.

Runs :func:`ematk.simulate.simulate_hammer_test` (exact beam model, roving
accelerometer, ten impacts per point with one double hit and one overload
each) and writes, into ``DIR``:

* ``beam_fig4_time.uff`` -- raw time records (58b, 4-byte) with header 151,
  units 164 and geometry 15;
* ``beam_fig4_frf.uff`` -- averaged accelerances (H1) and coherences (58),
  estimated from those records exactly as ``ematk frf beam_fig4_time.uff -o
  beam_fig4_frf.uff --window exp:TAU --f-max F_MAX`` does;
* ``beam_fig4_frf.csv`` / ``beam_fig4_coherence.csv`` -- the same FRFs and
  coherences as CSV (frequency, then real/imaginary column pairs);
* ``truth.json`` -- the true support and beam parameters, seed and settings.

The same seed reproduces every file: byte for byte on one machine, and to within the
quantisation step and the printed digits on another (floating-point rounding differs between
CPUs; see tests/acquire/test_measurements.py).
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

from ._options import MAX_F_HZ, MAX_SEED, check_float, check_int

HELP = "virtual hammer test of the paper's Fig. 4 set-up"

FILES = ("beam_fig4_time.uff", "beam_fig4_frf.uff", "beam_fig4_frf.csv", "beam_fig4_coherence.csv", "truth.json")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk simulate``."""
    parser.add_argument("--seed", type=int, default=2026, help="random seed, 0..2**63-1 (default 2026)")
    parser.add_argument("--out", metavar="DIR", required=True, help="output directory (created if missing)")
    parser.add_argument("--tau", type=float, default=0.2,
                        help="exponential window time constant of the averaged FRFs [s] (default 0.2; 0: no window)")
    parser.add_argument("--f-max", type=float, default=3600.0, help="highest FRF line [Hz] (default 3600)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")


def frf_csv(frf, values: np.ndarray, what: str) -> bytes:
    """CSV text: ``f_hz`` then per (response, reference) pair either re/im columns or one column."""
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


def _round_floats(obj, digits: int = 10):
    """Round every float of a nested structure to ``digits`` significant digits (stable JSON)."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _round_floats(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_round_floats(v, digits) for v in obj]
    return obj


def build_measurement_set(seed: int, tau: float | None, f_max: float) -> dict:
    """Simulate and assemble every output (records, FRF, CSV bytes, truth) in memory."""
    from ..acquire import estimate_runs, frf_output_records, records_to_runs
    from ..simulate import HammerTestSetup, simulate_hammer_test, time_records

    data = simulate_hammer_test(HammerTestSetup(), seed=seed)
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
    for key in ("modes_bare_structure", "split_poles_hz"):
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
        "frf_csv": frf_csv(frf, frf.data, "A"),
        "coherence_csv": frf_csv(frf, frf.coherence, "coherence"),
        "truth": (json.dumps(truth, indent=2, sort_keys=True) + "\n").encode("utf-8"),
        "results": results,
    }


def run(args: argparse.Namespace) -> int:
    """Write the measurement set; print a summary (or JSON); return 0."""
    from ..io import atomic_write, file_size, make_dir, write_uff

    check_int(args.seed, "--seed", 0, MAX_SEED)
    check_float(args.tau, "--tau", unit="s")
    check_float(args.f_max, "--f-max", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    out = os.fspath(args.out)
    make_dir(out)
    tau = None if args.tau is None or args.tau <= 0 else float(args.tau)
    ms = build_measurement_set(int(args.seed), tau, float(args.f_max))
    write_uff(os.path.join(out, FILES[0]), ms["time_records"], binary=True, byte_order="<")
    write_uff(os.path.join(out, FILES[1]), ms["frf_records"], binary=False)
    for name, key in ((FILES[2], "frf_csv"), (FILES[3], "coherence_csv"), (FILES[4], "truth")):
        with atomic_write(os.path.join(out, name)) as fh:
            fh.write(ms[key])
    sizes = {name: file_size(os.path.join(out, name)) for name in FILES}
    summary = {
        "seed": int(args.seed),
        "out": out,
        "files": sizes,
        "averages": [r.n_averages for r in ms["results"]],
        "rejected": [{str(r.frf.response[0]): r.frf.metadata["rejected_impacts"]} for r in ms["results"]],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"virtual Fig. 4 hammer test, seed {args.seed} -> {out}")
    for name, size in sizes.items():
        print(f"  {name:28s} {size / 1e6:7.3f} MB")
    for r in ms["results"]:
        rej = "; ".join(f"#{d['index']}: {', '.join(d['codes'])}" for d in r.frf.metadata["rejected_impacts"])
        print(f"  {str(r.frf.response[0]):>5}: {r.n_averages} averages, rejected {rej or '-'}")
    return 0
