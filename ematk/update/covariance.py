"""Parameter covariance that stays honest when the model is imperfect.

The fit minimises the chi-square ``r^T r`` of the noise-whitened complex
residual ``r = (H_m - H_t) / sigma`` (objective ``"noise"``, see
:mod:`ematk.update.noise`).  With a correct model and a correct floor the
residuals are independent with unit variance and the covariance is the
inverse Fisher matrix ``A^-1``, ``A = J^T J`` (``J = dr/dp`` at the optimum).
A model error leaves a *structured* residual: a mismatched resonance gives
residuals of one sign over its half-power band, on every channel, so the
lines are neither independent nor of unit variance and ``A^-1`` is far too
small (issue 14: stated errors of 0.1 % for biases of 14 %).

:func:`sandwich_covariance` is the cluster-robust (sandwich) estimator
``A^-1 B A^-1``, ``B = sum_g s_g s_g^T``, ``s_g = J_g^T r_g`` the score of a
cluster ``g`` of *contiguous frequency lines* (all channels and the Re/Im
parts of a line together), with the small-sample factor
``G / (G - 1) (n - 1) / (n - p)``.  Contiguous blocks absorb the correlation
of the residual along frequency (a HAC estimator with a block kernel), and
the outer product takes the size of the residual from the data instead of
assuming the floor.  The stated covariance (:func:`honest_covariance`) is
the larger of the two in every direction of parameter space (a residual
below the floor does not make a parameter better known than the noise allows).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

__all__ = ["effective_dof", "bias_covariance", "model_error_covariance", "MODEL_ERROR_QUANTILE", "jacobian", "line_index", "line_clusters", "sandwich_covariance", "honest_covariance",
           "N_CLUSTERS_MIN", "CLUSTERS_PER_PARAM"]

#: Quantile of the band-split spread test of :func:`model_error_covariance`.
MODEL_ERROR_QUANTILE = 0.99
#: Least number of line clusters of the sandwich, and clusters per fitted parameter.
N_CLUSTERS_MIN = 24
CLUSTERS_PER_PARAM = 6


def jacobian(residual: Callable[[Mapping[str, float]], np.ndarray], values_of: Callable[[dict], dict],
             point: Mapping[str, float], names: Sequence[str], r0: np.ndarray | None = None,
             rel_step: float = 1e-6, abs_steps: Mapping[str, float] | None = None
             ) -> tuple[np.ndarray, np.ndarray, int]:
    """Forward-difference Jacobian ``dr/dp`` of a residual in the parameters' own units.

    Parameters
    ----------
    residual : callable
        ``all values -> residual vector``.
    values_of : callable
        ``{varied name: value} -> all values`` (constraints re-evaluated), e.g.
        :meth:`ematk.update.Problem.values`.
    point : mapping
        Varied parameter values at which to linearise.
    names : sequence of str
        Varied parameters (columns).
    r0 : ndarray, optional
        Residual at ``point``.
    rel_step : float
        Relative step [-] (absolute ``rel_step`` for a zero value).
    abs_steps : mapping, optional
        Absolute steps for some names (e.g. positions [m]).

    Returns
    -------
    J : ndarray, shape (n_res, n_par)
    r0 : ndarray, shape (n_res,)
    n_evals : int
    """
    n_evals = 0
    base = {n: float(point[n]) for n in names}
    if r0 is None:
        r0 = residual(values_of(base))
        n_evals += 1
    cols = []
    for n in names:
        p = base[n]
        h = (abs_steps or {}).get(n) or (rel_step * abs(p) if p != 0 else rel_step)
        v = dict(base)
        v[n] = p + h
        cols.append((residual(values_of(v)) - r0) / h)
        n_evals += 1
    return np.stack(cols, axis=1), np.asarray(r0), n_evals


def line_index(shapes: Sequence[tuple[int, ...]]) -> np.ndarray:
    """Line number (0 .. total lines - 1, FRF after FRF) of every row of a stacked complex residual.

    Rows follow :func:`ematk.update.complex_residual`: per FRF, the real parts
    of ``data.ravel()`` (line-major) then the imaginary parts.
    """
    out, offset = [], 0
    for shp in shapes:
        n_f = int(shp[0])
        per = int(np.prod(shp[1:])) if len(shp) > 1 else 1
        idx = offset + np.repeat(np.arange(n_f), per)
        out.extend([idx, idx])
        offset += n_f
    return np.concatenate(out) if out else np.zeros(0, int)


def line_clusters(f_lines: np.ndarray, n_clusters: int) -> np.ndarray:
    """Cluster label of each line: ``n_clusters`` contiguous blocks of equal line count, in frequency order."""
    f_lines = np.asarray(f_lines, dtype=float)
    n = f_lines.size
    g = max(1, min(int(n_clusters), n))
    order = np.argsort(f_lines, kind="stable")
    lab = np.empty(n, dtype=int)
    lab[order] = (np.arange(n) * g) // n
    return lab


def sandwich_covariance(J: np.ndarray, r: np.ndarray, clusters: np.ndarray,
                        prior: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Cluster-robust covariance ``A^-1 B A^-1`` and the Fisher covariance ``A^-1`` of whitened residuals.

    Parameters
    ----------
    J : ndarray, shape (n_res, n_par)
        Jacobian of the whitened residual.
    r : ndarray, shape (n_res,)
        Whitened residual at the optimum.
    clusters : ndarray of int, shape (n_res,)
        Cluster label of each row.
    prior : ndarray, shape (n_par, n_par), optional
        Curvature ``P^T P`` of a Gaussian prior (the roughness penalty rows ``P``
        of a regularised law, :meth:`ematk.update.IsolatorBuilder.penalty_matrix`):
        ``A = J^T J + P^T P``, so the "Fisher" covariance is the posterior one
        (Wahba's Bayesian bands of a smoothing spline: they include the
        smoothing bias on average) and the sandwich ``A^-1 B A^-1`` the
        frequentist one about the penalised optimum (``B`` from the data only).

    Returns
    -------
    cov_sandwich, cov_fisher : ndarray, shape (n_par, n_par)
    """
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    n, p = J.shape
    A = J.T @ J
    if prior is not None:
        A = A + np.asarray(prior, dtype=float)
    Ainv = np.linalg.pinv(A)
    labels, inv = np.unique(np.asarray(clusters), return_inverse=True)
    G = labels.size
    S = np.zeros((G, p))
    np.add.at(S, inv, J * r[:, None])
    B = S.T @ S
    if G > 1 and n > p:
        B *= G / (G - 1.0) * (n - 1.0) / (n - p)
    return Ainv @ B @ Ainv, Ainv


