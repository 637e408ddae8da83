"""Model definition: beam constants, support builders and sign conventions."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import (
    Beam,
    BeamSystem,
    Support,
    exact_modes,
    ideal_setup,
    paper_setup,
    self_adjointness,
)
from ematk.beam.system import INCH, PSI
from ematk.errors import ModelError


def test_paper_beam_constants():
    b = Beam.paper()
    assert b.E == pytest.approx(206.8427e9, rel=1e-6)
    assert b.L == pytest.approx(0.9144)
    assert b.A == pytest.approx(1290.32e-6, rel=1e-12)
    assert b.I == pytest.approx(0.0508 * 0.0254**3 / 12, rel=1e-12)
    assert b.rho == 7850.0
    assert b.mu == pytest.approx(7850.0 * 1290.32e-6)
    assert b.EI == pytest.approx(b.E * b.I) and b.EA == pytest.approx(b.E * b.A)
    p = Beam.paper(printed=True)
    assert p.E == 207e9 and p.L == 0.914 and p.A == pytest.approx(b.A)
    assert PSI == pytest.approx(6894.757, rel=1e-7) and INCH == 0.0254


def test_printed_constants_are_high_by_a_tenth_of_a_percent():
    f = exact_modes(paper_setup(34, 7.2, 0.1), n_modes=10).f_hz
    fp = exact_modes(paper_setup(34, 7.2, 0.1, beam=Beam.paper(printed=True)), n_modes=10).f_hz
    rel = fp / f - 1
    assert np.all(rel > 0.0007) and np.all(rel < 0.0016)


def test_rectangular_and_bad_beams():
    b = Beam.rectangular(1.0e9, 1000.0, 2.0, 0.1, 0.02)
    assert b.A == pytest.approx(0.002) and b.I == pytest.approx(0.1 * 0.02**3 / 12)
    with pytest.raises(ModelError):
        Beam(-1.0, 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ModelError):
        Beam.rectangular(1.0, 1.0, 1.0, 0.0, 1.0)


@pytest.mark.parametrize("theta", [0.0, 30.0, 45.0, 72.0])
def test_inclined_support_eqs_31_to_33(theta):
    b = Beam.paper()
    kbar, R, g = 34.0, 7.2, 0.1
    s = Support.inclined(kbar, R, theta, g, b, 0.0)
    kt = kbar * b.EI / b.L**3
    c, sn = np.cos(np.deg2rad(theta)), np.sin(np.deg2rad(theta))
    ref = kt * (1 + 1j * g) * np.array([[R * c * c + sn * sn, (R - 1) * sn * c, 0], [(R - 1) * sn * c, R * sn * sn + c * c, 0], [0, 0, 0]])
    np.testing.assert_allclose(s.K, ref, rtol=1e-14, atol=1e-14 * kt)
    # k_l = R k_t along e_l = (cos, sin), k_t along e_t = (-sin, cos)
    el, et = np.array([c, sn, 0]), np.array([-sn, c, 0])
    assert el @ s.K.real @ el == pytest.approx(R * kt)
    assert et @ s.K.real @ et == pytest.approx(kt)


def test_paper_setup_is_the_opposing_pair_of_eq34():
    b = Beam.paper()
    kbar, R = 34.0, 7.2
    sys_ = paper_setup(kbar, R, 0.1, gamma2=0.2)
    k = kbar * b.EI / (2 * b.L**3)
    kI = k * np.array([[R + 1, R - 1, 0], [R - 1, R + 1, 0], [0, 0, 0]]) * (1 + 0.1j)
    kII = k * np.array([[R + 1, 1 - R, 0], [1 - R, R + 1, 0], [0, 0, 0]]) * (1 + 0.2j)
    np.testing.assert_allclose(sys_.supports[0].K, kI, rtol=1e-14, atol=1e-14 * abs(k))
    np.testing.assert_allclose(sys_.supports[1].K, kII, rtol=1e-14, atol=1e-14 * abs(k))
    assert sys_.supports[0].x == 0.0 and sys_.supports[1].x == b.L
    assert sys_.is_self_adjoint
    inner = paper_setup(kbar, R, 0.1, x_supports=(0.05, b.L - 0.05))
    assert inner.positions.tolist() == [0.05, b.L - 0.05]


def test_same_sense_inclination_misses_table2():
    """NOTES.md: same-sense supports miss Table 2 by up to ~24 Hz; opposing reproduce it."""
    b = Beam.paper()
    same = BeamSystem(b, (Support.inclined(34, 7.2, 45, 0.1, b, 0.0), Support.inclined(34, 7.2, 45, 0.1, b, b.L)))
    f_same = exact_modes(same, n_modes=10).f_hz
    f_opp = exact_modes(paper_setup(34, 7.2, 0.1), n_modes=10).f_hz
    assert np.abs(f_same - f_opp).max() > 10.0


def test_eq30_factor_two_misses_table2():
    f_half = exact_modes(paper_setup(17, 7.2, 0.1), n_modes=10).f_hz  # kbar EI / (2 L^3) taken literally
    f_ok = exact_modes(paper_setup(34, 7.2, 0.1), n_modes=10).f_hz
    assert np.abs(f_half - f_ok).max() > 20.0


def test_from_paper_frame_conversion_flips_slope_couplings():
    k = np.arange(1.0, 10.0).reshape(3, 3)
    k = k + k.T
    s2 = Support.from_paper(1.0, k, "II")
    sign = np.array([[1, 1, -1], [1, 1, -1], [-1, -1, 1]])
    np.testing.assert_allclose(s2.K, k * sign)
    np.testing.assert_allclose(Support.from_paper(0.0, k, "I").K, k)
    with pytest.raises(ModelError):
        Support.from_paper(0.0, k, "III")


def test_supports_at_one_position_are_merged_and_validated():
    b = Beam.paper()
    K = np.diag([1.0, 2.0, 3.0])
    sys_ = BeamSystem(b, (Support.spring(0.3, K), Support.spring(0.3, 2 * K), Support.pinned(0.3)))
    assert len(sys_.supports) == 1
    np.testing.assert_allclose(sys_.supports[0].K, 3 * K)
    assert sys_.supports[0].n_constraints == 2
    with pytest.raises(ModelError):
        BeamSystem(b, (Support.free(1.5),))
    with pytest.raises(ModelError):
        Support.spring(0.0, np.eye(2))


def test_self_adjointness_report():
    b = Beam.paper()
    K = np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) * 1e5
    sys_ = BeamSystem(b, (Support.spring(0.0, K), Support.spring(b.L, np.eye(3) * 1e5)))
    rep = self_adjointness(sys_)
    assert not rep["self_adjoint"] and not sys_.is_self_adjoint
    assert rep["supports"][0]["asymmetry"] > 0.5 and rep["supports"][1]["asymmetry"] == 0.0
    assert paper_setup(34, 7.2, 0.1).is_self_adjoint  # complex symmetric counts as self-adjoint


@pytest.mark.parametrize("theta", [30.0, 45.0, 60.0])
def test_angled_roller_obeys_eq43_and_corrected_eq44(theta):
    """w/u = -cot(theta) and -EI w'''/(EA u') = tan(theta) at x = 0 (Eq. 46 mirrored at L)."""
    b = Beam.paper()
    m = exact_modes(ideal_setup("roller", theta_deg=theta), n_modes=6)
    t = np.tan(np.deg2rad(theta))
    d0 = m.derivatives([0.0])
    dL = m.derivatives([b.L])
    for r in range(1, 6):
        assert d0["W"][r, 0] / d0["U"][r, 0] == pytest.approx(-1 / t, rel=1e-8)
        assert (-b.EI * d0["d3W"][r, 0]) / (b.EA * d0["dU"][r, 0]) == pytest.approx(t, rel=1e-6)
        assert abs(d0["d2W"][r, 0]) <= 1e-8 * np.abs(m.derivatives(np.linspace(0, b.L, 50))["d2W"][r]).max()
        assert dL["W"][r, 0] / dL["U"][r, 0] == pytest.approx(1 / t, rel=1e-8)
        assert (-b.EI * dL["d3W"][r, 0]) / (b.EA * dL["dU"][r, 0]) == pytest.approx(-t, rel=1e-6)


def test_roller_depends_on_theta_and_tends_to_pinned():
    f30 = exact_modes(ideal_setup("roller", theta_deg=30.0), n_modes=6).f_hz
    f45 = exact_modes(ideal_setup("roller", theta_deg=45.0), n_modes=6).f_hz
    f90 = exact_modes(ideal_setup("roller", theta_deg=90.0), n_modes=6).f_hz
    fpin = exact_modes(ideal_setup("pinned-roller"), n_modes=6).f_hz
    assert abs(f30[2] - f45[2]) > 10.0
    np.testing.assert_allclose(f90, fpin, rtol=1e-10)


def test_stiff_inclined_limit_is_the_mirrored_roller():
    """kbar -> inf, k_l -> 0 of Eq. 34 at 45 deg: the roller of Eq. 43 mirrored (same eigenvalues).

    The approach is O(1/kbar) (times (beta L)^3 for mode r), so the error must
    fall tenfold per decade of kbar.
    """
    f_rol = exact_modes(ideal_setup("roller", theta_deg=45.0), n_modes=6).f_hz
    err = []
    for kbar in (1e5, 1e6):
        f_lim = exact_modes(paper_setup(kbar, 1e-6 / kbar, 0.0), n_modes=6).f_hz  # k_l = 1e-6 EI / L^3
        assert f_lim[0] < 1e-2 * f_rol[1]
        err.append(np.abs(f_lim[1:] / f_rol[1:] - 1).max())
    assert err[1] < 2e-3
    assert 7.0 < err[0] / err[1] < 13.0


def test_ideal_setup_rejects_unknown_end():
    with pytest.raises(ModelError):
        ideal_setup("hinged")
    with pytest.raises(ModelError):
        Support.roller(0.0, 45.0, side=2)
