"""Compiled (numba) kernels of the exact eigen-solver's inner loops.

The frequency matrix of :mod:`ematk.beam.exact` is affine in a few features
per segment, ``Theta(sh) = T0 + F(sh) M`` with a constant map ``M`` that is
very sparse (37 nonzeros of 21 x 36 for the paper's end-supported beam).  The
solver evaluates ``log det Theta`` at several hundred points per solve (the
seed grid and the argument-principle contour) and ``tr(Theta^-1 dTheta/dsh)``
in every Newton step; numpy does each as a stack of dense products and LAPACK
calls on 6 x 6 matrices, where the per-matrix overheads dominate.  These
kernels do the sparse assembly, the row equilibration and a partially
pivoted LU per point in one compiled loop.

They compute exactly what the numpy reference functions compute
(:func:`ematk.beam.exact.basis._features`, ``assembly._assemble_*_fast``, ``_equilibrate``
with ``numpy.linalg.slogdet`` / ``solve``), to round-off
(``tests/beam/test_exact_perf_regression.py``).  Compiled on first use and cached on disk
(numba ``cache=True``, in ``ematk/beam/exact/__pycache__``); nothing is compiled at import
(:mod:`.switch` imports this module at first use).

Sparse maps are triplets ``(fi, ei, cv)``: feature ``fi[j]`` times ``cv[j]``
adds to the flattened matrix entry ``ei[j]`` (row-major, ``N * N`` entries).

Every kernel uses numpy's floating-point error model (a division by zero gives
inf or nan, as in the numpy reference, instead of raising), and the LU
kernels are safe against overflow and underflow of the entries: pivots are
chosen by ``|Re| + |Im|`` and the pivot product is renormalised into the log.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["assemble_affine", "exp_features", "nodal_stiffness", "slogdet_affine", "argument_count", "eval_uw", "newton_aberth", "norm_uw", "series_features", "trace_affine", "ww_count"]

_NF = 21  # exponential-basis features per segment (layout of exact._features)


@nb.njit(cache=True, error_model="numpy")
def exp_features(sh, ell, alpha):  # pragma: no cover - compiled
    """Exponential-basis features ``(n, 21 n_seg)`` and ``d b / d sh``, ``d bu / d sh`` (n,).

    ``sh`` is real (>= 0) or complex; ``b = sh^(1/4)`` and ``bu = sqrt(sh / alpha)``
    on the principal branch.  Per segment of scaled length ``l``: ``b^p {1, sin, cos,
    exp(-.)}(b l)`` at index ``4 p + g`` (p = 0..3), then ``sin(bu l)``, ``cos(bu l)``,
    ``bu sin(bu l)``, ``bu cos(bu l)``, ``bu``.
    """
    n = sh.size
    F = np.empty((n, _NF * ell.size), sh.dtype)
    gb = np.empty(n, sh.dtype)
    gu = np.empty(n, sh.dtype)
    for t in range(n):
        s = sh[t]
        b = s**0.25
        bu = np.sqrt(s / alpha)
        if s != 0.0:  # (the exponential basis is used for |sh| > 16 only)
            gb[t] = b / (4.0 * s)
            gu[t] = bu / (2.0 * s)
        else:
            gb[t] = np.nan
            gu[t] = np.nan
        _exp_point(s, ell, alpha, F[t])
    return F, gb, gu


@nb.njit(cache=True, inline="always", error_model="numpy")
def _cabs1(z):  # pragma: no cover - compiled
    """``|Re z| + |Im z|``: LAPACK's pivot measure (no overflow, zero only for z = 0)."""
    return abs(z.real) + abs(z.imag)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _pivot(D, j, N):  # pragma: no cover - compiled
    """Row ``p >= j`` of the largest ``|Re| + |Im|`` in column ``j``, and that value."""
    p = j
    m = _cabs1(D[j, j])
    for i in range(j + 1, N):
        a = _cabs1(D[i, j])
        if a > m:
            m = a
            p = i
    return p, m


