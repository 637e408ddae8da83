"""Segment bases of the exact solution: exponential and power-series bases, end rows, features.

Rows ``[uh, uh1, wh, wh1, wh2, wh3]`` (derivatives in xi) by columns ``[d1, d2, c1, c2, c3, c4]``
(see :mod:`ematk.beam.exact`); the end rows ``(Q(0), F(0), Q(l), F(l))`` of a
segment (displacements ``[u, w, w']`` and section forces) and their analytic
``sh``-derivatives; the few features per segment (``b^p {1, sin, cos, exp}(b l)``,
the rod terms, the series polynomials) of which every end-row entry is a constant
multiple, and the constant maps from features to end rows.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import switch
from .layout import (
    _Layout,
)

_SERIES_TERMS = 22


_B_SWITCH = 2.0  # |beta_w L| below which the series basis is used


_FACT = np.array([math.factorial(k) for k in range(4 * _SERIES_TERMS + 8)], dtype=float)


def _basis_exp(sh: np.ndarray, xi: np.ndarray, ell: float, alpha: float) -> np.ndarray:
    """Exponential basis at local positions ``xi`` (m,) for ``sh`` (n,) -> (n, m, 6, 6).

    Real arithmetic when ``sh`` is a real array (real frequencies), complex otherwise.
    """
    sh = np.asarray(sh)
    real = not np.iscomplexobj(sh) or not np.any(sh.imag)
    if real:
        shr = np.asarray(sh.real, float)
        if np.any(shr < 0):
            real = False
    if real:
        b = np.power(shr, 0.25)[:, None]
        bu = np.sqrt(shr / alpha)[:, None]
        dt = float
    else:
        b = np.power(sh.astype(complex), 0.25)[:, None]
        bu = np.sqrt(sh.astype(complex) / alpha)[:, None]
        dt = complex
    xi = np.asarray(xi, float)[None, :]
    out = np.zeros(b.shape[:1] + xi.shape[1:] + (6, 6), dt)
    su, cu = np.sin(bu * xi), np.cos(bu * xi)
    out[..., 0, 0] = su
    out[..., 0, 1] = cu
    out[..., 1, 0] = bu * cu
    out[..., 1, 1] = -bu * su
    bx = b * xi
    s, c = np.sin(bx), np.cos(bx)
    e1 = np.exp(-bx)
    e2 = np.exp(bx - b * ell)
    b2 = b * b
    b3 = b2 * b
    bs, bc, b2s, b2c, b3s, b3c = b * s, b * c, b2 * s, b2 * c, b3 * s, b3 * c
    be1, b2e1, b3e1 = b * e1, b2 * e1, b3 * e1
    be2, b2e2, b3e2 = b * e2, b2 * e2, b3 * e2
    out[..., 2, 2], out[..., 3, 2], out[..., 4, 2], out[..., 5, 2] = s, bc, -b2s, -b3c
    out[..., 2, 3], out[..., 3, 3], out[..., 4, 3], out[..., 5, 3] = c, -bs, -b2c, b3s
    out[..., 2, 4], out[..., 3, 4], out[..., 4, 4], out[..., 5, 4] = e1, -be1, b2e1, -b3e1
    out[..., 2, 5], out[..., 3, 5], out[..., 4, 5], out[..., 5, 5] = e2, be2, b2e2, b3e2
    return out


def _basis_series(sh: np.ndarray, xi: np.ndarray, ell: float, alpha: float, deriv: bool = False) -> np.ndarray:
    """Entire power-series basis (polynomials at ``sh = 0``) -> (n, m, 6, 6).

    ``deriv=True``: the exact derivative of the basis with respect to ``sh``.
    """
    sh = np.asarray(sh)
    dt = complex if (np.iscomplexobj(sh) and np.any(sh.imag)) else float
    kap = sh.real.astype(float)[:, None] if dt is float else sh.astype(complex)[:, None]
    kau = -kap / alpha
    xi = np.asarray(xi, float)[None, :]
    n, m = kap.shape[0], xi.shape[1]
    phi = np.zeros((4, n, m), dt)  # phi_j, j = 0..3
    psi = np.zeros((2, n, m), dt)
    x4 = xi**4
    x2 = xi**2
    powk = np.ones((n, m), dt)
    powu = np.ones((n, m), dt)
    # terms needed: (|kappa| xi^4)^k / (4k)! and (|kappa_u| xi^2)^k / (2k)! below 1e-18
    zmax = float(np.max(np.abs(kap), initial=0.0)) * float(np.max(xi, initial=0.0)) ** 4
    zumax = float(np.max(np.abs(kau), initial=0.0)) * float(np.max(xi, initial=0.0)) ** 2
    n_terms = 2
    while n_terms < _SERIES_TERMS and (
        zmax**n_terms / _FACT[4 * n_terms] > 1e-18 or zumax**n_terms / _FACT[2 * n_terms] > 1e-18
    ):
        n_terms += 1
    dphi = np.zeros((4, n, m), dt)
    dpsi = np.zeros((2, n, m), dt)
    dpowk = np.zeros((n, m), dt)  # d/dkappa of kappa^k xi^4k
    dpowu = np.zeros((n, m), dt)  # d/dkappa_u of kappa_u^k xi^2k
    # xi^j for j = 0..3 (as (4, 1, m), broadcast over n); the sums over k are
    # accumulated term by term, vectorised over j
    xj = np.stack([xi**j for j in range(4)])
    xj2 = xj[:2]
    j4 = np.arange(4)
    j2 = np.arange(2)
    for k in range(n_terms):
        phi += powk * xj / _FACT[4 * k + j4][:, None, None]
        if deriv:
            dphi += dpowk * xj / _FACT[4 * k + j4][:, None, None]
        psi += powu * xj2 / _FACT[2 * k + j2][:, None, None]
        if deriv:
            dpsi += dpowu * xj2 / _FACT[2 * k + j2][:, None, None]
        if deriv:
            dpowk = dpowk * kap * x4 + powk * x4
            dpowu = dpowu * kau * x2 + powu * x2
        powk = powk * kap * x4
        powu = powu * kau * x2
    out = np.zeros((n, m, 6, 6), dt)
    if deriv:
        # chain rule: kappa_u = -kappa / alpha
        dpsi = dpsi * (-1.0 / alpha)
        out[..., 0, 0] = dpsi[1]
        out[..., 1, 0] = dpsi[0]
        out[..., 0, 1] = dpsi[0]
        out[..., 1, 1] = (-1.0 / alpha) * psi[1] + kau * dpsi[1]

        def dph(j: int) -> np.ndarray:
            return dphi[j] if j >= 0 else phi[j + 4] + kap * dphi[j + 4]

        for col, j in zip((2, 3, 4, 5), (1, 0, 3, 2)):
            for p in range(4):
                out[..., 2 + p, col] = dph(j - p)
        return out
    # rod: columns d1 <-> psi_1 (sin-like), d2 <-> psi_0 (cos-like)
    out[..., 0, 0] = psi[1]
    out[..., 1, 0] = psi[0]
    out[..., 0, 1] = psi[0]
    out[..., 1, 1] = kau * psi[1]
    # beam: columns c1..c4 <-> phi_1, phi_0, phi_3, phi_2 (sin, cos, ... like)

    def ph(j: int) -> np.ndarray:
        return phi[j] if j >= 0 else kap * phi[j + 4]

    for col, j in zip((2, 3, 4, 5), (1, 0, 3, 2)):
        for p in range(4):
            out[..., 2 + p, col] = ph(j - p)
    return out


def _basis(sh: np.ndarray, xi, ell: float, alpha: float, kind: str) -> np.ndarray:
    if kind == "exp":
        return _basis_exp(sh, xi, ell, alpha)
    return _basis_series(sh, xi, ell, alpha)


def _q_rows(B: np.ndarray) -> np.ndarray:
    return B[..., [0, 2, 3], :]


def _f_rows(B: np.ndarray, alpha: float) -> np.ndarray:
    out = np.empty(B.shape[:-2] + (3, B.shape[-1]), B.dtype)
    out[..., 0, :] = alpha * B[..., 1, :]
    out[..., 1, :] = -B[..., 5, :]
    out[..., 2, :] = B[..., 4, :]
    return out


def _kq(K: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """``K @ Q`` for one 3x3 ``K`` and a stack ``Q`` (n, 3, 6) (skips zero entries)."""
    if not np.iscomplexobj(Q) and not np.any(K.imag):
        K = K.real
    out = np.zeros(Q.shape, np.result_type(K.dtype, Q.dtype))
    for i in range(3):
        for j in range(3):
            if K[i, j] != 0:
                out[:, i, :] += K[i, j] * Q[:, j, :]
    return out


def _end_rows(sh: np.ndarray, ell: float, alpha: float, kind: str, deriv: bool = False) -> tuple:
    """``(Q(0), F(0), Q(l), F(l))``, each (n, 3, 6): displacement rows ``[u, w, w']``
    and section-force rows ``[alpha u', -w3, w2]`` (w2, w3: 2nd, 3rd derivative) at the ends."""
    if kind == "exp" and deriv:
        return _end_rows_exp_deriv(sh, ell, alpha)
    if kind != "exp":
        B = _basis_series(sh, np.array([0.0, ell]), ell, alpha, deriv=deriv)
        return _q_rows(B[:, 0]), _f_rows(B[:, 0], alpha), _q_rows(B[:, 1]), _f_rows(B[:, 1], alpha)
    sh = _fast_dtype(np.asarray(sh))
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / alpha)
    n = b.shape[0]
    S, C, E = np.sin(b * ell), np.cos(b * ell), np.exp(-b * ell)
    su, cu = np.sin(bu * ell), np.cos(bu * ell)
    b2 = b * b
    b3 = b2 * b
    dt = b.dtype
    Q0 = np.zeros((n, 3, 6), dt)
    F0 = np.zeros((n, 3, 6), dt)
    Q1 = np.empty((n, 3, 6), dt)
    F1 = np.empty((n, 3, 6), dt)
    # x = 0: u = [0, 1], u' = bu [1, 0]; w = [0, 1, 1, E], w' = b [1, 0, -1, E],
    # w2 = b^2 [0, -1, 1, E], w3 = b^3 [-1, 0, -1, E]
    Q0[:, 0, 1] = 1.0
    Q0[:, 1, 3] = 1.0
    Q0[:, 1, 4] = 1.0
    Q0[:, 1, 5] = E
    Q0[:, 2, 2] = b
    Q0[:, 2, 4] = -b
    Q0[:, 2, 5] = b * E
    F0[:, 0, 0] = alpha * bu
    F0[:, 1, 2] = b3
    F0[:, 1, 4] = b3
    F0[:, 1, 5] = -b3 * E
    F0[:, 2, 3] = -b2
    F0[:, 2, 4] = b2
    F0[:, 2, 5] = b2 * E
    # x = l: u = [su, cu], u' = bu [cu, -su]; w = [S, C, E, 1], w' = b [C, -S, -E, 1],
    # w2 = b^2 [-S, -C, E, 1], w3 = b^3 [-C, S, -E, 1]
    Q1[:, 0, 0], Q1[:, 0, 1], Q1[:, 0, 2:] = su, cu, 0.0
    Q1[:, 1, :2] = 0.0
    Q1[:, 1, 2], Q1[:, 1, 3], Q1[:, 1, 4], Q1[:, 1, 5] = S, C, E, 1.0
    Q1[:, 2, :2] = 0.0
    Q1[:, 2, 2], Q1[:, 2, 3], Q1[:, 2, 4], Q1[:, 2, 5] = b * C, -b * S, -b * E, b
    F1[:, 0, 0], F1[:, 0, 1], F1[:, 0, 2:] = alpha * bu * cu, -alpha * bu * su, 0.0
    F1[:, 1, :2] = 0.0
    F1[:, 1, 2], F1[:, 1, 3], F1[:, 1, 4], F1[:, 1, 5] = b3 * C, -b3 * S, b3 * E, -b3
    F1[:, 2, :2] = 0.0
    F1[:, 2, 2], F1[:, 2, 3], F1[:, 2, 4], F1[:, 2, 5] = -b2 * S, -b2 * C, b2 * E, b2
    return Q0, F0, Q1, F1


def _end_rows_exp_deriv(sh: np.ndarray, ell: float, alpha: float) -> tuple:
    """``d/d sh`` of :func:`_end_rows` (exponential basis), analytically."""
    sh = _fast_dtype(np.asarray(sh))
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / alpha)
    gb = (b / (4.0 * sh))[:, None, None]  # d b / d sh
    gu = (bu / (2.0 * sh))[:, None, None]  # d bu / d sh
    n = b.shape[0]
    L = ell
    S, C, E = np.sin(b * L), np.cos(b * L), np.exp(-b * L)
    su, cu = np.sin(bu * L), np.cos(bu * L)
    b2 = b * b
    b3 = b2 * b
    dt = b.dtype
    z = np.zeros((n, 3, 6), dt)
    # derivatives with respect to b (flexural columns 2..5) and bu (axial columns 0, 1)
    Q0b, F0b, Q1b, F1b = z.copy(), z.copy(), z.copy(), z.copy()
    Q0u, F0u, Q1u, F1u = z.copy(), z.copy(), z.copy(), z.copy()
    Q0b[:, 1, 5] = -L * E
    Q0b[:, 2, 2] = 1.0
    Q0b[:, 2, 4] = -1.0
    Q0b[:, 2, 5] = E - b * L * E
    F0u[:, 0, 0] = alpha
    F0b[:, 1, 2] = 3 * b2
    F0b[:, 1, 4] = 3 * b2
    F0b[:, 1, 5] = -(3 * b2 * E - b3 * L * E)
    F0b[:, 2, 3] = -2 * b
    F0b[:, 2, 4] = 2 * b
    F0b[:, 2, 5] = 2 * b * E - b2 * L * E
    Q1u[:, 0, 0], Q1u[:, 0, 1] = L * cu, -L * su
    Q1b[:, 1, 2], Q1b[:, 1, 3], Q1b[:, 1, 4] = L * C, -L * S, -L * E
    Q1b[:, 2, 2], Q1b[:, 2, 3] = C - b * L * S, -S - b * L * C
    Q1b[:, 2, 4], Q1b[:, 2, 5] = -E + b * L * E, 1.0
    F1u[:, 0, 0], F1u[:, 0, 1] = alpha * (cu - bu * L * su), -alpha * (su + bu * L * cu)
    F1b[:, 1, 2], F1b[:, 1, 3] = 3 * b2 * C - b3 * L * S, -3 * b2 * S - b3 * L * C
    F1b[:, 1, 4], F1b[:, 1, 5] = 3 * b2 * E - b3 * L * E, -3 * b2
    F1b[:, 2, 2], F1b[:, 2, 3] = -2 * b * S - b2 * L * C, -2 * b * C + b2 * L * S
    F1b[:, 2, 4], F1b[:, 2, 5] = 2 * b * E - b2 * L * E, 2 * b
    return (Q0b * gb + Q0u * gu, F0b * gb + F0u * gu, Q1b * gb + Q1u * gu, F1b * gb + F1u * gu)


