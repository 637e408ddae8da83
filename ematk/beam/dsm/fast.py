"""Compiled (numba) kernel of the batched block-tridiagonal solve of :mod:`.solve`.

:func:`ematk.beam.dsm.solve.block_solve_numpy` (the numpy reference) works on stacks
``(3, 3, n_f)`` of blocks: every 3x3 product of the twisted block factorisation is one numpy
expression over all lines, so a beam with a handful of nodes costs some hundred small array
operations per solve, whose per-call overheads dominate (measured on the Fig. 4 isolator beam,
7 nodes, 6 load cases, 100 lines: 3.8 ms a solve).  :func:`block_solve_lines` does the same
elimination per line in one compiled loop: the same formulas in the same order (the 3x3
cofactor inverse and pivot quality of ``_inv3``, the twisted factorisation, the solve and one
step of iterative refinement on the lines of poor pivot quality), so it agrees with the
reference to round-off (``tests/beam/test_dsm_fast.py``).

Compiled on first use and cached on disk (numba ``cache=True``); nothing is compiled at import,
and :mod:`.solve` imports this module (and numba) only at the first solve.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["block_solve_lines"]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _inv3(S, Si):  # pragma: no cover - compiled
    """``Si = S^-1`` (3x3, cofactors as :func:`.solve._inv3`); returns the pivot quality."""
    a, b, c = S[0, 0], S[0, 1], S[0, 2]
    d, e, f = S[1, 0], S[1, 1], S[1, 2]
    g, h, i = S[2, 0], S[2, 1], S[2, 2]
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    det = a * A + b * B + c * C
    rn = 1.0
    for r_ in range(3):
        s = 0.0
        for c_ in range(3):
            z = S[r_, c_]
            s += z.real * z.real + z.imag * z.imag
        rn *= s
    qual = np.sqrt((det.real * det.real + det.imag * det.imag) / max(rn, 1e-300))
    if det.real == 0.0 and det.imag == 0.0:
        r = complex(np.inf, np.nan)  # as numpy's 1 / 0j; the line is re-solved by the caller
    else:
        r = 1.0 / det
    Si[0, 0] = A * r
    Si[0, 1] = (c * h - b * i) * r
    Si[0, 2] = (b * f - c * e) * r
    Si[1, 0] = B * r
    Si[1, 1] = (a * i - c * g) * r
    Si[1, 2] = (c * d - a * f) * r
    Si[2, 0] = C * r
    Si[2, 1] = (b * g - a * h) * r
    Si[2, 2] = (a * e - b * d) * r
    return qual


@nb.njit(cache=True, inline="always", error_model="numpy")
def _fmin(a, b):  # pragma: no cover - compiled
    """``numpy.fmin`` of two floats (a NaN loses)."""
    if np.isnan(a):
        return b
    if np.isnan(b):
        return a
    return min(a, b)


@nb.njit(cache=True, error_model="numpy")
def _apply(D, U, Si, Xc, b, y, x, nn, k, t, nr):  # pragma: no cover - compiled
    """Solve with the factors of line ``t`` (``Si``, ``Xc``) for ``b`` (nn, 3, nr) into ``x``."""
    for j in range(k):
        for c in range(nr):
            v0, v1, v2 = b[j, 0, c], b[j, 1, c], b[j, 2, c]
            if j > 0:  # b - U_{j-1}^T y_{j-1}
                v0 = v0 - (U[j - 1, 0, 0, t] * y[j - 1, 0, c] + U[j - 1, 1, 0, t] * y[j - 1, 1, c]
                           + U[j - 1, 2, 0, t] * y[j - 1, 2, c])
                v1 = v1 - (U[j - 1, 0, 1, t] * y[j - 1, 0, c] + U[j - 1, 1, 1, t] * y[j - 1, 1, c]
                           + U[j - 1, 2, 1, t] * y[j - 1, 2, c])
                v2 = v2 - (U[j - 1, 0, 2, t] * y[j - 1, 0, c] + U[j - 1, 1, 2, t] * y[j - 1, 1, c]
                           + U[j - 1, 2, 2, t] * y[j - 1, 2, c])
            for i in range(3):
                y[j, i, c] = Si[j, i, 0] * v0 + Si[j, i, 1] * v1 + Si[j, i, 2] * v2
    for j in range(nn - 1, k, -1):
        for c in range(nr):
            v0, v1, v2 = b[j, 0, c], b[j, 1, c], b[j, 2, c]
            if j < nn - 1:  # b - U_j y_{j+1}
                v0 = v0 - (U[j, 0, 0, t] * y[j + 1, 0, c] + U[j, 0, 1, t] * y[j + 1, 1, c]
                           + U[j, 0, 2, t] * y[j + 1, 2, c])
                v1 = v1 - (U[j, 1, 0, t] * y[j + 1, 0, c] + U[j, 1, 1, t] * y[j + 1, 1, c]
                           + U[j, 1, 2, t] * y[j + 1, 2, c])
                v2 = v2 - (U[j, 2, 0, t] * y[j + 1, 0, c] + U[j, 2, 1, t] * y[j + 1, 1, c]
                           + U[j, 2, 2, t] * y[j + 1, 2, c])
            for i in range(3):
                y[j, i, c] = Si[j, i, 0] * v0 + Si[j, i, 1] * v1 + Si[j, i, 2] * v2
    for c in range(nr):
        v0, v1, v2 = b[k, 0, c], b[k, 1, c], b[k, 2, c]
        if k > 0:
            v0 = v0 - (U[k - 1, 0, 0, t] * y[k - 1, 0, c] + U[k - 1, 1, 0, t] * y[k - 1, 1, c]
                       + U[k - 1, 2, 0, t] * y[k - 1, 2, c])
            v1 = v1 - (U[k - 1, 0, 1, t] * y[k - 1, 0, c] + U[k - 1, 1, 1, t] * y[k - 1, 1, c]
                       + U[k - 1, 2, 1, t] * y[k - 1, 2, c])
            v2 = v2 - (U[k - 1, 0, 2, t] * y[k - 1, 0, c] + U[k - 1, 1, 2, t] * y[k - 1, 1, c]
                       + U[k - 1, 2, 2, t] * y[k - 1, 2, c])
        if k < nn - 1:
            v0 = v0 - (U[k, 0, 0, t] * y[k + 1, 0, c] + U[k, 0, 1, t] * y[k + 1, 1, c]
                       + U[k, 0, 2, t] * y[k + 1, 2, c])
            v1 = v1 - (U[k, 1, 0, t] * y[k + 1, 0, c] + U[k, 1, 1, t] * y[k + 1, 1, c]
                       + U[k, 1, 2, t] * y[k + 1, 2, c])
            v2 = v2 - (U[k, 2, 0, t] * y[k + 1, 0, c] + U[k, 2, 1, t] * y[k + 1, 1, c]
                       + U[k, 2, 2, t] * y[k + 1, 2, c])
        for i in range(3):
            x[k, i, c] = Si[k, i, 0] * v0 + Si[k, i, 1] * v1 + Si[k, i, 2] * v2
    for j in range(k - 1, -1, -1):
        for c in range(nr):
            for i in range(3):
                x[j, i, c] = y[j, i, c] - (Xc[j, i, 0] * x[j + 1, 0, c] + Xc[j, i, 1] * x[j + 1, 1, c]
                                           + Xc[j, i, 2] * x[j + 1, 2, c])
    for j in range(k + 1, nn):
        for c in range(nr):
            for i in range(3):
                x[j, i, c] = y[j, i, c] - (Xc[j, i, 0] * x[j - 1, 0, c] + Xc[j, i, 1] * x[j - 1, 1, c]
                                           + Xc[j, i, 2] * x[j - 1, 2, c])


@nb.njit(cache=True, error_model="numpy")
def block_solve_lines(D, U, B, k, refine, refine_tol):  # pragma: no cover - compiled
    """Twisted block factorisation and solve of every line, as ``block_solve_numpy``.

    Parameters
    ----------
    D : ndarray, complex, (n_nodes, 3, 3, n)
        Diagonal blocks (lines last).
    U : ndarray, complex, (max(n_nodes - 1, 1), 3, 3, n)
        Upper blocks ``U_j`` (node ``j`` to ``j + 1``; the lower block is the transpose).
    B : ndarray, complex, (n_nodes, 3, n_rhs, 1 or n)
        Right-hand sides (one for all lines, or per line).
    k : int
        Meeting node of the two sweeps.
    refine : int
        Steps of iterative refinement on the lines with pivot quality below ``refine_tol``.

    Returns
    -------
    X : ndarray, complex, (n_nodes, 3, n_rhs, n)
    qmin : ndarray (n,)
        Smallest pivot quality per line (non-finite -> 0).
    """
    nn = D.shape[0]
    n = D.shape[3]
    nr = B.shape[2]
    per_line = B.shape[3] > 1
    X = np.empty((nn, 3, nr, n), D.dtype)
    qmin = np.empty(n)
    Si = np.empty((nn, 3, 3), D.dtype)
    Xc = np.zeros((nn, 3, 3), D.dtype)
    S = np.empty((3, 3), D.dtype)
    b = np.empty((nn, 3, nr), D.dtype)
    y = np.empty((nn, 3, nr), D.dtype)
    x = np.empty((nn, 3, nr), D.dtype)
    r = np.empty((nn, 3, nr), D.dtype)
    dx = np.empty((nn, 3, nr), D.dtype)
    for t in range(n):
        tb = t if per_line else 0
        q = 1.0
        # left sweep: nodes 0 .. k-1
        for j in range(k):
            for i in range(3):
                for m in range(3):
                    s = D[j, i, m, t]
                    if j > 0:  # - U_{j-1}^T X_{j-1}
                        s = s - (U[j - 1, 0, i, t] * Xc[j - 1, 0, m] + U[j - 1, 1, i, t] * Xc[j - 1, 1, m]
                                 + U[j - 1, 2, i, t] * Xc[j - 1, 2, m])
                    S[i, m] = s
            q = _fmin(q, _inv3(S, Si[j]))
            for i in range(3):  # X_j = S_j^-1 U_j
                for m in range(3):
                    Xc[j, i, m] = Si[j, i, 0] * U[j, 0, m, t] + Si[j, i, 1] * U[j, 1, m, t] + Si[j, i, 2] * U[j, 2, m, t]
        # right sweep: nodes nn-1 .. k+1
        for j in range(nn - 1, k, -1):
            for i in range(3):
                for m in range(3):
                    s = D[j, i, m, t]
                    if j < nn - 1:  # - U_j X_{j+1}
                        s = s - (U[j, i, 0, t] * Xc[j + 1, 0, m] + U[j, i, 1, t] * Xc[j + 1, 1, m]
                                 + U[j, i, 2, t] * Xc[j + 1, 2, m])
                    S[i, m] = s
            q = _fmin(q, _inv3(S, Si[j]))
            for i in range(3):  # X_j = S_j^-1 U_{j-1}^T
                for m in range(3):
                    Xc[j, i, m] = (Si[j, i, 0] * U[j - 1, m, 0, t] + Si[j, i, 1] * U[j - 1, m, 1, t]
                                   + Si[j, i, 2] * U[j - 1, m, 2, t])
        # the meeting node
        for i in range(3):
            for m in range(3):
                s = D[k, i, m, t]
                if k > 0:
                    s = s - (U[k - 1, 0, i, t] * Xc[k - 1, 0, m] + U[k - 1, 1, i, t] * Xc[k - 1, 1, m]
                             + U[k - 1, 2, i, t] * Xc[k - 1, 2, m])
                if k < nn - 1:
                    s = s - (U[k, i, 0, t] * Xc[k + 1, 0, m] + U[k, i, 1, t] * Xc[k + 1, 1, m]
                             + U[k, i, 2, t] * Xc[k + 1, 2, m])
                S[i, m] = s
        q = _fmin(q, _inv3(S, Si[k]))
        if not np.isfinite(q):
            q = 0.0
        qmin[t] = q
        for j in range(nn):
            for i in range(3):
                for c in range(nr):
                    b[j, i, c] = B[j, i, c, tb]
        _apply(D, U, Si, Xc, b, y, x, nn, k, t, nr)
        if q < refine_tol:
            for _ in range(refine):
                # residual r = b - A x (A: D_j on the diagonal, U_j above, U_{j-1}^T below)
                for j in range(nn):
                    for c in range(nr):
                        for i in range(3):
                            s = D[j, i, 0, t] * x[j, 0, c] + D[j, i, 1, t] * x[j, 1, c] + D[j, i, 2, t] * x[j, 2, c]
                            if j < nn - 1:
                                s = s + (U[j, i, 0, t] * x[j + 1, 0, c] + U[j, i, 1, t] * x[j + 1, 1, c]
                                         + U[j, i, 2, t] * x[j + 1, 2, c])
                            if j > 0:
                                s = s + (U[j - 1, 0, i, t] * x[j - 1, 0, c] + U[j - 1, 1, i, t] * x[j - 1, 1, c]
                                         + U[j - 1, 2, i, t] * x[j - 1, 2, c])
                            r[j, i, c] = b[j, i, c] - s
                _apply(D, U, Si, Xc, r, y, dx, nn, k, t, nr)
                for j in range(nn):
                    for i in range(3):
                        for c in range(nr):
                            x[j, i, c] += dx[j, i, c]
        for j in range(nn):
            for i in range(3):
                for c in range(nr):
                    X[j, i, c, t] = x[j, i, c]
    return X, qmin
