"""Compiled (numba) kernels of the dsm eigen-solver: nodal matrix and Wittrick-Williams pivot count per line.

The eigen-solver evaluates ``D(sh)`` at few lines per call (Newton steps, bisection of the count),
where the per-call overhead of the numpy member stiffness (:mod:`ematk.beam.dsm.member`, some
hundred small array operations) dominates.  Here the same arithmetic runs per line in compiled
code: :func:`member_bending` is :func:`~ematk.beam.dsm.member.bending_stiffness` (transfer-matrix
series for ``max |beta l| <= 0.3``, else the symmetric / antisymmetric 2x2 forms in the bounded
``t(s) = tanh(sqrt(s)/2)/sqrt(s)``), :func:`member_axial` the bar.  Tested against the numpy
reference to 1e-12 (``tests/beam/test_dsm_eigkernels.py``).  Compiled on first use, cached on disk
(``cache=True``).
"""

from __future__ import annotations

import cmath
import math

import numba as nb
import numpy as np

_SERIES_MAX = 0.3
_SERIES_MAX4 = _SERIES_MAX**4
_N_TERMS = 16


@nb.njit(cache=True, error_model="numpy")
def _expm1c(z):
    """``exp(z) - 1`` without cancellation: numpy's formula (real ``expm1``, ``exp``, ``sin``, ``cos``)."""
    x, y = z.real, z.imag
    h = math.sin(0.5 * y)
    return complex(math.expm1(x) * math.cos(y) - 2.0 * h * h, math.exp(x) * math.sin(y))


@nb.njit(cache=True, error_model="numpy")
def _tfun(s):
    b = cmath.sqrt(s)
    if b.real * b.real + b.imag * b.imag < 1e-16:  # |b| < 1e-8
        return 0.5 - s / 24.0
    e = _expm1c(-b)
    return -e / ((2.0 + e) * b)


@nb.njit(cache=True, error_model="numpy")
def _phi_series(k, p, q):
    """``phi_k(1) = sum_n a_n / n!`` (``a_j = delta_jk`` for ``j < 4``, ``a_{n+4} = -p a_{n+2} - q a_n``).

    The recurrence keeps the parity of ``n``: only ``a_k, a_{k+2}, ..`` can be non-zero, and only
    they are summed (the same sum as over every ``n < _N_TERMS``: the others are exact zeros).
    Real reciprocals of the factorials (complex / real is a full complex division).
    """
    acc = 1.0 + 0.0j  # a_k / k!
    fact = 1.0
    for j in range(2, k + 1):
        fact *= j
    acc = acc * (1.0 / fact)
    if k < 2:  # a_{k+2} = 0: continue from (a_k, a_{k+2})
        bm2, bm1 = 1.0 + 0.0j, 0.0 + 0.0j
        n = k + 2
        fact *= (k + 1) * (k + 2)
    else:  # from (a_{k-2}, a_k)
        bm2, bm1 = 0.0 + 0.0j, 1.0 + 0.0j
        n = k
    while n + 2 < _N_TERMS:
        n += 2
        fact *= (n - 1) * n
        an = -p * bm1 - q * bm2
        acc += an * (1.0 / fact)
        bm2, bm1 = bm1, an
    return acc


