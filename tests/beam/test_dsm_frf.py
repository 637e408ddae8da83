"""Direct FRF of the exact dynamic stiffness method (issue 13 items 1-2, ``ematk.beam.dsm``).

References are independent of the dsm: today's Euler exact solver (a different formulation:
basis coefficients per segment), the Timoshenko IIE finite-element model extrapolated in the
mesh (Richardson), the closed-form pinned-pinned Timoshenko frequencies, and constant-support
systems frozen at the line's frequency.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm.nodal import frf_lines
from ematk.beam.timoshenko_fe import richardson
from ematk.errors import ModelError

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.05)
DIRS = np.array([1, 0, 1, 2, 1])
DIR_NAMES = ["w", "u", "w", "slope", "w"]


def _rel(a, ref):
    """Largest error relative to each FRF's largest value over the band."""
    return float(np.nanmax(np.abs(a - ref) / np.nanmax(np.abs(ref), axis=0, keepdims=True)))


def _random_system(rng):
    # supports at an end or >= 4 cm inside it: a nodal method loses about eps (L / l)^3 on a
    # member of length l next to a resonance (measured 7e-10 for l = 9 mm; 1e-11 for l >= 4 cm)
    x1 = rng.choice([0.0, rng.uniform(0.05, 0.2)]) * L
    x2 = rng.choice([1.0, rng.uniform(0.8, 0.95)]) * L
    return b.paper_setup(rng.uniform(1.0, 300.0), rng.uniform(0.2, 10.0), rng.uniform(0.01, 0.2),
                         rng.uniform(-80.0, 80.0), x_supports=(x1, x2)), (x1, x2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_euler_dsm_equals_the_exact_euler_solver(seed):
    rng = np.random.default_rng(seed)
    system, (x1, x2) = _random_system(rng)
    f = np.concatenate([[0.0], np.sort(rng.uniform(1.0, 5000.0, 120))])
    xf = np.array([0.0, x1, rng.uniform(0.3, 0.7) * L])  # an end, a support, the middle part
    xr = np.array([0.0, L, x2, rng.uniform(0, L), rng.uniform(0, L)])
    fd = ["w", "u", "slope"]
    idf = np.array([1, 0, 2])
    for kind in ("receptance", "mobility", "accelerance"):
        for tau in (None, 0.03):
            ref = b.exact_frf_array(system, f, xf, xr, fd, DIR_NAMES, kind, tau)
            got = frf_lines(system, f, xf, xr, idf, DIRS, kind, tau, False)
            assert _rel(got, ref) < 1e-10, (kind, tau, _rel(got, ref))


def test_euler_limit_of_shear_only_theory():
    system, (x1, _) = _random_system(np.random.default_rng(7))
    f = np.linspace(0.0, 5000.0, 400)
    xf, xr = [0.0, 0.4], [0.0, L, x1, 0.3, 0.7]
    ref = b.exact_frf_array(system, f, xf, xr, "w", DIR_NAMES, "accelerance")
    got = b.exact_frf_array(system.with_theory(b.shear_only(kappa=1e12)), f, xf, xr, "w", DIR_NAMES, "accelerance")
    assert _rel(got, ref) < 1e-8
    # the routed path is the dsm (the Euler solver refuses this theory)
    np.testing.assert_raises(ModelError, system.with_theory(b.shear_only(kappa=1e12)).check_exact)


def test_timoshenko_dsm_equals_converged_iie_fe_away_from_peaks():
    system = b.paper_setup(34.0, 7.2, 0.1, 45.0, x_supports=(0.05, L - 0.05)).with_theory(b.timoshenko())
    xf, xr = [0.0], [0.0, 0.1, 0.35, L]
    # lines away from the peaks (located on a dense grid; the FE peaks are shifted by its error)
    fg = np.linspace(10.0, 3600.0, 2000)
    a = np.abs(b.exact_frf_array(system, fg, xf, [0.0], "w", "w", "receptance")[:, 0, 0])
    peaks = fg[1:-1][(a[1:-1] > a[:-2]) & (a[1:-1] > a[2:])]
    f = np.geomspace(30.0, 3400.0, 16)
    f = f[np.min(np.abs(f[:, None] / peaks[None, :] - 1.0), axis=1) > 0.05]
    dirs = ["w", "w", "slope", "u"]
    H = b.exact_frf_array(system, f, xf, xr, "w", dirs, "receptance")
    h40 = b.fe_frf_array(system, f, xf, xr, 40, "w", dirs, "receptance")
    h80 = b.fe_frf_array(system, f, xf, xr, 80, "w", dirs, "receptance")
    ref = richardson(h40, h80, 2.0)  # the IIE's shear error is O(h^2)
    assert _rel(H, ref) < 1e-4, _rel(H, ref)
    assert _rel(H, h80) > 5 * _rel(H, ref)  # the FE converges to the dsm
    # and Timoshenko really differs from Euler here (the check is not vacuous)
    He = b.exact_frf_array(system.with_theory(b.euler()), f, xf, xr, "w", dirs, "receptance")
    assert _rel(He, H) > 1e-2


@pytest.mark.parametrize("tau", [None, 0.02])
def test_fractional_law_equals_the_system_frozen_at_each_line(tau):
    beam, sup = b.law_setup(FRAC, R=7.2, theta_deg=30.0, beam=BEAM, x_supports=(0.05, L - 0.05))
    system = b.BeamSystem(beam, sup)
    f = np.array([0.0, 35.0, 170.0, 480.0, 1999.0, 4100.0])
    xf, xr = [0.0, 0.3], [0.0, 0.1, L, 0.6]
    dirs = ["w", "w", "u", "slope"]
    H = b.exact_frf_array(system, f, xf, xr, "w", dirs, "accelerance", tau)
    for i, fi in enumerate(f):
        w0 = 2 * np.pi * fi - (0 if tau is None else 1j / tau)
        frozen = system.at(w0)  # constant supports: Euler exact solver (another formulation)
        ref = b.exact_frf_array(frozen, [fi], xf, xr, "w", dirs, "accelerance", tau)[0]
        np.testing.assert_allclose(H[i], ref, rtol=1e-9, atol=1e-10 * np.abs(ref).max())


def test_constant_valued_law_equals_hysteretic_paper_setup():
    gamma = 0.1
    law = b.FractionalLaw(KT, 1.0, 1e-3, 0.5, gamma)  # d = 1: k0 (1 + i gamma) at every frequency
    beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
    system = b.BeamSystem(beam, sup, b.timoshenko())
    assert system.is_frequency_dependent
    ref_sys = b.paper_setup(34.0, 7.2, gamma, 45.0).with_theory(b.timoshenko())
    f = np.linspace(0.0, 4000.0, 300)
    for tau in (None, 0.05):
        H = b.exact_frf_array(system, f, [0.0, 0.5], [0.0, 0.2, L], "w", ["w", "w", "u"], "accelerance", tau)
        ref = b.exact_frf_array(ref_sys, f, [0.0, 0.5], [0.0, 0.2, L], "w", ["w", "w", "u"], "accelerance", tau)
        assert _rel(H, ref) < 1e-11


def test_reciprocity_for_symmetric_supports():
    beam, sup = b.law_setup(FRAC, R=3.0, theta_deg=20.0, beam=BEAM, x_supports=(0.02, 0.85))
    system = b.BeamSystem(beam, sup, b.timoshenko())
    f = np.linspace(0.0, 5000.0, 200)
    x = [0.0, 0.02, 0.31, 0.6, L]
    for da in ("w", "u", "slope"):
        for db in ("w", "u", "slope"):
            H = b.exact_frf_array(system, f, x, x, da, db, "receptance")
            G = b.exact_frf_array(system, f, x, x, db, da, "receptance")
            np.testing.assert_allclose(H, np.swapaxes(G, 1, 2), rtol=1e-9, atol=1e-12 * np.nanmax(np.abs(H)))


def test_pinned_pinned_timoshenko_resonances_match_the_closed_form():
    """1/H of a driving point vanishes at the natural frequencies: secant on 1/H from 1 % off."""
    th = b.timoshenko()
    system = b.ideal_setup("pinned").with_theory(th)
    w_cf = b.pinned_pinned_omega(BEAM, th, 6)
    x = 0.137 * L  # not a node of modes 1-6
    for w in w_cf:
        def g(om):
            return 1.0 / b.exact_frf_array(system, [om / (2 * np.pi)], [x], [x], "w", "w", "receptance")[0, 0, 0]

        a, c = 0.99 * w, 1.01 * w
        ga, gc = g(a), g(c)
        for _ in range(30):
            d = c - gc.real * (c - a) / (gc.real - ga.real)
            a, ga, c, gc = c, gc, d, g(d)
            if abs(c - a) < 1e-13 * w:
                break
        assert abs(c / w - 1.0) < 1e-10, (w, c)


def test_zero_line_rigid_limits():
    """f = 0 of a free-free beam: the rigid-body accelerance, in closed form with rotary inertia."""
    free = b.ideal_setup("free")
    x = np.array([0.0, 0.3, L])
    m = BEAM.mass
    for th in (b.timoshenko(), b.shear_only(), b.rotary_only()):
        J = m * L**2 / 12 + th.rotary_inertia_per_length(BEAM) * L  # about the centre
        xc = x - L / 2
        ref = np.zeros((3, 3))  # responses [w(x0), psi(x1), u(x2)] per force w at x
        ref[0] = 1 / m + xc[0] * xc / J
        ref[1] = xc / J
        got = b.exact_frf_array(free.with_theory(th), [0.0], x, x, "w", ["w", "slope", "u"], "accelerance")[0]
        np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
        ua = b.exact_frf_array(free.with_theory(th), [0.0], [L], [0.0], "u", "u", "accelerance")[0, 0, 0]
        assert abs(ua - 1 / m) < 1e-12 / m
        assert np.all(np.isnan(b.exact_frf_array(free.with_theory(th), [0.0], x, x, "w", "w", "receptance")))
    # a supported Timoshenko beam: finite static receptance (= the limit of small f), zero accelerance
    sup = b.paper_setup(34.0, 7.2, 0.1).with_theory(b.timoshenko())
    assert np.all(b.exact_frf_array(sup, [0.0], x, x, "w", "w", "accelerance") == 0)
    r0 = b.exact_frf_array(sup, [0.0, 1e-3], x, x, "w", "w", "receptance")
    np.testing.assert_allclose(r0[0], r0[1], rtol=1e-9)


def test_loaded_and_driving_point_forms_agree_for_timoshenko_laws():
    beam, sup = b.law_setup(FRAC, R=7.2, theta_deg=45.0, beam=BEAM, x_supports=(0.05, L - 0.05))
    system = b.BeamSystem(beam, sup, b.timoshenko())
    f = np.linspace(0.0, 4000.0, 150)
    xr = [0.0, 0.1, 0.35, 0.6, L]
    dirs = ["w", "w", "w", "w", "u"]
    m = 0.012
    for tau in (None, 0.04):
        H = b.exact_frf_array(system, f, [0.0], xr, "w", dirs, "accelerance", tau)
        a = b.exact_driving_point_array(system, f, xr, dirs, "accelerance", tau)
        np.testing.assert_allclose(a, np.diagonal(b.exact_frf_array(system, f, xr, xr, dirs, dirs, "accelerance", tau),
                                                  axis1=1, axis2=2), rtol=1e-10)
        Hl = b.exact_loaded_frf_array(system, f, [0.0], xr, "w", dirs, "accelerance", tau, m)
        np.testing.assert_allclose(Hl, H / (1.0 + m * a)[:, :, None], rtol=1e-9,
                                   atol=1e-12 * np.nanmax(np.abs(H)))


def test_member_cache_is_keyed_by_theory_and_lines():
    from ematk.beam.dsm import nodal

    base = b.paper_setup(34.0, 7.2, 0.1, 45.0, x_supports=(0.05, L - 0.05))
    f = np.linspace(10.0, 3000.0, 100)  # cached from 64 lines on
    args = ([0.0], [0.0, 0.3, L], "w", ["w", "slope", "u"], "accelerance", 0.1)
    nodal._MEMBER_CACHE.clear()
    out = {}
    for th in (b.timoshenko(), b.shear_only(), b.timoshenko()):
        out.setdefault(th, []).append(b.exact_frf_array(base.with_theory(th), f, *args))
    assert len(nodal._MEMBER_CACHE) >= 2  # one entry per theory (and member lengths)
    nodal._MEMBER_CACHE.clear()
    for th, hs in out.items():
        fresh = b.exact_frf_array(base.with_theory(th), f, *args)
        for h in hs:
            np.testing.assert_array_equal(h, fresh)
    assert _rel(out[b.timoshenko()][0], out[b.shear_only()][0]) > 1e-4


@pytest.mark.parametrize("ends", ["roller", "clamped", "pinned", "pinned-roller"])
def test_ideal_constraints_euler_dsm_equals_exact(ends):
    system = b.ideal_setup(ends, theta_deg=30.0, x_supports=(0.0, 0.8))
    system = system.with_supports(list(system.supports) + [
        b.Support.inclined(5.0, 2.0, theta_deg=20.0, gamma=0.2, beam=BEAM, x=0.4)])
    f = np.concatenate([[0.0], np.linspace(3.0, 4000.0, 120)])
    xf, xr = np.array([0.3, L]), np.array([0.0, 0.1, 0.8, L])
    ref = b.exact_frf_array(system, f, xf, xr, ["w", "u"], ["w", "slope", "u", "w"], "accelerance", 0.1)
    got = frf_lines(system, f, xf, xr, np.array([1, 0]), np.array([1, 2, 0, 1]), "accelerance", 0.1, False)
    # relative to the largest response (some outputs are identically zero: constrained or decoupled)
    assert np.max(np.abs(got - ref)) < 1e-10 * np.max(np.abs(ref))
