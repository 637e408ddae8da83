"""``ematk report TEST_FILE``: the whole chain on a lab file, as an HTML report.

Two reports:

* the beam report (:func:`ematk.report.run_report`): import, modal fit of the
  test (PolyMAX by default), model update of the paper's beam on inclined
  supports (:func:`ematk.update.update`), comparison;
* the test-side modal report (:func:`ematk.report.test_report.run_test_report`):
  stabilisation diagram, mode table with uncertainties, AutoMAC, synthesis
  overlay, data summary and, on the file's geometry (or ``--geometry``), an
  animated rotatable 3-D view of the mode shapes.

``--model auto`` (default) takes the beam report when the file has the beam
geometry (:func:`ematk.report.test_report.beam_layout_problem`), else the
test-side report with one ``note:`` saying why; ``--model none`` always the
test-side one; a named beam model always the beam report.  Both write a
self-contained HTML file (figures embedded), one PNG per figure next to it
and, with ``--pdf``, a PDF of the same figures and tables.  Prints where the
report landed.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import DataError
from ..update import FIG4_SUPPORT_INSET
from ._options import MAX_F_HZ, add_input_options, check_float, check_floats, input_kwargs

HELP = "test-versus-model comparison report (HTML, optional PDF)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk report``."""
    parser.add_argument("test_file", metavar="TEST_FILE", help="lab file with measured FRFs (UFF, CSV ...)")
    add_input_options(parser)
    parser.add_argument(
        "--model",
        default="auto",
        choices=("auto", "none", "paper", "paper-ends", "paper-printed"),
        help=f"model to update: the paper's beam with supports {FIG4_SUPPORT_INSET:g} m inside each end as in "
        "its Fig. 4 test (paper; the default of ematk update too), supports at the ends (paper-ends), or the printed "
        "beam constants E = 207 GPa, L = 0.914 m (paper-printed); none: the test-side modal report (no model); "
        "auto (default): paper when the file's nodes lie on the beam (Fig. 4 layout), else none",
    )
    parser.add_argument("--f0", type=float, default=None,
                        help="first frequency [Hz] of a text file without frequency column (with --df)")
    parser.add_argument("--df", type=float, default=None,
                        help="line spacing [Hz] of a text file without frequency column")
    parser.add_argument("--kind", choices=("receptance", "mobility", "accelerance"), default=None,
                        help="FRF kind of a text file without unit information (default accelerance)")
    parser.add_argument("--geometry", metavar="FILE", default=None,
                        help="test-side report: draw the mode shapes on this file's geometry (UFF 15/2411 nodes, "
                        "18/2420 coordinate systems, 82 trace lines, 2412 elements) instead of the FRF file's")
    parser.add_argument("--no-refine", action="store_true",
                        help="test-side report: keep the linear poles, no maximum-likelihood update (faster); the beam "
                        "report never refines unless --refine")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output directory (default: ./ematk-report-<file stem>)")
    parser.add_argument("--pdf", action="store_true", help="also write a PDF of the figures and tables")
    parser.add_argument("--method", default="polymax", choices=("polymax", "rfp", "grfp"),
                        help="modal estimator for the test (default polymax; rfp and grfp: global RFP)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("F_MIN", "F_MAX"), default=None,
                        help="frequency band [Hz] of the modal fit, overlays and residuals (default: the file's lines above 0 Hz)")
    parser.add_argument("--update-band", nargs=2, type=float, metavar=("F_MIN", "F_MAX"), default=None,
                        help="band [Hz] of the model update (default: the fit band up to 1000 Hz)")
    parser.add_argument("--window-tau", type=float, metavar="TAU", default=None,
                        help="exponential window time constant [s] the FRFs were estimated with "
                        "(e.g. 0.2 for measurements/beam_fig4_frf.uff): corrects the test loss factors and "
                        "windows the model FRFs alike (default: from the file's metadata, else none)")
    parser.add_argument("--accelerometer-mass", type=float, metavar="KG", default=None,
                        help="roving accelerometer mass [kg] loading each response point of the model "
                        "(default: from the file's metadata, sensor_mass_kg= in UFF 58 ID line 4, else 0; "
                        "0 turns the mass loading off)")
    parser.add_argument("--refine", action="store_true",
                        help="PolyMAX with nonlinear LSFD refinement and residual passes (finds close modes; slow)")
    parser.add_argument("--x-supports", nargs=2, type=float, metavar=("X1", "X2"), default=None,
                        help=f"support positions [m] (default from --model: {FIG4_SUPPORT_INSET:g} and "
                        f"L - {FIG4_SUPPORT_INSET:g} for paper and paper-printed, 0 and L for paper-ends)")
    from ..update.identification import SUPPORT_LAW_CHOICES
    from ..update.isolator import THEORY_NAMES

    parser.add_argument("--theory", choices=THEORY_NAMES, default="timoshenko",
                        help="beam theory of the model, as ematk update (default timoshenko; euler is the paper's)")
    parser.add_argument("--support-law", choices=SUPPORT_LAW_CHOICES, default="auto",
                        help="transverse support law, as ematk update (default auto: chosen by BIC against the "
                        "noise floor; hysteretic is the paper's)")
    parser.add_argument("--fixed-positions", action="store_true",
                        help="keep the supports at --x-supports / the file's (default: fitted, as ematk update)")
    parser.add_argument("--vary", default=None,
                        help="comma-separated parameters to identify (default as ematk update: the support law's, "
                        "R and the support positions)")
    parser.add_argument("--response", default=None, help="response DOF of the overlay plots, e.g. 3Z+")
    parser.add_argument("--reference", default=None, help="reference DOF of the overlay plots, e.g. 1Z+")
    parser.add_argument("--conf-interval", action="store_true",
                        help="profile-likelihood confidence intervals (lmfit.conf_interval; slower)")
    parser.add_argument("--progress", action="store_true", help="show progress bars")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")


