"""How good and how well determined a fit is: FRAC, residual per band, the
sensitivity SVD and the warnings of :func:`ematk.update.update`.

Every function here looks at a finished (or candidate) fit; nothing here
changes parameter values.  The warnings are collected as strings (they go
into :attr:`ematk.update.UpdateResult.warnings` and the text/JSON reports)
and issued as :class:`UpdateWarning` by :func:`ematk.update.update`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "UpdateWarning",
    "FRAC_POOR_FIT",
    "frac",
    "band_residuals",
    "sensitivity_svd",
    "identifiability_warnings",
    "poor_fit_warning",
]

#: FRAC [-] below which :func:`ematk.update.update` flags a fit as poor (``UpdateResult.poor_fit``).
FRAC_POOR_FIT = 0.9


class UpdateWarning(UserWarning):
    """An update result is doubtful (unidentifiable parameters, no convergence ...)."""



# ------------------------------------------------------ goodness of fit
def frac(model: np.ndarray, test: np.ndarray) -> np.ndarray:
    """Frequency response assurance criterion per channel.

    ``FRAC = |sum(conj(H_t) H_m)|^2 / (sum |H_t|^2 * sum |H_m|^2)`` over the
    frequency axis; 1 for identical shapes and scale-independent.

    Parameters
    ----------
    model, test : ndarray, complex, shape (n_f, n_out, n_in)

    Returns
    -------
    ndarray, float, shape (n_out, n_in)
        FRAC values [-] in 0..1.
    """
    num = np.abs(np.sum(np.conj(test) * model, axis=0)) ** 2
    den = np.sum(np.abs(test) ** 2, axis=0) * np.sum(np.abs(model) ** 2, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def band_residuals(
    f: np.ndarray, model: np.ndarray, test: np.ndarray, edges: Sequence[float] | None = None
) -> list[dict[str, float]]:
    """Normalised residual ``||H_m - H_t|| / ||H_t||`` in frequency bands.

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz].
    model, test : ndarray, complex, shape (n_f, n_out, n_in)
    edges : sequence of float, optional
        Band edges [Hz]; default octave bands (powers of two times 1 Hz)
        covering ``f``.

    Returns
    -------
    list of dict
        ``{"f_min": ..., "f_max": ..., "n_lines": ..., "residual": ...}`` per
        non-empty band, ``residual`` dimensionless (0 = perfect match).
    """
    f = np.asarray(f, dtype=float)
    if edges is None:
        lo = max(f[0], 1e-3)
        k0 = int(np.floor(np.log2(lo)))
        k1 = int(np.ceil(np.log2(max(f[-1], lo) * (1 + 1e-12))))
        edges = [2.0**k for k in range(k0, k1 + 1)]
        edges[0] = min(edges[0], f[0])
    edges = np.asarray(edges, dtype=float)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (f >= a) & ((f < b) | ((b == edges[-1]) & (f <= b)))
        if not np.any(sel):
            continue
        num = np.sqrt(np.sum(np.abs(model[sel] - test[sel]) ** 2))
        den = np.sqrt(np.sum(np.abs(test[sel]) ** 2))
        out.append(
            {
                "f_min": float(a),
                "f_max": float(b),
                "n_lines": int(sel.sum()),
                "residual": float(num / den) if den > 0 else float("nan"),
            }
        )
    return out


# ------------------------------------------------- identifiability
def sensitivity_svd(
    residual: Callable[[Mapping[str, float]], np.ndarray],
    values: Mapping[str, float],
    names: Sequence[str],
    r0: np.ndarray | None = None,
    rel_step: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Singular values of the relative sensitivity matrix ``dr / d ln p``.

    Parameters
    ----------
    residual : callable
        ``values -> residual vector`` (all parameter values).
    values : mapping
        Parameter values at which to linearise.
    names : sequence of str
        Parameters to perturb (forward differences, relative step
        ``rel_step``; absolute step ``rel_step`` for a zero value).
    r0 : ndarray, optional
        Residual at ``values`` (saves one evaluation).
    rel_step : float
        Relative finite-difference step [-].

    Returns
    -------
    s : ndarray, shape (n,)
        Singular values, decreasing.
    Vt : ndarray, shape (n, n)
        Right singular vectors (rows) in the order of ``names``.
    n_evals : int
        Residual evaluations used.
    """
    n_evals = 0
    if r0 is None:
        r0 = residual(values)
        n_evals += 1
    cols = []
    for n in names:
        v = dict(values)
        p = float(values[n])
        h = rel_step * abs(p) if p != 0 else rel_step
        v[n] = p + h
        r1 = residual(v)
        n_evals += 1
        scale = abs(p) if p != 0 else 1.0
        cols.append((r1 - r0) / h * scale)
    J = np.stack(cols, axis=1)
    _, s, Vt = np.linalg.svd(J, full_matrices=False)
    return s, Vt, n_evals