@nb.njit(cache=True, error_model="numpy")
def member_bending(Om, f, rho, D):
    """Fill ``D`` (4, 4) complex with the member bending stiffness at ``Om`` (complex), ``f``, ``rho``."""
    r = rho * Om
    p = f * Om + r
    q = Om * (r * f - 1.0)
    d = cmath.sqrt(p * p - 4.0 * q)
    u1, u2 = -p - d, -p + d
    if u1.real * u1.real + u1.imag * u1.imag < u2.real * u2.real + u2.imag * u2.imag:  # |-p-d| < |-p+d|
        d = -d
    s1 = 0.5 * (-p - d)
    s2 = q / s1 if s1 != 0 else 0.0 + 0.0j
    m2 = max(s1.real * s1.real + s1.imag * s1.imag, s2.real * s2.real + s2.imag * s2.imag)
    if m2 <= _SERIES_MAX4:  # max |beta| = sqrt(max |s|) <= _SERIES_MAX (squared magnitudes: no hypot)
        # phi_k(1) = sum_n a_n / n!, a_{n+4} = -p a_{n+2} - q a_n, a_j = delta_jk (j < 4); the same
        # sums as the numpy reference, the last four terms held in scalars (no allocation per call)
        f0 = _phi_series(0, p, q)
        f1 = _phi_series(1, p, q)
        f2 = _phi_series(2, p, q)
        f3 = _phi_series(3, p, q)
        fO = f * Om
        T00 = f0 - fO * f2
        T01 = f1 - (fO + r) * f3
        T02 = f * f1 - (f * fO + 1.0) * f3
        T03 = f2
        T10 = Om * f3
        T11 = f0 - r * f2
        T12 = -f2
        T13 = f1 - r * f3
        T20 = -Om * f1 + fO * Om * f3
        T21 = -Om * f2
        T22 = f0 - fO * f2
        T23 = -Om * f3
        T30 = Om * f2
        T31 = -r * f1 + (Om + r * r) * f3
        T32 = -f1 + (fO + r) * f3
        T33 = f0 - r * f2
        det = T02 * T13 - T03 * T12
        X00, X01, X10, X11 = T13 / det, -T03 / det, -T12 / det, T02 / det
        a00 = X00 * T00 + X01 * T10
        a01 = X00 * T01 + X01 * T11
        a10 = X10 * T00 + X11 * T10
        a11 = X10 * T01 + X11 * T11
        b00 = T22 * X00 + T23 * X10
        b01 = T22 * X01 + T23 * X11
        b10 = T32 * X00 + T33 * X10
        b11 = T32 * X01 + T33 * X11
        D[0, 0], D[0, 1], D[1, 0], D[1, 1] = a00, a01, a10, a11
        D[0, 2], D[0, 3], D[1, 2], D[1, 3] = -X00, -X01, -X10, -X11
        D[2, 0] = T20 - (b00 * T00 + b01 * T10)
        D[2, 1] = T21 - (b00 * T01 + b01 * T11)
        D[3, 0] = T30 - (b10 * T00 + b11 * T10)
        D[3, 1] = T31 - (b10 * T01 + b11 * T11)
        D[2, 2], D[2, 3], D[3, 2], D[3, 3] = b00, b01, b10, b11
        return
    fO = f * Om
    t1, t2 = _tfun(s1), _tfun(s2)
    g1, g2 = s1 + fO, s2 + fO
    e, h = -g1 * t1, -g2 * t2
    idet = 1.0 / (h - e)
    a, b = -Om * t1, -Om * t2
    S00 = (a * h - b * e) * idet
    S01 = (b - a) * idet
    S10 = (g2 * e - g1 * h) * idet
    S11 = (g1 - g2) * idet
    ig1, ig2 = 1.0 / g1, 1.0 / g2
    c, dd = s1 * t1, s2 * t2
    u1, u2 = -c * ig1, -dd * ig2
    idet = 1.0 / (u1 - u2)
    a, b = Om * ig1, Om * ig2
    A00 = (a - b) * idet
    A01 = (b * u1 - a * u2) * idet
    A10 = (c - dd) * idet
    A11 = (dd * u1 - c * u2) * idet
    D[0, 0] = 0.5 * (S00 + A00)
    D[0, 1] = 0.5 * (S01 + A01)
    D[1, 0] = 0.5 * (S10 + A10)
    D[1, 1] = 0.5 * (S11 + A11)
    D[0, 2] = 0.5 * (S00 - A00)
    D[0, 3] = -0.5 * (S01 - A01)
    D[1, 2] = 0.5 * (S10 - A10)
    D[1, 3] = -0.5 * (S11 - A11)
    D[2, 0] = D[0, 2]
    D[2, 1] = -D[0, 3]
    D[3, 0] = -D[1, 2]
    D[3, 1] = D[1, 3]
    D[2, 2] = D[0, 0]
    D[2, 3] = -D[0, 1]
    D[3, 2] = -D[1, 0]
    D[3, 3] = D[1, 1]


@nb.njit(cache=True, error_model="numpy")
def member_axial(x):
    """Bar factors ``(a, b)``: ``a = x cot x``, ``b = -x / sin x`` (complex ``x``)."""
    if x.real * x.real + x.imag * x.imag < 1e-8:  # |x| < 1e-4
        xx = x * x
        return 1.0 - xx / 3.0, -(1.0 + xx / 6.0)
    ez = cmath.exp(1j * x)
    iez = 1.0 / ez
    sn = (ez - iez) * -0.5j
    cs = (ez + iez) * 0.5
    rr = x / sn
    return rr * cs, -rr


