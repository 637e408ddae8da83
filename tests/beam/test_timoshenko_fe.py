"""The interdependent-interpolation Timoshenko element: exactness, Euler reduction, convergence, no locking."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from ematk.beam.fe import beam_element, element_matrices
from ematk.beam.system import Beam
from ematk.beam.theory import BeamTheory, euler, pinned_pinned_omega, rotary_only, shear_only, timoshenko
from ematk.beam.timoshenko_fe import (
    iie_shape_functions,
    richardson,
    timoshenko_beam_element,
    timoshenko_element,
    timoshenko_element_matrices,
    uniform_beam_matrices,
)
from ematk.errors import ModelError

E, G, RHO, A, I, KAPPA, LE = 2.0e11, 7.9e10, 7850.0, 1.29e-3, 6.9e-8, 0.85, 0.08


@pytest.mark.parametrize("shear", [True, False])
@pytest.mark.parametrize("rotary", [True, False])
def test_element_equals_quadrature_of_the_shape_functions(shear, rotary):
    K, M = timoshenko_beam_element(E, G, RHO, A, I, KAPPA, LE, shear, rotary)
    phi = 12 * E * I / (KAPPA * G * A * LE**2) if shear else 0.0
    xg, wg = np.polynomial.legendre.leggauss(6)  # exact for the degree-6 products
    xi = 0.5 * (xg + 1)
    wq = 0.5 * wg * LE
    N, dN, P, dP = iie_shape_functions(xi, LE, phi)
    Kq = E * I * (dP.T * wq) @ dP
    if shear:
        Kq = Kq + KAPPA * G * A * ((dN - P).T * wq) @ (dN - P)
    Mq = RHO * A * (N.T * wq) @ N + (RHO * I * (P.T * wq) @ P if rotary else 0.0)
    np.testing.assert_allclose(K, Kq, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(M, Mq, rtol=1e-12, atol=1e-12 * np.abs(M).max())
    np.testing.assert_allclose(K, K.T, rtol=1e-15)
    np.testing.assert_allclose(M, M.T, rtol=1e-15)


def test_shape_functions_solve_the_static_equations():
    phi = 0.4
    xi = np.linspace(0, 1, 11)
    N, dN, P, dP = iie_shape_functions(xi, LE, phi)
    np.testing.assert_allclose(N[0], [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(N[-1], [0, 0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(P[0], [0, 1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(P[-1], [0, 0, 0, 1], atol=1e-15)
    shear = dN - P
    np.testing.assert_allclose(shear, np.broadcast_to(shear[0], shear.shape), atol=1e-12)  # constant
    # EI psi'' + kappa G A (w' - psi) = 0 with Phi = 12 EI / (kappa G A le^2): psi'' = -Phi ... checked
    # through psi' linear in xi and its slope
    slope = (dP[-1] - dP[0]) / LE
    kGA_over_EI = 12.0 / (phi * LE**2)
    np.testing.assert_allclose(slope + kGA_over_EI * shear[0], 0.0, atol=1e-9 * np.abs(slope).max())


def test_euler_reduction_is_exact():
    K, M = timoshenko_beam_element(E, G, RHO, A, I, KAPPA, LE, shear=False, rotary=False)
    Ke, Me = beam_element(E, RHO, A, I, LE)
    np.testing.assert_allclose(K, Ke, rtol=1e-15, atol=0)
    np.testing.assert_allclose(M, Me, rtol=1e-15, atol=0)
    K6, M6 = timoshenko_element(E, G, RHO, A, I, KAPPA, LE, shear=False, rotary=False)
    Ka, Kb, Ma, Mb = element_matrices(E, RHO, A, I, LE)
    np.testing.assert_allclose(K6, Ka + Kb, rtol=1e-15, atol=0)
    np.testing.assert_allclose(M6, Ma + Mb, rtol=1e-15, atol=0)
    parts = timoshenko_element_matrices(E, G, RHO, A, I, KAPPA, LE, shear=True, rotary=True)
    np.testing.assert_allclose(parts[0], Ka, rtol=1e-15)  # the rod part is unchanged
    np.testing.assert_allclose(parts[2], Ma, rtol=1e-15)
    # the layout: bending on 1, 2, 4, 5
    assert np.all(parts[1][[0, 3], :] == 0) and np.all(parts[3][:, [0, 3]] == 0)


def test_cantilever_tip_deflection_is_exact_with_one_element():
    # Timoshenko tip deflection under a tip load P: P L^3 / (3 EI) + P L / (kappa G A)
    L, Pload = 0.3, 1.0e3
    for n in (1, 3):
        beam = Beam(E, RHO, L, A, I)
        th = BeamTheory("timoshenko", True, False, KAPPA, E / (2 * G) - 1)
        K, _, _ = uniform_beam_matrices(beam, th, n)
        free = np.arange(3, K.shape[0])  # clamp node 0
        f = np.zeros(K.shape[0])
        f[-2] = Pload
        q = np.linalg.solve(K[np.ix_(free, free)], f[free])
        ref = Pload * L**3 / (3 * E * I) + Pload * L / (KAPPA * th.G(E) * A)
        assert q[-2] == pytest.approx(ref, rel=1e-12)
        # the end rotation psi = P L^2 / (2 EI) (no shear contribution)
        assert q[-1] == pytest.approx(Pload * L**2 / (2 * E * I), rel=1e-12)


def _pinned_pinned(beam: Beam, theory: BeamTheory, n_elements: int, matrices=None) -> np.ndarray:
    K, M, _ = uniform_beam_matrices(beam, theory, n_elements) if matrices is None else matrices
    nn = n_elements + 1
    keep = np.sort([3 * i + 1 for i in range(1, nn - 1)] + [3 * i + 2 for i in range(nn)])  # w, psi; w = 0 at ends
    w2 = sla.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(w2)


@pytest.mark.parametrize("theory", [timoshenko(), shear_only(), rotary_only(), euler()])
def test_pinned_pinned_convergence(paper_beam, theory):
    ref = pinned_pinned_omega(paper_beam, theory, 10)
    w40 = _pinned_pinned(paper_beam, theory, 40)[:10]
    w80 = _pinned_pinned(paper_beam, theory, 80)[:10]
    err40 = w40 / ref - 1
    err80 = w80 / ref - 1
    # Rayleigh-Ritz: from above (to the rounding of the dense eigensolver, ~1e-8 here)
    assert np.all(err40 > -5e-8) and np.all(err80 > -5e-8)
    np.testing.assert_allclose(w40[:2], ref[:2], rtol=1e-5)  # lowest modes to 1e-5 with 40 elements
    order = np.log2(err40[4:] / err80[4:])
    if theory.shear:
        # shear strain constant per element: h^2 (measured 40 elements: 3e-4 mode 5, 4e-3 mode 10)
        np.testing.assert_allclose(order, 2.0, atol=0.15)
        assert err40[9] < 5e-3
        np.testing.assert_allclose(richardson(w40, w80, 2.0), ref, rtol=1e-4)
    else:
        np.testing.assert_allclose(order, 4.0, atol=0.15)  # h^4 as the Euler element
        np.testing.assert_allclose(w40, ref, rtol=3e-4)
        np.testing.assert_allclose(richardson(w40, w80, 4.0), ref, rtol=1e-6)


def _locking_element(le: float, th: BeamTheory, beam: Beam) -> tuple[np.ndarray, np.ndarray]:
    """Linear w and psi, full (2-point) integration: the textbook element that locks."""
    kGA = th.kappa * th.G(beam.E) * beam.A
    xg, wg = np.polynomial.legendre.leggauss(2)
    xi = 0.5 * (xg + 1)
    wq = 0.5 * wg * le
    Nw = np.stack([1 - xi, 0 * xi, xi, 0 * xi], axis=1)
    Np = np.stack([0 * xi, 1 - xi, 0 * xi, xi], axis=1)
    dNw = np.tile([-1 / le, 0, 1 / le, 0], (2, 1))
    dNp = np.tile([0, -1 / le, 0, 1 / le], (2, 1))
    Kb = beam.EI * (dNp.T * wq) @ dNp + kGA * ((dNw - Np).T * wq) @ (dNw - Np)
    Mb = beam.mu * (Nw.T * wq) @ Nw + beam.rho * beam.I * (Np.T * wq) @ Np
    return Kb, Mb


def test_no_shear_locking_for_a_slender_beam():
    beam = Beam.rectangular(2.0e11, 7800.0, 1.0, 0.01, 0.001)  # L / h = 1000
    th = timoshenko()
    n = 10
    wt = _pinned_pinned(beam, th, n)[:5]
    we = _pinned_pinned(beam, euler(), n)[:5]
    ref_ratio = pinned_pinned_omega(beam, th, 5) / pinned_pinned_omega(beam, euler(), 5)
    # Timoshenko FE = Euler FE to the physical drop (1.7e-6 for mode 1), which the closed form predicts
    assert abs(wt[0] / we[0] - 1) < 2e-6
    # and the FE ratio follows it (measured differences 1e-8 ... 6e-6 for modes 1-5)
    assert abs(wt[0] / we[0] - ref_ratio[0]) < 3e-8
    np.testing.assert_allclose(wt / we, ref_ratio, rtol=1e-5)
    # the same mesh of locking elements is stiffer by orders of magnitude
    le = beam.L / n
    kb, mb = _locking_element(le, th, beam)
    nd = 3 * (n + 1)
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    idx = np.array([1, 2, 4, 5])
    for e in range(n):
        dofs = 3 * e + idx
        K[np.ix_(dofs, dofs)] += kb
        M[np.ix_(dofs, dofs)] += mb
    M[np.arange(0, nd, 3), np.arange(0, nd, 3)] = 1.0  # unused axial DOFs
    K[np.arange(0, nd, 3), np.arange(0, nd, 3)] = 1.0
    wl = _pinned_pinned(beam, th, n, (K, M, None))[0]
    assert wl / we[0] > 10.0


def test_bad_element_input():
    with pytest.raises(ModelError, match="kappa"):
        timoshenko_beam_element(E, G, RHO, A, I, 0.0, LE)
    with pytest.raises(ModelError, match="le"):
        timoshenko_element(E, G, RHO, A, I, KAPPA, -1.0)
    with pytest.raises(ModelError, match="n_elements"):
        uniform_beam_matrices(Beam.paper(), timoshenko(), 0)
    with pytest.raises(ModelError, match="shape"):
        richardson([1.0, 2.0], [1.0])