# Every entry of the exponential-basis end rows is c b^p g or c h with
# g in {1, S, C, E} (S, C = sin, cos(b l), E = exp(-b l)) and h in
# {su, cu, bu su, bu cu, bu} (su, cu = sin, cos(bu l)); Theta is linear in the
# end rows, so Theta = T0 + F W0 and d Theta / d b, d Theta / d bu are F Wb, F Wu
# with the features F = [b^p g (16), h (5)] of each segment.
_NF = 21  # features per segment


def _ff(p: int, g: int) -> int:
    return 4 * p + g


_AX_SU, _AX_CU, _AX_BUSU, _AX_BUCU, _AX_BU = 16, 17, 18, 19, 20


# (block, row, column, coefficient ("a": alpha), feature) of the end rows (Q0, F0, Q1, F1)
_END_TERMS = (
    (0, 0, 1, 1, _ff(0, 0)), (0, 1, 3, 1, _ff(0, 0)), (0, 1, 4, 1, _ff(0, 0)), (0, 1, 5, 1, _ff(0, 3)),
    (0, 2, 2, 1, _ff(1, 0)), (0, 2, 4, -1, _ff(1, 0)), (0, 2, 5, 1, _ff(1, 3)),
    (1, 0, 0, "a", _AX_BU), (1, 1, 2, 1, _ff(3, 0)), (1, 1, 4, 1, _ff(3, 0)), (1, 1, 5, -1, _ff(3, 3)),
    (1, 2, 3, -1, _ff(2, 0)), (1, 2, 4, 1, _ff(2, 0)), (1, 2, 5, 1, _ff(2, 3)),
    (2, 0, 0, 1, _AX_SU), (2, 0, 1, 1, _AX_CU), (2, 1, 2, 1, _ff(0, 1)), (2, 1, 3, 1, _ff(0, 2)),
    (2, 1, 4, 1, _ff(0, 3)), (2, 1, 5, 1, _ff(0, 0)), (2, 2, 2, 1, _ff(1, 2)), (2, 2, 3, -1, _ff(1, 1)),
    (2, 2, 4, -1, _ff(1, 3)), (2, 2, 5, 1, _ff(1, 0)),
    (3, 0, 0, "a", _AX_BUCU), (3, 0, 1, "-a", _AX_BUSU), (3, 1, 2, 1, _ff(3, 2)), (3, 1, 3, -1, _ff(3, 1)),
    (3, 1, 4, 1, _ff(3, 3)), (3, 1, 5, -1, _ff(3, 0)), (3, 2, 2, -1, _ff(2, 1)), (3, 2, 3, -1, _ff(2, 2)),
    (3, 2, 4, 1, _ff(2, 3)), (3, 2, 5, 1, _ff(2, 0)),
)


