"""Joint identification across the tests of one mount type: a two-stage random-effects model.

Each test ``i`` of a campaign gives an estimate ``theta_i`` of the shared
parameters (the identified ``params`` -- e.g. kbar, R, gamma -- or the support
law's vector, in log space where the law flags a parameter as log-scaled) with
its covariance ``C_i`` (the full ``law_cov`` when the row has it, else the
standard errors on the diagonal).  The second stage is the standard
random-effects model of multivariate meta-analysis (DerSimonian & Laird 1986;
Jackson, Riley & White 2011)::

    theta_i = mu + b_i + e_i,   b_i ~ N(0, T)  (mount-to-mount),   e_i ~ N(0, C_i)  (measurement)

* ``mu`` and ``T`` are estimated by restricted maximum likelihood (REML): the
  likelihood of the contrasts free of ``mu``, maximised over ``T = L L^T``
  (Cholesky factor, so ``T`` stays positive semi-definite);
  ``mu_hat = (sum W_i)^-1 sum W_i theta_i`` with ``W_i = (C_i + T)^-1`` and
  ``cov(mu_hat) = (sum W_i)^-1``; the 95 % interval uses Student's t with
  ``k - 1`` degrees of freedom (``k`` tests), which keeps its coverage for
  a few tens of tests;
* per parameter, the DerSimonian-Laird moment estimate of the between-test
  variance is reported as a check, with Cochran's ``Q`` (test of ``T = 0``,
  chi^2 with ``k - 1`` degrees of freedom, its p-value) and Higgins'
  ``I^2 = max(0, (Q - (k - 1)) / Q)``, the share of the scatter between tests
  that is not measurement noise;
* the per-test offsets are the best linear unbiased predictions (BLUPs)
  ``b_i = T W_i (theta_i - mu_hat)`` with their prediction-error covariance
  ``T - T W_i T + T W_i (sum W)^-1 W_i T`` (it accounts for ``mu_hat``).

Only the rows with status ``ok`` and the campaign's most frequent
``support_law`` enter; every other row is listed in ``excluded`` with the
reason.  Pure functions: no file, no plotting (``ematk batch --joint`` writes
``joint.json`` through :mod:`ematk.io` and the report section).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["MIN_TESTS", "dersimonian_laird", "joint_estimate", "reml"]

#: Fewest included tests for a joint estimate.
MIN_TESTS = 2
# bounds of log(sqrt(T_jj)) in standardised units (sd of the pooled values = 1)
_LOG_SD_MIN, _LOG_SD_MAX = math.log(1e-6), math.log(1e2)
# log-likelihood change below which a between-test variance is set to zero
_ZERO_TOL = 1e-3


def _finite(x: Any) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


# ------------------------------------------------------------------------------------ estimators
def dersimonian_laird(y: np.ndarray, v: np.ndarray) -> dict[str, float]:
    """Univariate DerSimonian-Laird estimate and Cochran's homogeneity test.

    Parameters
    ----------
    y : ndarray, shape (k,)
        Per-test estimates [unit of the parameter].
    v : ndarray, shape (k,)
        Their within-test variances [unit^2], positive.

    Returns
    -------
    dict
        ``tau2`` (between-test variance, >= 0), ``mu``, ``mu_stderr`` (at ``tau2``),
        ``Q``, ``df`` (= k - 1), ``p`` (chi^2 upper tail of ``Q``), ``I2`` [-].
    """
    from scipy.stats import chi2

    y, v = np.asarray(y, float), np.asarray(v, float)
    w = 1.0 / v
    ybar = float(np.sum(w * y) / np.sum(w))
    Q = float(np.sum(w * (y - ybar) ** 2))
    df = y.size - 1
    denom = float(np.sum(w) - np.sum(w ** 2) / np.sum(w))
    tau2 = max(0.0, (Q - df) / denom) if denom > 0 else 0.0
    ws = 1.0 / (v + tau2)
    mu = float(np.sum(ws * y) / np.sum(ws))
    return {"tau2": tau2, "mu": mu, "mu_stderr": float(1.0 / math.sqrt(np.sum(ws))), "Q": Q, "df": df,
            "p": float(chi2.sf(Q, df)) if df > 0 else float("nan"),
            "I2": max(0.0, (Q - df) / Q) if Q > 0 else 0.0}


def _tri(p: int) -> tuple[np.ndarray, np.ndarray]:
    return np.tril_indices(p)


def _T_from(x: np.ndarray, p: int) -> np.ndarray:
    L = np.zeros((p, p))
    L[_tri(p)] = x
    d = np.arange(p)
    L[d, d] = np.exp(L[d, d])
    return L @ L.T


def _profile(Y: np.ndarray, C: np.ndarray, T: np.ndarray):
    """(neg. REML log-likelihood, mu, S = sum W_i, W) at between-test covariance T."""
    V = C + T[None]
    W = np.linalg.inv(V)
    S = W.sum(axis=0)
    mu = np.linalg.solve(S, np.einsum("kij,kj->i", W, Y))
    r = Y - mu
    _, logdet_v = np.linalg.slogdet(V)
    _, logdet_s = np.linalg.slogdet(S)
    nll = 0.5 * (logdet_v.sum() + logdet_s + np.einsum("ki,kij,kj->", r, W, r))
    return float(nll), mu, S, W


def reml(Y: np.ndarray, C: np.ndarray, *, diagonal: bool = False) -> dict[str, np.ndarray]:
    """Multivariate random-effects REML estimate of ``mu`` and the between-test covariance ``T``.

    Parameters
    ----------
    Y : ndarray, shape (k, p)
        Per-test estimates (k tests, p parameters) [units of the parameters].
    C : ndarray, shape (k, p, p)
        Their within-test covariances, symmetric positive definite.
    diagonal : bool
        Diagonal ``T`` (independent mount-to-mount offsets per parameter) instead of
        the unstructured one.  With few tests and several parameters an unstructured
        ``T`` often ends on the edge of the positive semi-definite cone (rank-deficient,
        correlations +-1); the diagonal one does not.

    Returns
    -------
    dict
        ``mu`` (p,), ``mu_cov`` (p, p) = (sum W_i)^-1, ``T`` (p, p), ``W`` (k, p, p)
        = (C_i + T)^-1, ``nll`` (negative restricted log-likelihood at the optimum).
    """
    from scipy.optimize import minimize

    Y, C = np.asarray(Y, float), np.asarray(C, float)
    k, p = Y.shape
    # standardise: the optimiser works with O(1) numbers whatever the units
    centre = Y.mean(axis=0)
    scale = np.sqrt(Y.var(axis=0) + np.median(np.diagonal(C, axis1=1, axis2=2), axis=0))
    scale = np.where(scale > 0, scale, 1.0)
    Ys = (Y - centre) / scale
    Cs = C / (scale[:, None] * scale[None, :])[None]
    ntri = p * (p + 1) // 2
    diag_pos = np.array([i == j for i, j in zip(*_tri(p))])
    off = (0.0, 0.0) if diagonal else (None, None)  # equal bounds: L-BFGS-B holds the entry fixed
    bounds = [(_LOG_SD_MIN, _LOG_SD_MAX) if dp else off for dp in diag_pos]

    def fun(x):
        return _profile(Ys, Cs, _T_from(x, p))[0]

    starts = []
    for sd0 in (None, 1e-3):
        x0 = np.zeros(ntri)
        for j in range(p):
            if sd0 is None:
                dl = dersimonian_laird(Ys[:, j], Cs[:, j, j])["tau2"]
                s = math.sqrt(dl) if dl > 0 else 1e-2
            else:
                s = sd0
            x0[list(zip(*_tri(p))).index((j, j))] = math.log(min(max(s, 1e-6), 1e2))
        starts.append(x0)
    best = None
    if p == 1:  # one parameter: a bounded scalar search over ln(sd) (several times faster)
        from scipy.optimize import minimize_scalar

        best = minimize_scalar(lambda a: fun(np.array([a])), bounds=(_LOG_SD_MIN, _LOG_SD_MAX), method="bounded",
                               options={"xatol": 1e-6})
        best.x = np.array([best.x])
        starts = []
    for x0 in starts:
        res = minimize(fun, x0, method="L-BFGS-B", bounds=bounds)
        if best is None or res.fun < best.fun:
            best = res
    Ts = _T_from(best.x, p)
    nll = _profile(Ys, Cs, Ts)[0]
    # near T_jj = 0 the likelihood is flat (it varies as T_jj): the optimiser stops at a small
    # positive value.  A variance whose removal costs less than _ZERO_TOL in log-likelihood is zero.
    for j in np.argsort(np.diag(Ts)):
        Tz = Ts.copy()
        Tz[j, :] = 0.0
        Tz[:, j] = 0.0
        nz = _profile(Ys, Cs, Tz)[0]
        if nz - nll < _ZERO_TOL:
            Ts, nll = Tz, min(nll, nz)
    nll, mu_s, S, _ = _profile(Ys, Cs, Ts)
    D = np.outer(scale, scale)
    T = Ts * D
    mu = centre + mu_s * scale
    W = np.linalg.inv(C + T[None])
    return {"mu": mu, "mu_cov": np.linalg.inv(W.sum(axis=0)), "T": T, "W": W, "nll": nll}


# ------------------------------------------------------------------------------------- the data
def _row_law(row: Mapping[str, Any]) -> str | None:
    law = row.get("support_law")
    if isinstance(law, Mapping):
        law = law.get("law")
    return None if law is None else str(law)


def _law_vector(row: Mapping[str, Any]):
    """(names, theta, cov, is_log) of the row's law vector, or a reason string."""
    from ..beam.laws import law_from_dict
    from ..errors import EmatkError

    law_d, cov, vnames = row.get("law"), row.get("law_cov"), row.get("law_vector_names")
    if not isinstance(law_d, Mapping) or cov is None or not vnames:
        return "no law / law_cov / law_vector_names"
    try:
        law = law_from_dict(dict(law_d))
        theta = law.to_vector()
        _, _, lg = law.bounds()
        C = np.asarray(cov, float)
    except (EmatkError, TypeError, ValueError) as exc:
        return f"unreadable law: {exc}"
    names = [str(n) for n in vnames]
    if law.vector_names() != names or C.shape != (len(names), len(names)):
        return "law_cov does not match the law's vector"
    return names, theta, C, lg & (theta > 0)


