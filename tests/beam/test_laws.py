"""Support laws: closed forms, causality (Kramers-Kronig, Cauchy), validation, registry, support matrices."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from ematk.beam.laws import (
    LAWS,
    BandsLaw,
    FractionalLaw,
    HystereticLaw,
    LawSupport,
    MaxwellLaw,
    ParamSpec,
    SupportLaw,
    ViscousLaw,
    as_law,
    eta_curve,
    fractional_eta_max,
    get_law,
    k_magnitude,
    kbar_curve,
    law_from_dict,
    law_setup,
    log_knots,
    natural_spline_basis,
    poles_inside,
    register_law,
    second_difference_penalty,
    singularity_distance,
    stiffness_levels,
    support_matrices,
    third_octave_centres,
    third_octave_edges,
)
from ematk.beam.system import Beam, Support, paper_setup
from ematk.errors import ModelError

FRAC = FractionalLaw(2.0e6, 4.0, 2.0e-4, 0.45)
FRAC_G = FractionalLaw(2.0e6, 4.0, 2.0e-4, 0.45, gamma0=0.05)
MAXW = MaxwellLaw(1.5e6, (4.0e5, 8.0e5, 2.0e5), (1.0e-2, 5.0e-4, 2.0e-5))
VISC = ViscousLaw(1.0e6, 120.0)
HYST = HystereticLaw(1.0e6, 0.1)
BANDS = BandsLaw.from_law(FRAC, log_knots(10.0, 1.0e4, 6))
ALL = [HYST, VISC, FRAC, FRAC_G, MAXW, BANDS]


# ---------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("law", [FRAC, FRAC_G, FractionalLaw(1e5, 50.0, 1e-3, 0.2)])
def test_fractional_low_and_high_frequency_limits(law):
    g = 1.0 + 1j * law.gamma0
    # (omega tau)^alpha = 1e-30 resp. 1e+30: the corrections (d - 1) (omega tau)^(+-alpha) are below rounding
    low = law.k(np.array([10.0 ** (-30 / law.alpha), 10.0 ** (-32 / law.alpha)]) / law.tau)
    high = law.k(np.array([10.0 ** (30 / law.alpha), 10.0 ** (32 / law.alpha)]) / law.tau)
    np.testing.assert_allclose(low, law.k0 * g, rtol=1e-14)
    np.testing.assert_allclose(high, law.k0 * law.d * g, rtol=1e-14)
    # and the approach: k / k0 - 1 ~ (d - 1) z at small z
    x = 1e-6
    dev = law.k(np.array([x ** (1 / law.alpha) / law.tau]))[0] / (law.k0 * g) - 1
    assert dev == pytest.approx((law.d - 1) * x * np.exp(0.5j * np.pi * law.alpha), rel=1e-4 * law.d)
    assert law.k(np.array([0.0]))[0] == pytest.approx(law.k0 * g, rel=1e-15)
    assert law.k_inf == pytest.approx(law.k0 * law.d)


@pytest.mark.parametrize(
    "d, alpha, gamma0", [(4.0, 0.45, 0.0), (4.0, 0.45, 0.05), (30.0, 0.7, 0.0), (1.5, 0.2, 0.1), (200.0, 0.9, 0.0)]
)
def test_fractional_eta_max_closed_form(d, alpha, gamma0):
    tau = 3.0e-4
    law = FractionalLaw(1.0e6, d, tau, alpha, gamma0)
    eta_max, omega_max = law.eta_max()
    res = minimize_scalar(lambda s: -law.loss_factor(np.exp(s)), bracket=(np.log(omega_max) - 1,
                                                                          np.log(omega_max) + 1),
                          tol=1e-12)
    assert -res.fun == pytest.approx(eta_max, rel=1e-10)
    assert np.exp(res.x) == pytest.approx(omega_max, rel=1e-4)  # a flat peak: location to 1e-4
    # the formula printed in the docstring, written out independently
    a = 0.5 * np.pi * alpha
    eta_f = (d - 1) * np.sin(a) / (2 * np.sqrt(d) + (d + 1) * np.cos(a))
    assert eta_max == pytest.approx((eta_f + gamma0) / (1 - gamma0 * eta_f), rel=1e-14)
    assert omega_max * tau == pytest.approx(d ** (-1 / (2 * alpha)), rel=1e-14)


def test_fractional_sample_eta_max_value():
    # the sample law of the report: k0 = 2 MN/m, d = 4, tau = 0.2 ms, alpha = 0.45
    eta_max, omega_max = FRAC.eta_max()
    # by hand: a = 0.45 pi / 2, eta = 3 sin a / (2 sqrt 4 + 5 cos a) = 0.24972; omega tau = 4^(-1/0.9)
    assert eta_max == pytest.approx(0.249723, abs=1e-6)
    assert omega_max / (2 * np.pi) == pytest.approx(170.543, abs=1e-3)


def test_fractional_alpha_to_one_is_standard_linear_solid():
    k0, d, tau = 1.0e6, 5.0, 1.0e-3
    frac = FractionalLaw(k0, d, tau, 1.0 - 1e-10)
    sls = MaxwellLaw(k0, (k0 * (d - 1.0),), (tau,))
    omega = np.concatenate([np.logspace(-1, 6, 50), 2 * np.pi * 300 * (1 + 0.05j) + np.zeros(1),
                            np.array([2 * np.pi * 500 - 20j])])
    # (i omega tau)^(1 - eps) = i omega tau (1 - eps Log(i omega tau)): deviation ~ eps |ln(omega tau)| d
    np.testing.assert_allclose(frac.k(omega), sls.k(omega), rtol=5e-8)
    assert not np.allclose(FractionalLaw(k0, d, tau, 0.9).k(omega), sls.k(omega), rtol=1e-3)


def test_fractional_d_equal_one_is_constant():
    law = FractionalLaw(1.0e6, 1.0, 1e-3, 0.5, gamma0=0.07)
    np.testing.assert_allclose(law.k(np.logspace(0, 6, 7)), 1.0e6 * (1 + 0.07j), rtol=1e-15)
    assert law.branch_cuts() == ()


def test_maxwell_limits_and_poles():
    assert MAXW.k(np.array([0.0]))[0] == pytest.approx(1.5e6)
    assert MAXW.k(np.array([1e14]))[0].real == pytest.approx(MAXW.k_inf, rel=1e-8)
    np.testing.assert_allclose(np.sort(MAXW.poles().imag), np.sort(1.0 / np.array(MAXW.tau_arms)))
    assert np.all(MAXW.poles().real == 0) and np.all(MAXW.poles().imag > 0)
    # |k| is unbounded at each pole
    for p in MAXW.poles():
        assert np.abs(MAXW.k(np.array([p * (1 + 1e-9)])))[0] > 1e12


def _kk_storage(law: SupportLaw, omega: float, k_inf: float) -> float:
    """Storage from the loss by Kramers-Kronig: k'(w) = k'(inf) - 2/pi int_0^inf (x k''(x) - w k''(w))/(x^2 - w^2) dx.

    Written for the e^{+i omega t} convention (k* analytic for Im omega < 0); the subtraction uses
    P int_0^inf dx / (x^2 - w^2) = 0; integrated in s = ln x.
    """
    loss_w = law.k(np.array([omega]))[0].imag

    def integrand(s: float) -> float:
        x = np.exp(s)
        loss_x = law.k(np.array([x]))[0].imag
        return (x * loss_x - omega * loss_w) / (x * x - omega * omega) * x

    s0 = np.log(omega)
    total = 0.0
    for lo, hi in ((s0 - 80, s0 - 3), (s0 - 3, s0), (s0, s0 + 3), (s0 + 3, s0 + 80)):
        val, _ = quad(integrand, lo, hi, limit=400, epsabs=0.0, epsrel=1e-12)
        total += val
    return k_inf - 2.0 / np.pi * total


@pytest.mark.parametrize("omega", [3.0, 2 * np.pi * 77.0, 2 * np.pi * 1433.0, 2 * np.pi * 2.0e4])
def test_maxwell_kramers_kronig(omega):
    kk = _kk_storage(MAXW, omega, MAXW.k_inf)
    assert kk == pytest.approx(MAXW.k(np.array([omega]))[0].real, rel=1e-9)


@pytest.mark.parametrize("omega", [2 * np.pi * 50.0, 2 * np.pi * 1000.0])
def test_fractional_kramers_kronig(omega):
    kk = _kk_storage(FRAC, omega, FRAC.k_inf)
    assert kk == pytest.approx(FRAC.k(np.array([omega]))[0].real, rel=1e-8)


def test_kramers_kronig_detects_a_non_causal_law():
    # the hysteretic loss (constant) does not belong to a bounded causal storage: the truncated
    # KK integral depends on the truncation, far from the constant storage
    @dataclass(frozen=True)
    class SignHysteretic(HystereticLaw):
        name: ClassVar[str] = "sign-hysteretic-test"

        def k(self, omega):
            w = np.asarray(omega, complex)
            return self.k0 * (1 + 1j * self.gamma * np.sign(w.real))

    law = SignHysteretic(1.0e6, 0.1)
    assert abs(_kk_storage(law, 100.0, 1.0e6) - 1.0e6) > 1e4


def _circle_mean(law: SupportLaw, centre: complex, radius: float, n: int = 128, power: int = 0) -> complex:
    theta = 2 * np.pi * np.arange(n) / n
    z = centre + radius * np.exp(1j * theta)
    # Cauchy: f(c) = mean f(z); f'(c) = mean f(z) e^{-i theta} / r
    return complex(np.mean(law.k(z) * np.exp(-1j * power * theta)) / radius**power)


@pytest.mark.parametrize("law", [FRAC, FRAC_G, MAXW, VISC, HYST])
@pytest.mark.parametrize("centre", [2 * np.pi * 300 - 1j / 0.05, 2 * np.pi * 300 * (1 + 0.05j), 2 * np.pi * 3000 + 40j])
def test_analytic_laws_satisfy_cauchy_integral(law, centre):
    dist = singularity_distance(law, centre)
    radius = 0.5 * min(float(dist), abs(centre))
    k_c = law.k(np.array([centre]))[0]
    assert _circle_mean(law, centre, radius) == pytest.approx(k_c, rel=1e-11)
    dk = law.dk_domega(np.array([centre]))[0]
    scale = abs(k_c) / radius
    assert abs(_circle_mean(law, centre, radius, power=1) - dk) <= 1e-9 * scale
    # and along the Taylor expansion in two directions (Cauchy-Riemann)
    for h in (1e-3 * radius, 1e-3j * radius):
        fd = (law.k(np.array([centre + h]))[0] - law.k(np.array([centre - h]))[0]) / (2 * h)
        assert abs(fd - dk) <= 1e-6 * scale


def test_cauchy_integral_sees_the_maxwell_poles():
    # a circle around a pole: the mean of k(z) (z - c)/(z - c) ... use the residue theorem on k itself
    pole = MAXW.poles()[1]
    k_j = MAXW.k_arms[1]
    centre = pole + 30.0
    radius = 60.0  # encloses the pole i/tau_2 only
    assert singularity_distance(MAXW, centre) == pytest.approx(30.0)
    # (1 / 2 pi i) oint k(z) dz = residue = k_j * i / tau_j ... written as mean of k(z) (z - c)
    n = 256
    theta = 2 * np.pi * np.arange(n) / n
    z = centre + radius * np.exp(1j * theta)
    contour = np.mean(MAXW.k(z) * (z - centre))
    assert contour == pytest.approx(k_j * 1j / MAXW.tau_arms[1], rel=1e-10)


def test_bands_law_is_not_analytic():
    centre = 2 * np.pi * 300 * (1 + 0.05j)
    radius = 0.3 * abs(centre)
    k_c = BANDS.k(np.array([centre]))[0]
    assert abs(_circle_mean(BANDS, centre, radius) - k_c) > 1e-3 * abs(k_c)
    assert not BANDS.analytic and not BANDS.causal
    # frozen-frequency continuation: k(omega) = k(Re omega)
    np.testing.assert_allclose(BANDS.k(np.array([centre, 600.0 - 50j])),
                               BANDS.k(np.array([centre.real, 600.0])), rtol=1e-15)


@pytest.mark.parametrize("law", [VISC, FRAC, MAXW, BANDS])
def test_reflection_symmetry(law):
    omega = np.array([10.0, 2 * np.pi * 500 * (1 + 0.02j), 2 * np.pi * 2000 - 30j])
    np.testing.assert_allclose(law.k(-np.conj(omega)), np.conj(law.k(omega)), rtol=1e-13)


def test_hysteretic_has_no_reflection_symmetry():
    # documented: k0 (1 + i gamma) at every omega, also negative ones (not a real causal kernel);
    # the fractional law times (1 + i gamma0) inherits this
    assert HYST.k(np.array([-100.0]))[0] != np.conj(HYST.k(np.array([100.0]))[0])
    assert not HYST.causal
    w = np.array([2 * np.pi * 500.0])
    assert abs(FRAC_G.k(-w)[0] - np.conj(FRAC_G.k(w)[0])) > 1e-2 * abs(FRAC_G.k(w)[0])
    assert FRAC.causal and not FRAC_G.causal


def test_fractional_branch_cut_on_positive_imaginary_axis():
    cut = FRAC.branch_cuts()
    assert len(cut) == 1 and cut[0].start == 0 and cut[0].end.imag == np.inf
    eps = 1e-9
    for y in (100.0, 1.0e4):
        left, right = FRAC.k(np.array([-eps + 1j * y, eps + 1j * y]))
        assert abs(left - right) > 1e-3 * abs(left)  # a jump across omega = i y, y > 0
        below_l, below_r = FRAC.k(np.array([-eps - 1j * y, eps - 1j * y]))
        assert abs(below_l - below_r) < 1e-9 * abs(below_l)  # continuous across the negative imaginary axis
    assert singularity_distance(FRAC, 3.0 + 4.0j) == pytest.approx(3.0)
    assert singularity_distance(FRAC, 3.0 - 4.0j) == pytest.approx(5.0)
    assert singularity_distance(HYST, 3.0 + 4.0j) == np.inf


def test_vectorised_shapes_and_complex_input():
    omega = np.linspace(1.0, 1e4, 12).reshape(3, 4) - 5j
    for law in ALL:
        out = law.k(omega)
        assert out.shape == (3, 4) and np.iscomplexobj(out)
        assert law.dk_domega(omega).shape == (3, 4)


def test_viscous_and_hysteretic_values():
    w = np.array([0.0, 100.0, 1000.0 - 10j])
    np.testing.assert_allclose(VISC.k(w), 1.0e6 + 1j * 120.0 * w, rtol=1e-15)
    np.testing.assert_allclose(HYST.k(w), 1.0e6 * (1 + 0.1j), rtol=1e-15)
    np.testing.assert_allclose(VISC.loss_factor(np.array([100.0])), 120.0 * 100.0 / 1.0e6)


# ---------------------------------------------------------------------------
# bands
# ---------------------------------------------------------------------------
def test_bands_interpolates_knots_and_holds_ends():
    f = np.array(BANDS.f_knots)
    kk = BANDS.k(2 * np.pi * f)
    np.testing.assert_allclose(kk.real, BANDS.k_knots, rtol=1e-13)
    np.testing.assert_allclose(kk.imag / kk.real, BANDS.eta_knots, rtol=1e-12)
    below = BANDS.k(2 * np.pi * np.array([1.0, 5.0]))
    np.testing.assert_allclose(below, BANDS.k(2 * np.pi * np.array([f[0]]))[0], rtol=1e-14)
    # between knots: a smooth law sampled at 6 knots/decade is followed closely
    fm = np.logspace(1.05, 3.95, 40)
    np.testing.assert_allclose(BANDS.k(2 * np.pi * fm).real, FRAC.k(2 * np.pi * fm).real, rtol=2e-3)
    np.testing.assert_allclose(eta_curve(BANDS, fm), eta_curve(FRAC, fm), atol=2e-3)


def test_natural_spline_basis_properties():
    xk = np.log10([10.0, 25.0, 60.0, 200.0, 1000.0, 4000.0])
    x = np.linspace(xk[0], xk[-1], 57)
    B = natural_spline_basis(xk, x)
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-13)  # constants reproduced
    np.testing.assert_allclose(B @ (3 * xk - 2), 3 * x - 2, atol=1e-12)  # linear functions reproduced
    np.testing.assert_allclose(natural_spline_basis(xk, xk), np.eye(xk.size), atol=1e-13)
    # natural end condition: zero second derivative at the ends (finite differences)
    h = 1e-4
    for end, sgn in ((xk[0], 1), (xk[-1], -1)):
        pts = end + sgn * np.array([0.0, h, 2 * h])
        b = natural_spline_basis(xk, pts)
        second = (b[0] - 2 * b[1] + b[2]) / h**2
        assert np.abs(second).max() < 1e-2 * np.abs(natural_spline_basis(xk, xk[2:3])).max() / h


def test_second_difference_penalty():
    x = np.array([0.0, 0.3, 0.5, 1.1, 1.2, 2.0])
    D = second_difference_penalty(x)
    assert D.shape == (4, 6)
    np.testing.assert_allclose(D @ (2 * x + 1), 0.0, atol=1e-12)
    np.testing.assert_allclose(D @ (x**2), 2.0, rtol=1e-12)  # second divided difference of x^2
    np.testing.assert_allclose(second_difference_penalty([0, 1, 2, 3]) @ [1, 0, 0, 0], [1, 0])
    assert BANDS.penalty().shape == (len(BANDS.f_knots) - 2, len(BANDS.f_knots))


def test_log_knots():
    f = log_knots(10.0, 1.0e4, 3)
    assert f[0] == pytest.approx(10.0) and f[-1] == pytest.approx(1.0e4) and f.size == 10
    np.testing.assert_allclose(np.diff(np.log10(f)), 1 / 3)


# ---------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "cls, kwargs, pname",
    [
        (HystereticLaw, dict(k0=-1.0, gamma=0.1), "k0"),
        (HystereticLaw, dict(k0=1.0, gamma=-0.01), "gamma"),
        (HystereticLaw, dict(k0=np.inf, gamma=0.1), "k0"),
        (HystereticLaw, dict(k0=np.nan, gamma=0.1), "k0"),
        (ViscousLaw, dict(k0=1.0, c=-2.0), "c"),
        (ViscousLaw, dict(k0=-1.0, c=2.0), "k0"),
        (FractionalLaw, dict(k0=1.0, d=0.5, tau=1e-3, alpha=0.5), "d"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=0.0, alpha=0.5), "tau"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=-1e-3, alpha=0.5), "tau"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=1e-3, alpha=0.0), "alpha"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=1e-3, alpha=1.0), "alpha"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=1e-3, alpha=1.3), "alpha"),
        (FractionalLaw, dict(k0=-5.0, d=2.0, tau=1e-3, alpha=0.5), "k0"),
        (FractionalLaw, dict(k0=1.0, d=2.0, tau=1e-3, alpha=0.5, gamma0=-0.1), "gamma0"),
        (FractionalLaw, dict(k0=1.0, d=np.nan, tau=1e-3, alpha=0.5), "d"),
        (MaxwellLaw, dict(k0=1.0, k_arms=(1.0, 2.0), tau_arms=(1e-3, -1e-4)), r"tau_arms\[1\]"),
        (MaxwellLaw, dict(k0=1.0, k_arms=(-1.0,), tau_arms=(1e-3,)), r"k_arms\[0\]"),
        (MaxwellLaw, dict(k0=1.0, k_arms=(1.0, 2.0), tau_arms=(1e-3,)), "tau_arms"),
        (BandsLaw, dict(f_knots=(10, 100), k_knots=(1.0, 0.0), eta_knots=(0.1, 0.1)), r"k_knots\[1\]"),
        (BandsLaw, dict(f_knots=(10, 100), k_knots=(1.0, 2.0), eta_knots=(0.1, -0.1)), r"eta_knots\[1\]"),
        (BandsLaw, dict(f_knots=(100, 10), k_knots=(1.0, 2.0), eta_knots=(0.1, 0.1)), "f_knots"),
        (BandsLaw, dict(f_knots=(10,), k_knots=(1.0,), eta_knots=(0.1,)), "f_knots"),
        (BandsLaw, dict(f_knots=(10, 100), k_knots=(1.0,), eta_knots=(0.1, 0.1)), "k_knots"),
    ],
)
def test_validation_names_the_parameter(cls, kwargs, pname):
    with pytest.raises(ModelError, match=rf"\b{pname}"):
        cls(**kwargs)


# ---------------------------------------------------------------------------
# serialisation, vectors, registry
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("law", ALL)
def test_dict_round_trip(law):
    d = law.to_dict()
    back = law_from_dict(json.loads(json.dumps(d)))
    assert back == law and type(back) is type(law)
    np.testing.assert_array_equal(back.k(np.array([123.0, 4e3 - 2j])), law.k(np.array([123.0, 4e3 - 2j])))


@pytest.mark.parametrize("law", ALL)
def test_vector_round_trip_and_bounds(law):
    vec = law.to_vector()
    assert law.with_vector(vec) == law
    lo, hi, lg = law.bounds()
    assert lo.shape == hi.shape == lg.shape == vec.shape == (len(law.vector_names()),)
    assert np.all(vec >= lo) and np.all(vec <= hi)
    with pytest.raises(ModelError):
        law.with_vector(np.append(vec, 1.0))


def test_vector_names_and_fixed_knots():
    assert MAXW.vector_names() == ["k0", "k_arms[0]", "k_arms[1]", "k_arms[2]", "tau_arms[0]", "tau_arms[1]",
                                   "tau_arms[2]"]
    n = len(BANDS.f_knots)
    assert BANDS.to_vector().size == 2 * n  # knot frequencies are fixed
    lo, hi, lg = FRAC.bounds()
    assert FRAC.vector_names() == ["k0", "d", "tau", "alpha", "gamma0"]
    assert list(lg) == [True, True, True, False, False]
    assert lo[1] == 1.0 and hi[3] == 1.0
    with pytest.raises(ModelError, match="alpha"):
        FRAC.with_vector([1e6, 2.0, 1e-3, 1.2, 0.0])


def test_registry():
    assert set(LAWS) >= {"hysteretic", "viscous", "fractional", "maxwell", "bands"}
    assert get_law("fractional") is FractionalLaw
    with pytest.raises(ModelError, match="unknown support law 'nope'"):
        get_law("nope")
    with pytest.raises(ModelError, match="law"):
        law_from_dict({"k0": 1.0})
    with pytest.raises(ModelError, match="unknown parameter"):
        law_from_dict({"law": "hysteretic", "k0": 1.0, "c": 3.0})

    @dataclass(frozen=True)
    class CubicTestLaw(SupportLaw):
        k0: float
        b: float = 0.0
        name: ClassVar[str] = "cubic-test"
        params: ClassVar[tuple[ParamSpec, ...]] = (ParamSpec("k0", "N/m"), ParamSpec("b", "N s^3/m"))

        def k(self, omega):
            return self.k0 + self.b * np.asarray(omega, complex) ** 3

        def dk_domega(self, omega):
            return 3 * self.b * np.asarray(omega, complex) ** 2

    try:
        register_law(CubicTestLaw)
        law = law_from_dict({"law": "cubic-test", "k0": 2.0, "b": 1e-9})
        assert law.k(np.array([10.0]))[0] == pytest.approx(2.0 + 1e-6)
        with pytest.raises(ModelError, match="parameter b"):
            CubicTestLaw(1.0, -1.0)
        with pytest.raises(ModelError, match="already registered"):

            @dataclass(frozen=True)
            class Other(CubicTestLaw):
                pass

            register_law(Other)
    finally:
        LAWS.pop("cubic-test", None)
    with pytest.raises(ModelError):
        register_law(int)  # type: ignore[arg-type]


def test_as_law():
    law = as_law(1.0e6 * (1 + 0.1j))
    assert isinstance(law, HystereticLaw) and law.gamma == pytest.approx(0.1)
    assert as_law(FRAC.to_dict()) == FRAC
    assert as_law(MAXW) is MAXW


# ---------------------------------------------------------------------------
# user-facing curves
# ---------------------------------------------------------------------------
def test_kbar_and_eta_curves(paper_beam):
    law = HystereticLaw.from_kbar(34.0, 0.1, paper_beam)
    f = np.array([10.0, 100.0, 3000.0])
    np.testing.assert_allclose(kbar_curve(law, f, paper_beam), 34.0, rtol=1e-14)
    np.testing.assert_allclose(eta_curve(law, f), 0.1, rtol=1e-14)
    np.testing.assert_allclose(k_magnitude(law, f), 34.0 * paper_beam.EI / paper_beam.L**3 * np.sqrt(1.01))
    kb = kbar_curve(FRAC, f, paper_beam)
    np.testing.assert_allclose(kb, FRAC.k(2 * np.pi * f).real * paper_beam.L**3 / paper_beam.EI)


def test_third_octave_centres_and_edges():
    c = third_octave_centres(19.0, 20000.0)  # the exact 20 Hz band centre is 19.95 Hz
    assert c.size == 31
    nominal = [20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000]
    np.testing.assert_allclose(c[: len(nominal)], nominal, rtol=0.03)  # nominal labels are rounded
    assert 1000.0 in c
    np.testing.assert_allclose(c[1:] / c[:-1], 10 ** 0.1, rtol=1e-14)
    lo, hi = third_octave_edges(c)
    np.testing.assert_allclose(np.sqrt(lo * hi), c, rtol=1e-14)
    np.testing.assert_allclose(hi[:-1], lo[1:], rtol=1e-14)  # contiguous bands
    np.testing.assert_allclose(hi / lo, 10 ** 0.1, rtol=1e-14)


def test_stiffness_levels():
    c, lvl = stiffness_levels(HYST, 50.0, 5000.0)
    np.testing.assert_allclose(lvl, 20 * np.log10(1.0e6 * np.sqrt(1.01)), rtol=1e-13)
    c2, lvl2 = stiffness_levels(HYST, 50.0, 5000.0, average="centre")
    np.testing.assert_allclose(lvl2, lvl, rtol=1e-13)
    # viscous: <|k|^2> = k0^2 + c^2 <omega^2> over the band (exact integral; midpoint rule error ~1e-5)
    c, lvl = stiffness_levels(VISC, 100.0, 10000.0, n_per_band=64)
    lo, hi = third_octave_edges(c)
    mean_w2 = (2 * np.pi) ** 2 * (hi**3 - lo**3) / (3 * (hi - lo))
    np.testing.assert_allclose(lvl, 10 * np.log10(VISC.k0**2 + VISC.c**2 * mean_w2), atol=1e-4)
    with pytest.raises(ModelError, match="average"):
        stiffness_levels(HYST, 50.0, 5000.0, average="mean")


# ---------------------------------------------------------------------------
# support matrices
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("kbar, R, gamma, theta", [(34.0, 7.2, 0.1, 45.0), (500.0, 0.3, 0.02, 30.0),
                                                     (2.0, 1.0, 0.0, 90.0), (80.0, 12.0, 0.25, 0.0)])
def test_support_matrices_equal_paper_setup(paper_beam, kbar, R, gamma, theta):
    system = paper_setup(kbar, R, gamma, theta_deg=theta)
    law = HystereticLaw.from_kbar(kbar, gamma, paper_beam)
    beam, (s1, s2) = law_setup(law, R, theta)
    omega = np.array([0.0, 2 * np.pi * 77.0, 2 * np.pi * 2988.0 * (1 + 0.02j), 2 * np.pi * 100 - 1j / 0.1])
    for ls, ref in zip((s1, s2), system.supports):
        m = ls.matrix(omega)
        assert m.shape == (4, 3, 3)
        scale = np.abs(ref.K).max()
        np.testing.assert_allclose(m, np.broadcast_to(ref.K, m.shape), rtol=1e-15, atol=1e-15 * scale)
        np.testing.assert_allclose(ls.at(1000.0).K, ref.K, rtol=1e-15, atol=1e-15 * scale)
        assert ls.x == ref.x and ls.is_constant
    # Support.inclined directly, and the longitudinal law in place of R
    ref = Support.inclined(kbar, R, theta, gamma, paper_beam, 0.0)
    m = support_matrices(omega, law, theta, longitudinal=HystereticLaw(R * law.k0, gamma))
    np.testing.assert_allclose(m, np.broadcast_to(ref.K, m.shape), rtol=1e-13, atol=1e-13 * np.abs(ref.K).max())


def test_support_matrices_principal_axes():
    # the (u, w) block has eigenvalues k_l, k_t along e_l, e_t; rotation law on [2, 2]
    omega = np.array([2 * np.pi * 150.0, 2 * np.pi * 900.0])
    theta = 35.0
    rot = HystereticLaw(5.0e3, 0.2)
    m = support_matrices(omega, FRAC, theta, longitudinal=MAXW, rotational=rot)
    th = np.deg2rad(theta)
    el = np.array([np.cos(th), np.sin(th)])
    et = np.array([-np.sin(th), np.cos(th)])
    for i, w in enumerate(omega):
        blk = m[i, :2, :2]
        np.testing.assert_allclose(blk @ el, MAXW.k(np.array([w]))[0] * el, rtol=1e-13, atol=1e-6)
        np.testing.assert_allclose(blk @ et, FRAC.k(np.array([w]))[0] * et, rtol=1e-13, atol=1e-6)
        assert m[i, 2, 2] == pytest.approx(rot.k(np.array([w]))[0])
        np.testing.assert_array_equal(m[i, 2, :2], 0.0)
        np.testing.assert_allclose(blk, blk.T, rtol=1e-15)
    assert support_matrices(100.0, FRAC).shape == (3, 3)


def test_law_support_round_trip_and_singularities():
    _, (s1, s2) = law_setup(FRAC, longitudinal=MAXW, theta_deg=40.0)
    assert not s1.is_constant
    back = LawSupport.from_dict(json.loads(json.dumps(s2.to_dict())))
    assert back == s2
    np.testing.assert_allclose(back.matrix(np.array([700.0])), s2.matrix(np.array([700.0])))
    assert len(s1.branch_cuts()) == 1 and s1.poles().size == 3
    with pytest.raises(ModelError, match="parameter R"):
        LawSupport(0.0, HYST, R=-1.0)
    with pytest.raises(ModelError, match="parameter R"):
        support_matrices(1.0, HYST, R=np.nan)


def test_law_setup_default_beam_is_paper():
    beam, (s1, s2) = law_setup(HYST)
    assert beam == Beam.paper() and s2.x == beam.L and s1.theta_deg == -s2.theta_deg


def test_fractional_eta_max_function_infinite_when_gamma0_product_exceeds_one():
    eta, _ = fractional_eta_max(1e6, 0.99, 1.0, gamma0=5.0)
    assert eta == np.inf


def test_maxwell_state_augmentation_condenses_to_k():
    K, C = MAXW.augmented()
    omega = np.array([3.0, 2 * np.pi * 300.0, 2 * np.pi * 3000.0 * (1 + 0.03j), 500.0 - 40j])
    for w in omega:
        Z = K + 1j * w * C
        condensed = Z[0, 0] - Z[0, 1:] @ np.linalg.solve(Z[1:, 1:], Z[1:, 0])
        assert condensed == pytest.approx(MAXW.k(np.array([w]))[0], rel=1e-12)
    np.testing.assert_allclose(K, K.T)
    assert np.all(np.linalg.eigvalsh(C) >= 0)


def test_maxwell_fit_of_a_fractional_law():
    fit = MaxwellLaw.fit(FRAC, 10.0, 5000.0, arms_per_decade=3)
    f = np.logspace(1, np.log10(5000.0), 200)
    rel = np.abs(fit.k(2 * np.pi * f) / FRAC.k(2 * np.pi * f) - 1)
    assert rel.max() < 1e-4  # measured 1.5e-6 with 16 arms
    assert np.all(fit.poles().imag > 0)


def test_poles_inside():
    box = np.array([-10.0, 1e3, 1e3 + 3e3j, -10 + 3e3j])  # Re in (-10, 1000), Im in (0, 3000)
    np.testing.assert_allclose(np.sort_complex(poles_inside(MAXW, box)), [100j, 2000j])
    right = np.array([10.0, 1e3, 1e3 + 3e3j, 10 + 3e3j])  # a contour at Re >= 10 encloses none
    assert poles_inside(MAXW, right).size == 0
    assert poles_inside(FRAC, box).size == 0


def test_support_matrix_derivative():
    _, (s1, _) = law_setup(FRAC, longitudinal=MAXW, theta_deg=30.0)
    s1 = LawSupport(s1.x, FRAC, 30.0, 1.0, MAXW, ViscousLaw(2.0e3, 0.5))
    w0 = np.array([2 * np.pi * 400.0 * (1 + 0.04j), 2 * np.pi * 90.0 - 15j])
    h = 1e-3
    fd = (s1.matrix(w0 + h) - s1.matrix(w0 - h)) / (2 * h)
    d = s1.dmatrix(w0)
    assert d.shape == (2, 3, 3)
    np.testing.assert_allclose(d, fd, rtol=1e-6, atol=1e-8 * np.abs(d).max())
    np.testing.assert_array_equal(LawSupport(0.0, HYST).dmatrix(np.array([5.0])), 0.0)


def test_non_numeric_parameters_raise_model_error():
    with pytest.raises(ModelError, match="tau_arms"):
        MaxwellLaw(1.0, (1.0,), ("soon",))
    with pytest.raises(ModelError, match="k_knots"):
        BandsLaw((10.0, 100.0), [[1.0, 2.0]], (0.1, 0.1))
    with pytest.raises(ModelError, match="gamma"):
        HystereticLaw(1.0, "lots")
