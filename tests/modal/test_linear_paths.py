"""refine=False paths and explicit n_modes: honest standard deviations and the selection columns.

* ``polymax(refine=False)`` and ``rfp/grfp(refine=False)`` report the estimator's own
  poles with ``f_std``/``eta_std`` from :func:`ematk.modal.selection.linear_uncertainty`
  (ML covariance + distance to the ML poles + local lack of fit); checked against the
  Cramér-Rao bound (never below it by more than noise) and by coverage over a few draws
  (the full study with 240+ intervals is ``benchmarks/bench_modal.py --sections coverage``).
* ``rfp/grfp`` with an explicit ``n_modes`` go through the selection: never more than
  ``n_modes`` modes, never a mode the data do not support, the same ``snr``/``pair`` columns.
* ``polymax`` always returns a ModalTable; the diagram is ``table.diagram``;
  ``return_diagram=`` still works with a DeprecationWarning.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import rel_err, separated

from ematk.modal import global_rfp, make_modes, polymax, rfp, synthetic_frf
from ematk.modal.crb import cramer_rao
from ematk.modal.random_systems import match_modes, random_system
from ematk.modal.selection import linear_uncertainty
from ematk.modal.stabilization import PoleSelection, StabilizationDiagram

F = np.linspace(50.0, 400.0, 351)


def test_polymax_no_refine_std_against_the_bound_and_the_truth():
    """Separated 3-mode system, 1 % noise, 6 draws: finite std, not below the bound at the truth
    (ratio >= 0.7: the bound is evaluated at the estimate), errors within 4 std."""
    truth = separated()
    bound = cramer_rao(F, truth, "accelerance", noise_level=0.01)
    z = []
    for seed in range(6):
        frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=300 + seed)
        t = polymax(frf, refine=False)
        assert t.method == "polymax" and t.n_modes == 3
        assert np.all(np.isfinite(t.f_std) & np.isfinite(t.eta_std))
        assert np.all(t.f_std >= 0.7 * bound.f_std) and np.all(t.eta_std >= 0.7 * bound.eta_std)
        assert set(t.extra) >= {"snr", "pair", "delta_chi2", "found_by"}
        assert np.all(t.extra["snr"] > 6) and not np.any(t.extra["pair"])
        z += list((t.f_hz - truth.f_hz) / t.f_std) + list((t.eta - truth.eta) / t.eta_std)
    z = np.abs(np.array(z))
    assert np.all(z < 4.0), z
    assert np.mean(z < 1.96) >= 0.85  # 36 intervals; the benchmark measures the rate properly


def test_linear_uncertainty_grows_with_a_biased_pole():
    """A pole moved by 10 bound std from the truth: the reported std covers the offset."""
    truth = separated()
    frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=11)
    bound = cramer_rao(F, truth, "accelerance", noise_level=0.01)
    lam2 = np.array(truth.lambda2)
    f_bad = truth.f_hz[1] + 10 * bound.f_std[1]
    lam2[1] = (2 * np.pi * f_bad) ** 2 * (1 + 1j * truth.eta[1])
    lu = linear_uncertainty(frf.f, np.asarray(frf.data), "accelerance", lam2)
    assert lu["f_std"][1] > 8 * bound.f_std[1]  # the offset to the ML pole is in the std
    assert abs(f_bad - truth.f_hz[1]) < 1.96 * lu["f_std"][1]
    np.testing.assert_allclose(lu["f_std"][[0, 2]], bound.f_std[[0, 2]], rtol=0.5)
    assert rel_err(np.sqrt(lu["ml_lambda2"].real) / (2 * np.pi), truth.f_hz).max() < 1e-4


@pytest.mark.parametrize("method", ["rfp", "grfp"])
def test_linear_rfp_has_calibrated_std_and_columns(method):
    truth = separated()
    for seed in range(3):
        frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=40 + seed)
        if method == "rfp":
            t = rfp(frf, n_modes=3, response="1Z+", reference="1Z+", refine=False)
            bound = cramer_rao(F, truth, "accelerance", noise_level=0.01, response="1Z+", reference="1Z+")
        else:
            t = global_rfp(frf, n_modes=3, refine=False)
            bound = cramer_rao(F, truth, "accelerance", noise_level=0.01)
        assert t.extra["refined"] is False
        assert np.all(t.f_std >= 0.7 * bound.f_std) and np.all(t.f_std < 20 * bound.f_std)
        assert np.all(np.abs(t.f_hz - truth.f_hz) < 4 * t.f_std)
        assert np.all(np.abs(t.eta - truth.eta) < 4 * t.eta_std)
        assert len(t.extra["snr"]) == 3 and len(t.extra["pair"]) == 3


def test_explicit_n_modes_keeps_the_strongest_and_never_invents():
    """Four modes, one weak (peak ~ noise): n_modes=5 gives the 3 supported ones (no invented
    modes), n_modes=2 the 2 strongest; the selection columns are there."""
    phi = np.array([[1.0, 0.8, 0.5, 0.6], [0.6, -0.7, 1.0, 0.4], [0.3, 0.9, -0.8, -0.5]])
    truth = make_modes([100.0, 180.0, 300.0, 350.0], phi, eta=[0.01, 0.03, 0.05, 0.05],
                       modal_mass=[1.0, 1.0, 1.0, 1e5])
    frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=5)
    t5 = global_rfp(frf, n_modes=5)
    assert t5.n_modes == 3 and t5.extra["refined"] is True, t5.f_hz
    assert rel_err(t5.f_hz, truth.f_hz[:3]).max() < 1e-3
    assert np.all(np.isfinite(t5.f_std)) and np.all(np.asarray(t5.extra["snr"]) >= 3)
    t2 = global_rfp(frf, n_modes=2)
    assert t2.n_modes == 2
    # the two strongest by significance (the 100 Hz mode, eta 0.01, has the highest peak)
    assert np.min(np.abs(t2.f_hz[:, None] - truth.f_hz[None, :3]), axis=1).max() < 0.5
    r1 = rfp(frf, n_modes=1, response="1Z+", reference="1Z+")
    assert r1.n_modes == 1 and set(r1.extra) >= {"snr", "pair", "delta_chi2"}


def test_explicit_n_modes_resolves_a_random_system():
    """A random system (pair 2 % apart, eta 0.005-0.1): grfp with the true number of modes finds
    every mode with SNR >= 6 and nothing spurious."""
    s = random_system(907, "mobility", noise=0.01, df=2.0)
    t = global_rfp(s.frf(), n_modes=s.f_hz.size)
    hit, spur = match_modes(s.f_hz, s.eta, t.f_hz)
    assert not spur.any() and np.all(hit[s.snr >= 6] >= 0), (t.f_hz, s.f_hz)
    assert t.n_modes <= s.f_hz.size


def test_polymax_returns_one_type_and_the_diagram_is_on_the_table():
    truth = separated()
    frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=2)
    t = polymax(frf, refine=False)
    assert isinstance(t.diagram, StabilizationDiagram) and isinstance(t.diagram.selection, PoleSelection)
    assert t.diagram.band == t.band
    assert t.select([0]).diagram is t.diagram  # kept by select / replace
    assert "diagram" not in t.to_dict()  # not stored
    with pytest.warns(DeprecationWarning, match="table.diagram"):
        old = polymax(frf, refine=False, return_diagram=True)
    table, diagram, sel = old
    np.testing.assert_allclose(table.lambda2, t.lambda2, rtol=1e-12)
    np.testing.assert_array_equal(diagram.f_hz, t.diagram.f_hz)
    np.testing.assert_array_equal(sel.index, t.diagram.selection.index)
    with pytest.warns(DeprecationWarning):
        only = polymax(frf, refine=False, return_diagram=False)
    np.testing.assert_allclose(only.lambda2, t.lambda2, rtol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        polymax(frf, refine=False)  # no warning without the keyword
