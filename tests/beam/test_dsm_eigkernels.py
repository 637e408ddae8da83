"""The compiled eigen-solver kernels equal the numpy reference (member stiffness, nodal matrix, pivot count)."""

from __future__ import annotations

import numpy as np

import ematk.beam as b
from ematk.beam.dsm import count, eigkernels, nodal
from ematk.beam.dsm.member import bending_stiffness
from ematk.beam.dsm.newton import _D_of_sh, _pole_free_nodes


def test_member_bending_equals_numpy_on_both_forms():
    rng = np.random.default_rng(0)
    n = 400
    # |beta l| from 1e-2 (series) to 1e2 (symmetric form), complex (windows, eigenvalues), negative
    Om = rng.choice([-1, 1], n) * 10 ** rng.uniform(-8, 8, n) * (1 + 1j * rng.uniform(-0.5, 0.5, n))
    f = rng.uniform(0, 0.2, n)
    rho = rng.uniform(0, 0.05, n)
    ref = bending_stiffness(Om, f, rho)
    D = np.zeros((4, 4), complex)
    for i in range(n):
        eigkernels.member_bending(Om[i], f[i], rho[i], D)
        assert np.max(np.abs(D - ref[:, :, i])) <= 1e-12 * np.max(np.abs(ref[:, :, i]))


def _systems():
    L = b.Beam.paper().L
    yield b.paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, L - 0.05)).with_theory(b.timoshenko())
    yield b.paper_setup(80.0, 3.0, 0.0, x_supports=(0.0, L))
    yield b.BeamSystem(b.Beam.paper(), (b.Support.general(0.2, np.diag([1e9, 1e9, 0.0])),
                                         b.Support.general(0.7, np.diag([0.0, 1e12, 0.0]))), b.timoshenko())
    # ideal constraints (bordered matrix, reduced frames in the count): pinned-pinned, axially free at one end
    yield b.BeamSystem(b.Beam.paper(), (b.Support.pinned(0.0), b.Support.pinned(L, axial=False)), b.timoshenko())


def test_nodal_matrix_and_count_equal_numpy():
    for system in _systems():
        model = nodal.nodal_model(system, _pole_free_nodes(system, 2 * np.pi * 1500))
        w = np.linspace(10.0, 2 * np.pi * 3500, 300)
        sh = w**2 * system.beam.mu * system.beam.L**4 / system.beam.EI
        Dn = nodal.assemble(model, w)
        Dk = _D_of_sh(model, sh.astype(complex))
        assert np.max(np.abs(Dn - Dk)) <= 1e-11 * np.max(np.abs(Dn))  # rounding of the member forms
        mu = count.undamped_model(model)
        np.testing.assert_array_equal(count.ldl_count(mu, w), count.ldl_count_numpy(mu, w))


def test_trace_kernel_equals_dense_solve_away_from_roots():
    from ematk.beam.dsm.newton import _D_and_dD, _trace

    for system in _systems():
        model = nodal.nodal_model(system, _pole_free_nodes(system, 2 * np.pi * 1500))
        L = system.beam.L
        sh = (np.linspace(10.0, 2 * np.pi * 3000, 40) ** 2 * system.beam.mu * L**4 / system.beam.EI) * (1 + 0.02j)
        D, dD = _D_and_dD(model, sh.astype(complex))
        ref = np.trace(np.linalg.solve(D, dD), axis1=1, axis2=2)
        t = _trace(model, D, dD, far=np.ones(sh.size, bool))
        np.testing.assert_allclose(t, ref, rtol=1e-9)
