"""LSCF / PolyMAX: poly-reference least-squares complex-frequency estimator.

The FRF matrix of a band is modelled as a right matrix-fraction in the
discrete-time frequency variable ``z = exp(i omega dt)``::

    H_o(omega) = B_o(z) A(z)^{-1},   A(z) = sum_r A_r z^r,   B_o(z) = sum_r B_or z^r

with real ``(n_in, n_in)`` denominator coefficients ``A_r`` common to all
outputs (PolyMAX, Peeters et al. 2004) and a real ``(1, n_in)`` numerator per
output.  ``z`` is built from the *actual* frequency lines ``f`` of the band
(``omega = 2 pi f``, ``dt = 1 / (2 f_max)`` of the band), never from line
indices, so grids that start above 0 Hz or are not uniform are handled
exactly (the peer sdypy-EMA pads the grid from 0 Hz with the bin spacing
and is shifted by a fraction of a bin when the first line is not a multiple
of that spacing).

Time dependence is ``e^{+i omega t}`` (see :mod:`ematk.frf`).  A measured
FRF ``H(omega)`` is then the usual Laplace transfer function at
``s = i omega``, so the data can be fitted as it is; a root ``z_r`` of
``det A(z)`` gives

* the Laplace-domain pole ``s_r = ln(z_r) / dt = -zeta w_n + i w_n sqrt(1 - zeta^2)``
  (stable: ``|z_r| < 1``),
* the omega-plane pole ``omega_p = s_r / i = w_n (sqrt(1 - zeta^2) + i zeta)``
  (physical poles have ``Im omega_p > 0`` in this convention),
* the paper's eigenvalue ``lambda^2 = omega_p^2 = omega_r^2 (1 + i eta_r)``:
  ``f_hz = omega_r / (2 pi) = sqrt(Re lambda^2) / (2 pi)``,
  ``eta = Im lambda^2 / Re lambda^2`` and the viscous ``zeta = Im omega_p / |omega_p|``,
  ``f_n = |omega_p| / (2 pi)``.

For a structure with hysteretic damping, ``omega_p = omega_r sqrt(1 + i eta)`` is
exactly the pole of ``1 / (omega_r^2 (1 + i eta) - omega^2)`` in the
omega-plane, so ``f_hz`` and ``eta`` are the hysteretic modal parameters; for
viscous damping they are ``omega_r^2 = w_n^2 (1 - 2 zeta^2)`` and
``eta = 2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2)``.

Any FRF kind (receptance, mobility, accelerance) is fitted with the same
rational form: multiplying by ``(i omega)^k`` changes only the numerator, the
poles are those of the structure.

Normal equations: with ``X[f, r] = z_f^r`` and ``Y_o[f, (r, i)] = -z_f^r H_oi(f)``
the blocks ``R = Re X^H X``, ``S_o = Re X^H Y_o`` and ``T = sum_o Re Y_o^H Y_o``
depend only on the lag ``b - a`` of the powers (``conj(z^a) z^b = z^(b-a)``
on the unit circle, any grid), so they are assembled from one product of a
``(2 p + 1, n_f)`` matrix of ``z_f^d`` with the data -- no loop over lines.
Eliminating the numerators gives the reduced matrix
``M = sum_o (T_o - S_o^T R^{-1} S_o)`` and the PolyMAX constraint ``A_p = I``
the least-squares denominator.  One set of blocks at the highest order
serves every lower order (leading sub-blocks).

Automatic selection and pole update (:func:`polymax`): stable poles are
clustered over orders (:func:`ematk.modal.stabilization.select_poles`; the
diagram data and flags live in :mod:`ematk.modal.stabilization`), and the
cluster medoids start :func:`ematk.modal.selection.select_modes`: the
maximum-likelihood update of all poles with the residues (nonlinear LSFD),
modes added where the whitened residual peaks, and a likelihood-ratio /
modal-SNR test of every mode (the rule shared with rfp and grfp).

Speed and memory: the reduced normal matrices of every order come from one
Cholesky factor (:class:`_Reduced`), the pole update accumulates its normal
equations without forming the Jacobian
(:func:`ematk.modal.lsfd._normal_equations`), with one OpenBLAS thread
(:mod:`ematk.modal._blas`: the many tall thin products thrash with threads
on a loaded machine; numpy's and scipy's OpenBLAS both).  Measured with
``benchmarks/bench_modal.py`` (2 cores shared with other jobs, 2026-12-21):
the three measured beam FRFs 20-995 Hz in 0.44 s against 1.43 s for
sdypy-EMA's LSCF poles and 2.10 s for its LSCF + LSFD in the same run
(load 3-4, ratio 0.31; another run at load 4.7: 0.37 s against 1.01 s); with ``OPENBLAS_NUM_THREADS=1`` for both tools at
load 10-11: 1.46 s against 1.12 s (ratio 1.30); before the thread limit,
at load 12: 24.8 s against 11.4 s.  300 FRFs x 4097 lines in 4.1 s (load
3-4; 168 s with numpy's threads at load 12), tracemalloc peak 123 MB (data
20 MB).  Earlier (with threads): 2000 x 4097 in 57 s, peak 793 MB
(data 131 MB).  Beyond
``MAX_WORKING_BYTES`` (4 GB planned, 8x the data) :func:`polymax` stops at
once with a FitError that says how to split the FRFs.

Uncertainty: ``f_std`` and ``eta_std`` are the first-order standard
deviations of the ML estimate, ``s^2 (J^T J)^{-1}`` of the projected
Jacobian (residues and residual terms as nuisance parameters, ``s^2`` with
the degrees of freedom of the fit) propagated to f and eta -- the
Cramér-Rao bound at the estimate.  ``benchmarks/bench_modal.py`` (run of
2026-12-21, 1 % noise):

* ``ml`` section, the ML estimator alone from the true poles, 16 random
  systems x 50 draws = 4550 intervals: coverage f 0.952, eta 0.956
  (binomial se 0.003), close-pair modes 0.949, others 0.959; std of
  error / stated std 1.00 (f and eta); median stated / CRB 1.000.
* ``random`` section, 16 systems x 4 draws (364 modes with SNR >= 6):
  polymax and grfp found 364/364, 0 spurious, 64/64 pairs resolved and
  flagged; coverage f 0.962, eta 0.926 (se 0.011); median f_std / CRB and
  eta_std / CRB 0.999, rms error / CRB 0.93 (f), 1.03 (eta).  On the same
  draws the automatic selection ends at the ML poles started from the truth
  to within 0.024 std, with the same std (ratio 0.998-1.010): the eta
  coverage of these draws (0.897 on the first 8 systems, the draws of the
  earlier 8 x 4 run; 0.955 on the other 8) is the sampling scatter of 364
  intervals (two modes of a pair share their errors), not a miscalibration.
  No dependence of the misses on SNR (26-2900), lines per bandwidth
  (0.8-24), kind or band position was found.

``refine=False``: the PolyMAX poles with the standard deviations of
:func:`ematk.modal.selection.linear_uncertainty` (ML covariance + distance
to the ML pole + local lack of fit): in the same 16 x 4 run 316/364
found, 0 spurious, 31/64 pairs resolved, coverage f 0.991 / eta 0.987
(316 intervals), median f_std / CRB 5.3, eta_std / CRB 10.2 (the PolyMAX
poles are ~100x the bound off in rms: the standard deviations are honest,
the poles are not efficient).

Accuracy (tests in ``tests/modal/test_polymax*.py``; noise: circular complex
Gaussian with standard deviation 1 % of each FRF's RMS, seeded): separated,
1 %-close and heavily damped (eta up to 0.2) modes, 1-3 references, every
kind, grids starting at 0, 50, 50.5 or 100 Hz and a non-uniform grid: every
mode found, nothing spurious, |f error| < 0.05 % and |eta error| < 3 % per
mode (over 80 seeded random systems of these five designs: worst 0.014 % in
f and 2.0 % in eta).  The modes have peak SNR > 5 (peak of the mode over the
noise std); for a heavily damped mode (eta = 0.2) at peak SNR ~ 7 the
frequency scatter is about 0.1 % (see ``f_std``), above the 0.05 % target.
Noise-free data give the poles to 1e-9 (with the pole update) and the
pure PolyMAX poles (``refine=False``) to better than 1e-4 of a line spacing
on grids that start above 0 Hz (no half-bin shift).
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

import numpy as np

from ..errors import DataError, FitError
from ._blas import one_thread
from .stabilization import (
    PoleSelection,
    StabilizationDiagram,
    build_diagram,
    pole_parameters,
    select_poles,
)
from .table import ModalTable

__all__ = [
    "StabilizationDiagram",
    "PoleSelection",
    "stabilization",
    "select_poles",
    "polymax",
    "polymax_poles",
    "pole_parameters",
]


# --------------------------------------------------------------------------
# normal equations
# --------------------------------------------------------------------------
def _prepare(frf: Any, band: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray, str]:
    """Frequency lines [Hz], data (n_f, n_out, n_in) and kind of the band."""
    if band is not None:
        if len(band) != 2:
            raise DataError(f"band must be (f_min, f_max) in Hz, got {band!r}")
        frf = frf.band(band[0], band[1])
    f = np.asarray(frf.f, dtype=float)
    H = np.asarray(frf.data, dtype=complex)
    good = np.isfinite(H).all(axis=(1, 2)) & (f > 0)  # the 0 Hz line carries no modal information
    f, H = f[good], H[good]
    if f.size < 4:
        raise FitError(f"PolyMAX needs at least 4 finite frequency lines in the band, got {f.size}")
    return f, H, frf.kind


def _scale(H: np.ndarray) -> np.ndarray:
    """Scale every output row to unit RMS (does not change the poles)."""
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=(0, 2)))
    rms[rms == 0] = 1.0
    return H / rms[None, :, None]


def _blocks(
    omega: np.ndarray, H: np.ndarray, dt: float, p_max: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal-equation blocks R, S, T at order ``p_max``.

    Every entry depends only on the lag ``d = b - a`` between basis powers
    (``conj(z^a) z^b = z^(b-a)`` on the unit circle), also for non-uniform
    grids, so the sums over lines are computed once per lag (one product of
    a ``(2 p + 1, n_f)`` matrix with the data) and the blocks are assembled
    by indexing.

    Returns
    -------
    R : (P, P) float
    S : (n_out, P, P * n_in) float
    T : (P * n_in, P * n_in) float
        with ``P = p_max + 1``; column ``r * n_in + i`` of S/T belongs to
        coefficient ``A_r[i, :]``.
    """
    n_f, n_o, n_i = H.shape
    P = p_max + 1
    lags = np.arange(-p_max, p_max + 1)
    E = np.exp(1j * np.outer(lags, omega * dt))  # (2P-1, n_f)
    r = E.sum(axis=1).real
    s = (E @ H.reshape(n_f, n_o * n_i)).reshape(lags.size, n_o, n_i)
    G = np.einsum("foi,foj->fij", H.conj(), H)  # (n_f, n_i, n_i)
    t = (E @ G.reshape(n_f, n_i * n_i)).real.reshape(lags.size, n_i, n_i)
    D = np.arange(P)[None, :] - np.arange(P)[:, None] + p_max  # lag index of (a, b)
    R = r[D]
    S = -s[D].real.transpose(2, 0, 1, 3).reshape(n_o, P, P * n_i)  # (o, a, b, i)
    T = t[D].transpose(0, 2, 1, 3).reshape(P * n_i, P * n_i)  # (a, i, b, j)
    return R, S, T