@nb.njit(cache=True, error_model="numpy")
def _member6(sh, ell, f, rho, alpha, M, Db):
    """Scaled 6x6 member matrix on ``[u1, w1, psi1, u2, w2, psi2]`` into ``M`` (as ``nodal._member_blocks``)."""
    member_bending(ell**4 * sh, f, rho, Db)
    c = 1.0 / ell
    rowf = (c * c, c, c * c, c)
    colf = (c, 1.0, c, 1.0)
    bi = (1, 2, 4, 5)
    for i in range(6):
        for k in range(6):
            M[i, k] = 0.0
    for r_ in range(4):
        for c_ in range(4):
            M[bi[r_], bi[c_]] = Db[r_, c_] * (rowf[r_] * colf[c_])
    x = cmath.sqrt(sh * (1.0 / alpha)) * ell
    a, b = member_axial(x)
    ka = alpha / ell
    M[0, 0] = ka * a
    M[3, 3] = ka * a
    M[0, 3] = ka * b
    M[3, 0] = ka * b


@nb.njit(cache=True, error_model="numpy")
def assemble_lines(sh, ell, f_seg, rho_seg, alpha, Kc, C_rows):
    """Bordered scaled nodal matrices ``(n_f, N + m, N + m)`` at ``sh`` (constant supports ``Kc``)."""
    nf = sh.size
    nn = Kc.shape[0]
    N = 3 * nn
    m = C_rows.shape[0]
    Nt = N + m
    D = np.zeros((nf, Nt, Nt), np.complex128)
    M = np.zeros((6, 6), np.complex128)
    Db = np.zeros((4, 4), np.complex128)
    for n in range(nf):
        for k in range(ell.size):
            _member6(sh[n], ell[k], f_seg[k], rho_seg[k], alpha, M, Db)
            for i in range(6):
                for j in range(6):
                    D[n, 3 * k + i, 3 * k + j] += M[i, j]
        for j in range(nn):
            for a in range(3):
                for b in range(3):
                    D[n, 3 * j + a, 3 * j + b] += Kc[j, a, b]
        for i in range(m):
            for j in range(N):
                D[n, N + i, j] = C_rows[i, j]
                D[n, j, N + i] = C_rows[i, j]
    return D


@nb.njit(cache=True, error_model="numpy")
def _neg_and_inv(S, r, Si):
    """Negative pivots of the real symmetric ``S[:r, :r]`` (leading minors) and its inverse into ``Si``."""
    neg = 0
    m1 = S[0, 0]
    if m1 < 0:
        neg += 1
    m2 = m1
    if r >= 2:
        m2 = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        if m1 * m2 < 0:
            neg += 1
    det = _cinv(S, r, Si)  # the same cofactor inverse; its determinant is the last leading minor
    if r == 3 and m2 * det < 0:
        neg += 1
    return neg


@nb.njit(cache=True, error_model="numpy")
def ldl_count_lines(sh, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim):
    """Negative pivots of the real constraint-reduced nodal matrix at real ``sh`` (int (n_f,)).

    ``T[j]`` (3, 3): the first ``rdim[j]`` columns span node ``j``'s free unknowns.
    """
    nf = sh.size
    out = np.zeros(nf, np.int64)
    M = np.zeros((6, 6), np.complex128)
    Db = np.zeros((4, 4), np.complex128)
    Mp = np.zeros((6, 6))  # previous member (real)
    A = np.zeros((3, 3))
    B = np.zeros((3, 3))
    Ar = np.zeros((3, 3))
    Br = np.zeros((3, 3))
    S = np.zeros((3, 3))
    Si = np.zeros((3, 3))
    W = np.zeros((3, 3))
    for n in range(nf):
        out[n] = _ldl_neg_line(sh[n], ell, f_seg, rho_seg, alpha, Kc_re, T, rdim, M, Db, Mp, A, B, Ar, Br, S, Si, W)
    return out


