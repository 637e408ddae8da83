"""Mode tracking over kbar sweeps (Figs. 6, 9, 10): continuity through crossings."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from ematk.beam import Beam, paper_setup
from ematk.beam.sweep import SweepResult, mac_matrix, sweep_modes
from ematk.errors import ModelError

BEAM = Beam.paper()


def rod_on_springs_f(kbar: float) -> float:
    """First axial mode of a rod with axial springs k_t at both ends [Hz] (R = 1: uncoupled).

    ``u = cos(beta (x - L/2))``, ``EA beta tan(beta L / 2) = k``.
    """
    k = kbar * BEAM.EI / BEAM.L**3
    g = lambda b: BEAM.EA * b * np.tan(b * BEAM.L / 2) - k  # noqa: E731
    b = brentq(g, 1e-12, (np.pi - 1e-9) / BEAM.L)
    return b * BEAM.c_axial / (2 * np.pi)


def test_mac_matrix_known_values() -> None:
    """Hand-computed MACs: 1/2 between [1, 0] and [1, 1]; the conjugate of the first shape
    enters (a = [1, i] against itself is 1, against conj(a) = [1, -i] it is 0: a^H conj(a)
    = 1 + (-i)(-i) = 0); orthogonal shapes 0; a complex multiple 1."""
    a = np.array([[1.0, 1j]])
    M = mac_matrix(np.array([[1.0, 0.0], [1.0, 1j], [0.0, 1.0]]), np.array([[1.0, 1.0], [1.0, 1j], [1.0, -1j]]))
    expected = np.array([[0.5, 0.5, 0.5], [0.5, 1.0, 0.0], [0.5, 0.5, 0.5]])
    np.testing.assert_allclose(M, expected, rtol=0, atol=1e-15)
    assert mac_matrix(a, a.conj())[0, 0] < 1e-30  # without the conjugate this pair would give 1
    assert mac_matrix(np.array([[1.0, 0.0]]), np.array([[0.0, 2.0]]))[0, 0] == 0.0
    np.testing.assert_allclose(mac_matrix(a, (2 - 1j) * a), [[1.0]], rtol=1e-15)


def test_mac_matrix_equals_explicit_sum_and_modal_mac() -> None:
    """Against the definition written out element by element, and the shared ematk.modal.mac.mac."""
    from ematk.modal.mac import mac

    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 20)) + 1j * rng.normal(size=(3, 20))
    B = rng.normal(size=(4, 20)) + 1j * rng.normal(size=(4, 20))
    ref = np.empty((3, 4))
    for i in range(3):
        for j in range(4):
            num = abs(sum(np.conj(A[i, k]) * B[j, k] for k in range(20))) ** 2
            ref[i, j] = num / (np.sum(np.abs(A[i]) ** 2) * np.sum(np.abs(B[j]) ** 2))
    M = mac_matrix(A, B)
    np.testing.assert_allclose(M, ref, rtol=1e-12)
    assert 0 < M.min() and M.max() < 0.5  # random shapes: neither the trivial 0 nor 1
    np.testing.assert_array_equal(M, mac(A, B))  # (3, 20) vs (4, 20): rows are modes, no layout question


def test_uncoupled_axial_mode_tracked_through_crossings() -> None:
    """R = 1: the axial mode climbs through the flexural modes; tracking keeps it."""
    kbars = np.logspace(-1, 4.5, 90)
    res = sweep_modes(lambda k: paper_setup(k, 1.0, 0.05), kbars, 5, model="fe", n_elements=24, energies=True)
    assert res.f_hz.shape == (90, 5)
    # at low kbar modes 1, 2 (axial, bounce) are degenerate; pick the axial one by its energy
    axial = int(np.nanargmin(res.bending_ratio[-1]))
    # (near-rigid modes carry almost no strain energy, so the ratio is only meaningful higher up)
    assert np.all(res.bending_ratio[:, axial][kbars > 30] < 1e-6)
    want = np.array([rod_on_springs_f(k) for k in kbars])
    assert np.max(np.abs(res.f_hz[:, axial] / want - 1)) < 1e-3
    # it really crossed flexural modes: its rank in frequency order changes by >= 2
    assert res.order[-1, axial] - res.order[np.argmax(kbars > 1), axial] >= 2
    # every link between consecutive values is a clear shape match
    assert res.mac.min() > 0.8
    # tracked curves are smooth in log-log (no jumps between branches)
    lf = np.log(res.f_hz[kbars > 1])
    assert np.max(np.abs(np.diff(lf, 2, axis=0))) < 0.05
    # ... whereas re-sorting by frequency would have kinks at the crossings
    lf_sorted = np.sort(lf, axis=1)
    assert np.max(np.abs(np.diff(lf_sorted, 2, axis=0))) > 2 * np.max(np.abs(np.diff(lf, 2, axis=0)))


def test_rigid_modes_take_support_loss_factor_at_low_kbar() -> None:
    """Fig. 9a: eta / gamma -> 1 for the rigid-body modes as kbar -> 0."""
    res = sweep_modes(lambda k: paper_setup(k, 10.0, 0.1), np.logspace(-3, 3, 40), 6, model="fe")
    assert np.allclose(res.eta_norm[0, :3], 1.0, atol=1e-4)
    assert np.all(res.eta_norm[-1, 3:] < 1.0)
    d = SweepResult.from_dict(res.to_dict())
    assert np.array_equal(d.lambda2, res.lambda2)


def test_exact_sweep_warm_start_matches_full_solves_and_fe() -> None:
    kbars = np.logspace(0, 3, 30)
    b = lambda k: paper_setup(k, 7.2, 0.1)  # noqa: E731
    warm = sweep_modes(b, kbars, 5, model="exact", warm_start=True, verify_every=6, energies=True)
    cold = sweep_modes(b, kbars, 5, model="exact", warm_start=False, energies=True)
    assert np.allclose(warm.lambda2, cold.lambda2, rtol=1e-8)
    assert np.allclose(warm.bending_ratio, cold.bending_ratio, rtol=1e-6, atol=1e-9)
    assert np.all((cold.bending_ratio > 0) & (cold.bending_ratio <= 1))
    assert warm.n_full < cold.n_full
    assert cold.complete.all()
    fe = sweep_modes(b, kbars, 5, model="fe", n_elements=36)
    assert np.max(np.abs(fe.f_hz / cold.f_hz - 1)) < 2e-3
    assert np.array_equal(fe.order, cold.order)


def test_bad_arguments() -> None:
    with pytest.raises(ModelError):
        sweep_modes(lambda k: paper_setup(k, 7.2, 0.1), [], 3, model="fe")
    with pytest.raises(ModelError):
        sweep_modes(lambda k: paper_setup(k, 7.2, 0.1), [1.0, 2.0], 3, model="magic")


# --- sweeps beyond the paper: Timoshenko theory and support laws (issue 13) -----------------------
def _in_per_point(tracked: np.ndarray, per_point: np.ndarray, rtol: float) -> None:
    """Every tracked eigenvalue is one of the per-point solve's, and no two share one."""
    d = np.abs(tracked[:, None] - per_point[None, :]) / np.abs(per_point)[None, :]
    j = np.argmin(d, axis=1)
    assert np.all(d[np.arange(tracked.size), j] < rtol)
    assert np.unique(j).size == tracked.size


