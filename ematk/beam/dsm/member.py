"""Exact dynamic stiffness of a uniform beam member (Euler, Timoshenko, shear-only, rotary-only) and bar.

Non-dimensional, per member of length ``l`` (``xi = x / l``): with ``F = 1/(kappa G A)``
(0 without shear) and ``J = rho I`` (0 without rotary inertia) the first-order system on
``y = [w/l, psi, V l^2/EI, M l/EI]`` (``V = kappa G A (w' - psi)``, ``M = EI psi'``) is
``y' = A y`` with::

    A = [[0, 1, f, 0], [0, 0, 0, 1], [-Om, 0, 0, 0], [0, -r, -1, 0]],
    Om = rho A omega^2 l^4 / EI,  f = F EI / l^2,  r = (J / (rho A l^2)) Om,

whose characteristic polynomial is the biquadratic ``s^2 + p s + q`` in ``s = beta^2``,
``p = f Om + r``, ``q = Om (r f - 1)`` (Euler: ``beta^4 = Om``).  The member's 4x4 dynamic
stiffness on ``[w1, psi1, w2, psi2]`` (nodal forces conjugate to the nodal displacements:
``[-V(0), -M(0), V(l), M(l)]``) is computed in one of two stable forms:

* ``max |beta| <= _SERIES_MAX`` (low frequency, short members, ``omega = 0``): the transfer
  matrix ``exp(A) = sum_k phi_k(1) A^k`` with the Cayley-Hamilton functions ``phi_k`` (entire in
  ``p, q``) from their Taylor series; ``D`` from its 2x2 blocks.  At ``omega = 0`` this is the
  exact static stiffness (that of the IIE element, :mod:`ematk.beam.timoshenko_fe`).
* otherwise: the symmetric and antisymmetric motions about the member's midpoint, each a 2x2
  problem in the bounded functions ``t(s) = tanh(sqrt(s)/2)/sqrt(s)`` (the decaying-exponential
  basis normalised at the ends; no growth with ``|beta| l``).

The entries have poles at the clamped-clamped natural frequencies of the member (a property of
every dynamic stiffness method; the assembled solution stays finite).
"""

from __future__ import annotations

import numpy as np

_SERIES_MAX = 0.3  # max |beta l| for the transfer-matrix series (the symmetric form holds 1e-14 above 0.2)
_N_TERMS = 16  # Taylor terms: 0.3^16 / 16! ~ 2e-22