@nb.njit(cache=True, inline="always", error_model="numpy")
def _fill(D, T0, Ft, fi, ei, cv, N):  # pragma: no cover - compiled
    Dv = D.reshape(N * N)
    for e in range(N * N):
        Dv[e] = T0[e]
    for j in range(fi.size):
        Dv[ei[j]] += Ft[fi[j]] * cv[j]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _row_scale(D, N, r):  # pragma: no cover - compiled
    """One over the largest modulus of each row (1 for a zero row), as exact._equilibrate, into r."""
    for i in range(N):
        m1 = 0.0
        for c in range(N):
            m1 = max(m1, _cabs1(D[i, c]))
        m = 0.0
        if 1e-150 < m1 < 1e150:  # squares of the entries representable: the cheap modulus
            for c in range(N):
                z = D[i, c]
                m = max(m, z.real * z.real + z.imag * z.imag)
            m = math.sqrt(m)
        else:
            for c in range(N):
                m = max(m, abs(D[i, c]))  # (hypot: no overflow or underflow)
        r[i] = 1.0 if m == 0.0 else 1.0 / m


@nb.njit(cache=True, error_model="numpy")
def assemble_affine(F, T0, fi, ei, cv, N):  # pragma: no cover - compiled
    """The matrices ``T0 + F M`` (n, N, N) themselves."""
    n = F.shape[0]
    D = np.empty((n, N, N), F.dtype)
    for t in range(n):
        _fill(D[t], T0, F[t], fi, ei, cv, N)
    return D


@nb.njit(cache=True, error_model="numpy")
def _lu_slogdet(D, N):  # pragma: no cover - compiled
    """``(sign, log|det|)`` of ``D`` (overwritten) by LU with partial pivoting.

    Pivots are chosen by ``|Re| + |Im|`` (as LAPACK).  The product of the pivots
    is kept in ``[1e-100, 1e100]`` by moving its modulus into ``log|det|`` (a
    pivot outside that range goes there directly), so no entry size overflows
    or underflows it.  A zero pivot column gives ``(0, -inf)``.
    """
    prod = 1.0 + 0.0 * D[0, 0]
    logabs = 0.0
    for j in range(N):
        p, m = _pivot(D, j, N)
        if m == 0.0:
            return 0.0 * prod, -np.inf
        if p != j:
            for c in range(j, N):
                tmp = D[j, c]
                D[j, c] = D[p, c]
                D[p, c] = tmp
            prod = -prod
        piv = D[j, j]
        if m > 1e100 or m < 1e-100:
            a = abs(piv)
            logabs += math.log(a)
            prod = prod * (piv / a)
        else:
            prod = prod * piv
        a = _cabs1(prod)
        if a > 1e100 or a < 1e-100:
            a = abs(prod)
            logabs += math.log(a)
            prod = prod / a
        inv = 1.0 / piv
        for i in range(j + 1, N):
            f = D[i, j] * inv
            if f != 0.0:
                for c in range(j + 1, N):
                    D[i, c] -= f * D[j, c]
    a = abs(prod)
    return prod / a, logabs + math.log(a)


@nb.njit(cache=True, error_model="numpy")
def slogdet_affine(F, T0, fi, ei, cv, N, equilibrate):  # pragma: no cover - compiled
    """``(sign, log|det|)`` of ``T0 + F M`` per row of ``F`` (n, nf).

    With ``equilibrate`` each row of the matrix is first divided by its
    largest modulus (positive factors: the sign is unchanged, ``log|det|``
    is that of the scaled matrix).  Partially pivoted LU.  A singular matrix
    gives sign 0 and ``log|det| = -inf``, as ``numpy.linalg.slogdet``.
    """
    n = F.shape[0]
    D = np.empty((N, N), F.dtype)
    sg = np.empty(n, F.dtype)
    lg = np.empty(n)
    r = np.empty(N)
    for t in range(n):
        _fill(D, T0, F[t], fi, ei, cv, N)
        if equilibrate:
            _row_scale(D, N, r)
            for i in range(N):
                for c in range(N):
                    D[i, c] = D[i, c] * r[i]
        sg[t], lg[t] = _lu_slogdet(D, N)
    return sg, lg


@nb.njit(cache=True, error_model="numpy")
def _lu_solve(A, B, N):  # pragma: no cover - compiled
    """``B := A^-1 B`` in place (``A`` overwritten by its LU factors), partial pivoting by
    ``|Re| + |Im|``; returns False (``B`` undefined) when a pivot column is zero."""
    for j in range(N):
        p, m = _pivot(A, j, N)
        if m == 0.0:
            return False
        if p != j:
            for c in range(N):
                tmp = A[j, c]
                A[j, c] = A[p, c]
                A[p, c] = tmp
                tmp = B[j, c]
                B[j, c] = B[p, c]
                B[p, c] = tmp
        inv = 1.0 / A[j, j]
        for i in range(j + 1, N):
            f = A[i, j] * inv
            if f != 0.0:
                for c in range(j + 1, N):
                    A[i, c] -= f * A[j, c]
                for c in range(B.shape[1]):
                    B[i, c] -= f * B[j, c]
    for i in range(N - 1, -1, -1):  # back substitution of U Y = B
        inv = 1.0 / A[i, i]
        for c in range(B.shape[1]):
            v = B[i, c]
            for k in range(i + 1, N):
                v -= A[i, k] * B[k, c]
            B[i, c] = v * inv
    return True


