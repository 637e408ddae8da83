"""Compiled (numba) root isolation and Newton polish of the dsm eigen-solver (one kernel call each).

The counted eigen-solve (:func:`ematk.beam.dsm.modes._counted_modes`) isolates the undamped roots
by the Wittrick-Williams count and polishes them by Newton's method on ``det D``.  The numpy
path does that in rounds over all roots (a count of 128 grid lines, then bisection rounds; Newton
rounds), each round a few kernel calls and some dozen small array operations: on a 10-mode
solve the per-call overhead was most of the time.  Here each stage is one compiled loop:

* :func:`isolate_roots`: the count ``J(omega)`` (axial ``J0`` + negative pivots of the
  constraint-reduced ``LDL^T``, as :func:`ematk.beam.dsm.count.ww_count` on a model whose members
  are below their pinned-pinned fundamental) evaluated adaptively: per root ``k`` the bracket
  between the nearest evaluated points with ``J < k <= J``, split at its midpoint in
  ``sqrt(omega)`` until it holds that one root, then bisected to the relative width ``rtol``
  (the numpy path's criterion); every evaluated point serves every root.
* :func:`newton_block_roots`: Newton's method on ``det D(sh)`` per root, ``d sh = -1 / tr(D^-1
  dD/dsh)`` with the forward difference of :func:`ematk.beam.dsm.newton.newton_roots` and its
  stopping rules; the trace by block elimination of the block-tridiagonal nodal matrix assembled
  block by block (no dense ``N x N`` matrix), flagged for the numpy path where an intermediate
  pivot is poor.  The converged roots are checked by the pivoted dense null vectors
  afterwards (:func:`ematk.beam.dsm.modes._finish`).

Tested against the numpy path (``tests/beam/test_dsm_speed.py``).  Compiled on first use, cached
on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .eigkernels import _ldl_neg_line, _member6, _pivot_inverse, _schur_step
from .eigkernels import assemble_lines as _assemble

_NEWTON_MAX = 40
_FD_STEP = 1e-6


@nb.njit(cache=True, error_model="numpy")
def _count_line(omega, sh_w2, x_ax, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim, work6c, work4c, w6, w3):
    """``J(omega) = sum floor(omega x_ax / pi) + s{D}`` at one real ``omega`` [rad/s]."""
    j0 = 0
    for k in range(x_ax.size):
        j0 += int(math.floor(abs(omega) * x_ax[k] / math.pi))
    neg = _ldl_neg_line(omega * omega * sh_w2, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim,
                        work6c, work4c, w6, w3[0], w3[1], w3[2], w3[3], w3[4], w3[5], w3[6])
    return j0 + neg


@nb.njit(cache=True, error_model="numpy")
def isolate_roots(omega_hi, n0, n_roots, rtol, sh_w2, x_ax, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim,
                  max_evals):
    """Brackets of the undamped roots ``k = n0 + 1 ... n0 + K`` below ``omega_hi`` [rad/s] by the count.

    ``K = J(omega_hi) - n0``, at most ``n_roots`` (``n_roots < 0``: all).  Returns ``lo, hi, Jlo,
    Jhi`` (K,), ``n_total = J(omega_hi)`` and the number of count evaluations.  A bracket is
    isolated when ``J(lo) = k - 1`` and ``J(hi) = k``; the splitting stops at ``rtol`` relative
    width (isolated) or ``1e-13`` (a multiple or unresolved root), or after ``max_evals``.
    """
    work6c = np.zeros((6, 6), np.complex128)
    work4c = np.zeros((4, 4), np.complex128)
    w6 = np.zeros((6, 6))
    w3 = np.zeros((7, 3, 3))
    cap = max_evals + 4
    W = np.zeros(cap)
    Jv = np.zeros(cap, np.int64)
    W[0] = 0.0
    Jv[0] = n0
    jt = _count_line(omega_hi, sh_w2, x_ax, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim, work6c, work4c, w6, w3)
    n_total = max(jt, n0)
    W[1] = omega_hi
    Jv[1] = n_total
    npts = 2
    nev = 1
    K = n_total - n0
    if n_roots >= 0 and n_roots < K:
        K = n_roots
    lo = np.zeros(max(K, 0))
    hi = np.zeros(max(K, 0))
    Jlo = np.zeros(max(K, 0), np.int64)
    Jhi = np.zeros(max(K, 0), np.int64)
    for kk in range(K):
        k = n0 + 1 + kk
        while True:
            ih = 1
            while ih < npts - 1 and Jv[ih] < k:
                ih += 1
            a, b = W[ih - 1], W[ih]
            ja, jb = Jv[ih - 1], Jv[ih]
            iso = ja == k - 1 and jb == k
            if (iso and b - a <= rtol * b) or b - a <= 1e-13 * b or nev >= max_evals:
                break
            if iso:
                mid = 0.5 * (a + b)
            else:
                r = 0.5 * (math.sqrt(a) + math.sqrt(b))
                mid = r * r
                if not (mid > a and mid < b):
                    mid = 0.5 * (a + b)
            jm = _count_line(mid, sh_w2, x_ax, ell, f_seg, rho_seg, alpha, Kc_re, T, rdim, work6c, work4c, w6, w3)
            nev += 1
            if jm < n0:
                jm = n0
            for t in range(npts, ih, -1):  # insert at ih (sorted)
                W[t] = W[t - 1]
                Jv[t] = Jv[t - 1]
            W[ih] = mid
            Jv[ih] = jm
            npts += 1
        lo[kk], hi[kk], Jlo[kk], Jhi[kk] = a, b, ja, jb
    return lo, hi, Jlo, Jhi, n_total, nev


@nb.njit(cache=True, error_model="numpy")
def _blocks(sh, ell, f_seg, rho_seg, alpha, Kc, Ad, Uu, Ll, M, Db):
    """Diagonal ``Ad`` (nn, 3, 3), upper ``Uu`` and lower ``Ll`` (ns, 3, 3) blocks of the scaled nodal matrix."""
    nn = Kc.shape[0]
    for j in range(nn):
        for a in range(3):
            for b in range(3):
                Ad[j, a, b] = 0.0
    for k in range(ell.size):
        _member6(sh, ell[k], f_seg[k], rho_seg[k], alpha, M, Db)
        for a in range(3):
            for b in range(3):
                Ad[k, a, b] += M[a, b]
                Ad[k + 1, a, b] += M[3 + a, 3 + b]
                Uu[k, a, b] = M[a, 3 + b]
                Ll[k, a, b] = M[3 + a, b]
    for j in range(nn):
        for a in range(3):
            for b in range(3):
                Ad[j, a, b] += Kc[j, a, b]


@nb.njit(cache=True, error_model="numpy")
def _is_eye(T):
    for a in range(3):
        for b in range(3):
            if T[a, b] != (1.0 if a == b else 0.0):
                return False
    return True


@nb.njit(cache=True, error_model="numpy")
def _pr(X, Ta, ra, Tb, rb, out):
    """``out[:ra, :rb] = Ta[:, :ra]^T X Tb[:, :rb]`` (X 3x3 complex, frames real)."""
    if ra == 3 and rb == 3 and _is_eye(Ta) and _is_eye(Tb):  # unconstrained nodes: the same numbers
        for a in range(3):
            for b in range(3):
                out[a, b] = X[a, b]
        return
    for a in range(ra):
        for b in range(rb):
            s = 0.0 + 0.0j
            for u in range(3):
                for v in range(3):
                    s += Ta[u, a] * X[u, v] * Tb[v, b]
            out[a, b] = s


@nb.njit(cache=True, error_model="numpy")
def _trace_blocks(Ad, Uu, Ll, dAd, dUu, dLl, T, rdim, S, dS, Si, A, dA, U, dU, Lb, dL, X, Y, W):
    """``tr(D_r^-1 dD_r)`` by block elimination (as :func:`ematk.beam.dsm.eigkernels.trace_lines`).

    Returns ``(trace, poor)``: ``poor`` where an intermediate pivot is poor (``|det| < 1e-8`` of
    the product of its row norms).
    """
    nn = T.shape[0]
    tr = 0.0 + 0.0j
    rp = 0
    for j in range(nn):
        r = rdim[j]
        if r == 0:
            rp = 0
            continue
        _pr(Ad[j], T[j], r, T[j], r, A)
        _pr(dAd[j], T[j], r, T[j], r, dA)
        if j > 0 and rp > 0:
            _pr(Uu[j - 1], T[j - 1], rp, T[j], r, U)
            _pr(dUu[j - 1], T[j - 1], rp, T[j], r, dU)
            _pr(Ll[j - 1], T[j], r, T[j - 1], rp, Lb)
            _pr(dLl[j - 1], T[j], r, T[j - 1], rp, dL)
            _schur_step(A, dA, U, dU, Lb, dL, Si, rp, r, X, Y, W, S, dS)
        else:
            _schur_step(A, dA, U, dU, Lb, dL, Si, 0, r, X, Y, W, S, dS)  # the first pivot: S = A
        det, qual = _pivot_inverse(S, r, Si)
        if j < nn - 1 and not abs(det) > 1e-8 * qual:
            return tr, True
        for a in range(r):
            for b in range(r):
                tr += Si[a, b] * dS[b, a]
        rp = r
    return tr, False


@nb.njit(cache=True, error_model="numpy")
def newton_block_roots(sh0, ell, f_seg, rho_seg, alpha, Kc, T, rdim, tol):
    """Newton's method on ``det D(sh)`` from every ``sh0`` (the rules of :func:`~ematk.beam.dsm.newton.newton_roots`).

    Returns ``sh, converged, poor``; ``poor``: stopped at a poor intermediate pivot (for the numpy path).
    """
    n = sh0.size
    nn = Kc.shape[0]
    ns = ell.size
    sh = sh0.copy()
    conv = np.zeros(n, np.bool_)
    poor = np.zeros(n, np.bool_)
    Ad1 = np.zeros((nn, 3, 3), np.complex128)
    Ad2 = np.zeros((nn, 3, 3), np.complex128)
    U1 = np.zeros((max(ns, 1), 3, 3), np.complex128)
    U2 = np.zeros((max(ns, 1), 3, 3), np.complex128)
    L1 = np.zeros((max(ns, 1), 3, 3), np.complex128)
    L2 = np.zeros((max(ns, 1), 3, 3), np.complex128)
    M = np.zeros((6, 6), np.complex128)
    Db = np.zeros((4, 4), np.complex128)
    wk = np.zeros((13, 3, 3), np.complex128)
    for i in range(n):
        s = sh[i]
        last = np.inf
        for _ in range(_NEWTON_MAX):
            h = _FD_STEP * max(abs(s), 1e-3)
            _blocks(s, ell, f_seg, rho_seg, alpha, Kc, Ad1, U1, L1, M, Db)
            _blocks(s + h, ell, f_seg, rho_seg, alpha, Kc, Ad2, U2, L2, M, Db)
            for j in range(nn):
                for a in range(3):
                    for b in range(3):
                        Ad2[j, a, b] = (Ad2[j, a, b] - Ad1[j, a, b]) / h
            for j in range(ns):
                for a in range(3):
                    for b in range(3):
                        U2[j, a, b] = (U2[j, a, b] - U1[j, a, b]) / h
                        L2[j, a, b] = (L2[j, a, b] - L1[j, a, b]) / h
            t, bad = _trace_blocks(Ad1, U1, L1, Ad2, U2, L2, T, rdim, wk[0], wk[1], wk[2], wk[3], wk[4],
                                   wk[5], wk[6], wk[7], wk[8], wk[9], wk[10], wk[11])
            if bad:
                poor[i] = True
                break
            if t == 0 or not (math.isfinite(t.real) and math.isfinite(t.imag)):
                step = 0.0 + 0.0j
            else:
                step = -1.0 / t
                if not (math.isfinite(step.real) and math.isfinite(step.imag)):
                    step = 0.0 + 0.0j
            a_s = abs(s)
            if abs(step) > 0.1 * a_s:
                step = step * 0.1 * a_s / max(abs(step), 1e-300)
            s = s + step
            rel = abs(step) / abs(s)
            done = ((rel <= tol) or (rel <= 1e-10 and rel >= 0.25 * last)
                    or (rel <= 3e-8 and rel <= 1e-3 * last))
            last = rel
            if done:
                conv[i] = True
                break
        sh[i] = s
        if last <= 1e-10:
            conv[i] = True
    return sh, conv, poor


@nb.njit(cache=True, error_model="numpy")
def _lu(D, piv):
    """In-place LU with partial pivoting (``P D = L U``, unit ``L``); False if a pivot is exactly zero."""
    n = D.shape[0]
    for k in range(n):
        p = k
        big = abs(D[k, k])
        for i in range(k + 1, n):
            a = abs(D[i, k])
            if a > big:
                big, p = a, i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                D[k, j], D[p, j] = D[p, j], D[k, j]
        inv = 1.0 / D[k, k]
        for i in range(k + 1, n):
            lik = D[i, k] * inv
            D[i, k] = lik
            if lik != 0:
                for j in range(k + 1, n):
                    D[i, j] -= lik * D[k, j]
    return True


@nb.njit(cache=True, error_model="numpy")
def _lu_solve(LU, piv, b):
    """``x = D^-1 b`` from :func:`_lu`."""
    n = LU.shape[0]
    x = b.copy()
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= LU[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * x[j]
        x[i] = s / LU[i, i]
    return x


@nb.njit(cache=True, error_model="numpy")
def _lu_solve_t(LU, piv, b):
    """``x = D^-T b`` (plain transpose) from :func:`_lu`."""
    n = LU.shape[0]
    y = b.copy()
    for i in range(n):  # U^T y = b
        s = y[i]
        for j in range(i):
            s -= LU[j, i] * y[j]
        y[i] = s / LU[i, i]
    for i in range(n - 1, -1, -1):  # L^T z = y
        s = y[i]
        for j in range(i + 1, n):
            s -= LU[j, i] * y[j]
        y[i] = s
    for k in range(n - 1, -1, -1):  # x = P^T z
        p = piv[k]
        if p != k:
            y[k], y[p] = y[p], y[k]
    return y


@nb.njit(cache=True, error_model="numpy")
def null_vectors_norm(sh, hd, ell, f_seg, rho_seg, alpha, Kc, C_rows, sym):
    """Null vectors of ``D(sh_r)`` and their normalisation (as :func:`ematk.beam.dsm.modes._finish`).

    Per root: the bordered scaled nodal matrix (:func:`~ematk.beam.dsm.eigkernels.assemble_lines`),
    two steps of inverse iteration from the fixed start ``cos(0.7 k)`` on each side (right
    ``D v``, left ``D^T w``; one pivoted LU), the relative residual ``|D v| / |D|_F``, the
    normalisation ``w^T (-dD/dsh) v`` with the five-point stencil of step ``hd`` applied member by
    member (the constant supports and constraint rows have no derivative), and the Newton
    correction ``|w^T D v / w^T dD v| / |sh|`` and its rounding floor ``eps |D|_F / |w^T dD v| / |sh|``.  ``sym`` (symmetric supports: ``D^T = D``): ``w = v``,
    so that the normalised ``v`` is unique up to its sign (two solves would leave the phase
    ``sqrt(c / c')`` of their rounding-dominated scalars ``c, c'`` in it).  Returns ``v, w`` (unit, not yet scaled), ``res,
    nrm, check, floor, ok`` (``ok`` False: exactly singular pivot or non-finite vector, for the numpy path).
    """
    n = sh.size
    nn = Kc.shape[0]
    Nt = 3 * nn + C_rows.shape[0]
    V = np.zeros((n, Nt), np.complex128)
    Wl = np.zeros((n, Nt), np.complex128)
    res = np.zeros(n)
    nrm = np.zeros(n, np.complex128)
    chk = np.zeros(n)
    flo = np.zeros(n)
    ok = np.ones(n, np.bool_)
    b = np.zeros(Nt, np.complex128)
    for k in range(Nt):
        b[k] = math.cos((k + 1) * 0.7)
    piv = np.zeros(Nt, np.int64)
    M = np.zeros((6, 6), np.complex128)
    Db = np.zeros((4, 4), np.complex128)
    dM = np.zeros((6, 6), np.complex128)
    one = np.zeros(1, np.complex128)
    for i in range(n):
        one[0] = sh[i]
        D = _assemble(one, ell, f_seg, rho_seg, alpha, Kc, C_rows)[0]
        LU = D.copy()
        if not _lu(LU, piv):
            ok[i] = False
            continue
        v = b.copy()
        w = b.copy()
        for _ in range(2):
            v = _lu_solve(LU, piv, v)
            v = v / math.sqrt(np.sum(np.abs(v) ** 2))
            if sym:
                w = v
            else:
                w = _lu_solve_t(LU, piv, w)
                w = w / math.sqrt(np.sum(np.abs(w) ** 2))
        fin = True
        for k in range(Nt):
            if not (math.isfinite(v[k].real) and math.isfinite(v[k].imag)
                    and math.isfinite(w[k].real) and math.isfinite(w[k].imag)):
                fin = False
        if not fin:
            ok[i] = False
            continue
        Dv = D @ v
        res[i] = math.sqrt(np.sum(np.abs(Dv) ** 2)) / math.sqrt(np.sum(np.abs(D) ** 2))
        wDv = np.sum(w * Dv)
        h = hd[i]
        acc = 0.0 + 0.0j
        for m in range(ell.size):
            for a in range(6):
                for c in range(6):
                    dM[a, c] = 0.0
            for sgn, wt in ((1.0, 8.0), (-1.0, -8.0), (2.0, -1.0), (-2.0, 1.0)):
                _member6(sh[i] + sgn * h, ell[m], f_seg[m], rho_seg[m], alpha, M, Db)
                for a in range(6):
                    for c in range(6):
                        dM[a, c] += wt * M[a, c]
            o = 3 * m
            for a in range(6):
                for c in range(6):
                    acc += w[o + a] * (dM[a, c] / (12.0 * h)) * v[o + c]
        nrm[i] = -acc
        chk[i] = abs(wDv / nrm[i]) / abs(sh[i])
        flo[i] = 2.220446049250313e-16 * math.sqrt(np.sum(np.abs(D) ** 2)) / abs(nrm[i]) / abs(sh[i])
        V[i] = v
        Wl[i] = w
    return V, Wl, res, nrm, chk, flo, ok
