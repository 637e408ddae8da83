"""Compiled (numba) kernel of the batched block-tridiagonal solve of :mod:`.solve`.

:func:`ematk.beam.dsm.solve.block_solve_numpy` (the numpy reference) works on stacks
``(3, 3, n_f)`` of blocks: every 3x3 product of the twisted block factorisation is one numpy
expression over all lines, so a beam with a handful of nodes costs some hundred small array
operations per solve, whose per-call overheads dominate (measured on the Fig. 4 isolator beam,
7 nodes, 6 load cases, 100 lines: 3.8 ms a solve).  :func:`block_solve_lines` does the same
elimination per line in one compiled loop: the same formulas in the same order (the 3x3
cofactor inverse and pivot quality of ``_inv3``, the twisted factorisation, the solve and one
step of iterative refinement on the lines of poor pivot quality), so it agrees with the
reference to round-off (``tests/beam/test_dsm_fast.py``).  The forward sweeps start at each
load case's first loaded node (the terms before it are exact zeros; the Fig. 4 loads sit at 5 of
7 nodes).

:func:`nodal_solve_lines` is the receptance path of :mod:`.nodal` in one loop over the lines:
the member matrices that are not cached (:func:`ematk.beam.dsm.eigkernels._member6`, the
compiled :mod:`.member`), the assembly of the nodal blocks with the support matrices and the
constraint frames, and the same per-line solve (``_line_solve``), lines first.  It replaces
``nodal.block_arrays`` (numpy: zeros, moveaxis, stacking of the members) and the numpy member
matrices of a moved support: measured on the Fig. 4 isolator beam (464 lines, 6 loads, the two
members of a moved support computed) 1.4 ms against 2.9 ms for the numpy members (1.1 ms),
``block_arrays`` (0.6 ms) and ``block_solve_lines`` (1.1 ms); with every member cached 0.9 ms.

Compiled on first use and cached on disk (numba ``cache=True``); nothing is compiled at import,
and :mod:`.solve` imports this module (and numba) only at the first solve.  Numba keys the cache
on this file's content: the member code of :mod:`.eigkernels` compiled into
:func:`nodal_solve_lines` is refreshed only when this file changes or its cache is cleared.
Cold compilation (empty cache): about 20 s for :func:`nodal_solve_lines`, 15 s for
:func:`block_solve_lines` (shared ``_line_solve``); loading the cached kernel at a process's first
solve: about 0.3-0.4 s including numba's start-up.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .eigkernels import _member6

__all__ = ["block_solve_lines", "nodal_solve_lines"]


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
def _load_range(b, nn, k, lo, hi):  # pragma: no cover - compiled
    """Per column of ``b`` (nn, 3, nr): the first node ``lo`` < k and the last ``hi`` > k with a load
    (``k`` if none): the sweeps' intermediate results before them are exactly zero."""
    for c in range(b.shape[2]):
        lo[c] = k
        for j in range(k):
            if b[j, 0, c] != 0 or b[j, 1, c] != 0 or b[j, 2, c] != 0:
                lo[c] = j
                break
        hi[c] = k
        for j in range(nn - 1, k, -1):
            if b[j, 0, c] != 0 or b[j, 1, c] != 0 or b[j, 2, c] != 0:
                hi[c] = j
                break


