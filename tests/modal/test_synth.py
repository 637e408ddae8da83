"""Synthetic FRFs: modal synthesis against direct matrix solutions, noise model."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import (
    add_noise,
    frf_from_matrices,
    make_modes,
    modal_frf_array,
    modes_from_matrices,
    synthetic_frf,
)

M = np.diag([1.0, 2.0, 1.5])
K = np.array([[3e5, -1e5, 0.0], [-1e5, 2.5e5, -1.5e5], [0.0, -1.5e5, 1.5e5]])
F = np.linspace(5.0, 120.0, 400)


def _modal(M, K):
    lam, phi = np.linalg.eig(np.linalg.solve(M, K))
    order = np.argsort(lam)
    lam, phi = lam[order].real, phi[:, order].real
    phi = phi / np.sqrt(np.einsum("ir,ij,jr->r", phi, M, phi))
    return lam, phi


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
def test_hysteretic_make_modes_equals_matrix_solution(kind):
    gamma = 0.03
    lam, phi = _modal(M, K)
    truth = make_modes(np.sqrt(lam) / (2 * np.pi), phi, eta=gamma, reference_index=[0, 2])
    direct = frf_from_matrices(F, M, K, D=gamma * K, reference_index=[0, 2], kind=kind)
    syn = synthetic_frf(F, truth, kind=kind)
    assert syn.kind == kind and syn.shape == (F.size, 3, 2)
    assert np.allclose(syn.data, direct.data, rtol=1e-10, atol=1e-12 * np.abs(direct.data).max())


def test_proportional_viscous_make_modes_equals_matrix_solution():
    lam, phi = _modal(M, K)
    alpha, beta = 2.0, 2e-5
    C = alpha * M + beta * K
    wn = np.sqrt(lam)
    zeta = alpha / (2 * wn) + beta * wn / 2
    truth = make_modes(wn / (2 * np.pi), phi, zeta=zeta)
    direct = frf_from_matrices(F, M, K, C=C, kind="accelerance")
    syn = synthetic_frf(F, truth, kind="accelerance")
    assert np.allclose(syn.data, direct.data, rtol=1e-9, atol=1e-12 * np.abs(direct.data).max())
    assert np.allclose(truth.zeta, zeta) and np.allclose(truth.f_n_hz, wn / (2 * np.pi))


@pytest.mark.parametrize("damped", ["viscous", "hysteretic"])
def test_nonproportional_modes_from_matrices(damped):
    C = np.array([[30.0, -5.0, 0.0], [-5.0, 5.0, 0.0], [0.0, 0.0, 1.0]])
    kw = {"C": C} if damped == "viscous" else {"D": np.diag([1e4, 0.0, 2e3])}
    truth = modes_from_matrices(M, K, **kw, reference_index=[1])
    assert truth.damping == damped and truth.n_modes == 3
    assert np.all(truth.eta > 0)
    direct = frf_from_matrices(F, M, K, **kw, reference_index=[1], kind="mobility")
    syn = truth.synthesize(F, kind="mobility")
    assert np.allclose(syn.data, direct.data, rtol=1e-8, atol=1e-10 * np.abs(direct.data).max())
    assert np.all(truth.mpc < 1.0)  # non-proportional damping: complex modes


def test_residual_terms_model():
    truth = make_modes([50.0], np.array([[1.0], [0.5]]), eta=0.02)
    w = 2 * np.pi * F
    lo = np.array([[1e-3], [2e-3]])
    up = np.array([[1e-7], [-2e-7]])
    h = modal_frf_array(w, truth.lambda2, truth.residues, "receptance", "hysteretic", lo, up)
    ref = truth.residues[0][None] / (truth.lambda2[0] - w**2)[:, None, None] + up[None] - lo[None] / (w**2)[:, None, None]
    assert np.allclose(h, ref)
    with pytest.raises(DataError):
        modal_frf_array(np.array([0.0, 1.0]), truth.lambda2, truth.residues, lower_residual=lo)


def test_noise_is_seeded_and_relative_to_rms():
    clean = np.ones((20000, 1, 2), dtype=complex) * np.array([1.0, 100.0])
    a = add_noise(clean, 0.02, seed=5)
    b = add_noise(clean, 0.02, seed=5)
    assert np.array_equal(a, b)
    n = a - clean
    rel = np.sqrt(np.mean(np.abs(n) ** 2, axis=0)) / np.array([1.0, 100.0])
    assert np.allclose(rel, 0.02, rtol=0.03)
    # circular: real and imaginary parts equal variance, uncorrelated
    assert np.isclose(np.var(n.real), np.var(n.imag), rtol=0.05)
    assert abs(np.mean(n.real * n.imag)) < 0.05 * np.var(n.real)
    frf = synthetic_frf(F, make_modes([50.0], np.ones((1, 1)), eta=0.02), noise=0.01, seed=1)
    assert frf.kind == "accelerance" and frf.shape == (F.size, 1, 1)


def test_make_modes_rejects_ambiguous_damping():
    with pytest.raises(DataError):
        make_modes([10.0], np.ones((1, 1)))
    with pytest.raises(DataError):
        make_modes([10.0], np.ones((1, 1)), eta=0.1, zeta=0.1)