def _feature_derivatives(f: int, ell: float) -> tuple[list, list]:
    """``d/db`` and ``d/dbu`` of feature ``f`` as lists of (coefficient, feature)."""
    if f < 16:
        p, g = divmod(f, 4)
        db = [(float(p), _ff(p - 1, g))] if p > 0 else []
        if g == 1:  # S' = l C
            db.append((ell, _ff(p, 2)))
        elif g == 2:  # C' = -l S
            db.append((-ell, _ff(p, 1)))
        elif g == 3:  # E' = -l E
            db.append((-ell, _ff(p, 3)))
        return db, []
    du = {
        _AX_SU: [(ell, _AX_CU)],
        _AX_CU: [(-ell, _AX_SU)],
        _AX_BUSU: [(1.0, _AX_SU), (ell, _AX_BUCU)],
        _AX_BUCU: [(1.0, _AX_CU), (-ell, _AX_BUSU)],
        _AX_BU: [(1.0, _ff(0, 0))],
    }[f]
    return [], du


@functools.lru_cache(maxsize=256)
def _feature_maps(ell: float, alpha: float) -> np.ndarray:
    """(3, 21, 72): features -> flattened end rows (4, 3, 6), for the value, d/db and d/dbu.

    Affine in ``ell`` (a derivative of ``sin(b l)`` brings down ``l``), so it is
    ``A + ell B`` with ``A``, ``B`` built once per ``alpha``."""
    A, B = _feature_map_parts(alpha)
    G = A + ell * B
    G.flags.writeable = False
    return G


