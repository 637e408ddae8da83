"""The compiled counted eigen-solve of the dsm (issue 13 item 4) gives the reference path's results.

``ematk.beam.dsm.modes._FAST`` selects the compiled stages (:mod:`ematk.beam.dsm.rootkernels`:
adaptive count isolation, per-root Newton, null vectors and normalisation) or the numpy reference
path (128-line count grid, batched Newton rounds, numpy assembly).  Compared here: the two paths on
random systems (frequencies and loss factors to 1e-10, the residues ``Psi_r(x) Psi~_r(x')`` of the
modal expansion, ``complete``), and, independently of both, the closed-form pinned-pinned
Timoshenko frequencies (the fast path is the default, so ``test_dsm_modes.py`` checks it against
the Timoshenko IIE FE extrapolated in the mesh too).  No timing here
(``benchmarks/bench_beam.py --dsm-only``).  The random supports here have ``kbar >= 1``: on very
soft supports (``kbar`` ~ 0.05-1) the near-rigid modes below ~15 Hz are determined by ``det D = 0``
only to ~1e-9..4e-8 relative (the reference path's own Newton, restarted 1e-7 away, lands that far
from its answer), and the two paths differ by as much (measured worst 1.5e-8 in f on 200 random
systems with ``kbar`` in 0.1-1e5; 182 of them within 1e-10).
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm import count as dsm_count
from ematk.beam.dsm import modes as dsm_modes_mod
from ematk.beam.dsm.newton import _pole_free_nodes, newton_roots, newton_roots_fast
from ematk.beam.dsm.nodal import nodal_model

BEAM = b.Beam.paper()
L = BEAM.L
X = np.linspace(0.0, L, 7)
THEORIES = (b.timoshenko(), b.shear_only(), b.rotary_only(), b.timoshenko(kappa=0.5, nu=0.25))


def _random_system(seed):
    rng = np.random.default_rng(seed)
    x1 = rng.uniform(0, 0.2) * L if seed % 2 else 0.0
    x2 = L - (rng.uniform(0, 0.2) * L if seed % 3 else 0.0)
    s = b.paper_setup(10 ** rng.uniform(0, 4), 10 ** rng.uniform(-1, 1.5), rng.uniform(0, 0.3),
                      theta_deg=rng.uniform(0, 90), x_supports=(x1, x2))
    kw = {"n_modes": int(rng.integers(3, 14))} if seed % 2 else {"f_max": float(rng.uniform(500, 4000))}
    return s.with_theory(THEORIES[seed % 4]), kw


def _solve(system, kw, fast):
    saved = dsm_modes_mod._FAST
    dsm_modes_mod._FAST = fast
    try:
        return b.exact_modes(system, **kw)
    finally:
        dsm_modes_mod._FAST = saved


def _residues(m):
    """``Psi_r(x) Psi~_r(x')`` of w and u at the points X, per mode (invariant under the vectors' scaling)."""
    r, lft = m.shapes(X), m.shapes(X, side="left")
    a = np.concatenate([r.w, r.u], axis=1)
    c = np.concatenate([lft.w, lft.u], axis=1)
    return a[:, :, None] * c[:, None, :]


def _assert_same(fast, ref):
    assert fast.complete == ref.complete
    assert fast.n_rigid == ref.n_rigid
    assert fast.lambda2.shape == ref.lambda2.shape
    nz = np.abs(ref.lambda2) > 0
    np.testing.assert_allclose(fast.f_hz[nz], ref.f_hz[nz], rtol=1e-10, atol=0)
    assert np.max(np.abs(fast.eta - ref.eta)) <= 1e-10
    pf, pr = _residues(fast), _residues(ref)
    scale = np.max(np.abs(pr), axis=(1, 2))
    assert np.max(np.max(np.abs(pf - pr), axis=(1, 2)) / scale) < 1e-7


@pytest.mark.parametrize("seed", range(8))
def test_fast_counted_path_equals_the_reference_path(seed):
    system, kw = _random_system(seed)
    fast, ref = _solve(system, kw, True), _solve(system, kw, False)
    assert ref.complete, ref.counts
    assert "Wittrick-Williams" in fast.counts["reason"]
    _assert_same(fast, ref)
    assert fast.counts["root_check_ok"]


@pytest.mark.parametrize("ends, xs", [("pinned", (0.05, 0.86)), ("free", (0.05, 0.86)), ("roller", (0.05, 0.86)),
                                      ("clamped", None)])
def test_fast_path_on_ideal_ends(ends, xs):
    # clamped at both ends: no free unknown at the end nodes (the static nullity of an empty matrix is 0)
    system = b.ideal_setup(ends, x_supports=xs).with_theory(b.timoshenko())
    _assert_same(_solve(system, {"f_max": 3500.0}, True), _solve(system, {"f_max": 3500.0}, False))


def test_fast_pinned_pinned_equals_the_closed_form():
    th = b.timoshenko()
    m = _solve(b.ideal_setup("pinned").with_theory(th), {"f_max": 2500.0}, True)  # below the first axial mode
    w = b.pinned_pinned_omega(BEAM, th, 6)
    w = w[w / (2 * np.pi) <= 2500.0]
    assert m.complete, m.counts
    np.testing.assert_allclose(m.omega, w, rtol=1e-10)
    # undamped: the shapes are real (the left vector is the right one for symmetric supports)
    sh = m.shapes(X)
    assert np.max(np.abs(sh.w.imag)) <= 1e-12 * np.max(np.abs(sh.w))


def test_kernel_brackets_hold_the_reference_roots():
    system = b.paper_setup(34.0, 7.2, 0.1).with_theory(b.timoshenko())
    beam = system.beam
    omega_hi = 2 * np.pi * 4000.0
    m_c = dsm_count.undamped_model(nodal_model(system, _pole_free_nodes(system, 1.3 * omega_hi)))
    lo, hi, iso, n_tot = dsm_count.bracket_roots_fast(m_c, omega_hi, 0)
    lo_r, hi_r, iso_r, n_tot_r = dsm_count.bracket_roots(m_c, omega_hi, 0)
    assert n_tot == n_tot_r and lo.size == lo_r.size and iso.all() and iso_r.all()
    assert np.all(hi - lo <= dsm_count._BISECT_RTOL * hi)
    # the count at the bracket ends (numpy reference count)
    np.testing.assert_array_equal(dsm_count.ww_count(m_c, lo), np.arange(lo.size))
    np.testing.assert_array_equal(dsm_count.ww_count(m_c, hi), np.arange(1, lo.size + 1))
    # Newton (kernel and numpy) from both brackets lands on the same undamped roots
    sh_of = beam.mu * beam.L**4 / beam.EI
    r1, c1 = newton_roots_fast(m_c, ((0.5 * (lo + hi)) ** 2 * sh_of).astype(complex))
    r2, c2 = newton_roots(m_c, ((0.5 * (lo_r + hi_r)) ** 2 * sh_of).astype(complex))
    assert c1.all() and c2.all()
    np.testing.assert_allclose(r1, r2, rtol=1e-11)
    w = np.sqrt(r1.real / sh_of)
    assert np.all((w >= lo) & (w <= hi))


def test_a_root_failing_the_check_reruns_the_reference_path(monkeypatch):
    system, kw = _random_system(1)
    ref = _solve(system, kw, False)
    calls = []
    orig = dsm_modes_mod._counted_modes

    def spy(*a, **k):
        calls.append(k.get("fast"))
        return orig(*a, **k)

    monkeypatch.setattr(dsm_modes_mod, "_counted_modes", spy)
    monkeypatch.setattr(dsm_modes_mod, "_ROOT_CHECK", -1.0)  # no root passes
    monkeypatch.setattr(dsm_modes_mod, "_ROOT_CHECK_FLOOR", -1.0)
    got = _solve(system, kw, True)
    assert calls == [None, False]
    _assert_same(got, ref)
