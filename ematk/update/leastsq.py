"""Levenberg-Marquardt with bounds, as :meth:`lmfit.Minimizer.leastsq` does it, without importing lmfit.

:func:`leastsq_fit` is lmfit 1.3's ``leastsq`` method step for step, so that
the polish of :func:`ematk.update.update` gives the same optimum, standard
errors and covariance as before while ``ematk update`` no longer imports
lmfit (1.5-2.5 s, issue 14 item 8):

* bounds by the MINUIT transformation of lmfit's ``Parameter.setup_bounds``:
  ``x = min + (sin(u) + 1) (max - min) / 2`` (both bounds), ``min - 1 +
  sqrt(u^2 + 1)`` (lower only), ``max + 1 - sqrt(u^2 + 1)`` (upper only);
* :func:`scipy.optimize.leastsq` (MINPACK ``lmdif``, forward differences)
  with lmfit's options: ``ftol = xtol = 1.5e-8``, ``gtol = 0``,
  ``epsfcn = 1e-10``, ``factor = 100``, ``maxfev = 2 max_nfev``;
* the evaluation limit as lmfit counts it (the solver may call the function
  ``max_nfev + 2`` times; the next call aborts the fit, the last point
  evaluated is the result, ``ier = -1``);
* covariance: MINPACK's ``cov_x`` in the internal coordinates, times
  ``g g^T`` (``g`` the transformation's gradient at the optimum), times the
  reduced chi-square; ``stderr = sqrt(diag)``, ``correl`` from it.

``tests/update/test_leastsq.py`` checks values, standard errors and
covariance against :func:`lmfit.minimize` itself.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LeastSqResult", "leastsq_fit", "to_internal", "from_internal", "scale_gradient"]

_TINY = 1.0e-15
#: lmfit's ``epsfcn`` of ``leastsq``: forward-difference step ``sqrt(epsfcn) |u|`` in the internal coordinates.
_EPSFCN = 1.0e-10


def to_internal(value: float, lo: float, hi: float) -> float:
    """Internal (unbounded) coordinate of ``value`` in ``[lo, hi]`` (lmfit's ``setup_bounds``)."""
    if lo == -math.inf and hi == math.inf:
        u = value
    elif hi == math.inf:
        u = float(np.sqrt((value - lo + 1.0) ** 2 - 1))
    elif lo == -math.inf:
        u = float(np.sqrt((hi - value + 1.0) ** 2 - 1))
    else:
        u = float(np.arcsin(2 * (value - lo) / (hi - lo) - 1))
    if abs(u) < _TINY:
        u = 0.0
    return float(u)


def from_internal(u: float, lo: float, hi: float) -> float:
    """External value of the internal coordinate ``u`` (lmfit's ``from_internal``)."""
    if lo == -math.inf and hi == math.inf:
        return float(u)
    if hi == math.inf:
        return float(lo - 1.0 + np.sqrt(u * u + 1))
    if lo == -math.inf:
        return float(hi + 1 - np.sqrt(u * u + 1))
    return float(lo + (np.sin(u) + 1) * (hi - lo) / 2.0)


def scale_gradient(u: float, lo: float, hi: float) -> float:
    """``d value / d u`` at ``u`` (lmfit's ``scale_gradient``)."""
    if lo == -math.inf and hi == math.inf:
        return 1.0
    if hi == math.inf:
        return float(u / np.sqrt(u * u + 1))
    if lo == -math.inf:
        return float(-u / np.sqrt(u * u + 1))
    return float(np.cos(u) * (hi - lo) / 2.0)


class _Abort(Exception):
    """The evaluation limit was reached (lmfit's ``AbortFitException``)."""


@dataclass
class LeastSqResult:
    """What :func:`leastsq_fit` returns: the attributes of :class:`lmfit.minimizer.MinimizerResult` ematk reads.

    Attributes
    ----------
    params : Parameters
        Copy of the input set at the optimum, with ``stderr`` and ``correl`` of the varied ones.
    var_names : list of str
    covar : ndarray or None
        Covariance of the varied parameters (scaled by ``redchi``), None when not estimated.
    success, errorbars, aborted : bool
    ier : int
        MINPACK's exit code (-1: aborted at the evaluation limit).
    message, lmdif_message : str
    nfev : int
        Evaluations as lmfit reports them.
    residual : ndarray
    chisqr, redchi : float
    ndata, nvarys, nfree : int
    init_vals : list of float
    init_values : dict
    method : str
    """

    params: Any
    var_names: list[str]
    covar: np.ndarray | None = None
    success: bool = False
    errorbars: bool = False
    aborted: bool = False
    ier: int = 0
    message: str = ""
    lmdif_message: str = ""
    nfev: int = 0
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    chisqr: float = math.nan
    redchi: float = math.nan
    ndata: int = 0
    nvarys: int = 0
    nfree: int = 0
    init_vals: list[float] = field(default_factory=list)
    init_values: dict[str, float] = field(default_factory=dict)
    method: str = "leastsq"


def leastsq_fit(fcn: Callable[[Any], np.ndarray], params: Any, max_nfev: int | None = None,
                batch: Callable[[list[dict[str, float]]], list[np.ndarray]] | None = None) -> LeastSqResult:
    """Minimise ``sum(fcn(params)**2)`` over the varied, unconstrained parameters within their bounds.

    Parameters
    ----------
    fcn : callable
        ``params -> residual vector`` (receives the working parameter set, values updated).
    params : Parameters or lmfit.Parameters
        Start point and bounds (not modified).
    max_nfev : int, optional
        Evaluation limit (default ``2000 (n_var + 1)``, as lmfit).
    batch : callable, optional
        ``[values dict, ...] -> [residual, ...]``, the same residual as ``fcn`` for several points at
        once (e.g. on two cores, :class:`ematk.update.parallel.ForkWorker`).  Given, the forward-difference
        Jacobian is formed here, exactly as MINPACK's ``fdjac2`` forms it inside ``lmdif`` (step
        ``sqrt(epsfcn) |u_j|``, ``(r(u + h e_j) - r(u)) / h``), its ``n`` columns in one call, and
        passed to ``lmder``: the same iterates as without it.

    Returns
    -------
    LeastSqResult
    """
    from scipy.optimize import leastsq

    work = copy.deepcopy(params)
    work.update_constraints()
    var_names, u0, init = [], [], []
    for name, p in work.items():
        p.stderr = None
        p.correl = None
        if p.expr is not None:
            p.vary = False
        if p.vary:
            var_names.append(name)
            u0.append(to_internal(float(p.value), float(p.min), float(p.max)))
            init.append(float(p.value))
        p.init_value = p.value
    bounds = [(float(work[n].min), float(work[n].max)) for n in var_names]
    nvar = len(var_names)
    limit = int(max_nfev) if max_nfev is not None else 2000 * (nvar + 1)
    state = {"nfev": -2, "last": None, "aborted": False}

    def set_values(u: np.ndarray) -> None:
        for name, val, (lo, hi) in zip(var_names, np.atleast_1d(u), bounds):
            work[name].value = from_internal(float(val), lo, hi)
        work.update_constraints()

    def residual(u: np.ndarray) -> np.ndarray:
        u = np.atleast_1d(u)
        set_values(u)
        state["nfev"] += 1
        state["last"] = u
        if state["nfev"] > limit:
            state["aborted"] = True
            raise _Abort
        out = np.asarray(fcn(work), dtype=np.float64).ravel()
        if not np.all(np.isfinite(out)):
            raise ValueError("the residual has NaN or infinite values")
        return out

    res = LeastSqResult(params=work, var_names=var_names, nvarys=nvar, init_vals=init,
                        init_values=dict(zip(var_names, init)))
    recent: dict[bytes, np.ndarray] = {}
    eps = float(np.sqrt(max(_EPSFCN, np.finfo(float).eps)))

    def residual_kept(u: np.ndarray) -> np.ndarray:
        out = residual(u)
        if len(recent) > 8:
            recent.clear()
        recent[np.atleast_1d(u).tobytes()] = out
        return out

    def jacobian(u: np.ndarray) -> np.ndarray:
        u = np.array(np.atleast_1d(u), dtype=float)
        if not state.get("checked"):
            # scipy's leastsq calls Dfun once before MINPACK starts, only to check its shape: no evaluation
            state["checked"] = True
            r_chk = recent.get(u.tobytes())
            return np.zeros((0 if r_chk is None else r_chk.size, nvar))
        r0 = recent.get(u.tobytes())
        if r0 is None:  # pragma: no cover - MINPACK evaluates every point it differentiates at first
            r0 = residual_kept(u)
        points, steps = [], []
        for j in range(nvar):
            temp = u[j]
            h = eps * abs(temp)
            if h == 0.0:
                h = eps
            uj = u.copy()
            uj[j] = temp + h
            steps.append(h)
            points.append(uj)
        # lmfit's evaluation limit, counted column by column: the column that exceeds it aborts the fit
        k_abort = limit - state["nfev"] + 1
        if k_abort <= nvar:
            state["nfev"] = limit + 1
            state["last"] = points[k_abort - 1]
            state["aborted"] = True
            raise _Abort
        vals = []
        for uj in points:
            set_values(uj)
            vals.append(work.valuesdict())
        state["nfev"] += nvar
        state["last"] = points[-1]
        cols = batch(vals)
        set_values(u)
        J = np.empty((r0.size, nvar))
        for j, (rj, h) in enumerate(zip(cols, steps)):
            rj = np.asarray(rj, dtype=np.float64).ravel()
            if not np.all(np.isfinite(rj)):
                raise ValueError("the residual has NaN or infinite values")
            J[:, j] = (rj - r0) / h
        return J

    fvec = None
    with np.errstate(all="ignore"):
        try:
            best, cov_int, info, errmsg, ier = leastsq(
                residual_kept if batch is not None else residual, np.asarray(u0, dtype=float),
                Dfun=jacobian if batch is not None else None, full_output=1, col_deriv=0, ftol=1.5e-8,
                xtol=1.5e-8, gtol=0.0, maxfev=2 * limit, epsfcn=_EPSFCN, factor=100, diag=None)
            fvec = np.asarray(info["fvec"], dtype=np.float64)
        except _Abort:
            best, cov_int, ier, errmsg = state["last"], None, -1, "Fit aborted."
        best = np.atleast_1d(np.asarray(best, dtype=float))
        state["nfev"] -= 1
        if state["nfev"] >= limit:
            state["nfev"] = limit - 1
        # the residual at the optimum: MINPACK returns it (fvec); lmfit evaluates it once more
        if fvec is not None:  # MINPACK's fvec is the residual at the returned point: no evaluation again
            set_values(best)
            state["nfev"] += 1
            r = fvec
        else:
            try:
                r = residual(best)
            except _Abort:  # pragma: no cover - lmfit's bookkeeping leaves room for this call
                r = fvec if fvec is not None else np.zeros(0)
    res.aborted = bool(state["aborted"])
    res.nfev = int(state["nfev"])
    res.residual = r
    res.chisqr = float((r**2).sum())
    res.ndata = int(r.size)
    res.nfree = res.ndata - nvar
    res.redchi = res.chisqr / max(1, res.nfree)
    res.ier = int(ier)
    res.lmdif_message = str(errmsg)
    res.success = ier in (1, 2, 3, 4)
    if ier in (1, 2, 3):
        res.message = "Fit succeeded."
    elif ier == 0:
        res.message = ("Invalid Input Parameters. I.e. more variables than data points given, tolerance < 0.0, "
                       "or no data provided.")
    elif ier == 4:
        res.message = "One or more variable did not affect the fit."
    elif ier == 5:
        res.message = f"Maximum number of function evaluations has been exceeded ({2 * limit})."
    elif ier == -1:
        res.message = f"Fit aborted: number of function evaluations > {limit}"
    else:
        res.message = "Tolerance seems to be too small."
    if res.aborted:
        res.success = False
    res.errorbars = cov_int is not None
    if res.errorbars:
        g = np.atleast_2d([scale_gradient(float(best[i]), *bounds[i]) for i in range(nvar)])
        covar = np.asarray(cov_int) * np.dot(g.T, g) * res.redchi
        res.covar = covar
        for p in work.values():
            p.stderr, p.correl = 0, None
        for i, name in enumerate(var_names):
            p = work[name]
            p.stderr = float(np.sqrt(covar[i, i]))
            p.correl = {}
            res.errorbars = res.errorbars and (p.stderr > 0.0)
            for j, n2 in enumerate(var_names):
                if j != i:
                    den = p.stderr * np.sqrt(covar[j, j])
                    if den == 0:
                        res.errorbars = False
                        continue
                    p.correl[n2] = float(covar[i, j] / den)
    else:
        res.message = f"{res.message} Could not estimate error-bars."
    return res
