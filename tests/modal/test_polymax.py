"""PolyMAX (LSCF) with automatic pole selection on synthetic FRFs with known modes.

Truth: :func:`ematk.modal.synth.make_modes` (hysteretic modes, random real
shapes from a seeded generator, unit modal masses) and
:func:`ematk.modal.synth.synthetic_frf` with circular complex Gaussian noise
whose standard deviation is a fraction of each FRF's RMS (seeded).

Accuracy asserted per mode at 1 % noise: |f error| < 0.05 % and |eta error|
< 3 %, for every mode, after checking from the truth that the data allow it:
the Cramér-Rao bound (``conftest.crb``, all FRFs) puts every mode's target
at least ``ATTAIN_FACTOR = 4`` bound standard deviations wide (it does for
every case here; the peaks are 100-1900 noise stds high).  Every error must
also be within 4.5 bound stds (measured max 2.5) and the reported ``f_std``
within 20 % of the bound (measured 0.99-1.01: PolyMAX + ML is efficient).
Automatic selection must return exactly the true modes (one estimate per
mode, nothing spurious).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from conftest import assert_target_or_efficient, attainable, crb

from ematk import FRF
from ematk.modal.synth import make_modes, synthetic_frf

# the package exports the function ``polymax``, which shadows the submodule name
pm = importlib.import_module("ematk.modal.lscf")

def system(f_hz, eta, n_dof, refs, seed, response=None):
    rng = np.random.default_rng(seed)
    phi = rng.standard_normal((n_dof, len(f_hz)))
    # make every mode visible at every reference (|phi| >= 0.3 there)
    phi[refs] = np.sign(phi[refs]) * np.maximum(np.abs(phi[refs]), 0.3)
    eta = np.asarray(eta, float)
    # modal mass 0.02 / eta [kg]: heavily damped modes keep a peak comparable to the others
    return make_modes(np.asarray(f_hz, float), phi, eta=eta, modal_mass=0.02 / eta, reference_index=refs)


def nearest(table, truth):
    """The estimated mode nearest to each true one (for pure-PolyMAX poles on
    noise-free data, where consistent computational poles also stabilise)."""
    j = [int(np.argmin(np.abs(table.f_hz - fr))) for fr in truth.f_hz]
    return table.select(j)


def assert_modes(table, truth, f_tol=5e-4, eta_tol=0.03):
    assert table.n_modes == truth.n_modes, (
        f"found {np.round(table.f_hz, 3)} Hz, truth {np.round(truth.f_hz, 3)} Hz"
    )
    ef = table.f_hz / truth.f_hz - 1
    ee = table.eta / truth.eta - 1
    for r in range(truth.n_modes):
        assert abs(ef[r]) < f_tol, f"mode {truth.f_hz[r]:g} Hz: f error {ef[r]:.2e}"
        assert abs(ee[r]) < eta_tol, f"mode {truth.f_hz[r]:g} Hz: eta error {ee[r]:.2e}"
    return ef, ee


CASES = {
    # name: (f_hz, eta, n_dof, refs, kind, grid, noise, seed)
    "separated_1ref_acc_0Hz": (
        [80, 210, 390, 610, 820],
        [0.01, 0.02, 0.005, 0.03, 0.015],
        6,
        [0],
        "accelerance",
        np.arange(0.0, 1000.0 + 0.5, 1.0),
        0.01,
        11,
    ),
    "close_heavy_2ref_rec_50Hz": (
        [150, 300, 303, 520, 700, 850],
        [0.01, 0.02, 0.02, 0.2, 0.005, 0.05],
        6,
        [0, 1],
        "receptance",
        np.arange(50.0, 1000.0 + 0.5, 1.0),
        0.01,
        12,
    ),
    "close_heavy_3ref_mob_100Hz": (
        [150, 300, 303, 520, 700, 850],
        [0.01, 0.02, 0.02, 0.2, 0.005, 0.05],
        8,
        [0, 1, 2],
        "mobility",
        np.arange(100.0, 1000.0 + 0.5, 1.0),
        0.01,
        13,
    ),
    "close_1ref_acc_offgrid": (
        [150, 300, 303, 520, 700, 850],
        [0.01, 0.01, 0.01, 0.2, 0.005, 0.05],
        6,
        [0],
        "accelerance",
        np.arange(50.5, 1000.0, 1.0),
        0.01,
        14,
    ),
    "nonuniform_2ref_acc": (
        [120, 250, 480, 760],
        [0.02, 0.01, 0.05, 0.008],
        5,
        [0, 1],
        "accelerance",
        np.unique(np.concatenate([np.linspace(60, 1000, 700), np.geomspace(60, 1000, 300)])),
        0.01,
        15,
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_polymax_accuracy_one_percent_noise(name):
    f_hz, eta, n_dof, refs, kind, f, noise, seed = CASES[name]
    truth = system(f_hz, eta, n_dof, refs, seed)
    bound = crb(truth, f, kind, noise)
    assert np.all(attainable(bound))  # the data allow the target for every mode
    frf = synthetic_frf(f, truth, kind=kind, noise=noise, seed=seed + 100)
    table = pm.polymax(frf)
    ef, ee = assert_modes(table, truth)
    assert_target_or_efficient(np.abs(ef), np.abs(ee), bound)
    assert np.all(np.abs(table.f_std / bound.f_std - 1) < 0.2), table.f_std / bound.f_std
    assert table.method == "polymax+ml"
    assert np.all(np.isfinite(table.f_std)) and np.all(table.f_std > 0)
    assert np.all(table.mpc > 0.99)
    assert table.synthesis_error < 3 * noise


@pytest.mark.parametrize(("noise", "f_tol", "eta_tol"), [(0.005, 5e-4, 0.03), (0.05, 2.5e-3, 0.15)])
def test_half_and_five_percent_noise(noise, f_tol, eta_tol):
    """0.5 %: the 1 % tolerances; 5 %: five times the 1 % tolerances."""
    truth = system([150, 300, 520, 700], [0.01, 0.02, 0.1, 0.005], 6, [0, 1], 21)
    f = np.arange(50.0, 1000.0 + 0.5, 1.0)
    frf = synthetic_frf(f, truth, kind="accelerance", noise=noise, seed=22)
    bound = crb(truth, f, "accelerance", noise)
    assert np.all(attainable(bound, f_tol, eta_tol))
    table = pm.polymax(frf)
    ef, ee = assert_modes(table, truth, f_tol=f_tol, eta_tol=eta_tol)
    assert_target_or_efficient(np.abs(ef), np.abs(ee), bound, f_tol=f_tol, eta_tol=eta_tol)


@pytest.mark.parametrize("f0", [50.0, 100.0, 50.5])
def test_no_half_bin_shift_grid_above_zero(f0):
    """Pure PolyMAX poles (no pole update) on noise-free data from a grid starting at f0."""
    df = 2.0
    f = np.arange(f0, 1000.0, df)
    truth = system([160, 330, 610, 870], [0.01, 0.02, 0.01, 0.03], 4, [0], 31)
    frf = synthetic_frf(f, truth, kind="accelerance")
    raw = nearest(pm.polymax(frf, refine=False), truth)
    err = np.abs(raw.f_hz - truth.f_hz)
    assert np.all(err < 1e-4 * df), err  # a half-bin shift would be 1 Hz
    assert np.allclose(raw.eta, truth.eta, rtol=1e-4)
    fine = pm.polymax(frf)
    assert fine.n_modes == 4
    assert np.all(np.abs(fine.f_hz - truth.f_hz) < 1e-7 * df)


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
def test_every_kind_same_poles_noise_free(kind):
    truth = system([120, 300, 303, 640], [0.02, 0.01, 0.01, 0.15], 5, [0, 1], 41)
    f = np.arange(40.0, 900.0, 1.0)
    frf = synthetic_frf(f, truth, kind=kind)
    raw = nearest(pm.polymax(frf, refine=False), truth)
    assert np.allclose(raw.f_hz, truth.f_hz, rtol=1e-6)
    assert np.allclose(raw.eta, truth.eta, rtol=1e-4)
    fine = pm.polymax(frf)
    assert np.allclose(fine.f_hz, truth.f_hz, rtol=1e-9)
    assert np.allclose(fine.eta, truth.eta, rtol=1e-7)
    assert np.allclose(fine.residues, truth.residues, rtol=1e-6, atol=1e-9 * np.abs(truth.residues).max())


def test_viscous_modes_with_viscous_model():
    rng = np.random.default_rng(51)
    phi = rng.standard_normal((5, 4))
    phi[0] = np.sign(phi[0]) * np.maximum(np.abs(phi[0]), 0.3)
    zeta = np.array([0.005, 0.01, 0.08, 0.02])
    truth = make_modes(np.array([110.0, 260.0, 470.0, 690.0]), phi, zeta=zeta, reference_index=[0])
    f = np.arange(20.0, 900.0, 1.0)
    frf = synthetic_frf(f, truth, kind="mobility", noise=0.01, seed=52)
    table = pm.polymax(frf, damping="viscous")
    assert table.damping == "viscous"
    assert table.n_modes == 4
    assert np.all(np.abs(table.f_n_hz / truth.f_n_hz - 1) < 5e-4)
    assert np.all(np.abs(table.zeta / zeta - 1) < 0.03)


def test_deterministic_same_output_twice():
    f_hz, eta, n_dof, refs, kind, f, noise, seed = CASES["close_heavy_2ref_rec_50Hz"]
    truth = system(f_hz, eta, n_dof, refs, seed)
    frf = synthetic_frf(f, truth, kind=kind, noise=noise, seed=seed + 100)
    a = pm.polymax(frf)
    b = pm.polymax(frf)
    assert np.array_equal(a.lambda2, b.lambda2)
    assert np.array_equal(a.residues, b.residues)
    assert np.array_equal(a.f_std, b.f_std)


def test_n_modes_caps_the_table():
    f_hz, eta, n_dof, refs, kind, f, noise, seed = CASES["separated_1ref_acc_0Hz"]
    truth = system(f_hz, eta, n_dof, refs, seed)
    frf = synthetic_frf(f, truth, kind=kind, noise=noise, seed=seed + 100)
    table = pm.polymax(frf, n_modes=3)
    assert table.n_modes == 3
    # each kept mode is one of the true modes (the others, left out of the
    # model, bias them slightly)
    for fr in table.f_hz:
        assert np.min(np.abs(truth.f_hz / fr - 1)) < 2e-3


def test_noise_only_gives_no_mode_or_error():
    rng = np.random.default_rng(61)
    f = np.arange(10.0, 500.0, 1.0)
    data = (rng.standard_normal((f.size, 3, 1)) + 1j * rng.standard_normal((f.size, 3, 1))) * 1e-3
    frf = FRF(f, data, ["1Z+", "2Z+", "3Z+"], ["1Z+"], kind="accelerance")
    # no mode is invented: white noise gives a clear FitError naming the band, every time
    with pytest.raises(pm.FitError, match="no stable physical pole in 10..499 Hz"):
        pm.polymax(frf)


def test_pole_conversion_convention():
    """e^{+i omega t}: viscous pole omega_p = w_n (sqrt(1 - z^2) + i z), lambda^2 = omega_p^2."""
    wn, z = 2 * np.pi * 100.0, 0.05
    wp = wn * (np.sqrt(1 - z**2) + 1j * z)
    par = pm.pole_parameters(wp)
    assert np.isclose(par["zeta"], z)
    assert np.isclose(par["f_n_hz"], 100.0)
    assert np.isclose(par["f_hz"], 100.0 * np.sqrt(1 - 2 * z**2))
    assert np.isclose(par["eta"], 2 * z * np.sqrt(1 - z**2) / (1 - 2 * z**2))
    # a single-mode viscous receptance 1/(k - w^2 m + i w c) has its PolyMAX pole there
    m, k = 1.0, wn**2
    c = 2 * z * wn * m
    f = np.arange(20.0, 200.0, 0.5)
    w = 2 * np.pi * f
    frf = FRF(f, 1 / (k - w**2 * m + 1j * w * c), ["1Z+"], ["1Z+"], kind="receptance")
    wp_est, _ = pm.polymax_poles(frf.f, frf.data, order=16)
    j = np.argmin(np.abs(wp_est - wp))
    assert abs(wp_est[j] / wp - 1) < 1e-8