@functools.lru_cache(maxsize=64)
def _feature_map_parts(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    A, B = _feature_maps_direct(0.0, alpha), _feature_maps_direct(1.0, alpha)
    return A, B - A


def _feature_maps_direct(ell: float, alpha: float) -> np.ndarray:
    """:func:`_feature_maps` term by term (the reference)."""
    G = np.zeros((3, _NF, 72))
    for blk, i, j, c, f in _END_TERMS:
        c = {"a": alpha, "-a": -alpha}.get(c, c) if isinstance(c, str) else float(c)
        e = 18 * blk + 6 * i + j
        G[0, f, e] += c
        db, du = _feature_derivatives(f, ell)
        for cc, ff in db:
            G[1, ff, e] += c * cc
        for cc, ff in du:
            G[2, ff, e] += c * cc
    return G


def _qp_from(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Maps (nf, 72) to end rows -> maps to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]`` (nf, 36)."""
    G = G.reshape(G.shape[0], 4, 3, 6)
    GQ = np.concatenate([G[:, 0], G[:, 2]], axis=1).reshape(G.shape[0], 36)
    GP = np.concatenate([-G[:, 1], G[:, 3]], axis=1).reshape(G.shape[0], 36)
    return GQ, GP


@functools.lru_cache(maxsize=256)
def _qp_maps(ell: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(21, 36) maps of the exponential features to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]``."""
    return _qp_from(_feature_maps(ell, alpha)[0])


@functools.lru_cache(maxsize=256)
def _series_qp_maps(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(12, 36) maps of the series features to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]``."""
    return _qp_from(_series_maps(alpha))


def _features(lay: _Layout, sh: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Features (n, 21 n_seg) and ``d b / d sh``, ``d bu / d sh`` (n,) (exponential basis)."""
    n, ns = sh.size, lay.n_seg
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / lay.alpha)
    F = np.empty((n, ns, _NF), b.dtype)
    P = np.empty((n, 1, 4, 1), b.dtype)  # b^p
    P[:, 0, 0, 0] = 1.0
    P[:, 0, 1, 0] = b
    np.multiply(b, b, out=P[:, 0, 2, 0])
    np.multiply(P[:, 0, 2, 0], b, out=P[:, 0, 3, 0])
    g = np.empty((n, ns, 1, 4), b.dtype)  # 1, S, C, E
    bl = np.multiply.outer(b, lay.ell)
    g[..., 0, 0] = 1.0
    np.sin(bl, out=g[..., 0, 1])
    np.cos(bl, out=g[..., 0, 2])
    np.exp(-bl, out=g[..., 0, 3])
    np.multiply(P, g, out=F[..., :16].reshape(n, ns, 4, 4))
    ul = np.multiply.outer(bu, lay.ell)
    np.sin(ul, out=F[..., _AX_SU])
    np.cos(ul, out=F[..., _AX_CU])
    np.multiply(F[..., _AX_SU : _AX_CU + 1], bu[:, None, None], out=F[..., _AX_BUSU : _AX_BUCU + 1])
    F[..., _AX_BU] = bu[:, None]
    return F.reshape(n, ns * _NF), b / (4.0 * sh), bu / (2.0 * sh)


