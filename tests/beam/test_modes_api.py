"""One Modes interface for the exact, FE and rigid-bar results, one count vocabulary, and the
aliases kept by the restructuring of ematk.beam (issue 12)."""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as bm
import ematk.beam.exact as ex
from ematk.beam import Modes, exact_modes, fe_modes, paper_setup, rigid_body_modes
from ematk.beam.exact import exact_driving_point_array, exact_frf_array
from ematk.beam.fe import FEModel
from ematk.errors import DataError

#: Soft supports (rigid regime): the three models agree on the three lowest modes.
SOFT = paper_setup(1e-2, 7.2, 0.1)


def _containers(n_modes: int = 3):
    return {
        "exact": exact_modes(SOFT, n_modes=n_modes),
        "fe": fe_modes(SOFT, n_elements=18, n_modes=n_modes),
        "rigid": rigid_body_modes(SOFT, n_modes=n_modes),
    }


@pytest.mark.parametrize("model", ["exact", "fe", "rigid"])
def test_same_interface_on_every_container(model):
    m = _containers()[model]
    assert isinstance(m, Modes)
    assert m.n_modes == len(m) == m.n == m.lambda2.size == 3
    lam = np.asarray(m.lambda2)
    assert np.iscomplexobj(lam) and np.all(np.diff(lam.real) >= 0)
    np.testing.assert_allclose(m.f_hz, np.sqrt(np.maximum(lam.real, 0)) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(m.eta, lam.imag / lam.real, rtol=1e-12)
    assert np.all(m.eta > 0.01)  # damped supports (gamma = 0.1): loss factors of the support modes
    x = np.linspace(0.0, SOFT.beam.L, 401)
    U, W, S = m.shapes(x)
    for a in (U, W, S):
        assert a.shape == (3, x.size)
    # every container is normalised by Eq. 23: int mu (U^2 + W^2) dx = 1 (plain square)
    w = np.full(x.size, x[1] - x[0])
    w[0] = w[-1] = 0.5 * w[0]
    norm = SOFT.beam.mu * ((U**2 + W**2) @ w)
    np.testing.assert_allclose(norm, 1.0, rtol=2e-5)
    # dW/dx of the shapes is the slope they report
    np.testing.assert_allclose(np.gradient(W, x, axis=1)[:, 5:-5], S[:, 5:-5], rtol=1e-3, atol=1e-3 * np.abs(S).max())


def test_three_models_agree_in_the_rigid_regime():
    """kbar = 1e-2: the rigid-bar eigenvalues are the exact ones to ~1e-3 (Eq. 36 regime), the
    18-element FE ones to round-off of the rigid modes."""
    c = _containers()
    ref = c["exact"].lambda2
    np.testing.assert_allclose(c["fe"].lambda2, ref, rtol=1e-6)
    np.testing.assert_allclose(c["rigid"].lambda2, ref, rtol=5e-3)


def test_selection_by_n_modes_and_f_max():
    full = rigid_body_modes(SOFT)
    assert full.n_modes == 3
    assert rigid_body_modes(SOFT, n_modes=2).n_modes == 2
    f_cut = 0.5 * (full.f_hz[1] + full.f_hz[2])
    for m in (rigid_body_modes(SOFT, f_max=f_cut), exact_modes(SOFT, f_max=f_cut), fe_modes(SOFT, f_max=f_cut)):
        assert m.n_modes == 2
        np.testing.assert_allclose(m.f_hz, full.f_hz[:2], rtol=5e-3)


def test_old_count_spellings_are_aliases():
    system = paper_setup(34.0, 7.2, 0.1)
    ref = exact_modes(system, n_modes=5)
    for m in (exact_modes(system, n=5), exact_modes(system, 5)):
        np.testing.assert_array_equal(m.lambda2, ref.lambda2)
    fref = fe_modes(system, n_elements=18, n_modes=5)
    for m in (fe_modes(system, 18, n=5), fe_modes(system, 18, 5), FEModel(system, 18).modes(n=5),
              FEModel(system, 18).modes(5), FEModel(system, 18).modes(n_modes=5)):
        np.testing.assert_array_equal(m.lambda2, fref.lambda2)
    # fe_modes(system, 10): ten *elements* (the old positional meaning), all of the mesh's modes
    assert fe_modes(system, 10).n_modes == fe_modes(system, n_elements=10).n_modes > 10
    with pytest.raises(TypeError):
        exact_modes(system, 5, n_modes=5)
    with pytest.raises(TypeError):
        fe_modes(system, n=5, n_modes=5)
    with pytest.raises(TypeError):
        fe_modes(system, 18, 5, 100.0, 7)


def test_driving_points_are_the_diagonal():
    system = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, 0.86))
    f = np.linspace(0.0, 2000.0, 101)  # f = 0 included: no rigid zero here, a finite static line
    x = [0.0, 0.3, 0.7]
    for kind, tau in (("accelerance", None), ("receptance", None), ("mobility", 0.1)):
        full = exact_frf_array(system, f, x, x, "w", "w", kind, tau)
        dp = exact_driving_point_array(system, f, x, "w", kind, tau)
        np.testing.assert_array_equal(dp, np.diagonal(full, axis1=1, axis2=2))
    # with rigid-body zeros: the f = 0 accelerance is the rigid-body limit, also on the diagonal
    free = bm.ideal_setup("free")
    full = exact_frf_array(free, [0.0, 100.0], x, x, ["w", "u", "w"], ["w", "u", "w"])
    dp = exact_driving_point_array(free, [0.0, 100.0], x, ["w", "u", "w"])
    np.testing.assert_array_equal(dp, np.diagonal(full, axis1=1, axis2=2))
    assert np.all(np.isfinite(dp)) and np.all(np.abs(dp[0]) > 0)