class _Reduced:
    """Reduced normal matrices ``M_p = T_p - sum_o S_o,p^T R_p^{-1} S_o,p`` of every order.

    ``R_p`` and ``S_o,p`` are leading blocks of the highest-order ones, so with the
    Cholesky factor ``R = L L^T`` (leading blocks of ``L`` factor the leading
    blocks of ``R``) and ``Z_o = L^{-1} S_o`` computed once,
    ``S_o,p^T R_p^{-1} S_o,p = sum_{a <= p} Z_o[a, :K]^T Z_o[a, :K]``: the
    per-row sums ``N_a = sum_o Z_o[a]^T Z_o[a]`` are accumulated over ``a`` once,
    and every order costs one slice (no solve per order or per output).  Falls
    back to a solve per order when ``R`` is not numerically positive definite.
    """

    def __init__(self, R: np.ndarray, S: np.ndarray, T: np.ndarray):
        from scipy.linalg import cholesky, solve_triangular

        self.R, self.S, self.T = R, S, T
        self.cum = None
        n_o, P, K = S.shape
        try:
            L = cholesky(R, lower=True)
        except np.linalg.LinAlgError:
            return
        Z = solve_triangular(L, S.transpose(1, 0, 2).reshape(P, n_o * K), lower=True).reshape(P, n_o, K)
        N = np.einsum("aok,aol->akl", Z, Z)  # (P, K, K)
        self.cum = np.cumsum(N, axis=0)

    def matrix(self, p: int, n_i: int) -> np.ndarray:
        P = p + 1
        K = P * n_i
        if self.cum is not None:
            return self.T[:K, :K] - self.cum[P - 1, :K, :K]
        Rp = self.R[:P, :P]
        Sp = self.S[:, :P, :K]
        try:
            Q = np.linalg.solve(Rp, Sp.transpose(1, 0, 2).reshape(P, -1)).reshape(P, Sp.shape[0], K)
        except np.linalg.LinAlgError as exc:  # pragma: no cover - singular basis
            raise FitError(f"PolyMAX normal equations are singular at order {p}") from exc
        return self.T[:K, :K] - np.einsum("aok,aol->kl", Sp.transpose(1, 0, 2), Q)