# Series basis (|sh| small, also sh = 0): every end-row entry is c phi_j(l), c kap phi_j(l),
# c psi_j(l), c kau psi_1(l) or a constant (at xi = 0), so Theta = T0 + Fs Ws likewise, with
# the features Fs = [phi_0..3, kap phi_0..3, psi_0, psi_1, kau psi_1, 1] at xi = l of each
# segment (kap = sh, kau = -sh / alpha) and phi_j, psi_j polynomials in kap, kau.
_NFS = 12  # series features per segment


_S_PHI, _S_KPHI, _S_PSI0, _S_PSI1, _S_KPSI1, _S_ONE = 0, 4, 8, 9, 10, 11


def _series_entry(row: int, col: int, at_end: bool) -> tuple[float, int] | None:
    """Basis entry (row of [u, u', w, w', w'', w'''], column) as (coefficient, feature) or None (zero)."""
    if col < 2:
        if row >= 2:
            return None
        # rod: columns d1 <-> psi_1, d2 <-> psi_0; rows u, u'
        f = {(0, 0): _S_PSI1, (1, 0): _S_PSI0, (0, 1): _S_PSI0, (1, 1): _S_KPSI1}[(row, col)]
    else:
        if row < 2:
            return None
        j = {2: 1, 3: 0, 4: 3, 5: 2}[col] - (row - 2)
        f = _S_PHI + j if j >= 0 else _S_KPHI + j + 4
    if at_end:
        return 1.0, f
    # xi = 0: phi_j(0) = delta_j0, psi_j(0) = delta_j0, kap phi_j(0) = kau psi_1(0) = 0
    return (1.0, _S_ONE) if f in (_S_PHI, _S_PSI0) else None