def check_options(args: argparse.Namespace) -> None:
    """Bounds of every numeric option (DataError before the file is read)."""
    for flag, dest in (("--band", "band"), ("--update-band", "update_band")):
        band = check_floats(getattr(args, dest), flag, 0.0, MAX_F_HZ, unit="Hz")
        if band is not None and not band[0] < band[1]:
            raise DataError(f"{flag} F_MIN F_MAX needs F_MIN < F_MAX, got {band[0]:g} {band[1]:g}")
    check_float(args.window_tau, "--window-tau", 0.0, lo_open=True, unit="s")
    check_float(getattr(args, "f0", None), "--f0", 0.0, MAX_F_HZ, unit="Hz")
    check_float(getattr(args, "df", None), "--df", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    check_float(args.accelerometer_mass, "--accelerometer-mass", 0.0, unit="kg")
    check_floats(args.x_supports, "--x-supports", unit="m")


_TEXT_SUFFIXES = (".txt", ".csv", ".dat", ".tsv")


def _read_options(args: argparse.Namespace) -> dict:
    """Reader keywords: --lenient / --max-input-size, and for a text file --kind, --f0/--df."""
    opts = input_kwargs(args)
    if str(args.test_file).lower().endswith(_TEXT_SUFFIXES):
        if getattr(args, "kind", None) is not None:
            opts["kind"] = args.kind
        if getattr(args, "f0", None) is not None or getattr(args, "df", None) is not None:
            opts["f0"] = 0.0 if args.f0 is None else args.f0
            opts["df"] = 1.0 if args.df is None else args.df
    return opts


def _note(text: str) -> None:
    print(f"note: {text}", file=sys.stderr)


def _test_side(args: argparse.Namespace, reason: str, frf=None, geometry=None):
    from ..report.test_report import run_test_report

    return run_test_report(
        args.test_file, args.out, method=args.method,
        band=None if args.band is None else tuple(args.band), refine=not args.no_refine, pdf=args.pdf,
        geometry=args.geometry, window_tau=args.window_tau, read_options=_read_options(args), reason=reason,
        frf=frf, file_geometry=geometry,
    )


def _choose(args: argparse.Namespace):
    """``--model auto``: (reason, frf, geometry); reason None for the beam report (frf None for raw records)."""
    from ..io import read_frf_and_geometry
    from ..report.test_report import beam_layout_problem

    try:
        frf, geom = read_frf_and_geometry(args.test_file, **_read_options(args))
    except DataError as exc:
        if "function type" in str(exc):  # raw impact records: the beam chain averages them (as before)
            return None, None, None
        raise
    return beam_layout_problem(frf), frf, geom


def run(args: argparse.Namespace) -> int:
    """Run the report chain; prints the summary (or JSON) and returns 0."""
    from ..report.pipeline import run_report

    check_options(args)
    model = args.model
    if model == "none":
        reason = "--model none: test-side modal report, no beam model"
        _note(f"{args.test_file}: {reason}")
        run_ = _test_side(args, reason)
        print(json.dumps(run_.to_dict(), allow_nan=False, default=str) if args.json else run_.summary())
        return 0
    if model == "auto":
        problem, frf, geom = _choose(args)
        if problem is not None:
            reason = (f"test-side modal report (no beam model): {problem}; --model paper forces the beam update")
            _note(f"{args.test_file}: {reason}")
            run_ = _test_side(args, reason, frf, geom)
            print(json.dumps(run_.to_dict(), allow_nan=False, default=str) if args.json else run_.summary())
            return 0
        model = "paper"
    else:
        frf = None
    try:
        run_ = _run_beam(args, model, run_report, frf)
    except DataError as exc:
        if "give --x-" not in str(exc):
            raise
        raise DataError(f"{args.test_file}: the beam model --model {model} needs node coordinates on the beam "
                        f"({exc}); --model none writes the test-side modal report instead") from exc
    if args.json:
        print(json.dumps(run_.to_dict(), allow_nan=False, default=str))
    else:
        print(run_.summary())
    return 0


def _run_beam(args: argparse.Namespace, model: str, run_report, frf=None):
    return run_report(
        args.test_file,
        frf=frf,
        read_options=_read_options(args),
        model=model,
        out_dir=args.out,
        pdf=args.pdf,
        method="rfp" if args.method == "grfp" else args.method,
        band=None if args.band is None else tuple(args.band),
        x_supports=None if args.x_supports is None else tuple(args.x_supports),
        vary=None if args.vary is None else [v.strip() for v in args.vary.split(",") if v.strip()],
        theory=args.theory,
        support_law=args.support_law,
        fixed_positions=args.fixed_positions,
        response=args.response,
        reference=args.reference,
        conf_interval=args.conf_interval,
        update_band=None if args.update_band is None else tuple(args.update_band),
        window_tau=args.window_tau,
        refine=args.refine,
        accelerometer_mass=args.accelerometer_mass,
        progress=args.progress,
    )
