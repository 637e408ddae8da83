"""Exact model against closed forms, the printed Table 1, Eq. 36 and itself."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import FRF
from ematk.beam import (
    Beam,
    BeamSystem,
    Support,
    exact_frf,
    exact_frf_array,
    exact_modes,
    ideal_setup,
    modal_frf,
    modal_frf_array,
    orthogonality,
    paper_frequency_matrix,
    paper_setup,
    wittrick_williams_count,
)
from ematk.errors import DataError, ModelError

BEAM = Beam.paper()
L = BEAM.L
C_FLEX = np.sqrt(BEAM.EI / BEAM.mu)  # omega = beta^2 * C_FLEX


def _f_flex(beta_l: np.ndarray, span: float = L) -> np.ndarray:
    return (np.asarray(beta_l) / span) ** 2 * C_FLEX / (2 * np.pi)


# ---------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------
def test_pinned_pinned_flexure_closed_form():
    m = exact_modes(ideal_setup("pinned-roller"), f_max=4000.0)
    assert m.complete and m.n_rigid == 1  # axial translation is free
    f_axial = np.arange(1, 3) * BEAM.c_axial / (2 * L)
    f_ref = np.sort(np.concatenate([[0.0], _f_flex(np.arange(1, 8) * np.pi), f_axial]))
    f_ref = f_ref[f_ref <= 4000.0]
    np.testing.assert_allclose(m.f_hz, f_ref, rtol=1e-10, atol=1e-9)


def test_clamped_clamped_and_fixed_rod_closed_form():
    m = exact_modes(ideal_setup("clamped"), f_max=6000.0)
    beta = np.array([4.730040744862704, 7.853204624095838, 10.99560783800167, 14.13716549125746,
                     17.27875965739948, 20.42035224562606, 7.5 * np.pi, 8.5 * np.pi])
    f_ref = np.sort(np.concatenate([_f_flex(beta), np.arange(1, 3) * BEAM.c_axial / (2 * L)]))
    f_ref = f_ref[f_ref <= 6000.0]
    assert m.complete and m.n_rigid == 0
    np.testing.assert_allclose(m.f_hz, f_ref, rtol=1e-9)


def test_free_free_rigid_zeros_and_rod():
    m = exact_modes(ideal_setup("free"), n_modes=12)
    assert m.n_rigid == 3 and m.complete
    assert np.all(m.f_hz[:3] == 0.0) and np.all(m.lambda2[:3] == 0.0)
    axial = m.f_hz[np.isclose(m.f_hz, BEAM.c_axial / (2 * L), rtol=1e-9)]
    assert axial.size == 1  # 2806.8 Hz, the Table 3 longitudinal entry


def test_two_span_interior_pin_closed_form():
    """Pins at 0, L/2, L: antisymmetric modes are pinned-pinned spans, symmetric pinned-clamped."""
    sup = (Support.pinned(0.0, axial=False), Support.pinned(L / 2, axial=False), Support.pinned(L, axial=False))
    m = exact_modes(BeamSystem(BEAM, sup), n_modes=8)
    span = L / 2
    pc = np.array([3.926602312047919, 7.068582745628732, 10.21017612281303])
    f_flex = np.sort(np.concatenate([_f_flex(np.arange(1, 4) * np.pi, span), _f_flex(pc, span)]))
    assert m.complete and m.n_rigid == 1
    flex = m.f_hz[1:][m.f_hz[1:] < BEAM.c_axial / (2 * L) * 0.999]
    np.testing.assert_allclose(flex[:5], f_flex[:5], rtol=1e-9)


def test_cantilever_closed_form_and_static_tip():
    m = exact_modes(BeamSystem(BEAM, (Support.clamped(0.0),)), n_modes=3)
    np.testing.assert_allclose(m.f_hz[:2], _f_flex([1.875104068711961, 4.694091132974175]), rtol=1e-9)
    sys_c = BeamSystem(BEAM, (Support.clamped(0.0),))
    H = exact_frf_array(sys_c, [0.0], L, L, kind="receptance")
    assert H[0, 0, 0].real == pytest.approx(L**3 / (3 * BEAM.EI), rel=1e-10)
    Hu = exact_frf_array(sys_c, [0.0], L, L, force_dir="u", response_dir="u", kind="receptance")
    assert Hu[0, 0, 0].real == pytest.approx(L / BEAM.EA, rel=1e-10)


def test_static_midspan_deflection_pinned_pinned():
    H = exact_frf_array(ideal_setup("pinned"), [0.0], L / 2, [L / 2, L / 4], kind="receptance")
    assert H[0, 0, 0].real == pytest.approx(L**3 / (48 * BEAM.EI), rel=1e-10)
    a = L / 4  # w(a) for a central load: F a (3 L^2 - 4 a^2) / (48 EI)
    assert H[0, 1, 0].real == pytest.approx(a * (3 * L**2 - 4 * a**2) / (48 * BEAM.EI), rel=1e-10)


def test_free_free_accelerance_mass_line_at_zero_frequency():
    A = exact_frf_array(ideal_setup("free"), [0.0, 1e-3], [L / 2, 0.0], [L / 2, 0.0], kind="accelerance")
    m = BEAM.mass
    # centre: 1/m; end: 1/m + (L/2)^2 / (m L^2 / 12) = 4/m; cross: 1/m - 3/m ... at the centre 1/m
    np.testing.assert_allclose(A[0].real, [[1 / m, 1 / m], [1 / m, 4 / m]], rtol=1e-9)
    np.testing.assert_allclose(A[1].real, A[0].real, rtol=1e-6)
    R = exact_frf_array(ideal_setup("free"), [0.0, 1.0], 0.0, 0.0, kind="receptance")
    assert np.isnan(R[0, 0, 0]) and np.isfinite(R[1, 0, 0])


# ---------------------------------------------------------------------------
# Table 1: corrected rows 3 and 6 against the printed ones
# ---------------------------------------------------------------------------
def _table1(kI, kII, beam, lam2, printed):
    """Table 1 transcribed literally; ``printed=False`` applies the NOTES.md corrections."""
    EI, EA, Lb = beam.EI, beam.EA, beam.L
    bu = np.sqrt(lam2) * np.sqrt(beam.mu / EA)
    b = (beam.mu * lam2 / EI) ** 0.25
    s, c, S, C = np.sin(b * Lb), np.cos(b * Lb), np.sinh(b * Lb), np.cosh(b * Lb)
    su, cu = np.sin(bu * Lb), np.cos(bu * Lb)
    m3 = EI * b**3 if printed else EI * b**2  # the misprinted power in rows 3 and 6
    k1 = lambda i, j: kI[i - 1, j - 1]  # noqa: E731
    k2 = lambda i, j: kII[i - 1, j - 1]  # noqa: E731
    T = np.zeros((6, 6), complex)
    T[0] = [EA * bu, -k1(1, 1), -k1(1, 3) * b, -k1(1, 2), -k1(1, 3) * b, -k1(1, 2)]
    T[1] = [0, -k1(2, 1), EI * b**3 - k1(2, 3) * b, -k1(2, 2), -EI * b**3 - k1(2, 3) * b, -k1(2, 2)]
    r3_4 = (m3 - k1(3, 2)) if printed else (-m3 - k1(3, 2))
    T[2] = [0, -k1(3, 1), -k1(3, 3) * b, r3_4, -k1(3, 3) * b, m3 - k1(3, 2)]
    T[3] = [
        -EA * bu * cu - k2(1, 1) * su,
        EA * bu * su - k2(1, 1) * cu,
        -k2(1, 2) * s + k2(1, 3) * b * c,
        -k2(1, 2) * c - k2(1, 3) * b * s,
        -k2(1, 2) * S + k2(1, 3) * b * C,
        -k2(1, 2) * C + k2(1, 3) * b * S,
    ]
    T[4] = [
        -k2(2, 1) * su,
        -k2(2, 1) * cu,
        -EI * b**3 * c - k2(2, 2) * s + k2(2, 3) * b * c,
        EI * b**3 * s - k2(2, 2) * c - k2(2, 3) * b * s,
        EI * b**3 * C - k2(2, 2) * S + k2(2, 3) * b * C,
        EI * b**3 * S - k2(2, 2) * C + k2(2, 3) * b * S,
    ]
    if printed:
        r6_4 = m3 * s - k2(3, 2) * c + k2(3, 3) * b * s
    else:
        r6_4 = -m3 * c - k2(3, 2) * c - k2(3, 3) * b * s
    T[5] = [
        -k2(3, 1) * su,
        -k2(3, 1) * cu,
        -m3 * s - k2(3, 2) * s + k2(3, 3) * b * c,
        r6_4,
        m3 * S - k2(3, 2) * S + k2(3, 3) * b * C,
        m3 * C - k2(3, 2) * C + k2(3, 3) * b * S,
    ]
    return T


def _rel_smallest_sv(T):
    sv = np.linalg.svd(T, compute_uv=False)
    return sv[-1] / sv[0]


def test_corrected_table1_equals_derived_matrix_for_full_support_matrices():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3))
    B = rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3))
    kI = 1e6 * (A + A.T)
    kII = 1e6 * (B + B.T)
    kI[2, 2] *= 0.01
    kII[2, 2] *= 0.01
    D = np.diag([1.0, 1.0, -1.0])
    system = BeamSystem(BEAM, (Support.from_paper(0.0, kI, "I"), Support.from_paper(L, kII, "II")))
    np.testing.assert_allclose(system.supports[1].K, D @ kII @ D)
    lam2 = (2 * np.pi * 437.0) ** 2 * (1 + 0.03j)
    T_ref = _table1(kI, kII, BEAM, lam2, printed=False)
    T = paper_frequency_matrix(system, lam2)
    np.testing.assert_allclose(T, T_ref, rtol=1e-12, atol=1e-12 * np.abs(T_ref).max())


def test_table1_as_printed_is_not_singular_at_the_eigenvalues(table2_system, table2_modes):
    kI = table2_system.supports[0].K
    kII = table2_system.supports[1].K
    # give the supports a slope stiffness so that rows 3 and 6 matter
    for lam2 in table2_modes.lambda2[:6]:
        fixed = _rel_smallest_sv(_table1(kI, kII, BEAM, lam2, printed=False))
        printed = _rel_smallest_sv(_table1(kI, kII, BEAM, lam2, printed=True))
        assert fixed < 1e-13
        assert printed > 1e-9


# ---------------------------------------------------------------------------
# Eq. 36 rigid-body limit
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("R", [1.0, 7.2, 10.0])
def test_eq36_rigid_limit(R):
    kbar, gamma = 1e-4, 0.1
    m = exact_modes(paper_setup(kbar, R, gamma), n_modes=3)
    k = kbar * BEAM.EI / L**3 * (1 + 1j * gamma)
    M = BEAM.mass
    root = np.sqrt(R * R - R + 1)
    ref = np.array([2 * k / M * (R + 1 - root), k * (R + 1) / M, 2 * k / M * (R + 1 + root)])
    ref = ref[np.argsort(ref.real)]
    np.testing.assert_allclose(m.lambda2, ref, rtol=5e-4)
    np.testing.assert_allclose(m.eta, gamma, rtol=1e-3)


@pytest.mark.parametrize("gamma", [0.0, 0.1])
def test_eq36_deviation_is_first_order_in_kbar(gamma):
    """Elastic correction to the rigid eigenvalues ~ kbar: tenfold per decade (no numerical floor)."""
    R = 10.0
    devs = []
    for kbar in (1e-2, 1e-3, 1e-4, 1e-5):
        m = exact_modes(paper_setup(kbar, R, gamma), n_modes=3)
        assert m.complete
        k = kbar * BEAM.EI / L**3 * (1 + 1j * gamma)
        root = np.sqrt(R * R - R + 1)
        ref = np.sort(np.array([2 * (R + 1 - root), R + 1, 2 * (R + 1 + root)])) * k / BEAM.mass
        devs.append(np.abs(m.lambda2 / ref - 1))
    ratio = np.array(devs[1:]) / np.array(devs[:-1])
    assert np.all((ratio > 0.09) & (ratio < 0.11)), ratio


def test_rigid_module_agrees_with_exact_for_soft_supports():
    from ematk.beam import rigid_body_modes

    system = paper_setup(1e-4, 10.0, 0.1, theta_deg=30.0)
    rig = rigid_body_modes(system)
    ex = exact_modes(system, n_modes=3)
    np.testing.assert_allclose(np.sort_complex(rig.lambda2), np.sort_complex(ex.lambda2), rtol=1e-3)


# ---------------------------------------------------------------------------
# completeness and robustness
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_completeness_random_systems(seed):
    rng = np.random.default_rng(seed)
    kbar = 10 ** rng.uniform(-2, 5)
    R = 10 ** rng.uniform(-1, 1.5)
    theta = rng.uniform(0, 90)
    gamma = rng.uniform(0, 0.5)
    xs = (0.0, L) if seed % 2 == 0 else tuple(sorted(rng.uniform(0, L, 2)))
    system = paper_setup(kbar, R, gamma, theta_deg=theta, x_supports=xs, gamma2=rng.uniform(0, 0.5))
    m = exact_modes(system, f_max=4000.0)
    assert m.complete
    assert m.counts["argument"] == pytest.approx(m.counts["found"], abs=0.05)
    assert abs(m.counts["wittrick_williams"] - m.counts["undamped_found"]) <= 1
    assert np.all(m.f_hz <= 4000.0) and np.all(np.diff(m.f_hz) >= 0)
    # the undamped count below 4 kHz is independent of damping when no mode sits near 4 kHz
    ww = int(wittrick_williams_count(system, 4000.0)[0])
    assert abs(ww - m.n_modes) <= 1
    # no duplicates: eigenvalues distinct
    l2 = m.lambda2[m.n_rigid :]
    d = np.abs(l2[:, None] - l2[None, :]) + np.eye(l2.size) * 1e300
    assert d.min() > 1e-8 * np.abs(l2).max()


def test_exactly_repeated_root_is_resolved():
    """A stubby free-free bar whose first axial and first flexural modes coincide."""
    beta1 = 4.730040744862704
    h = np.pi * L * np.sqrt(12) / beta1**2
    bar = Beam.rectangular(200e9, 7800.0, L, 0.05, h)
    m = exact_modes(ideal_setup("free", beam=bar), n_modes=6)
    f_ax = bar.c_axial / (2 * L)
    assert m.complete and m.n_rigid == 3
    np.testing.assert_allclose(m.f_hz[3:5], f_ax, rtol=1e-8)
    M, _ = orthogonality(m)
    np.testing.assert_allclose(M, np.eye(6), atol=1e-8)
    # damped, uncoupled (R = 1) supports split the pair; continuation must find both
    sys_d = BeamSystem(
        bar, (Support.inclined(5.0, 1.0, 45.0, 0.1, bar, 0.0), Support.inclined(5.0, 1.0, -45.0, 0.3, bar, L))
    )
    md = exact_modes(sys_d, n_modes=8)
    assert md.complete
    assert md.counts["argument"] == pytest.approx(8, abs=0.05)


def test_inserting_a_free_node_changes_nothing(table2_system, table2_modes):
    sup = table2_system.supports + (Support.free(0.3),)
    m = exact_modes(BeamSystem(BEAM, sup), n_modes=10)
    np.testing.assert_allclose(m.lambda2, table2_modes.lambda2, rtol=1e-10)
    x = np.linspace(0, L, 41)
    for a, b in zip(m.shapes(x), table2_modes.shapes(x)):
        np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-9 * np.abs(b).max())


def test_f_max_and_n_agree(table2_system, table2_modes):
    m = exact_modes(table2_system, f_max=1000.0)
    assert m.n_modes == 6 and m.complete
    np.testing.assert_allclose(m.lambda2, table2_modes.lambda2[:6], rtol=1e-11)


# ---------------------------------------------------------------------------
# eigenfunctions
# ---------------------------------------------------------------------------
def test_eq22_eq23_orthonormality(table2_modes):
    M, K = orthogonality(table2_modes)
    np.testing.assert_allclose(M, np.eye(10), atol=1e-10)
    np.testing.assert_allclose(K, np.diag(table2_modes.lambda2), atol=1e-9 * np.abs(table2_modes.lambda2).max())


def test_eigenfunctions_satisfy_the_boundary_conditions(table2_system, table2_modes):
    d0 = table2_modes.derivatives([0.0])
    dL = table2_modes.derivatives([L])
    K0 = table2_system.supports[0].K
    KL = table2_system.supports[1].K
    EI, EA = BEAM.EI, BEAM.EA
    for r in range(10):
        q0 = np.array([d0["U"][r, 0], d0["W"][r, 0], d0["dW"][r, 0]])
        F0 = np.array([EA * d0["dU"][r, 0], -EI * d0["d3W"][r, 0], EI * d0["d2W"][r, 0]])  # Eq. 5
        np.testing.assert_allclose(F0, K0 @ q0, atol=1e-8 * np.abs(F0).max())
        qL = np.array([dL["U"][r, 0], dL["W"][r, 0], dL["dW"][r, 0]])
        FL = np.array([-EA * dL["dU"][r, 0], EI * dL["d3W"][r, 0], -EI * dL["d2W"][r, 0]])
        np.testing.assert_allclose(FL, KL @ qL, atol=1e-8 * np.abs(FL).max())


def test_paper_coefficients_reproduce_the_shapes(table2_modes):
    a = table2_modes.paper_coefficients()
    x = np.linspace(0, L, 13)
    U, W, _ = table2_modes.shapes(x)
    lam = np.sqrt(table2_modes.lambda2)
    bu = lam * np.sqrt(BEAM.mu / BEAM.EA)
    bw = (BEAM.mu * table2_modes.lambda2 / BEAM.EI) ** 0.25
    for r in range(10):
        Ur = a[r, 0] * np.sin(bu[r] * x) + a[r, 1] * np.cos(bu[r] * x)
        Wr = (
            a[r, 2] * np.sin(bw[r] * x)
            + a[r, 3] * np.cos(bw[r] * x)
            + a[r, 4] * np.sinh(bw[r] * x)
            + a[r, 5] * np.cosh(bw[r] * x)
        )
        np.testing.assert_allclose(Ur, U[r], atol=1e-9 * np.abs(W[r]).max())
        np.testing.assert_allclose(Wr, W[r], atol=1e-9 * np.abs(W[r]).max())


# ---------------------------------------------------------------------------
# harmonic response
# ---------------------------------------------------------------------------
F_LINES = np.linspace(5.0, 3500.0, 700)


def test_modal_sum_converges_to_the_direct_solution_interior_points(table2_system):
    modes = exact_modes(table2_system, f_max=30000.0)
    H = exact_frf_array(table2_system, F_LINES, [0.3, 0.5], [0.1, 0.7], force_dir="u", kind="receptance")
    Hm = modal_frf_array(modes, F_LINES, [0.3, 0.5], [0.1, 0.7], force_dir="u", kind="receptance")
    assert np.abs(Hm - H).max() / np.abs(H).max() < 1e-6


def test_modal_sum_at_a_supported_end_converges_slowly(table2_system):
    """Force at x = 0 (Fig. 5 case): error falls roughly like N^-3 (NOTES.md)."""
    modes = exact_modes(table2_system, f_max=60000.0)
    H = exact_frf_array(table2_system, F_LINES, 0.0, 0.1)
    err = []
    for n in (20, 40):
        Hm = modal_frf_array(modes, F_LINES, 0.0, 0.1, n_modes=n)
        err.append(np.abs(Hm - H).max() / np.abs(H).max())
    assert err[1] < err[0] / 4
    assert err[1] < 1e-3


def test_reciprocity_and_kinds(table2_system):
    H1 = exact_frf_array(table2_system, F_LINES, 0.2, 0.7, force_dir="u", response_dir="w", kind="receptance")
    H2 = exact_frf_array(table2_system, F_LINES, 0.7, 0.2, force_dir="w", response_dir="u", kind="receptance")
    np.testing.assert_allclose(H1, H2, rtol=1e-9, atol=1e-12 * np.abs(H1).max())
    Hs = exact_frf_array(table2_system, F_LINES, 0.2, 0.7, force_dir="slope", response_dir="w", kind="receptance")
    Hw = exact_frf_array(table2_system, F_LINES, 0.7, 0.2, force_dir="w", response_dir="slope", kind="receptance")
    np.testing.assert_allclose(Hs, Hw, rtol=1e-9, atol=1e-12 * np.abs(Hs).max())
    w = 2 * np.pi * F_LINES
    A = exact_frf_array(table2_system, F_LINES, 0.2, 0.7, force_dir="u", kind="accelerance")
    V = exact_frf_array(table2_system, F_LINES, 0.2, 0.7, force_dir="u", kind="mobility")
    np.testing.assert_allclose(A[:, 0, 0], -(w**2) * H1[:, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(V[:, 0, 0], 1j * w * H1[:, 0, 0], rtol=1e-12)


def test_exact_frf_object_and_modal_frf(table2_system, table2_modes):
    frf = exact_frf(table2_system, F_LINES, 0.0, [0.1, 0.0])
    assert isinstance(frf, FRF)
    assert frf.kind == "accelerance" and frf.data.shape == (700, 2, 1)
    assert [str(d) for d in frf.response] == ["1Z+", "2Z+"] and str(frf.reference[0]) == "2Z+"
    assert frf.metadata["nodes"][1][0] == pytest.approx(0.1)
    mf = modal_frf(table2_modes, F_LINES, 0.0, [0.1, 0.0], n_modes=5)
    assert mf.metadata["n_modes"] == 5 and mf.data.shape == frf.data.shape
    s = exact_frf(table2_system, F_LINES, 0.5, 0.5, force_dir="slope", response_dir="slope")
    assert str(s.response[0]) == "1RY-"


def test_interior_supports_frf_against_converged_fe():
    from ematk.beam.fe import fe_frf_array

    system = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, L - 0.05))
    f = np.array([20.0, 66.0, 150.0, 250.0, 400.0, 700.0, 1200.0, 1800.0, 2500.0, 2990.0])
    H = exact_frf_array(system, f, 0.0, 0.1)
    Hf = fe_frf_array(system, f, 0.0, 0.1, n_elements=120)
    assert np.abs(Hf - H).max() / np.abs(H).max() < 1e-3


def test_interior_supports_modes_against_converged_fe():
    from ematk.beam import fe_modes

    system = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, L - 0.05))
    m = exact_modes(system, n_modes=10)
    fm = fe_modes(system, n_elements=360, n_modes=10)
    assert m.complete
    np.testing.assert_allclose(fm.lambda2, m.lambda2, rtol=1e-4)


# ---------------------------------------------------------------------------
# non-self-adjoint systems (Section 3.2)
# ---------------------------------------------------------------------------
def test_non_symmetric_support_accepted_and_biorthogonal_expansion():
    Kn = np.array([[2.0, 0.5, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 0.01]]) * 1e6 * (1 + 0.05j)
    system = BeamSystem(BEAM, (Support.spring(0.0, Kn), Support.spring(L, Kn.T)))
    assert not system.is_self_adjoint
    m = exact_modes(system, f_max=60000.0)
    assert m.complete and not m.self_adjoint
    M, _ = orthogonality(m)
    assert np.abs(M - np.eye(M.shape[0])).max() > 1e-2  # right eigenfunctions not M-orthogonal
    f = np.linspace(5.0, 3000.0, 300)
    H = exact_frf_array(system, f, 0.0, [0.1, 0.5], kind="receptance")
    Hm = modal_frf_array(m, f, 0.0, [0.1, 0.5], kind="receptance")
    assert np.abs(Hm - H).max() / np.abs(H).max() < 1e-5
    # the direct solution is not reciprocal any more
    H12 = exact_frf_array(system, f, 0.2, 0.6, force_dir="u", response_dir="w", kind="receptance")
    H21 = exact_frf_array(system, f, 0.6, 0.2, force_dir="w", response_dir="u", kind="receptance")
    assert np.abs(H12 - H21).max() / np.abs(H12).max() > 1e-3


# ---------------------------------------------------------------------------
# errors
# ---------------------------------------------------------------------------
def test_bad_arguments_raise_ematk_errors(table2_system):
    with pytest.raises(ModelError):
        exact_modes(table2_system, n_modes=0)
    with pytest.raises(ModelError):
        exact_modes(table2_system, f_max=-1.0)
    with pytest.raises(DataError):
        exact_frf_array(table2_system, [1.0], 2.0, 0.1)
    with pytest.raises(DataError):
        exact_frf_array(table2_system, [1.0], 0.0, 0.1, force_dir="z")
    with pytest.raises(DataError):
        exact_frf_array(table2_system, [1.0], 0.0, 0.1, kind="inertance")
    with pytest.raises(DataError):
        exact_frf_array(table2_system, [-1.0], 0.0, 0.1)


def test_argument_principle_counts_roots_inside_any_radius(table2_system, table2_modes):
    """The independent count: winding number of det Theta around |sh| = s equals the roots inside."""
    from ematk.beam import exact as ex

    lay = ex._layout(table2_system)
    sh = np.abs(ex._sh_from_lambda2(BEAM, table2_modes.lambda2))
    for k in range(1, 10):
        s_hi = float(np.sqrt(sh[k - 1] * sh[k]))
        disk, sect = ex._argument_count(lay, lay.K, 5.0, s_hi, -0.25, 0.35)
        assert disk + sect == pytest.approx(k, abs=1e-6)


def test_wittrick_williams_count_matches_undamped_roots():
    system = paper_setup(34.0, 7.2, 0.0, x_supports=(0.1, 0.7))
    m = exact_modes(system, f_max=3000.0)
    mid = 0.5 * (m.f_hz[:-1] + m.f_hz[1:])
    np.testing.assert_array_equal(wittrick_williams_count(system, mid), np.arange(1, m.n_modes))


def test_short_segment_counts_are_monotonic():
    """Two supports 1 mm apart: the clamped-segment count must not see rounding (regression)."""
    b = BEAM
    sup = (Support.inclined(100.0, 3.0, 30.0, 0.2, b, 0.3), Support.inclined(50.0, 2.0, -60.0, 0.1, b, 0.301))
    system = BeamSystem(b, sup)
    f = np.geomspace(1e-2, 3000.0, 400)
    c = wittrick_williams_count(system, f)
    assert np.all(c >= 0) and np.all(np.diff(c) >= 0)
    m = exact_modes(system, f_max=3000.0)
    assert m.complete and m.n_modes == c[-1]


def test_public_frequency_matrix_is_singular_at_the_roots(table2_system, table2_modes):
    from ematk.beam import frequency_matrix

    for basis in ("exp", "series"):
        T = frequency_matrix(table2_system, table2_modes.lambda2[:3], basis=basis)
        assert T.shape == (3, 6, 6)
        T = T / np.abs(T).max(axis=-1, keepdims=True)
        sv = np.linalg.svd(T, compute_uv=False)
        assert np.all(sv[:, -1] / sv[:, 0] < 1e-10)
    T = frequency_matrix(table2_system, [(2 * np.pi * 100.0) ** 2])
    T = T / np.abs(T).max(axis=-1, keepdims=True)
    sv = np.linalg.svd(T, compute_uv=False)
    assert sv[0, -1] / sv[0, 0] > 1e-4
