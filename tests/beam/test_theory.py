"""BeamTheory options and the closed-form pinned-pinned Timoshenko frequencies."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from ematk.beam.system import Beam
from ematk.beam.theory import (
    BeamTheory,
    cowper_kappa_rectangle,
    euler,
    pinned_pinned_f_hz,
    pinned_pinned_omega,
    rotary_only,
    shear_only,
    timoshenko,
)
from ematk.errors import ModelError


def test_defaults_and_factories():
    t = timoshenko()
    assert t.name == "timoshenko" and t.shear and t.rotary_inertia
    assert t.nu == 0.3
    assert t.kappa == pytest.approx(10 * 1.3 / (12 + 11 * 0.3), rel=1e-15)
    assert t.kappa == pytest.approx(0.849673, abs=1e-6)
    assert cowper_kappa_rectangle(0.0) == pytest.approx(10 / 12)
    assert euler().is_euler and not t.is_euler
    assert shear_only().shear and not shear_only().rotary_inertia
    assert rotary_only().rotary_inertia and not rotary_only().shear
    assert BeamTheory().is_euler
    assert BeamTheory("timoshenko").is_euler  # both flags off: the Euler limit, allowed for studies
    assert t.G(206.8e9) == pytest.approx(206.8e9 / 2.6)
    assert BeamTheory.from_name("shear") == shear_only()
    assert timoshenko(kappa=0.5, nu=0.25).kappa == 0.5


def test_round_trip():
    for th in (euler(), timoshenko(), shear_only(kappa=0.7), rotary_only(nu=0.1)):
        assert BeamTheory.from_dict(th.to_dict()) == th


@pytest.mark.parametrize(
    "kwargs, pname",
    [
        (dict(name="timoshenko", shear=True, kappa=0.0), "kappa"),
        (dict(name="timoshenko", shear=True, kappa=-0.8), "kappa"),
        (dict(name="timoshenko", shear=True, kappa=np.nan), "kappa"),
        (dict(name="timoshenko", nu=0.5), "nu"),
        (dict(name="timoshenko", nu=-1.0), "nu"),
        (dict(name="timoshenko", nu=0.7), "nu"),
        (dict(name="reissner"), "name"),
        (dict(name="euler", shear=True), "euler"),
    ],
)
def test_validation_names_the_parameter(kwargs, pname):
    with pytest.raises(ModelError, match=pname):
        BeamTheory(**kwargs)
    with pytest.raises(ModelError, match="unknown beam theory"):
        BeamTheory.from_name("bernoulli")


def test_euler_limit(paper_beam):
    b = paper_beam
    n = np.arange(1, 21)
    ref = n**2 * np.pi**2 / b.L**2 * np.sqrt(b.EI / b.mu)
    np.testing.assert_allclose(pinned_pinned_omega(b, euler(), 20), ref, rtol=1e-13)
    # kappa G -> inf without rotary inertia
    np.testing.assert_allclose(pinned_pinned_omega(b, shear_only(kappa=1e12), 20), ref, rtol=1e-10)
    assert np.all(np.isnan(pinned_pinned_omega(b, shear_only(), 3, branch="upper")))


def test_closed_form_against_the_2x2_pencil(paper_beam):
    # independent: the pinned-pinned ansatz w = sin kx, psi = Psi cos kx gives (K(k) - omega^2 M) [W, Psi] = 0
    b = paper_beam
    th = timoshenko()
    kGA = th.kappa * th.G(b.E) * b.A
    both = pinned_pinned_omega(b, th, 12, branch="both")
    for n in range(1, 13):
        k = n * np.pi / b.L
        K = np.array([[kGA * k**2, -kGA * k], [-kGA * k, b.EI * k**2 + kGA]])
        M = np.diag([b.mu, b.rho * b.I])
        w = np.sqrt(np.sort(sla.eigh(K, M, eigvals_only=True)))
        np.testing.assert_allclose(both[n - 1], w, rtol=1e-11)
    # upper branch starts above the shear cut-off sqrt(kappa G A / (rho I))
    cutoff = np.sqrt(kGA / (b.rho * b.I))
    assert cutoff < both[0, 1] < 1.01 * cutoff
    # the single-effect variants: shear only and rotary only (Rayleigh)
    k = np.arange(1, 6) * np.pi / b.L
    shear = b.EI * k**4 / b.mu / (1 + b.EI * k**2 / kGA)
    np.testing.assert_allclose(pinned_pinned_omega(b, shear_only(), 5), np.sqrt(shear), rtol=1e-13)
    rayleigh = b.EI * k**4 / (b.mu + b.rho * b.I * k**2)
    np.testing.assert_allclose(pinned_pinned_omega(b, rotary_only(), 5), np.sqrt(rayleigh), rtol=1e-13)


def test_paper_beam_drops(paper_beam):
    """Pinned-pinned drops of the paper beam (L/h = 36), against issue 13's table on its supports.

    Measured: 0.129, 0.510, 1.135, 1.985, 3.040, 4.274, 5.661 % at 70.7 ... 3465 Hz (Euler).  The
    issue's table (on its inclined supports) at 874, 1433, 2139, 2988 Hz: 1.5, 2.5, 3.6, 4.9 %; the
    pinned-pinned drop interpolated to those frequencies: 1.60, 2.54, 3.69, 5.00 %.
    """
    fe = pinned_pinned_f_hz(paper_beam, euler(), 12)
    ft = pinned_pinned_f_hz(paper_beam, timoshenko(), 12)
    drop = 100 * (1 - ft / fe)
    np.testing.assert_allclose(drop[:7], [0.129, 0.510, 1.135, 1.985, 3.040, 4.274, 5.661], atol=2e-3)
    assert np.all(np.diff(drop) > 0)
    table = {874.0: 1.5, 1433.0: 2.5, 2139.0: 3.6, 2988.0: 4.9}
    for f, d in table.items():
        here = np.interp(np.log(f), np.log(fe), drop)
        assert here == pytest.approx(d, rel=0.1), f
    # shear deformation dominates rotary inertia: to first order in (k r)^2 the drops are in the
    # ratio E / (kappa G) = 2 (1 + nu) / kappa = 3.06
    ds = 1 - pinned_pinned_f_hz(paper_beam, shear_only(), 3) / fe[:3]
    dr = 1 - pinned_pinned_f_hz(paper_beam, rotary_only(), 3) / fe[:3]
    np.testing.assert_allclose(ds / dr, 2 * (1 + 0.3) / timoshenko().kappa, rtol=0.01)


def test_pinned_pinned_bad_input(paper_beam):
    with pytest.raises(ModelError, match="n_modes"):
        pinned_pinned_omega(paper_beam, euler(), 0)
    with pytest.raises(ModelError, match="branch"):
        pinned_pinned_omega(paper_beam, euler(), 2, branch="middle")
    assert pinned_pinned_f_hz(Beam.paper(), euler(), 1)[0] == pytest.approx(70.7, abs=0.05)
