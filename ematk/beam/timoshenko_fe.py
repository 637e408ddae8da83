"""Timoshenko beam element without shear locking (interdependent interpolation).

The element is the two-node interdependent interpolation element (IIE) of
Friedman & Kosmatka (1993) / Reddy (1997): the transverse displacement is a
cubic and the section rotation a quadratic whose coefficients are tied
together so that the homogeneous static Timoshenko equations are satisfied
exactly.  Its stiffness is exact for any length, the shear strain
``w' - psi`` is constant in the element and the element does not lock
(slender limit = the Euler element).  The shear parameter is
``Phi = 12 E I / (kappa G A le^2)``.

DOF order and sign convention
-----------------------------
Per node ``[u, w, psi]``, element vector ``[u1, w1, psi1, u2, w2, psi2]``:
the layout of :func:`ematk.beam.fe.element_matrices` (rod on 0 and 3, bending
on 1, 2, 4, 5), with the same signs (``K[w1, psi1] = +6 EI / le^2 / (1 + Phi)``).

**Meaning of the rotation DOF.**  In the Euler element it is the slope
``dw/dx``; here it is the *section rotation* ``psi``, positive in the same
sense (``psi = dw/dx`` when shear strain vanishes).  The slope is
``dw/dx = psi + gamma`` with the shear strain ``gamma = (w2 - w1)/le - (psi1 + psi2)/2``
constant per element, so ``dw/dx`` is not continuous at nodes.
Consequences for supports and loads:

* a support's rotational stiffness (the ``[2, 2]`` entry of the 3x3 support
  matrix) resists the rotation of the cross-section it is bonded to: it acts
  on ``psi`` (added at the ``psi`` DOF); a point moment is conjugate to ``psi``;
* the translational ``[u, w]`` block and the coupling ``[0, 1]`` are unchanged;
  coupling terms ``[0, 2]``/``[1, 2]`` of a general matrix couple to ``psi``;
* a "slope" response of the FE model is ``psi`` at a node; the slope
  ``dw/dx`` itself follows from the element's shear strain;
* a clamp fixes ``u = w = psi = 0``; a pin fixes ``w`` (and ``u``) and leaves
  ``psi`` free (then ``E I psi' = 0``, the natural condition).

Convergence
-----------
The interpolation space is that of the exact *static* solutions, so the
shear strain is constant per element.  Frequencies therefore converge as
``h^2`` in the shear part (relative error about ``s_r (k_r h)^2 / 12`` with
``s_r`` the mode's shear-energy fraction, ``k_r`` its wavenumber) and as
``h^4`` otherwise (Euler, rotary-only).  Paper beam (L/h = 36), pinned-pinned,
full Timoshenko: 40 elements give 5e-7 (mode 1), 3e-4 (mode 5), 4e-3
(mode 10); 80 elements a quarter of that.  :func:`richardson` on two meshes
(``n``, ``2 n``) removes the ``h^2`` term (mode 10: 4e-3 -> 4e-5).

Mass: consistent, from the same interpolation, translational ``rho A`` part
and (``rotary=True``) the rotary ``rho I`` part.  With ``shear=False`` and
``rotary=False`` the matrices are *exactly* the Euler element of
:func:`ematk.beam.fe.beam_element` (same arithmetic).

References: Z. Friedman & J. B. Kosmatka, Comput. Struct. 47 (1993) 473-481;
J. N. Reddy, Comput. Methods Appl. Mech. Eng. 149 (1997) 113-132.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from .system import Beam
from .theory import BeamTheory

__all__ = [
    "timoshenko_beam_element",
    "timoshenko_element",
    "timoshenko_element_matrices",
    "iie_shape_functions",
    "uniform_beam_matrices",
    "richardson",
]

_ROD_IDX = np.array([0, 3])
_BEAM_IDX = np.array([1, 2, 4, 5])


def _check(**values: float) -> None:
    for key, value in values.items():
        v = float(value)
        if not np.isfinite(v) or v <= 0.0:
            raise ModelError(f"Timoshenko element: parameter {key} must be a positive finite number, got {v!r}")


def timoshenko_beam_element(
    E: float, G: float, rho: float, A: float, I: float, kappa: float, le: float,  # noqa: E741
    shear: bool = True, rotary: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Bending stiffness and consistent mass of the IIE Timoshenko element.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    G : float
        Shear modulus [Pa].
    rho : float
        Density [kg/m^3].
    A : float
        Cross-section area [m^2].
    I : float
        Second moment of area [m^4].
    kappa : float
        Shear coefficient [-].
    le : float
        Element length [m].
    shear : bool
        Shear deformation (``False``: ``Phi = 0``).
    rotary : bool
        Rotary inertia ``rho I`` in the mass.

    Returns
    -------
    K, M : ndarray, shape (4, 4)
        On ``[w1, psi1, w2, psi2]`` (N/m, N, N m/rad ... and kg, kg m, kg m^2).
    """
    _check(E=E, G=G, rho=rho, A=A, I=I, kappa=kappa, le=le)
    L = float(le)
    phi = 12.0 * E * I / (kappa * G * A * L**2) if shear else 0.0
    p1 = 1.0 + phi
    K = E * I / L**3 / p1 * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, (4.0 + phi) * L**2, -6 * L, (2.0 - phi) * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, (2.0 - phi) * L**2, -6 * L, (4.0 + phi) * L**2],
        ]
    )
    p2 = phi * phi
    m11 = 2.0 * (70.0 * p2 + 147.0 * phi + 78.0)
    m12 = (35.0 * p2 + 77.0 * phi + 44.0) / 2.0 * L
    m13 = 2.0 * (35.0 * p2 + 63.0 * phi + 27.0)
    m14 = (35.0 * p2 + 63.0 * phi + 26.0) / 2.0 * L
    m22 = (7.0 * p2 + 14.0 * phi + 8.0) / 2.0 * L**2
    m24 = (7.0 * p2 + 14.0 * phi + 6.0) / 2.0 * L**2
    M = rho * A * L / 420.0 / p1**2 * np.array(
        [
            [m11, m12, m13, -m14],
            [m12, m22, m14, -m24],
            [m13, m14, m11, -m12],
            [-m14, -m24, -m12, m22],
        ]
    )
    if rotary:
        r12 = (3.0 - 15.0 * phi) * L
        r22 = (10.0 * p2 + 5.0 * phi + 4.0) * L**2
        r24 = (5.0 * p2 - 5.0 * phi - 1.0) * L**2
        M = M + rho * I / (30.0 * L) / p1**2 * np.array(
            [
                [36.0, r12, -36.0, r12],
                [r12, r22, -r12, r24],
                [-36.0, -r12, 36.0, -r12],
                [r12, r24, -r12, r22],
            ]
        )
    return K, M