def honest_covariance(cov_sandwich: np.ndarray, cov_fisher: np.ndarray) -> np.ndarray:
    """The larger of the sandwich and the Fisher covariance in every direction of parameter space.

    With ``C_f = G G^T`` (Cholesky), the sandwich in the Fisher's whitened frame,
    ``G^-1 C_s G^-T = U diag(l) U^T``, has its eigenvalues raised to at least 1:
    ``C = G U diag(max(l, 1)) U^T G^T``.  Every linear combination ``a^T p`` (a
    point of a support curve) then has a variance at least its Fisher (noise
    floor) one and at least the sandwich's along the eigen-directions; mixing the
    diagonal of one with the correlations of the other would not (the best
    determined combinations of strongly correlated parameters lose their
    cancellation and can come out far too narrow).
    """
    cf = np.asarray(cov_fisher, dtype=float)
    cs = np.asarray(cov_sandwich, dtype=float)
    cf = 0.5 * (cf + cf.T)
    cs = 0.5 * (cs + cs.T)
    try:
        G = np.linalg.cholesky(cf + 1e-300 * np.eye(cf.shape[0]))
    except np.linalg.LinAlgError:  # singular Fisher matrix: elementwise fallback
        v = np.maximum(np.diag(cs), np.diag(cf))
        d = np.sqrt(np.maximum(np.diag(cs), 1e-300))
        corr = np.clip(cs / np.outer(d, d), -1.0, 1.0)
        np.fill_diagonal(corr, 1.0)
        return corr * np.outer(np.sqrt(v), np.sqrt(v))
    Gi = np.linalg.inv(G)
    W = Gi @ cs @ Gi.T
    lam, U = np.linalg.eigh(0.5 * (W + W.T))
    C = G @ (U * np.maximum(lam, 1.0)) @ U.T @ G.T
    return 0.5 * (C + C.T)


def bias_covariance(J: np.ndarray, bias: np.ndarray, clusters: np.ndarray) -> np.ndarray:
    """Covariance of the parameters from a bias that is coherent within each cluster of lines.

    The window's finite-record bias of a resonance is proportional to the
    mode's own response over its lines (:func:`ematk.update.noise.leakage_relative`:
    ``-eps H`` near the mode), so it does not average out over the lines of a
    peak the way independent noise does.  With the whitened bias rows ``b``
    (same layout as the residual), fully correlated within a cluster and of
    unknown sign between clusters: ``A^-1 (sum_g s_g s_g^T) A^-1``,
    ``s_g = J_g^T b_g``.
    """
    J = np.asarray(J, dtype=float)
    b = np.asarray(bias, dtype=float)
    Ainv = np.linalg.pinv(J.T @ J)
    labels, inv = np.unique(np.asarray(clusters), return_inverse=True)
    S = np.zeros((labels.size, J.shape[1]))
    np.add.at(S, inv, J * b[:, None])
    return Ainv @ (S.T @ S) @ Ainv


