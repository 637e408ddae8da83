"""Identification of the paper beam's supports from synthetic hammer tests.

Truth: an independent 240-element FE model (tests/update/_fe_truth.py), not
the exact model that is updated, so the tests are no inverse crime.
"""

from __future__ import annotations

import math
import pickle
import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from _beam_data import X_SUPPORTS, draw_truth, noisy_test
from _fe_truth import A0, E0, I0, L0, RHO0, dense_accelerance, truth_accelerance

from ematk.update import (
    PaperBeamBuilder,
    UpdateResult,
    UpdateWarning,
    rigid_body_frequencies,
    rigid_body_start,
    update,
)

MASS = RHO0 * A0 * L0
EI = E0 * I0
SEEDS = list(range(8))


# ------------------------------------------------------------ the truth model
def test_fe_truth_block_solver_matches_dense_solve():
    f = np.geomspace(2, 3500, 40)
    a = truth_accelerance(f, 30.0, 5.0, 0.1, n_elements=40)
    b = dense_accelerance(f, 30.0, 5.0, 0.1, n_elements=40)
    assert np.max(np.abs(a - b) / np.abs(b)) < 1e-6


@pytest.mark.parametrize("kbar,R,gamma", [(1.0, 3.0, 0.05), (1000.0, 20.0, 0.02)])
def test_fe_truth_converged_to_exact_model(kbar, R, gamma):
    """The 240-element truth differs from the exact model far less than the 2 % noise."""
    f = np.geomspace(2, 3500, 800)
    b = PaperBeamBuilder(x_force=0.0, x_response=0.1, x_supports=X_SUPPORTS)
    exact = b({"kbar": kbar, "R": R, "gamma": gamma}, f)
    rel = {}
    for n_el in (60, 240):
        fe = truth_accelerance(f, kbar, R, gamma, x_supports=X_SUPPORTS, n_elements=n_el)
        rel[n_el] = np.abs(fe - exact) / np.abs(exact)
    assert np.median(rel[240]) < 1e-5
    assert np.percentile(rel[240], 99) < 2e-3
    # converging with the mesh where discretisation error matters (peaks, high frequencies)
    assert np.percentile(rel[240], 99) < 0.2 * np.percentile(rel[60], 99)


# --------------------------------------------------------------- rigid body
def test_rigid_body_frequencies_equal_eq36_for_end_supports():
    for kbar, R in [(1.0, 1.0), (34.0, 7.2), (5.0, 20.0)]:
        kt = kbar * EI / L0**3
        f = rigid_body_frequencies(MASS, L0, kt, R, 45.0, (0.0, L0))
        s = EI / (MASS * L0**3) * kbar
        w13 = [2 * s * (R + 1 - math.sqrt(R * R - R + 1)), 2 * s * (R + 1 + math.sqrt(R * R - R + 1))]
        w2 = s * (R + 1)
        expect = np.sort(np.sqrt([w13[0], w2, w13[1]])) / (2 * np.pi)
        np.testing.assert_allclose(f, expect, rtol=1e-12)


def test_rigid_body_start_inverts_the_rigid_model():
    kt = 12.0 * EI / L0**3
    f3 = rigid_body_frequencies(MASS, L0, kt, 7.0, 45.0, X_SUPPORTS)
    kbar, R = rigid_body_start(f3, MASS, L0, EI, 45.0, X_SUPPORTS)
    assert kbar == pytest.approx(12.0, rel=0.01)
    assert R == pytest.approx(7.0, rel=0.02)  # 200-point grid in R


def test_start_values_from_soft_supports_are_close():
    """For soft supports the rigid-body start is already near the truth (no hand tuning)."""
    truth = {"kbar": 3.0, "R": 6.0, "gamma": 0.15}
    frf = noisy_test(truth, seed=0)
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    sv = b.start_values(frf.f, frf.data)
    assert sv["kbar"] == pytest.approx(truth["kbar"], rel=0.15)
    assert sv["R"] == pytest.approx(truth["R"], rel=0.3)
    assert sv["gamma"] == pytest.approx(truth["gamma"], rel=0.3)


