"""Isolator identification as a careful user runs it: :func:`identify_supports`.

One measured FRF in, an :class:`IsolatorResult` out: the support law chosen
from the data, its parameters with honest errors, the support curve and the
ISO 10846-style table, the adequacy verdict.  ``ematk update``, ``ematk
batch``, ``ematk report`` and the benchmark all call this function.

Defaults (issue 14): Timoshenko beam, support law ``"auto"``, positions
fitted within +-5 mm (:data:`~ematk.update.isolator.POSITION_RANGE_M`) of the
declared ones.  ``theory="euler", support_law="hysteretic",
fixed_positions=True`` is the paper's model.

Objective (why): the complex residual weighted by the noise floor
(objective ``"noise"``: ``(H_m - H_t) / sigma`` per Re/Im component, the
chi-square itself, :mod:`ematk.update.noise` plus the window's finite-record
bias).  It is the likelihood of the data, so the optimum is the maximum
likelihood estimate, chi-squares of different laws compare directly (the
law choice) and the covariance follows from the same residual.  The
*runaway* (a stiff-mount optimum with kbar in the thousands that fitted
Timoshenko data better than the truth under the relative objective) is kept
out by the search box: the multi-start searches kbar within a factor
:data:`BASIN_FACTOR` of the rigid-body start (:mod:`ematk.update.start`),
the basin of the physical solution; an optimum at that box's edge is
reported as a runaway by the adequacy check.  Log-magnitude + phase was not
chosen: it discards the noise scale (the chi-square no longer measures
adequacy) and is singular at antiresonances.

Law choice: every parametric candidate (hysteretic, viscous, fractional) is
fitted on the same lines; its score is the Bayesian information criterion
``BIC = chi2 + n_params ln(n_values)`` on the floor-weighted chi-square; the
smallest wins (every score is reported).  When the winner is not adequate
(``bands="auto"``; ``"always"``: in every case), the non-parametric ``bands``
law (``ln kbar`` and ``eta`` natural cubic splines in ``log10 f``, 5 knots a
decade from the lowest resonance / 1.5 to the top line plus one at the lowest
line: :func:`default_bands_knots`) is fitted from the winner's curve sampled
at the knots, by the same noise-weighted residual plus its roughness rows (a
Gaussian prior on the second derivatives in ``log10 f``, sd 1 for ``ln kbar``
and 0.5 for ``eta`` per decade^2, :data:`~ematk.update.isolator.BANDS_CURVATURE_SD`:
the curvature of an elastomer's relaxation, so that the prior does not bend a
physical mount but holds knots the data do not see to a straight trend; fixed,
not tuned on the data, because with floor-weighted data of 0.1-1 % the data
determine every knot near a resonance and GCV / L-curve would need a fit per
trial weight).  Its score uses the effective number of parameters, the trace
of the hat matrix ``tr(J (J^T J + P^T P)^-1 J^T)``
(:func:`~ematk.update.covariance.effective_dof`), and it is chosen when that
BIC is the smallest.  Its covariance is the posterior one (``A = J^T J + P^T
P`` in the sandwich and the Fisher term); no band-split check or model-error
term (the spline follows the frequency dependence by construction; sub-band
refits of knots outside a sub-band are prior-only), so its adequacy is the
chi-square per band against the floor and the runaway check.

Accelerometer loading: the roving sensor's mass loads its point in the
measured direction (the usual model) or, being a rigid body, in ``u`` and
``w``.  The two differ by order one on an axial channel at the beam's end
above 1 kHz (7X+ of Fig. 4: its sensor also loads the tip in bending) and
by < 0.05 % rms on the bending channels.  ``accelerometer_dofs="auto"``
evaluates both at the chosen law's optimum (two model evaluations) and keeps
the measured-direction one unless the other lowers the chi-square by more
than :data:`LOADING_DELTA_CHI2` and by 1 % (an inadequate model's chi-square
moves by more than that for any small change of the model); the polish
refits with the one chosen.
Measured on the continuous-beam virtual test: rigid-body data gave chi2
9.2e5 (measured-direction) against 6.2e5 at the candidate optimum and an
adequate fit after the polish; measured-direction data 2.7e3 against 1.2e6.

Errors: the cluster-robust sandwich covariance over blocks of contiguous
lines (:mod:`ematk.update.covariance`), never below the noise-floor one;
propagated to the support curve.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import UpdateError
from ..frf import FRF
from .covariance import effective_dof, model_error_covariance
from .diagnostics import UpdateWarning
from .fit import _band_mask
from .fit import update as _fit_update
from .isolator import (
    ACCELEROMETER_DOFS,
    LAW_NAMES,
    LAW_PARAMS,
    PARAMETRIC_LAWS,
    POSITION_RANGE_M,
    THEORY_NAMES,
    IsolatorBuilder,
    bands_knots,
    select_lines,
)
from .parallel import ForkedCall
from .positions import refit_positions, widen_position_bounds

__all__ = ["identify_supports", "BANDS_CHOICES", "default_bands_knots", "band_centre", "candidate_problem", "REL_STDERR_MAX", "IsolatorResult", "BASIN_FACTOR", "N_FIT_LINES", "SUPPORT_LAW_CHOICES", "LOADING_DELTA_CHI2",
           "continuation_covariance"]

#: The multi-start searches kbar within this factor of the rigid-body start (the physical basin).
BASIN_FACTOR = 10.0
#: Default line budget of the fit (:func:`ematk.update.isolator.select_lines`).
N_FIT_LINES = 600
#: ``accelerometer_dofs="auto"`` switches from the measured-direction loading to the rigid-body one only
#: when that lowers the floor-weighted chi-square by more than this (same number of parameters: a
#: likelihood ratio of e^5, strong evidence).
LOADING_DELTA_CHI2 = 10.0
#: Values of ``support_law``.
SUPPORT_LAW_CHOICES = ("auto",) + LAW_NAMES
#: Values of ``bands`` (when ``support_law="auto"`` fits the non-parametric law).
BANDS_CHOICES = ("auto", "always", "never")
#: Lowest knot of the ``bands`` law: the lowest resonance (loss factor below :data:`BANDS_PEAK_ETA_MAX`) over
#: this factor, within the fitted band; below it the law is held at that knot's value.
BANDS_LOW_FACTOR = 1.5
#: Peaks with a larger half-power loss factor are not taken as the lowest resonance (an overdamped low bump).
BANDS_PEAK_ETA_MAX = 0.3


@dataclass
class IsolatorResult:
    """Outcome of :func:`identify_supports`.

    Attributes
    ----------
    update : ematk.update.UpdateResult
        The update of the chosen law (chi-square, adequacy, model FRFs ...).
    builder : IsolatorBuilder
        Its model.
    support_law, beam_theory : str
        Names of the chosen law and of the beam theory.
    law : ematk.beam.laws.SupportLaw
        The identified transverse law (both supports).
    law_cov : ndarray
        Covariance of ``law.to_vector()`` (names ``law_vector_names``).
    x_supports_m : list of float
        Support positions [m] (fitted or declared).
    params : dict
        ``{name: {"value", "stderr"}}`` of the varied parameters.
    stderr_kind : str
        Which standard error ``params`` carries.
    law_scores : list of dict
        Every candidate: ``law``, ``n_params``, ``chi2``, ``chi2_reduced``, ``bic``, ``chosen`` and
        ``dropped`` (None, or why the candidate was left out of the choice: :func:`candidate_problem`).
    support_curve : dict
        ``f_hz``, ``kbar``, ``kbar_ci95``, ``eta``, ``eta_ci95``, ``k_t_n_per_m``.
    iso10846 : list of dict
        One-third-octave rows.
    adequate : bool or None
    adequacy : dict or None
    fit_lines : int
        Lines fitted.
    model_error_stderr : dict or None
        ``{name: sqrt(M_ii)}`` of the band-split model-error term included in
        ``params``' errors and the curve bands (None when it is zero or not estimated).
    accelerometer_dofs : str
        How the model's accelerometer mass loads its point (``"measured"`` or ``"translational"``).
    accelerometer_check : dict or None
        ``accelerometer_dofs="auto"``: the chi-square of each loading at the chosen law's optimum
        (``{"measured": chi2, "translational": chi2, "chosen": name}``).
    wall_time : float
        [s]
    """

    update: Any
    builder: Any
    support_law: str
    beam_theory: str
    law: Any
    law_cov: np.ndarray
    law_vector_names: list[str]
    x_supports_m: list[float]
    params: dict[str, dict[str, float | None]]
    stderr_kind: str
    law_scores: list[dict[str, Any]]
    support_curve: dict[str, Any]
    iso10846: list[dict[str, Any]]
    adequate: bool | None
    adequacy: dict[str, Any] | None
    fit_lines: int
    wall_time: float
    warnings: list[str] = field(default_factory=list)
    model_error_stderr: dict[str, float] | None = None
    accelerometer_dofs: str = "measured"
    accelerometer_check: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """The identification keys of the ``ematk update --json`` object (JSON-ready apart from NaN)."""
        return {
            "support_law": self.support_law,
            "beam_theory": self.beam_theory,
            "adequate": self.adequate,
            "adequacy": self.adequacy,
            "x_supports_m": [float(x) for x in self.x_supports_m],
            "params": self.params,
            "stderr_kind": self.stderr_kind,
            "model_error_stderr": self.model_error_stderr,
            "law": self.law.to_dict(),
            "law_vector_names": list(self.law_vector_names),
            "law_cov": np.asarray(self.law_cov, float).tolist(),
            "law_scores": self.law_scores,
            "support_curve": self.support_curve,
            "iso10846": self.iso10846,
            "fit_lines": int(self.fit_lines),
            "noise_source": self.update.noise_source,
            "chi2_reduced": float(self.update.chi2_reduced),
            "chi2_dof": int(self.update.chi2_dof),
            "chi2_bands": self.update.chi2_bands,
            "accelerometer_dofs": self.accelerometer_dofs,
            "accelerometer_check": self.accelerometer_check,
        }

    def to_json_dict(self) -> dict[str, Any]:
        """:meth:`to_dict` with NaN/inf as None, numpy numbers as Python ones (``json.dumps``-ready)."""
        return _json_safe(self.to_dict())

    def report(self) -> str:
        """Plain-text summary: warning line, law comparison, chosen law, positions, parameters."""
        lines = []
        if self.adequate is False:
            reasons = (self.adequacy or {}).get("reasons") or []
            lines.append("WARNING: model not adequate for these data" + (f": {reasons[0]}" if reasons else ""))
        lines.append(f"beam theory: {self.beam_theory}; support law: {self.support_law}")
        chk = self.accelerometer_check
        if chk and chk.get("chosen") == "translational":
            lines.append(f"accelerometer mass: a rigid body on u and w (chi2 {chk['translational']:.6g}, against "
                         f"{chk['measured']:.6g} with the measured direction only)")
        if len(self.law_scores) > 1:
            lines.append("law comparison (BIC = chi2 + n_params ln n_values, n_params of bands its effective "
                         "number, the hat matrix's trace; smallest chosen):")
            for s in self.law_scores:
                mark = " <- chosen" if s["chosen"] else (f" (dropped: {s['dropped']})" if s.get("dropped") else "")
                lines.append(f"  {s['law']:<11s} n_params {s['n_params']:5.4g}  chi2/dof {s['chi2_reduced']:9.4g}  "
                             f"BIC {s['bic']:.6g}{mark}")
        lines.append(f"supports: x1 = {self.x_supports_m[0]:.5f} m, x2 = {self.x_supports_m[1]:.5f} m")
        lines.append(f"parameters ({self.stderr_kind}):")
        for n, p in self.params.items():
            se = p["stderr"]
            lines.append(f"  {n:<6s} = {p['value']:.6g}" + ("" if se is None else f" +- {se:.3g}"))
        return "\n".join(lines)


def _json_safe(obj: Any) -> Any:
    """``obj`` with NaN/inf as None, numpy scalars as Python numbers and tuples as lists (for JSON)."""
    if type(obj) is float:  # the common leaf, first
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if obj.ndim and (obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and bool(np.isfinite(obj).all()))):
            return obj.tolist()  # Python bools / ints / finite floats already (nested lists for n-d)
        return [_json_safe(v) for v in obj.tolist()]
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(float(obj)) else None
    return obj


def _curves(builder, law, law_cov, vec_names, f_lo, f_hi, R=None, var_R=None):
    """``support_curve`` and ``iso10846`` from :mod:`ematk.update.curves`, else a delta-method fallback."""
    try:
        from .curves import iso10846_rows, support_curve
    except ImportError:  # pragma: no cover - before ematk.update.curves existed
        return _fallback_curves(builder, law, law_cov, vec_names, f_lo, f_hi)
    names = list(vec_names)
    cov = np.asarray(law_cov, float)
    if R is not None and var_R is not None:
        n = len(names)
        c2 = np.zeros((n + 1, n + 1))
        c2[:n, :n] = cov
        c2[n, n] = float(var_R)
        cov, names = c2, names + ["R"]
    curve = support_curve(law, cov, names, builder.beam, band=(f_lo, f_hi), R=R)
    rows = iso10846_rows(law, cov, names, builder.beam, f_lo, f_hi)
    return curve, rows


def _fallback_curves(builder, law, law_cov, vec_names, f_lo, f_hi):
    """Delta-method curves (temporary, until ``ematk.update.curves`` is on main)."""
    from ..beam.laws.curves import third_octave_centres

    scale = float(builder.beam.flexural_stiffness_scale)
    f_hz = np.geomspace(max(f_lo, 1.0), f_hi, 64)
    v0 = law.to_vector()

    def ev(vec, f):
        kk = law.with_vector(vec).k(2 * np.pi * f)
        return np.stack([kk.real / scale, kk.imag / kk.real, np.abs(kk)])

    def with_ci(f):
        y0 = ev(v0, f)
        Jc = []
        for i in range(v0.size):
            h = 1e-6 * abs(v0[i]) if v0[i] != 0 else 1e-9
            v = v0.copy()
            v[i] += h
            try:
                Jc.append((ev(v, f) - y0) / h)
            except Exception:  # noqa: BLE001 - a step out of a law's range (e.g. gamma0 < 0): no sensitivity
                Jc.append(np.zeros_like(y0))
        Jc = np.stack(Jc, axis=-1)  # (3, n_f, n_vec)
        var = np.einsum("cfi,ij,cfj->cf", Jc, law_cov, Jc)
        sd = np.sqrt(np.maximum(var, 0.0))
        return y0, sd

    y, sd = with_ci(f_hz)
    curve = {
        "f_hz": f_hz.tolist(),
        "kbar": y[0].tolist(),
        "kbar_ci95": np.stack([y[0] - 1.96 * sd[0], y[0] + 1.96 * sd[0]], axis=1).tolist(),
        "eta": y[1].tolist(),
        "eta_ci95": np.stack([y[1] - 1.96 * sd[1], y[1] + 1.96 * sd[1]], axis=1).tolist(),
        "k_t_n_per_m": y[2].tolist(),
        "k_t_ci95": np.stack([y[2] - 1.96 * sd[2], y[2] + 1.96 * sd[2]], axis=1).tolist(),
        "source": "ematk.update.identification (delta method; temporary until ematk.update.curves)",
    }
    fc = third_octave_centres(f_lo, f_hi)
    rows = []
    if fc.size:
        yc, sdc = with_ci(fc)
        for i, fm in enumerate(fc):
            k = yc[2, i]
            rows.append({"f_centre_hz": float(fm), "L_k_db": float(20 * np.log10(k)),
                         "L_k_ci95_db": [float(20 * np.log10(max(k - 1.96 * sdc[2, i], 1e-300))),
                                         float(20 * np.log10(k + 1.96 * sdc[2, i]))],
                         "k_t_n_per_m": float(k), "eta": float(yc[1, i]),
                         "eta_ci95": [float(yc[1, i] - 1.96 * sdc[1, i]), float(yc[1, i] + 1.96 * sdc[1, i])]})
    return curve, rows


def _loading_check(b: IsolatorBuilder, values: Mapping[str, float], frf: FRF, bmask: np.ndarray,
                   lines: np.ndarray, leakage: bool) -> dict[str, Any]:
    """Chi-square of both accelerometer loadings at ``values`` on the fitted lines, and the one chosen.

    The floor of the fit (:func:`~ematk.update.noise.noise_floor`, plus the window's finite-record
    bias when ``leakage``); one model evaluation per loading.
    """
    from .noise import averages_from_metadata, leakage_relative, leakage_variance, noise_floor

    d = np.asarray(frf.data)[bmask]
    coh = None if frf.coherence is None else np.broadcast_to(np.asarray(frf.coherence), frf.shape)[bmask]
    var = noise_floor(d, coh, averages_from_metadata(frf.metadata)).var
    if leakage:
        eps = leakage_relative(np.asarray(frf.f)[bmask], b.window_tau)
        if eps > 0:
            var = var + leakage_variance(d, eps)
    f_fit = np.asarray(frf.f)[bmask][lines]
    d_fit, v_fit = d[lines], np.broadcast_to(var, d.shape)[lines]
    out: dict[str, Any] = {}
    for dofs in ACCELEROMETER_DOFS:
        h = b.with_accelerometer_dofs(dofs)(values, f_fit)
        r2 = np.abs(h - d_fit) ** 2 / v_fit  # Re and Im components, each of variance v
        out[dofs] = float(np.sum(r2[np.isfinite(r2)]))
    # an inadequate model's chi-square moves by more than LOADING_DELTA_CHI2 for any small change of the model
    # (there the difference is no likelihood ratio): the switch also needs 1 % of the chi-square
    margin = max(LOADING_DELTA_CHI2, 0.01 * out["measured"])
    out["chosen"] = "translational" if out["translational"] < out["measured"] - margin else "measured"
    return out


def continuation_covariance(law: Any, vec_names: Sequence[str], sigma: float) -> np.ndarray:
    """Model-form covariance of a ``bands`` law's knots: the causal or the frozen reading of windowed data.

    An exponential window shows the mount at ``omega - i sigma`` (``sigma = 1/tau_w`` [1/s]).  The
    identification continues the ``bands`` curve there to first order as a causal mount would be
    (:class:`~ematk.beam.laws.library.ContinuedBandsLaw`); a mount that follows no causal law (e.g. a
    power law in f for stiffness and loss factor) is seen at its real-axis value instead.  The data
    cannot tell the two apart, and the fitted curves differ by ``delta k = i sigma dk/domega``:
    ``delta k' = Re delta k`` and ``delta eta = (Im delta k - eta Re delta k) / k'`` at each knot.
    That difference is added as one fully correlated standard deviation, ``delta delta^T``, on the
    law's vector (``k_knots[i]`` [N/m], ``eta_knots[i]`` [-]), so the curve and the ISO rows carry it.
    Measured (bench_update power case, 8 draws): eta at 100 Hz biased +0.9 % against a stated 0.51 %;
    the term is 0.53 % there (sigma = 5 1/s, slope d ln k'/d ln f = 0.08).

    Parameters
    ----------
    law : BandsLaw
        The identified curve.
    vec_names : sequence of str
        Names of the law vector (``k_knots[i]``, ``eta_knots[i]``).
    sigma : float
        Decay rate of the window [1/s].

    Returns
    -------
    ndarray, shape (n, n)
    """
    names = list(vec_names)
    fk = np.asarray(law.f_knots, float)
    w = 2 * np.pi * fk
    k = np.asarray(law.k(w), complex)
    dk = 1j * float(sigma) * np.asarray(law.dk_domega(w), complex)
    ks = k.real
    eta = k.imag / ks
    d_ks = dk.real
    d_eta = (dk.imag - eta * dk.real) / ks
    delta = np.zeros(len(names))
    for i in range(fk.size):
        for name, val in ((f"k_knots[{i}]", d_ks[i]), (f"eta_knots[{i}]", d_eta[i])):
            if name in names:
                delta[names.index(name)] = val
    return np.outer(delta, delta)


def band_centre(f: np.ndarray, data: np.ndarray) -> float:
    """Geometric centre [Hz] of the resonances of a measured FRF (of its band without peaks).

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Lines [Hz], > 0.
    data : ndarray, complex, shape (n_f, n_out, n_in)
        Measured FRF.

    Returns
    -------
    float
        ``exp(mean(ln f_peak))`` of the picked resonances, else ``sqrt(f_min f_max)`` [Hz].
    """
    from .start import pick_peaks

    f = np.asarray(f, dtype=float)
    try:
        fp, _ = pick_peaks(f, np.asarray(data), n_max=40)
    except Exception:  # noqa: BLE001 - no peak picking possible (too few lines): the band's centre
        fp = np.zeros(0)
    fp = np.asarray(fp, dtype=float)
    fp = fp[np.isfinite(fp) & (fp > 0)]
    if fp.size:
        return float(np.exp(np.mean(np.log(fp))))
    return float(np.sqrt(max(f[0], 1e-3) * f[-1]))


def _law_start(law: str, base: Mapping[str, float], builder: IsolatorBuilder, f1: float,
               f_centre: float | None = None) -> dict[str, float]:
    """Start of a law from the hysteretic fit ``base`` (kbar, gamma, R, x1, x2).

    Viscous: ``c = gamma k0 / omega_c`` at the band centre ``f_centre`` [Hz]
    (:func:`band_centre`, default ``f1``), the damping coefficient with the
    hysteretic loss factor there (``eta = omega c / k0``), so the viscous
    loss factor runs through the hysteretic one in the middle of the
    resonances that carry the chi-square.
    """
    out = {k: base[k] for k in ("kbar", "R", "x1", "x2") if k in base}
    gamma = float(np.clip(base.get("gamma", 0.1), 0.01, 0.5))
    k0 = float(base["kbar"]) * float(builder.beam.flexural_stiffness_scale)
    if law == "viscous":
        out["c"] = gamma * k0 / (2 * np.pi * float(f_centre if f_centre else f1))
    elif law == "fractional":
        from ..beam.laws import FractionalLaw, fractional_eta_max

        alpha = 0.5
        # d giving the hysteretic loss factor as the loss peak, the peak at f1, storage kbar there
        ds = np.geomspace(1.001, 100.0, 400)
        em = np.array([fractional_eta_max(d, alpha, 1.0)[0] for d in ds])
        d = float(ds[np.argmin(np.abs(em - gamma))])
        tau = d ** (-1.0 / (2 * alpha)) / (2 * np.pi * f1)
        kr = float(FractionalLaw(1.0, d, tau, alpha).k(2 * np.pi * f1).real)
        out.update({"kbar": float(base["kbar"]) / kr, "d": d, "tau": tau, "alpha": alpha})
    else:
        out["gamma"] = gamma
    return out


#: A law parameter (or kbar) whose standard error exceeds this fraction of its value is not determined by
#: the data: a candidate law with one is dropped from the law choice (``law_scores[i]["dropped"]``).
REL_STDERR_MAX = 0.5


def _split_modes(builder: IsolatorBuilder, values: Mapping[str, float], f_max: float) -> np.ndarray | None:
    """Natural frequencies [Hz] up to ``f_max`` of ``builder`` at ``values`` (the band-split edges), or None.

    Taken at the candidate's optimum, before the adequacy polish moves it by a fraction of a standard error
    (the edges are log-equal splits of the span of the modes: a relative shift of the modes of ~1e-6).
    """
    try:
        return np.asarray(builder.modes(values, float(f_max))[0], dtype=float)
    except (ImportError, AttributeError, TypeError, ValueError):  # as fit.update without them: no mode span
        return None


def _stopped(r: Any) -> bool:
    """Whether the polish of an update result stopped at its evaluation limit (lmfit: aborted, ier -1)."""
    mr = getattr(r, "minimizer_result", None)
    return mr is not None and (bool(getattr(mr, "aborted", False)) or getattr(mr, "ier", None) == -1)


def candidate_problem(r: Any, law: str) -> str | None:
    """Why a fitted candidate law cannot be the identified one (``None``: it can).

    Parameters
    ----------
    r : ematk.update.UpdateResult
        The candidate's fit.
    law : str
        Its law name (:data:`~ematk.update.isolator.LAW_PARAMS`).

    Returns
    -------
    str or None
        ``"no convergence: ..."`` when the least-squares polish failed or
        could not estimate its error bars (a singular or ill-conditioned
        curvature: the data do not fix the parameters) other than by reaching
        its evaluation limit; ``"not identifiable: ..."`` when a law parameter
        or kbar has no finite standard error (the stated, sandwich one) or one
        above :data:`REL_STDERR_MAX` of its value.
    """
    mr = getattr(r, "minimizer_result", None)
    aborted = _stopped(r)
    # a polish stopped at its evaluation limit is judged by its parameters' errors (below): its chi-square
    # only overstates the optimum's, so a candidate that wins the BIC choice that way would win it converged
    if mr is not None and not aborted and not (bool(getattr(mr, "success", True))
                                               and bool(getattr(mr, "errorbars", True))):
        return f"no convergence: {getattr(r, 'message', '') or 'the polish did not converge'}"
    for n in ("kbar",) + tuple(LAW_PARAMS.get(law, ())):
        if n not in getattr(r, "var_names", ()):
            continue
        v, se = float(r.values[n]), r.stderr.get(n)
        if se is None or not np.isfinite(se):
            return f"not identifiable: no finite standard error of {n}"
        if abs(v) > 0 and float(se) > REL_STDERR_MAX * abs(v):
            return (f"not identifiable: {n} = {v:.4g} +- {float(se):.2g} "
                    f"({100 * float(se) / abs(v):.0f} % > {100 * REL_STDERR_MAX:.0f} %)")
    return None


def default_bands_knots(f: np.ndarray, data: np.ndarray, per_decade: float | None = None) -> np.ndarray:
    """Knots [Hz] of the ``bands`` law over the fitted lines ``f``: from the lowest resonance to the top line.

    The lowest picked resonance (:func:`ematk.update.pick_peaks`, half-power
    loss factor below :data:`BANDS_PEAK_ETA_MAX`) over :data:`BANDS_LOW_FACTOR`,
    at most ``f[-1] / 10`` and at least ``f[0]`` (every knot within the lines), to ``f[-1]``, log-spaced with
    ``per_decade`` knots a decade (default
    :data:`~ematk.update.isolator.BANDS_PER_DECADE`; :func:`~ematk.update.isolator.bands_knots`).
    One more knot at ``f[0]`` when that range starts above it: the
    quasi-static lines below the rigid-body modes on the mounts carry the
    support's low-frequency stiffness with little resolution (measured: held
    constant below 52 Hz, the power-law mount left chi2/dof = 2.4 at 1-32 Hz).

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Fitted lines [Hz], increasing, > 0.
    data : ndarray, complex, shape (n_f, n_out, n_in)
        Measured FRF at those lines.
    per_decade : float, optional
        Knots per decade.
    """
    from .isolator import BANDS_PER_DECADE
    from .start import pick_peaks

    f = np.asarray(f, dtype=float)
    try:
        fp, eta = pick_peaks(f, np.asarray(data), n_max=40)
    except Exception:  # noqa: BLE001 - no peak picking possible: the band's top two decades
        fp, eta = np.zeros(0), np.zeros(0)
    fp, eta = np.asarray(fp, float), np.asarray(eta, float)
    ok = np.isfinite(fp) & (fp > 0) & np.isfinite(eta) & (eta < BANDS_PEAK_ETA_MAX)
    lo = float(fp[ok].min()) / BANDS_LOW_FACTOR if np.any(ok) else float(f[-1]) / 100.0
    lo = max(min(lo, float(f[-1]) / 10.0), float(f[0]))  # within the lines (a band under a decade: from f[0])
    fk = bands_knots(lo, float(f[-1]), BANDS_PER_DECADE if per_decade is None else float(per_decade))
    if lo > BANDS_LOW_FACTOR * float(f[0]):  # one knot at the lowest line: the quasi-static lines follow the law too
        fk = np.concatenate([[float(f[0])], fk])
    return fk


def _check_user_knots(f_knots: Sequence[float], f_fit: np.ndarray) -> np.ndarray:
    """User knots [Hz] of the bands law: at least 3, increasing, within the fitted lines (else UpdateError)."""
    from .isolator import _check_knots

    fk = np.asarray(_check_knots(f_knots), float)
    lo, hi = float(f_fit[0]), float(f_fit[-1])
    if fk[0] < lo * (1 - 1e-9) or fk[-1] > hi * (1 + 1e-9):
        raise UpdateError(f"f_knots {fk[0]:g}..{fk[-1]:g} Hz reach outside the fitted lines {lo:g}..{hi:g} Hz")
    return fk


def identify_supports(
    frf: FRF,
    *,
    theory: str = "timoshenko",
    support_law: str = "auto",
    candidates: Sequence[str] = PARAMETRIC_LAWS,
    bands: str = "auto",
    f_knots: Sequence[float] | None = None,
    fixed_positions: bool = False,
    position_range: float = POSITION_RANGE_M,
    x_supports: Sequence[float] | None = None,
    theta_deg: float = 45.0,
    band: Sequence[float] | None = None,
    n_fit_lines: int = N_FIT_LINES,
    x_response: Sequence[float] | None = None,
    x_reference: Sequence[float] | None = None,
    window_tau: float | None = None,
    use_file_window: bool = True,
    accelerometer_mass: float | None = None,
    use_file_mass: bool = True,
    n_elements: int | None = None,
    global_stage: str | None = "multistart",
    n_starts: int = 8,
    objective: str = "noise",
    adequacy: bool = True,
    band_split: int = 2,
    coherence_weighting: bool = True,
    progress: bool = False,
    vary: Sequence[str] | None = None,
    max_nfev_per_param: int = 25,
    beam: Any = None,
    model_error_term: bool = True,
    accelerometer_dofs: str = "auto",
    parallel_candidates: bool = True,
) -> IsolatorResult:
    """Identify the supports of the beam from one measured FRF (see the module notes).

    Parameters
    ----------
    frf : ematk.FRF
        Measured FRF with the file's geometry (``metadata["nodes"]``), window and sensor mass.
    theory : {"timoshenko", "euler"}
        Beam theory of the model (default Timoshenko).
    support_law : {"auto", "hysteretic", "viscous", "fractional", "bands"}
        Transverse support law; ``"auto"`` fits every one of ``candidates`` and
        keeps the smallest BIC, then (``bands``) the non-parametric law.
        ``"bands"``: the non-parametric law, started from a hysteretic fit.
    candidates : sequence of str
        Parametric laws compared by ``"auto"``.
    bands : {"auto", "always", "never"}
        With ``support_law="auto"``: fit the ``bands`` law from the best
        parametric law's curve when that law is not adequate (``"auto"``), in
        every case (``"always"``) or never; it is chosen when its BIC (with its
        effective number of parameters) is the smallest.
    f_knots : sequence of float, optional
        Knots [Hz] of the ``bands`` law, within the fitted lines (default
        :func:`default_bands_knots`).
    fixed_positions : bool
        Keep the supports at ``x_supports`` (default: fitted within ``position_range``).
    position_range : float
        Half-width [m] of the fitted position range (default 0.005 m); doubled,
        up to 0.02 m, while an optimum sits on its edge
        (:func:`~ematk.update.positions.refit_positions`).
    x_supports : (float, float), optional
        Declared support positions [m] (default the Fig. 4 test, 0.05 m inside each end).
    theta_deg : float
        Support inclination [deg] (fixed).
    band : (float, float), optional
        Fitted band [Hz] (default every line above 0 Hz).
    n_fit_lines : int
        Line budget of the fit (:func:`~ematk.update.isolator.select_lines`; 0: all lines).
    x_response, x_reference, window_tau, use_file_window, accelerometer_mass, use_file_mass
        As for :meth:`ematk.update.PaperBeamBuilder.from_frf`.
    n_elements : int, optional
        Elements of the FE fallback (default 40 with Timoshenko, 18 with Euler).
    global_stage : {"multistart", "de", None}
        Global search of the first law (the others start from its optimum).
    n_starts : int
        Multi-start candidates.
    objective : str
        ``"noise"`` (default, see the module notes) or ``"complex"`` (today's
        relative objective; comma-separated terms allowed).
    adequacy : bool
        Judge the chosen model (:mod:`ematk.update.adequacy`).
    band_split : int
        Sub-bands of the band-split check.
    coherence_weighting : bool
        Coherence weights of the relative objectives.
    progress : bool
        Progress bars.
    vary : sequence of str, optional
        Parameters to vary (default: the law's, ``R`` and the positions unless
        fixed); names of other laws are ignored, and a law none of whose own
        parameters is named varies all of them.
    max_nfev_per_param : int
        Evaluation limit of each law's polish, per parameter (+1).
    beam : ematk.beam.Beam, optional
        The beam (default :meth:`ematk.beam.Beam.paper`).
    accelerometer_dofs : {"auto", "measured", "translational"}
        How the roving accelerometer's mass loads its point in the model: the
        measured direction only, or ``u`` and ``w`` (the rigid body it is;
        it matters for an axial channel at the beam's end, whose sensor also
        loads the tip in bending).  ``"auto"`` (default): the measured
        direction, switched to ``"translational"`` when that lowers the
        chi-square at the chosen law's optimum by more than
        :data:`LOADING_DELTA_CHI2` and by 1 % (the polish then refits with it).
    parallel_candidates : bool
        Fit the candidate laws after the first one on two cores when one is idle
        (:class:`~ematk.update.parallel.ForkedCall`; the same results as one after the other).
    model_error_term : bool
        Add the band-split model-error covariance
        (:func:`~ematk.update.covariance.model_error_covariance`) to the stated
        one (needs ``adequacy`` and ``band_split >= 2``).

    Returns
    -------
    IsolatorResult
    """
    from ..beam import Beam
    from .builder import fig4_supports

    # ematk.update.update, looked up at call time (the package is loaded: it imports this module), so a
    # replaced ematk.update.update (tests) is the one called
    update = getattr(sys.modules[__package__], "update", _fit_update)

    t0 = time.perf_counter()
    if theory not in THEORY_NAMES:
        raise UpdateError(f"theory must be one of {', '.join(THEORY_NAMES)}, got {theory!r}")
    if support_law not in SUPPORT_LAW_CHOICES:
        raise UpdateError(f"support_law must be one of {', '.join(SUPPORT_LAW_CHOICES)}, got {support_law!r}")
    if bands not in BANDS_CHOICES:
        raise UpdateError(f"bands must be one of {', '.join(BANDS_CHOICES)}, got {bands!r}")
    if support_law == "auto":
        laws = list(candidates)
    elif support_law == "bands":
        laws = ["hysteretic"]  # the start of the bands fit
    else:
        laws = [support_law]
    bad = [c for c in laws if c not in PARAMETRIC_LAWS]
    if bad or not laws:
        raise UpdateError(f"candidate laws must be among {', '.join(PARAMETRIC_LAWS)}, got {list(candidates)}")
    bands_mode = "always" if support_law == "bands" else (bands if support_law == "auto" else "never")
    if vary is not None:
        known = {"kbar", "R", "theta", "x1", "x2"} | {n for names in LAW_PARAMS.values() for n in names}
        unknown = sorted(set(vary) - known)
        if unknown:
            raise UpdateError(f"unknown parameter(s) {unknown} to vary (known: {', '.join(sorted(known))})")
    if accelerometer_dofs not in ("auto",) + ACCELEROMETER_DOFS:
        raise UpdateError(f"accelerometer_dofs must be one of auto, {', '.join(ACCELEROMETER_DOFS)}, "
                          f"got {accelerometer_dofs!r}")
    if "hysteretic" in laws:  # the hysteretic fit starts the others
        laws = ["hysteretic"] + [c for c in laws if c != "hysteretic"]
    xs = tuple(x_supports) if x_supports is not None else fig4_supports(float(Beam.paper().L))
    kw: dict[str, Any] = {"theta_deg": theta_deg, "x_supports": xs, "theory": theory, "law": laws[0],
                          "position_range": 0.0 if fixed_positions else position_range,
                          "accelerometer_dofs": "measured" if accelerometer_dofs == "auto" else accelerometer_dofs}
    if n_elements is not None:
        kw["n_elements"] = int(n_elements)
    if beam is not None:
        kw["beam"] = beam
    builder = IsolatorBuilder.from_frf(frf, x_response=x_response, x_reference=x_reference, window_tau=window_tau,
                                       use_file_window=use_file_window, accelerometer_mass=accelerometer_mass,
                                       use_file_mass=use_file_mass, **kw)
    objective_t = tuple(t.strip() for t in str(objective).split(",") if t.strip())
    bmask = _band_mask(frf.f, band) & (frf.f > 0)
    if not np.any(bmask):
        raise UpdateError(f"band {band} holds no line of the FRF")
    f_b = np.asarray(frf.f)[bmask]
    d_b = np.asarray(frf.data)[bmask]
    lines = select_lines(f_b, d_b, int(n_fit_lines))
    fk_user = None if f_knots is None else _check_user_knots(f_knots, f_b[lines])
    weight = None
    if frf.coherence is not None:
        from .objectives import coherence_weights

        weight = coherence_weights(np.broadcast_to(frf.coherence, frf.shape)[bmask], d_b.shape)
    sv = builder.start_values(f_b, d_b, weight)
    f1 = builder.f_ref
    f_centre = band_centre(f_b, d_b)
    common = dict(objective=objective_t, band=tuple(band) if band is not None else None, lines=lines,
                  coherence_weighting=coherence_weighting, progress=progress, modal_table=False,
                  leakage_floor=True)
    fits: dict[str, Any] = {}
    builders: dict[str, IsolatorBuilder] = {}
    wmsgs: list[str] = []
    L_beam = float(builder.beam.L)
    pos_hw = 0.0 if fixed_positions else float(builder.position_range)  # half-width [m] of the position range
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UpdateWarning)
        def fit_law(i: int, law: str, pos_hw: float) -> tuple:
            """Candidate ``law`` (the ``i``-th): its fit, builder and position half-width [m] after it."""
            b = builder.with_law(law)
            b.f_ref = f1
            v_law = None
            if vary is not None:
                v_law = [n for n in vary if n in set(b.law_param_names) | {"R", "theta", "x1", "x2"}]
                if not set(v_law) & set(LAW_PARAMS[law]):
                    v_law += list(LAW_PARAMS[law])
                if "kbar" not in v_law and "kbar" in vary:
                    v_law.append("kbar")
            params = b.default_params(vary=v_law, fixed_positions=fixed_positions)
            if pos_hw > b.position_range:  # an earlier candidate widened the position range
                params = widen_position_bounds(params, b.x_supports, pos_hw, L_beam)
            if i == 0 or "hysteretic" not in fits:
                start = dict(sv) if law == "hysteretic" else b.start_values(f_b, d_b, weight)
                if start.get("kbar"):
                    kb = float(start["kbar"])
                    params["kbar"].set(min=max(params["kbar"].min, kb / BASIN_FACTOR),
                                       max=min(params["kbar"].max, kb * BASIN_FACTOR))
                gs = global_stage
            else:
                start = _law_start(law, fits["hysteretic"].values, b, f1, f_centre)
                gs = None
            res = update(frf, b, params, start=start, global_stage=gs, n_starts=n_starts, adequacy=False,
                         band_split=0, model_frf_lines="fit", max_nfev=max_nfev_per_param * (len(params) + 1),
                         **common)
            if pos_hw > 0:  # a support on its range's edge: refit with a wider range (ematk.update.positions)
                def _refit(p_, st_, b=b):
                    return update(frf, b, p_, start=st_, global_stage=None, adequacy=False, band_split=0,
                                  model_frf_lines="fit", max_nfev=max_nfev_per_param * (len(p_) + 1), **common)

                res, params, pos_hw = refit_positions(_refit, params, res, b.x_supports, L_beam, pos_hw)
            return res, b, pos_hw

        # the first candidate starts the others (from its optimum, within the position range it ended with);
        # the others are independent of each other: their first half in a forked child on the second core
        # while this process fits the second half (:class:`~ematk.update.parallel.ForkedCall`; the same fits
        # one after the other without an idle core)
        res, b, pos_hw = fit_law(0, laws[0], pos_hw)
        fits[laws[0]], builders[laws[0]] = res, b
        rest = list(enumerate(laws))[1:]
        hw_first = pos_hw
        n_child = len(rest) // 2 if parallel_candidates else 0
        # the band-split edges of the chosen law come from its modes at the candidate's optimum
        # (:func:`_split_modes`); this process computes those of its own last candidate while the child may
        # still be fitting (the child's law is usually the slower one: the wait costs nothing then)
        split_modes: dict[str, np.ndarray | None] = {}
        f_top = float(f_b[lines].max())
        theirs: list = []
        if n_child:
            with ForkedCall(lambda: [fit_law(i, law, hw_first) for i, law in rest[:n_child]]) as child:
                mine = [fit_law(i, law, hw_first) for i, law in rest[n_child:]]
                if child.forked and adequacy and band_split > 1 and mine:
                    split_modes[rest[-1][1]] = _split_modes(mine[-1][1], mine[-1][0].values, f_top)
                theirs = child.result()
        else:
            mine = [fit_law(i, law, hw_first) for i, law in rest]
        for (_i, law), (res, b, hw) in zip(rest, theirs + mine):
            fits[law], builders[law] = res, b
            pos_hw = max(pos_hw, hw)
        n_values = None
        scores = []
        for law in laws:
            r = fits[law]
            k = len(r.var_names)
            n_values = r.chi2_dof + k
            bic = float(r.chi2_total + k * math.log(max(n_values, 2)))
            scores.append({"law": law, "n_params": k, "chi2": float(r.chi2_total),
                           "chi2_reduced": float(r.chi2_reduced), "bic": bic, "chosen": False,
                           "dropped": candidate_problem(r, law) if len(laws) > 1 else None})
        # the smallest BIC among the candidates whose parameters the data determine; a candidate that fails
        # (no convergence, parameters not identifiable) is dropped with the reason in law_scores and the
        # next one tried; when every one fails, the smallest BIC is kept (and the result says it failed)
        order = sorted(scores, key=lambda s: s["bic"] if np.isfinite(s["bic"]) else np.inf)
        viable = [s for s in order if not s["dropped"]]
        best = viable[0] if viable else order[0]
        loading = None
        if accelerometer_dofs == "auto" and builder.accelerometer_mass > 0:
            loading = _loading_check(builders[best["law"]], fits[best["law"]].values, frf, bmask, lines,
                                     leakage=bool(common.get("leakage_floor")))
            if loading["chosen"] != "measured":
                builders = {k: v.with_accelerometer_dofs(loading["chosen"]) for k, v in builders.items()}
                split_modes.clear()  # (of the other builders: computed again below, as without a second core)
        while True:
            law = best["law"]
            b = builders[law]
            r = fits[law]
            if not adequacy or support_law == "bands":  # (explicit bands: the parametric fit is only its start)
                break
            p2 = r.params.copy()
            if band_split > 1 and law not in split_modes:
                split_modes[law] = _split_modes(b, r.values, f_top)
            r2 = update(frf, b, p2, start=None, global_stage=None, adequacy=True, band_split=band_split,
                        max_nfev=4 * (len(r.var_names) + 1), runaway_reference=dict(sv),
                        split_mode_f=split_modes.get(law), **common)
            if _stopped(r2) and not _stopped(r) and bool(getattr(r.minimizer_result, "success", False)):
                # the candidate converged but the short re-run from its optimum stopped at its small evaluation
                # limit (tolerance not met again): once more with the candidate's own budget, so that a converged
                # law is not reported as a failed update (measured: 100-400 Hz of 3Z+ on measurements/, exit 1)
                r2 = update(frf, b, r2.params.copy(), start=None, global_stage=None, adequacy=True,
                            band_split=band_split, max_nfev=max_nfev_per_param * (len(r.var_names) + 1),
                            runaway_reference=dict(sv), split_mode_f=split_modes.get(law), **common)
            # the polish from the optimum: r2 is the chosen law's result, with the adequacy verdict and the
            # model FRFs at every line
            r2.start_values = dict(r.start_values) or dict(sv)
            r = r2
            why = candidate_problem(r2, law) if len(laws) > 1 and viable else None
            rest = [s for s in viable if s is not best and not s["dropped"]]
            if why is None or not rest:
                break
            best["dropped"] = why
            best = rest[0]
        if bands_mode == "always" or (bands_mode == "auto" and adequacy and r.adequate is False):
            # the non-parametric law from the best parametric law's curve; chosen by the same score
            fk = fk_user if fk_user is not None else default_bands_knots(f_b[lines], d_b[lines])
            bb = b.with_law("bands", f_knots=fk)  # b: the chosen law's builder (its accelerometer loading)
            bb.f_ref = f1
            pb = bb.default_params(fixed_positions=fixed_positions)
            if pos_hw > bb.position_range:
                pb = widen_position_bounds(pb, bb.x_supports, pos_hw, L_beam)
            n_var_b = sum(1 for p_ in pb.values() if p_.vary)
            start_b = bb.bands_start(b.law(r.values), r.values)
            rb = update(frf, bb, pb, start=start_b, global_stage=None, adequacy=adequacy, band_split=0,
                        max_nfev=max_nfev_per_param * (n_var_b + 1), runaway_reference=dict(sv), **common)
            rb.start_values = dict(start_b)
            nb = list(rb.var_names)
            P = bb.penalty_matrix(nb)
            edf = (effective_dof(rb.covariance_fisher, P.T @ P) if rb.covariance_fisher is not None
                   else float(len(nb)))
            n_values = rb.chi2_dof + len(nb)
            sb = {"law": "bands", "n_params": edf, "n_knots": len(fk), "n_params_raw": len(nb),
                  "chi2": float(rb.chi2_total), "chi2_reduced": float(rb.chi2_reduced),
                  "bic": float(rb.chi2_total + edf * math.log(max(n_values, 2))), "chosen": False,
                  "dropped": candidate_problem(rb, "bands") if support_law != "bands" else None}
            if support_law != "bands" and adequacy and not sb["dropped"] and rb.adequate is False:
                # a curve that follows any mount does not reach the floor either: the model error is not the
                # mount law's (measured: a 6 g sensor declared as 4 g; bands chosen by BIC at chi2/dof 91-102
                # bent eta@1000 by +7.6 %, 0/4 covered, where the parametric law with its model-error term
                # covers), so the flexible curve would absorb it
                sb["dropped"] = ("not adequate either (chi-square above the floor): the model error is not the "
                                 "mount law's")
            scores.append(sb)
            fits["bands"], builders["bands"] = rb, bb
            if support_law == "bands" or (not sb["dropped"] and sb["bic"] < best["bic"]):
                best, b, r = sb, bb, rb
        best["chosen"] = True
    law = best["law"]
    wmsgs.extend(r.warnings)
    names = list(r.var_names)
    cov = r.covariance if r.covariance is not None else np.diag(
        [(r.stderr.get(n) or 0.0) ** 2 for n in names])
    cov = 0.5 * (np.asarray(cov, float) + np.asarray(cov, float).T)
    stderr_kind = r.stderr_kind
    stderr = {n: r.stderr.get(n) for n in names}
    model_error = None
    split = ((r.adequacy or {}).get("checks") or {}).get("band_split") if r.adequacy else None
    if model_error_term and split and split.get("sub_bands"):
        M = model_error_covariance(split["sub_bands"], names, r.values, cov)
        if np.any(M > 0):
            cov = cov + M
            sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
            stderr = {n: (None if stderr.get(n) is None else float(v)) for n, v in zip(names, sd)}
            model_error = {n: float(np.sqrt(max(M[i, i], 0.0))) for i, n in enumerate(names)}
            stderr_kind += "; plus the band-split model-error term (sub-band spread beyond noise)"
    lawobj = b.law(r.values)
    Jl, vec_names = b.law_jacobian(names, r.values)
    law_cov = Jl @ cov @ Jl.T
    law_cov = 0.5 * (law_cov + law_cov.T)
    if law == "bands" and getattr(b, "window_tau", None):
        law_cov = law_cov + continuation_covariance(lawobj, vec_names, 1.0 / float(b.window_tau))
        stderr_kind += ("; the curve also carries the bands law's continuation term (causal or frozen "
                        "reading of the windowed data)")
    x_sup = [float(r.values.get("x1", b.x_supports[0])), float(r.values.get("x2", b.x_supports[1]))]
    params = {n: {"value": float(r.values[n]), "stderr": (None if stderr.get(n) is None else float(stderr[n]))}
              for n in names}
    f_fit = f_b[lines]
    cov = 0.5 * (np.asarray(cov, float) + np.asarray(cov, float).T)
    var_R = None
    if "R" in names:
        var_R = float(cov[names.index("R"), names.index("R")])
    curve, rows = _curves(b, lawobj, law_cov, vec_names, float(f_fit[0]), float(f_fit[-1]),
                          R=float(r.values["R"]), var_R=var_R)
    return IsolatorResult(
        update=r, builder=b, support_law=law, beam_theory=theory, law=lawobj, law_cov=law_cov,
        law_vector_names=list(vec_names), x_supports_m=x_sup, params=params, stderr_kind=stderr_kind,
        law_scores=scores, support_curve=curve, iso10846=rows, adequate=r.adequate, adequacy=r.adequacy,
        fit_lines=int(lines.sum()), wall_time=time.perf_counter() - t0, warnings=wmsgs,
        model_error_stderr=model_error, accelerometer_dofs=b.accelerometer_dofs, accelerometer_check=loading,
    )


_ = LAW_PARAMS  # re-exported names used by the docs