def test_timoshenko_sweep_fe_and_exact_against_per_point_solves() -> None:
    """kbar sweep of a Timoshenko system through the FE and through exact_modes (the dsm): each
    point equals an independent per-point solve, and the two models agree (measured 1.8e-4 in f,
    8e-6 in eta with 30 elements)."""
    from ematk.beam import exact_modes, fe_modes, timoshenko

    kbars = np.array([3.0, 30.0])
    build = lambda k: paper_setup(k, 7.2, 0.1).with_theory(timoshenko())  # noqa: E731
    fe = sweep_modes(build, kbars, 4, model="fe", n_elements=30)
    ex = sweep_modes(build, kbars, 4, model="exact")
    for i, k in enumerate(kbars):
        _in_per_point(fe.lambda2[i], fe_modes(build(k), n_elements=30, n_modes=8).lambda2, 1e-12)
        _in_per_point(ex.lambda2[i], exact_modes(build(k), n_modes=8).lambda2, 1e-9)
    assert np.max(np.abs(fe.f_hz / ex.f_hz - 1)) < 5e-4
    assert np.max(np.abs(fe.eta - ex.eta)) < 5e-4
    np.testing.assert_allclose(fe.eta_norm, fe.eta / 0.1, rtol=1e-12)
    # energies on the dsm (dsm_energies, shear counted with bending as the FE's bending_ratio)
    fe_e = sweep_modes(build, kbars, 4, model="fe", n_elements=30, energies=True)
    ex_e = sweep_modes(build, kbars, 4, model="exact", energies=True)
    assert np.max(np.abs(ex_e.bending_ratio - fe_e.bending_ratio)) < 1e-3


def test_law_parameter_sweep_fe_against_per_point_solves() -> None:
    """Sweep of a Maxwell law's stiffness scale on a Timoshenko beam (FE law modes, state
    augmentation): each point equals an independent per-point solve; without ``gamma`` the
    normalised loss factor is NaN (a law has no single loss factor)."""
    from ematk.beam import BeamSystem, MaxwellLaw, fe_modes, law_setup, timoshenko

    kt = BEAM.flexural_stiffness_scale

    def build(k: float):
        law = MaxwellLaw(k * kt, (k * kt, 0.5 * k * kt), (1e-3, 1e-4))
        beam, sup = law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
        return BeamSystem(beam, sup, timoshenko())

    vals = np.array([3.0, 10.0, 30.0])
    sw = sweep_modes(build, vals, 4, model="fe", n_elements=12, energies=True)
    for i, k in enumerate(vals):
        _in_per_point(sw.lambda2[i], fe_modes(build(k), n_elements=12, n_modes=8).lambda2, 1e-12)
    assert np.all(np.isnan(sw.eta_norm)) and np.all(sw.eta > 0)
    assert np.all((sw.bending_ratio > 0.5) & (sw.bending_ratio <= 1.0))
    assert sw.mac.min() > 0.8
