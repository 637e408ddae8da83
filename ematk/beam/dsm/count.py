"""Wittrick-Williams count of the dynamic stiffness model and counted seeds (no FE).

For the undamped problem (real member stiffness at real ``omega``, the real part of constant
support matrices, symmetric) the number of natural frequencies below ``omega`` is (Wittrick and
Williams 1971)::

    J(omega) = J0(omega) + s{D(omega)},

``s`` the number of negative eigenvalues of the real nodal dynamic stiffness and ``J0`` the sum of
the members' clamped-clamped natural frequencies below ``omega``.  Here

* ``J0`` (:func:`member_j0`): bar ``floor(x / pi)``; bending (any theory) by splitting the
  member into sub-members each below its *pinned-pinned* fundamental (closed form for every
  theory: ``rho f Om^2 - Om ((f + rho) pi^2 + 1) + pi^4 = 0``, Euler ``Om = pi^4``; clamping the end
  rotations only raises the frequencies, Rayleigh's constraint theorem, so a sub-member has no
  clamped-clamped frequency below it) and counting the clamped interior nodes by the same
  ``LDL^T`` pivots;
* ``s{D}`` (:func:`ldl_count`): block ``LDL^T`` of the block-tridiagonal nodal matrix, per node on
  the null space of its constraint rows (so the constraints need no bordering);

Roots are isolated by the count (one batched grid, then bisection of every bracket at once) and
polished by Newton on ``det D`` (:func:`ematk.beam.dsm.newton.newton_roots`); damping (imaginary
part of constant support matrices) is switched on by continuation ``K_re + i t K_im``, ``t: 0 -> 1``
(as :mod:`ematk.beam.exact.roots`).  The count applies to symmetric constant supports only;
frequency-dependent symmetric supports are counted by the argument principle
(:mod:`ematk.beam.dsm.lawroots`, seeded by this count of the laws frozen at a real frequency),
non-symmetric ones take the FE-seeded path.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..system import BeamSystem
from .member import bending_stiffness
from .nodal import NodalModel, _member_blocks, nodal_model

_GRID = 128
_BISECT_RTOL = 2e-2
_BISECT_MAX = 60


def member_pp_om(model: NodalModel) -> np.ndarray:
    """Pinned-pinned bending fundamental ``Om = rho A omega^2 l^4 / EI`` of every member (closed form)."""
    f, rho = model.f_seg, model.rho_seg
    pi2 = np.pi**2
    B = (f + rho) * pi2 + 1.0
    c = rho * f
    disc = np.sqrt(np.maximum(B * B - 4.0 * c * pi2 * pi2, 0.0))
    return 2.0 * pi2 * pi2 / (B + disc)


def undamped_model(model: NodalModel) -> NodalModel:
    """The same model with the real part of the constant support matrices (undamped problem)."""
    return dataclasses.replace(model, K_const=model.K_const.real.astype(complex))


def damped_model(model: NodalModel, t: float) -> NodalModel:
    """Support matrices ``Re K + i t Im K`` (continuation parameter ``t`` in [0, 1])."""
    K = model.K_const
    return dataclasses.replace(model, K_const=K.real + 1j * t * K.imag)


def member_j0(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Clamped-clamped natural frequencies of every member below ``omega`` [rad/s], summed (int (n_f,)).

    Bar: ``floor(x / pi)``, ``x = omega l sqrt(rho / E)``.  Bending (any theory): the member split
    into ``k`` equal sub-members each below its pinned-pinned fundamental (so their own ``J0`` is 0),
    and the Wittrick-Williams count of the ``k - 1`` interior nodes with clamped ends (block
    ``LDL^T`` pivots of the Toeplitz block-tridiagonal matrix).  Euler members: equals the closed form
    ``i - (1 - (-1)^i sgn(1 - cosh nu cos nu)) / 2`` (tested).
    """
    omega = np.asarray(omega, float).ravel()
    beam = model.system.beam
    sh = omega**2 * beam.mu * beam.L**4 / beam.EI
    x = np.abs(omega)[None, :] * (model.ell * beam.L * np.sqrt(beam.rho / beam.E))[:, None]
    j0 = np.floor(x / np.pi).astype(int).sum(axis=0)
    sh_max = float(sh.max()) if sh.size else 0.0
    if np.all(sh_max * model.ell**4 < 0.9 * member_pp_om(model)):
        return j0  # every member below its pinned-pinned fundamental: no bending J0 (the usual case)
    for ell, f, rho in zip(model.ell, model.f_seg, model.rho_seg):
        k = 1
        while True:
            om_sub = sh_max * (ell / k) ** 4
            pp = member_pp_om(_Seg(f * k * k, rho * k * k))
            if om_sub < 0.9 * pp:
                break
            k += 1
        if k == 1:
            continue
        D = bending_stiffness(sh * (ell / k) ** 4, f * k * k, rho * k * k).real  # (4, 4, n_f)
        A = np.moveaxis(D[:2, :2] + D[2:, 2:], -1, 0)
        B = np.moveaxis(D[2:, :2], -1, 0)  # coupling of node i (dofs 2:) to node i + 1 (dofs :2)
        S = A
        neg = _neg2(S)
        for _ in range(k - 2):
            S = A - np.swapaxes(B, 1, 2) @ np.linalg.solve(S, B)
            neg += _neg2(S)
        j0 += neg
    return j0


