"""What users read: ``kbar(f)``, ``eta(f)``, ``|k|(f)`` and one-third-octave stiffness levels
(see :mod:`ematk.beam.laws`)."""

from __future__ import annotations

import numpy as np

from ...errors import ModelError
from ..components import Beam
from .base import (
    SupportLaw,
)


def _omega_of(f_hz: object) -> np.ndarray:
    return 2.0 * np.pi * np.asarray(f_hz, float)


def kbar_curve(law: SupportLaw, f_hz: object, beam: Beam) -> np.ndarray:
    """Non-dimensional storage stiffness ``kbar(f) = Re k*(2 pi f) L^3 / (EI)`` [-].

    Parameters
    ----------
    law : SupportLaw
        Transverse support law.
    f_hz : array_like
        Frequencies [Hz].
    beam : Beam
        Supplies ``EI / L^3`` [N/m].
    """
    return law.k(_omega_of(f_hz)).real / beam.flexural_stiffness_scale


def eta_curve(law: SupportLaw, f_hz: object) -> np.ndarray:
    """Loss factor ``eta(f) = Im k* / Re k*`` [-] at frequencies ``f_hz`` [Hz]."""
    kk = law.k(_omega_of(f_hz))
    return kk.imag / kk.real


def k_magnitude(law: SupportLaw, f_hz: object) -> np.ndarray:
    """``|k*(2 pi f)|`` [N/m] at frequencies ``f_hz`` [Hz]."""
    return np.abs(law.k(_omega_of(f_hz)))


def third_octave_centres(f_min: float, f_max: float) -> np.ndarray:
    """Exact base-10 one-third-octave mid-band frequencies in ``[f_min, f_max]`` [Hz].

    IEC 61260-1: ``f_m = 1000 * 10^(x/10)`` Hz for integer ``x`` (the nominal
    labels 100, 125, 160, ... Hz are rounded versions of these).
    """
    if not (0 < f_min <= f_max and np.isfinite(f_max)):
        raise ModelError(f"need 0 < f_min <= f_max, got {f_min!r}, {f_max!r}")
    x0 = int(np.ceil(10 * np.log10(f_min / 1000.0) - 1e-9))
    x1 = int(np.floor(10 * np.log10(f_max / 1000.0) + 1e-9))
    return 1000.0 * 10.0 ** (np.arange(x0, x1 + 1) / 10.0)


def third_octave_edges(centres: object) -> tuple[np.ndarray, np.ndarray]:
    """Band edges ``f_m 10^(-1/20)``, ``f_m 10^(+1/20)`` [Hz] (base-10, IEC 61260-1)."""
    c = np.asarray(centres, float)
    g = 10.0 ** (1.0 / 20.0)
    return c / g, c * g


def stiffness_levels(
    law: SupportLaw, f_min: float, f_max: float, average: str = "power", n_per_band: int = 32
) -> tuple[np.ndarray, np.ndarray]:
    """ISO 10846-style dynamic stiffness level per one-third-octave band.

    ``L_k = 10 lg(<|k|^2> / (1 N/m)^2) = 20 lg(|k| / 1 N/m)`` dB.

    Parameters
    ----------
    law : SupportLaw
        The law.
    f_min, f_max : float
        Range of band centres [Hz].
    average : {"power", "centre"}
        ``"power"``: mean of ``|k|^2`` over ``n_per_band`` lines evenly spaced
        in linear frequency across the band (midpoint rule, as a band level
        from narrow-band data); ``"centre"``: ``|k|`` at the mid-band frequency.
    n_per_band : int
        Lines per band for ``"power"``.

    Returns
    -------
    centres : ndarray
        Exact mid-band frequencies [Hz].
    levels : ndarray
        ``L_k`` [dB re 1 N/m].
    """
    centres = third_octave_centres(f_min, f_max)
    if average == "centre":
        return centres, 20.0 * np.log10(k_magnitude(law, centres))
    if average != "power":
        raise ModelError(f"average must be 'power' or 'centre', got {average!r}")
    lo, hi = third_octave_edges(centres)
    t = (np.arange(n_per_band) + 0.5) / n_per_band
    f = lo[:, None] + (hi - lo)[:, None] * t[None, :]
    k2 = np.abs(law.k(2 * np.pi * f)) ** 2
    return centres, 10.0 * np.log10(k2.mean(axis=1))


# ---------------------------------------------------------------------------
# Support matrices
# ---------------------------------------------------------------------------