def _row_estimate(row: Mapping[str, Any], names: Sequence[str] | None, source: str, log: set[str]):
    """(names, y, C, space) in the working space, or a reason string for exclusion."""
    if source == "law":
        got = _law_vector(row)
        if isinstance(got, str):
            return got
        vnames, theta, C, is_log = got
        use = list(vnames) if names is None else list(names)
        miss = [n for n in use if n not in vnames]
        if miss:
            return f"no law parameter {', '.join(miss)}"
        idx = [vnames.index(n) for n in use]
        th, lg = theta[idx], is_log[idx]
        Cn = C[np.ix_(idx, idx)]
        s = np.where(lg, 1.0 / np.where(lg, th, 1.0), 1.0)  # d ln(theta) / d theta
        y = np.where(lg, np.log(np.where(lg, th, 1.0)), th)
        Cu = Cn * s[:, None] * s[None, :]
        space = ["log" if v else "natural" for v in lg]
    else:
        params = row.get("params") or {}
        use = list(names)
        vals, ses, space = [], [], []
        for n in use:
            q = params.get(n) if isinstance(params, Mapping) else None
            v = _finite(q.get("value")) if isinstance(q, Mapping) else None
            se = _finite(q.get("stderr")) if isinstance(q, Mapping) else None
            if v is None:
                return f"no value of {n}"
            if se is None or se <= 0:
                return f"no standard error of {n}"
            if n in log:
                if v <= 0:
                    return f"{n} = {v:g} <= 0 (log space)"
                vals.append(math.log(v))
                ses.append(se / v)
                space.append("log")
            else:
                vals.append(v)
                ses.append(se)
                space.append("natural")
        y, Cu = np.array(vals), np.diag(np.square(ses))
    d = np.diag(Cu)
    if not np.all(np.isfinite(Cu)) or np.any(d <= 0):
        return "within-test covariance not finite or a variance <= 0"
    if np.linalg.eigvalsh(0.5 * (Cu + Cu.T)).min() <= 1e-12 * d.max():
        return "within-test covariance not positive definite"
    return use, y, 0.5 * (Cu + Cu.T), space


