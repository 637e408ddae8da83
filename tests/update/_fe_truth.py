"""Independent fine-mesh FE "truth" for the model-updating tests.

A separate implementation (not :mod:`ematk.beam.fe`) of the paper's FE model
(Eqs. 38-41: linear rod + cubic Hermite Euler beam, consistent mass) with
the two opposing inclined supports of Eqs. 31-34 at arbitrary nodes.  The
dynamic stiffness ``Z(omega) = K - omega^2 M`` is block-tridiagonal (3x3
blocks per node), so the direct solution is a block-Thomas elimination that
loops over *nodes* and is vectorised over all frequency lines at once: a
240-element model at 2000 lines takes a fraction of a second, with no modal
truncation and no rigid-body ill-conditioning.

Generating the test data with this model and updating with the exact
model (:mod:`ematk.beam`) avoids the inverse crime.
"""

from __future__ import annotations

import numpy as np

PSI = 6894.757293168361
INCH = 0.0254
# the paper's bar (NOTES.md): E = 30e6 psi, L = 36 in, 1 in x 2 in, bending through the 1 in side
E0 = 30e6 * PSI
RHO0 = 7850.0
L0 = 36 * INCH
A0 = 2 * INCH * INCH
I0 = 2 * INCH * INCH**3 / 12


def mesh(L, n_elements, points):
    """Nearly uniform mesh with nodes at every point in ``points`` [m]."""
    cuts = np.unique(np.concatenate([[0.0, L], np.asarray(points, float)]))
    seg = np.diff(cuts)
    counts = np.maximum(1, np.round(seg / L * n_elements).astype(int))
    return np.concatenate([np.linspace(a, b, c + 1)[:-1] for a, b, c in zip(cuts[:-1], cuts[1:], counts)] + [[L]])


