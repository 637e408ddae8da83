"""Modes of the dynamic stiffness model (issue 13: Timoshenko and laws in the exact eigen-solution).

References: today's Euler exact solver (Euler limit), the closed-form pinned-pinned Timoshenko
frequencies, the Timoshenko IIE FE extrapolated in the mesh, constant-support systems frozen at
the root, and the direct FRF (modal expansion).
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm.modes import dsm_modes
from ematk.beam.exact.modes import BeamModes
from ematk.beam.timoshenko_fe import richardson

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.05)


def _random_system(seed):
    rng = np.random.default_rng(seed)
    return b.paper_setup(rng.uniform(5.0, 300.0), rng.uniform(0.5, 10.0), rng.uniform(0.01, 0.2),
                         rng.uniform(-80.0, 80.0), x_supports=(rng.uniform(0, 0.15) * L, rng.uniform(0.85, 1) * L))


@pytest.mark.parametrize("seed", [0])
def test_euler_limit_equals_the_exact_euler_roots(seed):
    system = _random_system(seed)
    ref = b.exact_modes(system, n_modes=10)
    assert isinstance(ref, BeamModes)
    got = dsm_modes(system, n_modes=10)
    assert got.complete and ref.complete
    np.testing.assert_allclose(got.lambda2, ref.lambda2, rtol=1e-10)


def test_pinned_pinned_timoshenko_equals_closed_form_and_is_counted():
    th = b.timoshenko()
    m = b.exact_modes(b.ideal_setup("pinned").with_theory(th), f_max=2500.0)  # below the first axial mode
    w = b.pinned_pinned_omega(BEAM, th, 6)
    w = w[w / (2 * np.pi) <= 2500.0]
    assert m.complete, m.counts
    np.testing.assert_allclose(m.omega, w, rtol=1e-10)
    assert isinstance(m, b.Modes)


@pytest.mark.parametrize("seed", [3])
def test_timoshenko_roots_match_the_extrapolated_fe(seed):
    system = _random_system(seed).with_theory(b.timoshenko())
    m = b.exact_modes(system, n_modes=8)
    assert m.complete, m.counts
    f30, f60 = (b.fe_modes(system, n_elements=n, n_modes=8) for n in (30, 60))
    lam = richardson(f30.lambda2, f60.lambda2, 2.0)
    fr = np.sqrt(lam.real) / (2 * np.pi)
    np.testing.assert_allclose(m.f_hz, fr, rtol=2e-4)
    assert np.max(np.abs(m.eta - lam.imag / lam.real)) < 2e-4
    # Timoshenko really moves the upper modes (the comparison is not against Euler)
    e = b.exact_modes(system.with_theory(b.euler()), n_modes=8)
    assert np.max(np.abs(e.f_hz / m.f_hz - 1)) > 1e-2


def test_law_roots_are_eigenvalues_of_the_frozen_system():
    beam, sup = b.law_setup(FRAC, R=7.2, theta_deg=45.0, beam=BEAM, x_supports=(0.05, L - 0.05))
    system = b.BeamSystem(beam, sup)
    m = b.exact_modes(system, n_modes=5)
    assert m.n_rigid == 0 and m.n_modes == 5 and m.complete  # argument-principle count
    assert "argument principle" in m.counts["reason"]
    for lam2 in m.lambda2[[0, 2, 4]]:
        frozen = system.at(np.sqrt(lam2))  # constant supports: the Euler exact solver
        ref = b.exact_modes(frozen, n_modes=6).lambda2
        assert np.min(np.abs(ref / lam2 - 1)) < 1e-9
    # the law matters: the roots differ from those of the static-stiffness system
    static = b.exact_modes(system.at(0.0), n_modes=5).lambda2
    assert np.max(np.abs(static / m.lambda2 - 1)) > 1e-2


@pytest.mark.parametrize("nonsym", [False, True])
def test_modal_expansion_converges_to_the_direct_frf(nonsym):
    if nonsym:
        rng = np.random.default_rng(8)
        G = rng.normal(size=(3, 3)) * np.array([1, 1, 0.05])[None, :]
        K = KT * (np.diag([7.2, 1.0, 0.0]) + 0.4 * G[:, [0, 1, 2]] * np.array([[1], [1], [0]]))
        sup = (b.Support.general(0.0, K), b.Support.general(L, K.T * 1.3))
        system = b.BeamSystem(BEAM, sup, b.timoshenko())
        assert not system.is_self_adjoint
    else:
        system = b.paper_setup(34.0, 7.2, 0.1, 45.0, x_supports=(0.05, L - 0.05)).with_theory(b.timoshenko())
    modes = b.exact_modes(system, n_modes=24)
    f = np.linspace(20.0, 800.0, 40)
    x_f, x_r = [0.3], [0.3, 0.6]
    H = b.exact_frf_array(system, f, x_f, x_r, "w", "w", "receptance")
    err = []
    for n in (6, 12, 24):
        Hm = b.modal_expansion_frf_array(modes, f, x_f, x_r, "w", "w", "receptance", n_modes=n)
        err.append(float(np.max(np.abs(Hm - H)) / np.max(np.abs(H))))
    assert err[2] < err[1] < err[0]
    assert err[2] < 2e-3, err
