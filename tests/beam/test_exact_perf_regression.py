"""The batched fast paths of the exact eigen-solver against the reference assembly.

(The compiled kernels of :mod:`ematk.beam.exact.fast` are checked against the numpy
fast paths at the end of this file.)

``exact_modes`` assembles ``Theta`` and ``d Theta / d sh`` (Newton, argument
principle, null vectors) and the nodal dynamic stiffness (Wittrick-Williams
count) from a few features per segment through constant linear maps, and
normalises the eigenfunctions from a direct evaluation of ``u`` and ``w``.
These must equal the reference assembly from the end rows
(:func:`ematk.beam.exact._assemble`, :func:`ematk.beam.exact._end_rows`,
:func:`ematk.beam.exact._eval_rows`, used unchanged by the FRF path) to
round-off, on random systems: end and interior supports, asymmetric supports,
ideal constraints, damped and undamped, real and complex ``sh``, both bases.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import exact as ex
from ematk.beam import ideal_setup, paper_setup
from ematk.beam.system import BeamSystem, Support


def _random_systems(seed: int = 7) -> list:
    rng = np.random.default_rng(seed)
    systems = [ideal_setup("free"), ideal_setup("pinned"), ideal_setup("roller")]
    for _ in range(6):
        kbar = float(10 ** rng.uniform(-1, 3))
        R = float(rng.uniform(0.5, 12))
        gamma = float(rng.uniform(0.0, 0.3))
        theta = float(rng.uniform(10, 80))
        x1 = float(rng.uniform(0, 0.3))
        x2 = float(rng.uniform(0.5, 0.9144))
        systems.append(paper_setup(kbar, R, gamma, theta_deg=theta, x_supports=(x1, x2)))
    # a non-symmetric support matrix (non-self-adjoint system)
    base = paper_setup(34.0, 7.2, 0.1)
    K = np.array(base.supports[0].K, complex)
    K[0, 1] += 0.3 * abs(K[0, 0])
    systems.append(BeamSystem(base.beam, (Support(base.supports[0].x, K), base.supports[1])))
    return systems


SYSTEMS = _random_systems()


def _row_rel(a: np.ndarray, b: np.ndarray) -> float:
    sc = np.abs(a).max(axis=-1, keepdims=True)
    sc[sc == 0] = 1.0
    return float(np.max(np.abs(a - b) / sc))


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_fast_theta_and_derivative_equal_reference(k):
    system = SYSTEMS[k]
    lay = ex._layout(system)
    rng = np.random.default_rng(100 + k)
    sh_c = rng.uniform(17.0, 3e5, 9) * np.exp(1j * rng.uniform(-0.6, 1.2, 9))
    sh_r = rng.uniform(17.0, 3e5, 9)
    for sh in (sh_c, sh_r):
        for Ks in (lay.K, lay.K0):
            ref = ex._assemble(lay, sh, Ks, "exp")
            ref_d = ex._assemble(lay, sh, Ks, "exp", deriv=True)
            val = ex._assemble_exp_fast(lay, sh, Ks)
            v0, vd = ex._assemble_exp_fast(lay, sh, Ks, deriv=True)
            assert val.dtype == ref.dtype
            assert _row_rel(ref, val) < 1e-12
            assert _row_rel(ref, v0) < 1e-12
            assert _row_rel(ref_d, vd) < 1e-12
    # series basis (disk of the argument count, low frequencies, sh = 0)
    sh_s = rng.uniform(0.0, 40.0, 9) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, 9))
    for sh in (sh_s, sh_s.real.copy(), np.zeros(2)):
        for Ks in (lay.K, lay.K0):
            ref = ex._assemble(lay, sh, Ks, "series")
            val = ex._assemble_series_fast(lay, sh, Ks)
            assert val.dtype == ref.dtype
            assert _row_rel(ref, val) < 1e-12
            v0, vd = ex._assemble_series_fast(lay, sh, Ks, deriv=True)
            assert _row_rel(ref, v0) < 1e-12
            assert _row_rel(ex._assemble(lay, sh, Ks, "series", deriv=True), vd) < 1e-12
    # the combined Newton helper, also across the series/exp switch
    sh_mix = np.concatenate([sh_c, [3.0 + 1.0j, 12.0]])
    D0, dD = ex._theta_and_derivative(lay, sh_mix, lay.K)
    ser = ex._kind_for(sh_mix)
    assert _row_rel(ex._assemble(lay, sh_mix[~ser], lay.K, "exp"), D0[~ser]) < 1e-12
    assert _row_rel(ex._assemble(lay, sh_mix[ser], lay.K, "series"), D0[ser]) < 1e-12
    assert _row_rel(ex._assemble(lay, sh_mix[ser], lay.K, "series", deriv=True), dD[ser]) < 1e-12


def _nodal_reference(lay, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """Nodal dynamic stiffness from the reference end rows (the original formula)."""
    n = sh.size
    nn = lay.n_nodes
    Kg = np.zeros((n, 3 * nn, 3 * nn))
    ser = ex._kind_for(sh)
    for k, ell in enumerate(lay.ell):
        Q6 = np.empty((n, 6, 6))
        P6 = np.empty((n, 6, 6))
        for kind, mask in (("series", ser), ("exp", ~ser)):
            if mask.any():
                q0, f0, q1, f1 = ex._end_rows(sh[mask], float(ell), lay.alpha, kind)
                Q6[mask, :3], Q6[mask, 3:] = q0, q1
                P6[mask, :3], P6[mask, 3:] = -f0, f1
        Kseg = np.swapaxes(np.linalg.solve(np.swapaxes(Q6, -1, -2), np.swapaxes(P6, -1, -2)), -1, -2)
        Kg[:, 3 * k : 3 * k + 6, 3 * k : 3 * k + 6] += 0.5 * (Kseg + np.swapaxes(Kseg, -1, -2))
    for j in range(nn):
        Kg[:, 3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += np.asarray(Ks[j]).real
    T = ex._constraint_basis(lay)
    return Kg if T is None else T.T @ Kg @ T


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_fast_nodal_stiffness_and_count_equal_reference(k):
    system = SYSTEMS[k]
    lay = ex._layout(system)
    sh = np.geomspace(1e-3, 3e5, 157)
    ref = _nodal_reference(lay, sh, lay.K0)
    got = ex._nodal_stiffness(lay, sh, lay.K0)
    scale = np.abs(ref).max(axis=(1, 2), keepdims=True)
    assert np.max(np.abs(ref - got) / scale) < 1e-12
    # the count itself (integer) from the reference matrices
    ev = np.linalg.eigvalsh(ref)
    tol = 20 * np.finfo(float).eps * np.abs(ev).max(axis=-1)
    count_ref = ex._j0(sh, lay) + np.sum(ev <= tol[:, None], axis=-1)
    np.testing.assert_array_equal(ex._ww_count(lay, sh, lay.K0), count_ref)


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_fast_normalisation_rows_equal_reference_and_modes_complete(k):
    system = SYSTEMS[k]
    m = ex.exact_modes(system, n=8)
    assert m.complete
    lay = m._lay
    x = np.linspace(0.0, system.beam.L, 41)
    ref = ex._eval_rows(lay, m._sh, m._coef, x)
    got = ex._eval_uw(lay, m._sh, m._coef, x / system.beam.L)
    scale = np.abs(ref[..., [0, 2]]).max(axis=(1, 2))[:, None]
    assert np.max(np.abs(ref[..., 0] - got[..., 0]) / scale) < 1e-12
    assert np.max(np.abs(ref[..., 2] - got[..., 2]) / scale) < 1e-12
    # Eq. 23 normalisation checked with the reference rows at fine Gauss points
    xq, wq = ex._gauss(lay, m._sh)
    R = ex._eval_rows(lay, m._sh, m._coef, xq * system.beam.L)
    beam = system.beam
    nrm = beam.mu * beam.L**3 * np.einsum("nx,x->n", R[..., 0] ** 2 + R[..., 2] ** 2, wq)
    np.testing.assert_allclose(nrm, 1.0, rtol=1e-10)


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_count_brackets_are_tight_and_contain_one_root(k):
    """The batched bracket refinement: every simple bracket is below 1 % in beta L and
    its ends differ by exactly one in the count."""
    lay = ex._layout(SYSTEMS[k])
    br: list = []
    roots0, _, _ = ex._undamped_roots(lay, 10, None, polish=False, brackets=br)
    lo, hi, mult = br
    b_lo, b_hi = lo**0.25, hi**0.25
    simple = mult == 1
    assert np.all(b_hi[simple] - b_lo[simple] <= 1e-2 * b_hi[simple] * (1 + 1e-12))
    c_lo = ex._ww_count(lay, lo, lay.K0)
    c_hi = ex._ww_count(lay, hi, lay.K0)
    np.testing.assert_array_equal(c_hi - c_lo, mult)
    assert np.all((roots0 >= np.repeat(lo, mult)) & (roots0 <= np.repeat(hi, mult)))


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_sign_change_seeds_bracket_exactly_one_root_each(k):
    """Fast-path seeds (sign changes of the undamped det on a grid) are accepted on
    every test system; the count rises by exactly one across every bracket, the
    seed lies inside it, and the brackets account for every root below the top."""
    lay = ex._layout(SYSTEMS[k])
    br: list = []
    out = ex._seed_roots(lay, 10, None, br)
    assert out is not None
    seeds, n0 = out
    lo, hi, mult = br
    assert np.all(mult == 1)
    c_lo = ex._ww_count(lay, lo, lay.K0)
    c_hi = ex._ww_count(lay, hi, lay.K0)
    np.testing.assert_array_equal(c_hi - c_lo, 1)
    np.testing.assert_array_equal(c_lo, n0 + np.arange(lo.size))
    assert np.all((seeds >= lo) & (seeds <= hi))
    assert lo.size + n0 >= 12  # n + 2 roots bracketed


def test_seeds_used_on_table2_case_and_newton_evaluations(monkeypatch):
    """The Table 2 case takes the fast path from sign-change seeds, and the Aberth-deflated
    Newton needs 4 evaluations of Theta (plain Newton needed 6: the 62/70 Hz pair)."""
    system = paper_setup(34.0, 7.2, 0.1)
    lay = ex._layout(system)
    assert ex._seed_roots(lay, 10, None, []) is not None
    calls = []
    orig = ex._log_derivative

    def counted(lay_, s, Ks):
        calls.append(np.size(s))
        return orig(lay_, s, Ks)

    monkeypatch.setattr(ex, "_log_derivative", counted)
    monkeypatch.setattr(ex, "_USE_KERNELS", False)  # the numpy Newton (the kernel runs the same steps)
    m = ex.exact_modes(system, n=10)
    assert m.complete and m.counts["path"] == "fast"
    assert 1 <= len(calls) <= 4, calls


def test_rejected_seeds_fall_back_to_count_bisection(monkeypatch):
    """A count that disagrees with the sign changes (as when one grid cell holds two
    roots) rejects the seeds; the solve still completes, with the same modes."""
    system = paper_setup(34.0, 7.2, 0.1)
    ref = ex.exact_modes(system, n=10)
    orig = ex._ww_count

    def one_more(lay, sh, Ks):
        c = orig(lay, sh, Ks)
        c[1:] += 1  # the candidate tops, not beta L = 1e-2: as if one more root hid in the grid
        return c

    monkeypatch.setattr(ex, "_ww_count", one_more)
    lay = ex._layout(system)
    assert ex._seed_roots(lay, 10, None, []) is None
    monkeypatch.setattr(ex, "_ww_count", orig)
    assert ex._seed_roots(lay, 10, None, []) is not None  # the count comparison rejected them
    monkeypatch.setattr(ex, "_ww_count", orig)
    fallback_calls = []
    orig_undamped = ex._undamped_roots

    def spy(*a, **kw):
        fallback_calls.append(1)
        return orig_undamped(*a, **kw)

    monkeypatch.setattr(ex, "_seed_roots", lambda *a, **kw: None)
    monkeypatch.setattr(ex, "_undamped_roots", spy)
    ex._LAYOUTS.clear()
    m = ex.exact_modes(system, n=10)
    assert fallback_calls and m.complete
    np.testing.assert_allclose(m.lambda2, ref.lambda2, rtol=1e-10)


def test_heavy_damping_fast_path_continues_in_the_damping(monkeypatch):
    """gamma = 0.27 with interior supports: the damped support modes lie far from the
    undamped seeds, Newton at full damping does not converge, and the fast path switches
    the damping on in 4 steps; the modes equal those of the careful path (polished
    seeds, continuation with more steps) and the proof holds."""
    system = paper_setup(68.9, 7.15, 0.27, theta_deg=8.2, x_supports=(0.174, 0.842))
    m = ex.exact_modes(system, n=10)
    assert m.complete and m.counts["path"] == "fast" and m.counts["continuation_steps"] == 4
    monkeypatch.setattr(ex, "_fast_roots", lambda *a, **kw: (None, None, None))
    ref = ex.exact_modes(system, n=10)
    assert ref.complete and ref.counts["path"] == "careful"
    np.testing.assert_allclose(m.lambda2, ref.lambda2, rtol=1e-10)


@pytest.mark.parametrize(
    "args, n",
    [((42.39, 2.49, 0.972, 41.9, (0.258, 0.620)), 9), ((259.4, 5.14, 0.851, 12.8, (0.240, 0.784)), 6)],
)
def test_argument_count_same_row_scaling_in_every_batch(args, n):
    """gamma near 1 with interior supports (18 unknowns): the refinement batches of the
    argument count are smaller than its first one; with a batch-size dependent row
    scaling neighbouring samples differed by up to e^3 in |det| and the count never
    settled (NaN, complete=False).  One scaling rule: the count is an integer again."""
    kbar, R, gamma, theta, xs = args
    m = ex.exact_modes(paper_setup(kbar, R, gamma, theta_deg=theta, x_supports=xs), n=n)
    assert m.complete
    assert abs(m.counts["argument"] - round(m.counts["argument"])) < 1e-6
    assert round(m.counts["argument"]) == m.counts["found"]


# --- compiled kernels (ematk.beam.exact.fast) against the numpy fast paths --------------


def _reference_path(monkeypatch):
    monkeypatch.setattr(ex, "_USE_KERNELS", False)


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_features_and_slogdet_equal_numpy(k, monkeypatch):
    system = SYSTEMS[k]
    lay = ex._layout(system)
    kern = ex._kern()
    rng = np.random.default_rng(300 + k)
    sh_c = rng.uniform(17.0, 3e5, 40) * np.exp(1j * rng.uniform(-1.3, 1.6, 40))
    sh_r = rng.uniform(17.0, 3e5, 40)
    for sh in (sh_c, sh_r):
        F, gb, gu = kern.exp_features(sh, lay.ell, lay.alpha)
        Fr, gbr, gur = ex._features(lay, sh)
        assert F.dtype == Fr.dtype
        assert np.max(np.abs(F - Fr) / np.abs(Fr).max(axis=1, keepdims=True)) < 1e-14
        np.testing.assert_allclose(gb, gbr, rtol=1e-14)
        np.testing.assert_allclose(gu, gur, rtol=1e-14)
    sh_s = rng.uniform(0.1, 16.0, 20) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, 20))
    cases = [(sh_c, False, lay.K), (sh_r, False, lay.K0), (sh_s, True, lay.K), (sh_s.real.copy(), True, lay.K0)]
    for sh, series, Ks in cases:
        for equilibrate in (True, False):
            sg, lg = ex._slogdet_fast(lay, sh, Ks, series, equilibrate)
            with monkeypatch.context() as mp:
                _reference_path(mp)
                sg_r, lg_r = ex._slogdet_fast(lay, sh, Ks, series, equilibrate)
            assert sg.dtype == sg_r.dtype  # real sign for the undamped problem at real sh
            np.testing.assert_allclose(lg, lg_r, rtol=0, atol=1e-10 * (1 + np.abs(lg_r).max()))
            assert np.max(np.abs(sg - sg_r)) < 1e-9


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_log_derivative_equals_numpy(k, monkeypatch):
    lay = ex._layout(SYSTEMS[k])
    rng = np.random.default_rng(400 + k)
    s = np.concatenate(
        [
            rng.uniform(17.0, 3e5, 12) * np.exp(1j * rng.uniform(-0.6, 1.2, 12)),
            rng.uniform(0.5, 15.0, 5) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, 5)),  # series basis
        ]
    )
    for Ks in (lay.K, lay.K0):
        got = ex._log_derivative(lay, s, Ks)
        with monkeypatch.context() as mp:
            _reference_path(mp)
            ref = ex._log_derivative(lay, s, Ks)
        # tr(Theta^-1 dTheta) is as well conditioned as Theta at these points
        assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-8


def test_kernel_slogdet_singular_and_pivoting():
    """Exactly singular matrices give (0, -inf) as numpy; a zero leading entry needs a pivot."""
    kern = ex._kern()
    N = 3
    T0 = np.zeros(N * N, complex)
    # D = [[0, f0, 0], [f1, 0, 0], [0, 0, f2]]: det = -f0 f1 f2
    fi = np.array([0, 1, 2], np.int64)
    ei = np.array([1, 3, 8], np.int64)
    cv = np.ones(3, complex)
    F = np.array([[2.0 + 1j, 3.0, -0.5j], [1.0, 0.0, 4.0]])
    sg, lg = kern.slogdet_affine(F, T0, fi, ei, cv, N, False)
    D = np.zeros((2, 9), complex)
    D[:, ei] = F
    sr, lr = np.linalg.slogdet(D.reshape(2, N, N))
    np.testing.assert_allclose(sg, sr, atol=1e-15)
    np.testing.assert_allclose(lg, lr, atol=1e-15)
    assert sg[1] == 0 and lg[1] == -np.inf
    tr = kern.trace_affine(F, T0, fi, ei, cv, F, fi, ei, cv, N)
    assert np.isinf(tr[1].real)
    np.testing.assert_allclose(tr[0], N, rtol=1e-14)  # dD = D: tr(D^-1 D) = N


@pytest.mark.parametrize(
    ("k", "request_"), [(0, {"n": 10}), (3, {"n": 10}), (4, {"n": 10}), (9, {"n": 10}),
                        (1, {"f_max": 3000.0}), (4, {"f_max": 3000.0}), (6, {"f_max": 3000.0}), (9, {"f_max": 3000.0})]
)
def test_solver_with_and_without_kernels_agree(k, request_, monkeypatch):
    """Whole solves: eigenvalues, counts and mode shapes equal on both paths."""
    system = SYSTEMS[k]
    m = ex.exact_modes(system, **request_)
    with monkeypatch.context() as mp:
        _reference_path(mp)
        r = ex.exact_modes(system, **request_)
    assert m.complete and r.complete and m.n_modes == r.n_modes
    np.testing.assert_allclose(m.lambda2, r.lambda2, rtol=1e-11, atol=1e-9)
    for key in ("found", "wittrick_williams", "n_rigid", "path"):
        assert m.counts[key] == r.counts[key], key
    assert m.counts["argument"] == pytest.approx(r.counts["argument"], abs=1e-6)
    x = np.linspace(0.0, system.beam.L, 33)
    for a, b in zip(m.shapes(x), r.shapes(x)):
        np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-7 * np.abs(b).max())


@pytest.mark.parametrize("k", [0, 3, 4])
def test_kernel_series_features_equal_numpy(k, monkeypatch):
    lay = ex._layout(SYSTEMS[k])
    rng = np.random.default_rng(500 + k)
    sh_c = rng.uniform(0.0, 16.0, 15) * np.exp(1j * rng.uniform(0.0, 2 * np.pi, 15))
    for sh in (sh_c, sh_c.real.copy(), np.zeros(1)):
        F, dF = ex._series_features(lay, sh, deriv=True)
        with monkeypatch.context() as mp:
            _reference_path(mp)
            Fr, dFr = ex._series_features(lay, sh, deriv=True)
        assert F.dtype == Fr.dtype
        np.testing.assert_allclose(F, Fr, rtol=1e-13, atol=1e-13 * np.abs(Fr).max())
        np.testing.assert_allclose(dF, dFr, rtol=1e-13, atol=1e-13 * np.abs(dFr).max())


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_argument_count_equals_numpy(k, monkeypatch):
    """The compiled contour count (depth-first bisection) gives the numpy round-based count,
    also for contours passing close to a root (deep refinement) or too close (nan)."""
    m = ex.exact_modes(SYSTEMS[k], n=8)
    lay = m._lay
    r = np.abs(m._sh[m._sh != 0])
    rng = np.random.default_rng(600 + k)
    cases = [(float(rng.uniform(0.5, 10.0)), float(r[-1] * rng.uniform(1.05, 1.5))) for _ in range(2)]
    cases.append((3.0, float(r[-2] * (1 + 1e-3))))  # the arc passes 1e-3 from a root
    cases.append((3.0, float(r[-2] * (1 + 1e-9))))  # closer than the refinement resolves
    for s_a, s_hi in cases:
        got = ex._argument_count(lay, lay.K, s_a, s_hi, -0.6, 1.2)
        with monkeypatch.context() as mp:
            _reference_path(mp)
            ref = ex._argument_count(lay, lay.K, s_a, s_hi, -0.6, 1.2)
        np.testing.assert_allclose(got, ref, atol=1e-9)  # nan where the reference is nan


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_newton_equals_numpy(k, monkeypatch):
    """The compiled Aberth-Newton takes the same steps as the numpy one: from the fast-path
    seeds, and from perturbed seeds with a few iterations only (unconverged roots too)."""
    lay = ex._layout(SYSTEMS[k])
    out = ex._seed_roots(lay, 10, None, [])
    seeds = out[0].astype(complex)
    rng = np.random.default_rng(700 + k)
    rough = seeds * (1 + 0.05 * rng.standard_normal(seeds.size)) + 1j * 0.01 * seeds
    for s0, it in ((seeds, 25), (rough, 3), (np.array([3.0 + 0.5j, 9.0 - 1.0j, seeds[-1]]), 25)):
        r, c = ex._newton(lay, s0, lay.K, max_iter=it)
        with monkeypatch.context() as mp:
            _reference_path(mp)
            r0, c0 = ex._newton(lay, s0, lay.K, max_iter=it)
        np.testing.assert_array_equal(c, c0)
        np.testing.assert_allclose(r, r0, rtol=1e-9)


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_closed_form_norm_equals_quadrature(k):
    """The closed-form Eq. 23 integral against a 200-point-per-segment Gauss rule on the
    same modes (short end segments and damped, complex b included)."""
    m = ex.exact_modes(SYSTEMS[k], n=10)
    lay = m._lay
    sel = ~(ex._kind_for(m._sh) | (m._sh == 0))
    sh, coef = m._sh[sel], m._coef[sel]
    b, bu, ab = ex._exp_coefficients(lay, sh, coef)
    got = ex._kern().norm_uw(b, bu, ab, lay.ell)
    g, w = np.polynomial.legendre.leggauss(200)
    ref = np.zeros(sh.size, complex)
    for j, ell in enumerate(lay.ell):
        x = lay.xh[j] + 0.5 * ell * (g + 1)
        R = ex._eval_uw(lay, sh, coef, x)
        ref += (R[..., 0] ** 2 + R[..., 2] ** 2) @ (0.5 * ell * w)
    np.testing.assert_allclose(got, ref, rtol=1e-11)
    beam = SYSTEMS[k].beam
    np.testing.assert_allclose(beam.mu * beam.L**3 * got, 1.0, rtol=1e-11)  # the modes are normalised


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_sparse_maps_equal_dense_fast_maps(k):
    """The kernels' sparse maps (built from the topology and the feature maps) are the dense
    fast maps, entry by entry, for the damped and the undamped supports."""
    lay = ex._layout(SYSTEMS[k])
    nf = ex._NF * lay.n_seg
    for Ks in (lay.K, lay.K0):
        T0, W, Ws = ex._fast_maps(lay, Ks)
        dt = np.result_type(W, Ws)
        T0s, m0, m1, ms = ex._sparse_maps(lay, Ks, dt)

        def dense(tr, shape, dt=dt):
            A = np.zeros(shape, dt)
            np.add.at(A, (tr[0], tr[1]), tr[2])  # duplicate triplets add up, as in the kernels
            return A

        NN = lay.n_unknowns**2
        scale = max(np.abs(W).max(), 1.0)
        np.testing.assert_array_equal(T0s, T0)
        assert np.abs(dense(m0, (nf, NN)) - W[0]).max() <= 1e-14 * scale
        assert np.abs(dense(m1, (2 * nf, NN)) - np.concatenate([W[1], W[2]])).max() <= 1e-14 * scale
        assert np.abs(dense(ms, Ws.shape) - Ws).max() <= 1e-14 * max(np.abs(Ws).max(), 1.0)


def test_feature_maps_affine_in_segment_length():
    for ell in (0.0, 0.055, 0.3, 0.8644 / 0.9144, 1.0):
        for alpha in (1.2e4, 37.0):
            np.testing.assert_allclose(ex._feature_maps(ell, alpha), ex._feature_maps_direct(ell, alpha), rtol=1e-15, atol=1e-15)


# --- edge cases of the kernels (found in review): same outcome as the numpy path --------


def test_kernel_newton_zero_seed_as_numpy(monkeypatch):
    """A seed at exactly sh = 0 is 'not converged' on both paths (no ZeroDivisionError)."""
    system = paper_setup(34.0, 7.2, 0.1)
    lay = ex._layout(system)
    m = ex.exact_modes(system, n=4)
    seeds = np.array([0j, ex._sh_from_lambda2(system.beam, m.lambda2[1])])
    r, c = ex._newton(lay, seeds, lay.K)
    with monkeypatch.context() as mp:
        _reference_path(mp)
        with np.errstate(all="ignore"):
            r0, c0 = ex._newton(lay, seeds, lay.K)
    np.testing.assert_array_equal(c, c0)
    np.testing.assert_array_equal(c, [False, True])
    np.testing.assert_allclose(r[1], r0[1], rtol=1e-12)
    # and through the public refine_modes, a zero guess not in front
    got = ex.refine_modes(system, [m.lambda2[0], 0.0, m.lambda2[2]])
    with monkeypatch.context() as mp:
        _reference_path(mp)
        with np.errstate(all="ignore"):
            ref = ex.refine_modes(system, [m.lambda2[0], 0.0, m.lambda2[2]])
    np.testing.assert_allclose(got.lambda2, ref.lambda2, rtol=1e-10, atol=1e-6)
    assert got.counts["newton_converged"] == ref.counts["newton_converged"]


def test_kernel_argument_count_singular_start_is_nan():
    """A structurally singular Theta (row 0 knocked out): the count is nan, no exception."""
    lay = ex._layout(paper_setup(34.0, 7.2, 0.1))
    T0, m0, _, ms = ex._sparse_maps(lay, lay.K, complex)
    N = lay.n_unknowns
    T0z = T0.copy()
    T0z[:N] = 0
    m0z = tuple(a[m0[1] >= N] for a in m0)
    msz = tuple(a[ms[1] >= N] for a in ms)
    cp, cq = ex._series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
    bgrid = np.geomspace(3.0**0.25, 2e5**0.25, 40)
    tg = np.linspace(0, 1, bgrid.size)
    t_sect = np.concatenate([np.linspace(0, 1, 40, endpoint=False), np.linspace(1, 2, 40, endpoint=False),
                             np.linspace(2, 3, 40, endpoint=False), np.linspace(3, 4, 16)])
    disk, sect, _ = ex._kern().argument_count(
        3.0, 2e5, -0.6, 1.2, tg, bgrid, ex._DISK_T, t_sect, lay.ell, lay.alpha, cp.astype(complex),
        cq.astype(complex), T0z, *m0z, *msz, N, 0.6, 3.0, 14,
    )
    assert np.isnan(disk) and np.isnan(sect)


@pytest.mark.parametrize("scale", [1e-300, 1e-160, 1e-90, 1.0, 1e90, 1e160, 1e300])
def test_kernel_slogdet_and_trace_extreme_magnitudes(scale):
    """Entries near the ends of the double range: log|det| and the trace as numpy (no overflow,
    no false 'singular'), with and without row equilibration."""
    kern = ex._kern()
    rng = np.random.default_rng(int(abs(np.log10(scale))))
    N = 5
    A = (rng.standard_normal((3, N, N)) + 1j * rng.standard_normal((3, N, N))) * scale
    A[1, 0] *= 1e150 if scale < 1 else 1e-150  # one row far from the others
    A[2, :, 0] *= 1e-40 if scale > 1e-250 else 1e40  # a small (or large) pivot column, still representable
    fi = np.arange(N * N, dtype=np.int64)
    F = A.reshape(3, N * N)
    T0 = np.zeros(N * N, complex)
    for equilibrate in (False, True):
        sg, lg = kern.slogdet_affine(F, T0, fi, fi, np.ones(N * N, complex), N, equilibrate)
        D = A * ex._equilibrate(A) if equilibrate else A
        with np.errstate(all="ignore"):
            sr, lr = np.linalg.slogdet(D)
        ok = np.isfinite(lr)  # numpy itself over/underflows on some of these
        assert ok.any() or scale in (1e-300, 1e300)
        np.testing.assert_allclose(lg[ok], lr[ok], rtol=1e-12)
        np.testing.assert_allclose(sg[ok], sr[ok], atol=1e-9)
        assert np.all(np.isfinite(lg)) and np.all(np.abs(np.abs(sg) - 1) < 1e-12)
    X = np.broadcast_to(np.eye(N), A.shape).reshape(3, N * N).astype(complex)
    tr = kern.trace_affine(F, T0, fi, fi, np.ones(N * N, complex), X, fi, fi, np.ones(N * N, complex), N)
    with np.errstate(all="ignore"):
        ref = np.trace(np.linalg.inv(A), axis1=-2, axis2=-1)
    ok = np.isfinite(ref)
    np.testing.assert_allclose(tr[ok], ref[ok], rtol=1e-8)


@pytest.mark.parametrize("k", range(len(SYSTEMS)))
def test_kernel_assembly_equals_numpy(k):
    lay = ex._layout(SYSTEMS[k])
    rng = np.random.default_rng(800 + k)
    sh = rng.uniform(17.0, 3e5, 11) * np.exp(1j * rng.uniform(-0.6, 1.2, 11))
    for Ks in (lay.K, lay.K0):
        got = ex._assemble_auto_fast(lay, sh, Ks)
        ref = ex._assemble(lay, sh, Ks, "exp")
        assert got.dtype == ref.dtype
        assert _row_rel(ref, got) < 1e-12
