"""Counted roots of the exact (dynamic stiffness) model with frequency-dependent support laws.

References, none of them the dsm's own path: the continuous-beam solver ``ematk.virtual_beam``
(another exact formulation: collocation of segment waves; its roots are in
``measurements/truth.json``), the FE law modes (Timoshenko IIE element, laws at the complex
eigenvalue), and the constant-support limit (Wittrick-Williams counted solver).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm import lawroots
from ematk.beam.laws import BandsLaw, FractionalLaw, MaxwellLaw
from ematk.virtual_beam import ContinuousBeam, PointSupport, inclined_support_matrix

MEAS = Path(__file__).resolve().parents[2] / "measurements"
BEAM = b.Beam.paper()
L = BEAM.L


def _system(k0=640e3, d=3.0, tau=60e-6, alpha=0.45, R=5.0, xs=(0.0516, 0.8656), theory=None):
    law = FractionalLaw(k0, d, tau, alpha, 0.0)
    beam, sup = b.law_setup(law, R, 45.0, BEAM, xs)
    return b.BeamSystem(beam, sup, theory=theory or b.timoshenko()), law


def _continuous(system, law, R, xs):
    sups = [PointSupport(xs[0], inclined_support_matrix(law, 45.0, R)),
            PointSupport(xs[1], inclined_support_matrix(law, -45.0, R))]
    return ContinuousBeam(system.beam, system.theory, sups)


def test_measurements_system_all_roots_found_and_counted():
    """The heavily damped 77.9 Hz (eta 0.16) and 261.9 Hz (eta 0.13) modes the FE-seeded Newton missed."""
    truth = json.loads((MEAS / "truth.json").read_text())
    ref = truth["modes_bare_structure"]
    sup = truth["supports"]
    law = sup["law"]
    system, _ = _system(law["k0"], law["d"], law["tau"], law["alpha"], sup["R"], sup["x_supports_m"])
    m = b.exact_modes(system, f_max=4000.0)
    assert m.complete, m.counts["reason"]
    assert "argument principle" in m.counts["reason"]
    assert m.counts["argument_count"] == 11
    # truth: roots of the independent continuous-beam solver (ematk.virtual_beam), printed to 9 digits
    np.testing.assert_allclose(m.f_hz, ref["f_hz"], rtol=1e-8)
    np.testing.assert_allclose(m.eta, ref["eta"], rtol=1e-6, atol=1e-10)
    assert np.sum(m.eta > 0.12) == 3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_laws_and_positions_against_continuous_beam_and_fe(seed):
    rng = np.random.default_rng(seed)
    d = rng.uniform(2.0, 6.0)
    alpha = rng.uniform(0.3, 0.8)
    k0 = rng.uniform(2e5, 1.5e6)
    R = rng.uniform(2.0, 8.0)
    # loss peak inside the band of the support modes: eta up to ~0.3
    tau = d ** (-1 / (2 * alpha)) / (2 * np.pi * rng.uniform(60.0, 250.0))
    xs = (rng.uniform(0.0, 0.15), L - rng.uniform(0.0, 0.15))
    system, law = _system(k0, d, tau, alpha, R, xs)
    m = b.exact_modes(system, f_max=900.0)
    assert m.complete, m.counts["reason"]
    # every root is a root of the continuous beam (another exact model): Newton there from 0.3 % off
    cb = _continuous(system, law, R, xs)
    lam = np.sqrt(m.lambda2)
    lam_cb = cb.eigenvalues(lam * (1 + 3e-3), tol=1e-12)
    np.testing.assert_allclose(lam_cb, lam, rtol=1e-8)
    # completeness against the FE law modes (12 elements: 3e-3 below 900 Hz)
    fe = b.fe_modes(system, n_elements=12, f_max=1000.0)
    fe_f = np.asarray(fe.f_hz)
    sel = fe_f <= 900.0 * (1 + 3e-3)
    assert sel.sum() == m.n_modes
    np.testing.assert_allclose(m.f_hz, fe_f[sel], rtol=3e-3)
    assert np.max(np.abs(m.eta - np.asarray(fe.eta)[sel])) < 5e-4
    assert m.eta.max() > 0.08  # the draws do reach heavily damped modes


def test_constant_law_limit_equals_the_counted_constant_support_solver():
    # d = 1: k* = k0 for every omega, through the law path; the frozen system is the constant one
    system, _ = _system(d=1.0)
    m = b.exact_modes(system, f_max=3000.0)
    ref = b.exact_modes(system.at(0.0), f_max=3000.0)  # Wittrick-Williams count, constant supports
    assert m.complete and ref.complete
    assert "argument principle" in m.counts["reason"] and "Wittrick-Williams" in ref.counts["reason"]
    np.testing.assert_allclose(m.lambda2, ref.lambda2, rtol=1e-10)
    # Euler theory with a law: the roots are eigenvalues of the Euler exact solver frozen at them
    se = system.with_theory(b.euler())
    me = b.exact_modes(se, f_max=700.0)
    assert me.complete
    for lam2 in me.lambda2[[0, 1, 3]]:
        frozen = b.exact_modes(se.at(np.sqrt(lam2)), n_modes=5).lambda2
        assert np.min(np.abs(frozen / lam2 - 1)) < 1e-9


def test_argument_count_counts_the_roots_between_edges():
    system, _ = _system()
    m = b.exact_modes(system, f_max=1000.0)
    model = m._model
    sh_of = BEAM.mu * L**4 / BEAM.EI
    r0 = (2 * np.pi * 1.0) ** 2 * sh_of
    for f_edge, n in ((60.0, 0), (75.0, 1), (150.0, 2), (230.0, 3), (600.0, 5)):
        c, w, _, ok = lawroots.argument_count(model, (2 * np.pi * f_edge) ** 2 * sh_of, r0)
        assert ok and c == n and abs(w - n) < 1e-6
    # eta_max below the loss factor of the heavily damped modes: they drop out of the region
    c, _, _, ok = lawroots.argument_count(model, (2 * np.pi * 600.0) ** 2 * sh_of, r0, eta_max=0.1)
    assert ok and c == 2  # 73.7 Hz (eta 0.052) and 468 Hz (eta 0.030)


def test_a_root_lost_by_the_homotopy_is_found_by_the_count(monkeypatch):
    real = lawroots.continue_roots

    def lossy(model, omega_ref, sh0, max_steps=64):
        sh, ok, n = real(model, omega_ref, sh0, max_steps)
        return np.delete(sh, 1), ok, n  # drop the 77.9 Hz mode

    monkeypatch.setattr(lawroots, "continue_roots", lossy)
    system, _ = _system()
    m = b.exact_modes(system, f_max=500.0)
    assert m.complete, m.counts["reason"]
    assert m.counts["added_by_search"] == 1
    np.testing.assert_allclose(m.f_hz[1], 77.9434896, rtol=1e-8)


def test_bands_law_is_not_called_complete():
    f = np.geomspace(20.0, 2000.0, 7)
    law = BandsLaw(tuple(f), tuple(640e3 * (1 + 0.1 * np.log10(f / 20))), tuple(np.full(f.size, 0.15)))
    beam, sup = b.law_setup(law, 5.0, 45.0, BEAM, (0.0516, 0.8656))
    m = b.exact_modes(b.BeamSystem(beam, sup, theory=b.timoshenko()), f_max=300.0)
    assert not m.complete
    assert "not analytic" in m.counts["reason"]


def test_maxwell_law_with_heavily_damped_modes_is_counted_against_fe():
    """Two Maxwell arms (poles at i / tau on the negative real lambda^2 axis, outside the region),
    eta up to ~0.26: the frozen problem's damping continuation fails here, the deflated search
    supplies the roots and the count verifies them."""
    ks = BEAM.flexural_stiffness_scale
    law = MaxwellLaw(30 * ks, (20 * ks, 10 * ks), (1e-3, 1e-4))
    beam, sup = b.law_setup(law, 6.0, 45.0, BEAM, (0.03, L - 0.04))
    system = b.BeamSystem(beam, sup, theory=b.timoshenko())
    m = b.exact_modes(system, f_max=800.0)
    assert m.complete, m.counts["reason"]
    fe = b.fe_modes(system, n_elements=10, f_max=900.0)
    n = m.n_modes
    assert n == int(np.sum(np.asarray(fe.f_hz) <= 800.0 * 1.003))
    np.testing.assert_allclose(m.f_hz, np.asarray(fe.f_hz)[:n], rtol=3e-3)
    assert np.max(np.abs(m.eta - np.asarray(fe.eta)[:n])) < 1e-3
    assert m.eta.max() > 0.2


def test_refine_modes_on_the_dsm_equals_a_full_solve_of_the_moved_system():
    """Warm start (sweep): Newton from the roots of a neighbouring system, laws and Timoshenko."""
    s0, _ = _system()
    s1, _ = _system(k0=640e3 * 1.02, xs=(0.0516 + 2e-3, 0.8656))
    m0 = b.exact_modes(s0, f_max=1000.0)
    m1 = b.exact_modes(s1, f_max=1000.0)
    r = b.refine_modes(s1, m0.lambda2)
    assert r.counts["newton_converged"] and not r.complete
    np.testing.assert_allclose(r.lambda2, m1.lambda2, rtol=1e-10)
    # constant supports, Timoshenko
    t0 = b.paper_setup(34.0, 7.2, 0.1).with_theory(b.timoshenko())
    t1 = b.paper_setup(34.5, 7.2, 0.1).with_theory(b.timoshenko())
    r = b.refine_modes(t1, b.exact_modes(t0, n_modes=8).lambda2)
    np.testing.assert_allclose(r.lambda2, b.exact_modes(t1, n_modes=8).lambda2, rtol=1e-10)


def test_heavily_damped_constant_supports_verified_by_the_count_when_the_continuation_fails():
    """Table 2 law-free supports inset (0.03, 0.88), gamma 0.3: the damping continuation of the counted
    path does not converge to distinct roots (a close pair); the argument-principle count verifies the
    roots the deflated search completes.  Reference: the Timoshenko FE (40 elements) and the
    continuous beam."""
    s = b.paper_setup(34.0, 7.2, 0.3, x_supports=(0.03, 0.88)).with_theory(b.timoshenko())
    m = b.exact_modes(s, f_max=1500.0)
    assert m.complete, m.counts["reason"]
    assert "argument principle" in m.counts["reason"]
    fe = b.fe_modes(s, n_elements=40, f_max=1600.0)
    n = m.n_modes
    assert n == int(np.sum(np.asarray(fe.f_hz) <= 1500.0))
    np.testing.assert_allclose(m.f_hz, np.asarray(fe.f_hz)[:n], rtol=1e-3)
    assert np.max(np.abs(m.eta - np.asarray(fe.eta)[:n])) < 1e-3
    K = [sup.K for sup in s.supports]
    cb = ContinuousBeam(s.beam, s.theory, [PointSupport(sup.x, (lambda w, K=Ki: np.broadcast_to(K, (np.size(w), 3, 3))))
                                           for sup, Ki in zip(s.supports, K)])
    lam = np.sqrt(m.lambda2)
    np.testing.assert_allclose(cb.eigenvalues(lam * (1 + 2e-3), tol=1e-12), lam, rtol=1e-8)