@nb.njit(cache=True, error_model="numpy")
def _trace_point(D, X, N, r):  # pragma: no cover - compiled
    """``tr(D^-1 X)`` (both overwritten), rows scaled by ``D``'s row maxima; ``inf`` if singular."""
    _row_scale(D, N, r)
    for i in range(N):
        for c in range(N):
            D[i, c] = D[i, c] * r[i]
            X[i, c] = X[i, c] * r[i]
    if not _lu_solve(D, X, N):
        return np.inf + 0.0 * D[0, 0]
    acc = 0.0 * D[0, 0]
    for i in range(N):
        acc += X[i, i]
    return acc


@nb.njit(cache=True, error_model="numpy")
def trace_affine(F, T0, fi, ei, cv, G, gi, ge, gv, N):  # pragma: no cover - compiled
    """``tr(D0^-1 dD)`` per point, ``D0 = T0 + F M0`` and ``dD = G M1`` (sparse maps).

    Rows of both are scaled by one over the largest modulus of the row of
    ``D0`` (which leaves the trace unchanged and makes the pivoting that of
    the equilibrated matrix).  An exactly singular ``D0`` gives ``inf``.
    """
    n = F.shape[0]
    D = np.empty((N, N), F.dtype)
    X = np.empty((N, N), F.dtype)
    tr = np.empty(n, F.dtype)
    zero = np.zeros(N * N, F.dtype)
    r = np.empty(N)
    for t in range(n):
        _fill(D, T0, F[t], fi, ei, cv, N)
        _fill(X, zero, G[t], gi, ge, gv, N)
        tr[t] = _trace_point(D, X, N, r)
    return tr


