"""``ematk report TEST_FILE``: the whole chain on a lab file, as an HTML report.

Import (:func:`ematk.io.read_frf`), modal fit of the test (PolyMAX by
default), model update of the paper's beam on inclined supports
(:func:`ematk.update.update`), comparison; writes a self-contained HTML file
(figures embedded), one PNG per figure next to it and, with ``--pdf``, a PDF
of the same figures and tables.  Prints where the report landed.
"""

from __future__ import annotations

import argparse
import json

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
        default="paper",
        choices=("paper", "paper-ends", "paper-printed"),
        help=f"model to update: the paper's beam with supports {FIG4_SUPPORT_INSET:g} m inside each end as in "
        "its Fig. 4 test (paper, default; the default of ematk update too), supports at the ends (paper-ends), or the printed beam constants "
        "E = 207 GPa, L = 0.914 m (paper-printed)",
    )
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="output directory (default: ./ematk-report-<file stem>)")
    parser.add_argument("--pdf", action="store_true", help="also write a PDF of the figures and tables")
    parser.add_argument("--method", default="polymax", choices=("polymax", "rfp"),
                        help="modal estimator for the test (default polymax)")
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
    parser.add_argument("--vary", default="kbar,R,gamma",
                        help="comma-separated parameters to identify (default kbar,R,gamma)")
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
    check_float(args.accelerometer_mass, "--accelerometer-mass", 0.0, unit="kg")
    check_floats(args.x_supports, "--x-supports", unit="m")


def run(args: argparse.Namespace) -> int:
    """Run the report chain; prints the summary (or JSON) and returns 0."""
    from ..report.pipeline import run_report

    check_options(args)

    run_ = run_report(
        args.test_file,
        read_options=input_kwargs(args),
        model=args.model,
        out_dir=args.out,
        pdf=args.pdf,
        method=args.method,
        band=None if args.band is None else tuple(args.band),
        x_supports=None if args.x_supports is None else tuple(args.x_supports),
        vary=[v.strip() for v in args.vary.split(",") if v.strip()],
        response=args.response,
        reference=args.reference,
        conf_interval=args.conf_interval,
        update_band=None if args.update_band is None else tuple(args.update_band),
        window_tau=args.window_tau,
        refine=args.refine,
        accelerometer_mass=args.accelerometer_mass,
        progress=args.progress,
    )
    if args.json:
        print(json.dumps(run_.to_dict(), allow_nan=False, default=str))
    else:
        print(run_.summary())
    return 0