# --------------------------------------------------------- identification
@pytest.mark.parametrize("seed", SEEDS)
def test_update_recovers_random_supports(seed):
    """2 % noise + coherence dips, FE truth, exact model, default start: kbar, R within 1 %, gamma within 2 %."""
    truth = draw_truth(seed)
    frf = noisy_test(truth, seed)
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    assert b.x_response.tolist() == [0.1] and b.x_force.tolist() == [0.0]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UpdateWarning)
        r = update(frf, b, progress=False)
    err = {k: r.values[k] / truth[k] - 1 for k in truth}
    assert abs(err["kbar"]) < 0.01, (truth, r.values)
    assert abs(err["R"]) < 0.01, (truth, r.values)
    assert abs(err["gamma"]) < 0.02, (truth, r.values)
    assert r.success and not r.warnings
    assert r.frac_mean > 0.99
    # test versus updated model (Fig. 4/5 type): residual per octave band at the noise level
    res_bands = [b["residual"] for b in r.band_residuals[0]]
    assert np.median(res_bands) < 0.05, res_bands
    assert r.model_frf[0].shape == frf.shape and r.model_frf[0].kind == "accelerance"
    assert set(r.stderr) == {"kbar", "R", "gamma"}
    report = r.fit_report()
    assert "kbar:" in report and "gamma:" in report and "FRAC" in report


def test_update_several_frfs_and_response_from_geometry():
    truth = draw_truth(11)
    frf = noisy_test(truth, 11, f=np.geomspace(2, 3500, 800), x_response=(0.1, 0.5))
    a = frf.select(response=["3Z+"])
    c = frf.select(response=["4Z+"])
    ba = PaperBeamBuilder.from_frf(a, x_supports=X_SUPPORTS)
    bc = PaperBeamBuilder.from_frf(c, x_supports=X_SUPPORTS)
    assert bc.x_response.tolist() == [0.5]
    r = update([a, c], [ba, bc], progress=False)
    for k, tol in (("kbar", 0.01), ("R", 0.01), ("gamma", 0.02)):
        assert r.values[k] == pytest.approx(truth[k], rel=tol), k
    assert len(r.frac) == 2


def test_modal_objective_recovers_supports():
    """Modal residual (f, eta, 1 - MAC) against modes of a fine FE model at three response points."""
    from ematk.beam import paper_setup
    from ematk.beam.fe import fe_modes
    from ematk.modal import ModalTable

    truth = {"kbar": 40.0, "R": 8.0, "gamma": 0.12}
    xr = np.array([0.1, 0.3, 0.6])
    md = fe_modes(paper_setup(**truth, x_supports=X_SUPPORTS), n_elements=40, f_max=3000.0)
    keep = md.f_hz > 0
    W = md.shapes(xr).w  # (n_modes, 3)
    target = ModalTable(lambda2=md.lambda2[keep], shapes=W[keep].T, dofs=["3Z+", "4Z+", "5Z+"])  # (n_dof, n_modes)
    frf = noisy_test(truth, 0, f=np.geomspace(2, 3500, 400), x_response=tuple(xr))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    with warnings.catch_warnings():
        # 10 frequencies, 10 loss factors and 10 MACs from 3 DOFs: kbar and R correlate (|r| ~ 0.97)
        warnings.simplefilter("ignore", UpdateWarning)
        # each modal evaluation is a root search: polish from the data-driven (rigid-body) start only
        r = update(frf, b, objective="modal", modal_test=target, progress=False, global_stage=None)
    for k, tol in (("kbar", 0.01), ("R", 0.01), ("gamma", 0.02)):
        assert r.values[k] == pytest.approx(truth[k], rel=tol), k


