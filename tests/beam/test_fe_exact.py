"""FE model against the exact model: converged FE (Richardson), interior supports, FRFs."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import Beam, paper_setup
from ematk.beam.exact import exact_frf_array, exact_modes
from ematk.beam.fe import FEModel, fe_frf, fe_frf_array, fe_modes

BEAM = Beam.paper()


def richardson_lambda2(system, n: int, meshes=(40, 80, 160)) -> np.ndarray:
    """FE eigenvalues extrapolated to h -> 0.

    Linear rod elements converge as h^2 and cubic Hermite beam elements as h^4
    (consistent mass, even powers only), so two Richardson steps on meshes
    h, h/2, h/4 remove both leading terms.
    """
    a, b, c = (FEModel(system, ne).modes(n=n).lambda2 for ne in meshes)
    r1 = (4 * b - a) / 3
    r2 = (4 * c - b) / 3
    return (16 * r2 - r1) / 15


def _match(ref: np.ndarray, got: np.ndarray) -> np.ndarray:
    return np.array([got[np.argmin(np.abs(got - r))] for r in ref])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_exact_vs_converged_fe_random_supports(seed: int) -> None:
    rng = np.random.default_rng(seed)
    R = rng.uniform(0.3, 10.0)
    theta = rng.uniform(0.0, 90.0)
    kbar = 10 ** rng.uniform(-1.0, 3.0)
    gamma = rng.uniform(0.01, 0.3)
    sysm = paper_setup(kbar, R, gamma, theta_deg=theta)
    ex = exact_modes(sysm, n_modes=10)
    assert ex.complete
    fe = _match(ex.lambda2, richardson_lambda2(sysm, 12))
    f_ex, f_fe = np.sqrt(ex.lambda2.real), np.sqrt(fe.real)
    eta_ex, eta_fe = ex.lambda2.imag / ex.lambda2.real, fe.imag / fe.real
    assert np.max(np.abs(f_fe / f_ex - 1)) < 1e-4, (R, theta, kbar, gamma)
    assert np.max(np.abs(eta_fe / eta_ex - 1)) < 1e-4, (R, theta, kbar, gamma)
    # and the 18-element model alone is within the paper's 0.2 % (Table 2 spread)
    f18 = np.sqrt(_match(ex.lambda2, fe_modes(sysm, 18, n_modes=12).lambda2).real)
    assert np.max(np.abs(f18 / f_ex - 1)) < 2e-3


def test_interior_supports_modes_exact_vs_fe() -> None:
    """Fig. 4 set-up: supports 0.05 m inside each end."""
    sysm = paper_setup(34, 7.2, 0.1, x_supports=(0.05, BEAM.L - 0.05))
    ex = exact_modes(sysm, n_modes=10)
    assert ex.complete
    fe = _match(ex.lambda2, richardson_lambda2(sysm, 12))
    assert np.max(np.abs(np.sqrt(fe.real / ex.lambda2.real) - 1)) < 1e-4
    assert np.max(np.abs((fe.imag / fe.real) / ex.eta - 1)) < 1e-4
    # the supports moved inwards change the modes (the test can tell the set-ups apart)
    ends = exact_modes(paper_setup(34, 7.2, 0.1), n_modes=10)
    assert np.max(np.abs(ends.f_hz / ex.f_hz - 1)) > 1e-2


def test_interior_supports_frf_exact_vs_fe() -> None:
    """Cross accelerance of Fig. 4 (force at x = 0, response at x = 0.1 m)."""
    sysm = paper_setup(34, 7.2, 0.1, x_supports=(0.05, BEAM.L - 0.05))
    f = np.linspace(5.0, 3500.0, 150)
    ex = exact_frf_array(sysm, f, 0.0, [0.1, 0.6])

    def err(ne: int) -> float:
        fe = fe_frf_array(sysm, f, 0.0, [0.1, 0.6], n_elements=ne)
        return float((np.abs(fe - ex) / np.abs(ex).max(axis=0, keepdims=True)).max())

    e36, e72 = err(36), err(72)
    # the residual is the FE discretisation error, dominated by the lightly damped
    # 2139 Hz peak: it falls as h^4 (factor 16 per halving) towards the exact solution
    assert e72 < 2e-2
    assert e36 / e72 > 10


def test_fe_frf_object_matches_exact_labels() -> None:
    from ematk.beam.exact import exact_frf

    sysm = paper_setup(34, 7.2, 0.1)
    f = np.linspace(10.0, 500.0, 20)
    a = fe_frf(sysm, f, 0.0, [0.1, 0.3], n_elements=36)
    b = exact_frf(sysm, f, 0.0, [0.1, 0.3])
    assert a.response == b.response and a.reference == b.reference
    assert a.metadata["nodes"] == b.metadata["nodes"]
    assert np.max(np.abs(a.data - b.data)) < 1e-2 * np.max(np.abs(b.data))


def test_mode_shapes_fe_vs_exact() -> None:
    sysm = paper_setup(34, 7.2, 0.1)
    ex = exact_modes(sysm, n_modes=6)
    fe = fe_modes(sysm, 72, n_modes=6)
    x = np.linspace(0, BEAM.L, 41)
    Ue, We, _ = ex.shapes(x)
    Uf, Wf, _ = fe.shapes(x)
    for r in range(6):
        ve = np.concatenate([Ue[r], We[r]])
        vf = np.concatenate([Uf[r], Wf[r]])
        # both normalised with the plain transpose: equal up to a sign
        s = np.sign((vf @ ve).real)
        assert np.max(np.abs(s * vf - ve)) < 2e-3 * np.max(np.abs(ve))


def test_moment_and_slope_frfs_reciprocal_and_exact() -> None:
    """Maxwell-Betti: w per unit moment equals slope per unit force; both match exact."""
    sysm = paper_setup(34, 7.2, 0.1)
    f = np.linspace(20.0, 1500.0, 60)
    h_wm = fe_frf_array(sysm, f, 0.3, 0.7, 48, force_dir="slope", response_dir="w", kind="receptance")
    h_sf = fe_frf_array(sysm, f, 0.7, 0.3, 48, force_dir="w", response_dir="slope", kind="receptance")
    assert np.allclose(h_wm, h_sf, rtol=1e-9, atol=0)
    ex = exact_frf_array(sysm, f, 0.3, 0.7, force_dir="slope", response_dir="w", kind="receptance")
    assert np.max(np.abs(h_wm - ex)) < 1e-2 * np.max(np.abs(ex))
    frf = fe_frf(sysm, f, 0.3, 0.7, 18, force_dir="slope", response_dir="slope", kind="mobility")
    assert frf.units["reference"] == "N m" and frf.units["response"] == "rad/s"
