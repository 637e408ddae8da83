"""Sweeps on dsm systems (Timoshenko theory, laws, general supports): warm starts by Newton from the
previous roots (``dsm_refine``) and shapes batched over the modes.

References: the full counted solve at every value (Wittrick-Williams / argument principle), the
mode-by-mode shapes of ``DSMModes.shapes`` and the FE sweep.
"""

from __future__ import annotations

import numpy as np

import ematk.beam as b
from ematk.beam import sweep as sw_mod
from ematk.beam.dsm.shapes import batched_shapes
from ematk.beam.sweep import sweep_modes

BEAM = b.Beam.paper()
L = BEAM.L


def _build(k):
    return b.paper_setup(k, 7.2, 0.1).with_theory(b.timoshenko())


def test_dsm_sweep_warm_start_equals_full_counted_solves():
    kbars = np.geomspace(1.0, 1000.0, 16)
    warm = sweep_modes(_build, kbars, 6, warm_start=True, verify_every=6)
    cold = sweep_modes(_build, kbars, 6, warm_start=False)
    np.testing.assert_allclose(warm.lambda2, cold.lambda2, rtol=1e-9)
    assert cold.complete.all() and cold.n_full == kbars.size
    assert warm.n_full <= 5  # the first two values (no secant predictor yet), the verified ones
    # counted where verified (first, every 6th and last value), continued elsewhere
    assert warm.complete[[0, 6, 12, 15]].all() and not warm.complete[2:6].any()
    assert warm.mac.min() > 0.8


def test_dsm_sweep_falls_back_to_full_solves_when_newton_fails(monkeypatch):
    calls = []

    def failing(system, lam_prev, n_samples, energies):
        calls.append(1)
        return None

    monkeypatch.setattr(sw_mod, "_dsm_continue", failing)
    kbars = np.array([3.0, 10.0, 30.0])
    warm = sweep_modes(_build, kbars, 4, warm_start=True)
    cold = sweep_modes(_build, kbars, 4, warm_start=False)
    assert calls and warm.n_full == cold.n_full == 3
    np.testing.assert_allclose(warm.lambda2, cold.lambda2, rtol=1e-12)


def test_batched_shapes_equal_the_mode_by_mode_shapes():
    x = np.concatenate([np.linspace(0.0, L, 23), [0.05, L - 0.05, 0.3]])
    law = b.FractionalLaw(34.0 * BEAM.flexural_stiffness_scale, 3.0, 2e-4, 0.45, 0.0)
    G = np.array([[5.0, 0.8, 0.0], [-0.8, 1.0, 0.02], [0.0, 0.0, 0.01 * L**2]])
    systems = [
        _build(34.0),
        b.BeamSystem(BEAM, (b.MatrixSupport(0.05, terms=[(law, G)]), b.MatrixSupport(L - 0.05, terms=[(law, G.T)])),
                     b.timoshenko()),
        b.BeamSystem(BEAM, (), b.timoshenko()),  # free-free: rigid-body zeros
    ]
    for s in systems:
        m = b.exact_modes(s, n_modes=7)
        for side in ("right", "left"):
            a = np.asarray(m.shapes(x, side=side))
            c = np.asarray(batched_shapes(m, x, side=side))
            assert np.abs(a - c).max() <= 1e-12 * np.abs(a).max()
    assert m.n_rigid == 3


def test_law_sweep_warm_start_equals_full_argument_counted_solves():
    """Fractional mounts, stiffness scale swept: Newton from the previous law roots = the full law
    solve (frozen counted problem, homotopy, argument-principle count) at every value."""
    kt = BEAM.flexural_stiffness_scale

    def build(k):
        law = b.FractionalLaw(k * kt, 3.0, 2e-4, 0.45, 0.0)
        beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
        return b.BeamSystem(beam, sup, b.timoshenko())

    vals = np.geomspace(10.0, 100.0, 6)
    warm = sweep_modes(build, vals, 5, warm_start=True)
    cold = sweep_modes(build, vals, 5, warm_start=False)
    np.testing.assert_allclose(warm.lambda2, cold.lambda2, rtol=1e-9)
    assert cold.complete.all() and warm.n_full <= 3 < cold.n_full  # first, second (no predictor yet), last
    assert np.all(np.isnan(warm.eta_norm)) and warm.eta.max() > 0.1
