"""Complex modes of an FE model on frequency-dependent supports (support laws): exact state
augmentation for Maxwell/viscous/hysteretic laws, per-mode Newton iteration for the others, and the
determinant residual that checks them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ModelError
from .eigen import (
    complex_modes,
)
from .modes import FEModes, _finish_modes, _select, static_zeros  # noqa: F401

if TYPE_CHECKING:
    from .model import FEModel


def _augmentation_of(law: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """``(K_a, C_a)`` on ``[q, z_1..z_n]`` that condense exactly to ``law.k(omega)``, or None.

    Maxwell: :meth:`~ematk.beam.laws.MaxwellLaw.augmented`; viscous ``k0 + i omega c``:
    ``[[k0]]``, ``[[c]]``; hysteretic ``k0 (1 + i gamma)``: ``[[k0 (1 + i gamma)]]``, no damping
    matrix.  Other laws (fractional, bands) have no finite augmentation.
    """
    from ..laws import HystereticLaw, MaxwellLaw, ViscousLaw

    if isinstance(law, MaxwellLaw):
        K, C = law.augmented()
        return K.astype(complex), C
    if isinstance(law, ViscousLaw):
        return np.array([[law.k0]], complex), np.array([[law.c]], float)
    if isinstance(law, HystereticLaw):
        return np.array([[law.k0 * (1.0 + 1j * law.gamma)]], complex), np.zeros((1, 1))
    return None


def _can_augment(model: FEModel) -> bool:
    """Whether every law support is a LawSupport of Maxwell/viscous/hysteretic laws (the augmented pencil).

    A general :class:`~ematk.beam.laws.MatrixSupport` (``terms`` an attribute, a constant ``K0`` or a
    callable part) goes to the iteration (``method="auto"`` raised AttributeError on it before).
    """
    for _, s in model.law_supports:
        if not callable(getattr(s, "terms", None)):
            return False
        if any(_augmentation_of(law) is None for law, _g in s.terms()):
            return False
    return True


def _law_modes_check(model: FEModel) -> None:
    if static_zeros(model):
        raise ModelError("rigid-body freedom with frequency-dependent supports is not supported by law_modes")


def _augmented_pencil(model: FEModel, w0: float | None = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """First-order pencil ``(A, B)`` of the state augmentation, balanced; ``(A, B, D, M_r, N_r)``.

    State ``y = [D_q^-1 q, s D_q^-1 q, D_z^-1 z]`` (``x = D y`` balancing): ``s B y = A y`` for the free
    problem and ``(s B - A) y = [0, D_q F_r, 0]`` for a force ``F_r`` on the reduced DOFs.
    """
    Kr, Mr = model.reduced()
    Kr = Kr.toarray() if hasattr(Kr, "toarray") else np.asarray(Kr, complex)
    Mr = Mr.toarray() if hasattr(Mr, "toarray") else np.asarray(Mr, float)
    Nr = Kr.shape[0]
    blocks = []
    for P, s in model.law_projections():
        for law, g in s.terms():
            Ka, Ca = _augmentation_of(law)
            blocks.append((g @ P, Ka, Ca))
    nz = sum(Ka.shape[0] - 1 for _, Ka, _ in blocks)
    Na = Nr + nz
    K = np.zeros((Na, Na), complex)
    C = np.zeros((Na, Na), complex)
    M = np.zeros((Na, Na))
    K[:Nr, :Nr] = Kr
    M[:Nr, :Nr] = Mr
    j = Nr
    for p, Ka, Ca in blocks:
        m = Ka.shape[0] - 1
        z = slice(j, j + m)
        for A, Aa in ((K, Ka), (C, Ca)):
            A[:Nr, :Nr] += Aa[0, 0] * np.outer(p, p)
            A[:Nr, z] += np.outer(p, Aa[0, 1:])
            A[z, :Nr] += np.outer(Aa[1:, 0], p)
            A[z, z] += Aa[1:, 1:]
        j += m
    if np.any(C[:Nr, Nr:] != 0) or np.any(C[Nr:, :Nr] != 0):  # pragma: no cover - structure of the laws
        raise ModelError("state augmentation: damping coupling between q and internal DOFs is not supported")
    # (K + s C + s^2 M) x = 0 with s = i lambda (time dependence e^{+i lambda t}).  The internal
    # DOFs are massless with damping only (C_zz = diag(k_j tau_j) > 0, no C_qz): the first-order
    # form on [q, v = s q, z] has a nonsingular B and no infinite eigenvalues,
    #   s [[I, 0, 0], [0, M, 0], [0, 0, C_zz]] = [[0, I, 0], [-K_qq, -C_qq, -K_qz], [-K_zq, 0, -K_zz]]
    # Balanced first (x = D y, D = diag|K|^-1/2): unbalanced, the eigenvalues lose ~7 digits.
    dk = np.abs(np.diag(K))
    D = 1.0 / np.sqrt(np.where(dk > 0, dk, 1.0))
    Ks = D[:, None] * K * D[None, :]
    Cs = D[:, None] * C * D[None, :]
    Ms = D[:Nr, None] * Mr * D[None, :Nr]
    if w0 is None:  # velocity scale v = s q / w0: the median nodal frequency of the balanced matrices
        w0 = float(np.median(np.sqrt(np.abs(np.diag(Ks)[:Nr]) / np.maximum(np.diag(Ms), 1e-300))))
    q, z = slice(0, Nr), slice(Nr, Na)
    Z0 = np.zeros
    A = np.block([
        [Z0((Nr, Nr)), w0 * np.eye(Nr), Z0((Nr, nz))],
        [-Ks[q, q] / w0, -Cs[q, q], -Ks[q, z] / w0],
        [-Ks[z, q], Z0((nz, Nr)), -Ks[z, z]],
    ])
    B = np.block([
        [np.eye(Nr), Z0((Nr, Nr)), Z0((Nr, nz))],
        [Z0((Nr, Nr)), Ms, Z0((Nr, nz))],
        [Z0((nz, Nr)), Z0((nz, Nr)), Cs[z, z]],
    ])
    return A, B, D, Mr, Nr


def _augmented_modes(
    model: FEModel, n: int | None, f_max: float | None, polish: bool = True, rtol: float = 1e-10,
    max_iter: int = 60,
) -> FEModes:
    """Exact state augmentation: one massless internal DOF per Maxwell arm and support direction."""
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    A, B, D, Mr, Nr = _augmented_pencil(model)
    w0 = 1.0
    sv, V = sla.eig(A, B)
    ok = np.isfinite(sv)
    lam = -1j * w0 * sv[ok]
    V = D[:Nr, None] * V[:Nr, ok]
    # oscillatory roots, one per +-conj pair (Re lambda > 0); drop the relaxation roots (Re lambda = 0)
    keep = lam.real > 1e-9 * np.abs(lam)
    lam, V = lam[keep], V[:, keep]
    lam2 = lam**2
    order = np.argsort(lam2.real, kind="stable")
    lam2, V = lam2[order], V[:, order]
    phi = V
    phi = phi / np.sqrt(np.sum(phi * (Mr @ phi), axis=0))
    idx = _select(lam2, n, f_max)
    lam2, phi = lam2[idx], phi[:, idx]
    psi = phi
    if polish:
        # the pencil's rounding leaves ~1e-7 relative on lambda: Newton on the condensed problem
        lams = np.sqrt(lam2)
        psi = np.zeros_like(phi)
        for r in range(lams.size):
            lams[r], phi[:, r], psi[:, r] = _newton_law(model, lams[r], Mr, rtol, max_iter, r)
        lam2 = lams**2
    return _finish_modes(model, lam2, phi, psi, float(np.abs(lam2).max()) if lam2.size else 1.0, True)


def _newton_law(model: FEModel, lam: complex, Mr: np.ndarray, rtol: float, max_iter: int, r: int):
    """Newton on ``g(lambda) = lambda^2 - mu(lambda)``, ``mu`` the eigenvalue of ``(K(lambda), M)`` nearest ``lambda^2``."""
    prev = np.inf
    for _it in range(max_iter):
        Kl = model.reduced_at(np.array([lam]))[0]
        dK = model.reduced_at(np.array([lam]), derivative=True)[0]
        mu, yl, yr = _closest_eig(Kl, Mr, lam * lam)
        dmu = (yl @ dK @ yr) / (yl @ Mr @ yr)
        step = (lam * lam - mu) / (2.0 * lam - dmu)
        lam = lam - step
        if abs(step) <= rtol * abs(lam):
            break
        # rounding floor: the eigen-solve's own error (eps ||K|| / |lambda^2|, ~1e-9 for soft modes
        # on fine meshes) stops the quadratic convergence; accept a stagnating step below 1e-6
        if abs(step) > 0.5 * prev and abs(step) <= 1e-6 * abs(lam):
            break
        prev = abs(step)
    else:
        raise ModelError(f"law_modes: mode {r} did not converge to rtol={rtol} in {max_iter} Newton steps")
    mu, yl, yr = _closest_eig(model.reduced_at(np.array([lam]))[0], Mr, lam * lam)
    yr = yr / np.sqrt(yr @ Mr @ yr)
    yl = yl / (yl @ Mr @ yr)
    return lam, yr, yl


def _closest_eig(K: np.ndarray, M: np.ndarray, target: complex, index: int | None = None):
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    w, vl, vr = sla.eig(K, M, left=True, right=True)
    if index is None:
        k = int(np.argmin(np.abs(w - target)))
    else:
        k = int(np.argsort(w.real, kind="stable")[index])
    return w[k], vl[:, k].conj(), vr[:, k]


def law_modes(
    model: FEModel,
    n: int | None = None,
    f_max: float | None = None,
    method: str = "auto",
    omega_ref: float = 0.0,
    rtol: float = 1e-10,
    max_iter: int = 60,
    polish: bool = True,
) -> FEModes:
    """Complex modes of an FE model with frequency-dependent supports (``K(lambda) - lambda^2 M``).

    Parameters
    ----------
    model : FEModel
        Model whose system has :class:`~ematk.beam.laws.LawSupport` supports.
    n : int, optional
        Number of lowest modes [-] (by ``Re lambda^2``).
    f_max : float, optional
        Highest ``omega_r / 2 pi`` [Hz].
    method : {"auto", "augment", "iterate"}
        ``"augment"``: exact state augmentation (Maxwell, viscous and
        hysteretic laws only: one massless DOF per Maxwell arm and support
        direction, the problem ``(K + s C + s^2 M) x = 0``, ``s = i lambda``,
        is linearised and solved densely; every eigenvalue returned,
        relaxation roots with ``Re lambda = 0`` dropped; the pencil's rounding
        leaves about ``1e-7`` relative on ``lambda``, so each root is then
        polished by the Newton steps below unless ``polish=False``).  ``"iterate"``:
        per mode, starting from the linear problem with the laws frozen at
        ``omega_ref``: successive substitution ``lambda <- sqrt(mu_r(K(lambda)))``
        (``mu_r`` the r-th eigenvalue by ``Re``) until the relative step is
        ``< 1e-4``, then Newton on ``g(lambda) = lambda^2 - mu(lambda)`` with
        ``dmu/dlambda = psi^T dK/domega(lambda) phi / (psi^T M phi)`` (``mu``
        the eigenvalue of ``(K(lambda), M)`` closest to ``lambda^2``) until
        ``|d lambda| <= rtol |lambda|`` (or until the step stagnates below
        ``1e-6 |lambda|``: the dense eigen-solve's rounding ``eps ||K|| / |lambda^2|``
        is the floor, ~1e-9 for soft modes on fine meshes).  The law is evaluated at the complex
        ``lambda`` (principal ``sqrt``, ``Re lambda > 0``, ``Im lambda > 0``:
        clear of the fractional cut and the Maxwell poles on the positive
        imaginary axis; a bands law is evaluated at ``Re lambda``).
        ``"auto"``: augment when possible, otherwise iterate.
    omega_ref : float
        Frozen-law reference frequency of the start [rad/s] (default 0: static stiffness ``k*(0)``).
    rtol : float
        Relative convergence tolerance on ``lambda`` [-].
    max_iter : int
        Iterations per mode and phase [-]; not converging raises :class:`~ematk.errors.ModelError`.
    polish : bool
        Newton-polish the augmented roots (``method="augment"``).

    Returns
    -------
    FEModes
        ``lambda2 = lambda_r^2``; ``phi`` normalised ``phi^T M phi = 1`` (not the
        modal-expansion normalisation of the nonlinear problem); ``complete``
        True for ``"augment"`` (all discrete eigenvalues), False for ``"iterate"``
        (modes found from the frozen problem's list, not counted).
    """
    _law_modes_check(model)
    if method not in ("auto", "augment", "iterate"):
        raise ModelError(f"method must be 'auto', 'augment' or 'iterate', got {method!r}")
    if method == "augment" or (method == "auto" and _can_augment(model)):
        if not _can_augment(model):
            raise ModelError("method='augment' needs Maxwell, viscous or hysteretic laws only")
        return _augmented_modes(model, n, f_max, polish, rtol, max_iter)
    _, Mr = model.reduced()
    Mr = Mr.toarray() if hasattr(Mr, "toarray") else np.asarray(Mr, float)
    K_ref = model.reduced_at(np.array([omega_ref]))[0]
    lam2_0, _, _ = complex_modes(K_ref, Mr, symmetric=False)
    order = np.argsort(lam2_0.real, kind="stable")
    lam2_0 = lam2_0[order]
    n_try = lam2_0.size if n is None else min(int(n) + (4 if f_max is not None else 0), lam2_0.size)
    if f_max is not None:
        # the frozen problem may be stiffer or softer: keep a margin, select after convergence
        n_try = min(n_try, int(np.sum(np.sqrt(np.maximum(lam2_0.real, 0)) / (2 * np.pi) <= 2.0 * f_max)) + 2)
    lams = np.zeros(n_try, complex)
    phis = np.zeros((Mr.shape[0], n_try), complex)
    psis = np.zeros_like(phis)
    for r in range(n_try):
        lam = np.sqrt(complex(lam2_0[r]))
        for _ in range(max_iter):  # phase 1: successive substitution, r-th eigenvalue by Re
            mu, _, _ = _closest_eig(model.reduced_at(np.array([lam]))[0], Mr, lam * lam, index=r)
            new = np.sqrt(complex(mu))
            step = abs(new - lam)
            lam = new
            if step <= 1e-4 * abs(lam):
                break
        lams[r], phis[:, r], psis[:, r] = _newton_law(model, lam, Mr, rtol, max_iter, r)  # phase 2
    lam2 = lams**2
    order = np.argsort(lam2.real, kind="stable")
    lam2, phis, psis = lam2[order], phis[:, order], psis[:, order]
    idx = _select(lam2, n, f_max)
    return _finish_modes(model, lam2[idx], phis[:, idx], psis[:, idx], float(np.abs(lam2).max()), False)


def law_residual(model: FEModel, lambda2: Any) -> np.ndarray:
    """``sigma_min / sigma_max`` of ``K_r(lambda) - lambda^2 M_r`` at each ``lambda = sqrt(lambda2)`` [-].

    ~0 (rounding, ``1e-14``-ish) at an eigenvalue of the nonlinear problem: the determinant test.
    """
    lam2 = np.atleast_1d(np.asarray(lambda2, complex))
    lam = np.sqrt(lam2)
    _, Mr = model.reduced()
    Mr = Mr.toarray() if hasattr(Mr, "toarray") else np.asarray(Mr, float)
    Z = model.reduced_at(lam) - lam2[:, None, None] * Mr[None]
    sv = np.linalg.svd(Z, compute_uv=False)
    return sv[:, -1] / sv[:, 0]




def _mode_subset(lam: np.ndarray, n_modes: int | None) -> np.ndarray:
    """State modes kept by a truncated expansion: every relaxation root (``Re lambda = 0``) and
    the ``2 n_modes`` oscillatory roots (both signs of ``Re lambda``) of smallest ``|lambda|``."""
    if n_modes is None:
        return np.arange(lam.size)
    osc = np.abs(lam.real) > 1e-9 * np.abs(lam)
    o = np.flatnonzero(osc)
    o = o[np.argsort(np.abs(lam[o]), kind="stable")][: 2 * int(n_modes)]
    return np.sort(np.concatenate([np.flatnonzero(~osc), o]))


def augmented_modal_frf(model: FEModel, omega: np.ndarray, Fr: np.ndarray, Sr: np.ndarray,
                        n_modes: int | None = None) -> np.ndarray:
    """Receptance by the modal expansion of the state augmentation (Maxwell, viscous, hysteretic laws).

    The augmented problem is linear in ``s = i omega``: ``(s B - A) y = [0, D_q F_r, 0]``.  With the
    right and left eigenvectors of the pencil (``A v_r = s_r B v_r``, ``u_r^H A = s_r u_r^H B``; the
    pencil is not symmetric)
    ``(s B - A)^-1 = sum_r v_r u_r^H / ((s - s_r) u_r^H B v_r)``, summed over **every** state mode
    (both members of each oscillatory pair and the relaxation roots of the Maxwell arms): exact
    for the discrete model up to the eigen-solve's rounding.

    Parameters
    ----------
    model : FEModel
        Model with law supports that can be augmented.
    omega : ndarray, shape (n_f,)
        Angular frequencies [rad/s] (complex with a window).
    Fr : ndarray, shape (N_r, n_in)
        Reduced unit loads.
    Sr : ndarray, shape (n_out, N_r)
        Reduced response selection.
    n_modes : int, optional
        Oscillatory modes kept (both roots of each; relaxation roots always kept) [-]; default all.

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
        Receptance [m/N].
    """
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    if not _can_augment(model):
        raise ModelError("augmented_modal_frf needs Maxwell, viscous or hysteretic laws only")
    _law_modes_check(model)
    A, B, D, _, Nr = _augmented_pencil(model, None)
    w0 = float(np.real(A[0, Nr]))
    b = np.zeros((A.shape[0], Fr.shape[1]), complex)
    b[Nr : 2 * Nr] = D[:Nr, None] * Fr / w0
    # standard form B^-1 A: LAPACK's geev balances it (measured: 4e-10 of the peak against 6e-7
    # for the QZ pencil, whose soft modes keep the rounding of the stiff ones)
    A = np.linalg.solve(B, A)
    b = np.linalg.solve(B, b)
    sv, vl, vr = sla.eig(A, left=True, right=True)
    if not np.all(np.isfinite(sv)):  # pragma: no cover - B is nonsingular by construction
        raise ModelError("state augmentation has infinite eigenvalues")
    keep = _mode_subset(-1j * sv, n_modes)
    sv, vl, vr = sv[keep], vl[:, keep], vr[:, keep]
    nrm = np.sum(vl.conj() * vr, axis=0)  # u_r^H v_r
    out_r = (Sr * D[None, :Nr]) @ vr[:Nr]  # (n_out, n_state): x_q = D_q y_q
    in_r = (vl.conj().T @ b) / nrm[:, None]  # (n_state, n_in)
    s = 1j * np.asarray(omega, complex)
    den = 1.0 / (s[:, None] - sv[None, :])
    return np.einsum("om,fm,mi->foi", out_r, den, in_r)


def nonlinear_modal_frf(model: FEModel, omega: np.ndarray, Fr: np.ndarray, Sr: np.ndarray,
                        n_modes: int | None = None, **law_options: Any) -> np.ndarray:
    """Receptance by the modal expansion of the nonlinear eigenproblem (any law): an approximation.

    ``T(omega) = K_r(omega) - omega^2 M_r``; near a root ``lambda_r`` (:func:`law_modes`, right
    ``phi_r``, left ``psi_r``), ``T^-1 ~ phi psi^T / ((omega - lambda_r) psi^T T'(lambda_r) phi)`` with
    ``T' = dK/domega - 2 omega M``.  Each mode is taken with its mirror root in the constant-law form
    ``H ~ sum_r phi_r psi_r^T (-2 lambda_r / n_r) / (lambda_r^2 - omega^2)``, ``n_r = psi^T T'(lambda_r) phi``
    (equal to the standard expansion when the laws are constant).  **Not exact**: truncated to the
    modes found, and a non-rational law (fractional: a branch cut; bands: not analytic) has a
    non-modal part that no sum of poles carries; the error is measured in the tests.

    Parameters
    ----------
    model : FEModel
        Model with law supports.
    omega : ndarray, shape (n_f,)
        Angular frequencies [rad/s].
    Fr, Sr : ndarray
        Reduced loads ``(N_r, n_in)`` and response selection ``(n_out, N_r)``.
    n_modes : int, optional
        Modes of :func:`law_modes` summed [-] (default all of the mesh).
    **law_options
        Passed to :func:`law_modes` (``method``, ``omega_ref``, ``rtol``, ``max_iter``).

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
        Receptance [m/N].
    """
    modes = law_modes(model, n_modes, None, **law_options)
    # back to reduced coordinates: T has orthonormal columns (constraint_basis), T^T T = I
    Tt = model.T.T
    phi = np.asarray(Tt @ modes.phi)
    psi = np.asarray(Tt @ modes.psi)
    lam = np.sqrt(modes.lambda2.astype(complex))
    _, Mr = model.reduced()
    Mr = Mr.toarray() if hasattr(Mr, "toarray") else np.asarray(Mr, float)
    dK = model.reduced_at(lam, derivative=True)  # (n, N_r, N_r)
    n_r = np.einsum("ir,rij,jr->r", psi, dK, phi) - 2.0 * lam * np.einsum("ir,ij,jr->r", psi, Mr, phi)
    out_r = Sr @ phi
    in_r = (psi.T @ Fr) * (-2.0 * lam / n_r)[:, None]
    w2 = np.asarray(omega, complex) ** 2
    den = 1.0 / (modes.lambda2[None, :] - w2[:, None])
    return np.einsum("om,fm,mi->foi", out_r, den, in_r)
