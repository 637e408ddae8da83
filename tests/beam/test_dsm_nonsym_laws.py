"""Counted roots and biorthogonal modes of non-symmetric frequency-dependent support matrices.

References, none of them the dsm's eigen-solve: the continuous-beam solver ``ematk.virtual_beam``
(segment waves, its own Newton), the FE law modes (Timoshenko IIE element, laws at the complex
eigenvalue), the old Euler solver (``ematk.beam.exact``) for constant non-symmetric matrices, and
the direct dynamic-stiffness FRF ``D(omega)^-1`` (a linear solve, no eigenvectors) for the residues.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm.general import argument_modes
from ematk.beam.dsm.general_modes import general_modes
from ematk.beam.dsm.nodal import receptance
from ematk.virtual_beam import ContinuousBeam, PointSupport

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.05)
XS = (0.05, L - 0.05)


def _pattern(theta_deg, R, c, rot):
    """Inclined mount with a rotational term and circulatory (skew) couplings ``c`` [-]."""
    th = np.deg2rad(theta_deg)
    el = np.array([np.cos(th), np.sin(th), 0.0])
    et = np.array([-np.sin(th), np.cos(th), 0.0])
    G = R * np.outer(el, el) + np.outer(et, et)
    G[2, 2] = rot * L**2
    G[0, 1] += c
    G[1, 0] -= c
    G[1, 2] += 0.3 * c * L
    return G


G1, G2 = _pattern(40.0, 5.0, 0.8, 0.01), _pattern(-50.0, 6.0, -0.6, 0.02)


def _system(theory=None):
    sup = (b.MatrixSupport(XS[0], terms=[(FRAC, G1)]), b.MatrixSupport(XS[1], terms=[(FRAC, G2)]))
    return b.BeamSystem(BEAM, sup, theory or b.timoshenko())


def _rel(a, ref):
    return float(np.max(np.abs(a - ref)) / np.max(np.abs(ref)))


def _continuous(system):
    # the support matrices written out again from the law (not MatrixSupport.matrix)
    sups = [PointSupport(x, (lambda w, G=G: np.asarray(FRAC.k(np.asarray(w, complex))).reshape(-1)[:, None, None]
                             * G[None])) for x, G in zip(XS, (G1, G2))]
    return ContinuousBeam(system.beam, system.theory, sups)


@pytest.mark.parametrize("theory", [b.timoshenko(), b.euler()])
def test_nonsymmetric_law_roots_counted_against_continuous_beam_and_fe(theory):
    system = _system(theory)
    assert not system.is_self_adjoint and system.is_frequency_dependent
    m = b.exact_modes(system, f_max=1000.0)
    assert m.complete, m.counts["reason"]
    assert "argument principle" in m.counts["reason"] and "argument-principle count, " in m.counts["reason"]
    assert m.counts["argument_count"] >= m.n_modes
    # every root is a root of the continuous beam (another exact model): Newton there from 0.3 % off
    lam = np.sqrt(m.lambda2)
    np.testing.assert_allclose(_continuous(system).eigenvalues(lam * (1 + 3e-3), tol=1e-12), lam, rtol=1e-8)
    # completeness and values against the FE law modes (10 elements: within 3e-3 below 1 kHz)
    fe = b.fe_modes(system, n_elements=10, f_max=1100.0, method="iterate")
    fe_f = np.asarray(fe.f_hz)
    sel = fe_f <= 1000.0 * (1 + 3e-3)
    assert sel.sum() == m.n_modes == 6
    np.testing.assert_allclose(m.f_hz, fe_f[sel], rtol=3e-3)
    assert np.max(np.abs(m.eta - np.asarray(fe.eta)[sel])) < 5e-4
    assert m.eta.max() > 0.3  # heavily damped support modes are in the band


def _residue_check(system, m, x, d):
    """``lim (lambda_r^2 - omega^2) H(omega)`` of the direct FRF against ``Psi_r(x_o) Psi~_r(x_i)``."""
    U, W, S = m.shapes(x)
    Ul, Wl, Sl = m.shapes(x, side="left")
    P, Pl = np.stack([U, W, S]), np.stack([Ul, Wl, Sl])
    lam = np.sqrt(m.lambda2)
    errs, asym = [], []
    for r in range(m.n_rigid, m.n_modes):
        res = P[d, r, np.arange(x.size)][:, None] * Pl[d, r, np.arange(x.size)][None, :]
        # symmetric four-point average around the pole: the O(eps) term cancels
        om = lam[r] * (1 + 1e-5 * np.array([1, -1, 1j, -1j]))
        H = receptance(system, om, x, d, x, d)
        lim = np.mean(H * (m.lambda2[r] - om**2)[:, None, None], axis=0)
        errs.append(np.abs(lim - res).max() / np.abs(res).max())
        asym.append(np.abs(res - res.T).max() / np.abs(res).max())
    return np.array(errs), np.array(asym)


def test_biorthogonal_modes_give_the_residues_of_the_direct_frf():
    """Left and right shapes, ``u^T (-dD/dsh) v = 1``: the modal expansion's residues are exact."""
    system = _system()
    m = b.exact_modes(system, f_max=1000.0)
    x = np.array([0.0, XS[0], 0.31, 0.6, L])
    d = np.array([1, 0, 2, 1, 1])
    errs, asym = _residue_check(system, m, x, d)
    assert errs.max() < 1e-6
    assert asym.max() > 1e-2  # left != right shapes: the residue matrix is not reciprocal
    # the adjoint system (K^T) has the same roots, its right shapes are the left shapes of K
    adj = system.with_supports([s.transposed() for s in system.supports])
    ma = b.exact_modes(adj, f_max=1000.0)
    assert ma.complete
    np.testing.assert_allclose(ma.lambda2, m.lambda2, rtol=1e-9)
    Wa, Wla = ma.shapes(x).w, ma.shapes(x, side="left").w
    W, Wl = m.shapes(x).w, m.shapes(x, side="left").w
    np.testing.assert_allclose(Wa[:, :, None] * Wla[:, None, :], Wl[:, :, None] * W[:, None, :],
                               rtol=1e-6, atol=1e-8 * np.abs(W).max() ** 2)


