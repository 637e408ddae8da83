"""``ematk frf TIME_FILE -o FRF_FILE``: averaged FRFs and coherence from raw impact records.

Reads the time records (UFF dataset 58/58b, function type 1 "time
response") of an impact test, groups them into impacts, runs
:func:`ematk.acquire.estimate_frf` on every measurement run (windows,
quality gates, averaging, H1/H2/Hv) and writes the averaged FRFs with their
coherence as UFF 58 (plus header 151, units 164 and the geometry 15 of the
input file).

How records are recognised
--------------------------
* **Force channel**: a time record whose ordinate specific data type is 13
  (excitation force), or whose ordinate unit label is a force (N, kN, lbf
  ...), or whose ordinate axis label contains "force".  Every other time
  record is a response.
* **Runs**: records with the same ``load_case_id`` (record 6) belong to one
  run (one accelerometer position / one hammer position); all-zero load
  cases put every record in one run.
* **Impacts**: within a run, a force record and the response records with
  the same ``ver_num`` (record 6 "version / sequence number") form one
  impact; without sequence numbers, the k-th force record pairs with the
  k-th record of each response DOF, in file order.
* **Sample rate** = 1 / abscissa increment (the abscissa must be time in s);
  a negative abscissa start is taken as the pre-trigger.
* **Units**: ordinate labels are converted to SI (e.g. g -> m/s^2, lbf -> N);
  the FRF kind follows the response unit (m/s^2 -> accelerance, m/s ->
  mobility, m -> receptance).

A CSV time file holds one run: a time column [s] and then one (force [N],
acceleration [m/s^2]) column pair per impact (see :func:`csv_to_runs`).

All runs must share one reference (force) DOF -- a roving-accelerometer test
-- or all share one response DOF -- a roving-hammer test.
"""

from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np

from ..acquire.runs import (  # noqa: F401  (public names of ematk.commands.frf before the split)
    _FORCE_LABELS,
    _is_force,
    _n_points,
    _response_kind,
    _sensor_mass,
    _unit,
    csv_to_runs,
    estimate_runs,
    frf_output_records,
    nodes_from_records,
    records_to_runs,
)
from ..errors import DataError
from ._options import MAX_F_HZ, check_float

HELP = "averaged FRFs and coherence from raw hammer/accelerometer records"

_EPILOG = """\
how records are recognised:
  force channel  a time record (58, function type 1) with ordinate specific data
                 type 13 (excitation force), or a force unit label (N, kN, lbf ...),
                 or "force" in the ordinate axis label; every other time record
                 is a response
  runs           records with the same load_case_id; impacts: same ver_num
                 (sequence number), else the k-th force with the k-th response
  sample rate    1 / abscissa increment; a negative abscissa start = pre-trigger
quality gates (per impact, rejected impacts are listed): double hit, overload /
clipping, force spectrum roll-off > 20 dB in the band, response not decayed
(use --window exp:TAU for lightly damped structures)
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk frf``."""
    parser.epilog = _EPILOG
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("time_file", metavar="TIME_FILE",
                        help="UFF file with 58 time records (force + response), or a CSV file: time [s], then "
                        "(force [N], acceleration [m/s^2]) column pairs, one pair per impact (DOFs 1Z+ -> 2Z+)")
    parser.add_argument("-o", "--output", metavar="FRF_FILE", required=True, help="output UFF file (58 FRF + coherence)")
    parser.add_argument("--window", default="none", metavar="exp:TAU|none",
                        help="response window: exp:TAU for an exponential window with time constant TAU [s] "
                        "on force and response (default none); loss factors fitted to the result include "
                        "2/(omega TAU), see ematk.acquire.correct_exponential_window")
    parser.add_argument("--estimator", default="H1", choices=("H1", "H2", "Hv"), help="FRF estimator (default H1)")
    parser.add_argument("--f-max", type=float, default=None,
                        help="highest frequency line written [Hz] (default fs/2.56, the usual usable bandwidth "
                        "below the anti-aliasing filter; the force roll-off gate tests this band)")
    parser.add_argument("--pre-trigger", type=float, default=None,
                        help="pre-trigger [s] if the file does not give it (negative abscissa start)")
    parser.add_argument("--keep-rejected", action="store_true",
                        help="average every impact; quality verdicts are still reported")
    parser.add_argument("--binary", action="store_true", help="write 58b (binary) instead of ASCII 58")
    parser.add_argument("--precision", default="single", choices=("single", "double"),
                        help="FRF values as E13.5 / 4-byte (single, default) or E20.12 / 8-byte (double)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")


