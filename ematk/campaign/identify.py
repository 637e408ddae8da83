"""One file + the ``ematk update`` options -> the identification and its ``--json`` object.

This is the body of ``ematk update`` as a library function, so that ``ematk
update FILE`` and every file of ``ematk batch`` go through exactly the same
code and the same defaults: :func:`identify_file` returns the object that
``ematk update FILE --json`` prints.

The options are the destinations of the ``ematk update`` command-line options
(``band``, ``vary``, ``global_stage``, ...; see :func:`default_options`).  A
mapping may give only some of them; the others take the command line's
defaults, which are read from the parser itself (one source of truth).

Importing this module loads neither lmfit nor matplotlib (``ematk update
--help`` stays fast); they are imported when an identification runs.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import check_number
from ..errors import DataError, UpdateError

__all__ = [
    "Identification",
    "OUTPUT_OPTIONS",
    "default_options",
    "identify",
    "identify_file",
    "normalise_options",
    "options_from_args",
]

#: Options of ``ematk update`` that change how results are shown, not the identification.
OUTPUT_OPTIONS = ("file", "json", "progress", "no_progress")


def _num(x) -> float | None:
    """``float(x)``, or None for None / NaN / inf (JSON has no NaN)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _json_safe(obj: Any) -> Any:
    """``obj`` with NaN/inf as None, numpy scalars as Python numbers and tuples as lists (for JSON).

    The one copy is :func:`ematk.update.identification._json_safe` (imported here at call time, so
    importing this module stays light).
    """
    from ..update.identification import _json_safe as json_safe

    return json_safe(obj)


def default_options() -> dict[str, Any]:
    """The identification options of ``ematk update`` with their command-line defaults.

    Returns
    -------
    dict
        ``{destination: default}`` for every ``ematk update`` option except
        the output options :data:`OUTPUT_OPTIONS` (e.g. ``band: None``,
        ``vary: "kbar,R,gamma"``, ``global_stage: "multistart"``).
    """
    from .options import add_identification_options

    parser = argparse.ArgumentParser(add_help=False)
    add_identification_options(parser)
    return {k: v for k, v in vars(parser.parse_args([])).items() if k not in OUTPUT_OPTIONS}


def _plain(v):
    """Lists instead of tuples (a stable, JSON-like form of an option value)."""
    if isinstance(v, tuple | list):
        return [_plain(x) for x in v]
    return v


def normalise_options(options: Mapping[str, Any] | argparse.Namespace | None) -> dict[str, Any]:
    """Complete ``options`` with the ``ematk update`` defaults; reject unknown names.

    Parameters
    ----------
    options : mapping, argparse.Namespace or None
        Identification options by destination name (``band``, ``vary`` ...).
        Output options (:data:`OUTPUT_OPTIONS`) and private attributes
        (``_run``, ``command``) of a parsed namespace are ignored.

    Returns
    -------
    dict
        Every identification option, in the parser's order, tuples as lists.

    Raises
    ------
    DataError
        For an option name that ``ematk update`` does not have.
    """
    out = default_options()
    if options is None:
        return out
    given = vars(options) if isinstance(options, argparse.Namespace) else dict(options)
    for k, v in given.items():
        if k in OUTPUT_OPTIONS or k.startswith("_") or k == "command":
            continue
        if k not in out:
            if isinstance(options, argparse.Namespace):
                continue  # options of the calling command (e.g. batch's --out, --workers)
            raise DataError(f"unknown update option {k!r} (known: {', '.join(out)})")
        out[k] = _plain(v)
    return out


