"""Batched block-tridiagonal solve of the nodal dynamic stiffness equations (lines last in memory).

The nodal matrix of a beam is block tridiagonal (3x3 blocks, one per node; members couple
neighbours only).  :func:`block_solve` eliminates node by node (block Thomas algorithm) on arrays
``(3, 3, n_f)`` with explicit 3x3 inverses: no per-line Python loop and no per-matrix LAPACK
overhead.  Block elimination does not pivot between nodes; a line whose pivot block is nearly
singular (``|det S| < 1e-8`` of the product of its row norms: a sub-structure resonance within
about 1e-8 of the line) is solved again by the pivoted dense solve (:func:`numpy.linalg.solve`).
Ideal constraints are eliminated per node by the orthogonal split ``Q = [T, C^T]`` of the node's
constraint rows.

:func:`block_solve` runs the compiled per-line kernel :func:`ematk.beam.dsm.fast.block_solve_lines`
(numba, imported at the first solve) unless ``_USE_KERNEL`` is False; :func:`block_solve_numpy`
is the numpy reference it is tested against (same formulas, to round-off).
"""

from __future__ import annotations

import functools

import numpy as np

_PIVOT_TOL = 1e-8
_REFINE_TOL = 1e-3

#: Solve in the compiled kernel of :mod:`.fast` (True) or in the numpy reference (False); read at
#: call time.
_USE_KERNEL = True


@functools.cache
def _kern():
    """The kernel module :mod:`.fast` (imports numba on the first call)."""
    from . import fast

    return fast


