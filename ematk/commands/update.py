"""``ematk update FILE``: identify the paper beam's support stiffness, stiffness ratio and loss factor.

Reads a measured FRF file, builds :class:`ematk.update.PaperBeamBuilder` at
the file's DOFs (positions along the beam from the file's node coordinates,
beam axis X, DOF direction Z transverse and X axial, or from
``--x-response``/``--x-reference``) and runs :func:`ematk.update.update`.
Prints the fit report, or with ``--json`` one JSON object
``{"success": ..., "nfev": ..., "params": {name: {"value": ..., "stderr": ...}}, "frac": ...,
"window_tau_s": ..., "window_source": ...}``.

Hammer-test FRFs estimated with an exponential window ``exp(-t / tau)``
carry ``tau`` in their metadata (UFF 58 ID line 4); the model FRFs are then
evaluated as the same window sees them (exactly, at ``omega - i / tau``).
``--window-tau TAU`` overrides the file's value, ``--no-window`` ignores it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..errors import DataError, UpdateError

HELP = "identify support stiffness, stiffness ratio and loss factor"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``update`` options to ``parser``."""
    parser.add_argument("file", metavar="FILE", help="measured FRF file (UFF, CSV, MAT, HDF5)")
    parser.add_argument("--response", nargs="+", metavar="DOF", help="response DOF(s), e.g. 3Z+ (default all)")
    parser.add_argument("--reference", nargs="+", metavar="DOF", help="reference DOF(s), e.g. 1Z+ (default all)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("F_MIN", "F_MAX"), help="fitted band [Hz]")
    parser.add_argument(
        "--vary", default="kbar,R,gamma",
        help="comma-separated parameters to vary (kbar,R,gamma,theta,gamma2,x1,x2,E,rho); default kbar,R,gamma",
    )
    parser.add_argument("--x-supports", nargs=2, type=float, metavar=("X1", "X2"),
                        help="support positions along the beam [m] (default 0 and L)")
    parser.add_argument("--theta", type=float, default=45.0, help="support inclination [deg] (default 45)")
    parser.add_argument("--x-response", nargs="+", type=float, metavar="M",
                        help="response position(s) along the beam [m] (default from the file's geometry)")
    parser.add_argument("--x-reference", nargs="+", type=float, metavar="M",
                        help="reference position(s) along the beam [m] (default from the file's geometry)")
    parser.add_argument("--accelerometer-mass", type=float, default=0.0, metavar="KG",
                        help="roving accelerometer mass [kg] loading each response point (default 0)")
    parser.add_argument("--model", choices=("exact", "fe"), default="exact", help="updated model (default exact)")
    parser.add_argument("--n-elements", type=int, default=18, help="elements of the FE model (--model fe)")
    parser.add_argument("--objective", default="complex",
                        help="residual terms, comma-separated: complex, logmag (default complex)")
    parser.add_argument("--global-stage", choices=("multistart", "de", "none"), default="multistart",
                        help="global search before the least-squares polish (default multistart)")
    win = parser.add_mutually_exclusive_group()
    win.add_argument("--window-tau", type=float, metavar="TAU", default=None,
                     help="exponential window time constant [s] the FRFs were estimated with; the model FRFs "
                     "are windowed alike (default: from the file's metadata, else none)")
    win.add_argument("--no-window", action="store_true",
                     help="ignore the file's exponential window (model FRFs unwindowed)")
    parser.add_argument("--no-coherence-weighting", action="store_true", help="ignore the coherence")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the report")


def _num(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def run(args: argparse.Namespace) -> int:
    """Run the update; returns the exit code (0 = converged, 1 = finished without convergence)."""
    import warnings

    import ematk

    from ..update import PaperBeamBuilder, UpdateWarning, update, window_tau_from_metadata

    frf = ematk.read_frf(args.file)
    if args.response or args.reference:
        frf = frf.select(response=args.response, reference=args.reference)
    kw = {"model": args.model, "n_elements": args.n_elements, "theta_deg": args.theta,
          "accelerometer_mass": args.accelerometer_mass}
    if args.x_supports:
        kw["x_supports"] = tuple(args.x_supports)
    if args.window_tau is not None and not (math.isfinite(args.window_tau) and args.window_tau > 0):
        raise DataError(f"--window-tau {args.window_tau:g}: the window time constant must be > 0 s")
    if args.window_tau is not None:
        source = "option"
    elif args.no_window:
        source = "none (--no-window)"
    else:
        source = "file" if window_tau_from_metadata(frf.metadata) is not None else "none"
    builder = PaperBeamBuilder.from_frf(
        frf, x_response=args.x_response, x_reference=args.x_reference,
        window_tau=args.window_tau, use_file_window=not args.no_window, **kw,
    )
    vary = [v.strip() for v in str(args.vary).split(",") if v.strip()]
    params = builder.default_params(vary=vary)
    objective = tuple(t.strip() for t in str(args.objective).split(",") if t.strip())
    if "modal" in objective:
        raise UpdateError("the CLI fits FRF objectives only (complex, logmag); use the Python API for 'modal'")
    if args.band is not None and args.band[0] >= args.band[1]:
        raise DataError(f"--band {args.band[0]:g} {args.band[1]:g}: F_MIN must be below F_MAX")
    with warnings.catch_warnings():
        # the warnings are part of the report / JSON; do not print them twice
        warnings.simplefilter("ignore", UpdateWarning)
        result = update(
            frf,
            builder,
            params,
            objective=objective,
            band=tuple(args.band) if args.band else None,
            coherence_weighting=not args.no_coherence_weighting,
            global_stage=None if args.global_stage == "none" else args.global_stage,
            progress=not args.no_progress,
        )
    if args.json:
        out = {
            "success": bool(result.success),
            "nfev": int(result.nfev),
            "wall_time": float(result.wall_time),
            "params": {
                n: {"value": _num(result.values[n]), "stderr": _num(result.stderr.get(n))}
                for n in result.var_names
            },
            "fixed": {n: _num(v) for n, v in result.values.items() if n not in result.var_names},
            "frac": _num(result.frac_mean),
            "redchi": _num(result.redchi),
            "warnings": list(result.warnings),
            "window_tau_s": _num(builder.window_tau),
            "window_source": source,
        }
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
    else:
        if builder.window_tau is None:
            print(f"exponential window: none ({source}); model FRFs unwindowed")
        else:
            print(f"exponential window: tau = {builder.window_tau:g} s (from the {source}); "
                  "model FRFs evaluated at omega - i/tau")
        print(result.fit_report())
    return 0 if result.success else 1
