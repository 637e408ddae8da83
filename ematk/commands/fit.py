"""``ematk fit FILE``: estimate modal parameters from measured FRFs and print the mode table."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

from ..errors import DataError, FitError
from ._options import (
    MAX_EXTRA,
    MAX_F_HZ,
    MAX_FIT_MODES,
    add_input_options,
    check_float,
    check_floats,
    check_int,
    input_kwargs,
)

HELP = "estimate modal parameters from measured FRFs (circle fit, RFP, global RFP, PolyMAX)"

#: ``--method`` choices: :data:`ematk.modal.estimate.ESTIMATORS` (written out: importing ematk.modal loads scipy,
#: 3 s, for every command; tests/commands check the two are equal)
METHODS = ("circle", "rfp", "grfp", "polymax", "peak")
_TEXT_SUFFIXES = (".txt", ".csv", ".dat", ".tsv")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk fit``."""
    parser.add_argument("file", metavar="FILE", help="FRF file (UFF 58, CSV/text, MAT, HDF5)")
    add_input_options(parser)
    parser.add_argument("--method", choices=METHODS, default="grfp",
                        help="estimator (default grfp = global RFP over all FRFs; rfp fits one FRF: "
                             "--response/--reference, else the driving point or the largest FRF)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("F_MIN", "F_MAX"),
                        help="frequency band in Hz (default: whole FRF)")
    parser.add_argument("--n-modes", "--modes", dest="n_modes", type=int, metavar="N",
                        help=f"number of modes in the band, 1..{MAX_FIT_MODES} (default: detected peaks); "
                        "--modes is an alias of --n-modes")
    parser.add_argument("--extra", type=int, default=2, metavar="N",
                        help=f"rfp/grfp: extra computational modes for out-of-band modes, 0..{MAX_EXTRA} (default 2)")
    parser.add_argument("--no-refine", action="store_true",
                        help="keep the estimator's own poles: polymax/rfp/grfp without the maximum-likelihood "
                             "update and mode selection (standard deviations: ML covariance plus the distance "
                             "to the ML poles); circle: one pass of independent circles; peak: no effect")
    parser.add_argument("--response", metavar="DOF", help="response DOF label, e.g. 3Z+")
    parser.add_argument("--reference", metavar="DOF", help="reference DOF label, e.g. 1Z+")
    parser.add_argument("--damping", choices=("hysteretic", "viscous"), default="hysteretic",
                        help="damping model fitted (default hysteretic: loss factor)")
    parser.add_argument("--kind", choices=("receptance", "mobility", "accelerance"),
                        default="accelerance",
                        help="FRF kind of a text file without unit information (default accelerance)")
    parser.add_argument("--f0", type=float, default=None,
                        help="first frequency [Hz] of a text file without frequency column")
    parser.add_argument("--df", type=float, default=None,
                        help="line spacing [Hz] of a text file without frequency column")
    win = parser.add_mutually_exclusive_group()
    win.add_argument("--window-tau", type=float, default=None, metavar="TAU",
                     help="exponential window time constant [s] of the FRFs (overrides the file's "
                          "metadata); the added damping 2/(omega tau) is removed from f/eta/zeta")
    win.add_argument("--no-window-correction", action="store_true",
                     help="report the loss factors of the windowed FRFs as fitted (no correction)")
    parser.add_argument("--modes-out", metavar="PATH", default=None,
                        help="also write the identified modes (with the file's nodes) as a universal file")
    parser.add_argument("--modes-format", choices=("2414", "55"), default="2414",
                        help="dataset of --modes-out: 2414 (analysis data, complex eigenvalue; default) or 55")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def check_options(args: argparse.Namespace) -> None:
    """Bounds of every numeric option (DataError before the file is read)."""
    check_int(args.n_modes, "--n-modes", 1, MAX_FIT_MODES)
    check_int(args.extra, "--extra", 0, MAX_EXTRA)
    band = check_floats(args.band, "--band", 0.0, MAX_F_HZ, unit="Hz")
    if band is not None and not band[0] < band[1]:
        raise DataError(f"--band F_MIN F_MAX needs F_MIN < F_MAX, got {band[0]:g} {band[1]:g}")
    check_float(args.f0, "--f0", 0.0, MAX_F_HZ, unit="Hz")
    check_float(args.df, "--df", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    check_float(args.window_tau, "--window-tau", 0.0, lo_open=True, unit="s")


#: Python argument names in library messages -> the flags of ``ematk fit``
_FLAG_NAMES = (
    ("no frequency column; pass f= or f0=/df=",
     "no frequency column; give --f0 F0 --df DF (first line and line spacing in Hz)"),
    ("the file has a frequency column; do not pass f", "the file has a frequency column; drop --f0/--df"),
    ("; give n_modes", "; give --n-modes N"),
    ("response=/reference=", "--response/--reference"),
    ("pass f_key= and data_key=", "name them f and H (ematk fit cannot choose MAT variables)"),
    ("; pass name=", "; write the FRF to its own file (ematk fit reads one FRF per file)"),
)


def _cli_message(msg: str) -> str:
    """``msg`` with Python argument names replaced by ``ematk fit`` flags."""
    for py, flag in _FLAG_NAMES:
        msg = msg.replace(py, flag)
    return msg


def _read(args: argparse.Namespace):
    path = args.file
    if not os.path.exists(path):
        raise DataError(f"{path}: no such file")
    suffix = os.path.splitext(path)[1].lower()
    from ..io import read_csv_frf, read_frf

    if suffix in _TEXT_SUFFIXES:
        kw = {"kind": args.kind}
        if args.f0 is not None or args.df is not None:
            kw["f0"] = 0.0 if args.f0 is None else args.f0
            kw["df"] = 1.0 if args.df is None else args.df
        return read_csv_frf(path, max_bytes=input_kwargs(args)["max_bytes"], **kw)
    return read_frf(path, **input_kwargs(args))


def _pick_single(frf, args):
    """One FRF for single-FRF methods: the given DOFs, a driving point, or the largest."""
    import numpy as np

    if args.response is not None or args.reference is not None:
        return frf.select(None if args.response is None else [args.response],
                          None if args.reference is None else [args.reference])
    if frf.n_out * frf.n_in == 1:
        return frf
    for r in frf.response:
        for q in frf.reference:
            if r.node == q.node and r.direction == q.direction:
                return frf.select([r], [q])
    rms = np.sqrt(np.mean(np.abs(frf.data) ** 2, axis=0))
    j, k = np.unravel_index(int(np.argmax(rms)), rms.shape)
    return frf.select([frf.response[j]], [frf.reference[k]])


def _metadata_tau(frf) -> float | None:
    from ..modal.window import window_tau_from_metadata

    return window_tau_from_metadata(frf.metadata)


def _window_tau(frf, args: argparse.Namespace) -> float | None:
    """Window time constant [s] to correct for: --window-tau, else the metadata; None = no correction."""
    if getattr(args, "no_window_correction", False):
        return None
    tau = getattr(args, "window_tau", None)
    if tau is not None:
        if not (math.isfinite(tau) and tau > 0):
            raise DataError(f"--window-tau must be > 0 s, got {tau!r}")
        return float(tau)
    try:
        return _metadata_tau(frf)
    except DataError as exc:
        raise DataError(f"{args.file}: {exc}") from exc


def fit_table(frf, method: str, band=None, n_modes=None, damping: str = "hysteretic", n_extra: int = 2,
              refine: bool = True):
    """The command's estimator call: :func:`ematk.modal.estimate.estimate_modes` (kept for callers of ``fit_table``)."""
    from ..modal.estimate import estimate_modes

    return estimate_modes(frf, method, band, n_modes, damping=damping, n_extra=n_extra, refine=refine)


def _write_modes(table, frf, args: argparse.Namespace) -> None:
    """``--modes-out``: the table's modes as UFF 2414 or 55 (never onto the input file)."""
    from ..io import write_modes_uff

    if table.shapes is None or table.n_modes == 0:
        raise FitError(f"{args.file}: the fit gave no mode shapes to write to --modes-out")
    write_modes_uff(args.modes_out, table.f_hz, table.eta, table.shapes, table.dofs,
                    dataset=int(args.modes_format), geometry=(frf.metadata or {}).get("nodes"),
                    inputs=[args.file], name=os.path.basename(args.file)[:80])


def _refined(table, args: argparse.Namespace) -> bool | None:
    """Whether the estimator's poles were refined (None: peak picking has no refinement)."""
    if "refined" in table.extra:
        return bool(table.extra["refined"])
    if args.method == "polymax":
        return table.method != "polymax"
    if args.method == "circle":
        return not getattr(args, "no_refine", False)
    return None


def _fmt(x: float, spec: str) -> str:
    return "-" if x is None or not math.isfinite(x) else format(x, spec)


def run(args: argparse.Namespace) -> int:
    """Read the file, fit, print the mode table (or JSON)."""
    check_options(args)
    if getattr(args, "modes_out", None):  # before the fit: never onto the input
        from ..io import check_not_input

        check_not_input(args.modes_out, [args.file])
    try:
        frf = _read(args)
    except DataError as exc:
        msg = _cli_message(str(exc))
        if msg == str(exc):
            raise
        raise DataError(msg) from exc
    if args.method == "rfp":
        frf = _pick_single(frf, args)
    elif args.response is not None or args.reference is not None:
        frf = frf.select(None if args.response is None else [args.response],
                         None if args.reference is None else [args.reference])
    band = tuple(args.band) if args.band else None
    tau = _window_tau(frf, args)
    try:
        table = fit_table(frf, args.method, band, args.n_modes, args.damping, args.extra,
                          refine=not getattr(args, "no_refine", False))
    except FitError as exc:
        msg = _cli_message(str(exc))
        if str(args.file) in msg:
            if msg == str(exc):
                raise
            raise FitError(msg) from exc
        raise FitError(f"{args.file}: {msg}") from exc
    if tau is not None:
        from ..modal.window import correct_table

        table_w = table
        with np.errstate(invalid="ignore"):  # a wrong tau gives NaN frequencies: reported below, not warned
            table = correct_table(table, tau)
        bad = ~(np.isfinite(table.f_hz) & (table.eta >= 0))
        if table.n_modes and bad.any():
            from ..modal.window import overcorrected_modes

            where = "--window-tau" if getattr(args, "window_tau", None) is not None else "the file's window metadata"
            raise DataError(
                f"{args.file}: the exponential window tau = {tau:g} s ({where}) removes more damping than the fit "
                f"found in {int(bad.sum())} of {table.n_modes} modes (corrected loss factor < 0: "
                f"{overcorrected_modes(table_w, tau)}): a split or invented pole (try the default refined fit), "
                "or FRFs not estimated with that window (check the value, or use --no-window-correction)")
    if getattr(args, "modes_out", None):
        _write_modes(table, frf, args)
    records = table.to_records()
    # the automatic selection's per-mode evidence (rfp/grfp/polymax without --n-modes): SNR and close-pair flag
    snr, pair = table.extra.get("snr"), table.extra.get("pair")
    has_sel = (snr is not None and pair is not None and len(snr) == len(records) == len(pair))
    if has_sel:
        for r, s_r, p_r in zip(records, snr, pair):
            r["snr"] = float(s_r) if math.isfinite(float(s_r)) else None
            r["pair"] = bool(p_r)
    if args.json:
        out = {
            "method": args.method,
            "file": os.path.basename(args.file),
            "band": list(table.band) if table.band else None,
            "damping": table.damping,
            "window_tau_s": tau,
            "refined": _refined(table, args),
            "synthesis_error": None if not math.isfinite(table.synthesis_error) else table.synthesis_error,
            "modes": records,
        }
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
        return 0
    resp = ",".join(str(d) for d in frf.response)
    ref = ",".join(str(d) for d in frf.reference)
    lines = [
        f"{os.path.basename(args.file)}: method {args.method} ({table.damping}), "
        f"response {resp}, reference {ref}",
    ]
    if table.band:
        lines.append(f"band {table.band[0]:g}..{table.band[1]:g} Hz, {table.n_modes} modes")
    if args.method in ("rfp", "grfp"):
        note = table.extra.get("refine_note", "")
        lines.append("poles: maximum-likelihood update of the RFP poles" if table.extra.get("refined")
                     else f"poles: linear RFP ({note})" if note else "poles: linear RFP")
    elif args.method == "polymax":
        lines.append("poles: PolyMAX (--no-refine: no maximum-likelihood update)" if table.method == "polymax"
                     else "poles: maximum-likelihood update of the PolyMAX poles")
    if tau is not None:
        lines.append(f"exponential window tau = {tau:g} s: f/eta/zeta corrected for its added "
                     "damping 2/(omega tau) (--no-window-correction: as fitted)")
    elif getattr(args, "no_window_correction", False) and _metadata_tau(frf) is not None:
        lines.append(f"exponential window tau = {_metadata_tau(frf):g} s recorded: loss factors "
                     "NOT corrected (include 2/(omega tau))")
    lines.append(f"{'mode':>4} {'f [Hz]':>11} {'eta [-]':>10} {'zeta [-]':>10} "
                 f"{'f_std [Hz]':>11} {'eta_std':>9} {'MPC':>6}" + (f" {'SNR':>7}  pair" if has_sel else ""))
    for i, r in enumerate(records, 1):
        lines.append(
            f"{i:>4} {_fmt(r['f_hz'], '11.4f')} {_fmt(r['eta'], '10.5f')} {_fmt(r['zeta'], '10.5f')} "
            f"{_fmt(r['f_std'], '11.4f')} {_fmt(r['eta_std'], '9.5f')} {_fmt(r['mpc'], '6.3f')}"
            + (f" {_fmt(r['snr'], '7.1f')}  {'yes' if r['pair'] else '-'}" if has_sel else "")
        )
    if has_sel and any(r["pair"] for r in records):
        lines.append("pair: a close pair (within 3 half-power bandwidths, or a split the data support): "
                     "check it with more references or finer lines")
    if math.isfinite(table.synthesis_error):
        lines.append(f"synthesis error {100 * table.synthesis_error:.2f} %")
    print("\n".join(lines))
    return 0