def test_directions_per_input_and_output_equal_separate_calls():
    system = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, 0.86))
    f = np.linspace(5.0, 3000.0, 77)
    xf, xr = [0.1, 0.5], [0.0, 0.4, 0.9]
    rd, fd = ["w", "u", "slope"], ["w", "u"]
    H = exact_frf_array(system, f, xf, xr, force_dir=fd, response_dir=rd, kind="mobility")
    for o in range(3):
        for i in range(2):
            h = exact_frf_array(system, f, xf, xr[o], force_dir=fd[i], response_dir=rd[o], kind="mobility")
            # one call per pair with all force points (the same layout): the same numbers
            np.testing.assert_allclose(H[:, o, i], h[:, 0, i], rtol=1e-12, atol=0)
            alone = exact_frf_array(system, f, xf[i], xr[o], force_dir=fd[i], response_dir=rd[o], kind="mobility")
            # the force point alone (other segmentation): equal to round-off
            np.testing.assert_allclose(H[:, o, i], alone[:, 0, 0], rtol=1e-9)
    with pytest.raises(DataError, match="one per position"):
        exact_frf_array(system, f, xf, xr, force_dir=["w"])


def test_renamed_things_keep_their_old_names():
    assert ex.modal_frf_array is ex.modal_expansion_frf_array is bm.modal_frf_array
    assert bm.SweepResult is bm.ModeSweep
    from ematk.io.store import _resolve

    # HDF5 stores written before the restructuring tag the classes by their old modules
    assert _resolve("ematk.beam.exact:BeamModes", "f.h5") is bm.BeamModes
    assert _resolve("ematk.beam.fe:FEModes", "f.h5") is bm.FEModes
    assert _resolve("ematk.beam.sweep:SweepResult", "f.h5") is bm.ModeSweep


def test_kernel_switch_and_helpers_set_on_the_package(monkeypatch):
    from ematk.beam.exact import modes, roots, switch

    monkeypatch.setattr(ex, "_USE_KERNELS", False)
    assert switch._USE_KERNELS is False and ex._USE_KERNELS is False
    monkeypatch.undo()
    assert switch._USE_KERNELS is True

    def fake(*a, **kw):
        return (None, None, None)

    monkeypatch.setattr(ex, "_fast_roots", fake)
    assert modes._fast_roots is fake and roots._fast_roots is fake
    m = exact_modes(paper_setup(34.0, 7.2, 0.1), n_modes=4)
    assert m.counts["path"] == "careful"  # the patched fast path was used and declined
    monkeypatch.undo()
    assert modes._fast_roots is roots._fast_roots is ex._fast_roots and ex._fast_roots is not fake


def test_support_and_paper_setup_orders_by_keyword():
    """``paper_setup(kbar, R, gamma, theta_deg)`` and ``Support.inclined(kbar, R, theta_deg, gamma)``:
    by keyword both read the same and build the same supports."""
    b = bm.Beam.paper()
    s = paper_setup(34.0, 7.2, gamma=0.1, theta_deg=30.0)
    s1 = bm.Support.inclined(34.0, 7.2, gamma=0.1, theta_deg=30.0, beam=b, x=0.0)
    s_pos = bm.Support.inclined(34.0, 7.2, 30.0, 0.1, b, 0.0)
    np.testing.assert_array_equal(s.supports[0].K, s1.K)
    np.testing.assert_array_equal(s1.K, s_pos.K)
    assert paper_setup(34.0, 7.2, 0.1, 30.0).supports[0].K.tolist() == s1.K.tolist()
    with pytest.raises(TypeError):
        paper_setup(34.0, 7.2, 0.1, 30.0, (0.0, b.L))  # x_supports is keyword-only