@nb.njit(cache=True, error_model="numpy")
def _ldl_neg_line(shn, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim, M, Db, Mp, A, B, Ar, Br, S, Si, W):
    """Negative pivots at one real ``shn`` (the line of :func:`ldl_count_lines`; work arrays passed in)."""
    nn = Kc_re.shape[0]
    ns = ell.size
    neg = 0
    rprev = 0
    for j in range(nn):
        for a in range(3):
            for b in range(3):
                A[a, b] = Kc_re[j, a, b]
        if j > 0:
            for a in range(3):
                for b in range(3):
                    A[a, b] += Mp[3 + a, 3 + b]
                    B[a, b] = Mp[a, 3 + b]  # node j - 1 rows, node j columns
        if j < ns:
            _member6(complex(shn), ell[j], f_seg[j], rho_seg[j], alpha, M, Db)
            for a in range(6):
                for b in range(6):
                    Mp[a, b] = M[a, b].real
            for a in range(3):
                for b in range(3):
                    A[a, b] += Mp[a, b]
        r = rdim[j]
        # Ar = T^T A T, Br = T_prev^T B T (first r / rprev columns)
        for a in range(r):
            for b in range(r):
                s = 0.0
                for u in range(3):
                    for v in range(3):
                        s += T[j, u, a] * A[u, v] * T[j, v, b]
                Ar[a, b] = s
        if j > 0 and rprev > 0 and r > 0:
            for a in range(rprev):
                for b in range(r):
                    s = 0.0
                    for u in range(3):
                        for v in range(3):
                            s += T[j - 1, u, a] * B[u, v] * T[j, v, b]
                    Br[a, b] = s
            # S = Ar - Br^T Si Br
            for a in range(rprev):
                for b in range(r):
                    s = 0.0
                    for u in range(rprev):
                        s += Si[a, u] * Br[u, b]
                    W[a, b] = s
            for a in range(r):
                for b in range(r):
                    s = 0.0
                    for u in range(rprev):
                        s += Br[u, a] * W[u, b]
                    S[a, b] = Ar[a, b] - s
        else:
            for a in range(r):
                for b in range(r):
                    S[a, b] = Ar[a, b]
        if r > 0:
            neg += _neg_and_inv(S, r, Si)
        rprev = r
    return neg


@nb.njit(cache=True, error_model="numpy")
def _cinv(S, r, Si):
    """Inverse of the complex ``S[:r, :r]`` (``r <= 3``) into ``Si``; returns the determinant."""
    if r == 1:
        Si[0, 0] = 1.0 / S[0, 0]
        return S[0, 0]
    if r == 2:
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        Si[0, 0] = S[1, 1] / det
        Si[0, 1] = -S[0, 1] / det
        Si[1, 0] = -S[1, 0] / det
        Si[1, 1] = S[0, 0] / det
        return det
    a, b, c = S[0, 0], S[0, 1], S[0, 2]
    d, e, f = S[1, 0], S[1, 1], S[1, 2]
    g, h, i = S[2, 0], S[2, 1], S[2, 2]
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    det = a * A + b * B + c * C
    Si[0, 0], Si[0, 1], Si[0, 2] = A / det, (c * h - b * i) / det, (b * f - c * e) / det
    Si[1, 0], Si[1, 1], Si[1, 2] = B / det, (a * i - c * g) / det, (c * d - a * f) / det
    Si[2, 0], Si[2, 1], Si[2, 2] = C / det, (b * g - a * h) / det, (a * e - b * d) / det
    return det


@nb.njit(cache=True, error_model="numpy")
def _proj(X, Ta, ra, Tb, rb, j0, k0, out):
    """``out[:ra, :rb] = Ta[:, :ra]^T X[j0:j0+3, k0:k0+3] Tb[:, :rb]``."""
    for a in range(ra):
        for b in range(rb):
            s = 0.0 + 0.0j
            for u in range(3):
                for v in range(3):
                    s += Ta[u, a] * X[j0 + u, k0 + v] * Tb[v, b]
            out[a, b] = s


@nb.njit(cache=True, error_model="numpy")
def _schur_step(A, dA, U, dU, Lb, dL, Si, rp, r, X, Y, W, S, dS):
    """One block-LDL pivot and its derivative: ``S = A - L Si U``, ``dS = dA - d(L Si U)``.

    ``Si`` (rp x rp) is the previous pivot's inverse and ``dS`` holds the previous pivot's
    derivative on entry (``d Si = -Si dS Si``); ``X``, ``Y``, ``W`` are work arrays.  Shared by
    :func:`trace_lines` and :func:`ematk.beam.dsm.rootkernels._trace_blocks`.
    """
    for a in range(rp):  # X = Si U (rp x r)
        for b in range(r):
            s = 0.0 + 0.0j
            for u in range(rp):
                s += Si[a, u] * U[u, b]
            X[a, b] = s
    for a in range(r):  # Y = L Si (r x rp)
        for b in range(rp):
            s = 0.0 + 0.0j
            for u in range(rp):
                s += Lb[a, u] * Si[u, b]
            Y[a, b] = s
    for a in range(rp):  # W = dS_prev X (rp x r)
        for b in range(r):
            s = 0.0 + 0.0j
            for u in range(rp):
                s += dS[a, u] * X[u, b]
            W[a, b] = s
    for a in range(r):
        for b in range(r):
            s = 0.0 + 0.0j
            ds = 0.0 + 0.0j
            for u in range(rp):
                s += Lb[a, u] * X[u, b]
                ds += dL[a, u] * X[u, b] + Y[a, u] * dU[u, b] - Y[a, u] * W[u, b]
            S[a, b] = A[a, b] - s
            dS[a, b] = dA[a, b] - ds


