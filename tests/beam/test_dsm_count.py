"""Wittrick-Williams count of the dynamic stiffness model (issue 13 item 4).

References: closed-form pinned-pinned frequencies (Euler and Timoshenko, bending and the bar),
today's Euler exact solver, and a converged Timoshenko FE (a different discretisation), at
random omega away from the roots.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm.count import count_below
from ematk.errors import ModelError

BEAM = b.Beam.paper()
L = BEAM.L


def _away(omega, roots, rtol=5e-3):
    """Random omega kept at least ``rtol`` away from every root."""
    roots = np.asarray(roots, float)
    return np.array([w for w in omega if np.min(np.abs(roots - w) / w, initial=np.inf) > rtol])


def _pinned_reference(theory, omega_max):
    wb = b.pinned_pinned_omega(BEAM, theory, 40)
    c = np.sqrt(BEAM.E / BEAM.rho)
    wa = np.arange(1, 40) * np.pi * c / L  # bar fixed-fixed (u = 0 at both ends)
    return np.sort(np.concatenate([wb, wa]))


@pytest.mark.parametrize("theory", [b.euler(), b.timoshenko()], ids=["euler", "timoshenko"])
def test_count_equals_closed_form_pinned_pinned(theory):
    rng = np.random.default_rng(11)
    w_max = 2 * np.pi * 2500.0  # below the Timoshenko second spectrum
    ref = _pinned_reference(theory, w_max)
    omega = _away(rng.uniform(0.02, 1.0, 25) * w_max, ref)
    got = count_below(b.ideal_setup("pinned").with_theory(theory), omega)
    want = np.array([np.sum(ref < w) for w in omega])
    np.testing.assert_array_equal(got, want)
    assert want.max() >= 5  # the band holds several modes


def _random_undamped(seed):
    rng = np.random.default_rng(seed)
    return b.paper_setup(rng.uniform(5.0, 300.0), rng.uniform(0.5, 10.0), 0.0, rng.uniform(-80.0, 80.0),
                         x_supports=(rng.uniform(0, 0.15) * L, rng.uniform(0.85, 1) * L))


@pytest.mark.parametrize("seed", [1, 2])
def test_count_equals_euler_exact_roots_random_supports(seed):
    system = _random_undamped(seed)
    ref = b.exact_modes(system, n_modes=14)
    assert ref.complete
    w_top = float(ref.omega[-1])
    omega = _away(np.random.default_rng(seed).uniform(0.01, 0.98, 25) * w_top, ref.omega)
    got = count_below(system, omega)
    want = np.array([np.sum(ref.omega < w) for w in omega])
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("seed", [4])
def test_count_equals_timoshenko_fe_roots_random_supports(seed):
    system = _random_undamped(seed).with_theory(b.timoshenko())
    fe = b.fe_modes(system, n_elements=60, n_modes=12)
    w_fe = np.sqrt(np.maximum(fe.lambda2.real, 0.0))
    w_top = float(w_fe[-1])
    omega = _away(np.random.default_rng(seed).uniform(0.01, 0.97, 25) * w_top, w_fe, rtol=1e-2)
    got = count_below(system, omega)
    want = np.array([np.sum(w_fe < w) for w in omega])
    np.testing.assert_array_equal(got, want)


def test_counted_timoshenko_modes_need_no_fe_and_are_complete():
    system = b.paper_setup(40.0, 3.0, 0.05, 30.0, x_supports=(0.05 * L, 0.95 * L)).with_theory(b.timoshenko())
    m = b.exact_modes(system, n_modes=8)
    assert m.complete and "Wittrick-Williams" in m.counts["reason"] and m.counts["fe_counts"] is None
    # the damped roots are roots: the undamped count brackets their real frequencies in order
    und = b.paper_setup(40.0, 3.0, 0.0, 30.0, x_supports=(0.05 * L, 0.95 * L)).with_theory(b.timoshenko())
    w = np.sqrt(m.lambda2.real[m.n_rigid:])
    assert np.all(np.diff(count_below(und, w * (1 + 1e-3))) == 1)


def test_count_refuses_laws():
    law = b.FractionalLaw(34.0 * BEAM.flexural_stiffness_scale, 4.0, 2.0e-4, 0.45, 0.05)
    beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM, x_supports=(0.05, L - 0.05))
    sysl = b.BeamSystem(beam, sup)
    with pytest.raises(ModelError):
        count_below(sysl, [100.0])


def _one_member_model(theory):
    from ematk.beam.dsm.nodal import nodal_model

    return nodal_model(b.BeamSystem(BEAM, (), theory))  # nodes at the ends only: one member, the beam


def test_member_j0_equals_euler_closed_form():
    from ematk.beam.dsm.count import member_j0

    model = _one_member_model(b.euler())
    omega = np.random.default_rng(7).uniform(10.0, 2 * np.pi * 6000.0, 40)
    nu = (omega**2 * BEAM.mu * L**4 / BEAM.EI) ** 0.25
    i = np.floor(nu / np.pi)
    bend = i - (1 - (-1) ** i * np.sign(1 - np.cosh(nu) * np.cos(nu))) / 2
    bar = np.floor(omega * L * np.sqrt(BEAM.rho / BEAM.E) / np.pi)
    np.testing.assert_array_equal(member_j0(model, omega), (bend + bar).astype(int))
    assert bend.max() >= 6


def test_member_j0_timoshenko_equals_clamped_clamped_fe():
    from ematk.beam.dsm.count import member_j0

    th = b.timoshenko()
    fe = b.fe_modes(b.ideal_setup("clamped").with_theory(th), n_elements=80, n_modes=14)
    w_fe = np.sqrt(np.maximum(fe.lambda2.real, 0.0))
    omega = _away(np.random.default_rng(8).uniform(0.02, 0.97, 30) * w_fe[-1], w_fe, rtol=1e-2)
    want = np.array([np.sum(w_fe < w) for w in omega])
    np.testing.assert_array_equal(member_j0(_one_member_model(th), omega), want)
