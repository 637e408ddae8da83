"""Framework tests of ematk.update on a small 2-DOF model with known truth."""

from __future__ import annotations

import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from _update_models import TwoDofBuilder

from ematk import FRF
from ematk.errors import UpdateError
from ematk.update import (
    UpdateResult,
    UpdateWarning,
    band_residuals,
    coherence_weights,
    complex_residual,
    convert_kind,
    frac,
    logmag_residual,
    pick_peaks,
    relative_scale,
    update,
)

TRUTH = {"k1": 2e5, "k2": 8e4, "gamma": 0.03, "scale": 1.0}


def _test_frf(noise=0.02, seed=1, coherence=False, truth=TRUTH):
    b = TwoDofBuilder()
    f = np.linspace(5.0, 200.0, 1200)
    H = b(truth, f)
    rng = np.random.default_rng(seed)
    eps = np.full(H.shape, noise)
    coh = None
    if coherence:
        # coherence dip (gamma^2 = 0.5) with 10x noise over 60-80 Hz, consistent with
        # eps = sqrt((1 - g2) / (2 n g2)) for n = 10 averages elsewhere
        g2 = np.full(H.shape, 1.0 / (1.0 + 20 * noise**2))
        dip = (f > 60) & (f < 80)
        g2[dip] = 0.5
        eps = np.sqrt((1 - g2) / (20 * g2))
        coh = g2
    n = (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    return FRF(f, H * (1 + eps * n), ["1Z+", "2Z+"], ["1Z+"], kind="accelerance", coherence=coh)


# ------------------------------------------------------------------ pure functions
def test_complex_residual_stacks_real_then_imag():
    m = np.array([1 + 2j, 3 - 1j])
    t = np.array([0.5 + 1j, 1 + 1j])
    r = complex_residual(m, t, np.array([2.0, 1.0]))
    np.testing.assert_allclose(r, [1.0, 2.0, 2.0, -2.0])


def test_logmag_residual_is_log_ratio():
    m = np.array([2.0 + 0j, 1j])
    t = np.array([1.0 + 0j, 4.0 + 0j])
    np.testing.assert_allclose(logmag_residual(m, t, 1.0), [np.log(2.0), np.log(0.25)])


def test_coherence_weights_follow_random_error_formula():
    g2 = np.array([0.5, 0.9, 0.99]).reshape(3, 1, 1)
    w = coherence_weights(g2, g2.shape)
    raw = np.sqrt(g2 / (1 - g2)).ravel()
    np.testing.assert_allclose(w.ravel(), raw / raw.mean())
    np.testing.assert_allclose(coherence_weights(None, (4, 1, 1)), 1.0)
    with pytest.raises(UpdateError):
        coherence_weights(np.zeros((3, 1, 1)), (3, 1, 1))


def test_relative_scale_and_frac_and_bands():
    rng = np.random.default_rng(0)
    t = rng.standard_normal((50, 2, 1)) + 1j * rng.standard_normal((50, 2, 1))
    s = relative_scale(t)
    np.testing.assert_allclose(s * np.abs(t), 1.0)  # no line below the floor here
    np.testing.assert_allclose(frac(3.0 * t, t), 1.0)  # scale independent
    assert np.all(frac(t * np.exp(1j * np.linspace(0, 6, 50))[:, None, None], t) < 0.99)
    f = np.linspace(10, 100, 50)
    bands = band_residuals(f, 1.1 * t, t)
    assert sum(b["n_lines"] for b in bands) == 50
    for b in bands:
        assert b["residual"] == pytest.approx(0.1)


def test_convert_kind_powers_of_i_omega():
    f = np.array([1.0, 2.0])
    h = np.array([1.0 + 0j, 2.0])
    w = 2 * np.pi * f
    np.testing.assert_allclose(convert_kind(h, f, "receptance", "accelerance"), -(w**2) * h)
    np.testing.assert_allclose(convert_kind(h, f, "accelerance", "mobility"), h / (1j * w))
    with pytest.raises(UpdateError):
        convert_kind(h, np.array([0.0, 1.0]), "accelerance", "receptance")


def test_pick_peaks_finds_2dof_resonances_and_loss_factor():
    b = TwoDofBuilder()
    f = np.linspace(5, 200, 4000)
    H = b(TRUTH, f)
    # undamped natural frequencies of the chain
    K = np.array([[TRUTH["k1"] + TRUTH["k2"], -TRUTH["k2"]], [-TRUTH["k2"], TRUTH["k2"]]])
    M = np.diag([b.m1, b.m2])
    fn = np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real) / (2 * np.pi)
    fp, eta = pick_peaks(f, H)
    np.testing.assert_allclose(fp, np.sort(fn), rtol=2e-3)
    # hysteretic damping on every spring: modal loss factor = gamma
    np.testing.assert_allclose(eta, TRUTH["gamma"], rtol=0.05)