@nb.njit(cache=True, inline="always", error_model="numpy")
def _utx(U, j, X, jx, i, m, bu):  # pragma: no cover - compiled
    """``(U_j^T X_jx)[i, m]``.  ``bu``: ``U_j`` couples ``u`` to ``u`` and ``(w, psi)`` to ``(w, psi)``
    only (a member's coupling block): its zero terms are left out (the same sum: they are exact zeros)."""
    if bu:
        if i == 0:
            return U[j, 0, 0] * X[jx, 0, m]
        return U[j, 1, i] * X[jx, 1, m] + U[j, 2, i] * X[jx, 2, m]
    return U[j, 0, i] * X[jx, 0, m] + U[j, 1, i] * X[jx, 1, m] + U[j, 2, i] * X[jx, 2, m]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _ux(U, j, X, jx, i, m, bu):  # pragma: no cover - compiled
    """``(U_j X_jx)[i, m]`` (``bu``: as :func:`_utx`)."""
    if bu:
        if i == 0:
            return U[j, 0, 0] * X[jx, 0, m]
        return U[j, i, 1] * X[jx, 1, m] + U[j, i, 2] * X[jx, 2, m]
    return U[j, i, 0] * X[jx, 0, m] + U[j, i, 1] * X[jx, 1, m] + U[j, i, 2] * X[jx, 2, m]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _su(Si, j, U, ju, i, m, bu):  # pragma: no cover - compiled
    """``(Si_j U_ju)[i, m]`` (``bu``: as :func:`_utx`)."""
    if bu:
        if m == 0:
            return Si[j, i, 0] * U[ju, 0, 0]
        return Si[j, i, 1] * U[ju, 1, m] + Si[j, i, 2] * U[ju, 2, m]
    return Si[j, i, 0] * U[ju, 0, m] + Si[j, i, 1] * U[ju, 1, m] + Si[j, i, 2] * U[ju, 2, m]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _sut(Si, j, U, ju, i, m, bu):  # pragma: no cover - compiled
    """``(Si_j U_ju^T)[i, m]`` (``bu``: as :func:`_utx`)."""
    if bu:
        if m == 0:
            return Si[j, i, 0] * U[ju, 0, 0]
        return Si[j, i, 1] * U[ju, m, 1] + Si[j, i, 2] * U[ju, m, 2]
    return Si[j, i, 0] * U[ju, m, 0] + Si[j, i, 1] * U[ju, m, 1] + Si[j, i, 2] * U[ju, m, 2]