@nb.njit(cache=True, error_model="numpy")
def _pivot_inverse(S, r, Si):
    """``Si = S^-1`` (r x r) and ``(det, prod of S's row norms)``: a pivot is poor when ``|det| <= 1e-8`` of it."""
    qual = 1.0
    for a in range(r):
        rn = 0.0
        for b in range(r):
            rn += abs(S[a, b]) ** 2
        qual *= math.sqrt(rn)
    return _cinv(S, r, Si), qual


@nb.njit(cache=True, error_model="numpy")
def trace_lines(D, dD, T, rdim):
    """``d log det D = tr(D_r^-1 dD_r)`` per line by block elimination of the block-tridiagonal matrix.

    ``D``, ``dD``: (n_f, Nt, Nt) bordered nodal matrices and their derivative; the constraints are
    eliminated per node by the frames ``T`` (first ``rdim[j]`` columns free), so the determinant is
    that of the reduced matrix (the bordered one's up to a constant factor).  Forward-mode
    derivative of ``S_j = A_j - L_j S_{j-1}^-1 U_j``: ``dS_j = dA_j - dL X - Y dU + Y dS_{j-1} X``
    (``X = S^-1 U``, ``Y = L S^-1``).  No pivoting between nodes: NaN where an intermediate pivot
    block is poor (``|det| < 1e-8`` of the product of its row norms; a sub-structure resonance within
    about 1e-8 of the line), for the caller's dense solve.  The last pivot may be singular (the root).
    """
    nf = D.shape[0]
    nn = T.shape[0]
    out = np.zeros(nf, np.complex128)
    S = np.zeros((3, 3), np.complex128)
    dS = np.zeros((3, 3), np.complex128)
    Si = np.zeros((3, 3), np.complex128)
    A = np.zeros((3, 3), np.complex128)
    dA = np.zeros((3, 3), np.complex128)
    U = np.zeros((3, 3), np.complex128)
    dU = np.zeros((3, 3), np.complex128)
    Lb = np.zeros((3, 3), np.complex128)
    dL = np.zeros((3, 3), np.complex128)
    X = np.zeros((3, 3), np.complex128)
    Y = np.zeros((3, 3), np.complex128)
    W = np.zeros((3, 3), np.complex128)
    for n in range(nf):
        tr = 0.0 + 0.0j
        rp = 0
        for j in range(nn):
            r = rdim[j]
            if r == 0:
                rp = 0
                continue
            _proj(D[n], T[j], r, T[j], r, 3 * j, 3 * j, A)
            _proj(dD[n], T[j], r, T[j], r, 3 * j, 3 * j, dA)
            if j > 0 and rp > 0:
                # previous pivot inverse is in Si (rp x rp), its derivative in dS
                _proj(D[n], T[j - 1], rp, T[j], r, 3 * (j - 1), 3 * j, U)
                _proj(dD[n], T[j - 1], rp, T[j], r, 3 * (j - 1), 3 * j, dU)
                _proj(D[n], T[j], r, T[j - 1], rp, 3 * j, 3 * (j - 1), Lb)
                _proj(dD[n], T[j], r, T[j - 1], rp, 3 * j, 3 * (j - 1), dL)
                _schur_step(A, dA, U, dU, Lb, dL, Si, rp, r, X, Y, W, S, dS)
            else:
                _schur_step(A, dA, U, dU, Lb, dL, Si, 0, r, X, Y, W, S, dS)  # the first pivot: S = A
            det, qual = _pivot_inverse(S, r, Si)
            if j < nn - 1 and not abs(det) > 1e-8 * qual:
                tr = np.nan + 0.0j  # a poor intermediate pivot: the caller's dense solve
                break
            for a in range(r):
                for b in range(r):
                    tr += Si[a, b] * dS[b, a]
            rp = r
        out[n] = tr
    return out