class _Seg:
    def __init__(self, f, rho):
        self.f_seg, self.rho_seg = np.asarray(f, float), np.asarray(rho, float)


def _neg2(S: np.ndarray) -> np.ndarray:
    return _neg_sym(S)


def _neg_sym(S: np.ndarray) -> np.ndarray:
    """Negative eigenvalues of stacked real symmetric blocks ``(n, r, r)``, ``r <= 3`` (int (n,)).

    Sign changes of the leading principal minors ``1, D1, D2, D3`` (Jacobi; the pivots of ``LDL^T``
    without pivoting, exact in exact arithmetic when no minor vanishes, a set of measure zero).
    """
    r = S.shape[-1]
    if r > 3:
        return np.sum(np.linalg.eigvalsh(0.5 * (S + np.swapaxes(S, 1, 2))) < 0, axis=1)
    m = [np.ones(S.shape[0]), S[:, 0, 0]]
    if r >= 2:
        m.append(S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] * S[:, 1, 0])
    if r == 3:
        m.append(np.linalg.det(S))
    neg = np.zeros(S.shape[0], int)
    for a, b in zip(m[:-1], m[1:]):
        neg += (a * b) < 0
    return neg


def _inv_small(S: np.ndarray) -> np.ndarray:
    """Inverse of stacked real blocks ``(r, r, n)``, ``r <= 3``, lines last (explicit cofactors)."""
    r = S.shape[0]
    if r == 1:
        return 1.0 / S
    if r == 2:
        a, b, c, d = S[0, 0], S[0, 1], S[1, 0], S[1, 1]
        idet = 1.0 / (a * d - b * c)
        return np.array([[d, -b], [-c, a]]) * idet
    a, b, c = S[0, 0], S[0, 1], S[0, 2]
    d, e, f = S[1, 0], S[1, 1], S[1, 2]
    g, h, i = S[2, 0], S[2, 1], S[2, 2]
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    idet = 1.0 / (a * A + b * B + c * C)
    return np.array([[A, c * h - b * i, b * f - c * e],
                     [B, a * i - c * g, c * d - a * f],
                     [C, b * g - a * h, a * e - b * d]]) * idet


def _neg_small(S: np.ndarray) -> np.ndarray:
    """Negative eigenvalues of stacked real symmetric blocks ``(r, r, n)``, ``r <= 3``, lines last.

    Sign changes of the leading principal minors ``1, D1, D2, D3`` (as :func:`_neg_sym`).
    """
    r = S.shape[0]
    m = [np.ones(S.shape[-1]), S[0, 0]]
    if r >= 2:
        m.append(S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0])
    if r == 3:
        m.append(S[0, 0] * (S[1, 1] * S[2, 2] - S[1, 2] * S[2, 1])
                 - S[0, 1] * (S[1, 0] * S[2, 2] - S[1, 2] * S[2, 0])
                 + S[0, 2] * (S[1, 0] * S[2, 1] - S[1, 1] * S[2, 0]))
    neg = np.zeros(S.shape[-1], int)
    for a, b in zip(m[:-1], m[1:]):
        neg += (a * b) < 0
    return neg


