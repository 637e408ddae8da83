"""``ematk modes``: complex modes of the coupled beam model (Table 2 style).

Examples
--------
``ematk modes`` prints the paper's Table 2 case (kbar = 34, R = 7.2,
theta = 45 deg, gamma = 0.1) from the exact model; ``ematk modes --model fe``
the 18-element column; ``ematk modes --ends roller --n-modes 9`` the angled-roller
column of Table 3; ``--json`` prints one JSON object::

    {"model": "exact", "complete": true, "modes": [{"f_hz": 62.09, "eta": 0.0237}, ...]}
"""

from __future__ import annotations

import argparse
import json
import math

from ..errors import ModelError
from ._options import MAX_F_HZ, MAX_N_ELEMENTS, MAX_N_MODES, check_float, check_floats, check_int

HELP = "complex modes of the coupled beam model (Table 2 style)"

_ENDS = ("free", "pinned", "pinned-roller", "clamped", "roller")
_THEORIES = ("euler", "timoshenko", "shear", "rotary")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``modes`` options to ``parser``."""
    parser.add_argument(
        "--beam",
        choices=("paper", "paper-printed"),
        default="paper",
        help="beam constants: 'paper' (imperial values behind the printed digits, default) "
        "or 'paper-printed' (E = 207 GPa, L = 0.914 m)",
    )
    parser.add_argument("--kbar", type=float, default=None, help="support stiffness k_t L^3/(EI) [-] (default 34)")
    parser.add_argument("--R", type=float, default=None, help="stiffness ratio k_l/k_t [-] (default 7.2)")
    parser.add_argument("--theta", type=float, default=None,
                        help="inclination of the supports [deg] (default 45)")
    parser.add_argument("--gamma", type=float, default=None, help="support loss factor [-] (default 0.1)")
    parser.add_argument("--gamma2", type=float, default=None, help="loss factor of the second support [-]")
    parser.add_argument(
        "--ends",
        choices=_ENDS,
        default=None,
        help="ideal end conditions instead of the viscoelastic supports (roller: angled roller at --theta)",
    )
    parser.add_argument(
        "--x-supports",
        nargs=2,
        type=float,
        metavar=("X1", "X2"),
        default=None,
        help="support positions [m] (default 0 and L)",
    )
    parser.add_argument("--model", choices=("exact", "fe", "rigid"), default="exact", help="model (default exact)")
    parser.add_argument("--n-elements", "--elements", dest="n_elements", type=int, default=18,
                        metavar="N",
                        help=f"FE elements (--model fe), 1..{MAX_N_ELEMENTS} [-] (default 18); "
                        "--elements is an alias of --n-elements")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--n-modes", "--n", dest="n_modes", type=int, default=None, metavar="N",
                       help=f"number of modes, rigid-body zeros included, 1..{MAX_N_MODES} (default 10); "
                       "--n is an alias of --n-modes")
    group.add_argument("--fmax", type=float, default=None,
                       help=f"all modes up to this frequency [Hz] (at most {MAX_F_HZ:g} Hz)")
    parser.add_argument("--theory", choices=_THEORIES, default="euler",
                        help="beam theory: euler (default: the paper's Tables 2-3), timoshenko (shear and rotary "
                        "inertia), shear (shear only) or rotary (rotary inertia only); the exact model solves "
                        "non-Euler theories by the dynamic stiffness method")
    parser.add_argument("--kappa", type=float, default=None,
                        help="shear coefficient [-] (> 0; default Cowper's rectangle 10(1+nu)/(12+11nu))")
    parser.add_argument("--nu", type=float, default=None, help="Poisson's ratio [-] in (-1, 0.5) (default 0.3)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")


def check_options(args: argparse.Namespace) -> None:
    """Bounds of every numeric option (DataError before any model is built)."""
    for flag in ("kbar", "R", "theta", "gamma", "gamma2"):
        check_float(getattr(args, flag), f"--{flag}")
    check_floats(args.x_supports, "--x-supports", unit="m")
    check_int(args.n_modes, "--n-modes", 1, MAX_N_MODES)
    check_int(args.n_elements, "--n-elements", 1, MAX_N_ELEMENTS)
    check_float(args.fmax, "--fmax", 0.0, MAX_F_HZ, lo_open=True, unit="Hz")
    check_float(getattr(args, "kappa", None), "--kappa", 0.0, lo_open=True)
    nu = getattr(args, "nu", None)
    check_float(nu, "--nu", -1.0, 0.5, lo_open=True, hi_open=True)


def _theory(args: argparse.Namespace):
    from ..beam.theory import BeamTheory

    name = getattr(args, "theory", "euler") or "euler"
    nu = 0.3 if getattr(args, "nu", None) is None else float(args.nu)
    return BeamTheory.from_name(name, kappa=getattr(args, "kappa", None), nu=nu)


def _system(args: argparse.Namespace):
    from ..beam import Beam, ideal_setup, paper_setup

    beam = Beam.paper(printed=args.beam == "paper-printed")
    theta = 45.0 if args.theta is None else float(args.theta)
    if args.ends is not None:
        given = [k for k in ("kbar", "R", "gamma", "gamma2") if getattr(args, k) is not None]
        if given:
            raise ModelError(f"--ends {args.ends} describes ideal supports; do not combine it with --{given[0]}")
        return ideal_setup(args.ends, theta_deg=theta, beam=beam, x_supports=args.x_supports), {
            "ends": args.ends,
            "theta_deg": theta,
        }
    kbar = 34.0 if args.kbar is None else float(args.kbar)
    R = 7.2 if args.R is None else float(args.R)
    gamma = 0.1 if args.gamma is None else float(args.gamma)
    sysm = paper_setup(kbar, R, gamma, theta_deg=theta, x_supports=args.x_supports, gamma2=args.gamma2, beam=beam)
    return sysm, {"kbar": kbar, "R": R, "theta_deg": theta, "gamma": gamma, "gamma2": args.gamma2}


def _solve(args: argparse.Namespace, system):
    n, f_max = args.n_modes, args.fmax  # bounded by check_options
    if args.model == "rigid" and not system.is_euler:
        raise ModelError("--model rigid models Euler theory only; use --model exact or fe with --theory")
    if n is None and f_max is None:
        n = 10
    if args.model == "exact":
        from ..beam.exact import exact_modes

        m = exact_modes(system, n_modes=n, f_max=f_max)
    elif args.model == "fe":
        from ..beam.fe import fe_modes

        m = fe_modes(system, n_elements=args.n_elements, n_modes=n, f_max=f_max)
    else:
        from ..beam.rigid import rigid_body_modes

        m = rigid_body_modes(system)
        keep = [i for i in range(m.n_modes) if f_max is None or m.f_hz[i] <= f_max][: (n or m.n_modes)]
        return [float(m.f_hz[i]) for i in keep], [float(m.eta[i]) for i in keep], bool(m.complete)
    return [float(v) for v in m.f_hz], [float(v) for v in m.eta], bool(m.complete)


def _clean(v: float) -> float | None:
    return None if not math.isfinite(v) else v


def run(args: argparse.Namespace) -> int:
    """Solve and print the modes; returns the exit code."""
    check_options(args)
    system, params = _system(args)
    theory = _theory(args)
    system = system.with_theory(theory)
    f_hz, eta, complete = _solve(args, system)
    if args.json:
        out = {
            "model": args.model,
            "complete": complete,
            "beam": args.beam,
            "parameters": {k: v for k, v in params.items() if v is not None},
            "x_supports": [float(s.x) for s in system.supports],
            "theory": theory.to_dict(),
            "modes": [{"f_hz": _clean(f), "eta": _clean(e)} for f, e in zip(f_hz, eta)],
        }
        if args.model == "fe":
            out["n_elements"] = int(args.n_elements)
        print(json.dumps(out))
        return 0
    desc = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in params.items() if v is not None)
    label = {"exact": "analytical (exact) model", "fe": f"FE model, {args.n_elements} elements", "rigid": "rigid-body model"}
    print(f"Eigenvalues omega_r (1 + i eta_r)^(1/2) / 2 pi: {label[args.model]}; beam '{args.beam}'; {desc}")
    print(f"supports at x = {', '.join(f'{s.x:.4f}' for s in system.supports)} m")
    if not theory.is_euler:
        print(f"theory: {args.theory} (kappa = {theory.kappa:.4g}, nu = {theory.nu:g}; "
              "rotation DOF = section rotation psi)")
    print(f"{'r':>3}  {'f_r [Hz]':>10}  {'eta_r [-]':>10}")
    for r, (f, e) in enumerate(zip(f_hz, eta), start=1):
        print(f"{r:>3}  {f:>10.2f}  {e:>10.4f}")
    print(f"complete: {'yes' if complete else 'NOT VERIFIED'}")
    return 0
