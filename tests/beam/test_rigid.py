"""Rigid-body formulation (Section 5, Eqs. 35-37) against closed forms and the elastic models."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import Beam, BeamSystem, Support, ideal_setup, paper_setup
from ematk.beam.fe import fe_modes
from ematk.beam.rigid import (
    eigenvalue_difference,
    eq36_lambda2,
    eq37_vectors,
    rigid_body_modes,
    rigid_matrices,
    rigid_transition_kbar,
)
from ematk.errors import ModelError

BEAM = Beam.paper()


@pytest.mark.parametrize("R, gamma, kbar", [(7.2, 0.1, 34.0), (10.0, 0.0, 1e-3), (0.3, 0.25, 2.0)])
def test_rigid_model_reproduces_eq36_and_eq37(R: float, gamma: float, kbar: float) -> None:
    r = rigid_body_modes(paper_setup(kbar, R, gamma))
    assert np.allclose(r.lambda2, eq36_lambda2(kbar, R, gamma, BEAM), rtol=1e-12)
    V = eq37_vectors(R, BEAM.L)
    for j in (0, 2):  # coupled axial/rotation modes: parallel to Eq. 37 (mode 1 = minus root)
        v, p = V[:, j], r.psi[:, j]
        assert abs(abs(v @ p) / (np.linalg.norm(v) * np.linalg.norm(p)) - 1) < 1e-12
    assert np.allclose(r.psi.T @ np.diag([BEAM.mass, BEAM.mass, BEAM.mass * BEAM.L**2 / 12]) @ r.psi, np.eye(3))
    # real eigenvectors although the stiffness is complex (Section 5)
    assert np.abs(r.psi.imag).max() < 1e-12 * np.abs(r.psi).max()


def test_eq35_matrix() -> None:
    kbar, R = 3.0, 7.2
    K, M, T = rigid_matrices(paper_setup(kbar, R, 0.0))
    L = BEAM.L
    want = kbar * BEAM.EI / (2 * L**3) * np.array(
        [[2 * (R + 1), 0, L * (1 - R)], [0, 2 * (R + 1), 0], [L * (1 - R), 0, (R + 1) * L**2 / 2]]
    )
    assert np.allclose(K, want, rtol=1e-13, atol=1e-9 * np.abs(want).max())
    assert T.shape == (3, 3)


@pytest.mark.parametrize("R", [7.2, 10.0])
def test_fe_approaches_eq36_as_kbar_to_zero(R: float) -> None:
    """The elastic correction to Eq. 36 is O(kbar) down to kbar = 1e-7 (no round-off floor)."""
    kbars = 10.0 ** -np.arange(1, 8)
    diffs = []
    for kbar in kbars:
        m = fe_modes(paper_setup(kbar, R, 0.1), 18, n=4)
        diffs.append(np.abs(m.lambda2[:3] / eq36_lambda2(kbar, R, 0.1, BEAM) - 1))
    diffs = np.array(diffs)
    assert np.all(diffs[-1] < 1e-8)
    ratio = diffs[1:] / diffs[:-1]
    assert np.all((ratio > 0.09) & (ratio < 0.11)), ratio


def test_roller_rigid_mode_and_constraints() -> None:
    r = rigid_body_modes(ideal_setup("roller", 45.0))
    assert r.n == 1 and r.lambda2[0] == 0
    U, W, _ = r.shapes([0.0, BEAM.L])
    c = np.cos(np.pi / 4)
    assert abs(c * U[0, 0] + c * W[0, 0]) < 1e-12 and abs(c * U[0, 1] - c * W[0, 1]) < 1e-12
    assert rigid_body_modes(ideal_setup("clamped")).n == 0


def test_interior_supports_shift_rotation_stiffness() -> None:
    """Supports moved inwards: K_33 = sum k_22 (x - L/2)^2 (no coupling for R = 1)."""
    x1, x2 = 0.05, BEAM.L - 0.05
    K, _, _ = rigid_matrices(paper_setup(5.0, 1.0, 0.0, x_supports=(x1, x2)))
    kt = 5.0 * BEAM.EI / BEAM.L**3
    assert np.isclose(K[2, 2].real, kt * ((x1 - BEAM.L / 2) ** 2 + (x2 - BEAM.L / 2) ** 2))
    assert abs(K[0, 2]) < 1e-9 * abs(K[2, 2])


def test_non_symmetric_support_closed_form() -> None:
    """Rigid bar on two equal non-symmetric springs at the ends, by hand.

    With ``[u, w, w'] = [du, dw + (x - L/2) dtheta, dtheta]`` at x = 0 and L the
    bar stiffness is ``k [[2, 0.8, 0], [0.2, 2, 0], [0, 0, L^2 / 2]]`` (the moment
    terms of the two ends cancel), the mass ``diag(m, m, m L^2 / 12)``: the
    rotation decouples at ``lambda = 6 k / m``, the translations have
    ``lambda = (k / m)(2 -+ sqrt(0.8 * 0.2)) = 1.6 k / m, 2.4 k / m`` with right
    vectors ``[2, -1]`` and ``[2, 1]`` in ``[du, dw]``.
    """
    k = 1e5
    Ks = np.array([[1.0, 0.4, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 0.0]]) * k
    r = rigid_body_modes(BeamSystem(BEAM, (Support.spring(0.0, Ks), Support.spring(BEAM.L, Ks))))
    m = BEAM.rho * BEAM.A * BEAM.L
    lam_ref = np.array([1.6, 2.4, 6.0]) * k / m
    np.testing.assert_allclose(r.lambda2.real, lam_ref, rtol=1e-12)
    np.testing.assert_allclose(r.lambda2.imag, 0.0, atol=1e-9 * lam_ref.max())
    np.testing.assert_allclose(r.f_hz, np.sqrt(lam_ref) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(r.eta, 0.0, atol=1e-12)
    psi = r.psi / r.psi[np.argmax(np.abs(r.psi), axis=0), np.arange(3)]  # largest entry 1
    np.testing.assert_allclose(psi[:, 0], [1.0, -0.5, 0.0], atol=1e-10)
    np.testing.assert_allclose(psi[:, 1], [1.0, 0.5, 0.0], atol=1e-10)
    np.testing.assert_allclose(psi[:, 2], [0.0, 0.0, 1.0], atol=1e-10)


def test_transition_point_fe() -> None:
    k1 = rigid_transition_kbar(1, model="fe", n_elements=18, n_grid=9)
    d = eigenvalue_difference(paper_setup(k1, 10.0, 0.0), 1, model="fe", n_elements=18)
    assert abs(d - 0.10) < 1e-6
    assert eigenvalue_difference(paper_setup(k1 / 3, 10.0, 0.0), 1, model="fe", n_elements=18) < 0.1
    with pytest.raises(ModelError):
        eigenvalue_difference(paper_setup(1.0, 10.0, 0.0), 4, model="fe")


@pytest.mark.parametrize("R, gamma", [(7.2, 0.1), (10.0, 0.0)])
def test_exact_approaches_eq36_as_kbar_to_zero(R: float, gamma: float) -> None:
    from ematk.beam.exact import exact_modes

    diffs = []
    for kbar in (1e-2, 1e-3, 1e-4):
        m = exact_modes(paper_setup(kbar, R, gamma), n=3)
        diffs.append(np.abs(m.lambda2 / eq36_lambda2(kbar, R, gamma, BEAM) - 1))
    diffs = np.array(diffs)
    assert np.all(diffs[-1] < 1e-5)
    ratio = diffs[1:] / diffs[:-1]
    assert np.all((ratio > 0.09) & (ratio < 0.11)), ratio


def test_transition_point_exact_vs_fe() -> None:
    """Fig. 6 (R = 10, theta = 45, gamma = 0): 10 % transition of each rigid mode."""
    ks = [rigid_transition_kbar(r, model="exact", n_grid=9) for r in (1, 2, 3)]
    for r, k in zip((1, 2, 3), ks):
        assert abs(eigenvalue_difference(paper_setup(k, 10.0, 0.0), r, model="exact") - 0.10) < 1e-6
    # the 18-element FE model puts the transitions at the same stiffness to 1e-4
    kf = [rigid_transition_kbar(r, model="fe", n_elements=18, n_grid=9) for r in (1, 2, 3)]
    assert np.allclose(kf, ks, rtol=1e-4)
    # the bounce mode (r = 2) departs first: it is the most compliant elastically
    assert ks[1] < ks[2] < ks[0]