@nb.njit(cache=True, error_model="numpy")
def nodal_stiffness(F, GQ, GP, Ksup, T):  # pragma: no cover - compiled
    """Reduced real symmetric nodal dynamic stiffness ``T^T K T`` (n, nr, nr), as exact._nodal_stiffness.

    ``F`` (n, nf n_seg) real features of one basis; ``GQ``, ``GP`` (n_seg, nf, 36)
    map segment ``k``'s features to its end displacements ``[Q(0); Q(l)]`` and end
    forces ``[-F(0); F(l)]`` (6 x 6, row-major); the segment stiffness is
    ``K_k = P Q^-1`` (symmetrised); ``Ksup`` (n_nodes, 3, 3) are the real support
    matrices and ``T`` (3 n_nodes, nr) the constraint null-space basis.
    """
    n = F.shape[0]
    ns, nf = GQ.shape[0], GQ.shape[1]
    nn = Ksup.shape[0]
    nd = 3 * nn
    nr = T.shape[1]
    out = np.empty((n, nr, nr))
    Q = np.empty((6, 6))
    P = np.empty((6, 6))
    Kg = np.empty((nd, nd))
    KT = np.empty((nd, nr))
    for t in range(n):
        Kg[:] = 0.0
        for k in range(ns):
            # Q^T and P^T directly: solve Q^T X = P^T, then K_k = X^T
            for e in range(36):
                q = 0.0
                p = 0.0
                for f in range(nf):
                    v = F[t, nf * k + f]
                    q += v * GQ[k, f, e]
                    p += v * GP[k, f, e]
                Q[e % 6, e // 6] = q
                P[e % 6, e // 6] = p
            if not _lu_solve(Q, P, 6):  # X = Q^-T P^T (Q, P hold the transposes)
                raise ZeroDivisionError("segment end-row matrix singular (a clamped-clamped segment eigenvalue)")
            o = 3 * k
            for i in range(6):
                for c in range(6):
                    Kg[o + i, o + c] += 0.5 * (P[c, i] + P[i, c])
        for j in range(nn):
            for i in range(3):
                for c in range(3):
                    Kg[3 * j + i, 3 * j + c] += Ksup[j, i, c]
        for i in range(nd):
            for c in range(nr):
                v = 0.0
                for kk in range(nd):
                    v += Kg[i, kk] * T[kk, c]
                KT[i, c] = v
        for i in range(nr):
            for c in range(nr):
                v = 0.0
                for kk in range(nd):
                    v += T[kk, i] * KT[kk, c]
                out[t, i, c] = v
    return out


@nb.njit(cache=True, error_model="numpy")
def _jacobi_eigvals(A, ev):  # pragma: no cover - compiled
    """Eigenvalues of the real symmetric ``A`` (overwritten) into ``ev``, cyclic Jacobi rotations.

    Sweeps until the off-diagonal part is below ``eps^2`` of the Frobenius norm (squared):
    every eigenvalue to a few ``eps * ||A||`` (relative accuracy for the small ones is
    not needed: the count compares with ``20 eps max |ev|``).
    """
    n = A.shape[0]
    fro = 0.0
    for p in range(n):
        for q in range(n):
            fro += A[p, q] * A[p, q]
    for _ in range(60):
        off = 0.0
        for p in range(n):
            for q in range(p + 1, n):
                off += A[p, q] * A[p, q]
        if off <= 1e-34 * fro:
            break
        for p in range(n):
            for q in range(p + 1, n):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                tau = s / (1.0 + c)
                h = t * apq
                A[p, p] -= h
                A[q, q] += h
                A[p, q] = 0.0
                A[q, p] = 0.0
                for r in range(n):
                    if r != p and r != q:
                        g = A[r, p]
                        hh = A[r, q]
                        A[r, p] = g - s * (hh + g * tau)
                        A[p, r] = A[r, p]
                        A[r, q] = hh + s * (g - hh * tau)
                        A[q, r] = A[r, q]
    for p in range(n):
        ev[p] = A[p, p]


@nb.njit(cache=True, error_model="numpy")
def ww_count(F, GQ, GP, Ksup, T, sh, ell, alpha):  # pragma: no cover - compiled
    """Wittrick-Williams count at real ``sh > 0``, as exact._ww_count.

    ``J = J0 + #{eigenvalues of the reduced nodal stiffness <= 20 eps max |ev|}``, with
    ``J0`` the clamped-clamped segment eigenvalues below ``sh`` (rod and beam).
    """
    Kr = nodal_stiffness(F, GQ, GP, Ksup, T)
    n, nr = Kr.shape[0], Kr.shape[1]
    out = np.empty(n, np.int64)
    ev = np.empty(nr)
    eps = np.finfo(np.float64).eps
    for t in range(n):
        cnt = 0
        if nr:
            _jacobi_eigvals(Kr[t], ev)
            m = 0.0
            for i in range(nr):
                if abs(ev[i]) > m:
                    m = abs(ev[i])
            tol = 20.0 * eps * m
            for i in range(nr):
                if ev[i] <= tol:
                    cnt += 1
        s = max(sh[t], 0.0)
        b = s**0.25
        bu = math.sqrt(s / alpha)
        for k in range(ell.size):
            cnt += int(math.floor(bu * ell[k] / math.pi))
            x = b * ell[k]
            i = int(math.floor(x / math.pi))
            if i > 0:
                v = 2.0 * math.exp(-x) - math.cos(x) * (1.0 + math.exp(-2.0 * x))
                sg = 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)
                cnt += i - int((1 - (-1.0) ** i * sg) // 2)
        out[t] = cnt
    return out


@nb.njit(cache=True, error_model="numpy")
def series_features(sh, cp, cq, alpha, deriv):  # pragma: no cover - compiled
    """Series-basis features (n, 12 n_seg) (and ``d/d sh`` if ``deriv``), as exact._series_features.

    ``cp`` (n_terms, 4 n_seg) and ``cq`` (n_terms, 2 n_seg) are the power-series
    coefficients of ``phi_j(l)`` in ``kap = sh`` and of ``psi_j(l)`` in
    ``kau = -sh / alpha``.  Per segment: ``phi_0..3``, ``kap phi_0..3``, ``psi_0``,
    ``psi_1``, ``kau psi_1``, 1.
    """
    n = sh.size
    nt = cp.shape[0]
    ns = cp.shape[1] // 4
    F = np.empty((n, 12 * ns), sh.dtype)
    dF = np.zeros((n if deriv else 0, 12 * ns), sh.dtype)
    pk = np.empty(nt, sh.dtype)
    pu = np.empty(nt, sh.dtype)
    ia = -1.0 / alpha
    for t in range(n):
        kap = sh[t]
        kau = kap * ia
        pk[0] = 1.0
        pu[0] = 1.0
        for k in range(1, nt):
            pk[k] = pk[k - 1] * kap
            pu[k] = pu[k - 1] * kau
        for g in range(ns):
            o = 12 * g
            for j in range(4):
                v = 0.0 * kap
                for k in range(nt):
                    v += pk[k] * cp[k, 4 * g + j]
                F[t, o + j] = v
                F[t, o + 4 + j] = v * kap
                if deriv:
                    d = 0.0 * kap
                    for k in range(1, nt):
                        d += k * pk[k - 1] * cp[k, 4 * g + j]
                    dF[t, o + j] = d
                    dF[t, o + 4 + j] = v + d * kap
            for j in range(2):
                v = 0.0 * kap
                for k in range(nt):
                    v += pu[k] * cq[k, 2 * g + j]
                F[t, o + 8 + j] = v
                if deriv:
                    d = 0.0 * kap
                    for k in range(1, nt):
                        d += k * pu[k - 1] * cq[k, 2 * g + j]
                    dF[t, o + 8 + j] = d * ia
            F[t, o + 10] = F[t, o + 9] * kau
            F[t, o + 11] = 1.0
            if deriv:
                dF[t, o + 10] = F[t, o + 9] * ia + kau * dF[t, o + 9]
    return F, dF


@nb.njit(cache=True, error_model="numpy")
def eval_uw(b, bu, ab, seg, xi, ell):  # pragma: no cover - compiled
    """``u`` and ``w`` (n, m, 3; rows 0 and 2) of exponential-basis modes, as exact._eval_uw.

    ``ab`` (n, n_seg, 6) are the coefficients of ``e^{i bu x}``, ``e^{-i bu x}``,
    ``e^{i b x}``, ``e^{-i b x}``, ``e^{-b x}``, ``e^{b (x - l)}`` per segment;
    ``seg``, ``xi`` (m,) the segment of each point and its local scaled position.
    """
    n = b.size
    m = xi.size
    out = np.zeros((n, m, 3), np.complex128)
    for r in range(n):
        ib = 1j * b[r]
        ibu = 1j * bu[r]
        for j in range(m):
            g = seg[j]
            x = xi[j]
            eu = np.exp(ibu * x)
            ieu = 1.0 / eu if eu != 0.0 else np.exp(-ibu * x)  # (numba raises on complex division by zero)
            out[r, j, 0] = ab[r, g, 0] * eu + ab[r, g, 1] * ieu
            ew = np.exp(ib * x)
            iew = 1.0 / ew if ew != 0.0 else np.exp(-ib * x)
            bx = b[r] * x
            out[r, j, 2] = (
                ab[r, g, 2] * ew + ab[r, g, 3] * iew + ab[r, g, 4] * np.exp(-bx) + ab[r, g, 5] * np.exp(bx - b[r] * ell[j])
            )
    return out


@nb.njit(cache=True, error_model="numpy")
def _exp_point(s, ell, alpha, F):  # pragma: no cover - compiled
    """Exponential-basis features of one ``sh`` (real >= 0 or complex) into ``F`` (layout of exp_features)."""
    b = s**0.25
    bu = np.sqrt(s / alpha)
    for k in range(ell.size):
        o = _NF * k
        bl = b * ell[k]
        S = np.sin(bl)
        C = np.cos(bl)
        E = np.exp(-bl)
        p = 1.0 + 0.0 * b
        for q in range(4):
            F[o + 4 * q] = p
            F[o + 4 * q + 1] = p * S
            F[o + 4 * q + 2] = p * C
            F[o + 4 * q + 3] = p * E
            p = p * b
        ul = bu * ell[k]
        su = np.sin(ul)
        cu = np.cos(ul)
        F[o + 16] = su
        F[o + 17] = cu
        F[o + 18] = bu * su
        F[o + 19] = bu * cu
        F[o + 20] = bu


@nb.njit(cache=True, error_model="numpy")
def _series_point(s, cp, cq, alpha, pk, pu, F):  # pragma: no cover - compiled
    """Series-basis features of one complex ``sh`` into ``F`` (layout of series_features)."""
    nt = cp.shape[0]
    kau = -s / alpha
    pk[0] = 1.0
    pu[0] = 1.0
    for k in range(1, nt):
        pk[k] = pk[k - 1] * s
        pu[k] = pu[k - 1] * kau
    for g in range(cp.shape[1] // 4):
        o = 12 * g
        for j in range(4):
            v = 0.0 * s
            for k in range(nt):
                v += pk[k] * cp[k, 4 * g + j]
            F[o + j] = v
            F[o + 4 + j] = v * s
        for j in range(2):
            v = 0.0 * s
            for k in range(nt):
                v += pu[k] * cq[k, 2 * g + j]
            F[o + 8 + j] = v
        F[o + 10] = F[o + 9] * kau
        F[o + 11] = 1.0


@nb.njit(cache=True, error_model="numpy")
def _slogdet_point(D, N, r):  # pragma: no cover - compiled
    """``(sign, log|det|)`` of the row-equilibrated ``D`` (overwritten), as slogdet_affine."""
    _row_scale(D, N, r)
    for i in range(N):
        for c in range(N):
            D[i, c] = D[i, c] * r[i]
    return _lu_slogdet(D, N)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _contour_point(t, disk, s_a, s_hi, ang_lo, ang_hi, tg, bgrid):  # pragma: no cover - compiled
    """Point of the disk ``s_a e^{2 pi i t}`` (t in [0, 1]) or of the annular sector (t in [0, 4])."""
    if disk:
        return s_a * np.exp(2j * np.pi * t)
    p = min(max(int(math.floor(t)), 0), 3)
    u = 1.0 if t >= 4.0 else t - p
    if p == 0 or p == 2:
        v = u if p == 0 else 1.0 - u
        j = min(max(np.searchsorted(tg, v, side="right") - 1, 0), tg.size - 2)  # as np.interp
        r = (bgrid[j] + (v - tg[j]) * (bgrid[j + 1] - bgrid[j]) / (tg[j + 1] - tg[j])) ** 4
        return r * np.exp(1j * (ang_lo if p == 0 else ang_hi))
    if p == 1:
        return s_hi * np.exp(1j * (ang_lo + (ang_hi - ang_lo) * u))
    return s_a * np.exp(1j * (ang_hi + (ang_lo - ang_hi) * u))


@nb.njit(cache=True, error_model="numpy")
def _eval_contour(t, disk, geo, ell, alpha, cp, cq, T0, fe, ee, ce, fs, es, cs, N, work):  # pragma: no cover
    s_a, s_hi, ang_lo, ang_hi, tg, bgrid = geo
    F, pk, pu, D, r = work
    z = _contour_point(t, disk, s_a, s_hi, ang_lo, ang_hi, tg, bgrid)
    if disk:
        _series_point(z, cp, cq, alpha, pk, pu, F)
        _fill(D, T0, F, fs, es, cs, N)
    else:
        _exp_point(z, ell, alpha, F)
        _fill(D, T0, F, fe, ee, ce, N)
    return _slogdet_point(D, N, r)


@nb.njit(cache=True, error_model="numpy")
def argument_count(
    s_a, s_hi, ang_lo, ang_hi, tg, bgrid, t_disk, t_sect, ell, alpha, cp, cq, T0, fe, ee, ce, fs, es, cs, N,
    max_phase, max_log, max_depth,
):  # pragma: no cover - compiled
    """Winding numbers of ``det Theta`` around the disk ``|sh| = s_a`` and the annular sector.

    Both closed contours start from the samples ``t_disk`` (on [0, 1]) and
    ``t_sect`` (on [0, 4]: ray at ``ang_lo`` out to ``s_hi`` along the radii
    ``bgrid^4`` at ``tg``, arc, ray in at ``ang_hi``, arc ``s_a`` back).  An interval
    whose phase of ``det`` moves by more than ``max_phase`` (or ``log|det|`` by
    more than ``max_log``) is bisected, at most ``max_depth`` times; deeper gives
    ``nan``.  This is exact._argument_count's refinement done depth-first: the
    same intervals are split and the same sum of phase steps results.  Also
    returns the number of evaluations.
    """
    geo = (s_a, s_hi, ang_lo, ang_hi, tg, bgrid)
    work = (
        np.empty(_NF * ell.size, np.complex128),
        np.empty(cp.shape[0], np.complex128),
        np.empty(cp.shape[0], np.complex128),
        np.empty((N, N), np.complex128),
        np.empty(N),
    )
    out = np.zeros(2)
    n_eval = 0
    cap = max_depth + 2
    # stack of right ends still to reach, each with the depth of the interval ending there
    st_t = np.empty(cap)
    st_s = np.empty(cap, np.complex128)
    st_l = np.empty(cap)
    st_d = np.empty(cap, np.int64)
    for c in range(2):
        disk = c == 0
        ts = t_disk if disk else t_sect
        total = 0.0
        a_t = ts[0]
        a_s, a_l = _eval_contour(a_t, disk, geo, ell, alpha, cp, cq, T0, fe, ee, ce, fs, es, cs, N, work)
        n_eval += 1
        for i in range(1, ts.size):
            top = 0
            st_t[0] = ts[i]
            st_s[0], st_l[0] = _eval_contour(ts[i], disk, geo, ell, alpha, cp, cq, T0, fe, ee, ce, fs, es, cs, N, work)
            st_d[0] = 0
            n_eval += 1
            while top >= 0:
                b_s, b_l, d = st_s[top], st_l[top], st_d[top]
                # a singular sample (sign 0) makes the step nan, as numpy's 0 / 0
                dphi = np.angle(b_s / a_s) if a_s != 0.0 else np.nan
                if abs(dphi) > max_phase or abs(b_l - a_l) > max_log:
                    if d >= max_depth - 1:  # would need a bisection the refinement does not make
                        return np.nan, np.nan, n_eval
                    m_t = 0.5 * (a_t + st_t[top])
                    m_s, m_l = _eval_contour(m_t, disk, geo, ell, alpha, cp, cq, T0, fe, ee, ce, fs, es, cs, N, work)
                    n_eval += 1
                    st_d[top] = d + 1  # [m, b]
                    top += 1
                    st_t[top], st_s[top], st_l[top], st_d[top] = m_t, m_s, m_l, d + 1  # [a, m]
                    continue
                total += dphi  # (nan stays nan: a singular sample voids the count, as in numpy)
                a_t, a_s, a_l = st_t[top], b_s, b_l
                top -= 1
        out[c] = total / (2.0 * np.pi)
    return out[0], out[1], n_eval


@nb.njit(cache=True, error_model="numpy")
def _series_point_deriv(s, cp, cq, alpha, pk, pu, F, G):  # pragma: no cover - compiled
    """Series features of one complex ``sh`` into ``F`` and their ``d/d sh`` into ``G``."""
    _series_point(s, cp, cq, alpha, pk, pu, F)
    nt = cp.shape[0]
    ia = -1.0 / alpha
    for g in range(cp.shape[1] // 4):
        o = 12 * g
        for j in range(4):
            d = 0.0 * s
            for k in range(1, nt):
                d += k * pk[k - 1] * cp[k, 4 * g + j]
            G[o + j] = d
            G[o + 4 + j] = F[o + j] + d * s
        for j in range(2):
            d = 0.0 * s
            for k in range(1, nt):
                d += k * pu[k - 1] * cq[k, 2 * g + j]
            G[o + 8 + j] = d * ia
        G[o + 10] = F[o + 9] * ia + s * ia * G[o + 9]
        G[o + 11] = 0.0


@nb.njit(cache=True, error_model="numpy")
def newton_aberth(sh0, max_iter, s_switch, ell, alpha, cp, cq, T0, fe, ee, ce, f1, e1, c1, fs, es, cs, N):  # noqa: E501  # pragma: no cover
    """Aberth-deflated Newton on ``det Theta`` for all roots at once, as exact._newton.

    ``Theta`` and ``d Theta / d sh`` in the series basis for ``|sh| <= s_switch``,
    in the exponential basis above (maps: value ``(fe, ee, ce)``, derivative
    ``(f1, e1, c1)`` over ``[b'(sh) F, bu'(sh) F]``, series ``(fs, es, cs)``).
    Returns ``(roots, converged)``.
    """
    n = sh0.size
    sh = sh0.copy()
    conv = np.zeros(n, np.bool_)
    active = np.ones(n, np.bool_)
    last = np.full(n, np.inf)
    nf = _NF * ell.size
    F = np.empty(nf, np.complex128)
    G = np.empty(2 * nf, np.complex128)
    pk = np.empty(cp.shape[0], np.complex128)
    pu = np.empty(cp.shape[0], np.complex128)
    D = np.empty((N, N), np.complex128)
    X = np.empty((N, N), np.complex128)
    zero = np.zeros(N * N, np.complex128)
    r = np.empty(N)
    step = np.empty(n, np.complex128)
    for _ in range(max_iter):
        n_act = 0
        for i in range(n):
            if not active[i]:
                continue
            n_act += 1
            s = sh[i]
            if abs(s) <= s_switch:
                _series_point_deriv(s, cp, cq, alpha, pk, pu, F, G)
                _fill(D, T0, F, fs, es, cs, N)
                _fill(X, zero, G, fs, es, cs, N)
            else:
                _exp_point(s, ell, alpha, F)
                b = s**0.25
                gb = b / (4.0 * s)
                gu = np.sqrt(s / alpha) / (2.0 * s)
                for f in range(nf):
                    G[f] = gb * F[f]
                    G[nf + f] = gu * F[f]
                _fill(D, T0, F, fe, ee, ce, N)
                _fill(X, zero, G, f1, e1, c1, N)
            tr = _trace_point(D, X, N, r)
            acc = 0.0j
            for j in range(n):
                dd = s - sh[j]
                if dd != 0.0:  # itself (and an exact copy) excluded
                    q = 1.0 / dd
                    if np.isfinite(q.real) and np.isfinite(q.imag):
                        acc += q
            den = tr - acc
            st = -1.0 / den if den != 0.0 else 0.0j  # (numba raises on complex division by zero)
            if not (np.isfinite(st.real) and np.isfinite(st.imag)):
                st = 0.0j
            lim = 0.2 * abs(s)
            a = abs(st)
            if a > lim:
                st = st / a * lim
            step[i] = st
        if n_act == 0:
            break
        for i in range(n):
            if not active[i]:
                continue
            s = sh[i]
            sh[i] = s + step[i]
            a = abs(step[i])
            rel = a / abs(s)
            rel_last = last[i] / abs(s)
            quad = rel <= 1e-6 and rel <= 10.0 * rel_last * rel_last
            small = rel <= 1e-11 or (rel <= 1e-9 and a >= 0.5 * last[i]) or quad
            last[i] = a
            if small:
                conv[i] = True
                active[i] = False
    return sh, conv


@nb.njit(cache=True, inline="always", error_model="numpy")
def _int_exp(q, ell):  # pragma: no cover - compiled
    """``int_0^ell e^{q x} dx = (e^{q ell} - 1) / q`` (series for small ``|q ell|``)."""
    z = q * ell
    if abs(z) < 0.1:
        term = ell + 0.0j
        acc = term
        for k in range(1, 14):
            term = term * z / (k + 1)
            acc += term
        return acc
    return (np.exp(z) - 1.0) / q


@nb.njit(cache=True, error_model="numpy")
def norm_uw(b, bu, ab, ell):  # pragma: no cover - compiled
    """``sum over segments of int_0^l (u^2 + w^2) dx`` (plain squares) of exponential-basis modes.

    Closed form of the Eq. 23 integral in scaled coordinates from the coefficients ``ab``
    of :func:`eval_uw`: every product of two exponentials integrates exactly; the
    terms that would grow like ``e^{b l}`` are written with decaying factors.
    """
    n = b.size
    out = np.empty(n, np.complex128)
    for r in range(n):
        be = b[r]
        ga = bu[r]
        acc = 0.0j
        for g in range(ell.size):
            L = ell[g]
            a0, a1, c2, c3, c4, c5 = ab[r, g, 0], ab[r, g, 1], ab[r, g, 2], ab[r, g, 3], ab[r, g, 4], ab[r, g, 5]
            # u = a0 e^{i ga x} + a1 e^{-i ga x}
            acc += a0 * a0 * _int_exp(2j * ga, L) + 2.0 * a0 * a1 * L + a1 * a1 * _int_exp(-2j * ga, L)
            # w = c2 e^{i be x} + c3 e^{-i be x} + c4 e^{-be x} + c5 e^{be (x - L)}
            eL = np.exp(-be * L)
            eiL = np.exp(1j * be * L)
            e2 = _int_exp(-2.0 * be, L)  # int e^{-2 be x} = int e^{2 be (x - L)}
            acc += c2 * c2 * _int_exp(2j * be, L) + c3 * c3 * _int_exp(-2j * be, L) + 2.0 * c2 * c3 * L
            acc += (c4 * c4 + c5 * c5) * e2 + 2.0 * c4 * c5 * eL * L
            acc += 2.0 * c2 * c4 * _int_exp((1j - 1.0) * be, L) + 2.0 * c3 * c4 * _int_exp((-1j - 1.0) * be, L)
            acc += 2.0 * c2 * c5 * eiL * _int_exp(-(1.0 + 1j) * be, L)
            acc += 2.0 * c3 * c5 * np.exp(-1j * be * L) * _int_exp(-(1.0 - 1j) * be, L)
        out[r] = acc
    return out