def _roots(p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roots ``s1, s2`` of ``s^2 + p s + q`` without cancellation (``s1`` the larger)."""
    d = np.sqrt(p * p - 4.0 * q)
    flip = np.abs(-p - d) < np.abs(-p + d)
    d = np.where(flip, -d, d)
    s1 = 0.5 * (-p - d)
    with np.errstate(divide="ignore", invalid="ignore"):
        s2 = np.where(s1 != 0, q / np.where(s1 != 0, s1, 1.0), 0.0)
    return s1, s2


def _t(s: np.ndarray) -> np.ndarray:
    """``tanh(sqrt(s)/2) / sqrt(s)`` (entire in ``s`` up to its poles), stable at every ``s``.

    With the principal root ``b = sqrt(s)`` (``Re b >= 0``): ``tanh(b/2) = -expm1(-b) / (2 + expm1(-b))``
    (no overflow, no cancellation at small ``b``).
    """
    b = np.sqrt(s)
    e = np.expm1(-b)
    tiny = np.abs(b) < 1e-8
    with np.errstate(divide="ignore", invalid="ignore"):
        out = -e / ((2.0 + e) * b)
    if tiny.any():
        out[tiny] = 0.5 - s[tiny] / 24.0
    return out


def _inv2(M: np.ndarray) -> np.ndarray:
    a, b, c, d = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
    det = a * d - b * c
    out = np.empty_like(M)
    out[..., 0, 0] = d / det
    out[..., 0, 1] = -b / det
    out[..., 1, 0] = -c / det
    out[..., 1, 1] = a / det
    return out


def _series(Om: np.ndarray, f: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Member stiffness (4, 4, n) from the transfer-matrix series (small ``|beta|``)."""
    n = Om.shape[0]
    p = f * Om + r
    q = Om * (r * f - 1.0)
    # phi_k(1) = sum_n a_n / n!, a_{n+4} = -p a_{n+2} - q a_n, a_j = delta_jk (j < 4): all k at once
    a = [np.zeros((4, n), complex) for _ in range(4)]
    for k in range(4):
        a[k][k] = 1.0
    phi = np.zeros((4, n), complex)
    fact = 1.0
    for m in range(_N_TERMS):
        if m > 0:
            fact *= m
        if m >= 4:
            a.append(-p * a[m - 2] - q * a[m - 4])
        phi += a[m] / fact
    f0, f1, f2, f3 = phi
    fO = f * Om
    # T = exp(A) = f0 I + f1 A + f2 A^2 + f3 A^3, written out (A is sparse)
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
    # D = [[X T11, -X], [T21 - T22 X T11, T22 X]] with 2x2 blocks, X = inv(T12)
    det = T02 * T13 - T03 * T12
    X00, X01, X10, X11 = T13 / det, -T03 / det, -T12 / det, T02 / det
    a00 = X00 * T00 + X01 * T10  # X T11
    a01 = X00 * T01 + X01 * T11
    a10 = X10 * T00 + X11 * T10
    a11 = X10 * T01 + X11 * T11
    b00 = T22 * X00 + T23 * X10  # T22 X
    b01 = T22 * X01 + T23 * X11
    b10 = T32 * X00 + T33 * X10
    b11 = T32 * X01 + T33 * X11
    D = np.empty((4, 4, n), complex)
    D[0, 0], D[0, 1], D[1, 0], D[1, 1] = a00, a01, a10, a11
    D[0, 2], D[0, 3], D[1, 2], D[1, 3] = -X00, -X01, -X10, -X11
    D[2, 0] = T20 - (b00 * T00 + b01 * T10)
    D[2, 1] = T21 - (b00 * T01 + b01 * T11)
    D[3, 0] = T30 - (b10 * T00 + b11 * T10)
    D[3, 1] = T31 - (b10 * T01 + b11 * T11)
    D[2, 2], D[2, 3], D[3, 2], D[3, 3] = b00, b01, b10, b11
    return D


def _symmetric(Om: np.ndarray, f: np.ndarray, r: np.ndarray, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """Member stiffness (4, 4, n) from the symmetric / antisymmetric 2x2 problems (large ``|beta|``).

    Symmetric motion ``[w1, psi1]`` (end 2: ``[w1, -psi1]``) and antisymmetric motion (end 2:
    ``[-w1, psi1]``); each 2x2 stiffness ``F Disp^-1`` written out elementwise.
    """
    n = Om.shape[0]
    fO = f * Om
    t1, t2 = _t(s1), _t(s2)
    g1, g2 = s1 + fO, s2 + fO
    # symmetric: Disp = [[1, 1], [e, h]], F = [[a, b], [c, d]] with
    # a, b = -Om t1, -Om t2;  c, d = -g1, -g2;  e, h = -g1 t1, -g2 t2;  D_S = F Disp^-1
    e, h = -g1 * t1, -g2 * t2
    idet = 1.0 / (h - e)
    a, b = -Om * t1, -Om * t2
    S00 = (a * h - b * e) * idet
    S01 = (b - a) * idet
    S10 = (g2 * e - g1 * h) * idet
    S11 = (g1 - g2) * idet
    # antisymmetric: Disp = [[u1, u2], [1, 1]], F = [[Om/g1, Om/g2], [s1 t1, s2 t2]]
    ig1, ig2 = 1.0 / g1, 1.0 / g2
    c, d = s1 * t1, s2 * t2
    u1, u2 = -c * ig1, -d * ig2
    idet = 1.0 / (u1 - u2)
    a, b = Om * ig1, Om * ig2
    A00 = (a - b) * idet
    A01 = (b * u1 - a * u2) * idet
    A10 = (c - d) * idet
    A11 = (d * u1 - c * u2) * idet
    D = np.empty((4, 4, n), complex)
    D[0, 0] = 0.5 * (S00 + A00)
    D[0, 1] = 0.5 * (S01 + A01)
    D[1, 0] = 0.5 * (S10 + A10)
    D[1, 1] = 0.5 * (S11 + A11)
    # D12 = (DS - DA) diag(1, -1) / 2
    D[0, 2] = 0.5 * (S00 - A00)
    D[0, 3] = -0.5 * (S01 - A01)
    D[1, 2] = 0.5 * (S10 - A10)
    D[1, 3] = -0.5 * (S11 - A11)
    # D21 = E D12 E, D22 = E D11 E
    D[2, 0] = D[0, 2]
    D[2, 1] = -D[0, 3]
    D[3, 0] = -D[1, 2]
    D[3, 1] = D[1, 3]
    D[2, 2] = D[0, 0]
    D[2, 3] = -D[0, 1]
    D[3, 2] = -D[1, 0]
    D[3, 3] = D[1, 1]
    return D


def bending_stiffness(Om, f, rho) -> np.ndarray:
    """Non-dimensional 4x4 member dynamic stiffness on ``[w1/l, psi1, w2/l, psi2]``.

    Parameters
    ----------
    Om : array_like, complex, shape (n,)
        ``rho A omega^2 l^4 / EI`` [-] (complex with a window or complex ``omega``).
    f : array_like, shape (n,)
        Shear flexibility ``EI / (kappa G A l^2)`` [-] (0 without shear).
    rho : array_like, shape (n,)
        Rotary-inertia ratio ``I / (A l^2)`` [-] (0 without rotary inertia).

    Returns
    -------
    ndarray, complex, shape (4, 4, n)
        (lines last) Nodal forces ``[V l^2/EI, M l/EI]`` per nodal displacement ``[w/l, psi]`` (both ends).
    """
    Om = np.asarray(Om, complex).ravel()
    f = np.broadcast_to(np.asarray(f, float), Om.shape)
    rho = np.broadcast_to(np.asarray(rho, float), Om.shape)
    r = rho * Om
    p = f * Om + r
    q = Om * (r * f - 1.0)
    s1, s2 = _roots(p, q)
    m = np.sqrt(np.maximum(np.abs(s1), np.abs(s2)))
    ser = m <= _SERIES_MAX
    if ser.all():
        return _series(Om, f, r)
    if not ser.any():
        return _symmetric(Om, f, r, s1, s2)
    D = np.empty((4, 4, Om.size), complex)
    D[:, :, ser] = _series(Om[ser], f[ser], r[ser])
    k = ~ser
    D[:, :, k] = _symmetric(Om[k], f[k], r[k], s1[k], s2[k])
    return D


def axial_stiffness(x) -> tuple[np.ndarray, np.ndarray]:
    """Bar dynamic stiffness factors ``(a, b)``: ``D = (EA/l) [[a, b], [b, a]]``.

    ``x = beta l = omega l sqrt(rho / E)`` (complex allowed): ``a = x cot x``, ``b = -x / sin x``
    (``a -> 1``, ``b -> -1`` as ``x -> 0``).
    """
    x = np.asarray(x, complex)
    small = np.abs(x) < 1e-4
    xs = np.where(small, 1.0, x)
    ez = np.exp(1j * xs)
    iez = 1.0 / ez
    sin = (ez - iez) * -0.5j
    cos = (ez + iez) * 0.5
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        r = xs / sin
        a = r * cos
        b = -r
    if small.any():
        xx = x[small] ** 2
        a[small] = 1.0 - xx / 3.0
        b[small] = -(1.0 + xx / 6.0)
    return a, b
