"""Pole conversions: closed forms, round trips and the SDOF roots they describe."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ematk.modal import (
    f_eta_from_lambda2,
    fn_zeta_from_omega_pole,
    hysteretic_to_viscous,
    lambda2_from_f_eta,
    omega_pole_from_fn_zeta,
    viscous_to_hysteretic,
    zeta_from_lambda2,
)
from ematk.modal.poles import laplace_pole_from_omega_pole, omega_pole_from_laplace_pole


def test_lambda2_closed_form():
    lam2 = lambda2_from_f_eta(100.0, 0.05)
    w = 2 * np.pi * 100.0
    assert np.isclose(lam2, w**2 * (1 + 0.05j))
    f, eta = f_eta_from_lambda2(lam2)
    assert np.isclose(f, 100.0) and np.isclose(eta, 0.05)


def test_hysteretic_sdof_pole_is_root_of_dynamic_stiffness():
    k, m, gamma = 2.0e5, 1.3, 0.04
    lam2 = lambda2_from_f_eta(np.sqrt(k / m) / (2 * np.pi), gamma)
    # receptance 1/(k(1 + i gamma) - omega^2 m) is singular at omega^2 = lambda^2
    assert abs(k * (1 + 1j * gamma) - lam2 * m) < 1e-9 * k


def test_viscous_pole_convention_and_root():
    k, m, c = 4.0e4, 2.0, 12.0
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wp = omega_pole_from_fn_zeta(wn / (2 * np.pi), zeta)
    assert wp.imag > 0 and wp.real > 0  # e^{+i omega t}: physical poles have Im > 0
    # root of k - omega^2 m + i omega c (the receptance denominator)
    assert abs(k - wp**2 * m + 1j * wp * c) < 1e-9 * k
    s = laplace_pole_from_omega_pole(wp)
    assert np.isclose(s, -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2))
    assert np.isclose(omega_pole_from_laplace_pole(s), wp)
    fn, z = fn_zeta_from_omega_pole(wp)
    assert np.isclose(fn, wn / (2 * np.pi)) and np.isclose(z, zeta)


def test_viscous_to_hysteretic_closed_form():
    zeta = np.array([0.001, 0.01, 0.05, 0.2, 0.5])
    fr, eta = viscous_to_hysteretic(200.0, zeta)
    assert np.allclose(fr, 200.0 * np.sqrt(1 - 2 * zeta**2))
    assert np.allclose(eta, 2 * zeta * np.sqrt(1 - zeta**2) / (1 - 2 * zeta**2))
    # small damping: eta ~ 2 zeta
    assert np.isclose(eta[0], 2 * zeta[0], rtol=1e-5)
    # lambda^2 = omega_p^2 exactly
    wp = omega_pole_from_fn_zeta(200.0, zeta)
    assert np.allclose(lambda2_from_f_eta(fr, eta), wp**2)
    # beyond zeta = 1/sqrt(2) the hysteretic frequency is undefined
    f_bad, e_bad = viscous_to_hysteretic(200.0, 0.75)
    assert np.isnan(f_bad) and np.isnan(e_bad)


def test_hysteretic_to_viscous_closed_form():
    eta = np.array([0.002, 0.02, 0.2, 1.0])
    fn, zeta = hysteretic_to_viscous(50.0, eta)
    assert np.allclose(fn, 50.0 * (1 + eta**2) ** 0.25)
    assert np.allclose(zeta, np.sin(np.arctan(eta) / 2))
    assert np.allclose(zeta_from_lambda2(lambda2_from_f_eta(50.0, eta)), zeta)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(min_value=0.1, max_value=1e5),
    st.floats(min_value=1e-6, max_value=0.7),
)
def test_round_trips(f_n, zeta):
    fr, eta = viscous_to_hysteretic(f_n, zeta)
    fn2, z2 = hysteretic_to_viscous(fr, eta)
    assert np.isclose(fn2, f_n, rtol=1e-9)
    assert np.isclose(z2, zeta, rtol=1e-7, atol=1e-12)
    f3, e3 = f_eta_from_lambda2(lambda2_from_f_eta(fr, eta))
    assert np.isclose(f3, fr, rtol=1e-12) and np.isclose(e3, eta, rtol=1e-9)


def test_vectorised_shapes():
    f = np.array([[10.0, 20.0], [30.0, 40.0]])
    lam2 = lambda2_from_f_eta(f, 0.01)
    assert lam2.shape == (2, 2)
    fr, eta = f_eta_from_lambda2(lam2)
    assert np.allclose(fr, f) and np.allclose(eta, 0.01)
    # unstable / non-physical Re <= 0 gives NaN, not a silent number
    fr, eta = f_eta_from_lambda2(np.array([-1.0 + 1j]))
    assert np.isnan(fr[0]) and np.isnan(eta[0])