def options_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The identification options of a parsed ``ematk update`` / ``ematk batch`` command line."""
    return normalise_options(args)


@dataclass
class Identification:
    """An identification of one file, as ``ematk update`` runs it.

    Attributes
    ----------
    record : dict
        The ``ematk update --json`` object.
    result : ematk.update.UpdateResult
        The full update result.
    builder : ematk.update.PaperBeamBuilder
        The model builder at the file's DOFs.
    window_source, mass_source : str
        Where the exponential window and the accelerometer mass came from.
    frac_min : float
        Smallest FRAC of the fitted channels in the band [-].
    band_hz : tuple of float
        Lowest and highest fitted frequency line [Hz].
    """

    record: dict[str, Any]
    result: Any
    builder: Any
    window_source: str
    mass_source: str
    frac_min: float
    band_hz: tuple[float, float]
    isolator: Any = None


#: Largest FE mesh an identification builds (``--n-elements``), as ``ematk modes``.
MAX_N_ELEMENTS = 5000
#: Highest frequency [Hz] an option may name.
MAX_F_HZ = 1e6


def _finite(value: Any, flag: str, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
            unit: str = "") -> None:
    """Raise DataError naming ``flag`` unless ``value`` is a finite number in [lo, hi] (lo open if asked)."""
    check_number(value, flag, lo, hi, lo_open=lo_open, unit=unit)


def check_options(o: Mapping[str, Any]) -> None:
    """Bounds of every identification option that sizes a model or enters it as a number.

    Raises
    ------
    DataError
        Naming the command-line flag (``--theta``, ``--n-elements`` ...), before
        any file is read or model built: no giant allocation, no NaN in a model.
    """
    _finite(o["theta"], "--theta", 0.0, 90.0, unit="deg")
    n_el = o["n_elements"]
    if n_el is not None and (isinstance(n_el, bool) or not isinstance(n_el, int | np.integer)
                             or not 1 <= int(n_el) <= MAX_N_ELEMENTS):
        raise DataError(f"--n-elements must be an integer from 1 to {MAX_N_ELEMENTS}, got {n_el!r}")
    _finite(o["position_range"], "--position-range", 0.0, 0.1, unit="m")
    n_fl = o["fit_lines"]
    if isinstance(n_fl, bool) or not isinstance(n_fl, int | np.integer) or not 0 <= int(n_fl) <= 10**7:
        raise DataError(f"--fit-lines must be an integer >= 0 (0: all lines), got {n_fl!r}")
    if o["window_tau"] is not None:
        _finite(o["window_tau"], "--window-tau", 0.0, lo_open=True, unit="s")
    if o["accelerometer_mass"] is not None:
        _finite(o["accelerometer_mass"], "--accelerometer-mass", 0.0, 100.0, unit="kg")
    if o["band"]:
        lo, hi = o["band"]
        _finite(lo, "--band F_MIN", 0.0, MAX_F_HZ, unit="Hz")
        _finite(hi, "--band F_MAX", 0.0, MAX_F_HZ, unit="Hz")
        if not float(lo) < float(hi):
            raise DataError(f"--band F_MIN must be below F_MAX, got {lo:g} {hi:g}")
    for flag, key in (("--x-supports", "x_supports"), ("--x-response", "x_response"), ("--x-reference", "x_reference")):
        for v in o[key] or ():
            _finite(v, flag, 0.0, 1e3, unit="m")


def identify(
    path: str | os.PathLike,
    options: Mapping[str, Any] | argparse.Namespace | None = None,
    *,
    progress: bool = False,
) -> Identification:
    """Identify the paper beam's support parameters from one measured FRF file.

    Parameters
    ----------
    path : path-like
        Measured FRF file (UFF, CSV, MAT, HDF5).
    options : mapping or argparse.Namespace, optional
        ``ematk update`` options by destination name (see
        :func:`normalise_options`); missing ones take the CLI defaults.
    progress : bool
        Progress bars of the update stages on stderr.

    Returns
    -------
    Identification

    Raises
    ------
    EmatkError
        For a file that cannot be read, an inconsistent option or an update
        that cannot run (the message is the one ``ematk update`` prints).
    """
    import warnings

    import ematk

    from ..beam import Beam
    from ..update import (
        UpdateWarning,
        accelerometer_mass_from_metadata,
        fig4_supports,
        window_tau_from_metadata,
    )
    from ..update.identification import identify_supports

    o = normalise_options(options)
    check_options(o)  # before the file is read or a model is built
    from ..io._source import parse_size

    size = o["max_input_size"]
    frf = ematk.read_frf(os.fspath(path), strict=not o["lenient"],
                         max_bytes=None if size is None else parse_size(size))
    if o["response"] or o["reference"]:
        frf = frf.select(response=o["response"], reference=o["reference"])
    x_supports = tuple(o["x_supports"]) if o["x_supports"] else fig4_supports(float(Beam.paper().L))
    acc_mass = o["accelerometer_mass"]
    if acc_mass is not None and not (math.isfinite(acc_mass) and acc_mass >= 0):
        raise DataError(f"--accelerometer-mass {acc_mass:g}: the mass must be >= 0 kg")
    if acc_mass is not None:
        mass_source = "option"
    elif o["no_mass_loading"]:
        mass_source = "none (--no-mass-loading)"
    else:
        mass_source = "file" if accelerometer_mass_from_metadata(frf.metadata) is not None else "none"
    tau = o["window_tau"]
    if tau is not None and not (math.isfinite(tau) and tau > 0):
        raise DataError(f"--window-tau {tau:g}: the window time constant must be > 0 s")
    if tau is not None:
        source = "option"
    elif o["no_window"]:
        source = "none (--no-window)"
    else:
        source = "file" if window_tau_from_metadata(frf.metadata) is not None else "none"
    objective = ",".join(t.strip() for t in str(o["objective"]).split(",") if t.strip())
    if "modal" in objective:
        raise UpdateError("the CLI fits FRF objectives only (noise, complex, logmag); use the Python API for 'modal'")
    band = o["band"]
    if band is not None and band[0] >= band[1]:
        raise DataError(f"--band {band[0]:g} {band[1]:g}: F_MIN must be below F_MAX")
    vary = None if o["vary"] is None else [v.strip() for v in str(o["vary"]).split(",") if v.strip()]
    with warnings.catch_warnings():
        # the warnings are part of the report / JSON; do not print them twice
        warnings.simplefilter("ignore", UpdateWarning)
        iso = identify_supports(
            frf, theory=o["theory"], support_law=o["support_law"], fixed_positions=bool(o["fixed_positions"]),
            position_range=float(o["position_range"]), x_supports=x_supports, theta_deg=float(o["theta"]),
            band=tuple(band) if band else None, n_fit_lines=int(o["fit_lines"]), x_response=o["x_response"],
            x_reference=o["x_reference"], window_tau=tau, use_file_window=not o["no_window"],
            accelerometer_mass=acc_mass, use_file_mass=not o["no_mass_loading"], n_elements=o["n_elements"],
            global_stage=None if o["global_stage"] == "none" else o["global_stage"], objective=objective,
            coherence_weighting=not o["no_coherence_weighting"], progress=bool(progress), vary=vary,
            bands=o.get("bands", "auto"),
        )
    result, builder = iso.update, iso.builder
    fracs = [v for x in result.frac for v in x.ravel().tolist()]
    frac_min = min(fracs) if fracs else float("nan")
    f = np.asarray(frf.f, dtype=float)
    fitted = f[(f > 0) & ((f >= band[0]) & (f <= band[1]) if band else True)]
    band_hz = (float(fitted.min()), float(fitted.max())) if fitted.size else (float("nan"), float("nan"))
    record = {
        "success": bool(result.success),
        "fit_ok": not bool(result.poor_fit),
        "poor_fit": bool(result.poor_fit),
        "nfev": int(result.nfev),
        "wall_time": float(result.wall_time),
        "params": {  # the identification's stated errors (with the model-error term when there is one)
            n: {"value": _num(result.values[n]), "stderr": _num((iso.params.get(n) or {}).get("stderr"))}
            for n in result.var_names
        },
        "model_error_stderr": _json_safe(iso.model_error_stderr),
        "fixed": {n: _num(v) for n, v in result.values.items() if n not in result.var_names},
        "frac": _num(result.frac_mean),
        "frac_min": _num(frac_min),
        "redchi": _num(result.redchi),
        "warnings": list(result.warnings),
        "window_tau_s": _num(builder.window_tau),
        "window_source": source,
        "accelerometer_mass_kg": _num(builder.accelerometer_mass),
        "accelerometer_mass_source": mass_source,
        "x_supports_m": [_num(v) for v in iso.x_supports_m],
        "x_supports_declared_m": [_num(v) for v in builder.x_supports],
        # model adequacy against the file's noise floor (ematk.update.adequacy)
        "adequate": None if result.adequate is None else bool(result.adequate),
        "noise_source": result.noise_source,
        "chi2_reduced": _num(result.chi2_reduced),
        "chi2_dof": None if result.chi2_dof is None else int(result.chi2_dof),
        "chi2_bands": _json_safe(result.chi2_bands),
        "adequacy": _json_safe(result.adequacy),
        "support_law": iso.support_law,
        "beam_theory": iso.beam_theory,
        "stderr_kind": iso.stderr_kind,
        "law": _json_safe(iso.law.to_dict()),
        "law_vector_names": list(iso.law_vector_names),
        "law_cov": _json_safe(np.asarray(iso.law_cov, dtype=float)),
        "law_scores": _json_safe(iso.law_scores),
        "support_curve": _json_safe(iso.support_curve),
        "iso10846": _json_safe(iso.iso10846),
        "fit_lines": int(iso.fit_lines),
    }
    return Identification(record, result, builder, source, mass_source, frac_min, band_hz, iso)


def identify_file(
    path: str | os.PathLike, options: Mapping[str, Any] | argparse.Namespace | None = None
) -> dict[str, Any]:
    """The ``ematk update PATH --json`` object of one file (no progress output).

    Parameters
    ----------
    path : path-like
        Measured FRF file.
    options : mapping or argparse.Namespace, optional
        ``ematk update`` options (see :func:`identify`).

    Returns
    -------
    dict
        JSON-ready: ``success``, ``fit_ok``, ``poor_fit``, ``nfev``, ``params``
        ``{name: {"value", "stderr"}}``, ``frac``, ``frac_min`` ... exactly
        what ``ematk update --json`` prints.
    """
    return identify(path, options, progress=False).record