@functools.lru_cache(maxsize=256)
def _series_maps(alpha: float) -> np.ndarray:
    """(12, 72): series features -> flattened end rows (Q0, F0, Q1, F1) of a segment."""
    G = np.zeros((_NFS, 72))
    frows = ((1, alpha), (5, -1.0), (4, 1.0))  # F rows: [alpha u', -w''', w'']
    for blk in range(4):
        at_end = blk >= 2
        for i in range(3):
            for j in range(6):
                row, c = ((0, 1.0), (2, 1.0), (3, 1.0))[i] if blk % 2 == 0 else frows[i]
                ent = _series_entry(row, j, at_end)
                if ent is not None:
                    G[ent[1], 18 * blk + 6 * i + j] += c * ent[0]
    return G


@functools.lru_cache(maxsize=256)
def _series_coeffs(ells: tuple, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Power-series coefficients of phi_j(l) (22, 4 n_seg) and psi_j(l) (22, 2 n_seg)."""
    k = np.arange(_SERIES_TERMS)[:, None]
    cp = np.concatenate([ell ** (4 * k + j) / _FACT[4 * k + j] for ell in ells for j in range(4)], axis=1)
    cq = np.concatenate([ell ** (2 * k + j) / _FACT[2 * k + j] for ell in ells for j in range(2)], axis=1)
    return cp, cq


def _series_features(lay: _Layout, sh: np.ndarray, deriv: bool = False):
    """Series features (n, 12 n_seg) (see :data:`_NFS`); with ``deriv`` also ``d/d sh`` of them."""
    n, ns = sh.size, lay.n_seg
    kap = sh
    kau = -sh / lay.alpha
    cp, cq = _series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
    if switch._USE_KERNELS and n:
        F, dF = switch._kern().series_features(sh, cp.astype(sh.dtype, copy=False), cq.astype(sh.dtype, copy=False), lay.alpha, deriv)
        return (F, dF) if deriv else F
    pk = np.empty((n, _SERIES_TERMS), sh.dtype)
    pk[:, 0] = 1.0
    pk[:, 1:] = kap[:, None]
    np.cumprod(pk, axis=1, out=pk)
    pu = np.empty((n, _SERIES_TERMS), sh.dtype)
    pu[:, 0] = 1.0
    pu[:, 1:] = kau[:, None]
    np.cumprod(pu, axis=1, out=pu)
    if pk.dtype != cp.dtype:
        cp, cq = cp.astype(pk.dtype), cq.astype(pk.dtype)
    phi = (pk @ cp).reshape(n, ns, 4)
    psi = (pu @ cq).reshape(n, ns, 2)
    F = np.empty((n, ns, _NFS), sh.dtype)
    F[..., _S_PHI : _S_PHI + 4] = phi
    np.multiply(phi, kap[:, None, None], out=F[..., _S_KPHI : _S_KPHI + 4])
    F[..., _S_PSI0 : _S_PSI1 + 1] = psi
    np.multiply(psi[..., 1], kau[:, None], out=F[..., _S_KPSI1])
    F[..., _S_ONE] = 1.0
    if not deriv:
        return F.reshape(n, ns * _NFS)
    # d/d kap of sum_k c_k kap^k = sum_k k c_k kap^(k-1); d kau / d sh = -1 / alpha
    k = np.arange(1, _SERIES_TERMS)
    dphi = ((pk[:, :-1] * k) @ cp[1:]).reshape(n, ns, 4)
    dpsi = ((pu[:, :-1] * k) @ cq[1:]).reshape(n, ns, 2) * (-1.0 / lay.alpha)
    dF = np.zeros((n, ns, _NFS), sh.dtype)
    dF[..., _S_PHI : _S_PHI + 4] = dphi
    dF[..., _S_KPHI : _S_KPHI + 4] = phi + dphi * kap[:, None, None]
    dF[..., _S_PSI0 : _S_PSI1 + 1] = dpsi
    dF[..., _S_KPSI1] = psi[..., 1] * (-1.0 / lay.alpha) + kau[:, None] * dpsi[..., 1]
    return F.reshape(n, ns * _NFS), dF.reshape(n, ns * _NFS)


def _fast_dtype(sh: np.ndarray) -> np.ndarray:
    sh = np.asarray(sh)
    if np.iscomplexobj(sh) and np.any(sh.imag) or np.any(sh.real < 0):
        return sh.astype(complex)
    return np.asarray(sh.real, float)


def _kind_for(sh: np.ndarray) -> np.ndarray:
    return np.abs(sh) <= _B_SWITCH**4


@functools.lru_cache(maxsize=256)
def _static_end_rows(ell: float, alpha: float) -> tuple:
    """:func:`_end_rows` (series basis) at ``sh = 0`` (read-only, cached)."""
    out = tuple(np.array(a) for a in _end_rows(np.zeros(1), ell, alpha, "series"))
    for a in out:
        a.flags.writeable = False
    return out