def test_mass_loaded_frf_in_one_solve_equals_the_two_call_formula():
    """H / (1 + m a_jj) from one layout with the force and response points (exact_loaded_frf_array)
    against exact_frf_array and exact_driving_point_array called separately (other segmentation)."""
    from ematk.beam.exact import exact_loaded_frf_array

    system = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, 0.86))
    xr, dr, m = [0.0, 0.3, 0.9144], ["w", "w", "u"], 0.004
    for f, tau in ((np.linspace(0.0, 3000.0, 61), None), (np.linspace(0.0, 3000.0, 61), 0.2),
                   (np.linspace(5.0, 3000.0, 61), None)):
        for kind in ("accelerance", "receptance"):
            ref = exact_frf_array(system, f, [0.0, 0.5], xr, "w", dr, kind, tau)
            ref = ref / (1.0 + m * exact_driving_point_array(system, f, xr, dr, exp_window_tau=tau))[:, :, None]
            got = exact_loaded_frf_array(system, f, [0.0, 0.5], xr, "w", dr, kind, tau, accelerometer_mass=m)
            np.testing.assert_allclose(got, ref, rtol=1e-9)
            # the 4 g mass changes the FRF by far more than the tolerance
            assert np.max(np.abs(got - exact_frf_array(system, f, [0.0, 0.5], xr, "w", dr, kind, tau))) > 1e-3 * np.max(
                np.abs(got))
    f = np.linspace(5.0, 100.0, 5)
    np.testing.assert_array_equal(exact_loaded_frf_array(system, f, 0.0, xr, "w", dr), exact_frf_array(system, f, 0.0, xr, "w", dr))
    with pytest.raises(DataError, match="translational"):
        exact_loaded_frf_array(system, f, 0.0, 0.2, response_dir="slope", accelerometer_mass=m)
    with pytest.raises(DataError, match="mass"):
        exact_loaded_frf_array(system, f, 0.0, 0.2, accelerometer_mass=-1.0)


def test_fe_directions_per_input_and_output_equal_separate_calls():
    from ematk.beam.fe import fe_frf_array

    system = paper_setup(34.0, 7.2, 0.1)
    f = np.linspace(5.0, 3000.0, 31)
    xf, xr = [0.1, 0.5], [0.0, 0.4, 0.9]
    rd, fd = ["w", "u", "slope"], ["u", "w"]
    H = fe_frf_array(system, f, xf, xr, 24, force_dir=fd, response_dir=rd, kind="receptance")
    for o in range(3):
        for i in range(2):
            h = fe_frf_array(system, f, xf, xr, 24, force_dir=fd[i], response_dir=rd[o], kind="receptance")
            np.testing.assert_allclose(H[:, o, i], h[:, o, i], rtol=1e-13, atol=0)
    with pytest.raises(DataError, match="one per position"):
        fe_frf_array(system, f, xf, xr, 24, force_dir=["w", "w", "w"])


def test_shapes_is_a_named_tuple_of_rows_on_every_container():
    """shapes(x) -> ModeShapes(u, w, slope): unpacks as before, each component by name, one row per mode
    (the dsm container too; its values against the exact ones: the next test)."""
    from ematk.beam.dsm.modes import dsm_modes

    x = np.linspace(0.0, SOFT.beam.L, 7)  # 7 positions, 3 modes: rows and columns cannot be mixed up
    conts = dict(_containers(), dsm=dsm_modes(SOFT, n_modes=3))
    _check_shapes(conts, x, ("fe",))


def test_dsm_shapes_equal_the_exact_ones_on_soft_damped_supports():
    """The dsm normalisation of damped modes on soft supports (a derivative that cancels badly:
    it was 5e-3 off in phase with the compiled D) equals the exact solver's."""
    from ematk.beam.dsm.modes import dsm_modes

    x = np.linspace(0.0, SOFT.beam.L, 7)
    conts = dict(_containers(), dsm=dsm_modes(SOFT, n_modes=3))
    _check_shapes(conts, x, ("dsm",))


def _check_shapes(conts, x, compare):
    """Layout and fields of every container; values against the exact ones for those in ``compare``."""
    ref = conts["exact"].shapes(x)
    for name, m in conts.items():
        sh = m.shapes(x)
        assert isinstance(sh, bm.ModeShapes) and isinstance(sh, tuple) and sh._fields == ("u", "w", "slope")
        U, W, S = sh
        assert U is sh.u and W is sh.w and S is sh.slope
        assert sh.u.shape == sh.w.shape == sh.slope.shape == (3, x.size)
        if name in compare:  # same Euler model: the same shapes up to the sign of each mode
            sign = np.sign((sh.w * ref.w.conj()).sum(axis=1).real)[:, None]
            np.testing.assert_allclose(sign * sh.w, ref.w, rtol=0, atol=2e-4 * np.abs(ref.w).max())
