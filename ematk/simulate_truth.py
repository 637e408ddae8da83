"""What ``truth.json`` says about a virtual test: the support law and its curve, the true modes.

Functions of a :class:`ematk.simulate.HammerTestSetup` (duck-typed here, so
that :mod:`ematk.simulate` can import this module).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg as sla

from .errors import ModelError

__all__ = ["ENGINE_NOTE", "support_truth", "bare_modes"]

#: How each engine of :mod:`ematk.simulate` makes the records (the ``engine`` entry of ``truth.json``).
ENGINE_NOTE = {
    "exact": "exact: ematk.beam exact Euler solver, split-pole transients (ematk.simulate)",
    "continuous": "continuous: independent continuous-beam solver ematk.virtual_beam (closed-form segment "
                  "waves, no mesh), numerical Laplace transients (ematk.simulate_signals.damped_response)",
}


def support_truth(setup: Any, f_ref: float = 100.0, f_min: float = 19.0,
                  f_max: float = 3600.0) -> dict:
    """The true supports as ``truth.json`` records them: law, positions and the user-facing curve.

    Parameters
    ----------
    setup : HammerTestSetup
    f_ref : float
        Frequency of the scalar ``kbar``, ``gamma``, ``k_t_N_per_m`` entries [Hz]
        (constant laws: any).
    f_min, f_max : float
        Range of the one-third-octave centres of ``curve`` and ``iso10846`` [Hz].

    Returns
    -------
    dict
        ``law`` (:meth:`SupportLaw.to_dict` of the transverse law), ``R``,
        ``theta_deg``, ``x_supports_m`` (true), ``x_supports_nominal_m``,
        ``support_offsets_m``, ``kbar`` / ``gamma`` / ``k_t_N_per_m`` /
        ``k_l_N_per_m`` at ``f_ref``, ``curve`` {``f_hz``, ``kbar``, ``eta``,
        ``k_t_n_per_m`` (``|k_t*|``)} at the exact one-third-octave centres,
        ``iso10846`` {``f_hz``, ``L_k_dB``} (band power averages), ``model``.
    """
    from .beam.laws import eta_curve, k_magnitude, kbar_curve, stiffness_levels, third_octave_centres

    beam = setup.make_beam()
    law = setup.transverse_law()
    fc = third_octave_centres(f_min, f_max)
    kt_ref = complex(law.k(np.array([2 * np.pi * f_ref]))[0])
    _, levels = stiffness_levels(law, f_min, f_max)
    constant = setup.support_law is None
    return {
        "law": law.to_dict(),
        "R": setup.R,
        "theta_deg": setup.theta_deg,
        "x_supports_m": list(setup.x_supports()),
        "x_supports_nominal_m": list(setup.x_supports_nominal()),
        "support_offsets_m": list(setup.support_offsets),
        "kbar": setup.kbar if constant else float(kbar_curve(law, [f_ref], beam)[0]),
        "gamma": setup.gamma if constant else float(eta_curve(law, [f_ref])[0]),
        "reference_f_hz": f_ref,
        "k_t_N_per_m": kt_ref.real,
        "k_l_N_per_m": setup.R * kt_ref.real,
        "curve": {"f_hz": [float(v) for v in fc], "kbar": [float(v) for v in kbar_curve(law, fc, beam)],
                  "eta": [float(v) for v in eta_curve(law, fc)],
                  "k_t_n_per_m": [float(v) for v in k_magnitude(law, fc)]},
        "iso10846": {"f_hz": [float(v) for v in fc], "L_k_dB": [float(v) for v in levels],
                     "note": "L_k = 10 lg(<|k_t|^2> / (1 N/m)^2), mean over each one-third-octave band"},
        "model": ("ematk.beam.paper_setup(kbar, R, gamma, theta_deg, x_supports)" if constant and
                  setup.theory == "euler" else
                  "ematk.beam.law_setup(law, R, theta_deg, beam, x_supports): k_t = law.k(omega), k_l = R k_t, "
                  "+theta at the first support, -theta at the second"),
    }


def bare_modes(setup: Any, f_max: float = 4000.0) -> dict:
    """Complex modes of the bare structure (no accelerometer) up to ``f_max`` [Hz].

    Exact engine: :func:`ematk.beam.exact_modes`.  Continuous engine: the
    roots of the continuous beam (:meth:`ematk.virtual_beam.ContinuousBeam.eigenvalues`,
    no discretisation error), seeded by a 40-element FE model with the laws
    frozen at each mode's frequency (three fixed-point passes).
    """
    if setup.resolved_engine == "exact":
        from .beam import exact_modes

        modes = exact_modes(setup.make_system(), f_max=f_max)
        keep = np.asarray(modes.f_hz) > 0
        f_hz, eta = np.asarray(modes.f_hz)[keep], np.asarray(modes.eta)[keep]
    else:
        lam = _continuous_poles(setup, 1.05 * f_max)
        lam = lam[lam.real / (2 * np.pi) <= f_max]
        lam2 = lam**2
        f_hz = np.sqrt(lam2.real) / (2 * np.pi)
        eta = lam2.imag / lam2.real
    return {
        "f_hz": [float(v) for v in f_hz],
        "eta": [float(v) for v in eta],
        "note": "lambda_r^2 = omega_r^2 (1 + i eta_r), f_r = omega_r / 2 pi; FRFs in beam_fig4_frf.* "
                "also carry the accelerometer mass and the exponential window's 2/(omega tau)",
    }


def _continuous_poles(setup: Any, f_max: float) -> np.ndarray:
    """Eigenvalues ``lambda`` (Im > 0) [rad/s] of the bare continuous structure below ``f_max`` [Hz]."""
    from .beam.fe import FEModel

    system = setup.make_system()

    def frozen(omega0: complex) -> np.ndarray:
        # eigenvalues lambda (Im >= 0) of the 40-element FE pencil with the laws frozen at omega0
        Kr, Mr = FEModel(system.at(omega0), 40).reduced()
        Kr = Kr.toarray() if hasattr(Kr, "toarray") else Kr
        Mr = Mr.toarray() if hasattr(Mr, "toarray") else Mr
        lam2 = sla.eigvals(Kr, Mr)
        lam2 = lam2[np.isfinite(lam2)]
        p = np.sqrt(lam2.astype(complex))
        p = np.where(p.imag < 0, -p, p)
        return np.sort_complex(p[(np.abs(p) > 1e-3) & (p.real / (2 * np.pi) <= 1.3 * f_max)])

    lam = frozen(0.0)
    # each mode with the laws frozen at its own frequency (real, then complex: the fixed point of the
    # complex freeze is the FE model's nonlinear eigenvalue); mode r keeps rank r by frequency
    for it in range(4):
        new = []
        for r, v in enumerate(lam):
            p = frozen(complex(v.real) if it < 2 else complex(v))
            p = p[np.argsort(p.real)]
            new.append(p[min(r, p.size - 1)])
        lam = np.array(new, complex)
    roots = setup.continuous_model().eigenvalues(lam)
    gap = np.abs(roots[:, None] - roots[None, :])[~np.eye(roots.size, dtype=bool)]
    if gap.size and np.min(gap) < 1e-6 * np.max(np.abs(roots)):
        raise ModelError("true modes: two seeds converged to one eigenvalue of the continuous beam")
    return np.sort_complex(roots[roots.real / (2 * np.pi) <= f_max])
