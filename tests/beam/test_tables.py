"""Tables 2, 3 and 4 of the paper, scored entry by entry.

The printed values below are the certified reference (as in lmfit's NIST
tests); each table entry is its own test case.  Counting conventions per
NOTES.md: both free-free columns list the three planar rigid-body zeros (the
flexure column then skips the 2807 Hz longitudinal mode), pinned-pinned lists
flexural modes only, the angled roller lists one zero then every coupled mode.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import strain_energy_ratios

# Table 2, analytical column: (mode, omega_r / 2 pi [Hz], eta_r [-]) as printed.
TABLE2 = [
    (1, 62, 0.02),
    (2, 71, 0.10),
    (3, 194, 0.07),
    (4, 294, 0.07),
    (5, 513, 0.03),
    (6, 901, 0.01),
    (7, 1453, 0.00),
    (8, 2153, 0.00),
    (9, 2812, 0.00),
    (10, 2997, 0.00),
]

# Table 3 [Hz] as printed.
T3_FREE_FLEX = [0, 0, 0, 160, 442, 867, 1432, 2139, 2988]
T3_PINNED_FLEX = [71, 283, 636, 1131, 1768, 2546, 3465]
T3_ROLLER = [0, 71, 307, 633, 1154, 1724, 2551, 2644, 3568]
T3_FREE_LONG = [0, 0, 0, 2807, 5614]

# Table 4: (mode, Pi_b / Pi_total, Pi_l / Pi_total) as printed (mode 1 is rigid: "-").
TABLE4 = [
    (2, 1.00, 0.00),
    (3, 1.00, 0.00),
    (4, 0.99, 0.01),
    (5, 0.99, 0.01),
    (6, 0.92, 0.08),
    (7, 0.97, 0.03),
    (8, 0.18, 0.82),
    (9, 0.90, 0.10),
]

F_TOL_HZ = 1.0
ETA_TOL = 0.01
RATIO_TOL = 0.015


@pytest.mark.parametrize(("mode", "f_ref", "eta_ref"), TABLE2, ids=[f"mode{r[0]}" for r in TABLE2])
def test_table2_frequency(table2_modes, mode, f_ref, eta_ref):
    assert table2_modes.complete
    assert abs(table2_modes.f_hz[mode - 1] - f_ref) <= F_TOL_HZ


@pytest.mark.parametrize(("mode", "f_ref", "eta_ref"), TABLE2, ids=[f"mode{r[0]}" for r in TABLE2])
def test_table2_loss_factor(table2_modes, mode, f_ref, eta_ref):
    assert abs(table2_modes.eta[mode - 1] - eta_ref) <= ETA_TOL


def _flexural_and_axial(modes):
    """Split the elastic modes by strain energy (rigid zeros kept apart)."""
    rb, _ = strain_energy_ratios(modes)
    f = modes.f_hz
    rigid = f[: modes.n_rigid]
    el = np.arange(modes.n_rigid, modes.n_modes)
    flex = f[el[rb[el] > 0.5]]
    axial = f[el[rb[el] <= 0.5]]
    return rigid, flex, axial


@pytest.mark.parametrize(("r", "f_ref"), list(enumerate(T3_FREE_FLEX, 1)), ids=lambda v: str(v))
def test_table3_free_free_flexure(ideal_modes, r, f_ref):
    m = ideal_modes["free"]
    assert m.complete and m.n_rigid == 3
    rigid, flex, _ = _flexural_and_axial(m)
    listed = np.concatenate([rigid, flex])
    assert abs(listed[r - 1] - f_ref) <= F_TOL_HZ


@pytest.mark.parametrize(("r", "f_ref"), list(enumerate(T3_PINNED_FLEX, 1)), ids=lambda v: str(v))
def test_table3_pinned_pinned_flexure(ideal_modes, r, f_ref):
    m = ideal_modes["pinned"]
    assert m.complete and m.n_rigid == 0
    _, flex, _ = _flexural_and_axial(m)
    assert abs(flex[r - 1] - f_ref) <= F_TOL_HZ


@pytest.mark.parametrize(("r", "f_ref"), list(enumerate(T3_ROLLER, 1)), ids=lambda v: str(v))
def test_table3_angled_roller(ideal_modes, r, f_ref):
    m = ideal_modes["roller"]
    assert m.complete and m.n_rigid == 1
    assert abs(m.f_hz[r - 1] - f_ref) <= F_TOL_HZ


@pytest.mark.parametrize(("r", "f_ref"), list(enumerate(T3_FREE_LONG, 1)), ids=lambda v: str(v))
def test_table3_free_free_longitudinal(ideal_modes, r, f_ref):
    m = ideal_modes["free"]
    rigid, _, axial = _flexural_and_axial(m)
    listed = np.concatenate([rigid, axial])
    assert abs(listed[r - 1] - f_ref) <= F_TOL_HZ


@pytest.mark.parametrize(("mode", "rb_ref", "rl_ref"), TABLE4, ids=[f"mode{r[0]}" for r in TABLE4])
def test_table4_strain_energy_ratio(ideal_modes, mode, rb_ref, rl_ref):
    m = ideal_modes["roller"]
    rb, rl = strain_energy_ratios(m)
    assert abs(rb[mode - 1] - rb_ref) <= RATIO_TOL
    assert abs(rl[mode - 1] - rl_ref) <= RATIO_TOL
    assert abs(rb[mode - 1] + rl[mode - 1] - 1.0) < 1e-12


def test_table4_rigid_mode_has_no_strain_energy(ideal_modes):
    rb, rl = strain_energy_ratios(ideal_modes["roller"])
    assert np.isnan(rb[0]) and np.isnan(rl[0])
