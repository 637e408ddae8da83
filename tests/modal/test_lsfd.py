"""LSFD residues / mode shapes / residual terms against known systems."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import make_modes, synthetic_frf
from ematk.modal.lsfd import lsfd, lsfd_arrays

PHI = np.array(
    [
        [1.0, 0.8, 0.5, 0.7],
        [0.6, -0.7, 1.0, -0.4],
        [0.3, 0.9, -0.8, 1.0],
        [-0.5, 0.4, 0.6, 0.9],
    ]
)
F_HZ = np.array([110.0, 240.0, 243.0, 520.0])


def truth(damping):
    if damping == "hysteretic":
        return make_modes(F_HZ, PHI, eta=[0.01, 0.02, 0.02, 0.15], reference_index=[0, 2])
    return make_modes(F_HZ, PHI, zeta=[0.005, 0.01, 0.01, 0.07], reference_index=[0, 2])


LR = np.array([[2e-3, 1e-3], [5e-4, -1e-3], [1e-3, 2e-3], [-1e-3, 5e-4]])  # [1/kg]
UR = np.array([[1e-7, -2e-7], [3e-8, 1e-7], [-1e-7, 2e-7], [5e-8, 4e-8]])  # [m/N]


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_exact_residues_and_residuals_noise_free(kind, damping):
    t = truth(damping)
    f = np.arange(60.0, 700.0, 1.0)
    frf = synthetic_frf(f, t, kind=kind, lower_residual=LR, upper_residual=UR)
    est = lsfd(frf, t.lambda2, damping=damping)
    scale = np.abs(t.residues).max()
    assert np.allclose(est.residues, t.residues, rtol=0, atol=1e-8 * scale)
    assert np.allclose(est.lower_residual, LR, rtol=1e-6, atol=1e-9)
    assert np.allclose(est.upper_residual, UR, rtol=1e-6, atol=1e-14)
    assert est.synthesis_error < 1e-9
    assert np.allclose(est.lambda2, t.lambda2)


def test_driving_point_scaled_shapes_and_mpc():
    t = truth("hysteretic")
    f = np.arange(60.0, 700.0, 1.0)
    frf = synthetic_frf(f, t, kind="accelerance", noise=0.01, seed=3)
    est = lsfd(frf, t.lambda2)
    # unit modal masses: driving-point scaled shapes equal the true shapes up to sign
    for r in range(4):
        phi = est.shapes[:, r]
        sign = np.sign(phi.real[np.argmax(np.abs(phi))] * PHI[np.argmax(np.abs(phi)), r])
        assert np.allclose(phi, sign * PHI[:, r], atol=0.03 * np.abs(PHI[:, r]).max())
    assert np.all(est.mpc > 0.999)
    assert np.all(est.mpd < 2.0)
    mac = est.mac(PHI, layout="points_modes")  # PHI: one column per mode, as ModalTable.shapes
    assert np.all(np.diag(mac) > 0.999)


def test_residues_at_one_percent_noise():
    t = truth("hysteretic")
    f = np.arange(60.0, 700.0, 1.0)
    frf = synthetic_frf(f, t, kind="mobility", noise=0.01, seed=4)
    est = lsfd(frf, t.lambda2)
    err = np.abs(est.residues - t.residues) / np.abs(t.residues).max(axis=(1, 2))[:, None, None]
    assert err.max() < 0.02
    assert 0.5 * 0.01 < est.synthesis_error < 3 * 0.01  # the fit is at the noise level


@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_pole_update_from_perturbed_poles(damping):
    t = truth(damping)
    f = np.arange(60.0, 700.0, 1.0)
    frf = synthetic_frf(f, t, kind="accelerance", noise=0.01, seed=5)
    start = t.lambda2 * (1 + 0.004 + 0.003j)
    est = lsfd(frf, start, damping=damping, refine=True)
    assert np.all(np.abs(est.f_hz / t.f_hz - 1) < 2e-4)
    assert np.all(np.abs(est.eta / t.eta - 1) < 0.03)
    # errors consistent with the reported standard deviations
    assert np.all(np.abs(est.f_hz - t.f_hz) < 5 * est.f_std)
    assert np.all(np.abs(est.eta - t.eta) < 5 * est.eta_std)


def test_band_and_bad_input():
    t = truth("hysteretic")
    f = np.arange(0.0, 700.0, 1.0)  # f = 0 line is dropped when a lower residual is fitted
    frf = synthetic_frf(f, t, kind="accelerance")
    est = lsfd(frf, t.lambda2, band=(80.0, 600.0))
    assert est.band == (80.0, 600.0)
    assert np.allclose(est.residues, t.residues, atol=1e-8 * np.abs(t.residues).max())
    with pytest.raises(DataError):
        lsfd_arrays(frf.f, frf.data, t.lambda2, "accelerance")  # f = 0 with a lower residual
    with pytest.raises(DataError):
        lsfd(frf, t.lambda2, damping="coulomb")
