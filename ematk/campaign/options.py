"""The identification options of ``ematk update`` (and ``ematk batch``): one argparse schema.

They live here, outside :mod:`ematk.commands`, because :func:`ematk.campaign.identify.default_options`
reads their defaults: the library must not import the command layer.
"""

from __future__ import annotations

import argparse

from ..update import FIG4_SUPPORT_INSET
from ..update.identification import N_FIT_LINES, SUPPORT_LAW_CHOICES
from ..update.isolator import POSITION_RANGE_M, THEORY_NAMES

__all__ = ["add_identification_options"]


def add_identification_options(parser: argparse.ArgumentParser) -> None:
    """Add the options that decide an identification (no output options) to ``parser``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        Parser to extend.
    """
    parser.add_argument("--lenient", action="store_true",
                        help="UFF: use the data present when a declared point/byte count or a unit label disagrees "
                        "(a note names it) instead of failing with exit code 2 (the default)")
    parser.add_argument("--max-input-size", metavar="SIZE", default=None,
                        help="refuse input files larger than SIZE (bytes, or e.g. 500M, 4G; default 2G or "
                        "$EMATK_MAX_INPUT_BYTES)")
    parser.add_argument("--response", nargs="+", metavar="DOF", help="response DOF(s), e.g. 3Z+ (default all)")
    parser.add_argument("--reference", nargs="+", metavar="DOF", help="reference DOF(s), e.g. 1Z+ (default all)")
    parser.add_argument("--band", nargs=2, type=float, metavar=("F_MIN", "F_MAX"), help="fitted band [Hz]")
    parser.add_argument(
        "--vary", default=None,
        help="comma-separated parameters to vary (kbar, R, theta, x1, x2 and the law's: gamma | c | d,tau,alpha); "
        "default the law's, R and the positions (unless --fixed-positions)",
    )
    parser.add_argument("--x-supports", nargs=2, type=float, metavar=("X1", "X2"),
                        help=f"support positions along the beam [m] (default: the paper's Fig. 4 test, "
                        f"{FIG4_SUPPORT_INSET:g} m inside each end, i.e. {FIG4_SUPPORT_INSET:g} and "
                        f"L - {FIG4_SUPPORT_INSET:g}; 0 0.9144 puts them at the ends of the paper beam)")
    parser.add_argument("--theta", type=float, default=45.0, help="support inclination [deg] (default 45)")
    parser.add_argument("--x-response", nargs="+", type=float, metavar="M",
                        help="response position(s) along the beam [m] (default from the file's geometry)")
    parser.add_argument("--x-reference", nargs="+", type=float, metavar="M",
                        help="reference position(s) along the beam [m] (default from the file's geometry)")
    mass = parser.add_mutually_exclusive_group()
    mass.add_argument("--accelerometer-mass", type=float, default=None, metavar="KG",
                      help="roving accelerometer mass [kg] loading each response point of the model "
                      "(default: from the file's metadata, sensor_mass_kg= in UFF 58 ID line 4, else 0)")
    mass.add_argument("--no-mass-loading", action="store_true",
                      help="ignore the file's accelerometer mass (model without mass loading)")
    parser.add_argument("--theory", choices=THEORY_NAMES, default="timoshenko",
                        help="beam theory of the model (default timoshenko; euler is the paper's)")
    parser.add_argument("--support-law", choices=SUPPORT_LAW_CHOICES, default="auto",
                        help="transverse support law: auto (default: hysteretic, viscous and fractional fitted, the "
                        "smallest BIC against the noise floor kept; then bands, see --bands), or one law (hysteretic "
                        "is the paper's; bands: non-parametric, kbar and eta smooth in log f)")
    parser.add_argument("--bands", choices=("auto", "always", "never"), default="auto",
                        help="with --support-law auto: fit the non-parametric bands law when the best parametric law "
                        "is not adequate (auto, default), always, or never; kept when its BIC is the smallest")
    parser.add_argument("--fixed-positions", action="store_true",
                        help="keep the supports at --x-supports (default: fitted within --position-range)")
    parser.add_argument("--position-range", type=float, default=POSITION_RANGE_M, metavar="M",
                        help=f"half-width [m] of the fitted range of each support position around the declared one "
                        f"(default {POSITION_RANGE_M:g} m)")
    parser.add_argument("--fit-lines", type=int, default=N_FIT_LINES, metavar="N",
                        help=f"line budget of the fit: every resonance's neighbourhood plus log-spaced lines "
                        f"(default {N_FIT_LINES}; 0: all lines)")
    parser.add_argument("--model", choices=("exact", "fe"), default="exact",
                        help="solver (ignored: the exact solver whenever it takes the model, else FE)")
    parser.add_argument("--n-elements", type=int, default=None,
                        help="elements of the FE fallback (default 40 with Timoshenko, 18 with Euler)")
    parser.add_argument("--objective", default="noise",
                        help="residual terms, comma-separated: noise (default: the complex residual over the noise "
                        "floor, the chi-square), complex (relative), logmag")
    parser.add_argument("--global-stage", choices=("multistart", "de", "none"), default="multistart",
                        help="global search before the least-squares polish (default multistart)")
    win = parser.add_mutually_exclusive_group()
    win.add_argument("--window-tau", type=float, metavar="TAU", default=None,
                     help="exponential window time constant [s] the FRFs were estimated with; the model FRFs "
                     "are windowed alike (default: from the file's metadata, else none)")
    win.add_argument("--no-window", action="store_true",
                     help="ignore the file's exponential window (model FRFs unwindowed)")
    parser.add_argument("--no-coherence-weighting", action="store_true", help="ignore the coherence")
