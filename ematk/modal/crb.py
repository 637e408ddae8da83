"""Cramér-Rao lower bound of modal parameters estimated from FRFs.

Data model: FRFs ``H_j(omega_l)`` in their own kind (receptance, mobility or
accelerance, ``(i omega)^k`` times the receptance) are the modal model of
:mod:`ematk.modal.lsfd` (time dependence ``e^{+i omega t}``)::

    hysteretic:  H = (i omega)^k [ sum_r A_r / (lambda_r^2 - omega^2) + U - L / omega^2 ]
    viscous:     H = (i omega)^k [ sum_r R_r / (i omega - s_r) + conj(R_r) / (i omega - conj(s_r))
                                   + U - L / omega^2 ]

plus independent circular complex Gaussian noise on every line, of standard
deviation ``sigma_j`` per FRF (``E|n|^2 = sigma_j^2``, i.e. real and
imaginary parts each of variance ``sigma_j^2 / 2``), constant over the lines.

Parameters: per mode ``u_r = ln omega_r^2`` and ``v_r = ln eta_r``
(``lambda_r^2 = omega_r^2 (1 + i eta_r)``), and as nuisance parameters the
complex modal constants (residues) of every FRF and its lower and upper
residual terms.  The bound on the pole parameters is the inverse of the
Schur complement of the Fisher information with respect to the nuisance
parameters.  It is computed by variable projection: the Fisher information
of ``(u, v)`` with the linear coefficients eliminated is ``J^T J`` with
``J = (I - P) dB/d(u, v) c`` the projected Jacobian of the noise-weighted
real-stacked model (``P`` the projector on the basis of the linear
coefficients, ``c`` their true values) -- the same Jacobian as the
maximum-likelihood pole update :func:`ematk.modal.lsfd.lsfd_arrays`
(``refine=True``), evaluated at the truth (where it is exact).  First-order
propagation gives ``f_std = f / 2 * std(u)`` [Hz], ``eta_std = eta *
std(v)`` [-], ``zeta_std`` and ``f_n_std``.

Relation to :func:`ematk.modal.synthetic_frf`: ``synthetic_frf(f, modes,
kind=kind, noise=q)`` adds ``q * rms_j * (n1 + i n2) / sqrt(2)`` with
``n1, n2`` standard normal and ``rms_j`` the RMS magnitude of the clean FRF
``j`` over the lines ``f``: the complex noise std is ``sigma_j = q *
rms_j`` (each of real/imaginary part ``q * rms_j / sqrt(2)``).
:func:`noise_std_from_level` returns these ``sigma_j``; ``cramer_rao(...,
noise_level=q)`` uses them.

Verified in ``tests/modal/test_crb.py``: against a finite-difference Fisher
information on the full parameter vector (poles, residues, residuals)
inverted without projection (agreement ~1e-8), against the Monte-Carlo
scatter of the ML estimator (std/CRB 0.86-1.09 over 60 draws) and for the
scaling with the noise level.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError, FitError
from ..frf import KIND_POWER
from .lsfd import _Basis, _params, _projected_jacobian, _solve
from .poles import f_eta_from_lambda2, fn_from_lambda2, zeta_from_lambda2
from .table import ModalTable

__all__ = ["CRBResult", "cramer_rao", "noise_std_from_level"]

_DAMPING = ("hysteretic", "viscous")


@dataclass(frozen=True)
class CRBResult:
    """Cramér-Rao bound of the modal parameters of each mode (see :func:`cramer_rao`).

    Attributes
    ----------
    f_hz, eta, zeta : ndarray (n_modes,)
        True natural frequency [Hz], loss factor [-] and viscous ratio [-].
    f_std : ndarray (n_modes,)
        Lower bound of the standard deviation of ``f_hz`` [Hz].
    eta_std : ndarray (n_modes,)
        Lower bound of the standard deviation of ``eta`` [-].
    zeta_std : ndarray (n_modes,)
        Lower bound of the standard deviation of ``zeta`` [-].
    f_n_std : ndarray (n_modes,)
        Lower bound of the standard deviation of the undamped (viscous)
        natural frequency ``|omega_p| / 2 pi`` [Hz].
    cov : ndarray (2 n_modes, 2 n_modes)
        Bound on the covariance of ``(ln omega_r^2 of all modes, ln eta_r of
        all modes)`` [-].
    fisher : ndarray (2 n_modes, 2 n_modes)
        Fisher information of these parameters, nuisance parameters
        eliminated [-].
    model_error : float
        Relative RMS residual of the clean FRFs projected on the model basis
        at the true poles [-]: ~1e-12 when the data follow the fitted model
        (otherwise the bound is for a mis-specified model).
    n_lines : int
        Number of lines used.
    """

    f_hz: np.ndarray
    eta: np.ndarray
    zeta: np.ndarray
    f_std: np.ndarray
    eta_std: np.ndarray
    zeta_std: np.ndarray
    f_n_std: np.ndarray
    cov: np.ndarray
    fisher: np.ndarray
    model_error: float
    n_lines: int

    @property
    def f_rel_std(self) -> np.ndarray:
        """``f_std / f_hz`` [-]."""
        return self.f_std / self.f_hz

    @property
    def eta_rel_std(self) -> np.ndarray:
        """``eta_std / eta`` [-]."""
        return self.eta_std / self.eta


def _clean(f: np.ndarray, modes: ModalTable, kind: str, response, reference) -> np.ndarray:
    if not isinstance(modes, ModalTable):
        raise DataError(f"modes must be a ModalTable with residues, got {type(modes).__name__}")
    if modes.residues is None:
        raise DataError("the Cramér-Rao bound needs the true residues: modes has none")
    if kind not in KIND_POWER:
        raise DataError(f"FRF kind must be one of {tuple(KIND_POWER)}, got {kind!r}")
    resp = None if response is None else ([response] if isinstance(response, str) else list(response))
    ref = None if reference is None else ([reference] if isinstance(reference, str) else list(reference))
    try:
        return np.asarray(modes.synthesize(f, kind=kind, response=resp, reference=ref).data, complex)
    except ValueError as exc:  # unknown label in list.index
        raise DataError(f"response/reference not in the table: {exc}") from exc


def noise_std_from_level(
    f: ArrayLike,
    modes: ModalTable,
    noise: float,
    kind: str = "accelerance",
    *,
    response: Any = None,
    reference: Any = None,
) -> np.ndarray:
    """Complex noise standard deviation of :func:`ematk.modal.synthetic_frf` per FRF.

    ``synthetic_frf(f, modes, kind=kind, noise=noise)`` adds circular
    complex Gaussian noise with ``E|n|^2 = (noise * rms_j)^2``, ``rms_j``
    the RMS magnitude of the clean FRF ``j`` over the lines ``f``.

    Parameters
    ----------
    f : array_like (n_f,)
        The lines [Hz] given to ``synthetic_frf`` (the RMS is over these).
    modes : ModalTable
        Truth with residues.
    noise : float
        Relative noise level of ``synthetic_frf`` [-] (0.01 = 1 %).
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    response, reference : label(s), optional
        Subset of the table's DOF labels.

    Returns
    -------
    ndarray (n_out, n_in)
        ``noise * rms_j``, the std of the complex noise [SI unit of ``kind``:
        m/N, m/(N s) or m/(N s^2)].
    """
    f = np.asarray(f, dtype=float).reshape(-1)
    clean = _clean(f, modes, kind, response, reference)
    if not (np.isfinite(noise) and noise >= 0):
        raise DataError(f"noise level must be finite and >= 0, got {noise!r}")
    return float(noise) * np.sqrt(np.mean(np.abs(clean) ** 2, axis=0))


def cramer_rao(
    f: ArrayLike,
    modes: ModalTable,
    kind: str = "accelerance",
    noise_std: ArrayLike | None = None,
    *,
    noise_level: float | None = None,
    damping: str | None = None,
    lower_residual: bool = True,
    upper_residual: bool = True,
    response: Any = None,
    reference: Any = None,
) -> CRBResult:
    """Cramér-Rao lower bound of ``f``, ``eta`` (and ``zeta``) of every mode from FRFs.

    The bound for any unbiased estimator that fits the modal model (poles
    common to all FRFs, complex residues and residual terms free per FRF)
    to FRFs with additive circular complex Gaussian noise (module
    docstring).  Single-FRF estimators (e.g. :func:`ematk.modal.rfp`):
    select that FRF with ``response``/``reference``.

    Parameters
    ----------
    f : array_like (n_f,)
        Frequency lines of the fit [Hz] (lines at ``f <= 0`` are ignored
        when ``lower_residual``, as :func:`ematk.modal.lsfd.lsfd` does).
    modes : ModalTable
        True modes with residues (e.g. from :func:`ematk.modal.make_modes`).
    kind : {"receptance", "mobility", "accelerance"}
        Kind of the measured FRFs (the noise is white in this kind).
    noise_std : float or array_like (n_out, n_in), optional
        Standard deviation of the complex noise of each FRF per line
        (``E|n|^2 = noise_std^2``) [SI unit of ``kind``: m/N, m/(N s),
        m/(N s^2)].
    noise_level : float, optional
        Instead of ``noise_std``: the relative level of
        :func:`ematk.modal.synthetic_frf` [-] (see
        :func:`noise_std_from_level`; the RMS is taken over ``f``, so pass
        the lines given to ``synthetic_frf``).
    damping : {"hysteretic", "viscous"}, optional
        Modal model fitted (default: ``modes.damping``).
    lower_residual, upper_residual : bool
        Whether the fitted model has the residual terms (nuisance
        parameters; their true values are those of the clean FRFs' fit,
        zero for data synthesised without residuals).
    response, reference : label(s), optional
        Subset of the table's DOF labels (the FRFs of the fit).

    Returns
    -------
    CRBResult
        Per mode ``f_std`` [Hz], ``eta_std`` [-], ``zeta_std`` [-],
        ``f_n_std`` [Hz]; the covariance bound and Fisher information of
        ``(ln omega_r^2, ln eta_r)``.

    Raises
    ------
    DataError
        Bad inputs (neither or both noise arguments, wrong shapes, unknown
        kind/damping, non-positive noise).
    FitError
        Too few lines for the number of parameters, or a singular Fisher
        information (a mode without any response in the selected FRFs).
    """
    damping = modes.damping if damping is None else damping
    if damping not in _DAMPING:
        raise DataError(f"damping must be one of {_DAMPING}, got {damping!r}")
    f = np.asarray(f, dtype=float).reshape(-1)
    if (noise_std is None) == (noise_level is None):
        raise DataError("give exactly one of noise_std [SI unit of the FRF] and noise_level [-]")
    clean = _clean(f, modes, kind, response, reference)
    if noise_std is None:
        sig = noise_std_from_level(f, modes, float(noise_level), kind, response=response,
                                   reference=reference)
    else:
        if np.ndim(noise_std) != 0 and np.shape(noise_std) != clean.shape[1:]:
            raise DataError(f"noise_std must be a scalar or of shape (n_out, n_in) = {clean.shape[1:]}, "
                            f"got {np.shape(noise_std)}")
        sig = np.broadcast_to(np.asarray(noise_std, dtype=float), clean.shape[1:])
    sig = np.asarray(sig, dtype=float)
    if not np.all(np.isfinite(sig) & (sig > 0)):
        raise DataError(f"noise standard deviations must be finite and > 0, got {sig}")
    keep = np.isfinite(clean).all(axis=(1, 2))
    if lower_residual:
        keep &= f > 0
    f, clean = f[keep], clean[keep]
    lam2 = np.array(modes.lambda2, dtype=complex)
    m = lam2.size
    n_f, n_out, n_in = clean.shape
    basis = _Basis(2 * np.pi * f, KIND_POWER[kind], damping, lower_residual, upper_residual)
    if basis.n_cols(m) >= 2 * n_f:
        raise FitError(f"{basis.n_cols(m)} linear unknowns per FRF for {n_f} lines")
    # real-stacked data weighted by the std of each real component, sigma / sqrt(2)
    w = (np.sqrt(2.0) / sig).reshape(-1)
    Yc = clean.reshape(n_f, n_out * n_in)
    Y = np.vstack([Yc.real, Yc.imag]) * w
    x = _params(lam2)
    B, dcols = basis.build(lam2, deriv=True)
    C, resid, Q = _solve(B, Y)
    model_error = float(np.linalg.norm(resid) / max(np.linalg.norm(Y), np.finfo(float).tiny))
    J = _projected_jacobian(basis, x, lam2, dcols, C, Q, Y.shape)
    fisher = J.T @ J
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    if s.size == 0 or not np.all(np.isfinite(s)) or s.min() <= 1e-12 * s.max():
        raise FitError("the Fisher information of the poles is singular: a mode has no response "
                       "in the selected FRFs, or two modes coincide")
    cov = (vt.T / s**2) @ vt
    sd = np.sqrt(np.diag(cov))
    f_hz, eta = f_eta_from_lambda2(lam2)
    f_std = 0.5 * f_hz * sd[:m]
    eta_std = eta * sd[m:]
    # zeta = sin(arctan(eta) / 2) depends on eta only
    zeta_std = np.abs(0.5 * np.cos(0.5 * np.arctan(eta)) / (1.0 + eta**2)) * eta_std
    # ln f_n = u / 2 + ln(1 + eta^2) / 4: gradient (1/2, eta^2 / (2 (1 + eta^2))) per mode
    gu = np.full(m, 0.5)
    gv = eta**2 / (2.0 * (1.0 + eta**2))
    idx = np.arange(m)
    var_ln_fn = (gu**2 * cov[idx, idx] + 2 * gu * gv * cov[idx, idx + m] + gv**2 * cov[idx + m, idx + m])
    f_n = fn_from_lambda2(lam2)
    return CRBResult(
        f_hz=f_hz,
        eta=eta,
        zeta=zeta_from_lambda2(lam2),
        f_std=f_std,
        eta_std=eta_std,
        zeta_std=zeta_std,
        f_n_std=f_n * np.sqrt(np.maximum(var_ln_fn, 0.0)),
        cov=cov,
        fisher=fisher,
        model_error=model_error,
        n_lines=int(n_f),
    )
