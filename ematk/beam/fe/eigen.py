"""Complex eigen-solution of ``(K - lambda^2 M) phi = 0`` with the plain-transpose normalisation.

Used by the FE model and by the rigid-bar model: right (and, for a
non-symmetric ``K``, left) eigenvectors with ``psi^T M phi = I``, Gram-Schmidt
in the bilinear form within repeated eigenvalues.
"""

from __future__ import annotations

import numpy as np

from ...errors import ModelError


def complex_modes(
    K: np.ndarray, M: np.ndarray, symmetric: bool | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All complex eigenpairs of ``K phi = lambda^2 M phi`` (M real SPD).

    The pencil is reduced to standard form with the Cholesky factor of the
    (well-conditioned) mass matrix, ``A = L^-1 K L^-T``, so no inverse of the
    possibly singular stiffness (free beam, rigid-body limit) is formed and
    the eigenvalues carry an absolute error of about ``eps * ||A||``.

    Parameters
    ----------
    K : ndarray, shape (N, N)
        Complex stiffness [N/m].
    M : ndarray, shape (N, N)
        Real symmetric positive-definite mass [kg].
    symmetric : bool, optional
        Whether ``K`` is (complex) symmetric; detected when None.

    Returns
    -------
    lambda2 : ndarray, shape (N,)
        Eigenvalues ``lambda^2`` [rad^2/s^2], sorted by ``Re``.
    phi : ndarray, shape (N, N)
        Right eigenvectors (columns), ``phi^T M phi = I`` (plain transpose).
    psi : ndarray, shape (N, N)
        Left eigenvectors with ``psi^T M phi = I`` (equal to ``phi`` for
        symmetric K).
    """
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    K = np.asarray(K, dtype=complex)
    if symmetric is None:
        symmetric = bool(np.allclose(K, K.T, rtol=1e-12, atol=1e-14 * np.abs(K).max()))
    Lc = np.linalg.cholesky(M)
    X = sla.solve_triangular(Lc, K, lower=True)
    A = sla.solve_triangular(Lc, X.T, lower=True).T  # L^-1 K L^-T
    if symmetric:
        A = 0.5 * (A + A.T)
        lam2, Y = np.linalg.eig(A)
        order = np.argsort(lam2.real, kind="stable")
        lam2, Y = lam2[order], Y[:, order]
        Y = _orthonormalise_complex_symmetric(A, lam2, Y)
        phi = sla.solve_triangular(Lc.T, Y, lower=False)
        return lam2, phi, phi
    lam2, Yl, Yr = sla.eig(A, left=True, right=True)
    order = np.argsort(lam2.real, kind="stable")
    lam2, Yl, Yr = lam2[order], Yl[:, order], Yr[:, order]
    Zl = Yl.conj()  # scipy's left vectors satisfy vl^H A = lam vl^H; use plain-transpose form
    d = np.sum(Zl * Yr, axis=0)
    if np.any(np.abs(d) < 1e-300):
        raise ModelError("defective eigenproblem: a left/right eigenvector pair is orthogonal")
    s = np.sqrt(d)
    Yr = Yr / s
    Zl = Zl / s
    phi = sla.solve_triangular(Lc.T, Yr, lower=False)
    psi = sla.solve_triangular(Lc.T, Zl, lower=False)
    return lam2, phi, psi


def _orthonormalise_complex_symmetric(A: np.ndarray, lam2: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Normalise eigenvectors of a complex-symmetric matrix to ``y^T y = 1``.

    Groups of (numerically) repeated eigenvalues, e.g. rigid-body zeros, get
    a plain-transpose orthonormal basis of their invariant subspace (Takagi-like
    Gram-Schmidt with the bilinear form), so the modal sum stays exact.
    """
    n = lam2.size
    scale = max(np.abs(lam2).max(), 1e-300)
    floor = 1e3 * np.finfo(float).eps * scale  # round-off level of the eigenvalues (rigid zeros)
    Y = Y.copy()
    i = 0
    while i < n:
        j = i + 1
        while j < n and abs(lam2[j] - lam2[i]) < max(1e-9 * abs(lam2[i]), floor):
            j += 1
        if j - i > 1:
            B = Y[:, i:j]
            # the subspace of a cluster of a complex-symmetric matrix can be made real-ish;
            # orthonormalise with the bilinear form via eigen-decomposition of the Gram matrix
            G = B.T @ B
            w, V = np.linalg.eig(G)
            B = B @ V / np.sqrt(w)
            Y[:, i:j] = B
        else:
            y = Y[:, i]
            Y[:, i] = y / np.sqrt(y @ y)
        i = j
    return Y