@nb.njit(cache=True, error_model="numpy")
def _apply(U, Si, Xc, b, y, x, nn, k, nr, lo, hi, bu):  # pragma: no cover - compiled
    """Solve with the factors of one line (``Si``, ``Xc``) for ``b`` (nn, 3, nr) into ``x``.

    Column ``c`` has no load before node ``lo[c]`` (left sweep) and after ``hi[c]`` (right sweep):
    the forward sweeps start there (the skipped terms are exact zeros).  ``bu``: see :func:`_utx`.
    """
    for j in range(k):
        for c in range(nr):
            if j < lo[c]:
                y[j, 0, c] = 0.0
                y[j, 1, c] = 0.0
                y[j, 2, c] = 0.0
                continue
            v0, v1, v2 = b[j, 0, c], b[j, 1, c], b[j, 2, c]
            if j > lo[c]:  # b - U_{j-1}^T y_{j-1}
                v0 = v0 - _utx(U, j - 1, y, j - 1, 0, c, bu)
                v1 = v1 - _utx(U, j - 1, y, j - 1, 1, c, bu)
                v2 = v2 - _utx(U, j - 1, y, j - 1, 2, c, bu)
            for i in range(3):
                y[j, i, c] = Si[j, i, 0] * v0 + Si[j, i, 1] * v1 + Si[j, i, 2] * v2
    for j in range(nn - 1, k, -1):
        for c in range(nr):
            if j > hi[c]:
                y[j, 0, c] = 0.0
                y[j, 1, c] = 0.0
                y[j, 2, c] = 0.0
                continue
            v0, v1, v2 = b[j, 0, c], b[j, 1, c], b[j, 2, c]
            if j < hi[c]:  # b - U_j y_{j+1}
                v0 = v0 - _ux(U, j, y, j + 1, 0, c, bu)
                v1 = v1 - _ux(U, j, y, j + 1, 1, c, bu)
                v2 = v2 - _ux(U, j, y, j + 1, 2, c, bu)
            for i in range(3):
                y[j, i, c] = Si[j, i, 0] * v0 + Si[j, i, 1] * v1 + Si[j, i, 2] * v2
    for c in range(nr):
        v0, v1, v2 = b[k, 0, c], b[k, 1, c], b[k, 2, c]
        if k > 0 and lo[c] < k:
            v0 = v0 - _utx(U, k - 1, y, k - 1, 0, c, bu)
            v1 = v1 - _utx(U, k - 1, y, k - 1, 1, c, bu)
            v2 = v2 - _utx(U, k - 1, y, k - 1, 2, c, bu)
        if k < nn - 1 and hi[c] > k:
            v0 = v0 - _ux(U, k, y, k + 1, 0, c, bu)
            v1 = v1 - _ux(U, k, y, k + 1, 1, c, bu)
            v2 = v2 - _ux(U, k, y, k + 1, 2, c, bu)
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
def _line_solve(D, U, b, nn, k, refine, refine_tol, Si, Xc, S, y, x, r, dx, lo, hi, lo0, hi0,
                bu):  # pragma: no cover - compiled
    """Twisted block factorisation and solve of one line: ``D`` (nn, 3, 3), ``U`` (>= nn - 1, 3, 3),
    ``b`` (nn, 3, nr) -> ``x``; returns the smallest pivot quality (non-finite -> 0).

    ``lo``, ``hi``: the load range of ``b`` (:func:`_load_range`); ``lo0 = 0``, ``hi0 = nn - 1``
    (per column) for the residual of the refinement.  ``bu``: every ``U_j`` has the zero pattern
    of a member's coupling block (:func:`_utx`; no constraint frames).
    """
    nr = b.shape[2]
    q = 1.0
    # left sweep: nodes 0 .. k-1
    for j in range(k):
        for i in range(3):
            for m in range(3):
                s = D[j, i, m]
                if j > 0:  # - U_{j-1}^T X_{j-1}
                    s = s - _utx(U, j - 1, Xc, j - 1, i, m, bu)
                S[i, m] = s
        q = _fmin(q, _inv3(S, Si[j]))
        for i in range(3):  # X_j = S_j^-1 U_j
            for m in range(3):
                Xc[j, i, m] = _su(Si, j, U, j, i, m, bu)
    # right sweep: nodes nn-1 .. k+1
    for j in range(nn - 1, k, -1):
        for i in range(3):
            for m in range(3):
                s = D[j, i, m]
                if j < nn - 1:  # - U_j X_{j+1}
                    s = s - _ux(U, j, Xc, j + 1, i, m, bu)
                S[i, m] = s
        q = _fmin(q, _inv3(S, Si[j]))
        for i in range(3):  # X_j = S_j^-1 U_{j-1}^T
            for m in range(3):
                Xc[j, i, m] = _sut(Si, j, U, j - 1, i, m, bu)
    # the meeting node
    for i in range(3):
        for m in range(3):
            s = D[k, i, m]
            if k > 0:
                s = s - _utx(U, k - 1, Xc, k - 1, i, m, bu)
            if k < nn - 1:
                s = s - _ux(U, k, Xc, k + 1, i, m, bu)
            S[i, m] = s
    q = _fmin(q, _inv3(S, Si[k]))
    if not np.isfinite(q):
        q = 0.0
    _apply(U, Si, Xc, b, y, x, nn, k, nr, lo, hi, bu)
    if q < refine_tol:
        for _ in range(refine):
            # residual r = b - A x (A: D_j on the diagonal, U_j above, U_{j-1}^T below)
            for j in range(nn):
                for c in range(nr):
                    for i in range(3):
                        s = D[j, i, 0] * x[j, 0, c] + D[j, i, 1] * x[j, 1, c] + D[j, i, 2] * x[j, 2, c]
                        if j < nn - 1:
                            s = s + _ux(U, j, x, j + 1, i, c, bu)
                        if j > 0:
                            s = s + _utx(U, j - 1, x, j - 1, i, c, bu)
                        r[j, i, c] = b[j, i, c] - s
            _apply(U, Si, Xc, r, y, dx, nn, k, nr, lo0, hi0, bu)
            for j in range(nn):
                for i in range(3):
                    for c in range(nr):
                        x[j, i, c] += dx[j, i, c]
    return q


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
    nu = U.shape[0]
    n = D.shape[3]
    nr = B.shape[2]
    per_line = B.shape[3] > 1
    X = np.empty((nn, 3, nr, n), D.dtype)
    qmin = np.empty(n)
    Dl = np.empty((nn, 3, 3), D.dtype)
    Ul = np.empty((nu, 3, 3), D.dtype)
    Si = np.empty((nn, 3, 3), D.dtype)
    Xc = np.zeros((nn, 3, 3), D.dtype)
    S = np.empty((3, 3), D.dtype)
    b = np.empty((nn, 3, nr), D.dtype)
    y = np.empty((nn, 3, nr), D.dtype)
    x = np.empty((nn, 3, nr), D.dtype)
    r = np.empty((nn, 3, nr), D.dtype)
    dx = np.empty((nn, 3, nr), D.dtype)
    lo = np.zeros(nr, np.int64)
    hi = np.zeros(nr, np.int64)
    lo0 = np.zeros(nr, np.int64)
    hi0 = np.full(nr, nn - 1, np.int64)
    for t in range(n):
        tb = t if per_line else 0
        for j in range(nn):
            for i in range(3):
                for m in range(3):
                    Dl[j, i, m] = D[j, i, m, t]
        for j in range(nu):
            for i in range(3):
                for m in range(3):
                    Ul[j, i, m] = U[j, i, m, t]
        for j in range(nn):
            for i in range(3):
                for c in range(nr):
                    b[j, i, c] = B[j, i, c, tb]
        if t == 0 or per_line:
            _load_range(b, nn, k, lo, hi)
        qmin[t] = _line_solve(Dl, Ul, b, nn, k, refine, refine_tol, Si, Xc, S, y, x, r, dx, lo, hi, lo0, hi0, False)
        for j in range(nn):
            for i in range(3):
                for c in range(nr):
                    X[j, i, c, t] = x[j, i, c]
    return X, qmin