def timoshenko_element_matrices(
    E: float, G: float, rho: float, A: float, I: float, kappa: float, le: float,  # noqa: E741
    shear: bool = True, rotary: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Six-DOF rod + Timoshenko element split like :func:`ematk.beam.fe.element_matrices`.

    Returns
    -------
    K_axial, K_bending, M_axial, M_bending : ndarray, shape (6, 6)
        On ``[u1, w1, psi1, u2, w2, psi2]``; ``K_bending`` includes the shear
        strain energy, ``M_bending`` the rotary inertia (if on).
    """
    _check(E=E, rho=rho, A=A, le=le)
    kr = E * A / le * np.array([[1.0, -1.0], [-1.0, 1.0]])
    mr = rho * A * le / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    kb, mb = timoshenko_beam_element(E, G, rho, A, I, kappa, le, shear, rotary)
    Ka = np.zeros((6, 6))
    Ma = np.zeros((6, 6))
    Kb = np.zeros((6, 6))
    Mb = np.zeros((6, 6))
    Ka[np.ix_(_ROD_IDX, _ROD_IDX)] = kr
    Ma[np.ix_(_ROD_IDX, _ROD_IDX)] = mr
    Kb[np.ix_(_BEAM_IDX, _BEAM_IDX)] = kb
    Mb[np.ix_(_BEAM_IDX, _BEAM_IDX)] = mb
    return Ka, Kb, Ma, Mb


def timoshenko_element(
    E: float, G: float, rho: float, A: float, I: float, kappa: float, le: float,  # noqa: E741
    shear: bool = True, rotary: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Six-DOF rod + Timoshenko element ``(K, M)`` on ``[u1, w1, psi1, u2, w2, psi2]``.

    Parameters as :func:`timoshenko_beam_element`.  ``shear=False,
    rotary=False`` gives exactly ``K_axial + K_bending``, ``M_axial + M_bending``
    of :func:`ematk.beam.fe.element_matrices`.
    """
    Ka, Kb, Ma, Mb = timoshenko_element_matrices(E, G, rho, A, I, kappa, le, shear, rotary)
    return Ka + Kb, Ma + Mb


def iie_shape_functions(xi: object, le: float, phi: float) -> tuple[np.ndarray, ...]:
    """IIE interpolation at ``xi = x / le`` in ``[0, 1]`` (Reddy 1997).

    Returns
    -------
    N, dN, P, dP : ndarray, shape (n, 4)
        ``w = N q``, ``w' = dN q``, ``psi = P q``, ``psi' = dP q`` for
        ``q = [w1, psi1, w2, psi2]`` (derivatives with respect to ``x`` [1/m]).
    """
    x = np.asarray(xi, float).ravel()
    L = float(le)
    p1 = 1.0 + phi
    one = np.ones_like(x)
    N = np.stack([
        1 - 3 * x**2 + 2 * x**3 + phi * (1 - x),
        L * (x - 2 * x**2 + x**3 + 0.5 * phi * (x - x**2)),
        3 * x**2 - 2 * x**3 + phi * x,
        L * (-x**2 + x**3 + 0.5 * phi * (-x + x**2)),
    ], axis=1) / p1
    dN = np.stack([
        -6 * x + 6 * x**2 - phi * one,
        L * (1 - 4 * x + 3 * x**2 + 0.5 * phi * (1 - 2 * x)),
        6 * x - 6 * x**2 + phi * one,
        L * (-2 * x + 3 * x**2 + 0.5 * phi * (-1 + 2 * x)),
    ], axis=1) / (p1 * L)
    P = np.stack([
        6.0 / L * (-x + x**2),
        1 - 4 * x + 3 * x**2 + phi * (1 - x),
        6.0 / L * (x - x**2),
        -2 * x + 3 * x**2 + phi * x,
    ], axis=1) / p1
    dP = np.stack([
        6.0 / L * (-1 + 2 * x),
        -4 + 6 * x - phi * one,
        6.0 / L * (1 - 2 * x),
        -2 + 6 * x + phi * one,
    ], axis=1) / (p1 * L)
    return N, dN, P, dP


def uniform_beam_matrices(
    beam: Beam, theory: BeamTheory, n_elements: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense global ``K``, ``M`` of a uniform free-free mesh (a small reference assembler).

    Parameters
    ----------
    beam : Beam
        Beam constants.
    theory : BeamTheory
        ``shear`` / ``rotary_inertia`` flags, ``kappa``, ``G = E / (2 (1 + nu))``.
    n_elements : int
        Number of equal elements.

    Returns
    -------
    K, M : ndarray, shape (3 (n_elements + 1),) * 2
        On ``[u_0, w_0, psi_0, u_1, ...]``.
    x : ndarray, shape (n_elements + 1,)
        Node coordinates [m].
    """
    n = int(n_elements)
    if n < 1:
        raise ModelError(f"n_elements must be >= 1, got {n_elements!r}")
    le = beam.L / n
    ke, me = timoshenko_element(beam.E, theory.G(beam.E), beam.rho, beam.A, beam.I,
                                theory.kappa, le, theory.shear, theory.rotary_inertia)  # type: ignore[arg-type]
    nd = 3 * (n + 1)
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    for e in range(n):
        sl = slice(3 * e, 3 * e + 6)
        K[sl, sl] += ke
        M[sl, sl] += me
    return K, M, np.linspace(0.0, beam.L, n + 1)


def richardson(coarse: object, fine: object, order: float = 2.0) -> np.ndarray:
    """Richardson extrapolation of results on meshes ``h`` and ``h / 2``.

    ``(2^p fine - coarse) / (2^p - 1)`` with ``p = order`` (2 for the shear
    error of the IIE element, 4 for Euler elements).

    Parameters
    ----------
    coarse, fine : array_like
        The same quantities (e.g. natural frequencies [rad/s]) on ``n`` and ``2 n`` elements.
    order : float
        Convergence order ``p`` of the leading error term.
    """
    c = np.asarray(coarse)
    f = np.asarray(fine)
    if c.shape != f.shape:
        raise ModelError(f"coarse and fine results must have the same shape, got {c.shape} and {f.shape}")
    r = 2.0 ** float(order)
    return (r * f - c) / (r - 1.0)