def model_error_covariance(sub_bands: Sequence[Mapping], names: Sequence[str], values: Mapping[str, float],
                           cov: np.ndarray) -> np.ndarray:
    """Covariance of the model error from the band-split inconsistency (a Hausman-type estimate).

    ``model_error_covariance(sub_bands, names, values, cov)``

    A model that is the data's gives sub-band estimates ``p_k`` that differ from
    the full-band one ``p`` by noise only: ``E[d_k d_k^T] = C_k - C`` for
    ``d_k = p_k - p`` (the full-band estimate is the more efficient, nested
    one).  A law that cannot follow the data's frequency dependence moves the
    sub-band optima further; the excess, averaged over the sub-bands,

        ``M = V^(1/2) U diag(lam_i - 1) U^T V^(1/2)`` over the directions where
        ``lam_i`` (the eigenvalues of ``V^(-1/2) mean_k(d_k d_k^T) V^(-1/2)``,
        ``V = mean_k (C_k - C)``, about 1 for noise alone) exceeds the 0.99
        quantile of chi-square with ``K - 1`` dof over ``K - 1``
        (:data:`MODEL_ERROR_QUANTILE`; a significance test per direction, so
        that the noisy estimate from a few sub-bands adds nothing where the
        spread is noise), computed in the frame whitened by ``C`` (the
        parameters' units do not mix),

    estimates the spread of the parameters that the choice of band alone makes:
    the part of the error that the noise-based (sandwich) covariance ignores,
    because it measures the scatter about the model's best approximation, not
    about the truth.  With an adequate model ``M`` is about zero.

    Parameters
    ----------
    sub_bands : sequence of dict
        :func:`ematk.update.adequacy.band_split` ``sub_bands`` (``values``,
        ``names``, ``cov`` in natural units).
    names : sequence of str
        Parameters of ``cov`` (rows of the result); names absent from the
        sub-band fits (e.g. positions held there) get zero rows.
    values : mapping
        Full-band estimates.
    cov : ndarray, shape (n, n)
        Full-band (stated) covariance of ``names``.

    Returns
    -------
    ndarray, shape (n, n)
        ``M`` (zeros with fewer than two usable sub-bands).
    """
    from scipy.special import gammaincinv  # scipy.stats.chi2.ppf without importing scipy.stats (1 s)

    names = list(names)
    n = len(names)
    out = np.zeros((n, n))
    subs = [s for s in sub_bands if s.get("cov") is not None and s.get("names")]
    if len(subs) < 2:
        return out
    sn = [m for m in subs[0]["names"] if m in names]
    if not sn or any([m for m in s["names"] if m in names] != sn for s in subs):
        return out
    idx = [names.index(m) for m in sn]
    C = np.asarray(cov, dtype=float)[np.ix_(idx, idx)]
    D = np.zeros((len(sn), len(sn)))
    V = np.zeros((len(sn), len(sn)))
    for s in subs:
        pos = [list(s["names"]).index(m) for m in sn]
        Ck = np.asarray(s["cov"], dtype=float)[np.ix_(pos, pos)]
        d = np.array([float(s["values"][m]) - float(values[m]) for m in sn])
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(Ck))):
            return out
        D += np.outer(d, d)
        V += Ck - C
    D /= len(subs)
    V /= len(subs)
    # unit-free: the frame whitened by C (the parameters' units do not mix)
    try:
        G = np.linalg.cholesky(0.5 * (C + C.T))
    except np.linalg.LinAlgError:
        G = np.diag(np.sqrt(np.maximum(np.diag(C), 1e-300)))
    Gi = np.linalg.inv(G)
    Dw = Gi @ D @ Gi.T
    lv, Uv = np.linalg.eigh(0.5 * (Gi @ V @ Gi.T + (Gi @ V @ Gi.T).T))
    lv = np.maximum(lv, 1e-6 * max(float(lv.max()), 1.0))  # the noise of d, at least a trace of C
    Vh = (Uv * np.sqrt(lv)) @ Uv.T
    Vhi = (Uv / np.sqrt(lv)) @ Uv.T
    T = Vhi @ Dw @ Vhi
    lam, U = np.linalg.eigh(0.5 * (T + T.T))
    # directions where the sub-band spread is significant against its noise (chi-square, K - 1 dof, 0.99):
    # there the excess (lam - 1) V is the model error; elsewhere the spread is noise and adds nothing
    k = max(len(subs) - 1, 1)
    thr = float(2 * gammaincinv(k / 2, MODEL_ERROR_QUANTILE)) / k
    keep = np.where(lam > thr, lam - 1.0, 0.0)
    Mk = G @ (Vh @ (U * keep) @ U.T @ Vh) @ G.T
    out[np.ix_(idx, idx)] = 0.5 * (Mk + Mk.T)
    return out


def effective_dof(cov_fisher: np.ndarray, prior: np.ndarray) -> float:
    """Effective number of parameters of a penalised fit: the trace of its hat matrix.

    ``tr(J (J^T J + P^T P)^-1 J^T) = tr(J^T J C) = n_par - tr(P^T P C)`` with
    ``C = (J^T J + P^T P)^-1`` the posterior covariance (``cov_fisher`` of
    :func:`sandwich_covariance` with ``prior = P^T P``).  Equals ``n_par``
    without a penalty and tends to the unpenalised null space's dimension as the
    penalty grows.
    """
    C = np.asarray(cov_fisher, dtype=float)
    Pm = np.asarray(prior, dtype=float)
    return float(C.shape[0] - np.trace(Pm @ C))