# ------------------------------------------------------ unidentifiability
def test_isotropic_supports_make_theta_unidentifiable():
    """R = 1: the inclination has no effect, and (kbar, R, theta) trade off -> warning."""
    truth = {"kbar": 50.0, "R": 1.0, "gamma": 0.1}
    frf = noisy_test(truth, 3, f=np.geomspace(2, 3500, 400))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    p = b.default_params(vary=("kbar", "R", "gamma", "theta"))
    with pytest.warns(UpdateWarning, match="not identifiable|correlated|standard errors"):
        r = update(frf, b, p, progress=False, n_starts=16, max_nfev=60)
    assert r.warnings


def test_band_without_modes_warns():
    """Below every resonance only one complex static compliance is seen: kbar and R trade off."""
    truth = {"kbar": 200.0, "R": 8.0, "gamma": 0.1}
    frf = noisy_test(truth, 4, f=np.geomspace(2, 3500, 600))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    with pytest.warns(UpdateWarning, match="not identifiable|correlated"):
        r = update(frf, b, band=(2.0, 10.0), progress=False, n_starts=16, max_nfev=60)
    assert any("kbar" in w and "R" in w for w in r.warnings)


# ------------------------------------------------------------ execution
def test_builder_pickles_and_executors_match_serial():
    truth = draw_truth(5)
    frf = noisy_test(truth, 5, f=np.geomspace(2, 3500, 300))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    b2 = pickle.loads(pickle.dumps(b))
    f = frf.f[:50]
    np.testing.assert_array_equal(b2(truth, f), b(truth, f))
    kw = dict(progress=False, n_starts=4, n_local=1)
    serial = update(frf, b, **kw)
    with ThreadPoolExecutor(2) as ex:
        thr = update(frf, b, executor=ex, **kw)
    with ProcessPoolExecutor(2) as ex:
        prc = update(frf, b, executor=ex, **kw)
    for k in ("kbar", "R", "gamma"):
        assert thr.values[k] == serial.values[k]
        assert prc.values[k] == serial.values[k]
    assert prc.nfev == serial.nfev


def test_fe_model_update_and_result_store_roundtrip():
    """The FE model (paper's 18 elements) as the updated model; local polish from a 10 % off start."""
    truth = draw_truth(2)
    frf = noisy_test(truth, 2, f=np.geomspace(2, 3500, 150))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS, model="fe", n_elements=18)
    start = {"kbar": 1.1 * truth["kbar"], "R": 0.9 * truth["R"], "gamma": 1.1 * truth["gamma"]}
    r = update(frf, b, progress=False, start=start, global_stage=None)
    # an 18-element mesh has its own discretisation error: a few per cent on kbar and R
    for k, tol in (("kbar", 0.05), ("R", 0.05), ("gamma", 0.05)):
        assert r.values[k] == pytest.approx(truth[k], rel=tol), k
    back = UpdateResult.from_dict(r.to_dict())
    assert back.values == r.values and back.nfev == r.nfev
    assert back.model_frf[0] == r.model_frf[0]
    assert r.modal_table is not None
    np.testing.assert_array_equal(back.modal_table.lambda2, r.modal_table.lambda2)


