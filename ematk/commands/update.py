"""``ematk update FILE``: identify the paper beam's support stiffness, stiffness ratio and loss factor.

Reads a measured FRF file, builds :class:`ematk.update.PaperBeamBuilder` at
the file's DOFs (positions along the beam from the file's node coordinates,
beam axis X, DOF direction Z transverse and X axial, or from
``--x-response``/``--x-reference``) and runs :func:`ematk.update.update`.
Prints the fit report, or with ``--json`` one JSON object
``{"success": ..., "fit_ok": ..., "poor_fit": ..., "nfev": ..., "params": {name: {"value": ...,
"stderr": ...}}, "frac": ..., "frac_min": ..., "window_tau_s": ..., "window_source": ...,
"accelerometer_mass_kg": ..., "accelerometer_mass_source": ..., "x_supports_m": [...]}``.

``success`` is true only when the least-squares polish converged, standard
errors were estimated and the fit is not poor; ``fit_ok`` is ``not
poor_fit``: false when the smallest FRAC of the fitted channels in the band
is below :data:`ematk.update.FRAC_POOR_FIT` (0.9) -- the model then does not
reproduce the test and the values are not meaningful.  The exit code is 0
for success, 1 otherwise.

The supports default to the paper's Fig. 4 test,
:data:`ematk.update.FIG4_SUPPORT_INSET` = 0.05 m inside each end (as
``ematk report``); ``--x-supports 0 L`` puts them at the ends.

Hammer-test FRFs estimated with an exponential window ``exp(-t / tau)``
carry ``tau`` in their metadata (UFF 58 ID line 4); the model FRFs are then
evaluated as the same window sees them (exactly, at ``omega - i / tau``).
``--window-tau TAU`` overrides the file's value, ``--no-window`` ignores it.
Likewise the roving accelerometer's mass (``sensor_mass_kg=`` in ID line 4,
``metadata["accelerometer_mass_kg"]``) loads each response point of the
model; ``--accelerometer-mass KG`` overrides it, ``--no-mass-loading``
ignores it.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..campaign.identify import _num  # noqa: F401  (the JSON number helper, kept importable from here)
from ..campaign.options import add_identification_options
from ..update import FRAC_POOR_FIT

HELP = "identify support stiffness, stiffness ratio and loss factor"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``update`` arguments (FILE and :func:`add_update_options`) to ``parser``."""
    parser.add_argument("file", metavar="FILE", help="measured FRF file (UFF, CSV, MAT, HDF5)")
    add_update_options(parser)


def add_update_options(parser: argparse.ArgumentParser, *, output: bool = True) -> None:
    """Add the identification options of ``ematk update`` to ``parser`` (``ematk batch`` reuses them).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        Parser to extend.
    output : bool
        Also add the output options ``--no-progress``, ``--progress`` and
        ``--json`` of ``ematk update``.
    """
    add_identification_options(parser)
    if not output:
        return
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bars (the default with --json; --progress shows them on stderr)")
    parser.add_argument("--progress", action="store_true", help="progress bars on stderr, also with --json")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of the report (no progress bars unless --progress); "
                        "\"success\" is false and \"fit_ok\" false when the smallest FRAC in the band is "
                        f"below {FRAC_POOR_FIT:g} (poor fit); exit code 1 when not successful")


def run(args: argparse.Namespace) -> int:
    """Run the update; returns the exit code (0 = converged, 1 = finished without convergence)."""
    from ..campaign.identify import identify, options_from_args

    # progress bars go to stderr; with --json they are off unless asked for
    ident = identify(args.file, options_from_args(args),
                     progress=bool(args.progress) or not (args.no_progress or args.json))
    result, builder = ident.result, ident.builder
    source, mass_source, frac_min = ident.window_source, ident.mass_source, ident.frac_min
    if args.json:
        # one string from json's C encoder (json.dump streams through the pure-Python one: 13 ms against 2 ms
        # for the 72 kB record of measurements/), the same text
        sys.stdout.write(json.dumps(ident.record) + "\n")
    else:
        if builder.window_tau is None:
            print(f"exponential window: none ({source}); model FRFs unwindowed")
        else:
            print(f"exponential window: tau = {builder.window_tau:g} s (from the {source}); "
                  "model FRFs evaluated at omega - i/tau")
        if builder.accelerometer_mass > 0:
            print(f"accelerometer mass: {builder.accelerometer_mass:g} kg (from the {mass_source}) "
                  "at each response point")
        else:
            print(f"accelerometer mass: none ({mass_source}); model without mass loading")
        iso = ident.isolator
        if iso is not None:
            print(iso.report())
        if result.poor_fit:
            print(f"POOR FIT: smallest FRAC {frac_min:.3g} in the fitted band; see the warnings")
        print(result.fit_report())
    return 0 if result.success else 1