def _denominator(R: np.ndarray, S: np.ndarray, T: np.ndarray, p: int, n_i: int,
                 reduced: "_Reduced | None" = None) -> np.ndarray:
    """Least-squares denominator coefficients ``A_0..A_p`` (A_p = I), shape (p+1, n_i, n_i)."""
    P = p + 1
    M = (reduced if reduced is not None else _Reduced(R[:P, :P], S[:, :P, : P * n_i], T)).matrix(p, n_i)
    k = p * n_i
    try:
        a_low = -np.linalg.solve(M[:k, :k], M[:k, k:])
    except np.linalg.LinAlgError:
        a_low = -np.linalg.lstsq(M[:k, :k], M[:k, k:], rcond=None)[0]
    alpha = np.vstack([a_low, np.eye(n_i)])  # ((p+1) n_i, n_i)
    return alpha.reshape(P, n_i, n_i)


def _roots(A: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Omega-plane poles and participation vectors of ``det sum A_r z^r = 0``.

    Participation vectors are the left null vectors ``w`` of ``A(z_r)``
    (``w^T A(z_r) = 0``): the reference-side factor of the residue matrix of
    the right matrix-fraction ``B A^{-1}``.  Only poles with ``Im omega_p > 0``
    and ``Re omega_p > 0`` (stable, positive frequency) are returned.
    """
    P, n_i, _ = A.shape
    p = P - 1
    k = p * n_i
    # companion of the transposed polynomial: eigenvectors [w; z w; ...]
    C = np.zeros((k, k))
    if p > 1:
        C[: k - n_i, n_i:] = np.eye(k - n_i)
    C[k - n_i :, :] = -np.hstack([A[r].T for r in range(p)])
    if n_i == 1:  # scalar denominator: participation is 1, eigenvalues suffice
        z = np.linalg.eigvals(C)
        w = np.ones((1, z.size), dtype=complex)
    else:
        z, V = np.linalg.eig(C)
        w = V[:n_i, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        wp = -1j * np.log(z.astype(complex)) / dt
    keep = (wp.imag > 0) & (wp.real > 0) & np.isfinite(wp)
    wp, w = wp[keep], w[:, keep]
    order = np.argsort(wp.real, kind="stable")
    wn = w[:, order]
    nrm = np.linalg.norm(wn, axis=0)
    nrm[nrm == 0] = 1.0
    return wp[order], (wn / nrm).T


def polymax_poles(
    f: np.ndarray, H: np.ndarray, order: int, dt: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """PolyMAX poles at one model order from plain arrays.

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz] (any grid).
    H : ndarray, shape (n_f, n_out, n_in)
        FRF values (any kind, any unit).
    order : int
        Matrix-polynomial order ``p`` [-] (``p * n_in`` poles).
    dt : float, optional
        Sampling time of the z-domain basis [s]; default ``1 / (2 max f)``.

    Returns
    -------
    omega_p : ndarray of complex
        Stable positive-frequency omega-plane poles [rad/s].
    participation : ndarray, shape (n_poles, n_in)
        Unit-norm participation vectors.
    """
    f = np.asarray(f, float)
    H = np.asarray(H, complex)
    if H.ndim == 1:
        H = H[:, None, None]
    elif H.ndim == 2:
        H = H[:, :, None]
    if H.ndim != 3 or H.shape[0] != f.size:
        raise DataError(f"H must be (n_f={f.size}, n_out, n_in), got {H.shape}")
    H = _scale(H)
    dt = 1.0 / (2.0 * f.max()) if dt is None else float(dt)
    R, S, T = _blocks(2 * np.pi * f, H, dt, order)
    return _roots(_denominator(R, S, T, order, H.shape[2]), dt)


#: working memory PolyMAX may plan for [bytes]; measured peak ~6x the complex data
#: (300 x 4097: 123 MB, 2000 x 4097: 793 MB); the estimate used is 8x
MAX_WORKING_BYTES = 4e9


def _check_size(n_f: int, n_out: int, n_in: int) -> None:
    """Stop early, with how to split, when the fit would need too much memory."""
    need = 8.0 * 16.0 * n_f * n_out * n_in
    if need <= MAX_WORKING_BYTES:
        return
    n_c = n_out * n_in
    per = max(1, int(MAX_WORKING_BYTES / (8.0 * 16.0 * n_f)))
    raise FitError(
        f"PolyMAX on {n_c} FRFs x {n_f} lines would need about {need / 1e9:.1f} GB of working memory "
        f"(limit {MAX_WORKING_BYTES / 1e9:.1f} GB, ematk.modal.lscf.MAX_WORKING_BYTES): split the FRFs "
        f"into groups of at most {per} (e.g. frf.select(response=frf.response[k:k + {per}])) and fit "
        "each group, or narrow the band; the poles are common to all FRFs, so the residues of every FRF "
        "follow from one group's table with ematk.modal.lsfd(frf, table)"
    )


def _default_orders(n_in: int) -> np.ndarray:
    return np.arange(1, max(8, 64 // n_in) + 1)


def stabilization(
    frf: Any,
    band: tuple[float, float] | None = None,
    orders: Any = None,
    *,
    tol_f: float = 0.01,
    tol_damping: float = 0.1,
    tol_mac: float = 0.02,
    max_zeta: float = 0.3,
) -> StabilizationDiagram:
    """Stabilisation-diagram data of a PolyMAX fit over model orders.

    Parameters
    ----------
    frf : ematk.FRF
        FRFs (any kind), shape (n_f, n_out, n_in); every output/reference
        pair takes part in a global poly-reference fit.
    band : (float, float), optional
        Band ``(f_min, f_max)`` [Hz]; default the whole grid (lines at 0 Hz
        and non-finite lines are dropped).
    orders : sequence of int, optional
        Matrix-polynomial orders ``p`` [-] to evaluate (``p * n_in`` poles
        each); default ``1 .. max(8, 64 // n_in)``.
    tol_f : float
        Relative frequency tolerance of the stability test [-].
    tol_damping : float
        Relative tolerance on zeta of the stability test [-].
    tol_mac : float
        Tolerance on ``1 - MAC`` of participation vectors [-].
    max_zeta : float
        Poles with zeta above this [-] (or outside the band) are dropped.

    Returns
    -------
    StabilizationDiagram

    Notes
    -----
    The matrix-fraction denominator has the size of the references.  For
    data with more references than responses (roving hammer) pass the
    transposed FRF matrix (reciprocity), as :func:`polymax` does.
    """
    f, H, kind = _prepare(frf, band)
    n_i = H.shape[2]
    orders = _default_orders(n_i) if orders is None else np.unique(np.asarray(orders, int))
    if orders.size == 0 or orders.min() < 1:
        raise DataError(f"orders must be positive integers, got {orders!r}")
    Hs = _scale(H)
    omega = 2 * np.pi * f
    dt = 1.0 / (2.0 * f.max())
    R, S, T = _blocks(omega, Hs, dt, int(orders.max()))
    f_lo, f_hi = float(f.min()), float(f.max())

    rec: list[tuple[int, np.ndarray, np.ndarray]] = []
    reduced = _Reduced(R, S, T)
    for p in orders:
        wp, w = _roots(_denominator(R, S, T, int(p), n_i, reduced), dt)
        par = pole_parameters(wp)
        keep = (par["f_hz"] >= f_lo) & (par["f_hz"] <= f_hi) & (par["zeta"] > 0) & (par["zeta"] <= max_zeta)
        rec.append((int(p), wp[keep], w[keep]))

    return build_diagram(
        rec, (f_lo, f_hi), dt, kind, n_i, tol_f=tol_f, tol_damping=tol_damping, tol_mac=tol_mac
    )


def _transposed(frf: Any) -> Any:
    """FRF with outputs and inputs swapped when there are more inputs than outputs."""
    if frf.n_in <= frf.n_out:
        return frf
    return frf.replace(
        data=np.transpose(np.asarray(frf.data), (0, 2, 1)),
        response=frf.reference,
        reference=frf.response,
        coherence=None,
    )


@one_thread
def polymax(
    frf: Any,
    band: tuple[float, float] | None = None,
    orders: Any = None,
    n_modes: int | None = None,
    *,
    refine: bool = True,
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    tol_f: float = 0.01,
    tol_damping: float = 0.1,
    tol_mac: float = 0.02,
    cluster_tol_f: float = 0.003,
    cluster_tol_damping: float = 0.25,
    cluster_tol_bandwidth: float = 0.25,
    min_fraction: float = 0.3,
    residual_passes: int = 2,
    significance: float | None = None,
    min_separation: float = 1.0,
    alpha: float | None = None,
    return_diagram: bool | None = None,
) -> ModalTable:
    """Modal parameters of FRFs by PolyMAX with automatic pole selection.

    Steps

    1. :func:`stabilization` over ``orders`` and :func:`select_poles`
       (clustering of stable poles, medoid of each physical cluster).
    2. With ``refine=True`` (default): :func:`ematk.modal.selection.select_modes`
       -- maximum-likelihood update of all poles with residues and residual
       terms (nonlinear LSFD, noise constant over the lines of each FRF),
       modes added where the whitened residual peaks above the false-alarm
       level, modes dropped that fail the likelihood-ratio test (Bonferroni
       over the lines, false-alarm probability ``alpha``) or whose modal SNR is
       below 3; every mode with modal SNR >= 6 is to be found; close pairs
       flagged (``extra["pair"]``).  ``f_std``/``eta_std`` come from the ML
       covariance.
    3. With ``refine=False``: the PolyMAX poles of the cluster medoids are
       kept and linear LSFD gives residues; ``f_std``/``eta_std`` combine the
       ML covariance at the data with the distance of each PolyMAX pole to
       the ML pole computed from it
       (:func:`ematk.modal.selection.linear_uncertainty`), and ``snr``,
       ``pair`` and ``delta_chi2`` are those of the PolyMAX poles (no mode is
       added or dropped).

    When the data have more references than responses (e.g. a roving-hammer
    test with one accelerometer) the poles are estimated from the transposed
    FRF matrix (reciprocity: same poles), so the matrix-fraction denominator
    has the smaller dimension.

    Parameters
    ----------
    frf : ematk.FRF
        FRFs of any kind, shape (n_f, n_out, n_in) (grid may start above 0 Hz
        or be non-uniform).
    band : (float, float), optional
        Band (f_min, f_max) [Hz]; default all lines.
    orders : sequence of int, optional
        Model orders for the stabilisation diagram (see :func:`stabilization`).
    n_modes : int, optional
        Keep at most this many modes: the largest clusters of the first pass,
        residual passes only while fewer were found, and finally the most
        significant ones.
    refine : bool
        Update the poles by nonlinear LSFD (see above).
    damping : {"hysteretic", "viscous"}
        Modal model of the LSFD residues (and of the pole update).
    lower_residual, upper_residual : bool
        Residual terms of LSFD.
    tol_f, tol_damping, tol_mac : float
        Stability tolerances [-] (see :func:`stabilization`).
    cluster_tol_f, cluster_tol_damping, cluster_tol_bandwidth, min_fraction : float
        Clustering parameters [-] (see :func:`select_poles`).
    residual_passes : int
        Up to ``4 * residual_passes`` modes are added from the residual [-]
        (0: none).
    significance : float, optional
        Ignored (kept for compatibility; the test level is ``alpha``).
    min_separation : float
        Ignored (two modes closer than one line are never kept).
    alpha : float, optional
        False-alarm probability of the mode tests [-] (default
        :data:`ematk.modal.selection.ALPHA` = 1e-3).
    return_diagram : bool, optional
        Deprecated (DeprecationWarning): ``True`` returns the old tuple
        ``(table, table.diagram, table.diagram.selection)``.  The diagram is
        always on the table, ``table.diagram``.

    Returns
    -------
    ModalTable
        Modes sorted by frequency; ``extra`` holds per mode the PolyMAX pole
        before the update (``polymax_f_hz``, ``polymax_eta``), its model order
        (``polymax_order``), cluster size (NaN for modes found in the
        residual), ``found_by`` ("start" / "residual"), the likelihood-ratio
        statistic ``delta_chi2``, the estimated modal SNR ``snr`` and the
        ``pair`` flag.  ``table.diagram`` is the first-pass
        :class:`StabilizationDiagram`, its :class:`PoleSelection` in
        ``table.diagram.selection``.

    Raises
    ------
    FitError
        If no physical pole is found, no mode passes the tests, or the data
        would need more than ``MAX_WORKING_BYTES`` of working memory (about
        8 x 16 bytes per line and FRF; the message says how to split).
    """
    from .lsfd import lsfd
    from .selection import ALPHA, linear_uncertainty, select_modes

    alpha = ALPHA if alpha is None else float(alpha)

    sub = frf if band is None else frf.band(*band)
    f_all = np.asarray(sub.f, float)
    if f_all.size and f_all.min() <= 0 and np.any(f_all > 0):  # the 0 Hz line is never fitted
        sub = sub.band(float(f_all[f_all > 0].min()), None)
    _check_size(*sub.shape)
    kw_st = dict(tol_f=tol_f, tol_damping=tol_damping, tol_mac=tol_mac)
    kw_sel = dict(
        cluster_tol_f=cluster_tol_f,
        cluster_tol_damping=cluster_tol_damping,
        cluster_tol_bandwidth=cluster_tol_bandwidth,
        min_fraction=min_fraction,
    )
    diagram = stabilization(_transposed(sub), None, orders, **kw_st)
    sel = select_poles(diagram, n_modes, **kw_sel)
    if sel.index.size == 0:
        raise FitError(
            f"PolyMAX found no stable physical pole in {diagram.band[0]:g}..{diagram.band[1]:g} Hz "
            f"over orders {int(diagram.orders.min())}..{int(diagram.orders.max())}"
        )
    wp = diagram.omega_p[sel.index]
    info = {
        "polymax_f_hz": list(pole_parameters(wp)["f_hz"]),
        "polymax_eta": list(pole_parameters(wp)["eta"]),
        "polymax_order": list(diagram.order[sel.index]),
        "cluster_size": list(sel.cluster_size),
    }
    lam2 = wp**2
    method = "polymax+ml" if refine else "polymax"
    common = dict(damping=damping, lower_residual=lower_residual, upper_residual=upper_residual)

    f = np.asarray(sub.f, float)
    H = np.asarray(sub.data, complex)
    keep = np.isfinite(H).all(axis=(1, 2)) & ((f > 0) | (not lower_residual))
    f, H = f[keep], H[keep]
    if refine:
        out, info = select_modes(
            f, H, sub.kind, lam2, damping=damping, lower_residual=lower_residual,
            upper_residual=upper_residual, alpha=alpha, n_modes=n_modes, info=info,
            max_add=max(0, int(residual_passes)) * 4,
        )
        lam2 = out["lambda2"]
        table = lsfd(sub, lam2, **common, refine=False, method=method, sort=False)
        table = table.replace(f_std=out["f_std"], eta_std=out["eta_std"])
    else:
        table = lsfd(sub, lam2, **common, refine=False, method=method, sort=False)
        lu = linear_uncertainty(f, H, sub.kind, table.lambda2, damping=damping,
                                lower_residual=lower_residual, upper_residual=upper_residual)
        table = table.replace(f_std=lu["f_std"], eta_std=lu["eta_std"])
        info.update(found_by=["start"] * lam2.size, delta_chi2=list(lu["delta_chi2"]),
                    snr=list(lu["snr"]), pair=list(lu["pair"]))

    order = np.argsort(np.sqrt(table.lambda2).real, kind="stable")
    extra = {k: np.asarray(v)[order] for k, v in info.items()}
    diagram = dataclasses.replace(diagram, selection=sel)
    table = table.select(order).replace(extra=extra, band=diagram.band, diagram=diagram)
    if return_diagram is not None:
        warnings.warn("polymax(return_diagram=...) is deprecated: polymax returns the ModalTable, "
                      "its stabilisation diagram is table.diagram (selection: table.diagram.selection)",
                      DeprecationWarning, stacklevel=2)
        if return_diagram:
            return table, diagram, sel
    return table
