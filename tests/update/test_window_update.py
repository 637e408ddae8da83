"""Updating against exponentially windowed hammer-test FRFs.

The test FRFs are a fine FE model (150 elements, a different discretisation
from the exact model that is updated) seen through an exponential window
``exp(-t / tau)`` (evaluated at ``omega - i / tau``), with 2 % complex noise.
``tau`` = 0.06 s adds ``2 / (omega_r tau)`` ~ 0.1 to the loss factor of the
first (support-governed) modes at ~ 55 Hz, as much as the supports' own
``gamma = 0.1``.  The window-aware builder recovers the supports; ignoring
the window puts the window's decay into ``gamma``.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from ematk import FRF
from ematk.beam.fe import fe_frf_array
from ematk.cli import main
from ematk.errors import DataError, UpdateError
from ematk.io import read_frf, write_frf
from ematk.update import PaperBeamBuilder, UpdateWarning, update, window_tau_from_metadata

L = 0.9144
X_SUPPORTS = (0.05, L - 0.05)
TRUTH = {"kbar": 34.0, "R": 7.2, "gamma": 0.1}  # the paper's Table 2 case
TAU = 0.06


@pytest.fixture(scope="module")
def windowed_test() -> FRF:
    from ematk.beam import paper_setup

    f = np.geomspace(3.0, 3500.0, 400)
    system = paper_setup(TRUTH["kbar"], TRUTH["R"], TRUTH["gamma"], x_supports=X_SUPPORTS)
    H = fe_frf_array(system, f, 0.0, [0.1], n_elements=150, kind="accelerance", exp_window_tau=TAU)
    rng = np.random.default_rng(2026)
    noise = 0.02 * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    meta = {
        "nodes": {1: [0.0, 0.0, 0.0], 3: [0.1, 0.0, 0.0]},
        "estimator": "H1",
        "averages": 10,
        "window": {"response": "exponential", "exponential_tau_s": TAU},
    }
    return FRF(f, H * (1 + noise), ["3Z+"], ["1Z+"], kind="accelerance", metadata=meta)


def _fit(frf: FRF, builder: PaperBeamBuilder):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UpdateWarning)
        return update(frf, builder, progress=False, n_starts=8)


def test_window_aware_update_recovers_supports_and_ignoring_it_biases_gamma(windowed_test):
    b = PaperBeamBuilder.from_frf(windowed_test, x_supports=X_SUPPORTS)
    assert b.window_tau == TAU  # taken from metadata["window"]["exponential_tau_s"]
    r = _fit(windowed_test, b)
    err = {k: r.values[k] / TRUTH[k] - 1 for k in TRUTH}
    assert abs(err["kbar"]) < 0.01, r.values
    assert abs(err["R"]) < 0.01, r.values
    assert abs(err["gamma"]) < 0.02, r.values
    assert r.frac_mean > 0.99
    # the same data, window ignored: the window's decay is taken for support damping
    b0 = PaperBeamBuilder.from_frf(windowed_test, x_supports=X_SUPPORTS, use_file_window=False)
    assert b0.window_tau is None
    r0 = _fit(windowed_test, b0)
    bias = r0.values["gamma"] / TRUTH["gamma"] - 1
    # measured: window modelled kbar -0.03 %, R +0.06 %, gamma -0.3 % (FRAC 0.9998);
    # window ignored gamma +79 % (kbar -1.3 %, R +0.8 %, FRAC 0.965)
    assert bias > 0.3, r0.values
    assert r0.frac_mean < r.frac_mean


def test_builder_window_is_the_exact_windowed_frf():
    from ematk.beam import exact_frf_array, paper_setup

    f = np.array([0.0, 20.0, 300.0])
    b = PaperBeamBuilder(x_force=0.0, x_response=[0.1, 0.5], x_supports=X_SUPPORTS, window_tau=0.3,
                         response_sign=[1.0, -1.0])
    sysm = paper_setup(TRUTH["kbar"], TRUTH["R"], TRUTH["gamma"], x_supports=X_SUPPORTS)
    ref = exact_frf_array(sysm, f, 0.0, [0.1, 0.5], exp_window_tau=0.3) * np.array([1.0, -1.0])[None, :, None]
    np.testing.assert_array_equal(b(TRUTH, f), ref)
    assert "window_tau=0.3" in repr(b)
    # mass loading at the same complex frequency: H_w / (1 + m_a A_jj,w)
    bm = PaperBeamBuilder(x_force=0.0, x_response=[0.1], x_supports=X_SUPPORTS, window_tau=0.3,
                          accelerometer_mass=0.01)
    a_dp = exact_frf_array(sysm, f, 0.1, 0.1, exp_window_tau=0.3)[:, 0, 0]
    np.testing.assert_allclose(bm(TRUTH, f)[:, 0, 0], ref[:, 0, 0] / (1 + 0.01 * a_dp), rtol=1e-12)
    # FE builder windows alike; with_window returns a copy
    bf = b.with_window(None)
    assert bf.window_tau is None and b.window_tau == 0.3
    fe = PaperBeamBuilder(x_force=0.0, x_response=[0.1], x_supports=X_SUPPORTS, window_tau=0.3, model="fe",
                          n_elements=60)
    ex = PaperBeamBuilder(x_force=0.0, x_response=[0.1], x_supports=X_SUPPORTS, window_tau=0.3)
    f2 = np.linspace(5.0, 800.0, 40)
    assert np.linalg.norm(fe(TRUTH, f2) - ex(TRUTH, f2)) < 1e-3 * np.linalg.norm(ex(TRUTH, f2))
    for bad in (0.0, -0.2, np.nan):
        with pytest.raises(UpdateError, match="window_tau"):
            PaperBeamBuilder(window_tau=bad)


def test_window_tau_from_metadata_forms():
    assert window_tau_from_metadata({}) is None
    assert window_tau_from_metadata(None) is None
    assert window_tau_from_metadata({"window": {"response": "exponential", "exponential_tau_s": 0.2}}) == 0.2
    assert window_tau_from_metadata({"window": {"response": "hanning", "exponential_tau_s": None}}) is None
    assert window_tau_from_metadata({"window": {"response": "none"}}) is None
    assert window_tau_from_metadata({"window": "exp:0.1"}) == 0.1
    assert window_tau_from_metadata({"exponential_tau_s": "0.3"}) == 0.3
    with pytest.raises(DataError, match="exponential_tau_s"):
        window_tau_from_metadata({"window": {"exponential_tau_s": -1.0}})
    with pytest.raises(DataError, match="not a number"):
        window_tau_from_metadata({"window": {"exponential_tau_s": "abc"}})


def test_from_frf_override_and_uff_round_trip(windowed_test, tmp_path):
    assert PaperBeamBuilder.from_frf(windowed_test, window_tau=0.5).window_tau == 0.5
    path = tmp_path / "windowed.uff"
    write_frf(path, windowed_test)
    back = read_frf(path)
    assert window_tau_from_metadata(back.metadata) == pytest.approx(TAU)
    assert PaperBeamBuilder.from_frf(back).window_tau == pytest.approx(TAU)


def test_cli_update_uses_the_files_window(windowed_test, tmp_path, capsys):
    path = tmp_path / "windowed.uff"
    write_frf(path, windowed_test)
    # the paper's model (the data's own family): this test is about where the window comes from
    common = ["update", str(path), "--x-supports", str(X_SUPPORTS[0]), str(X_SUPPORTS[1]), "--no-progress",
              "--theory", "euler", "--support-law", "hysteretic", "--fixed-positions"]
    code = main(common + ["--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0
    assert d["window_tau_s"] == pytest.approx(TAU) and d["window_source"] == "file"
    for k, tol in (("kbar", 0.01), ("R", 0.01), ("gamma", 0.02)):
        assert d["params"][k]["value"] == pytest.approx(TRUTH[k], rel=tol), k
    # the human report names the window; --window-tau / --no-window override it
    assert main(common + ["--window-tau", "0.08", "--global-stage", "none"]) in (0, 1)
    assert "tau = 0.08 s (from the option)" in capsys.readouterr().out
    assert main(common + ["--no-window", "--global-stage", "none", "--json"]) in (0, 1)
    d0 = json.loads(capsys.readouterr().out)
    assert d0["window_tau_s"] is None and d0["window_source"].startswith("none")
    assert main(common + ["--window-tau", "-1"]) == 2
    assert "--window-tau" in capsys.readouterr().err