@nb.njit(cache=True, error_model="numpy")
def nodal_solve_lines(Me, todo, sh, ell, f_seg, rho_seg, alpha, Kc, Kv, vnode, Q, mq, B, k, refine,
                      refine_tol):  # pragma: no cover - compiled
    """Member matrices, assembly and block solve of the nodal equations of a beam, per line.

    The path of ``nodal.block_arrays`` + ``solve.block_solve_arrays`` in one loop over the lines
    (lines first: every line's data contiguous), the same formulas: members ``s`` with ``todo[s]``
    are computed (:func:`ematk.beam.dsm.eigkernels._member6`) into ``Me[s]`` first, the others
    are read from it; the diagonal blocks sum the member end blocks, the constant supports ``Kc``
    and the frequency-dependent ones ``Kv[v]`` at nodes ``vnode[v]``; constrained nodes
    (``mq[j] > 0``) are rotated into their frames ``Q[j]`` with identity rows and columns on the
    ``mq[j]`` constrained coordinates; the solution is rotated back.

    Parameters
    ----------
    Me : ndarray, complex, (n_seg, n, 6, 6)
        Scaled member matrices on ``[u1, w1, psi1, u2, w2, psi2]`` (rows ``todo``: output).
    todo : ndarray of bool (n_seg,)
    sh : ndarray, complex (n,)
        ``rho A omega^2 L^4 / EI``.
    ell, f_seg, rho_seg : ndarray (n_seg,)
        Scaled member lengths, shear flexibilities, rotary ratios.
    alpha : float
        ``A L^2 / I``.
    Kc : ndarray, complex, (n_nodes, 3, 3)
        Scaled constant support matrices.
    Kv : ndarray, complex, (n_var, n, 3, 3)
        Scaled frequency-dependent support matrices at nodes ``vnode`` (n_var,).
    Q : ndarray, float, (n_nodes, 3, 3)
        Constraint frames (any where ``mq == 0``).
    mq : ndarray of int (n_nodes,)
        Constrained coordinates per node.
    B : ndarray, complex, (n_nodes, 3, n_rhs)
        Right-hand sides in the constraint frames.

    Returns
    -------
    X : ndarray, complex, (n, n_nodes, 3, n_rhs)
        Nodal solution (global coordinates).
    qmin : ndarray (n,)
        Smallest pivot quality per line (non-finite -> 0).
    """
    ns = ell.size
    n = sh.size
    nn = Kc.shape[0]
    nr = B.shape[2]
    nv = vnode.size
    nu = max(ns, 1)
    X = np.empty((n, nn, 3, nr), np.complex128)
    qmin = np.empty(n)
    Dl = np.empty((nn, 3, 3), np.complex128)
    Ul = np.zeros((nu, 3, 3), np.complex128)
    T = np.empty((3, 3), np.complex128)
    Db = np.zeros((4, 4), np.complex128)
    Si = np.empty((nn, 3, 3), np.complex128)
    Xc = np.zeros((nn, 3, 3), np.complex128)
    S = np.empty((3, 3), np.complex128)
    y = np.empty((nn, 3, nr), np.complex128)
    x = np.empty((nn, 3, nr), np.complex128)
    r = np.empty((nn, 3, nr), np.complex128)
    dx = np.empty((nn, 3, nr), np.complex128)
    lo = np.zeros(nr, np.int64)
    hi = np.zeros(nr, np.int64)
    _load_range(B, nn, k, lo, hi)
    lo0 = np.zeros(nr, np.int64)
    hi0 = np.full(nr, nn - 1, np.int64)
    nzk = np.zeros(nn, np.bool_)  # nodes with a constant support
    for j in range(nn):
        for i in range(3):
            for m in range(3):
                if Kc[j, i, m] != 0:
                    nzk[j] = True
    kcn = np.flatnonzero(nzk)
    anyq = False
    for j in range(nn):
        if mq[j] > 0:
            anyq = True
    for t in range(n):
        for s in range(ns):
            if todo[s]:
                _member6(sh[t], ell[s], f_seg[s], rho_seg[s], alpha, Me[s, t], Db)
        # diagonal: member ends (j - 1 ends at j, then j starts at j), supports; upper blocks
        for i in range(3):
            for m in range(3):
                Dl[0, i, m] = 0.0
        for s in range(ns):
            M = Me[s, t]
            for i in range(3):
                for m in range(3):
                    Dl[s + 1, i, m] = M[3 + i, 3 + m]
                    Ul[s, i, m] = M[i, 3 + m]
        for s in range(ns):
            M = Me[s, t]
            for i in range(3):
                for m in range(3):
                    Dl[s, i, m] += M[i, m]
        for j in kcn:  # nodes with a constant support
            for i in range(3):
                for m in range(3):
                    Dl[j, i, m] += Kc[j, i, m]
        for v in range(nv):
            j = vnode[v]
            for i in range(3):
                for m in range(3):
                    Dl[j, i, m] += Kv[v, t, i, m]
        if anyq:
            for j in range(nn):
                c0 = 3 - mq[j]
                if mq[j] == 0:
                    continue
                # D_j <- Q^T D_j Q, identity on the constrained coordinates
                for i in range(3):
                    for m in range(3):
                        T[i, m] = Dl[j, i, 0] * Q[j, 0, m] + Dl[j, i, 1] * Q[j, 1, m] + Dl[j, i, 2] * Q[j, 2, m]
                for i in range(3):
                    for m in range(3):
                        if i >= c0 or m >= c0:
                            Dl[j, i, m] = 1.0 if i == m else 0.0
                        else:
                            Dl[j, i, m] = Q[j, 0, i] * T[0, m] + Q[j, 1, i] * T[1, m] + Q[j, 2, i] * T[2, m]
                if j < ns:  # U_j <- Q_j^T U_j, constrained rows zero
                    for m in range(3):
                        a0, a1, a2 = Ul[j, 0, m], Ul[j, 1, m], Ul[j, 2, m]
                        for i in range(3):
                            Ul[j, i, m] = 0.0 if i >= c0 else Q[j, 0, i] * a0 + Q[j, 1, i] * a1 + Q[j, 2, i] * a2
                if j > 0:  # U_{j-1} <- U_{j-1} Q_j, constrained columns zero
                    for i in range(3):
                        a0, a1, a2 = Ul[j - 1, i, 0], Ul[j - 1, i, 1], Ul[j - 1, i, 2]
                        for m in range(3):
                            Ul[j - 1, i, m] = 0.0 if m >= c0 else a0 * Q[j, 0, m] + a1 * Q[j, 1, m] + a2 * Q[j, 2, m]
        qmin[t] = _line_solve(Dl, Ul, B, nn, k, refine, refine_tol, Si, Xc, S, y, x, r, dx, lo, hi, lo0, hi0,
                              not anyq)
        for j in range(nn):
            if mq[j] > 0:
                for c in range(nr):
                    a0, a1, a2 = x[j, 0, c], x[j, 1, c], x[j, 2, c]
                    for i in range(3):
                        X[t, j, i, c] = Q[j, i, 0] * a0 + Q[j, i, 1] * a1 + Q[j, i, 2] * a2
            else:
                for i in range(3):
                    for c in range(nr):
                        X[t, j, i, c] = x[j, i, c]
    return X, qmin
