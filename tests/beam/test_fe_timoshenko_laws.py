"""FE model with Timoshenko theory and frequency-dependent (law) supports (issue 13).

References are independent of the code path under test: the closed-form pinned-pinned
Timoshenko frequencies, the Euler FE, issue 13's independently measured drops, constant-support
systems frozen at the line's frequency, a hand-built ``K + i omega C`` system, the determinant of
the nonlinear problem and a second eigen-method (state augmentation against Newton iteration).
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.fe.model import FEModel, law_modes, law_residual
from ematk.beam.timoshenko_fe import richardson
from ematk.errors import ModelError

BEAM = b.Beam.paper()
KT = 34.0 * BEAM.flexural_stiffness_scale  # k_t of Table 2 [N/m]
TABLE2 = dict(kbar=34.0, R=7.2, gamma=0.1, theta_deg=45.0)
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.05)
MAXWELL = b.MaxwellLaw(KT, (KT, 0.5 * KT), (1.0e-3, 1.0e-4))


def _law_system(law, R=7.2, theta_deg=45.0, theory=None):
    beam, sup = b.law_setup(law, R=R, theta_deg=theta_deg, beam=BEAM)
    return b.BeamSystem(beam, sup, theory)


def _table2():
    return b.paper_setup(TABLE2["kbar"], TABLE2["R"], TABLE2["gamma"], TABLE2["theta_deg"])


# --- 1. the system: theory field, law supports, dicts, the exact solver's limits ------------------
def test_theory_defaults_to_euler_and_round_trips():
    s = _table2()
    assert s.theory == b.euler() and s.is_euler
    d = s.with_theory(b.shear_only(kappa=0.7, nu=0.25)).to_dict()
    back = b.BeamSystem.from_dict(d)
    assert back.theory == b.shear_only(kappa=0.7, nu=0.25)
    old = {"beam": s.beam.to_dict(), "supports": [x.to_dict() for x in s.supports]}  # no "theory" key
    assert b.BeamSystem.from_dict(old).theory == b.euler()
    with pytest.raises(ModelError, match="theory must be a BeamTheory"):
        b.BeamSystem(BEAM, s.supports, "timoshenko")


def test_law_supports_round_trip_and_constant_ones_are_frozen():
    s = _law_system(FRAC)
    assert s.is_frequency_dependent and len(s.law_supports) == 2
    back = b.BeamSystem.from_dict(s.to_dict())
    w = np.array([10.0, 1000.0 - 5j])
    for a, c in zip(s.law_supports, back.law_supports):
        np.testing.assert_array_equal(a.matrix(w), c.matrix(w))
    hyst = _law_system(b.HystereticLaw.from_kbar(34.0, 0.1, BEAM))
    assert not hyst.is_frequency_dependent
    for a, c in zip(hyst.supports, _table2().supports):
        assert isinstance(a, b.Support)
        np.testing.assert_allclose(a.K, c.K, rtol=1e-15, atol=1e-15 * np.abs(c.K).max())


def test_exact_solver_rejects_laws_and_timoshenko():
    # the Euler exact solver's guard (the public exact_* functions route such systems to ematk.beam.dsm)
    with pytest.raises(ModelError, match="exact model supports theory='euler' with constant supports"):
        _law_system(FRAC).check_exact()
    with pytest.raises(ModelError, match="use model='fe'"):
        _table2().with_theory(b.timoshenko()).check_exact()
    _table2().check_exact()  # Euler, constant: fine


# --- 2. Timoshenko FE ---------------------------------------------------------------------------
def _flexural(modes, k):
    return modes.f_hz[modes.bending_ratio > 0.5][:k]


def test_pinned_pinned_timoshenko_fe_converges_to_closed_form():
    th = b.timoshenko()
    s = b.ideal_setup("pinned").with_theory(th)
    ref = b.pinned_pinned_f_hz(BEAM, th, 7)
    coarse = _flexural(FEModel(s, 80, sparse=False).modes(f_max=4000.0), 7)
    fine = _flexural(FEModel(s, 160, sparse=False).modes(f_max=4000.0), 7)
    assert np.all(np.abs(coarse / ref - 1) > np.abs(fine / ref - 1))  # converging
    np.testing.assert_allclose(richardson(coarse, fine, 2.0), ref, rtol=1e-5)
    # and it is not the Euler answer: the drop of mode 7 is 5.66 %
    assert ref[6] / b.pinned_pinned_f_hz(BEAM, b.euler(), 7)[6] == pytest.approx(1 - 0.05661, abs=2e-5)


def test_euler_limit_equals_euler_fe():
    s = _table2()
    e = b.fe_modes(s, n_elements=30, n_modes=10)
    lim = b.fe_modes(s.with_theory(b.shear_only(kappa=1e14)), n_elements=30, n_modes=10)
    # the eigenvalues to 1e-9: the lowest two (soft-support) modes carry ~4e-10 of dense-eigensolver
    # rounding (eps ||K|| / |lambda^2|), whatever the limit; the matrices themselves agree to 1e-10
    np.testing.assert_allclose(lim.lambda2, e.lambda2, rtol=1e-9)
    np.testing.assert_allclose(lim.lambda2[2:], e.lambda2[2:], rtol=1e-10)
    me, ml = FEModel(s, 30), FEModel(s.with_theory(b.shear_only(kappa=1e14)), 30)
    for A, B in ((ml.K, me.K), (ml.M, me.M)):
        assert np.abs(A - B).max() <= 1e-10 * np.abs(B).max()
    f = np.linspace(20.0, 3000.0, 7)
    He = b.fe_frf_array(s, f, 0.3, [0.1, 0.5], n_elements=30)
    Hl = b.fe_frf_array(s.with_theory(b.shear_only(kappa=1e14)), f, 0.3, [0.1, 0.5], n_elements=30)
    np.testing.assert_allclose(Hl, He, rtol=1e-9)


def test_table2_timoshenko_drops_match_issue_13():
    s = _table2()
    e = b.fe_modes(s, n_elements=80, n_modes=10).f_hz
    t = b.fe_modes(s.with_theory(b.timoshenko()), n_elements=80, n_modes=10).f_hz
    drop = 1.0 - t / e
    assert np.all(drop >= -1e-9)  # never stiffer
    # issue 13 (independent frame FE): 2997 -> 2849 Hz for the Table 2 case
    assert t[9] == pytest.approx(2849.0, abs=3.0)
    # its table (free-free frequencies 874, 1433, 2139, 2988 Hz: 1.5, 2.5, 3.6, 4.9 %) at the
    # neighbouring Table 2 modes 901, 1453, 2153, 2997 Hz
    np.testing.assert_allclose(100 * drop[[5, 6, 7, 9]], [1.5, 2.5, 3.6, 4.9], atol=0.1)
    assert drop[8] < 1e-4  # mode 9 (2812 Hz) is the axial mode: no shear, no rotary inertia


def test_timoshenko_direct_equals_modal_frf():
    s = _table2().with_theory(b.timoshenko())
    f = np.linspace(30.0, 3000.0, 9)
    Hd = b.fe_frf_array(s, f, 0.2, [0.2, 0.7], n_elements=24, kind="mobility")
    Hm = b.fe_frf_array(s, f, 0.2, [0.2, 0.7], n_elements=24, kind="mobility", method="modal")
    np.testing.assert_allclose(Hm, Hd, rtol=1e-8, atol=1e-10 * np.abs(Hd).max())


# --- 3. frequency-dependent supports in the direct FRF -------------------------------------------
F = np.linspace(5.0, 3500.0, 400)


def test_constant_valued_law_gives_the_constant_support_frf():
    # d = 1: k*(omega) = k0 (1 + i gamma0), today's hysteretic support, but through the law path
    flat = b.FractionalLaw(KT, 1.0, 2.0e-4, 0.45, 0.1)
    s = _law_system(flat)
    assert s.is_frequency_dependent
    for kind, tau in (("accelerance", None), ("mobility", 0.05)):
        H = b.fe_frf_array(s, F, 0.2, [0.2, 0.6], kind=kind, exp_window_tau=tau)
        H0 = b.fe_frf_array(_table2(), F, 0.2, [0.2, 0.6], kind=kind, exp_window_tau=tau)
        np.testing.assert_allclose(H, H0, rtol=1e-11, atol=1e-13 * np.abs(H0).max())


@pytest.mark.parametrize("tau", [None, 0.02])
def test_fractional_law_frf_equals_frozen_supports_line_by_line(tau):
    s = _law_system(FRAC)
    H = b.fe_frf_array(s, F, [0.1, 0.45], [0.3, 0.8], force_dir=["w", "u"], exp_window_tau=tau)
    for i in (0, 123, 399):
        f0 = F[i]
        omega0 = 2 * np.pi * f0 - (0.0 if tau is None else 1j / tau)
        frozen = s.at(omega0)
        assert not frozen.is_frequency_dependent
        H0 = b.fe_frf_array(frozen, [f0], [0.1, 0.45], [0.3, 0.8], force_dir=["w", "u"], exp_window_tau=tau)
        np.testing.assert_allclose(H[i], H0[0], rtol=1e-11, atol=1e-13 * np.abs(H0).max())
    # and the law matters: the frozen-at-f0 FRF differs elsewhere
    H0all = b.fe_frf_array(s.at(2 * np.pi * F[123]), F, [0.1, 0.45], [0.3, 0.8], force_dir=["w", "u"],
                           exp_window_tau=tau)
    assert np.abs(H0all[-1] - H[-1]).max() > 1e-3 * np.abs(H[-1]).max()


def test_viscous_law_frf_equals_hand_built_damping_matrix():
    k0, c, R, th = KT, 40.0, 3.0, 30.0
    s = _law_system(b.ViscousLaw(k0, c), R=R, theta_deg=th)
    xf, xr = 0.25, [0.05, 0.5]
    H = b.fe_frf_array(s, F, xf, xr, kind="receptance")
    # hand: the unit support matrix B of the geometry, K_s = k0 B, C_s = c B, (K + i omega C - omega^2 M)
    t = np.deg2rad(th)
    el, et = np.array([np.cos(t), np.sin(t), 0]), np.array([-np.sin(t), np.cos(t), 0])
    B1 = R * np.outer(el, el) + np.outer(et, et)
    B2 = R * np.outer(el * [1, -1, 1], el * [1, -1, 1]) + np.outer(et * [-1, 1, 1], et * [-1, 1, 1])
    spring = b.BeamSystem(BEAM, (b.Support.spring(0.0, k0 * B1), b.Support.spring(BEAM.L, k0 * B2)))
    m = FEModel(spring, 18, points=[xf] + xr)
    Kr, Mr = m.reduced()
    Cfull = np.zeros((m.n_dof, m.n_dof))
    for x, Bm in ((0.0, B1), (BEAM.L, B2)):
        d = 3 * m.node_index(x) + np.arange(3)
        Cfull[np.ix_(d, d)] += c * Bm
    Cr = m.T.T @ Cfull @ m.T
    w = 2 * np.pi * F
    Z = Kr[None] + 1j * w[:, None, None] * Cr[None] - w[:, None, None] ** 2 * Mr[None]
    Fv = m.T.T[:, [m.dof_index(xf, "w")]]
    X = np.linalg.solve(Z, np.broadcast_to(Fv, (F.size,) + Fv.shape))
    Hh = np.einsum("oi,fij->foj", m.T[[m.dof_index(x, "w") for x in xr]], X)
    np.testing.assert_allclose(H, Hh, rtol=1e-10, atol=1e-13 * np.abs(Hh).max())


# method="modal" with laws is implemented now: tests/beam/test_fe_law_modal.py


# --- 4. complex modes with frequency-dependent supports --------------------------------------------
def test_maxwell_augmentation_and_iteration_agree_and_are_roots():
    m = FEModel(_law_system(MAXWELL), 18)
    aug = law_modes(m, 10, method="augment")
    raw = law_modes(m, 10, method="augment", polish=False)
    it = law_modes(m, 10, method="iterate")
    assert aug.complete and not it.complete
    np.testing.assert_allclose(raw.lambda2, it.lambda2, rtol=1e-6)  # the unpolished pencil roots
    np.testing.assert_allclose(aug.lambda2, it.lambda2, rtol=1e-9)
    res = law_residual(m, it.lambda2)
    off = law_residual(m, it.lambda2 * (1 + 1e-6))
    assert res.max() < 1e-14 and np.all(off > 100 * res)
    # the arms stiffen and damp: above the frozen static-stiffness modes, eta > 0
    static = b.fe_modes(_law_system(b.HystereticLaw(KT, 0.0)), n_modes=10)
    assert np.all(it.f_hz >= static.f_hz - 1e-9) and np.all(it.eta > 0)


def test_fractional_iteration_converges_to_roots():
    m = FEModel(_law_system(FRAC), 18)
    md = law_modes(m, 8)  # auto: fractional -> iteration
    assert not md.complete
    res = law_residual(m, md.lambda2)
    off = law_residual(m, md.lambda2 * (1 + 1e-7))
    assert res.max() < 1e-14 and np.all(off > 10 * res)
    # independent check of each root: the frozen-law linear problem at omega_r = lambda_r has it
    for lam2 in md.lambda2[[0, 4, 7]]:
        frozen = b.fe_modes(_law_system(FRAC).at(np.sqrt(lam2)), n_modes=10)
        assert np.min(np.abs(frozen.lambda2 / lam2 - 1)) < 1e-9
    with pytest.raises(ModelError, match="Maxwell, viscous or hysteretic"):
        law_modes(m, 3, method="augment")


def test_constant_valued_law_modes_equal_constant_support_modes():
    flat = b.FractionalLaw(KT, 1.0, 2.0e-4, 0.45, 0.1)
    md = b.fe_modes(_law_system(flat), n_modes=10)
    ref = b.fe_modes(_table2(), n_modes=10)
    np.testing.assert_allclose(md.lambda2, ref.lambda2, rtol=1e-9)
    np.testing.assert_allclose(md.eta, ref.eta, atol=1e-9)


def test_laws_with_timoshenko_theory():
    s = _law_system(FRAC, theory=b.timoshenko())
    H = b.fe_frf_array(s, F, 0.3, 0.6, kind="mobility")
    i = 250
    H0 = b.fe_frf_array(s.at(2 * np.pi * F[i]), [F[i]], 0.3, 0.6, kind="mobility")
    np.testing.assert_allclose(H[i], H0[0], rtol=1e-11)
    m = FEModel(s, 18)
    md = law_modes(m, 10)
    assert law_residual(m, md.lambda2).max() < 1e-14
    # the Timoshenko beam on the same laws is softer at the top mode than the Euler one (shear)
    me = law_modes(FEModel(_law_system(FRAC), 18), 10)
    assert md.f_hz[-1] < 0.97 * me.f_hz[-1]
