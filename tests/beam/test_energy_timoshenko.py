"""Modal energies of FE modes with Timoshenko theory and support laws (issue 13, energy method).

References: the element quadratic form ``0.5 phi^H K_b phi`` (the split into bending and shear is
computed from end forces instead), the exact Euler strain energies (Eq. 47-48, a different model),
and the loss factor of the complex eigenvalue (a different quantity that the energy method
approximates to O(eta^2)).
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.energy import fe_energies, strain_energies
from ematk.beam.fe.model import FEModel

BEAM = b.Beam.paper()
KT = 34.0 * BEAM.flexural_stiffness_scale


def _modes(system, n_elements=24, n_modes=8):
    m = FEModel(system, n_elements)
    return m, m.modes(n_modes=n_modes)


@pytest.mark.parametrize("theory", [b.euler(), b.timoshenko(), b.shear_only(), b.rotary_only()],
                         ids=["euler", "timoshenko", "shear", "rotary"])
def test_bending_plus_shear_equals_element_quadratic_form(theory):
    """Moments/shear force from end forces reproduce 0.5 phi^H K_b phi (measured 7e-15)."""
    m, md = _modes(b.paper_setup(34, 7.2, 0.1, 45).with_theory(theory))
    e = fe_energies(m, md)
    np.testing.assert_allclose(e["bending"] + e["shear"], md.strain_energy_bending, rtol=1e-10,
                               atol=1e-12 * e["total"].max())
    np.testing.assert_allclose(e["axial"], md.strain_energy_axial, rtol=1e-11, atol=1e-12 * e["total"].max())
    if theory.shear:
        # shear share grows with the mode's wavenumber: 0.15 % (mode 1) ... 6 % (mode 10, 40 el.)
        frac = e["shear"] / e["total"]
        assert 1e-4 < frac[0] < 5e-3 and frac.max() > 0.02
    else:
        assert np.all(e["shear"] == 0.0)


def test_euler_limit_equals_exact_strain_energies():
    """shear_only(kappa = 1e12): shear energy -> 0 and bending = the exact Eq. 47 (measured
    1.6e-9 ... 8e-6 with 80 elements: the FE discretisation)."""
    s = b.paper_setup(34, 7.2, 0.01, 45)
    pb, pl = strain_energies(b.exact_modes(s, n_modes=10))
    m, md = _modes(s.with_theory(b.shear_only(kappa=1e12)), 80, 10)
    e = fe_energies(m, md)
    assert np.all(e["shear"] < 1e-12 * e["total"])
    np.testing.assert_allclose(e["bending"], pb, rtol=3e-5)
    assert np.abs(e["axial"] - pl).max() < 3e-4 * pb.max()
    # and the Euler FE itself gives today's FE energies (80 elements: the quadratic form
    # phi^H K_b phi cancels between elements, measured 6e-11)
    m0, md0 = _modes(s, 80, 10)
    eb0 = fe_energies(m0, md0)["bending"]
    np.testing.assert_allclose(eb0, md0.strain_energy_bending, rtol=1e-9, atol=1e-10 * eb0.max())


def test_energy_method_loss_factor_constant_supports():
    """Hysteretic supports (gamma = 0.01), Timoshenko: sum Im U_s / sum Re U = eta_r (measured 4e-10)."""
    m, md = _modes(b.paper_setup(34, 7.2, 0.01, 45).with_theory(b.timoshenko()), 24, 10)
    e = fe_energies(m, md)
    np.testing.assert_allclose(e["eta_energy"], md.eta, rtol=1e-6)


@pytest.mark.parametrize("kind", ["maxwell", "fractional"])
def test_energy_method_loss_factor_laws_agrees_to_second_order(kind):
    """Law supports (FE law modes, Timoshenko): |eta_energy - eta_r| <= C eta^2.  Measured
    error / eta_max^2 = 0.38, 0.40, 0.45 (Maxwell) and 0.32, 0.33, 0.33 (fractional) for arm
    strengths 0.05, 0.2, 0.8: second order."""
    errs, etas = [], []
    for a in (0.05, 0.2):
        law = b.MaxwellLaw(KT, (a * KT,), (1e-3,)) if kind == "maxwell" else b.FractionalLaw(KT, 1 + a, 2e-4, 0.45, 0.0)
        beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
        m, md = _modes(b.BeamSystem(beam, sup, b.timoshenko()), 16, 8)
        e = fe_energies(m, md)
        errs.append(np.abs(e["eta_energy"] - md.eta).max())
        etas.append(md.eta.max())
        assert errs[-1] <= 0.6 * etas[-1] ** 2
        assert np.all(e["support_loss"] > 0) and np.all(e["support_storage"] > 0)
    slope = np.log(errs[1] / errs[0]) / np.log(etas[1] / etas[0])
    assert 1.7 < slope < 2.3