# ----------------------------------------------------------------- update runs
def test_update_recovers_2dof_truth_with_noise_and_coherence_dip():
    frf = _test_frf(coherence=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UpdateWarning)
        r = update(frf, TwoDofBuilder(), progress=False)
    assert r.success
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=5e-3), k
        assert r.stderr[k] is not None and r.stderr[k] > 0
        # the error is consistent with the reported standard error
        assert abs(r.values[k] - TRUTH[k]) < 5 * r.stderr[k], k
    assert r.nfev == sum(r.nfev_stages.values())
    assert r.frac[0].shape == (2, 1) and np.all(r.frac[0] > 0.995)  # noise (22 % in the dip) caps FRAC
    assert r.model_frf[0].kind == "accelerance" and r.model_frf[0].shape == frf.shape
    np.testing.assert_allclose(r.model_frf[0].data, TwoDofBuilder()(r.values, frf.f))
    rep = r.fit_report()
    assert "k1:" in rep and "FRAC" in rep and isinstance(rep, str)


@pytest.mark.parametrize("objective", ["logmag", ("complex", "logmag")])
def test_update_other_objectives(objective):
    r = update(_test_frf(seed=3), TwoDofBuilder(), objective=objective, progress=False)
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=1e-2), k


def test_update_band_and_several_frfs():
    frf = _test_frf(seed=4)
    a = frf.select(response=["1Z+"])
    b = frf.select(response=["2Z+"])

    class One(TwoDofBuilder):
        def __init__(self, row):
            super().__init__()
            self.row = row

        def __call__(self, values, f):
            return super().__call__(values, f)[:, self.row : self.row + 1]

    r = update([a, b], [One(0), One(1)], band=(20.0, 150.0), progress=False, n_starts=16)
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=1e-2), k
    assert len(r.frac) == 2
    assert r.model_frf[1].response == b.response
    with pytest.raises(UpdateError):
        update(frf, TwoDofBuilder(), band=(500.0, 600.0), progress=False)


def test_update_de_global_stage():
    r = update(_test_frf(seed=5), TwoDofBuilder(), global_stage="de", progress=False,
               de_options={"maxiter": 15, "popsize": 8})
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=1e-2), k


@pytest.mark.filterwarnings("ignore:parameters 'k1' and 'k2' are correlated")
def test_update_modal_objective():
    b = TwoDofBuilder()
    K = np.array([[TRUTH["k1"] + TRUTH["k2"], -TRUTH["k2"]], [-TRUTH["k2"], TRUTH["k2"]]])
    M = np.diag([b.m1, b.m2])
    lam, vec = np.linalg.eig(np.linalg.solve(M, K))
    o = np.argsort(lam.real)
    # shapes one row per mode; 2 modes on 2 DOFs is square, so the layout is said (never guessed)
    target = {"f_hz": np.sqrt(lam.real[o]) / (2 * np.pi), "eta": np.full(2, TRUTH["gamma"]), "shapes": vec[:, o].T,
              "layout": "modes_points"}

    class Modal(TwoDofBuilder):
        def modes(self, values, f_max):
            K = np.array([[values["k1"] + values["k2"], -values["k2"]], [-values["k2"], values["k2"]]])
            lam, vec = np.linalg.eig(np.linalg.solve(np.diag([self.m1, self.m2]), K))
            o = np.argsort(lam.real)
            return np.sqrt(lam.real[o]) / (2 * np.pi), np.full(2, values["gamma"]), vec[:, o].T

    r = update(_test_frf(seed=6), Modal(), objective="modal", modal_test=target, progress=False)
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=1e-5), k
    with pytest.raises(UpdateError):
        update(_test_frf(seed=6), Modal(), objective="modal", progress=False)