def _element(E, rho, A, I, le):  # noqa: E741
    K = np.zeros((6, 6))
    M = np.zeros((6, 6))
    ax = [0, 3]
    bd = [1, 2, 4, 5]
    K[np.ix_(ax, ax)] = E * A / le * np.array([[1, -1], [-1, 1]])
    M[np.ix_(ax, ax)] = rho * A * le / 6 * np.array([[2, 1], [1, 2]])
    l = le
    K[np.ix_(bd, bd)] = E * I / l**3 * np.array(
        [[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
         [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]]
    )
    M[np.ix_(bd, bd)] = rho * A * l / 420 * np.array(
        [[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
         [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]]
    )
    return K, M


def support_matrix(kbar, R, theta_deg, gamma, E=E0, I=I0, L=L0):  # noqa: E741
    """Eqs. 31-33 on ``[u, w, dw/dx]`` with ``k_t = kbar EI / L^3`` [N/m]."""
    th = np.deg2rad(theta_deg)
    c, s = np.cos(th), np.sin(th)
    kt = kbar * E * I / L**3
    K = np.zeros((3, 3), complex)
    K[0, 0] = R * c * c + s * s
    K[1, 1] = R * s * s + c * c
    K[0, 1] = K[1, 0] = (R - 1) * s * c
    return K * kt * (1 + 1j * gamma)


def truth_accelerance(f, kbar, R, gamma, x_supports=(0.05, L0 - 0.05), x_force=0.0, x_response=(0.1,),
                      theta_deg=45.0, gamma2=None, n_elements=240, E=E0, rho=RHO0, L=L0, A=A0, I=I0,  # noqa: E741
                      point_mass=None):
    """Transverse accelerance ``(n_f, n_out, 1)`` [m/s^2/N] of the FE truth model.

    Support 1 at ``x_supports[0]`` with ``+theta``, support 2 with ``-theta``
    (the opposing pair of Eq. 34).  Transverse unit force at ``x_force`` [m].
    ``point_mass=(x, m)`` adds a mass ``m`` [kg] on the transverse DOF at ``x``.
    """
    f = np.asarray(f, float)
    xr = np.atleast_1d(np.asarray(x_response, float))
    x = mesh(L, n_elements, [*x_supports, x_force, *xr] + ([point_mass[0]] if point_mass else []))
    n = x.size
    le = np.diff(x)
    w2 = (2 * np.pi * f) ** 2
    nf = f.size
    D = np.zeros((nf, n, 3, 3), complex)  # diagonal blocks
    U = np.zeros((nf, n - 1, 3, 3), complex)  # upper blocks (i, i+1)
    for e in range(n - 1):  # loop over elements, vectorised over frequency
        K, M = _element(E, rho, A, I, le[e])
        Z = K[None] - w2[:, None, None] * M[None]
        D[:, e] += Z[:, :3, :3]
        D[:, e + 1] += Z[:, 3:, 3:]
        U[:, e] = Z[:, :3, 3:]
    g2 = gamma if gamma2 is None else gamma2
    for xs, th, g in ((x_supports[0], theta_deg, gamma), (x_supports[1], -theta_deg, g2)):
        i = int(np.argmin(np.abs(x - xs)))
        D[:, i] += support_matrix(kbar, R, th, g, E, I, L)[None]
    if point_mass is not None:
        D[:, int(np.argmin(np.abs(x - point_mass[0]))), 1, 1] -= w2 * point_mass[1]
    b = np.zeros((nf, n, 3), complex)
    b[:, int(np.argmin(np.abs(x - x_force))), 1] = 1.0
    # block Thomas: forward elimination over nodes
    Cp = np.zeros_like(U)
    dp = np.zeros_like(b)
    Mi = D[:, 0]
    for i in range(n):
        rhs = b[:, i] if i == 0 else b[:, i] - np.einsum("fab,fb->fa", np.swapaxes(U[:, i - 1], 1, 2), dp[:, i - 1])
        if i > 0:
            Mi = D[:, i] - np.swapaxes(U[:, i - 1], 1, 2) @ Cp[:, i - 1]
        dp[:, i] = np.linalg.solve(Mi, rhs[..., None])[..., 0]
        if i < n - 1:
            Cp[:, i] = np.linalg.solve(Mi, U[:, i])
    X = np.zeros_like(b)
    X[:, -1] = dp[:, -1]
    for i in range(n - 2, -1, -1):
        X[:, i] = dp[:, i] - np.einsum("fab,fb->fa", Cp[:, i], X[:, i + 1])
    idx = [int(np.argmin(np.abs(x - xx))) for xx in xr]
    H = X[:, idx, 1]  # receptance (n_f, n_out)
    return (-w2[:, None] * H)[:, :, None]


def dense_accelerance(f, kbar, R, gamma, x_supports=(0.05, L0 - 0.05), x_force=0.0, x_response=(0.1,),
                      theta_deg=45.0, n_elements=60):
    """Same model by a dense solve per line (slow; reference for the block solver)."""
    f = np.asarray(f, float)
    xr = np.atleast_1d(np.asarray(x_response, float))
    x = mesh(L0, n_elements, [*x_supports, x_force, *xr])
    n = x.size
    K = np.zeros((3 * n, 3 * n), complex)
    M = np.zeros((3 * n, 3 * n))
    for e in range(n - 1):
        Ke, Me = _element(E0, RHO0, A0, I0, x[e + 1] - x[e])
        sl = slice(3 * e, 3 * e + 6)
        K[sl, sl] += Ke
        M[sl, sl] += Me
    for xs, th in ((x_supports[0], theta_deg), (x_supports[1], -theta_deg)):
        i = int(np.argmin(np.abs(x - xs)))
        K[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] += support_matrix(kbar, R, th, gamma)
    F = np.zeros(3 * n)
    F[3 * int(np.argmin(np.abs(x - x_force))) + 1] = 1.0
    w2 = (2 * np.pi * f) ** 2
    X = np.linalg.solve(K[None] - w2[:, None, None] * M[None], np.broadcast_to(F, (f.size, 3 * n))[..., None])[..., 0]
    idx = [3 * int(np.argmin(np.abs(x - xx))) + 1 for xx in xr]
    return (-w2[:, None] * X[:, idx])[:, :, None]