def _param_names(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Parameters common to all the rows, in the order of the first."""
    common = None
    for r in rows:
        ns = [n for n in (r.get("params") or {})]
        common = ns if common is None else [n for n in common if n in ns]
    return common or []


def _law_names(rows: Sequence[Mapping[str, Any]]) -> list[str] | None:
    """The law-vector names with a positive variance in every readable row (a parameter the
    identification held fixed, e.g. the fractional law's gamma0, has a zero row in law_cov)."""
    keep = None
    for r in rows:
        got = _law_vector(r)
        if isinstance(got, str):
            continue
        vnames, _, C, _ = got
        ok = [n for n, v in zip(vnames, np.diag(C)) if math.isfinite(v) and v > 0]
        keep = ok if keep is None else [n for n in keep if n in ok]
    return keep


# ------------------------------------------------------------------------------------- the estimate
def joint_estimate(results: Sequence[Mapping[str, Any]], names: Sequence[str] | None = None, *,
                   source: str = "auto", log: Iterable[str] = (), law: str | None = None,
                   between: str = "full") -> dict[str, Any]:
    """Joint identification of a campaign's tests: shared parameters, mount scatter, per-test offsets.

    Parameters
    ----------
    results : sequence of dict
        ``results.jsonl`` rows (``file``, ``status``, ``params`` ``{name: {value, stderr}}``,
        optionally ``support_law``, ``law``, ``law_vector_names``, ``law_cov``).
    names : sequence of str, optional
        Parameters to pool (default: every parameter common to the included rows;
        with ``source="law"`` the law-vector entries with a positive variance in
        every row -- one the identification held fixed is left out).
    source : {"auto", "params", "law"}
        ``"params"``: the identified ``params`` with their standard errors (no
        correlations); ``"law"``: the support law's vector with the full
        ``law_cov``, in log space where the law flags a parameter as log-scaled;
        ``"auto"``: ``"law"`` when every candidate row has ``law_cov``, else ``"params"``.
    log : iterable of str
        With ``source="params"``: parameters pooled in log space (a positive
        value ``v`` with stderr ``s`` enters as ``ln v`` with stderr ``s / v``;
        the between-test SD is then relative).
    law : str, optional
        The support law whose tests are pooled (default: the most frequent among
        the ``ok`` rows).
    between : {"full", "diagonal"}
        Structure of the between-test covariance ``T`` (see :func:`reml`).

    Returns
    -------
    dict
        JSON-ready: ``names``, ``space`` (``"natural"`` / ``"log"`` per name),
        ``source``, ``support_law``, ``n_tests``, ``method`` ("REML"), ``mu``,
        ``mu_stderr``, ``mu_cov``, ``mu_ci95`` ([lo, hi] per name, Student t with
        k - 1 dof), ``mu_natural`` (exp(mu) for log-space names), ``between_sd``
        (sqrt diag T), ``between_cov`` (T), ``between_sd_dl`` (DerSimonian-Laird
        check), ``within_sd_median`` (median within-test SD), ``Q``, ``Q_df``,
        ``p_homogeneity``, ``I2`` (per name), ``Q_multivariate`` {Q, df, p},
        ``offsets`` (per included file: ``file``, ``estimate``, ``estimate_stderr``,
        ``offset`` (BLUP b_i), ``offset_stderr``, ``shrunk`` = mu + b_i),
        ``included`` (files), ``excluded`` [{file, reason}] and ``error``
        (None, or why there is no estimate: fewer than :data:`MIN_TESTS` tests).
        Values by name are dicts ``{name: value}``.

    Raises
    ------
    DataError
        An unknown ``source`` or parameter name not identified by any row.
    """
    from scipy.stats import chi2
    from scipy.stats import t as student_t

    if source not in ("auto", "params", "law"):
        raise DataError(f"joint: source must be 'auto', 'params' or 'law', got {source!r}")
    if between not in ("full", "diagonal"):
        raise DataError(f"joint: between must be 'full' or 'diagonal', got {between!r}")
    log = set(log)
    rows = list(results)
    excluded: list[dict[str, str]] = []
    cand = []
    for r in rows:
        st = r.get("status")
        if st != "ok":
            excluded.append({"file": str(r.get("file")), "reason": f"status {st}"
                             + (f": {r.get('error')}" if st == "error" and r.get("error") else "")})
        elif r.get("adequate") is False:
            excluded.append({"file": str(r.get("file")), "reason": "fit not adequate (adequate: false)"})
        else:
            cand.append(r)
    laws = Counter(_row_law(r) for r in cand)
    target = law if law is not None else (laws.most_common(1)[0][0] if laws else None)
    same = []
    for r in cand:
        if _row_law(r) != target:
            excluded.append({"file": str(r.get("file")),
                             "reason": f"support_law {_row_law(r)} differs from the pooled {target}"})
        else:
            same.append(r)
    if source == "auto":
        source = "law" if same and all(r.get("law_cov") is not None for r in same) else "params"
    if source == "params" and names is None:
        names = _param_names(same)
    if source == "law" and names is None:
        names = _law_names(same)
    if source == "params" and same:
        known = set().union(*[set(r.get("params") or {}) for r in same])
        bad = [n for n in names if n not in known]
        if bad:
            raise DataError(f"joint: parameter(s) {', '.join(bad)} not identified by any test (have {sorted(known)})")
    Ys, Cs, files, space, used = [], [], [], None, None
    for r in same:
        got = _row_estimate(r, names, source, log)
        if isinstance(got, str):
            excluded.append({"file": str(r.get("file")), "reason": got})
            continue
        n_, y, C, sp = got
        if used is not None and n_ != used:
            excluded.append({"file": str(r.get("file")), "reason": "different law vector"})
            continue
        used, space = n_, sp
        Ys.append(y)
        Cs.append(C)
        files.append(str(r.get("file")))
    out: dict[str, Any] = {"method": "REML", "between": between, "source": source, "support_law": target, "names": used or list(names or []),
                           "space": dict(zip(used, space)) if used else {}, "n_tests": len(files),
                           "included": files, "excluded": excluded, "error": None}
    k = len(files)
    if k < MIN_TESTS:
        out["error"] = f"joint identification needs at least {MIN_TESTS} usable tests, got {k}"
        return out
    Y, C = np.array(Ys), np.array(Cs)
    p = Y.shape[1]
    fit = reml(Y, C, diagonal=between == "diagonal")
    mu, Vmu, T, W = fit["mu"], fit["mu_cov"], fit["T"], fit["W"]
    se_mu = np.sqrt(np.diag(Vmu))
    tq = float(student_t.ppf(0.975, k - 1))
    S_inv = Vmu
    r = Y - mu
    TW = np.einsum("ij,kjl->kil", T, W)  # T W_i
    b = np.einsum("kij,kj->ki", TW, r)
    pev = (T[None] - np.einsum("kij,jl->kil", TW, T)
           + np.einsum("kij,jl,klm,mn->kin", TW, S_inv, W, T))
    b_se = np.sqrt(np.clip(np.diagonal(pev, axis1=1, axis2=2), 0.0, None))
    dl = [dersimonian_laird(Y[:, j], C[:, j, j]) for j in range(p)]
    # multivariate Cochran Q at the fixed-effect (T = 0) estimate
    Winv = np.linalg.inv(C)
    mu_fe = np.linalg.solve(Winv.sum(axis=0), np.einsum("kij,kj->i", Winv, Y))
    rf = Y - mu_fe
    Qmv = float(np.einsum("ki,kij,kj->", rf, Winv, rf))
    dfmv = p * (k - 1)

    def by_name(v):
        return {n: float(x) for n, x in zip(used, v)}

    out.update({
        "mu": by_name(mu),
        "mu_stderr": by_name(se_mu),
        "mu_cov": Vmu.tolist(),
        "mu_ci95": {n: [float(m - tq * s), float(m + tq * s)] for n, m, s in zip(used, mu, se_mu)},
        "mu_natural": {n: float(math.exp(m)) for n, m, sp in zip(used, mu, space) if sp == "log"},
        "between_sd": by_name(np.sqrt(np.clip(np.diag(T), 0.0, None))),
        "between_cov": T.tolist(),
        "between_sd_dl": by_name([math.sqrt(d["tau2"]) for d in dl]),
        "within_sd_median": by_name(np.median(np.sqrt(np.diagonal(C, axis1=1, axis2=2)), axis=0)),
        "Q": by_name([d["Q"] for d in dl]),
        "Q_df": k - 1,
        "p_homogeneity": by_name([d["p"] for d in dl]),
        "I2": by_name([d["I2"] for d in dl]),
        "Q_multivariate": {"Q": Qmv, "df": dfmv, "p": float(chi2.sf(Qmv, dfmv))},
        "offsets": [
            {"file": f, "estimate": by_name(Y[i]), "estimate_stderr": by_name(np.sqrt(np.diag(C[i]))),
             "offset": by_name(b[i]), "offset_stderr": by_name(b_se[i]), "shrunk": by_name(mu + b[i])}
            for i, f in enumerate(files)
        ],
    })
    return out