def identifiability_warnings(
    s: np.ndarray,
    Vt: np.ndarray,
    var_names: Sequence[str],
    best: Any,
    res: Any,
    corr_threshold: float,
    cond_threshold: float,
) -> tuple[float, np.ndarray, dict[str, float | None], list[str]]:
    """Condition number, correlations, standard errors and warnings at the solution.

    Parameters
    ----------
    s, Vt : ndarray
        Singular values and right singular vectors of :func:`sensitivity_svd`.
    var_names : sequence of str
        Varied parameters (order of ``Vt``'s columns).
    best : lmfit.Parameters
        Parameters of the polish (``stderr``, ``correl``, bounds).
    res : lmfit.minimizer.MinimizerResult
        The polish (``covar``, ``errorbars``, ``success``, ``message``).
    corr_threshold : float
        Warn when a |correlation| exceeds this [-].
    cond_threshold : float
        Warn when the relative sensitivity's condition number exceeds this [-].

    Returns
    -------
    cond : float
        Condition number of the relative sensitivity matrix [-].
    correl : ndarray, shape (n_var, n_var)
        Correlation matrix (NaN where not estimated).
    stderr : dict
        ``{name: standard error or None}`` [units of the parameter].
    messages : list of str
        Warnings: near-singular sensitivity, no standard errors, strong
        correlations, parameters at a bound, no convergence.
    """
    wmsgs: list[str] = []
    # explicit linearisation: lmfit's covariance is not a reliable singularity test (MINPACK
    # drops dependent columns and still reports finite errors for an exactly singular Jacobian)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    combo_vec = Vt[-1]
    if not np.isfinite(cond) or cond > cond_threshold:
        combo = " ".join(f"{c:+.3f}*ln({n})" for c, n in zip(combo_vec, var_names) if abs(c) > 0.05)
        wmsgs.append(
            f"parameters are not identifiable from these data: the relative sensitivity matrix is "
            f"near-singular (condition number {cond:.3g} > {cond_threshold:.3g}); poorly determined "
            f"combination: {combo}"
        )
    n_var = len(var_names)
    correl = np.full((n_var, n_var), np.nan)
    stderr: dict[str, float | None] = {}
    for i, n in enumerate(var_names):
        stderr[n] = None if best[n].stderr is None else float(best[n].stderr)
        correl[i, i] = 1.0
        for j, m in enumerate(var_names):
            if i != j and best[n].correl and m in best[n].correl:
                correl[i, j] = float(best[n].correl[m])
    if res.covar is None or not res.errorbars:
        wmsgs.append(
            "standard errors could not be estimated (singular or ill-conditioned covariance): "
            "parameters may be unidentifiable from these data"
        )
    for i in range(n_var):
        for j in range(i + 1, n_var):
            if np.isfinite(correl[i, j]) and abs(correl[i, j]) > corr_threshold:
                wmsgs.append(
                    f"parameters {var_names[i]!r} and {var_names[j]!r} are correlated "
                    f"({correl[i, j]:+.3f}, |r| > {corr_threshold}): the data constrain mainly a combination "
                    "of the two; their individual standard errors hold only if the model is right"
                )
    for n in var_names:
        p = best[n]
        span = p.max - p.min
        if np.isfinite(span) and span > 0 and min(p.value - p.min, p.max - p.value) < 1e-6 * span:
            wmsgs.append(f"parameter {n!r} = {p.value:.6g} is at its bound [{p.min:.6g}, {p.max:.6g}]")
    if not res.success:
        wmsgs.append(f"least-squares polish did not converge: {res.message}")
    return cond, correl, stderr, wmsgs


def poor_fit_warning(fracs: Sequence[np.ndarray], frac_threshold: float) -> tuple[bool, str | None]:
    """Whether the fit is poor (smallest FRAC of any channel below ``frac_threshold``) and the warning.

    Parameters
    ----------
    fracs : sequence of ndarray
        FRAC [-] per test FRF, each (n_out, n_in), in the fitted band.
    frac_threshold : float
        Smallest acceptable FRAC [-] (default of :func:`ematk.update.update`:
        :data:`FRAC_POOR_FIT`).

    Returns
    -------
    poor_fit : bool
        True also when no FRAC is finite.
    message : str or None
        The warning (None for a good fit).
    """
    frac_all = np.concatenate([np.ravel(x) for x in fracs]) if fracs else np.zeros(0)
    frac_min = float(np.min(frac_all)) if frac_all.size else float("nan")
    poor_fit = not (np.isfinite(frac_min) and frac_min >= frac_threshold)
    if not poor_fit:
        return False, None
    return True, (
        f"poor fit: FRAC {frac_min:.6g} < {frac_threshold:.6g} in the fitted band (the model does not "
        "reproduce the test; check the support positions, the window, the accelerometer mass and the "
        "band); the identified values and standard errors are not meaningful"
    )
