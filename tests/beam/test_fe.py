"""FE beam model (Eqs. 38-41) against closed forms and the paper's Table 2 / Table 3 / Table 4."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import Beam, BeamSystem, Support, ideal_setup, paper_setup
from ematk.beam.fe import (
    FEModel,
    assemble,
    beam_element,
    constraint_basis,
    fe_frf,
    fe_frf_array,
    fe_modes,
    mesh_nodes,
    rod_element,
)
from ematk.errors import DataError, ModelError

BEAM = Beam.paper()

# Table 2, computational model (18 elements): f [Hz], eta [-]
TABLE2_FE_F = [62, 71, 194, 294, 512, 901, 1453, 2154, 2816, 3000]
TABLE2_FE_ETA = [0.02, 0.10, 0.07, 0.07, 0.03, 0.01, 0.00, 0.00, 0.00, 0.00]
# Table 3 angled roller column and Table 4 (Pi_b / Pi_total, modes 2..9)
TABLE3_ROLLER = [0, 71, 307, 633, 1154, 1724, 2551, 2644, 3568]
TABLE4_BENDING = [1.00, 1.00, 0.99, 0.99, 0.92, 0.97, 0.18, 0.90]


def flexural_f(beta_L: np.ndarray, beam: Beam = BEAM) -> np.ndarray:
    """Euler-Bernoulli natural frequency [Hz] for eigenvalue parameters beta L."""
    return (beta_L / beam.L) ** 2 * np.sqrt(beam.EI / beam.mu) / (2 * np.pi)


def test_element_matrices_match_eqs_38_41() -> None:
    E, rho, A, I, le = 2.0e11, 7800.0, 1e-3, 2e-8, 0.05
    K, M = rod_element(E, rho, A, le)
    assert np.allclose(K, E * A / le * np.array([[1, -1], [-1, 1]]))
    assert np.isclose(M.sum(), rho * A * le)  # consistent mass keeps the total mass
    Kb, Mb = beam_element(E, rho, A, I, le)
    # rigid translation and rotation are stiffness-free
    for v in (np.array([1.0, 0, 1.0, 0]), np.array([-le / 2, 1.0, le / 2, 1.0])):
        assert np.allclose(Kb @ v, 0.0, atol=1e-6 * np.abs(Kb).max())
    t = np.array([1.0, 0, 1.0, 0])
    assert np.isclose(t @ Mb @ t, rho * A * le)
    assert np.isclose(Kb[1, 3], 2 * E * I / le)
    assert np.isclose(Mb[0, 3], -13 * rho * A * le**2 / 420)


def test_mesh_places_nodes_and_counts_elements() -> None:
    L = BEAM.L
    x = mesh_nodes(L, 18, [0.05, L - 0.05, 0.1])
    assert x.size == 19
    for p in (0.0, 0.05, 0.1, L - 0.05, L):
        assert np.min(np.abs(x - p)) < 1e-12
    assert np.allclose(mesh_nodes(L, 18), np.linspace(0, L, 19))
    with pytest.raises(ModelError):
        mesh_nodes(L, 18, [1.5 * L])


def test_pinned_pinned_flexure_converges_at_h4() -> None:
    sysm = ideal_setup("pinned-roller")  # w = 0 only: pure flexure + one axial rigid zero
    exact = flexural_f(np.pi * np.arange(1, 5))
    errs = []
    for ne in (9, 18):
        m = fe_modes(sysm, ne, n_modes=5)
        assert m.lambda2[0] == 0  # the axial rigid-body zero
        errs.append(np.abs(m.f_hz[1:5] / exact - 1))
    assert np.all(errs[1] < 2e-4)
    rate = np.log2(errs[0][:3] / errs[1][:3])
    assert np.all(rate > 3.5)  # cubic Hermite + consistent mass: O(h^4) in frequency


def test_free_free_rigid_zeros_flexure_and_axial() -> None:
    m = fe_modes(ideal_setup("free"), 36, f_max=3100)
    assert np.sum(m.lambda2 == 0) == 3
    beta_L = np.array([4.730041, 7.853205, 10.995608, 14.137165, 17.278760, 20.420352])
    flex = flexural_f(beta_L)
    axial = BEAM.c_axial / (2 * BEAM.L)
    f_el = m.f_hz[m.lambda2 != 0]
    want = np.sort(np.concatenate([flex, [axial]]))
    assert f_el.size == want.size
    assert np.allclose(f_el, want, rtol=6e-4)
    # the paper's Table 3 free-free flexure column (printed digits; 867 and 2988 known +0.8/+0.5)
    assert np.allclose(flex, [160, 442, 867, 1432, 2139, 2988], atol=1.0)


def test_table2_computational_column_18_elements() -> None:
    m = fe_modes(paper_setup(34, 7.2, 0.1), 18, n_modes=10)
    assert m.complete
    assert np.all(np.abs(m.f_hz - TABLE2_FE_F) <= 1.0), m.f_hz
    assert np.all(np.abs(m.eta - TABLE2_FE_ETA) <= 0.01), m.eta
    # passive hysteretic supports: all poles damped (Im lambda^2 > 0)
    assert np.all(m.lambda2.imag > 0)


def test_printed_constants_put_frequencies_high() -> None:
    a = fe_modes(paper_setup(34, 7.2, 0.1), 18, n_modes=10).f_hz
    b = fe_modes(paper_setup(34, 7.2, 0.1, beam=Beam.paper(printed=True)), n_elements=18, n_modes=10).f_hz
    ratio = b / a - 1
    assert np.all((ratio > 0.0007) & (ratio < 0.0016))


def test_roller_table3_and_table4_converged_fe() -> None:
    m = fe_modes(ideal_setup("roller", 45.0), 120, n_modes=9)
    assert m.lambda2[0] == 0
    assert np.all(np.abs(m.f_hz - TABLE3_ROLLER) <= 1.0), m.f_hz
    ratio = m.bending_ratio[1:]
    # modes 7 and 9: printed 0.97 / 0.90, the model gives ~0.98 / ~0.91 (NOTES.md)
    assert np.all(np.abs(ratio - TABLE4_BENDING) <= 0.015), ratio
    # the ideal roller constraints hold exactly in every mode shape
    U, W, _ = m.shapes([0.0, BEAM.L])
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    assert np.abs(c * U[:, 0] + s * W[:, 0]).max() < 1e-12 * np.abs(W).max()
    assert np.abs(c * U[:, 1] - s * W[:, 1]).max() < 1e-12 * np.abs(W).max()


def test_constraint_basis_is_orthonormal_null_space() -> None:
    C = [(0, np.array([[1.0, 1.0, 0.0]])), (3, np.eye(3))]
    T = constraint_basis(15, C)
    assert T.shape == (15, 11)
    assert np.allclose(T.T @ T, np.eye(11))
    q = T @ np.random.default_rng(1).normal(size=11)
    assert abs(q[0] + q[1]) < 1e-14 and np.allclose(q[9:12], 0)


def test_normalisation_plain_transpose() -> None:
    model = FEModel(paper_setup(34, 7.2, 0.1), 18)
    m = model.modes()
    K = model.K
    M = model.M
    assert np.allclose(m.phi.T @ M @ m.phi, np.eye(m.n), atol=1e-9)
    P = m.phi.T @ K @ m.phi
    assert np.allclose(P, np.diag(m.lambda2), atol=1e-9 * np.abs(m.lambda2).max())
    back = type(m).from_dict(m.to_dict())
    assert np.array_equal(back.lambda2, m.lambda2) and np.array_equal(back.phi, m.phi)


def test_direct_equals_full_modal_sum_and_kinds() -> None:
    sysm = paper_setup(34, 7.2, 0.1)
    f = np.linspace(5.0, 3500.0, 700)
    xr = [0.1, 0.5]
    a = fe_frf_array(sysm, f, 0.0, xr, 18, kind="accelerance", method="direct")
    b = fe_frf_array(sysm, f, 0.0, xr, 18, kind="accelerance", method="modal")
    assert a.shape == (700, 2, 1)
    assert np.max(np.abs(a - b)) < 1e-8 * np.max(np.abs(a))
    h = fe_frf_array(sysm, f, 0.0, xr, 18, kind="receptance")
    assert np.allclose(a, -((2 * np.pi * f) ** 2)[:, None, None] * h)
    # truncating the modal sum changes the answer (a test that could fail)
    c = fe_frf_array(sysm, f, 0.0, xr, 18, method="modal", n_modes=5)
    assert np.max(np.abs(a - c)) > 1e-3 * np.max(np.abs(a))


def test_reciprocity_and_frf_object() -> None:
    sysm = paper_setup(34, 7.2, 0.1, x_supports=(0.05, BEAM.L - 0.05))
    f = np.linspace(10.0, 2000.0, 50)
    frf = fe_frf(sysm, f, [0.0, 0.3], [0.3, 0.0], kind="mobility")
    assert frf.kind == "mobility" and frf.data.shape == (50, 2, 2)
    assert np.allclose(frf.data[:, 0, 0], frf.data[:, 1, 1], rtol=1e-9, atol=0)
    # numbering of ematk.beam.exact: first appearance, responses first
    assert [str(d) for d in frf.response] == ["1Z+", "2Z+"]
    assert [str(d) for d in frf.reference] == ["2Z+", "1Z+"]
    assert frf.metadata["nodes"][1] == [0.3, 0.0, 0.0]


def test_free_rigid_bar_low_frequency_accelerance() -> None:
    """Force at the centre of a free bar: accelerance -> 1/m well below the first bending mode."""
    sysm = ideal_setup("free")
    m = BEAM.mass
    f = np.array([2.0, 4.0])
    a = fe_frf_array(sysm, f, BEAM.L / 2, BEAM.L / 2, 18)[:, 0, 0]
    assert np.allclose(a, 1 / m, rtol=2e-3)
    au = fe_frf_array(sysm, f, 0.0, BEAM.L, 18, force_dir="u", response_dir="u")[:, 0, 0]
    assert np.allclose(au, 1 / m, rtol=1e-5)
    # a free end at 0 Hz is singular: a clear error, not inf
    with pytest.raises(DataError):
        fe_frf_array(sysm, [0.0, 1.0], 0.0, 0.0, 18)


def test_non_symmetric_support_uses_left_vectors() -> None:
    K = np.array([[2.0, 0.5, 0.0], [-0.3, 1.0, 0.1], [0.0, 0.2, 0.05]]) * 1e6 * (1 + 0.05j)
    sysm = BeamSystem(BEAM, (Support.spring(0.0, K), Support.spring(BEAM.L, np.diag([1e6, 2e6, 0.0]))))
    assert not sysm.is_self_adjoint
    f = np.linspace(10.0, 3000.0, 200)
    a = fe_frf_array(sysm, f, 0.0, [0.0, 0.4], 18, method="direct")
    b = fe_frf_array(sysm, f, 0.0, [0.0, 0.4], 18, method="modal")
    assert np.max(np.abs(a - b)) < 1e-8 * np.max(np.abs(a))


def test_sparse_solver_agrees_with_dense() -> None:
    sysm = paper_setup(34, 7.2, 0.1)
    dense = FEModel(sysm, 100, sparse=False).modes(n=10)
    sparse = FEModel(sysm, 100, sparse=True).modes(n=10)
    # both carry the double-precision floor of a stiff 600-DOF pencil (~1e-7 relative)
    assert np.allclose(sparse.lambda2, dense.lambda2, rtol=1e-6)
    assert not sparse.complete and dense.complete


def test_bad_input_errors() -> None:
    sysm = paper_setup(34, 7.2, 0.1)
    with pytest.raises(DataError):
        fe_frf_array(sysm, [10.0], 0.0, 0.1, 18, response_dir="z")
    with pytest.raises(DataError):
        fe_frf_array(sysm, [10.0], 0.0, 0.1, 18, method="magic")
    with pytest.raises(DataError):
        FEModel(sysm, 18).dof_index(0.123)


def test_assemble_sparse_equals_dense() -> None:
    x = mesh_nodes(BEAM.L, 7, [0.1])
    d = assemble(x, BEAM.E, BEAM.rho, BEAM.A, BEAM.I)
    s = assemble(x, BEAM.E, BEAM.rho, BEAM.A, BEAM.I, sparse=True)
    for a, b in zip(d, s):
        assert np.array_equal(a, b.toarray())
