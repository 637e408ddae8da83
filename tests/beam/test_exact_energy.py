"""Derived quantities: strain energies, eta/gamma, delta_r, serialisation, warm starts."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import (
    Beam,
    BeamModes,
    exact_modes,
    ideal_setup,
    nonproportionality,
    normalized_loss_factor,
    paper_setup,
    refine_modes,
    strain_energies,
    strain_energy_ratios,
)
from ematk.errors import DataError

BEAM = Beam.paper()


def test_strain_energy_equals_kinetic_for_free_free_modes():
    """Undamped, no support energy: Pi_b + Pi_l = lambda^2 / 2 (Eq. 22 with Eq. 23)."""
    m = exact_modes(ideal_setup("free"), n_modes=10)
    pb, pl = strain_energies(m, square="plain")
    el = slice(m.n_rigid, None)
    np.testing.assert_allclose((pb + pl)[el], 0.5 * m.lambda2[el].real, rtol=1e-9)
    rb, _ = strain_energy_ratios(m)
    axial = np.isclose(m.f_hz, BEAM.c_axial / (2 * BEAM.L), rtol=1e-9)
    assert rb[axial][0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.abs(rb[el][~axial[el]] - 1.0) < 1e-12)


def test_normalized_loss_factor_rigid_regime_and_error(table2_modes):
    m = exact_modes(paper_setup(1e-3, 10.0, 0.1), n_modes=3)
    np.testing.assert_allclose(normalized_loss_factor(m, 0.1), 1.0, rtol=1e-3)  # Fig. 9: rigid modes -> 1
    assert np.all(normalized_loss_factor(table2_modes, 0.1) < 1.0)
    with pytest.raises(DataError):
        normalized_loss_factor(m, 0.0)


def test_nonproportionality_index_conventions(table2_modes):
    und = exact_modes(paper_setup(34, 7.2, 0.0), n_modes=10)
    for phase in ("eq23", "w0_real", "max_real"):
        assert np.all(nonproportionality(und, phase) < 1e-10)  # real (normal) modes
        d = nonproportionality(table2_modes, phase)
        assert np.all((d >= 0) & (d <= 1))
    # proportional damping (same loss factor everywhere, R = 1, no coupling): still real shapes
    rigid = exact_modes(paper_setup(1e-3, 10.0, 0.1), n_modes=3)
    assert np.all(nonproportionality(rigid, "max_real") < 1e-3)
    assert nonproportionality(table2_modes, "w0_real").max() > nonproportionality(table2_modes, "eq23").max()
    with pytest.raises(DataError):
        nonproportionality(table2_modes, "bogus")


def test_delta_is_invariant_to_a_common_phase_only_for_max_real(table2_modes):
    d1 = nonproportionality(table2_modes, "max_real")
    # a Fig. 11 grid (5 mm) and a finer grid give nearly the same index
    d2 = nonproportionality(table2_modes, "max_real", x=np.linspace(0, BEAM.L, 1001))
    np.testing.assert_allclose(d1, d2, atol=5e-3)


def test_to_dict_round_trip(table2_modes):
    m2 = BeamModes.from_dict(table2_modes.to_dict())
    np.testing.assert_allclose(m2.lambda2, table2_modes.lambda2, rtol=1e-14)
    x = np.linspace(0, BEAM.L, 9)
    for a, b in zip(m2.shapes(x), table2_modes.shapes(x)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    assert m2.complete == table2_modes.complete


def test_refine_modes_warm_start(table2_modes):
    near = paper_setup(36.0, 7.2, 0.1)
    r = refine_modes(near, table2_modes.lambda2)
    ref = exact_modes(near, n_modes=10)
    assert r.counts["newton_converged"] and not r.complete
    np.testing.assert_allclose(r.lambda2, ref.lambda2, rtol=1e-10)
