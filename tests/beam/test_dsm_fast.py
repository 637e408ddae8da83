"""The compiled block-tridiagonal solve (``ematk.beam.dsm.fast``) against its numpy reference.

Per kernel: :func:`ematk.beam.dsm.fast.block_solve_lines` (through
:func:`ematk.beam.dsm.solve.block_solve`) gives the solution of ``block_solve_numpy`` to
round-off and flags the same lines as singular; both agree with a dense pivoted solve of the
assembled matrix (an independent reference).  At the system level, receptances of Timoshenko
beams with law supports and ideal constraints are the same with the kernel switched off.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.dsm import solve
from ematk.beam.dsm.nodal import frf_lines


def _random_blocks(rng, nn, n, nr, per_line):
    def cplx(*shape):
        return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)

    diag = [cplx(3, 3, n) + 4.0 * np.eye(3)[:, :, None] for _ in range(nn)]
    upper = [cplx(3, 3, n) for _ in range(nn - 1)]
    # line 1: a nearly dependent pivot block (poor quality: the refinement runs), line 2: singular
    diag[0][2, :, 1] = diag[0][0, :, 1] + 1e-3 * cplx(3)
    k = nn // 2
    if nn > 1:
        upper[min(k, nn - 2)][:, :, 2] = 0.0
        if k > 0:
            upper[k - 1][:, :, 2] = 0.0
    diag[k][:, :, 2] = 0.0
    rhs = [cplx(3, nr, n if per_line else 1) for _ in range(nn)]
    return diag, upper, rhs


def _dense(diag, upper, rhs):
    nn, n = len(diag), diag[0].shape[-1]
    A = np.zeros((n, 3 * nn, 3 * nn), complex)
    for j in range(nn):
        A[:, 3 * j:3 * j + 3, 3 * j:3 * j + 3] = np.moveaxis(diag[j], -1, 0)
        if j < nn - 1:
            A[:, 3 * j:3 * j + 3, 3 * j + 3:3 * j + 6] = np.moveaxis(upper[j], -1, 0)
            A[:, 3 * j + 3:3 * j + 6, 3 * j:3 * j + 3] = np.moveaxis(np.swapaxes(upper[j], 0, 1), -1, 0)
    nr = rhs[0].shape[1]
    B = np.concatenate([np.broadcast_to(r, (3, nr, n)) for r in rhs], axis=0)
    return A, np.moveaxis(B, -1, 0)


@pytest.mark.parametrize("nn, k, per_line", [(2, None, False), (5, 0, True), (7, None, False), (8, 7, True),
                                             (1, None, True)])
def test_kernel_equals_numpy_reference_and_dense_solve(nn, k, per_line):
    rng = np.random.default_rng(nn)
    n, nr = 40, 3
    diag, upper, rhs = _random_blocks(rng, nn, n, nr, per_line)
    x0, bad0 = solve.block_solve_numpy(diag, upper, rhs, k=k)
    x1, bad1 = solve.block_solve(diag, upper, rhs, k=k)
    np.testing.assert_array_equal(bad1, bad0)
    if nn > 1:
        assert bad0[2] and not bad0[0] and not bad0[1]
    ok = ~bad0
    X0 = np.concatenate(x0, axis=0)[..., ok]
    X1 = np.concatenate(x1, axis=0)[..., ok]
    scale = np.abs(X0).max(axis=0, keepdims=True)
    assert np.max(np.abs(X1 - X0) / scale) < 1e-12
    # both solve the system: a dense pivoted solve of the assembled matrix
    A, B = _dense(diag, upper, rhs)
    Xd = np.moveaxis(np.linalg.solve(A[ok], B[ok]), 0, -1)
    assert np.max(np.abs(X1 - Xd) / scale) < 1e-10
    # without the refinement step, the poorly conditioned line is only as accurate as its pivots
    # allow: the kernel no worse than the reference
    x_nr, _ = solve.block_solve_numpy(diag, upper, rhs, k=k, refine=0)
    x_kr, _ = solve.block_solve(diag, upper, rhs, k=k, refine=0)
    e_n = np.max(np.abs(np.concatenate(x_nr, axis=0)[..., ok] - Xd) / scale)
    e_k = np.max(np.abs(np.concatenate(x_kr, axis=0)[..., ok] - Xd) / scale)
    assert e_k <= 10.0 * e_n + 1e-13


def _law_system(theory):
    law = b.FractionalLaw(34.0 * b.Beam.paper().flexural_stiffness_scale, 4.0, 2.0e-4, 0.45, 0.05)
    beam, sup = b.law_setup(law, 6.0, 45.0, b.Beam.paper(), (0.05, 0.87))
    return b.BeamSystem(beam, sup, theory=theory)


@pytest.mark.parametrize("case", ["law_timoshenko", "constrained"])
def test_receptance_with_and_without_kernel(case, monkeypatch):
    if case == "law_timoshenko":
        system = _law_system(b.timoshenko())
    else:
        system = b.ideal_setup("pinned", theta_deg=30.0, x_supports=(0.0, 0.8)).with_theory(b.timoshenko())
        system = system.with_supports(list(system.supports) + [
            b.Support.inclined(5.0, 2.0, theta_deg=20.0, gamma=0.2, beam=system.beam, x=0.4)])
    L = system.beam.L
    f = np.linspace(5.0, 4000.0, 300)
    xf, xr = np.array([0.0, 0.3 * L]), np.array([0.0, 0.1, 0.35, L])
    args = (system, f, xf, xr, np.array([1, 0]), np.array([1, 1, 2, 0]), "accelerance")
    got = frf_lines(*args, None, False)
    monkeypatch.setattr(solve, "_USE_KERNEL", False)
    ref = frf_lines(*args, None, False)
    scale = np.abs(ref).max(axis=0, keepdims=True)
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(scale)
    assert np.max(np.abs(got - ref) / np.where(scale > 0, scale, 1.0)) < 1e-9


def test_member_blocks_per_segment_cache_equals_a_fresh_computation():
    from ematk.beam.dsm import nodal

    f = np.linspace(10.0, 3000.0, 100)  # cached from 64 lines on
    omega = 2 * np.pi * f
    nodal._MEMBER_CACHE.clear()
    nodal._SEGMENT_CACHE.clear()
    for th in (b.timoshenko(), b.shear_only()):
        for x1 in (0.05, 0.052, 0.05):  # the support moves: its two members change, the others are reused
            system = _law_system(th)
            beam, sup = b.law_setup(b.HystereticLaw(1e5, 0.1), 6.0, 45.0, system.beam, (x1, 0.87))
            system = b.BeamSystem(beam, sup, theory=th)
            model = nodal.nodal_model(system, [0.0, 0.3, 0.6])
            sh = nodal.sh_of(system, omega)
            got = nodal.member_blocks(model, sh)
            ref = nodal._member_blocks(model, sh, model.ell, model.f_seg, model.rho_seg)
            np.testing.assert_allclose(got, ref, rtol=1e-13, atol=0)
            assert not got.flags.writeable
    assert len(nodal._SEGMENT_CACHE) == 2 * (5 + 2)  # per theory: 5 members, then the 2 moved ones


def _systems_for_fused():
    law = b.FractionalLaw(34.0 * b.Beam.paper().flexural_stiffness_scale, 4.0, 2.0e-4, 0.45, 0.05)
    L = b.Beam.paper().L
    for th in (b.timoshenko(), b.euler()):
        beam, sup = b.law_setup(law, 6.0, 45.0, b.Beam.paper(), (0.05, 0.87))
        yield b.BeamSystem(beam, sup, theory=th)  # frequency-dependent supports
        yield b.paper_setup(34.0, 7.2, 0.1, 45.0, x_supports=(0.05, L - 0.05)).with_theory(th)  # constant
        s = b.ideal_setup("pinned", theta_deg=30.0, x_supports=(0.0, 0.8)).with_theory(th)  # constraints + spring
        yield s.with_supports(list(s.supports) + [
            b.Support.inclined(5.0, 2.0, theta_deg=20.0, gamma=0.2, beam=s.beam, x=0.4)])
        yield b.ideal_setup("clamped", x_supports=(0.0, L)).with_theory(th)
        yield b.ideal_setup("roller", theta_deg=25.0, x_supports=(0.1, 0.8)).with_theory(th)


@pytest.mark.parametrize("case", range(10))
def test_fused_kernel_equals_the_block_path_and_the_numpy_reference(case, monkeypatch):
    """The fused kernel (members, assembly, solve per line) against the path of ``block_arrays`` +
    ``block_solve_arrays`` and the numpy reference solve, on windowed and plain lines with
    interior response points (condensation) and every direction; the members from the numpy
    code in the fused kernel give the block path's solution to round-off of the solve (the
    support matrices are formed in another order).  Measured: <= 2e-11 of each FRF's largest
    value (the block path vs the numpy reference: the same size)."""
    from ematk.beam.dsm import nodal

    system = list(_systems_for_fused())[case]
    L = system.beam.L
    xf, xr = np.array([0.0, 0.3 * L]), np.array([0.0, 0.1, 0.35, 0.33 * L, L])
    # windowed lines, plain lines from 0 Hz, and fewer lines than the member cache takes (not cached)
    for f, tau in ((np.geomspace(1.0, 3600.0, 120), 0.2), (np.linspace(0.0, 4000.0, 90), None),
                   (np.linspace(7.0, 2500.0, 30), 0.1)):
        args = (system, f, xf, xr, np.array([1, 0]), np.array([1, 1, 2, 0, 1]), "accelerance", tau, False)
        nodal._MEMBER_CACHE.clear()
        got = frf_lines(*args)
        monkeypatch.setattr(nodal, "_FUSED", False)
        block = frf_lines(*args)
        monkeypatch.setattr(solve, "_USE_KERNEL", False)
        ref = frf_lines(*args)
        monkeypatch.setattr(solve, "_USE_KERNEL", True)

        def np_members(model, sh, f_seg, rho_seg):
            Me = nodal._member_blocks(model, sh, model.ell, model.f_seg, model.rho_seg)
            return np.ascontiguousarray(np.transpose(Me, (2, 3, 0, 1))), np.zeros(model.ell.size, bool), None, None

        monkeypatch.setattr(nodal, "_FUSED", True)
        monkeypatch.setattr(nodal, "_members_lines_first", np_members)
        same_members = frf_lines(*args)
        monkeypatch.undo()
        fin = np.isfinite(ref)
        np.testing.assert_array_equal(np.isfinite(got), fin)
        scale = np.nanmax(np.abs(np.where(fin, ref, np.nan)), axis=0, keepdims=True)
        scale = np.where(scale > 0, scale, 1.0)  # a response at a clamped point: zero
        for a, tol in ((got, 1e-10), (block, 1e-10), (same_members, 1e-10)):
            assert np.nanmax(np.abs(a - ref) / scale) < tol
        assert np.nanmax(np.abs(same_members - block) / scale) < 1e-12


def test_fused_kernel_loaded_frf_translational_mass():
    """``exact_loaded_frf_array`` with the rigid sensor mass (u and w of every response point) on the
    fused kernel equals the numpy reference solve."""
    system = _law_system(b.timoshenko())
    L = system.beam.L
    f = np.geomspace(2.0, 3500.0, 200)
    args = (system, f, [0.0], [0.0, 0.1, 0.35, 0.6, L], "w", ["w", "w", "u", "w", "u"], "accelerance", 0.2)
    got = b.exact_loaded_frf_array(*args, accelerometer_mass=0.004, accelerometer_dofs="translational")
    solve._USE_KERNEL = False
    try:
        ref = b.exact_loaded_frf_array(*args, accelerometer_mass=0.004, accelerometer_dofs="translational")
    finally:
        solve._USE_KERNEL = True
    scale = np.abs(ref).max(axis=0, keepdims=True)
    assert np.max(np.abs(got - ref) / scale) < 1e-10


def test_support_lines_equal_the_support_matrices():
    """The fused kernel's frequency-dependent support matrices (a shared law evaluated once) are the
    supports' ``matrix(omega)``, for the opposing pair, a second longitudinal and a rotational law,
    and a general frequency-dependent matrix (the fallback)."""
    from ematk.beam.dsm import nodal

    beam = b.Beam.paper()
    kt = 34.0 * beam.flexural_stiffness_scale
    frac = b.FractionalLaw(kt, 4.0, 2.0e-4, 0.45, 0.05)
    _, pair = b.law_setup(frac, 6.0, 45.0, beam, (0.05, 0.87))
    other = b.LawSupport(0.3, frac, 20.0, 2.0, longitudinal=b.ViscousLaw(2 * kt, 30.0),
                         rotational=b.HystereticLaw(50.0, 0.1))
    general = b.general_support(0.6, np.diag([0.0, kt, 10.0]), terms=[(frac, np.ones((3, 3)))])
    system = b.BeamSystem(beam, list(pair) + [other, general], theory=b.timoshenko())
    model = nodal.nodal_model(system, [0.0])
    omega = 2 * np.pi * np.geomspace(1.0, 3000.0, 50) - 5j
    got = nodal._support_lines(model, omega)
    assert got.shape == (4, omega.size, 3, 3)
    for v, (_, s) in enumerate(model.varying):
        ref = nodal._scaled_matrix(system, np.asarray(s.matrix(omega), complex))
        np.testing.assert_allclose(got[v], ref, rtol=1e-14, atol=1e-15 * np.abs(ref).max())


def test_fused_member_workspace_moving_support_equals_fresh():
    """A fit moving a support back and forth (the members next to it from the workspace, the
    per-member cache or computed) gives the FRF of a computation with the caches cleared."""
    from ematk.beam.dsm import nodal

    law = b.FractionalLaw(34.0 * b.Beam.paper().flexural_stiffness_scale, 4.0, 2.0e-4, 0.45, 0.05)
    f = np.geomspace(5.0, 3000.0, 100)  # cached from 64 lines on
    xr = [0.0, 0.1, 0.35, 0.6]

    def frf(x1, x2):
        beam, sup = b.law_setup(law, 6.0, 45.0, b.Beam.paper(), (x1, x2))
        system = b.BeamSystem(beam, sup, theory=b.timoshenko())
        return b.exact_loaded_frf_array(system, f, [0.0], xr, "w", "w", "accelerance", 0.2, accelerometer_mass=0.004)

    nodal._MEMBER_CACHE.clear()
    nodal._SEGMENT_CACHE.clear()
    steps = [(0.05, 0.87), (0.0501, 0.87), (0.05, 0.87), (0.05, 0.8701), (0.0501, 0.8701), (0.05, 0.87)]
    got = [frf(*x) for x in steps]
    for x, g in zip(steps, got):
        nodal._MEMBER_CACHE.clear()
        nodal._SEGMENT_CACHE.clear()
        np.testing.assert_array_equal(g, frf(*x))
    assert np.max(np.abs(got[1] - got[0])) > 0  # the moved support changes the FRF