def _mm(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for stacks ``(i, j, n) x (j, k, n) -> (i, k, n)`` (lines last, contiguous)."""
    out = A[:, 0, None, :] * B[None, 0]
    for j in range(1, A.shape[1]):
        out += A[:, j, None, :] * B[None, j]
    return out


def _inv3(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of stacked 3x3 blocks ``(3, 3, n)`` and the pivot quality ``|det| / prod ||row||``."""
    a, b, c = S[0, 0], S[0, 1], S[0, 2]
    d, e, f = S[1, 0], S[1, 1], S[1, 2]
    g, h, i = S[2, 0], S[2, 1], S[2, 2]
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    det = a * A + b * B + c * C
    rn2 = (S.real**2 + S.imag**2).sum(axis=1)  # (3, n) squared row norms
    qual = np.sqrt((det.real**2 + det.imag**2) / np.maximum(rn2[0] * rn2[1] * rn2[2], 1e-300))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = 1.0 / det
        inv = np.array([
            [A, c * h - b * i, b * f - c * e],
            [B, a * i - c * g, c * d - a * f],
            [C, b * g - a * h, a * e - b * d],
        ]) * r
    return inv, qual


def _factor(diag: list, upper: list, k: int) -> tuple:
    """Twisted block factorisation: nodes ``0..k-1`` eliminated from the left, ``k+1..`` from the right."""
    nn = len(diag)
    n = diag[0].shape[-1]
    Si: list = [None] * nn
    X: list = [None] * nn
    qmin = np.ones(n)
    for j in range(k):
        S = diag[j] if j == 0 else diag[j] - _mm(np.swapaxes(upper[j - 1], 0, 1), X[j - 1])
        Si[j], q = _inv3(S)
        qmin = np.fmin(qmin, q)
        X[j] = _mm(Si[j], upper[j])  # couples to j + 1
    for j in range(nn - 1, k, -1):
        S = diag[j] if j == nn - 1 else diag[j] - _mm(upper[j], X[j + 1])
        Si[j], q = _inv3(S)
        qmin = np.fmin(qmin, q)
        X[j] = _mm(Si[j], np.swapaxes(upper[j - 1], 0, 1))  # couples to j - 1
    S = diag[k]
    if k > 0:
        S = S - _mm(np.swapaxes(upper[k - 1], 0, 1), X[k - 1])
    if k < nn - 1:
        S = S - _mm(upper[k], X[k + 1])
    Si[k], q = _inv3(S)
    qmin = np.fmin(qmin, q)
    qmin = np.where(np.isfinite(qmin), qmin, 0.0)
    return Si, X, ~(qmin > _PIVOT_TOL), qmin


def _apply(Si: list, X: list, upper: list, rhs: list, k: int) -> list:
    nn = len(Si)
    n = Si[0].shape[-1]
    y: list = [None] * nn

    def full(b):
        return np.broadcast_to(b, (3, b.shape[1], n))

    for j in range(k):
        b = rhs[j] if j == 0 else rhs[j] - _mm(np.swapaxes(upper[j - 1], 0, 1), y[j - 1])
        y[j] = _mm(Si[j], full(b))
    for j in range(nn - 1, k, -1):
        b = rhs[j] if j == nn - 1 else rhs[j] - _mm(upper[j], y[j + 1])
        y[j] = _mm(Si[j], full(b))
    b = full(rhs[k])
    if k > 0:
        b = b - _mm(np.swapaxes(upper[k - 1], 0, 1), y[k - 1])
    if k < nn - 1:
        b = b - _mm(upper[k], y[k + 1])
    x: list = [None] * nn
    x[k] = _mm(Si[k], b)
    for j in range(k - 1, -1, -1):
        x[j] = y[j] - _mm(X[j], x[j + 1])
    for j in range(k + 1, nn):
        x[j] = y[j] - _mm(X[j], x[j - 1])
    return x


def _matvec(diag: list, upper: list, x: list) -> list:
    nn = len(diag)
    out = []
    for j in range(nn):
        r = _mm(diag[j], x[j])
        if j < nn - 1:
            r = r + _mm(upper[j], x[j + 1])
        if j > 0:
            r = r + _mm(np.swapaxes(upper[j - 1], 0, 1), x[j - 1])
        out.append(r)
    return out


def block_solve(diag: list, upper: list, rhs: list, refine: int = 1, k: int | None = None) -> tuple[list, np.ndarray]:
    """:func:`block_solve_numpy` in the compiled kernel (``_USE_KERNEL``), same arguments and results."""
    if not _USE_KERNEL:
        return block_solve_numpy(diag, upper, rhs, refine, k)
    n = diag[0].shape[-1]
    U = np.stack(upper) if upper else np.zeros((1, 3, 3, n), complex)
    nb = max(b.shape[-1] for b in rhs)
    nr = rhs[0].shape[1]
    B = np.stack([np.broadcast_to(b, (3, nr, nb)) for b in rhs])
    X, bad = block_solve_arrays(np.stack(diag), U, B, refine, k)
    return list(X), bad


def block_solve_arrays(D: np.ndarray, U: np.ndarray, B: np.ndarray, refine: int = 1,
                       k: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`block_solve` on stacked arrays, in the compiled kernel.

    Parameters
    ----------
    D : ndarray (n_nodes, 3, 3, n)
        Diagonal blocks.
    U : ndarray (n_nodes - 1, 3, 3, n)
        Upper blocks (any first size >= 1 for a single node).
    B : ndarray (n_nodes, 3, k, 1 or n)
        Right-hand sides.

    Returns
    -------
    X : ndarray (n_nodes, 3, k, n)
    bad : ndarray of bool (n,)
    """
    if k is None:
        k = D.shape[0] // 2
    n = D.shape[-1]
    if U.shape[0] == 0:
        U = np.zeros((1, 3, 3, n), complex)
    D = np.ascontiguousarray(D, dtype=complex)
    U = np.ascontiguousarray(U, dtype=complex)
    B = np.ascontiguousarray(B, dtype=complex)
    X, qmin = _kern().block_solve_lines(D, U, B, int(k), int(refine), _REFINE_TOL)
    return X, ~(qmin > _PIVOT_TOL)


def block_solve_numpy(diag: list, upper: list, rhs: list, refine: int = 1,
                      k: int | None = None) -> tuple[list, np.ndarray]:
    """Solve the block-tridiagonal system with symmetric off-diagonal coupling ``L_{j+1} = U_j^T``.

    Parameters
    ----------
    diag : list of ndarray (3, 3, n)
        Diagonal blocks per node.
    upper : list of ndarray (3, 3, n)
        ``U_j`` coupling node ``j`` to ``j + 1`` (the lower block is its transpose).
    rhs : list of ndarray (3, k, n) or (3, k, 1)
        Right-hand sides per node.
    k : int, optional
        The node where the two elimination sweeps meet (twisted factorisation; default the middle).
        Choose one between long segments: the last pivot is the condensed stiffness of the whole
        system there, which near a resonance is small and carries the rounding of its neighbours'
        stiffness (``~ 1/l^3`` for a short member).
    refine : int
        Steps of iterative refinement (residual in the unfactored blocks, correction with the same
        factors): block elimination without pivoting loses ``1/|pivot quality|`` digits at a
        lightly damped resonance; one step restores the accuracy of a pivoted solve (measured:
        3e-8 -> 1e-11 at the peaks of the paper beam).

    Returns
    -------
    x : list of ndarray (3, k, n)
        Solution per node.
    bad : ndarray of bool (n,)
        Lines whose pivot blocks were nearly singular (to be re-solved with pivoting).
    """
    if k is None:
        k = len(diag) // 2
    n = diag[0].shape[-1]
    rhs = [np.ascontiguousarray(np.broadcast_to(b, (3, b.shape[1], n))) for b in rhs]
    Si, X, bad, qmin = _factor(diag, upper, k)
    x = _apply(Si, X, upper, rhs, k)
    # refine the lines with a poor pivot only (a lightly damped resonance within ~1e-4)
    sel = np.flatnonzero(qmin < _REFINE_TOL)
    if sel.size and refine:
        d_s = [a[..., sel] for a in diag]
        u_s = [a[..., sel] for a in upper]
        Si_s = [a[..., sel] for a in Si]
        X_s = [None if a is None else a[..., sel] for a in X]
        x_s = [a[..., sel] for a in x]
        b_s = [a[..., sel] for a in rhs]
        for _ in range(int(refine)):
            Ax = _matvec(d_s, u_s, x_s)
            r = [b - a for b, a in zip(b_s, Ax)]
            dx = _apply(Si_s, X_s, u_s, r, k)
            x_s = [a + d for a, d in zip(x_s, dx)]
        for a, v in zip(x, x_s):
            a[..., sel] = v
    return x, bad
