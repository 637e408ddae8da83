"""Reported standard deviations of PolyMAX (+ML pole update) against the
scatter of the estimates over repeated noisy draws of the same system."""

from __future__ import annotations

import importlib

import numpy as np

from ematk.modal import make_modes, synthetic_frf

# the package exports the function ``polymax``, which shadows the submodule name
pm = importlib.import_module("ematk.modal.lscf")


def test_std_agrees_with_scatter_over_draws():
    phi = np.array([[1.0, 0.8, 0.6], [0.7, -0.6, 1.0], [0.4, 1.0, -0.7], [-0.5, 0.5, 0.9]])
    eta = np.array([0.01, 0.02, 0.08])
    truth = make_modes([150.0, 300.0, 470.0], phi, eta=eta, modal_mass=0.02 / eta, reference_index=[0, 1])
    f = np.arange(80.0, 600.0, 1.0)
    n_draws = 24
    F, E, FS, ES = [], [], [], []
    for k in range(n_draws):
        frf = synthetic_frf(f, truth, kind="accelerance", noise=0.02, seed=500 + k)
        t = pm.polymax(frf, orders=range(1, 21))
        assert t.n_modes == 3
        F.append(t.f_hz)
        E.append(t.eta)
        FS.append(t.f_std)
        ES.append(t.eta_std)
    F, E, FS, ES = map(np.array, (F, E, FS, ES))
    ratio_f = FS.mean(axis=0) / F.std(axis=0, ddof=1)
    ratio_e = ES.mean(axis=0) / E.std(axis=0, ddof=1)
    # with 24 draws the sample std itself scatters by ~15 %: factor-2 bounds are not loose
    assert np.all((ratio_f > 0.5) & (ratio_f < 2.0)), ratio_f
    assert np.all((ratio_e > 0.5) & (ratio_e < 2.0)), ratio_e
    # and the estimates are unbiased within their scatter
    assert np.all(np.abs(F.mean(axis=0) - truth.f_hz) < 3 * F.std(axis=0, ddof=1) / np.sqrt(n_draws) + 1e-9)
    assert np.all(np.abs(E.mean(axis=0) - eta) < 3 * E.std(axis=0, ddof=1) / np.sqrt(n_draws) + 1e-9)