def parse_window(text: str | None) -> float | None:
    """``"exp:0.2"`` -> 0.2 [s]; ``"none"``/None -> None."""
    if text is None or str(text).strip().lower() in ("", "none", "rect", "rectangular"):
        return None
    s = str(text).strip().lower()
    if s.startswith("exp:") or s.startswith("exponential:"):
        try:
            tau = float(s.split(":", 1)[1])
        except ValueError as exc:
            raise DataError(f"--window {text!r}: TAU must be a number of seconds, e.g. exp:0.2") from exc
        if not (math.isfinite(tau) and tau > 0):
            raise DataError(f"--window {text!r}: TAU must be a finite number > 0 s")
        return tau
    raise DataError(f"--window {text!r}: use exp:TAU (seconds) or none")

def run(args: argparse.Namespace) -> int:
    """Estimate and write the FRFs; print a table (or JSON); return 0."""
    from ..io import check_not_input, read_uff, write_uff

    tau = parse_window(args.window)
    check_float(args.f_max, "--f-max", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    check_float(args.pre_trigger, "--pre-trigger", 0.0, unit="s")
    path = os.fspath(args.time_file)
    check_not_input(args.output, [path])
    from ..io import file_format

    if file_format(path) == "text":
        records = []
        runs = csv_to_runs(path)
    else:
        records = read_uff(path)
        runs = records_to_runs(records, path)
    frf, results = estimate_runs(runs, tau=tau, estimator=args.estimator, f_max=args.f_max,
                                 pre_trigger=args.pre_trigger, reject=not args.keep_rejected)
    meta = dict(frf.metadata)
    meta["source"] = path
    nodes = nodes_from_records(records)
    if nodes:
        meta["nodes"] = nodes
    date = None
    for r in records:
        if r.number == 151:
            date = r.header.get("date_file_written") or None
            meta.setdefault("name", r.header.get("model_name"))
    frf = frf.replace(metadata=meta)
    write_uff(args.output, frf_output_records(frf, date=date, precision=args.precision), binary=bool(args.binary))
    summary = {
        "input": path,
        "output": os.fspath(args.output),
        "estimator": args.estimator,
        "window": "none" if tau is None else f"exp:{tau:g}",
        "n_f": int(frf.n_f),
        "f_max_hz": float(frf.f[-1]),
        "runs": [
            {"reference": m["reference"], "responses": m["responses"], "impacts": m["impacts"],
             "averages": m["averages"], "rejected": m["rejected_impacts"]}
            for m in meta["runs"]
        ],
    }
    if tau is not None:
        summary["note"] = (
            f"exponential window tau = {tau:g} s adds a loss factor 2/(omega tau) "
            f"(e.g. {2 / (2 * np.pi * 100 * tau):.4f} at 100 Hz); correct fitted loss factors with "
            "ematk.acquire.correct_exponential_window"
        )
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{path} -> {args.output}: {args.estimator}, window {summary['window']}, "
          f"{frf.n_f} lines up to {frf.f[-1]:g} Hz")
    print(f"{'reference':>10} {'response':>12} {'impacts':>8} {'averaged':>9}  rejected")
    for m in summary["runs"]:
        rej = "; ".join(f"#{d['index']}: {', '.join(d['codes'])}" for d in m["rejected"]) or "-"
        print(f"{m['reference']:>10} {','.join(m['responses']):>12} {m['impacts']:>8d} {m['averages']:>9d}  {rej}")
    if tau is not None:
        print(summary["note"])
    return 0
