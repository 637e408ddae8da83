"""FRFs seen through an exponential window: ``exp_window_tau`` of the exact and FE models.

A window ``exp(-t / tau)`` on the impulse response gives the transform
``H(omega - i / tau)`` (time dependence ``e^{+i omega t}``); the kind
conversion happens at the same complex frequency.  Checked against four
independent routes: the FE model on a fine mesh, closed forms (pinned-pinned
modal sum, free-free rigid-body mass line), windowing the impulse response
in the time domain, and the virtual hammer test's own windowed model
(:func:`ematk.simulate.model_frf`).
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import Beam, exact_frf, exact_frf_array, paper_setup
from ematk.beam.fe import fe_frf, fe_frf_array
from ematk.beam.system import ideal_setup
from ematk.errors import DataError

L = 0.9144
TAU = 0.2


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
def test_exact_window_matches_fine_fe(kind):
    # inset hysteretic supports (non-proportional damping), f = 0 included: with the
    # window every line is finite.  Measured (FE discretisation, 150 elements, converging
    # as h^2): 3.4e-6 receptance, 9.0e-6 accelerance (1.7e-5 / 4.4e-5 with 100 elements).
    system = paper_setup(20.0, 5.0, 0.1, x_supports=(0.05, L - 0.05))
    f = np.linspace(0.0, 1500.0, 101)
    xr = [0.0, 0.3, L]
    ex = exact_frf_array(system, f, 0.0, xr, kind=kind, exp_window_tau=TAU)
    fe = fe_frf_array(system, f, 0.0, xr, n_elements=150, kind=kind, exp_window_tau=TAU)
    plain = exact_frf_array(system, f[1:], 0.0, xr, kind=kind)
    assert np.all(np.isfinite(ex))
    assert _rel(ex, fe) < 3e-5
    assert _rel(ex[1:], plain) > 0.05  # the window matters at this tau
    # the FE modal route agrees with its direct route under the window too
    fem = fe_frf_array(system, f[1:], 0.0, xr, n_elements=30, kind=kind, method="modal", exp_window_tau=TAU)
    fed = fe_frf_array(system, f[1:], 0.0, xr, n_elements=30, kind=kind, exp_window_tau=TAU)
    assert _rel(fem, fed) < 1e-7


@pytest.mark.parametrize("fdir, rdir", [("slope", "w"), ("u", "u")])
def test_exact_window_other_directions_non_self_adjoint(fdir, rdir):
    # unequal loss factors and 30 deg supports (non-self-adjoint), moment and axial inputs,
    # two inputs x two outputs; measured 4.8e-6 (slope/w), 3.9e-7 (u/u) with 150 elements
    system = paper_setup(20.0, 5.0, 0.1, theta_deg=30.0, x_supports=(0.05, L - 0.05), gamma2=0.2)
    f = np.linspace(0.0, 1200.0, 41)
    args = (system, f, [0.0, 0.4], [0.2, L])
    kw = {"force_dir": fdir, "response_dir": rdir, "kind": "mobility", "exp_window_tau": 0.1}
    ex = exact_frf_array(*args, **kw)
    fe = fe_frf_array(*args, n_elements=150, **kw)
    assert _rel(ex, fe) < 3e-5


@pytest.mark.parametrize("tau", [0.2, 0.02])
def test_pinned_pinned_closed_form(tau):
    # pinned-pinned flexure: H = sum_n phi_n(x_r) phi_n(x_f) / (omega_n^2 - omega_c^2),
    # phi_n = sqrt(2 / (mu L)) sin(n pi x / L), at omega_c = omega - i / tau; A = -omega_c^2 H
    beam = Beam.paper()
    system = ideal_setup("pinned-roller", beam=beam)
    xf, xr = 0.2, 0.55
    f = np.linspace(0.0, 2000.0, 201)
    wc = 2 * np.pi * f - 1j / tau
    n = np.arange(1, 4001)
    wn2 = (n * np.pi / beam.L) ** 4 * beam.EI / beam.mu
    phi = np.sqrt(2 / (beam.mu * beam.L)) * np.sin(n[None, :] * np.pi * np.array([[xr], [xf]]) / beam.L)
    H = (phi[0] * phi[1] / (wn2[None, :] - wc[:, None] ** 2)).sum(axis=1)
    h = exact_frf_array(system, f, xf, xr, kind="receptance", exp_window_tau=tau)[:, 0, 0]
    a = exact_frf_array(system, f, xf, xr, kind="accelerance", exp_window_tau=tau)[:, 0, 0]
    v = exact_frf_array(system, f, xf, xr, kind="mobility", exp_window_tau=tau)[:, 0, 0]
    # measured 3e-11 (the 4000-term sum's truncation)
    assert np.max(np.abs(h - H) / np.abs(H)) < 1e-8
    assert np.max(np.abs(a + wc**2 * H) / np.abs(wc**2 * H)) < 1e-8
    assert np.max(np.abs(v - 1j * wc * H) / np.abs(wc * H)) < 1e-8


def test_free_free_rigid_body_mass_line():
    # at f = 0 the windowed accelerance of a free-free beam is the rigid-body mass line
    # 1/m + (x_r - L/2)(x_f - L/2) / J (w) and 1/m (u), plus the flexible modes' static
    # share, (1/tau^2) / (omega_r^2 + 1/tau^2) of their flexibility: measured 1e-5 of the
    # line's scale (first free-free mode ~ 150 Hz)
    beam = Beam.paper()
    system = ideal_setup("free", beam=beam)
    m, J = beam.mass, beam.mass * beam.L**2 / 12
    xf = np.array([0.0, 0.3])
    xr = np.array([0.1, 0.7, L])
    aw = exact_frf_array(system, [0.0, 0.5], xf, xr, kind="accelerance", exp_window_tau=TAU)
    line = 1 / m + np.outer(xr - L / 2, xf - L / 2) / J
    scale = np.abs(line).max()
    assert np.abs(aw[0] - line).max() < 1e-4 * scale
    assert np.abs(aw[1] - line).max() < 1e-4 * scale
    au = exact_frf_array(system, [0.0], 0.0, [0.2, L], force_dir="u", response_dir="u", exp_window_tau=TAU)
    np.testing.assert_allclose(au[0, :, 0], 1 / m, rtol=1e-6)  # measured 1.3e-7: first axial mode ~ 2.8 kHz
    # receptance through the window is finite at f = 0: -line / omega_c^2 = line tau^2
    hw = exact_frf_array(system, [0.0], xf, xr, kind="receptance", exp_window_tau=TAU)
    assert np.abs(hw[0] - line * TAU**2).max() < 1e-4 * scale * TAU**2
    # without the window the f = 0 receptance of a free beam is unbounded (NaN by contract)
    assert np.all(np.isnan(exact_frf_array(system, [0.0], xf, xr, kind="receptance")))


def test_time_domain_windowing_of_the_impulse_response():
    """irfft of the exact FRF -> h(t) exp(-t/tau) -> rfft equals the direct evaluation.

    Grid: 20 s record (every mode below 1 kHz has decayed by e^-9 at its end,
    so wrap-around is negligible), 2.5 kHz bandwidth (receptance decays as
    omega^-3/2).  The remaining difference is physics, not numerics: a
    hysteretic loss factor (``k (1 + i gamma sign(omega))`` for a real
    impulse response) is not causal, ``h(t)`` has a small part at negative
    times that the one-sided window cannot see, while ``H(omega - i/tau)`` is
    the analytic continuation from positive frequencies.  The difference
    scales with gamma: measured on this beam 1.4 % (gamma 0.1), 0.33 %
    (0.03), 0.12 % (0.01); an SDOF with the same loss factors gives 1.2 %,
    0.25 %, 0.07 %.  Tolerance 0.6 % at gamma = 0.03.
    """
    system = paper_setup(20.0, 5.0, 0.03, x_supports=(0.05, L - 0.05))
    f_max, T = 2500.0, 20.0
    n = int(round(2 * f_max * T))
    fs = 2 * f_max
    fg = np.fft.rfftfreq(n, 1 / fs)
    H = exact_frf_array(system, fg, 0.0, 0.3, kind="receptance")[:, 0, 0]
    h = np.fft.irfft(H, n)
    t = np.arange(n) / fs
    Hw_td = np.fft.rfft(h * np.exp(-t / TAU))
    band = (fg >= 5.0) & (fg <= 1000.0)
    Hw = exact_frf_array(system, fg[band], 0.0, 0.3, kind="receptance", exp_window_tau=TAU)[:, 0, 0]
    err = _rel(Hw_td[band], Hw)
    assert err < 6e-3, err
    assert _rel(H[band], Hw) > 0.2  # unwindowed: far off


def test_matches_virtual_hammer_test_model():
    """Against :func:`ematk.simulate.model_frf` (pole terms shifted and truncated at the record end).

    Measured 0.008 .. 0.21 % per point (the residual is the record truncation
    ``exp(-T / tau)`` = e^-5 that ``model_frf`` keeps and the direct window
    neglects); unwindowed 10 .. 46 %.
    """
    from ematk import simulate

    setup = simulate.HammerTestSetup()
    system = setup.make_system()
    f = np.arange(5.0, 1001.0)
    ref = simulate.model_frf(setup, f, tau=TAU, mass_loaded=False).data
    for j, p in enumerate(setup.points):
        a = exact_frf_array(system, f, setup.x_force, p.x, response_dir=p.direction, exp_window_tau=TAU)[:, 0, 0]
        a0 = exact_frf_array(system, f, setup.x_force, p.x, response_dir=p.direction)[:, 0, 0]
        err_w, err_0 = _rel(a, ref[:, j, 0]), _rel(a0, ref[:, j, 0])
        assert err_w < 5e-3, (j, err_w)
        assert err_0 > 20 * err_w, (j, err_0, err_w)


def test_frf_objects_and_validation():
    system = paper_setup(20.0, 5.0, 0.1)
    f = np.array([10.0, 100.0])
    ex = exact_frf(system, f, 0.0, 0.3, exp_window_tau=0.5)
    fe = fe_frf(system, f, 0.0, 0.3, exp_window_tau=0.5)
    assert ex.metadata["window"] == {"type": "exponential", "exponential_tau_s": 0.5}
    assert fe.metadata["window"]["exponential_tau_s"] == 0.5
    assert "window" not in exact_frf(system, f, 0.0, 0.3).metadata
    np.testing.assert_array_equal(ex.data, exact_frf_array(system, f, 0.0, 0.3, exp_window_tau=0.5))
    for bad in (0.0, -1.0, np.inf, np.nan, "x"):
        with pytest.raises(DataError, match="exp_window_tau"):
            exact_frf_array(system, f, 0.0, 0.3, exp_window_tau=bad)
        with pytest.raises(DataError, match="exp_window_tau"):
            fe_frf_array(system, f, 0.0, 0.3, exp_window_tau=bad)
    # a long window tends to the plain FRF (away from resonances): error ~ 1/(omega tau)
    far = exact_frf_array(system, f, 0.0, 0.3, exp_window_tau=1e6)
    np.testing.assert_allclose(far, exact_frf_array(system, f, 0.0, 0.3), rtol=1e-5)