def test_constant_nonsymmetric_frozen_problem_counted_by_the_argument_principle():
    """The frozen problem of the law path: roots complete by the count, = the old Euler solver."""
    system = _system(b.euler()).at(2 * np.pi * 300.0)
    assert not system.is_self_adjoint and not system.is_frequency_dependent
    r = argument_modes(system, None, 2000.0)
    assert r.complete, r.counts["reason"]
    ref = b.exact_modes(system, f_max=2000.0)  # ematk.beam.exact: Euler, constant non-symmetric
    assert ref.complete and ref.n_modes == 7
    lam = r.lambda2[np.sqrt(np.maximum(r.lambda2.real, 0)) / (2 * np.pi) <= 2000.0]
    np.testing.assert_allclose(lam, ref.lambda2, rtol=1e-9)
    # modes (left and right) of the constant problem: the modal expansion converges to the direct FRF
    mt = general_modes(system.with_theory(b.timoshenko()), 16, None)
    assert mt.complete, mt.counts["reason"]
    f = np.linspace(20.0, 1500.0, 200)
    x = [0.0, 0.31, L]
    err = np.zeros(2)
    for fd, rd in (("w", "w"), ("u", "w"), ("w", "slope"), ("slope", "u")):
        H = b.exact_frf_array(mt.system, f, x, x, fd, rd, "receptance")
        err = np.maximum(err, [_rel(b.modal_expansion_frf_array(mt, f, x, x, fd, rd, "receptance", n_modes=n), H)
                               for n in (6, 16)])
    assert err[1] < 0.3 * err[0] and err[1] < 5e-3  # measured 0.66 and 1.9e-3


def test_callable_nonsymmetric_support_is_not_called_complete():
    sup = (b.MatrixSupport(XS[0], terms=[(FRAC, G1)]),
           b.MatrixSupport(XS[1], func=lambda w: np.asarray(FRAC.k(np.asarray(w, complex)))[..., None, None] * G2))
    m = b.exact_modes(b.BeamSystem(BEAM, sup, b.timoshenko()), f_max=600.0)
    assert not m.complete
    assert "not analytic" in m.counts["reason"]
    # the roots are still those of the law system (the callable is the same law)
    ref = b.exact_modes(_system(), f_max=600.0)
    np.testing.assert_allclose(m.lambda2, ref.lambda2, rtol=1e-8)


def test_a_root_missed_by_the_seeds_is_found_by_the_count(monkeypatch):
    """Non-symmetric frozen problem: drop one FE seed; the argument-principle count exceeds the roots
    found, the deflated search supplies the missing one, and the result equals the full set."""
    from ematk.beam.dsm import general

    system = _system(b.timoshenko()).at(2 * np.pi * 300.0)
    full = argument_modes(system, None, 1500.0)
    real = general._seeds

    def lossy(*args):
        lam = real(*args)
        return np.delete(lam, 2)

    monkeypatch.setattr(general, "_seeds", lossy)
    r = argument_modes(system, None, 1500.0)
    assert r.complete, r.counts["reason"]
    assert r.counts["added_by_search"] >= 1

    def band(lam):
        return lam[np.sqrt(np.maximum(lam.real, 0)) / (2 * np.pi) <= 1500.0]

    assert full.complete and band(full.lambda2).size == 7
    np.testing.assert_allclose(band(r.lambda2), band(full.lambda2), rtol=1e-9)


def test_exact_modes_counts_constant_nonsymmetric_timoshenko_against_fe():
    """``exact_modes`` on constant non-symmetric supports: counted by the argument principle (up to 24
    modes), equal to the Timoshenko FE (Richardson 16/32) and above the band to the FE path's roots."""
    from ematk.beam.timoshenko_fe import richardson

    system = _system(b.timoshenko()).at(2 * np.pi * 300.0)
    m = b.exact_modes(system, n_modes=8)
    assert m.complete and "argument principle" in m.counts["reason"], m.counts["reason"]
    fe = [np.asarray(b.fe_modes(system, n_elements=ne, n_modes=10).lambda2)[:8] for ne in (16, 32)]
    ref = richardson(fe[0], fe[1], 2.0)
    err = np.abs(m.lambda2 / ref - 1)
    assert err.max() < 5e-4, err.max()  # measured 3e-7 (mode 1) ... 3.6e-4 (mode 8)
    assert err.max() < 0.5 * np.abs(m.lambda2 / fe[1] - 1).max()  # the FE converges towards it



def test_fe_law_modes_auto_method_takes_matrix_supports():
    # MatrixSupport.terms is an attribute (LawSupport.terms a method): method="auto" raised AttributeError
    system = _system(b.euler())
    auto = b.fe_modes(system, n_elements=6, f_max=600.0)
    it = b.fe_modes(system, n_elements=6, f_max=600.0, method="iterate")
    assert auto.n_modes == it.n_modes >= 2
    np.testing.assert_allclose(auto.lambda2, it.lambda2, rtol=1e-10)
