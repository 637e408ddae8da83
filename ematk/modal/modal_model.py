"""FRFs of a modal model (receptance, mobility, accelerance), vectorised over lines and modes.

The model of :mod:`ematk.modal.synth` (see its notes): hysteretic
``H = sum_r A_r / (lambda_r^2 - omega^2) + U - L / omega^2`` or viscous
``H = sum_r R_r / (i omega - s_r) + conj(R_r) / (i omega - conj(s_r)) + U - L / omega^2``.
Used by :class:`~ematk.modal.table.ModalTable` and every estimator; it depends only on
:mod:`ematk.modal.poles`, so that the table and the synthesis helpers do not import each other.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError
from ..frf import KIND_POWER
from .poles import omega_pole_from_lambda2

__all__ = ["modal_receptance", "modal_frf_array"]


def _kind_power(kind: str) -> int:
    try:
        return KIND_POWER[str(kind).lower()]
    except KeyError:
        raise DataError(f"FRF kind must be one of {tuple(KIND_POWER)}, got {kind!r}") from None


def modal_receptance(
    omega: ArrayLike,
    lambda2: ArrayLike,
    residues: ArrayLike,
    damping: str = "hysteretic",
    lower_residual: ArrayLike | None = None,
    upper_residual: ArrayLike | None = None,
) -> np.ndarray:
    """Receptance matrix of a modal model, vectorised over lines and modes.

    Parameters
    ----------
    omega : array_like, shape (n_f,)
        Angular frequency [rad/s].
    lambda2 : array_like, shape (n_modes,)
        Complex eigenvalues ``lambda^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2];
        for ``damping="viscous"`` the omega-plane pole is ``sqrt(lambda^2)``.
    residues : array_like, shape (n_modes, n_out, n_in)
        Modal constants ``A_r`` [1/kg] (hysteretic) or residues ``R_r``
        [m/N rad/s] (viscous), see module docstring.
    damping : {"hysteretic", "viscous"}
        Which modal model the residues belong to.
    lower_residual : array_like, shape (n_out, n_in), optional
        ``L`` [1/kg]: adds ``-L / omega^2``.
    upper_residual : array_like, shape (n_out, n_in), optional
        ``U`` [m/N]: adds ``U``.

    Returns
    -------
    ndarray of complex, shape (n_f, n_out, n_in)
        Receptance [m/N].
    """
    w = np.asarray(omega, dtype=float).reshape(-1)
    lam2 = np.asarray(lambda2, dtype=complex).reshape(-1)
    res = np.asarray(residues, dtype=complex)
    if res.ndim == 1:
        res = res[:, None, None]
    if res.shape[0] != lam2.size:
        raise DataError(f"residues have {res.shape[0]} modes, lambda2 has {lam2.size}")
    if damping == "hysteretic":
        basis = 1.0 / (lam2[None, :] - (w**2)[:, None])  # (n_f, n_modes)
        h = np.einsum("fr,rij->fij", basis, res)
    elif damping == "viscous":
        s = 1j * omega_pole_from_lambda2(lam2)
        iw = 1j * w[:, None]
        b1 = 1.0 / (iw - s[None, :])
        b2 = 1.0 / (iw - np.conj(s)[None, :])
        h = np.einsum("fr,rij->fij", b1, res) + np.einsum("fr,rij->fij", b2, np.conj(res))
    else:
        raise DataError(f"damping must be 'hysteretic' or 'viscous', got {damping!r}")
    if upper_residual is not None:
        h = h + np.asarray(upper_residual, dtype=complex).reshape(h.shape[1:])[None]
    if lower_residual is not None:
        if np.any(w == 0):
            raise DataError("a lower residual term -L/omega^2 is undefined at f = 0 Hz")
        h = h - np.asarray(lower_residual, dtype=complex).reshape(h.shape[1:])[None] / (
            w**2
        )[:, None, None]
    return h


def modal_frf_array(
    omega: ArrayLike,
    lambda2: ArrayLike,
    residues: ArrayLike,
    kind: str = "receptance",
    damping: str = "hysteretic",
    lower_residual: ArrayLike | None = None,
    upper_residual: ArrayLike | None = None,
) -> np.ndarray:
    """FRF array ``(n_f, n_out, n_in)`` of a modal model in the given kind.

    Parameters are those of :func:`modal_receptance`; ``kind`` in
    {"receptance", "mobility", "accelerance"} multiplies the receptance
    [m/N] by ``(i omega)^p``, giving [m/s/N] or [m/s^2/N].
    """
    p = _kind_power(kind)
    w = np.asarray(omega, dtype=float).reshape(-1)
    h = modal_receptance(w, lambda2, residues, damping, lower_residual, upper_residual)
    if p:
        h = h * ((1j * w) ** p)[:, None, None]
    return h
