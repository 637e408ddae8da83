"""General 3x3 support matrices (issue 13 item 3): ``MatrixSupport`` / ``Support.general``.

References: ``Support.inclined`` / ``LawSupport`` (the symmetric limit), the transpose identity of
the non-self-adjoint problem ``H(K^T) = H(K)^T`` (exact for ``D^-1``), the Timoshenko IIE FE for
rotational and coupling terms, and the old Euler solver for constant non-symmetric matrices.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.timoshenko_fe import richardson
from ematk.errors import ModelError

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.05)
VISC = b.ViscousLaw(0.5 * KT, 30.0)


def _rel(a, ref):
    return float(np.nanmax(np.abs(a - ref) / np.nanmax(np.abs(ref), axis=0, keepdims=True)))


def _incl_pattern(theta_deg, R):
    th = np.deg2rad(theta_deg)
    c, s = np.cos(th), np.sin(th)
    return np.array([[R * c * c + s * s, (R - 1) * s * c, 0], [(R - 1) * s * c, R * s * s + c * c, 0], [0, 0, 0]])


def _nonsym(rng, scale):
    G = rng.normal(size=(3, 3)) + 0.3j * rng.normal(size=(3, 3))
    G[:2, 2] *= 0.05 * L  # force per rotation [N/rad]
    G[2, :2] *= 0.05 * L
    G[2, 2] *= (0.05 * L) ** 2
    return scale * (G @ G.T.conj() * 0.2 + 0.5 * np.diag([1, 1, (0.05 * L) ** 2]) + 0.3 * (G - G.T))


def test_constant_general_support_is_a_plain_support():
    s = b.Support.general(0.1, np.eye(3))
    assert isinstance(s, b.Support)
    m = b.general_support(0.1, terms=[(FRAC, np.eye(3))])
    assert isinstance(m, b.MatrixSupport) and m.is_symmetric and not m.is_constant


@pytest.mark.parametrize("theory", [b.euler(), b.timoshenko()])
def test_symmetric_limit_equals_inclined_and_law_supports(theory):
    f = np.linspace(0.0, 4000.0, 200)
    x, xr = [0.0, 0.4], [0.0, 0.2, L, 0.7]
    dirs = ["w", "w", "u", "slope"]
    # law-based general matrices = LawSupport of the same law and geometry
    ms = (b.MatrixSupport(0.05, terms=[(FRAC, _incl_pattern(30.0, 7.2))]),
          b.MatrixSupport(L - 0.05, terms=[(FRAC, _incl_pattern(-30.0, 7.2))]))
    beam, ls = b.law_setup(FRAC, R=7.2, theta_deg=30.0, beam=BEAM, x_supports=(0.05, L - 0.05))
    H = b.exact_frf_array(b.BeamSystem(BEAM, ms, theory), f, x, xr, "w", dirs, "accelerance", 0.05)
    ref = b.exact_frf_array(b.BeamSystem(beam, ls, theory), f, x, xr, "w", dirs, "accelerance", 0.05)
    assert _rel(H, ref) < 1e-12
    # hysteretic terms: constant, = Support.inclined / paper_setup on the old Euler path
    hy = b.HystereticLaw(KT, 0.1)
    ms = (b.MatrixSupport(0.0, terms=[(hy, _incl_pattern(45.0, 7.2))]),
          b.MatrixSupport(L, terms=[(hy, _incl_pattern(-45.0, 7.2))]))
    sysm = b.BeamSystem(BEAM, ms, theory)
    assert all(isinstance(s, b.Support) for s in sysm.supports)
    ref = b.exact_frf_array(b.paper_setup(34.0, 7.2, 0.1, 45.0).with_theory(theory), f, x, xr, "w", dirs)
    assert _rel(b.exact_frf_array(sysm, f, x, xr, "w", dirs), ref) < 1e-13


@pytest.mark.parametrize("theory", [b.euler(), b.timoshenko()])
def test_nonsymmetric_matrix_transpose_identity(theory):
    """``H(K^T) = H(K)^T`` over all direction pairs, while ``H(K)`` itself is not reciprocal."""
    rng = np.random.default_rng(3)
    G1, G2 = _nonsym(rng, 1.0), _nonsym(rng, 1.0)
    s1 = b.MatrixSupport(0.07, 0.2 * KT * G1, terms=[(FRAC, G1)])
    s2 = b.MatrixSupport(0.8, terms=[(VISC, G2)], func=lambda w: 0.1 * KT * (1 + 1e-3 * w)[..., None, None] * G1.T)
    A = b.BeamSystem(BEAM, (s1, s2), theory)
    B = b.BeamSystem(BEAM, (s1.transposed(), s2.transposed()), theory)
    assert not A.is_self_adjoint
    f = np.linspace(0.0, 4000.0, 120)
    x = [0.0, 0.07, 0.33, 0.8, L]
    dirs = ["w", "u", "slope", "w", "u"]
    HA = b.exact_frf_array(A, f, x, x, dirs, dirs, "receptance")
    HB = b.exact_frf_array(B, f, x, x, dirs, dirs, "receptance")
    np.testing.assert_allclose(HB, np.swapaxes(HA, 1, 2), rtol=1e-9, atol=1e-11 * np.abs(HA).max())
    assert _rel(HA, np.swapaxes(HA, 1, 2)) > 1e-3  # not reciprocal: the identity above is not vacuous


def test_constant_nonsymmetric_timoshenko_shear_limit_equals_old_euler_solver():
    rng = np.random.default_rng(5)
    sup = (b.Support.general(0.0, KT * _nonsym(rng, 1.0)), b.Support.general(L, KT * _nonsym(rng, 1.0)))
    E = b.BeamSystem(BEAM, sup)
    T = E.with_theory(b.shear_only(kappa=1e12))
    f = np.linspace(1.0, 4000.0, 150)
    x = [0.0, 0.3, L]
    dirs = ["w", "slope", "u"]
    assert _rel(b.exact_frf_array(T, f, x, x, dirs, dirs), b.exact_frf_array(E, f, x, x, dirs, dirs)) < 1e-8


def test_rotational_and_coupling_terms_match_timoshenko_fe():
    rng = np.random.default_rng(11)
    G = _nonsym(rng, 1.0)
    G[2, 2] += 2.0 * L**2  # a clear rotational stiffness on psi
    sup = (b.MatrixSupport(0.05, terms=[(FRAC, G)]), b.MatrixSupport(L - 0.05, terms=[(FRAC, G.T)]))
    system = b.BeamSystem(BEAM, sup, b.timoshenko())
    xf, xr = [0.0], [0.0, 0.05, 0.35, L]
    dirs = ["w", "slope", "w", "u"]
    fg = np.linspace(10.0, 3000.0, 1500)
    a = np.abs(b.exact_frf_array(system, fg, xf, [0.0], "w", "w", "receptance")[:, 0, 0])
    peaks = fg[1:-1][(a[1:-1] > a[:-2]) & (a[1:-1] > a[2:])]
    f = np.geomspace(30.0, 2900.0, 14)
    f = f[np.min(np.abs(f[:, None] / peaks[None, :] - 1.0), axis=1) > 0.05]
    H = b.exact_frf_array(system, f, xf, xr, "w", dirs, "receptance")
    h40 = b.fe_frf_array(system, f, xf, xr, 40, "w", dirs, "receptance")
    h80 = b.fe_frf_array(system, f, xf, xr, 80, "w", dirs, "receptance")
    assert _rel(H, richardson(h40, h80, 2.0)) < 1e-4
    # the rotational/coupling terms matter at this level
    H0 = b.exact_frf_array(system.with_supports([s.moved(s.x) for s in b.law_setup(
        FRAC, theta_deg=0.0, beam=BEAM, x_supports=(0.05, L - 0.05))[1]]), f, xf, xr, "w", dirs, "receptance")
    assert _rel(H0, H) > 1e-2


def test_matrix_support_round_trips_and_rejects_bad_input():
    rng = np.random.default_rng(2)
    s = b.MatrixSupport(0.1, KT * _nonsym(rng, 1.0), terms=[(FRAC, _nonsym(rng, 1.0)), (VISC, np.eye(3))],
                        name="mount")
    system = b.BeamSystem(BEAM, (s, b.Support.pinned(L)), b.timoshenko(kappa=0.8, nu=0.28))
    back = b.BeamSystem.from_dict(system.to_dict())
    w = np.array([0.0, 300.0, 2e4 - 40j])
    np.testing.assert_array_equal(back.supports[0].matrix(w), s.matrix(w))
    assert back.supports[0].name == "mount" and back.theory == system.theory
    np.testing.assert_array_equal(back.supports[1].C, system.supports[1].C)
    with pytest.raises(ModelError, match="callable"):
        b.BeamSystem(BEAM, (b.MatrixSupport(0.1, func=lambda w: np.zeros(np.shape(w) + (3, 3))),)).to_dict()
    with pytest.raises(ModelError, match="3x3"):
        b.MatrixSupport(0.1, np.eye(2))
    with pytest.raises(ModelError, match="terms"):
        b.MatrixSupport(0.1, terms=[FRAC])
    with pytest.raises(ModelError, match="x must be finite"):
        b.MatrixSupport(np.nan, np.eye(3))
