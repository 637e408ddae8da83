"""LSFD: least-squares frequency-domain residues (and optional pole update).

Given poles, the FRFs of a band are fitted in the least-squares sense by the
modal model of :mod:`ematk.modal.synth` (time dependence ``e^{+i omega t}``)
in the FRF's own kind ``(i omega)^k`` (k = 0, 1, 2 for receptance, mobility,
accelerance)::

    hysteretic:  H = (i omega)^k [ sum_r A_r / (lambda_r^2 - omega^2) + U - L / omega^2 ]
    viscous:     H = (i omega)^k [ sum_r R_r / (i omega - s_r) + conj(R_r) / (i omega - conj(s_r))
                                   + U - L / omega^2 ],   s_r = i sqrt(lambda_r^2)

with complex modal constants ``A_r`` [1/kg] (or residues ``R_r``), upper
residual ``U`` [m/N] and lower residual ``L`` [1/kg] per (response,
reference) pair.  The unknowns are linear: one real least-squares problem
(real and imaginary parts stacked) with a basis common to every FRF, solved
once for all FRFs (normal equations of the column-scaled basis).

With ``refine=True`` the poles are also updated by separable nonlinear least
squares (variable projection, Kaufman Jacobian, Levenberg-Marquardt on normal
equations accumulated without forming the Jacobian, :func:`_normal_equations`:
O(n_f n_modes n_frf) time, O(n_f n_modes) memory beyond the data): the
parameters ``u_r = ln omega_r^2`` and ``v_r = ln eta_r`` minimise the weighted
residual of the model above, the residues being projected out.  This is the
maximum-likelihood estimate for circular Gaussian noise whose level is
constant over the lines of each FRF (weights: first ``1 / RMS`` of each FRF,
then ``1 / sigma`` of its residual).  The covariance of ``(u, v)`` is
``s^2 (J^T J)^{-1}`` (``J`` the projected Jacobian, ``s^2`` the weighted
residual variance), propagated to ``f_std = f / 2 * std(u)`` [Hz] and
``eta_std = eta * std(v)`` [-].

Accuracy (tests in ``tests/modal/test_lsfd*.py``): with exact poles, the
residues of a known system are recovered to 1e-8 relative without noise and
within their noise-limited accuracy at 1 % noise; MPC = 1 for real modes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from ..errors import DataError, FitError
from ..frf import KIND_POWER
from ._blas import one_thread
from .synth import modal_frf_array
from .table import ModalTable, synthesis_error

__all__ = ["lsfd", "lsfd_arrays"]

_DAMPING = ("hysteretic", "viscous")


def _as_lambda2(poles: Any) -> np.ndarray:
    if isinstance(poles, ModalTable):
        return np.array(poles.lambda2, dtype=complex)
    lam2 = np.atleast_1d(np.asarray(poles, dtype=complex)).reshape(-1)
    if lam2.size == 0:
        raise FitError("LSFD needs at least one pole")
    if np.any(~np.isfinite(lam2)):
        raise FitError(f"LSFD got non-finite poles lambda^2 = {lam2}")
    return lam2


class _Basis:
    """Real-coefficient basis of the modal model and its derivatives."""

    def __init__(self, omega: np.ndarray, kind_power: int, damping: str, lower: bool, upper: bool,
                 fixed: np.ndarray | None = None):
        self.w = omega
        self.iwk = (1j * omega) ** kind_power
        self.damping = damping
        self.lower = lower
        self.upper = upper
        # fixed poles (e.g. modes outside the band): residues free, poles not updated; their
        # columns come last, after the residual terms
        self.fixed = np.zeros(0, complex) if fixed is None else np.asarray(fixed, complex).reshape(-1)
        self._fixed_cols = None
        if self.fixed.size:
            B = self._build(self.fixed, False)[:, : 2 * self.fixed.size]
            self._fixed_cols = B

    def n_cols(self, n_modes: int) -> int:
        return 2 * n_modes + 2 * int(self.lower) + 2 * int(self.upper) + 2 * self.fixed.size

    def build(self, lam2: np.ndarray, deriv: bool = False):
        """Complex basis (n_f, n_c) of real coefficients; optionally d/dlambda2 pieces."""
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return self._build(lam2, deriv)

    def _build(self, lam2: np.ndarray, deriv: bool):
        w = self.w[:, None]
        m = lam2.size
        cols = []
        dcols = []  # (n_f, 2) per mode: derivative of the 2 mode columns w.r.t. lambda2 direction
        if self.damping == "hysteretic":
            den = lam2[None, :] - w**2
            c = self.iwk[:, None] / den
            cols = [c, 1j * c]
            if deriv:
                dc = -self.iwk[:, None] / den**2  # d c / d lambda2
                dcols = (dc, 1j * dc)
        else:
            wp = np.sqrt(lam2)
            s = 1j * wp
            e1 = 1.0 / (1j * w - s[None, :])
            e2 = 1.0 / (1j * w - np.conj(s)[None, :])
            g1 = (e1 + e2) * self.iwk[:, None]
            g2 = 1j * (e1 - e2) * self.iwk[:, None]
            cols = [g1, g2]
            if deriv:
                # d s / d lambda2 = i / (2 omega_p); the conj branch takes conj(ds)
                dcols = (e1**2 * self.iwk[:, None], e2**2 * self.iwk[:, None], 1j / (2 * wp))
        # interleave: mode r -> columns 2r, 2r+1
        B = np.empty((self.w.size, 2 * m), dtype=complex)
        B[:, 0::2] = cols[0]
        B[:, 1::2] = cols[1]
        extra = []
        if self.lower:
            h = -self.iwk / self.w**2
            extra += [h, 1j * h]
        if self.upper:
            extra += [self.iwk, 1j * self.iwk]
        if extra:
            B = np.hstack([B, np.stack(extra, axis=1)])
        if getattr(self, "_fixed_cols", None) is not None:
            B = np.hstack([B, self._fixed_cols])
        return (B, dcols) if deriv else B

    def mode_col_derivs(self, lam2: np.ndarray, dlam2: np.ndarray, dcols) -> np.ndarray:
        """Derivatives of the two columns of every mode for a change ``dlam2`` of each lambda2.

        Returns complex (n_f, m, 2).
        """
        if self.damping == "hysteretic":
            dc, idc = dcols
            return np.stack([dc * dlam2[None, :], idc * dlam2[None, :]], axis=2)
        d1, d2, dsdl = dcols
        ds = dsdl * dlam2
        a = d1 * ds[None, :]
        b = d2 * np.conj(ds)[None, :]
        return np.stack([a + b, 1j * (a - b)], axis=2)


def _real(B: np.ndarray) -> np.ndarray:
    return np.vstack([B.real, B.imag])


class _Projector:
    """Least-squares projection on the real-stacked basis (normal equations).

    Columns are scaled to unit norm and the small Gram matrix is factorised
    by Cholesky (a QR of the tall matrix would be LAPACK-bound and slower);
    falls back to an SVD-based solve if the Gram matrix is not positive
    definite.
    """

    def __init__(self, B: np.ndarray):
        Br = _real(B)
        scale = np.linalg.norm(Br, axis=0)
        scale[scale == 0] = 1.0
        self.A = Br / scale
        self.scale = scale
        G = self.A.T @ self.A
        try:
            self._cho = cho_factor(G)
            self._pinv = None
        except np.linalg.LinAlgError:
            self._cho = None
            self._pinv = np.linalg.pinv(G)

    def coeffs_scaled(self, Y: np.ndarray) -> np.ndarray:
        rhs = self.A.T @ Y
        if self._cho is not None:
            return cho_solve(self._cho, rhs)
        return self._pinv @ rhs

    def residual(self, Y: np.ndarray) -> np.ndarray:
        """``(I - P) Y``."""
        return Y - self.A @ self.coeffs_scaled(Y)


def _solve(B: np.ndarray, Y: np.ndarray):
    """Real least squares ``B c = Y``; returns coefficients, residual and the projector."""
    pr = _Projector(B)
    Cs = pr.coeffs_scaled(Y)
    resid = Y - pr.A @ Cs
    return Cs / pr.scale[:, None], resid, pr


def _complex_coeffs(C: np.ndarray, n_modes: int, basis: _Basis, n_out: int, n_in: int):
    """Residues (n_modes, n_out, n_in), lower and upper residuals (n_out, n_in) or None."""
    res = (C[0 : 2 * n_modes : 2] + 1j * C[1 : 2 * n_modes : 2]).reshape(n_modes, n_out, n_in)
    k = 2 * n_modes
    low = up = None
    if basis.lower:
        low = (C[k] + 1j * C[k + 1]).reshape(n_out, n_in)
        k += 2
    if basis.upper:
        up = (C[k] + 1j * C[k + 1]).reshape(n_out, n_in)
    return res, low, up


def _params(lam2: np.ndarray) -> np.ndarray:
    re = lam2.real
    if np.any(re <= 0):
        raise FitError(f"pole update needs poles with Re lambda^2 > 0, got {lam2}")
    eta = np.maximum(lam2.imag / re, 1e-12)
    return np.concatenate([np.log(re), np.log(eta)])


def _lam2(x: np.ndarray) -> np.ndarray:
    m = x.size // 2
    # eta kept in [1e-9, 10]: a pole never reaches the real axis (finite basis)
    return np.exp(np.clip(x[:m], -700.0, 700.0)) * (
        1.0 + 1j * np.exp(np.clip(x[m:], np.log(1e-9), np.log(10.0)))
    )


def _projected_jacobian(basis: _Basis, x: np.ndarray, lam2: np.ndarray, dcols, C: np.ndarray,
                        Q: "_Projector", shape: tuple[int, int]) -> np.ndarray:
    """Variable-projection (Kaufman) Jacobian of the residual w.r.t. x = (ln omega_r^2, ln eta_r).

    ``-(I - P) dB/dx C``: the derivative of the model with the linear
    coefficients ``C`` held fixed, projected on the orthogonal complement of
    the basis.  At zero residual (noise-free data) it equals the exact
    Golub-Pereyra Jacobian, and ``J^T J`` is the Fisher information of the
    pole parameters with the linear coefficients as nuisance parameters
    (Schur complement) for unit-variance real-stacked data.

    Parameters
    ----------
    basis : _Basis
    x : ndarray (2 m,)
        Parameters [-].
    lam2, dcols : as returned by ``basis.build(lam2, deriv=True)``
    C : ndarray (n_cols, n_c)
        Linear coefficients (unscaled) of the ``n_c`` real-stacked FRFs.
    Q : _Projector
        Projector of the basis.
    shape : (2 n_f, n_c)
        Shape of the real-stacked data.

    Returns
    -------
    ndarray (2 n_f n_c, 2 m)
        Rows ordered as ``resid.ravel()`` (line-major, FRF fastest).
    """
    m = lam2.size
    eu = np.exp(x[:m])
    ev = np.exp(x[m:])
    n_f2, n_c = shape
    Cm = C[: 2 * m].reshape(m, 2, n_c)  # coefficients of the two columns of each mode
    cols = []
    for dl in (lam2, 1j * eu * ev):  # d lambda2 / d u, d lambda2 / d v
        D = basis.mode_col_derivs(lam2, dl, dcols)  # (n_f, m, 2) complex
        Dr = np.concatenate([D.real, D.imag], axis=0)  # (2 n_f, m, 2)
        cols.append(Dr[:, :, 0, None] * Cm[None, :, 0, :] + Dr[:, :, 1, None] * Cm[None, :, 1, :])
    G = np.concatenate(cols, axis=1)  # (2 n_f, 2 m, n_c): u of all modes, then v
    G = Q.residual(G.reshape(n_f2, -1)).reshape(n_f2, 2 * m, n_c)
    return -G.transpose(0, 2, 1).reshape(n_f2 * n_c, 2 * m)


def _normal_equations(basis: _Basis, x: np.ndarray, state, shape: tuple[int, int]):
    """``J^T J`` and ``J^T r`` of the projected (Kaufman) Jacobian without forming it.

    With ``E[:, q, k] = (I - P) dB_k/dx_q`` (the projected derivatives of the two
    columns ``k`` of the mode of parameter ``q``, ``4 n_modes`` vectors) and the
    mode coefficients ``C[q, k, c]`` of FRF ``c``, the Jacobian column of ``q``
    for FRF ``c`` is ``-sum_k E[:, q, k] C[q, k, c]``, so
    ``(J^T J)_qp = sum_kj (E_qk . E_pj) (sum_c C_qkc C_pjc)`` and
    ``(J^T r)_q = -sum_kc C_qkc (E_qk . r_c)``: cost O(n_f n_modes n_frf), memory
    O(n_f n_modes) beyond the data (:func:`_projected_jacobian` is the explicit
    form, used by the Cramér-Rao bound and the tests).
    """
    lam2, dcols, C, resid, Q = state[:5]
    m = lam2.size
    eu = lam2.real
    ev = lam2.imag / lam2.real  # d lambda2 / d v = i omega^2 eta (eta as clipped in _lam2)
    n_f2, n_c = shape
    D = np.concatenate([basis.mode_col_derivs(lam2, dl, dcols) for dl in (lam2, 1j * eu * ev)], axis=1)
    Dr = np.concatenate([D.real, D.imag], axis=0)  # (2 n_f, 2 m, 2): u of all modes, then v
    E = Q.residual(Dr.reshape(n_f2, 4 * m))  # (2 n_f, 4 m), column q * 2 + k
    Cm = C[: 2 * m].reshape(m, 2, n_c)
    Cq = np.concatenate([Cm, Cm], axis=0).reshape(4 * m, n_c)  # row q * 2 + k
    M = E.T @ E
    W = Cq @ Cq.T
    JtJ = (M * W).reshape(2 * m, 2, 2 * m, 2).sum(axis=(1, 3))
    Er = E.T @ resid  # (4 m, n_c)
    Jtr = -np.sum(Cq * Er, axis=1).reshape(2 * m, 2).sum(axis=1)
    return JtJ, Jtr


@one_thread
def _refine(basis: _Basis, Y: np.ndarray, lam2_0: np.ndarray, max_nfev: int = 200):
    """Variable-projection Levenberg-Marquardt on x = (ln omega_r^2, ln eta).

    Gauss-Newton steps on the normal equations of the projected (Kaufman)
    Jacobian (:func:`_normal_equations`, the Jacobian itself is never formed), with Levenberg-Marquardt damping on the
    column-scaled system.  Stops when every parameter step is below 1e-2 of
    its standard deviation (further steps cannot change the estimate
    meaningfully), the cost decreases by less than 1e-12 of itself or not at
    all (8 rejected steps), or after ``max_nfev`` evaluations.  Returns ``(x, cov, info)`` with ``cov = s^2 (J^T J)^{-1}``,
    ``s^2`` the residual variance with ``n_data - n_parameters`` degrees of
    freedom, and ``info.nfev``.
    """
    from types import SimpleNamespace

    m = lam2_0.size
    n_par = 2 * m + basis.n_cols(m) * Y.shape[1]
    dof = Y.size - n_par
    if dof <= 0:
        raise FitError(f"pole update has {Y.size} data for {n_par} parameters")

    def evaluate(x):
        lam2 = _lam2(x)
        B, dcols = basis.build(lam2, deriv=True)
        if not (np.all(np.isfinite(B)) and all(np.all(np.isfinite(d)) for d in dcols)):
            return None
        try:
            C, resid, Q = _solve(B, Y)
            JtJ, Jtr = _normal_equations(basis, x, (lam2, dcols, C, resid, Q), Y.shape)
        except (ValueError, np.linalg.LinAlgError):  # non-finite basis products
            return None
        if not (np.all(np.isfinite(JtJ)) and np.all(np.isfinite(resid))):
            return None
        return lam2, dcols, C, resid, Q, float(np.sum(resid * resid)), JtJ, Jtr

    x = _params(lam2_0)
    st = evaluate(x)
    if st is None:
        raise FitError("pole update: the model is not finite at the starting poles")
    nfev = 1
    mu = 1e-4
    eye = np.eye(x.size)
    JtJ, Jtr = st[6], st[7]
    while nfev < max_nfev:
        d = np.sqrt(np.diag(JtJ))
        d[~(d > 0)] = 1.0
        A = JtJ / np.outer(d, d)
        g = Jtr / d
        accepted = False
        for _ in range(8):  # at most 8 rejected steps (mu x 10 each) per iteration
            if nfev >= max_nfev:
                break
            try:
                step = -np.linalg.solve(A + mu * eye, g) / d
            except np.linalg.LinAlgError:
                mu *= 10.0
                continue
            st_new = evaluate(x + step)
            nfev += 1
            if st_new is not None and st_new[5] <= st[5]:
                accepted = True
                break
            mu *= 10.0
        if not accepted:
            break
        decrease = st[5] - st_new[5]
        x = x + step
        st = st_new
        mu = max(mu / 10.0, 1e-12)
        JtJ, Jtr = st[6], st[7]
        try:
            sd = np.sqrt(np.abs(np.diag(np.linalg.inv(JtJ))) * st[5] / dof)
        except np.linalg.LinAlgError:
            sd = np.full(x.size, np.inf)
        if (np.all(np.abs(step) <= 1e-2 * sd) or np.max(np.abs(step)) < 1e-13
                or decrease <= 1e-12 * st[5]):
            break
    if not np.all(np.isfinite(x)):
        raise FitError("pole update diverged (non-finite parameters)")
    s2 = st[5] / dof
    try:
        cov = s2 * np.linalg.inv(JtJ)
    except np.linalg.LinAlgError:
        cov = np.full((2 * m, 2 * m), np.nan)
    return x, cov, SimpleNamespace(x=x, nfev=nfev)


def _synthesis(f: np.ndarray, out: dict, kind: str, damping: str) -> np.ndarray:
    """FRF (n_f, n_out, n_in) of an :func:`lsfd_arrays` result at ``f`` [Hz]."""
    return modal_frf_array(
        2 * np.pi * f,
        out["lambda2"],
        out["residues"],
        kind=kind,
        damping=damping,
        lower_residual=out["lower_residual"],
        upper_residual=out["upper_residual"],
    )


def lsfd_arrays(
    f: np.ndarray,
    H: np.ndarray,
    lambda2: np.ndarray,
    kind: str = "receptance",
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    refine: bool = False,
) -> dict[str, Any]:
    """Array-level LSFD (see :func:`lsfd`).

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz] (> 0 when ``lower_residual``).
    H : ndarray, shape (n_f, n_out, n_in)
        FRF values in SI units of ``kind``.
    lambda2 : ndarray of complex, shape (n_modes,)
        Poles ``lambda^2`` [rad^2/s^2] (initial values if ``refine``).
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    damping : {"hysteretic", "viscous"}
        Modal model.
    lower_residual, upper_residual : bool
        Include the ``-L / omega^2`` and ``U`` terms.
    refine : bool
        Update the poles by separable nonlinear least squares.

    Returns
    -------
    dict
        ``lambda2``, ``residues`` (n_modes, n_out, n_in), ``lower_residual``,
        ``upper_residual`` (n_out, n_in) or None, ``f_std`` [Hz], ``eta_std``
        [-] (NaN unless ``refine``), ``cov`` (covariance of (ln omega_r^2,
        ln eta) or None), ``nfev``.
    """
    if damping not in _DAMPING:
        raise DataError(f"damping must be one of {_DAMPING}, got {damping!r}")
    if kind not in KIND_POWER:
        raise DataError(f"FRF kind must be one of {tuple(KIND_POWER)}, got {kind!r}")
    f = np.asarray(f, float)
    H = np.asarray(H, complex)
    lam2 = _as_lambda2(lambda2)
    if lower_residual and np.any(f <= 0):
        raise DataError("LSFD with a lower residual needs lines with f > 0 Hz")
    n_f, n_out, n_in = H.shape
    basis = _Basis(2 * np.pi * f, KIND_POWER[kind], damping, lower_residual, upper_residual)
    if basis.n_cols(lam2.size) >= 2 * n_f:
        raise FitError(f"LSFD has {basis.n_cols(lam2.size)} unknowns per FRF for {n_f} lines")
    Yc = H.reshape(n_f, n_out * n_in)
    f_std = np.full(lam2.size, np.nan)
    eta_std = np.full(lam2.size, np.nan)
    cov = None
    nfev = 0
    if refine:
        rms = np.sqrt(np.mean(np.abs(Yc) ** 2, axis=0))
        rms[rms == 0] = 1.0
        x, cov, sol = _refine(basis, np.vstack([Yc.real, Yc.imag]) / rms, lam2)
        nfev += sol.nfev
        # second pass: weights from the residual level of each FRF (only
        # relative weights between FRFs matter: skipped for a single FRF or
        # when they change by less than 10 %)
        C, resid, _ = _solve(basis.build(_lam2(x)), np.vstack([Yc.real, Yc.imag]))
        sig = np.sqrt(np.mean(resid**2, axis=0))
        sig[~(sig > 0)] = 1.0
        w = rms / sig
        if w.size > 1 and w.max() / w.min() > 1.1:
            x, cov, sol = _refine(basis, np.vstack([Yc.real, Yc.imag]) / sig, _lam2(x))
            nfev += sol.nfev
        lam2 = _lam2(x)
        sd = np.sqrt(np.clip(np.diag(cov), 0, None))
        m = lam2.size
        f_hz = np.sqrt(lam2.real) / (2 * np.pi)
        eta = lam2.imag / lam2.real
        f_std = 0.5 * f_hz * sd[:m]
        eta_std = eta * sd[m:]
    C, _, _ = _solve(basis.build(lam2), np.vstack([Yc.real, Yc.imag]))
    res, low, up = _complex_coeffs(C, lam2.size, basis, n_out, n_in)
    return {
        "lambda2": lam2,
        "residues": res,
        "lower_residual": low,
        "upper_residual": up,
        "f_std": f_std,
        "eta_std": eta_std,
        "cov": cov,
        "nfev": nfev,
    }


def lsfd(
    frf: Any,
    poles: Any,
    band: tuple[float, float] | None = None,
    *,
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    refine: bool = False,
    method: str = "lsfd",
    sort: bool = True,
) -> ModalTable:
    """Residues, mode shapes and quality of FRFs for given poles.

    Parameters
    ----------
    frf : ematk.FRF
        FRFs of any kind, shape (n_f, n_out, n_in).
    poles : ModalTable or array_like of complex
        Poles as ``lambda^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2] (or a
        table whose ``lambda2`` is used).
    band : (float, float), optional
        Band (f_min, f_max) [Hz] of the fit; default all lines (lines at
        0 Hz are dropped when a lower residual is fitted).
    damping : {"hysteretic", "viscous"}
        Modal model of the residues (see module docstring).
    lower_residual, upper_residual : bool
        Fit the residual terms ``-L / omega^2`` [1/kg] and ``U`` [m/N].
    refine : bool
        Also update the poles (separable nonlinear least squares) and report
        their standard deviations ``f_std`` [Hz], ``eta_std`` [-].
    method : str
        Name stored in the table.
    sort : bool
        Sort the modes by frequency (else keep the order of ``poles``).

    Returns
    -------
    ModalTable
        ``lambda2``, ``residues`` (n_modes, n_out, n_in), ``shapes``
        (driving-point scaled to unit modal mass where the strongest
        reference of a mode is also a response, else max-normalised; see
        :func:`ematk.modal.table.shapes_from_residues`), residual terms,
        ``synthesis_error`` over the band, ``f_std``/``eta_std``.
    """
    sub = frf if band is None else frf.band(*band)
    f = np.asarray(sub.f, float)
    H = np.asarray(sub.data, complex)
    keep = np.isfinite(H).all(axis=(1, 2))
    if lower_residual:
        keep &= f > 0
    f, H = f[keep], H[keep]
    if f.size < 2:
        raise FitError(f"LSFD band {band} holds {f.size} usable lines")
    out = lsfd_arrays(f, H, _as_lambda2(poles), sub.kind, damping, lower_residual, upper_residual, refine)
    syn = _synthesis(f, out, sub.kind, damping)
    order = (
        np.argsort(np.sqrt(out["lambda2"]).real, kind="stable") if sort else np.arange(out["lambda2"].size)
    )
    return ModalTable(
        lambda2=out["lambda2"][order],
        f_std=out["f_std"][order],
        eta_std=out["eta_std"][order],
        residues=out["residues"][order],
        response=[str(d) for d in sub.response],
        reference=[str(d) for d in sub.reference],
        damping=damping,
        lower_residual=out["lower_residual"],
        upper_residual=out["upper_residual"],
        synthesis_error=synthesis_error(H, syn),
        method=method,
        band=(float(f.min()), float(f.max())),
    )