def test_modal_target_shapes_are_rows_and_the_old_layout_is_recognised():
    """update(modal_test=) reads shapes (n_modes, n_dof); (n_dof, n_modes) only where nothing else fits."""
    from ematk.modal import ModalTable, lambda2_from_f_eta
    from ematk.update.fit import _modal_target

    f_hz, eta = np.array([10.0, 20.0, 30.0]), np.full(3, 0.02)
    rows = np.array([[1.0, 0.5], [0.4, -1.0], [0.9, 0.2]])  # 3 modes on the 2 response DOFs
    w = (1.0, 1.0, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = _modal_target({"f_hz": f_hz, "eta": eta, "shapes": rows}, w, 2)["shapes"]
        np.testing.assert_array_equal(got, rows)
        table = ModalTable(lambda2=lambda2_from_f_eta(f_hz, eta), shapes=rows.T)  # a table: (n_dof, n_modes)
        np.testing.assert_allclose(_modal_target(table, w, 2)["shapes"], rows)
    with pytest.warns(DeprecationWarning, match="old layout"):
        got = _modal_target({"f_hz": f_hz, "eta": eta, "shapes": rows.T}, w, 2)["shapes"]
    np.testing.assert_array_equal(got, rows)
    sq = rows[:2]
    with pytest.warns(FutureWarning):  # 2 modes on 2 DOFs: both layouts fit, read as rows
        got = _modal_target({"f_hz": f_hz[:2], "eta": eta[:2], "shapes": sq}, w, 2)["shapes"]
    np.testing.assert_array_equal(got, sq)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = _modal_target({"f_hz": f_hz[:2], "eta": eta[:2], "shapes": sq, "layout": "points_modes"}, w, 2)
    np.testing.assert_array_equal(got["shapes"], sq.T)
    with pytest.raises(UpdateError, match="n_modes=3"):
        _modal_target({"f_hz": f_hz, "eta": eta, "shapes": np.ones((3, 3))}, w, 2)


def test_unidentifiable_product_warns():
    b = TwoDofBuilder()
    p = b.default_params()
    p["scale"].vary = True  # only k1 * scale enters the model
    with pytest.warns(UpdateWarning, match="not identifiable|correlated|standard errors"):
        r = update(_test_frf(seed=7), b, p, progress=False)
    assert r.warnings
    assert r.sensitivity_condition > 1e6


def test_no_warning_when_identifiable():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UpdateWarning)
        r = update(_test_frf(seed=8), TwoDofBuilder(), progress=False)
    assert not r.warnings and r.sensitivity_condition < 1e3


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_executor_gives_serial_result(pool):
    frf = _test_frf(seed=9)
    serial = update(frf, TwoDofBuilder(), progress=False, n_starts=16)
    with pool(max_workers=2) as ex:
        par = update(frf, TwoDofBuilder(), progress=False, n_starts=16, executor=ex)
    for k in ("k1", "k2", "gamma"):
        assert par.values[k] == serial.values[k]
    assert par.nfev == serial.nfev


def test_result_roundtrip_dict():
    r = update(_test_frf(seed=10), TwoDofBuilder(), progress=False, conf_interval=True, n_starts=8)
    assert set(r.conf_intervals) >= {"k1", "k2", "gamma"}
    lo, hi = r.conf_intervals["k1"][0][1], r.conf_intervals["k1"][-1][1]
    assert lo < r.values["k1"] < hi
    d = r.to_dict()
    back = UpdateResult.from_dict(d)
    assert back.values == r.values and back.stderr == r.stderr
    np.testing.assert_array_equal(back.correl, r.correl)
    assert back.model_frf[0] == r.model_frf[0]
    assert back.params["k1"].value == r.params["k1"].value
    assert back.params["k1"].stderr == r.params["k1"].stderr
    assert back.conf_intervals == r.conf_intervals
    assert back.minimizer_result is None and "k1" in back.fit_report()


def test_bad_inputs_raise_update_error():
    frf = _test_frf()
    b = TwoDofBuilder()
    p = b.default_params()
    for n in p:
        p[n].vary = False
    with pytest.raises(UpdateError, match="no parameter varies"):
        update(frf, b, p, progress=False)
    with pytest.raises(UpdateError):
        update(frf, b, objective="phase", progress=False)
    with pytest.raises(UpdateError):
        update("not an frf", b, progress=False)


@pytest.mark.parametrize("pool", [None, ThreadPoolExecutor, ProcessPoolExecutor])
def test_sweep_minimum_at_truth_and_executor_equal(pool):
    from ematk.update import SweepResult, sweep

    frf = _test_frf(noise=0.0)
    grid = {"k1": TRUTH["k1"] * np.array([0.9, 1.0, 1.1]), "k2": TRUTH["k2"] * np.array([0.95, 1.0, 1.05])}
    p = TwoDofBuilder().default_params()
    p["gamma"].value = TRUTH["gamma"]
    ref = sweep(frf, TwoDofBuilder(), grid, p, progress=False)
    assert ref.cost.shape == (3, 3) and ref.nfev == 9
    assert ref.best == {"k1": TRUTH["k1"], "k2": TRUTH["k2"]}
    assert ref.cost[1, 1] < 1e-20  # noise-free data, exact model: zero residual at the truth
    if pool is not None:
        with pool(max_workers=2) as ex:
            par = sweep(frf, TwoDofBuilder(), grid, p, progress=False, executor=ex)
        np.testing.assert_array_equal(par.cost, ref.cost)
    back = SweepResult.from_dict(ref.to_dict())
    np.testing.assert_array_equal(back.cost, ref.cost)
    with pytest.raises(UpdateError):
        sweep(frf, TwoDofBuilder(), {"nope": [1.0]}, progress=False)


def test_zero_hz_line_is_skipped():
    b = TwoDofBuilder()
    f = np.linspace(0.0, 200.0, 801)
    H = b(TRUTH, f)
    frf = FRF(f, H, ["1Z+", "2Z+"], ["1Z+"], kind="accelerance")
    r = update(frf, b, progress=False, n_starts=8)
    for k in ("k1", "k2", "gamma"):
        assert r.values[k] == pytest.approx(TRUTH[k], rel=1e-6), k
    assert np.all(np.isnan(r.model_frf[0].data[0])) and np.all(np.isfinite(r.model_frf[0].data[1:]))