def _mm_real(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for stacks ``(i, j, n) x (j, k, n)``, lines last."""
    out = A[:, 0, None, :] * B[None, 0]
    for j in range(1, A.shape[1]):
        out += A[:, j, None, :] * B[None, j]
    return out


def ldl_count(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Negative eigenvalues ``s{D}`` of the real constraint-reduced nodal matrix (int (n_f,)).

    The compiled per-line kernel :func:`ematk.beam.dsm.eigkernels.ldl_count_lines` (the arithmetic of
    :func:`ldl_count_numpy`, equal counts tested).
    """
    from .eigkernels import ldl_count_lines

    omega = np.asarray(omega, float).ravel()
    beam = model.system.beam
    sh = omega**2 * beam.mu * beam.L**4 / beam.EI
    T, rd = _frames(model)
    return ldl_count_lines(sh, model.ell, model.f_seg, model.rho_seg, float(model.alpha),
                           np.ascontiguousarray(model.K_const.real), T, rd)


def _frames(model: NodalModel) -> tuple[np.ndarray, np.ndarray]:
    hit = model._cache.get("ldl_frames")
    if hit is None:
        T = np.stack([np.eye(3) if q is None else np.asarray(q[0], float) for q in model.Q])
        rd = np.array([3 if q is None else 3 - q[1] for q in model.Q], np.int64)
        hit = model._cache["ldl_frames"] = (np.ascontiguousarray(T), rd)
    return hit


def ldl_count_numpy(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Negative eigenvalues ``s{D}`` of the real constraint-reduced nodal matrix (block ``LDL^T``, int (n_f,)).

    Per node the unknowns in the null space of its constraint rows (the frame ``Q = [T, C^T]``);
    the block-tridiagonal matrix is eliminated node by node, all lines at once (lines-last arrays,
    explicit 3x3 cofactor inverses: no per-node LAPACK call), and the negative eigenvalues of the
    pivots counted by their leading principal minors (Sylvester's law of inertia).
    """
    omega = np.asarray(omega, float).ravel()
    nf = omega.size
    sys_ = model.system
    beam = sys_.beam
    sh = (omega**2 * beam.mu * beam.L**4 / beam.EI).astype(complex)
    # uncached (the count's lines must not evict the FRF's member matrices)
    Me = _member_blocks(model, sh, model.ell, model.f_seg, model.rho_seg).real  # (6, 6, n_seg, n_f)
    n = model.n_nodes
    ns = model.ell.size
    T = [None if q is None else q[0][:, : 3 - q[1]] for q in model.Q]
    neg = np.zeros(nf, int)
    S_inv = None
    for j in range(n):
        A = np.zeros((3, 3, nf))
        if np.any(model.K_const[j]):
            A += model.K_const[j].real[:, :, None]
        if j < ns:
            A += Me[:3, :3, j]
        if j > 0:
            A += Me[3:, 3:, j - 1]
        B = Me[:3, 3:, j - 1] if j > 0 else None  # couples node j - 1 (rows) to node j (columns)
        if T[j] is not None:
            A = np.einsum("ai,abn,bk->ikn", T[j], A, T[j])
            if B is not None:
                B = np.einsum("abn,bk->akn", B, T[j])
        if B is not None and T[j - 1] is not None:
            B = np.einsum("ai,abn->ibn", T[j - 1], B)
        if S_inv is not None and S_inv.shape[0] and A.shape[0]:
            A = A - _mm_real(np.swapaxes(B, 0, 1), _mm_real(S_inv, B))
        if A.shape[0]:
            neg += _neg_small(A)
            S_inv = _inv_small(A)
        else:
            S_inv = A
    return neg


def ww_count(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Wittrick-Williams count ``J(omega)`` (int array) of the undamped model at real ``omega`` [rad/s].

    ``J = J0 + s{D}``: :func:`member_j0` plus :func:`ldl_count`.  ``model`` must hold real
    symmetric constant supports (:func:`undamped_model`).
    """
    omega = np.asarray(omega, float).ravel()
    return member_j0(model, omega) + ldl_count(model, omega)


def bracket_roots(model: NodalModel, omega_hi: float, n0: int, rtol: float = _BISECT_RTOL):
    """Isolate the undamped natural frequencies in ``(0, omega_hi)`` by the count.

    Returns
    -------
    lo, hi : ndarray (n,)
        Brackets [rad/s] of the roots ``k = n0 + 1 ... J(omega_hi)`` (one root each when isolated).
    isolated : ndarray of bool
        Whether the bracket holds exactly that one root (False: a multiple or unresolved root).
    n_total : int
        ``J(omega_hi)`` (rigid-body zeros included).
    """
    grid = omega_hi * (np.arange(1, _GRID + 1) / _GRID) ** 2  # uniform in sqrt(omega): roots ~ n^2
    Jg = ww_count(model, grid)
    Jg = np.maximum.accumulate(np.maximum(Jg, n0))  # J is non-decreasing (guards rounding at a root)
    n_total = int(Jg[-1])
    k = np.arange(n0 + 1, n_total + 1)
    if k.size == 0:
        z = np.zeros(0)
        return z, z, np.zeros(0, bool), n_total
    gp = np.concatenate([[0.0], grid])
    Jp = np.concatenate([[n0], Jg])
    i_hi = np.searchsorted(Jp, k, side="left")  # first grid point with J >= k
    hi = gp[i_hi]
    lo = gp[i_hi - 1]
    Jlo = Jp[i_hi - 1].astype(int)
    Jhi = Jp[i_hi].astype(int)
    for _ in range(_BISECT_MAX):
        todo = ((Jlo != k - 1) | (Jhi != k) | (hi - lo > rtol * hi)) & (hi - lo > 1e-13 * hi)
        if not todo.any():
            break
        idx = np.flatnonzero(todo)
        mid = 0.5 * (lo[idx] + hi[idx])
        Jm = ww_count(model, mid)
        up = Jm >= k[idx]
        hi[idx[up]], Jhi[idx[up]] = mid[up], Jm[up]
        lo[idx[~up]], Jlo[idx[~up]] = mid[~up], Jm[~up]
    isolated = (Jlo == k - 1) & (Jhi == k)
    return lo, hi, isolated, n_total


def bracket_roots_fast(model: NodalModel, omega_hi: float, n0: int, n_roots: int | None = None,
                       rtol: float = _BISECT_RTOL):
    """:func:`bracket_roots` in one compiled call (:func:`ematk.beam.dsm.rootkernels.isolate_roots`).

    Adaptive instead of the 128-line grid: per root the bracket between the nearest counted
    points, split until it holds that one root and is ``rtol`` wide (the same criterion, so
    about a third of the count evaluations).  ``n_roots``: only the first ``n_roots`` brackets
    (``n_total`` is still ``J(omega_hi)``).  None when a member of ``model`` is not below its
    pinned-pinned fundamental at ``omega_hi`` (its bending ``J0`` would need the sub-division of
    :func:`member_j0`): then :func:`bracket_roots`.
    """
    from .rootkernels import isolate_roots

    beam = model.system.beam
    sh_w2 = beam.mu * beam.L**4 / beam.EI
    sh_max = omega_hi**2 * sh_w2
    if not np.all(sh_max * model.ell**4 < 0.9 * member_pp_om(model)):
        return None
    T, rd = _frames(model)
    x_ax = np.ascontiguousarray(model.ell * beam.L * np.sqrt(beam.rho / beam.E))
    k = -1 if n_roots is None else int(n_roots)
    lo, hi, Jlo, Jhi, n_total, _ = isolate_roots(
        float(omega_hi), int(n0), k, float(rtol), float(sh_w2), x_ax, model.ell, model.f_seg, model.rho_seg,
        float(model.alpha), np.ascontiguousarray(model.K_const.real), T, rd, 4000)
    kk = np.arange(n0 + 1, n0 + 1 + lo.size)
    isolated = (Jlo == kk - 1) & (Jhi == kk)
    return lo, hi, isolated, int(n_total)


def refine_brackets(model: NodalModel, lo: np.ndarray, hi: np.ndarray, k: np.ndarray, rtol: float):
    """Bisect the brackets ``[lo, hi]`` of roots number ``k`` (``J(lo) < k <= J(hi)``) to ``rtol``."""
    lo, hi = lo.copy(), hi.copy()
    for _ in range(_BISECT_MAX):
        idx = np.flatnonzero(hi - lo > rtol * hi)
        if idx.size == 0:
            break
        mid = 0.5 * (lo[idx] + hi[idx])
        up = ww_count(model, mid) >= k[idx]
        hi[idx[up]] = mid[up]
        lo[idx[~up]] = mid[~up]
    return lo, hi


def count_below(system: BeamSystem, omega) -> np.ndarray:
    """Natural frequencies of the undamped ``system`` below each ``omega`` [rad/s] (Wittrick-Williams).

    Undamped: the real part of constant, symmetric support matrices.  Raises
    :class:`~ematk.errors.ModelError` for frequency-dependent or non-symmetric supports.
    """
    from ...errors import ModelError

    if system.is_frequency_dependent or not system.is_self_adjoint:
        raise ModelError("count_below: the count needs constant symmetric supports (system)")
    omega = np.atleast_1d(np.asarray(omega, float))
    if np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ModelError("count_below: omega must be positive finite angular frequencies [rad/s]")
    model = undamped_model(nodal_model(system))
    return ww_count(model, omega)
