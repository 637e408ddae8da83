"""FRF synthesis from modal parameters and synthetic test FRFs with known truth.

Modal models (time dependence ``e^{+i omega t}``, receptance form)
-----------------------------------------------------------------
* hysteretic: ``H(omega) = sum_r A_r / (lambda_r^2 - omega^2) + U - L / omega^2``
  with ``lambda_r^2 = omega_r^2 (1 + i eta_r)``, modal constants ``A_r``
  [m/N * rad^2/s^2 = 1/kg], upper residual ``U`` [m/N] (stiffness-like, modes
  above the band) and lower residual ``L`` [1/kg] (mass-like, modes below the
  band).
* viscous: ``H(omega) = sum_r R_r / (i omega - s_r) + conj(R_r) / (i omega - conj(s_r))
  + U - L / omega^2`` with Laplace poles ``s_r = i omega_p,r`` and residues
  ``R_r`` [m/N * rad/s].  For a proportionally damped mode with modal
  constant ``A = phi_j phi_k / m_r``, ``R = A / (2 i omega_d)``.

Other FRF kinds multiply the receptance by ``(i omega)^p`` (mobility p = 1,
accelerance p = 2).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError, ModelError
from ..frf import FRF
from .modal_model import _kind_power, modal_frf_array, modal_receptance  # noqa: F401  (re-exported)

if TYPE_CHECKING:  # pragma: no cover
    from .table import ModalTable

__all__ = [
    "modal_receptance",
    "modal_frf_array",
    "make_modes",
    "synthetic_frf",
    "add_noise",
    "frf_from_matrices",
    "modes_from_matrices",
]


def make_modes(
    f_hz: ArrayLike,
    shapes: ArrayLike,
    *,
    eta: ArrayLike | None = None,
    zeta: ArrayLike | None = None,
    modal_mass: ArrayLike = 1.0,
    reference_index: Sequence[int] | int = 0,
    response: Sequence[str] | None = None,
) -> "ModalTable":
    """Known-truth modal table from natural frequencies, damping and shapes.

    Give exactly one of ``eta`` (hysteretic modes, ``f_hz = omega_r / 2 pi``)
    or ``zeta`` (proportionally damped viscous modes, ``f_hz = omega_n / 2 pi``
    the undamped natural frequency).

    Parameters
    ----------
    f_hz : array_like, shape (n_modes,)
        Natural frequencies [Hz] (``omega_r/2pi`` hysteretic,
        ``omega_n/2pi`` viscous).
    shapes : array_like, shape (n_dof, n_modes)
        Real or complex mode shapes [-] (mass-normalised with ``modal_mass``).
    eta : array_like, optional
        Loss factors [-].
    zeta : array_like, optional
        Viscous damping ratios [-].
    modal_mass : float or array_like, shape (n_modes,)
        Modal masses m_r [kg]; modal constants are
        ``A_r,jk = phi_jr phi_kr / m_r`` [1/kg].
    reference_index : int or sequence of int
        Shape rows used as references (inputs).
    response : sequence of str, optional
        Labels of the n_dof shape rows (default "1Z+", "2Z+", ...).

    Returns
    -------
    ModalTable
        With ``residues`` (n_modes, n_dof, n_ref), ``method="truth"``.
    """
    from .poles import lambda2_from_f_eta, lambda2_from_omega_pole, omega_pole_from_fn_zeta
    from .table import ModalTable

    f_hz = np.atleast_1d(np.asarray(f_hz, dtype=float))
    phi = np.asarray(shapes)
    if phi.ndim == 1:
        phi = phi[:, None]
    if phi.shape[1] != f_hz.size:
        raise DataError(f"shapes have {phi.shape[1]} modes, f_hz has {f_hz.size}")
    if (eta is None) == (zeta is None):
        raise DataError("give exactly one of eta (hysteretic) or zeta (viscous)")
    m = np.broadcast_to(np.asarray(modal_mass, dtype=float), f_hz.shape)
    refs = [int(reference_index)] if np.isscalar(reference_index) else [int(i) for i in reference_index]
    a = phi[:, None, :].transpose(2, 0, 1) * phi[refs, :].T[:, None, :] / m[:, None, None]
    if response is None:
        response = [f"{j + 1}Z+" for j in range(phi.shape[0])]
    response = [str(r) for r in response]
    reference = [response[i] for i in refs]
    if eta is not None:
        lam2 = lambda2_from_f_eta(f_hz, np.broadcast_to(np.asarray(eta, float), f_hz.shape))
        damping = "hysteretic"
        res = a
    else:
        wp = omega_pole_from_fn_zeta(f_hz, np.broadcast_to(np.asarray(zeta, float), f_hz.shape))
        lam2 = lambda2_from_omega_pole(wp)
        damping = "viscous"
        res = a / (2j * wp.real)[:, None, None]
    return ModalTable(
        lambda2=lam2,
        residues=res,
        response=response,
        reference=reference,
        damping=damping,
        method="truth",
    )


def add_noise(data: ArrayLike, noise: float, seed: int | None | np.random.Generator = None) -> np.ndarray:
    """Add circular complex Gaussian noise relative to each FRF's RMS.

    Parameters
    ----------
    data : array_like, shape (n_f, n_out, n_in)
        FRF values.
    noise : float
        Noise standard deviation as a fraction of the RMS magnitude of each
        FRF over its lines [-] (0.01 = 1 %).
    seed : int, Generator or None
        Seed of :func:`numpy.random.default_rng` (deterministic when given).

    Returns
    -------
    ndarray of complex
        Noisy copy; ``E|n|^2 = (noise * rms)^2``.
    """
    d = np.asarray(data, dtype=complex)
    if noise == 0:
        return d.copy()
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(d) ** 2, axis=0, keepdims=True))
    n = rng.standard_normal(d.shape) + 1j * rng.standard_normal(d.shape)
    return d + noise * rms * n / np.sqrt(2.0)


def synthetic_frf(
    f: ArrayLike,
    modes: "ModalTable",
    *,
    kind: str = "accelerance",
    noise: float = 0.0,
    seed: int | None | np.random.Generator = None,
    lower_residual: ArrayLike | None = None,
    upper_residual: ArrayLike | None = None,
) -> FRF:
    """Synthetic FRF from a known modal table, with optional seeded noise.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequency lines [Hz] (need not start at 0 or be uniform; f = 0 is
        allowed without a lower residual).
    modes : ModalTable
        Truth with residues (e.g. from :func:`make_modes`).
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind of the output.
    noise : float
        Relative noise level (fraction of each FRF's RMS) [-].
    seed : int, Generator or None
        Random seed.
    lower_residual, upper_residual : array_like, shape (n_out, n_in), optional
        Residual terms [1/kg] and [m/N] (see module docstring).

    Returns
    -------
    FRF
    """
    f = np.asarray(f, dtype=float)
    clean = modes.synthesize(
        f, kind=kind, lower_residual=lower_residual, upper_residual=upper_residual
    )
    if noise:
        return clean.replace(data=add_noise(clean.data, noise, seed))
    return clean


def frf_from_matrices(
    f: ArrayLike,
    M: ArrayLike,
    K: ArrayLike,
    C: ArrayLike | None = None,
    D: ArrayLike | None = None,
    *,
    response_index: Sequence[int] | None = None,
    reference_index: Sequence[int] | None = None,
    kind: str = "receptance",
    response: Sequence[str] | None = None,
) -> FRF:
    """Exact FRF of ``M x'' + C x' + (K + i D) x = F`` (direct solve per line).

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequency lines [Hz].
    M, K : array_like, shape (n, n)
        Mass [kg] and stiffness [N/m] matrices.
    C : array_like, shape (n, n), optional
        Viscous damping matrix [N s/m].
    D : array_like, shape (n, n), optional
        Hysteretic damping matrix [N/m] (complex stiffness ``K + i D``).
    response_index, reference_index : sequence of int, optional
        DOF indices of outputs / inputs (default: all / the first).
    kind : {"receptance", "mobility", "accelerance"}
        Output kind.
    response : sequence of str, optional
        Labels of all n DOFs (default "1Z+", ...).

    Returns
    -------
    FRF
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=complex)
    n = M.shape[0]
    if M.shape != (n, n) or K.shape != (n, n):
        raise ModelError(f"M and K must be square of equal size, got {M.shape} and {K.shape}")
    if D is not None:
        K = K + 1j * np.asarray(D, dtype=float)
    Cm = np.zeros((n, n)) if C is None else np.asarray(C, dtype=float)
    f = np.asarray(f, dtype=float)
    w = 2 * np.pi * f
    out = list(range(n)) if response_index is None else [int(i) for i in response_index]
    inp = [0] if reference_index is None else [int(i) for i in reference_index]
    Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * Cm[None]
    rhs = np.zeros((n, len(inp)), dtype=complex)
    rhs[inp, range(len(inp))] = 1.0
    H = np.linalg.solve(Z, np.broadcast_to(rhs, (f.size, n, len(inp))))[:, out, :]
    p = _kind_power(kind)
    if p:
        H = H * ((1j * w) ** p)[:, None, None]
    labels = [f"{j + 1}Z+" for j in range(n)] if response is None else [str(r) for r in response]
    return FRF(f, H, [labels[i] for i in out], [labels[i] for i in inp], kind=kind)


