"""Modal energies of the exact dsm modes (bending, shear, axial, supports, kinetic).

References: the closed-form pinned-pinned Timoshenko mode (``w = sin kx``, ``psi = Psi cos kx``), the
Rayleigh balance of strain and kinetic energy of an undamped mode, the FE energies
(:func:`ematk.beam.energy.fe_energies`, Timoshenko IIE element, Richardson of two meshes; law modes
on their own FE eigen-solve), the exact Euler strain energies (Eq. 47, the old Euler solver) and the
complex eigenvalue's loss factor.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm.modes import dsm_modes
from ematk.beam.energy import dsm_energies, energy_fractions, fe_energies, strain_energies
from ematk.beam.fe.model import FEModel
from ematk.beam.timoshenko_fe import richardson
from ematk.errors import DataError

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale


@pytest.mark.parametrize("theory", [b.timoshenko(), b.shear_only(), b.euler()], ids=["timo", "shear", "euler"])
def test_pinned_pinned_energies_equal_the_closed_form(theory):
    m = dsm_modes(b.ideal_setup("pinned").with_theory(theory), n_modes=6)  # below the first axial mode
    e = dsm_energies(m)
    fr = energy_fractions(e)
    om = b.pinned_pinned_omega(BEAM, theory, 6)
    np.testing.assert_allclose(m.omega, om, rtol=1e-10)
    k = np.arange(1, 7) * np.pi / L
    if theory.shear:
        kGA = 1.0 / theory.shear_flexibility(BEAM)
        Psi = (k**2 - BEAM.mu * om**2 / kGA) / k  # amplitude of psi for w = sin kx
        eb, es = BEAM.EI * k**2 * Psi**2, kGA * (k - Psi) ** 2
    else:
        eb, es = BEAM.EI * k**4, 0.0 * k
    np.testing.assert_allclose(fr["shear"], es / (eb + es), rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(fr["bending"], eb / (eb + es), rtol=1e-9)
    assert np.all(fr["axial"] < 1e-12) and np.all(fr["supports"] == 0.0)
    # undamped: strain = kinetic energy (Rayleigh)
    np.testing.assert_allclose(e["total"], e["kinetic"], rtol=1e-10)
    if theory.shear:
        assert fr["shear"][-1] > 0.05  # mode 6: 6 % in shear


def test_paper_supports_against_converged_fe_and_the_eigenvalue():
    """Table 2 supports (gamma 0.01), Timoshenko: every energy = FE Richardson 16/32 within 5e-4 of the
    total (measured 3.6e-4; 1.8e-4 for 20/40), closer than the 32-element FE itself (1.8e-3); the
    energy-method loss factor = eta_r (first order exact for constant supports)."""
    s = b.paper_setup(34, 7.2, 0.01, 45).with_theory(b.timoshenko())
    m = b.exact_modes(s, n_modes=8)
    e = dsm_energies(m)
    fe = []
    for ne in (16, 32):
        model = FEModel(s, ne)
        fe.append(fe_energies(model, model.modes(n_modes=8)))
    tot = e["total"][:, None]

    def col(a):
        return a if a.ndim == 2 else a[:, None]

    for key in ("bending", "shear", "axial", "support_storage", "support_loss"):
        ref = richardson(fe[0][key], fe[1][key], 2.0)
        err = np.abs(col(e[key]) - col(ref)) / tot
        assert err.max() < 5e-4, (key, err.max())
        if key == "bending":
            assert err.max() < 0.5 * (np.abs(col(e[key]) - col(fe[1][key])) / tot).max()
    np.testing.assert_allclose(e["eta_energy"], m.eta, rtol=1e-9)
    np.testing.assert_allclose(e["total"], e["kinetic"], rtol=1e-6)  # lightly damped: Rayleigh to O(eta^2)
    fr = energy_fractions(e)
    np.testing.assert_allclose(fr["bending"] + fr["shear"] + fr["axial"] + fr["supports"], 1.0, rtol=1e-12)
    assert fr["supports"].max() > 0.3 and fr["shear"].max() > 0.01


def test_euler_limit_equals_the_exact_euler_strain_energies():
    s = b.paper_setup(34, 7.2, 0.01, 45)
    m = b.exact_modes(s.with_theory(b.shear_only(kappa=1e12)), n_modes=8)  # the dsm path, Euler limit
    assert type(m).__name__ == "DSMModes"
    e = dsm_energies(m)
    pb, pl = strain_energies(b.exact_modes(s, n_modes=8))  # old Euler solver, Eq. 47-48
    np.testing.assert_allclose(e["bending"], pb, rtol=1e-7)
    np.testing.assert_allclose(e["axial"], pl, rtol=1e-6, atol=1e-9 * pb.max())
    assert np.all(e["shear"] < 1e-9 * e["total"])


def test_law_supports_fractions_against_fe_law_modes():
    """Fractional mounts (eta up to 0.2): support share per mode = the FE law modes' (10 elements: measured
    8.5e-4 in the support share, 1.4e-3 in the shear share, 2.3e-3 in f; 2.4e-4, 5.7e-4 and 6.9e-4 at 16);
    the energy-method loss factor = eta_r to second order."""
    law = b.FractionalLaw(KT, 3.0, 2e-4, 0.45, 0.0)
    beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
    s = b.BeamSystem(beam, sup, b.timoshenko())
    m = b.exact_modes(s, n_modes=6)
    assert m.complete
    fr = energy_fractions(dsm_energies(m))
    model = FEModel(s, 10)
    md = model.modes(n_modes=6)
    fr_fe = energy_fractions(fe_energies(model, md))
    np.testing.assert_allclose(m.f_hz, md.f_hz, rtol=3e-3)
    assert np.abs(fr["supports"] - fr_fe["supports"]).max() < 2e-3
    assert np.abs(fr["shear"] - fr_fe["shear"]).max() < 3e-3
    e = dsm_energies(m)
    assert np.abs(e["eta_energy"] - m.eta).max() < 0.6 * m.eta.max() ** 2
    assert m.eta.max() > 0.15


def test_free_free_rigid_zeros_have_no_strain_energy():
    m = b.exact_modes(b.BeamSystem(BEAM, (), b.timoshenko()), n_modes=6)
    assert m.n_rigid == 3
    e = dsm_energies(m)
    fr = energy_fractions(e)
    assert np.all(e["total"][:3] == 0.0) and np.all(np.isnan(fr["bending"][:3]))
    np.testing.assert_allclose(e["total"][3:], e["kinetic"][3:], rtol=1e-10)
    assert np.all(fr["bending"][3:] + fr["shear"][3:] > 0.999)  # no supports, no axial strain
    with pytest.raises(DataError, match="DSMModes"):
        dsm_energies(b.exact_modes(b.paper_setup(34, 7.2, 0.1), n_modes=3))  # old Euler BeamModes