def test_from_frf_maps_dof_directions_and_signs():
    from ematk import FRF
    from ematk.beam import exact_frf_array, paper_setup

    f = np.geomspace(5, 2000, 30)
    frf = FRF(f, np.ones((30, 2, 1)), ["3Z-", "4X+"], ["1Z+"], kind="mobility",
              metadata={"nodes": {1: [0.0, 0, 0], 3: [0.2, 0, 0], 4: [0.5, 0, 0]}})
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    vals = {"kbar": 20.0, "R": 4.0, "gamma": 0.1}
    h = b(vals, f)
    sysm = paper_setup(20.0, 4.0, 0.1, x_supports=X_SUPPORTS)
    w = exact_frf_array(sysm, f, [0.0], [0.2], force_dir="w", response_dir="w", kind="mobility")
    u = exact_frf_array(sysm, f, [0.0], [0.5], force_dir="w", response_dir="u", kind="mobility")
    np.testing.assert_allclose(h[:, 0, 0], -w[:, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(h[:, 1, 0], u[:, 0, 0], rtol=1e-12)
    with pytest.raises(Exception, match="node 9"):
        PaperBeamBuilder.from_frf(FRF(f, np.ones(30), ["9Z+"], ["1Z+"], metadata={"nodes": {1: [0, 0, 0]}}))


def test_separate_end_loss_factors():
    """gamma and gamma2 (second support) recovered separately from responses near both ends."""
    truth = {"kbar": 60.0, "R": 5.0, "gamma": 0.08}
    g2 = 0.2
    f = np.geomspace(2, 3500, 400)
    from _fe_truth import truth_accelerance as ta

    from ematk import FRF

    H = ta(f, truth["kbar"], truth["R"], truth["gamma"], x_supports=X_SUPPORTS, x_response=(0.1, 0.8), gamma2=g2)
    rng = np.random.default_rng(3)
    H = H * (1 + 0.02 * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2))
    frf = FRF(f, H, ["3Z+", "4Z+"], ["1Z+"], metadata={"nodes": {1: [0.0, 0, 0], 3: [0.1, 0, 0], 4: [0.8, 0, 0]}})
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    p = b.default_params(vary=("kbar", "R", "gamma", "gamma2"))
    assert p["gamma2"].expr is None and p["gamma2"].vary
    r = update(frf, b, p, progress=False, n_starts=16)
    assert r.values["gamma"] == pytest.approx(truth["gamma"], rel=0.03)
    assert r.values["gamma2"] == pytest.approx(g2, rel=0.03)
    assert r.values["kbar"] == pytest.approx(truth["kbar"], rel=0.01)


@pytest.mark.parametrize("theta", [45.0, 30.0])
def test_R_inverse_symmetry_behind_the_R_bound(theta):
    """w-w FRFs are invariant under (kbar, R, theta) -> (kbar R, 1/R, 90 - theta): why R >= 1 by default."""
    b = PaperBeamBuilder(x_force=0.0, x_response=[0.1, 0.5], x_supports=X_SUPPORTS)
    f = np.geomspace(5, 3000, 50)
    a = b({"kbar": 10.0, "R": 4.0, "gamma": 0.1, "theta": theta}, f)
    c = b({"kbar": 40.0, "R": 0.25, "gamma": 0.1, "theta": 90.0 - theta}, f)
    np.testing.assert_allclose(c, a, rtol=1e-10)
    assert b.default_params()["R"].min == 1.0


def test_differential_evolution_global_stage():
    truth = draw_truth(9)
    frf = noisy_test(truth, 9, f=np.geomspace(2, 3500, 600))
    b = PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS)
    r = update(frf, b, progress=False, global_stage="de")
    for k, tol in (("kbar", 0.01), ("R", 0.01), ("gamma", 0.02)):
        assert r.values[k] == pytest.approx(truth[k], rel=tol), k
    assert r.nfev_stages["global"] > 100 and r.nfev_stages["local"] == 0


def test_accelerometer_mass_loading_matches_fe_point_mass():
    """Roving accelerometer of 20 g: builder's H/(1 + m A_jj) equals the FE truth with a point mass."""
    f = np.geomspace(5, 3000, 200)
    vals = {"kbar": 30.0, "R": 6.0, "gamma": 0.1}
    b = PaperBeamBuilder(x_force=0.0, x_response=0.3, x_supports=X_SUPPORTS, accelerometer_mass=0.02)
    fe = truth_accelerance(f, 30.0, 6.0, 0.1, x_supports=X_SUPPORTS, x_response=(0.3,), point_mass=(0.3, 0.02))
    bare = truth_accelerance(f, 30.0, 6.0, 0.1, x_supports=X_SUPPORTS, x_response=(0.3,))
    h = b(vals, f)
    rel = np.abs(h - fe) / np.abs(fe)
    assert np.median(rel) < 1e-5 and np.percentile(rel, 99) < 2e-3
    assert np.median(np.abs(bare - fe) / np.abs(fe)) > 1e-3  # the mass matters at this level