def modes_from_matrices(
    M: ArrayLike,
    K: ArrayLike,
    C: ArrayLike | None = None,
    D: ArrayLike | None = None,
    *,
    response_index: Sequence[int] | None = None,
    reference_index: Sequence[int] | None = None,
    response: Sequence[str] | None = None,
) -> "ModalTable":
    """Exact complex modes of a matrix model as a :class:`ModalTable`.

    Viscous (``C`` given, ``D`` None): state-space eigenproblem
    ``(s A + B) y = 0`` with ``A = [[C, M], [M, 0]]``, ``B = [[K, 0], [0, -M]]``;
    residues ``R_r = psi_r psi_r^T / (y_r^T A y_r)``, omega-plane poles
    ``omega_p = -i s`` with ``Re omega_p > 0``; ``lambda^2 = omega_p^2``.
    Hysteretic (``C`` None): ``(K + i D) phi = lambda^2 M phi`` with modal
    constants ``phi phi^T / (phi^T M phi)``.

    Parameters
    ----------
    M, K, C, D : array_like, shape (n, n)
        Mass [kg], stiffness [N/m], viscous [N s/m], hysteretic [N/m] matrices.
    response_index, reference_index : sequence of int, optional
        Rows / columns of the residue matrices kept (default all / first).
    response : sequence of str, optional
        Labels of all n DOFs.

    Returns
    -------
    ModalTable
        Modes sorted by frequency, ``method="truth"``.
    """
    import scipy.linalg as sla

    from .table import ModalTable

    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    n = M.shape[0]
    out = list(range(n)) if response_index is None else [int(i) for i in response_index]
    inp = [0] if reference_index is None else [int(i) for i in reference_index]
    labels = [f"{j + 1}Z+" for j in range(n)] if response is None else [str(r) for r in response]
    if C is not None and D is not None:
        raise ModelError("give either a viscous C or a hysteretic D matrix, not both")
    if C is not None:
        C = np.asarray(C, dtype=float)
        Z = np.zeros((n, n))
        A = np.block([[C, M], [M, Z]])
        B = np.block([[K, Z], [Z, -M]])
        s, Y = sla.eig(-B, A)
        wp = -1j * s
        keep = wp.real > 0
        s, Y, wp = s[keep], Y[:, keep], wp[keep]
        order = np.argsort(np.abs(wp))
        s, Y, wp = s[order], Y[:, order], wp[order]
        a = np.einsum("ir,ij,jr->r", Y, A, Y)
        psi = Y[:n]
        res = np.einsum("ir,kr->rik", psi[out], psi[inp]) / a[:, None, None]
        return ModalTable(
            lambda2=wp**2, residues=res, response=[labels[i] for i in out],
            reference=[labels[i] for i in inp], damping="viscous", method="truth",
        )
    Kc = K.astype(complex) + (0 if D is None else 1j * np.asarray(D, dtype=float))
    lam2, Phi = sla.eig(Kc, M)
    order = np.argsort(lam2.real)
    lam2, Phi = lam2[order], Phi[:, order]
    mr = np.einsum("ir,ij,jr->r", Phi, M, Phi)
    res = np.einsum("ir,kr->rik", Phi[out], Phi[inp]) / mr[:, None, None]
    return ModalTable(
        lambda2=lam2, residues=res, response=[labels[i] for i in out],
        reference=[labels[i] for i in inp], damping="hysteretic", method="truth",
    )
