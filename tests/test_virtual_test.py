"""The independent virtual test: the continuous-beam solver against ematk's own models, and its transients.

References: ematk's exact Euler solver (same physics in the Euler limit, a different method),
the Timoshenko FE model (a discretisation converging as h^2 to the continuous beam), the
Sherman-Morrison mass formula against a mass in the matrix, reciprocity, and the time chain
against itself with another simulation period and against the windowed model FRF.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk import acquire as A
from ematk import simulate as S
from ematk.beam import Beam, BeamSystem, exact_frf_array, exact_modes, law_setup, paper_setup
from ematk.beam.fe import fe_frf_array
from ematk.beam.laws import FractionalLaw, HystereticLaw
from ematk.beam.theory import euler, timoshenko
from ematk.errors import DataError
from ematk.virtual_beam import ContinuousBeam, PointMass, PointSupport, inclined_support_matrix

BEAM = Beam.paper()
PTS = [0.0, 0.1, 0.35, 0.6, BEAM.L]
DIRS = ["w", "w", "w", "w", "u"]
LAW = FractionalLaw(6.4e5, 3.0, 6.0e-5, 0.45)


def _supports(law, xs, theta=45.0, R=5.0):
    return [PointSupport(xs[0], inclined_support_matrix(law, theta, R)),
            PointSupport(xs[1], inclined_support_matrix(law, -theta, R))]


def test_euler_limit_equals_the_exact_solver():
    """Euler beam, hysteretic mounts: every channel equals ematk.beam.exact_frf_array to 1e-10 (real and windowed omega)."""
    xs = (0.05, BEAM.L - 0.05)
    law = HystereticLaw.from_kbar(45.0, 0.12, BEAM)
    cb = ContinuousBeam(BEAM, euler(), _supports(law, xs, R=7.0), (), PTS)
    f = np.linspace(3.0, 3600.0, 300)
    system = paper_setup(45.0, 7.0, 0.12, 45.0, x_supports=xs, beam=BEAM)
    for tau in (None, 0.2):
        w = 2 * np.pi * f - (0.0 if tau is None else 1j / tau)
        got = cb.receptance(w, 0.0, "w", PTS, DIRS)[:, :, 0]
        ref = np.stack([exact_frf_array(system, f, 0.0, [x], "w", d, kind="receptance", exp_window_tau=tau)[:, 0, 0]
                        for x, d in zip(PTS, DIRS)], axis=1)
        assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-10
    # and the eigenvalues equal exact_modes' to 1e-10 (the Newton tolerance)
    modes = exact_modes(system, f_max=2000.0)
    lam = np.sqrt(np.asarray(modes.lambda2, complex))
    lam = lam[np.abs(lam) > 0]
    got = cb.eigenvalues(lam * (1 + 2e-3))
    np.testing.assert_allclose(got, lam, rtol=1e-10)


def test_support_matrix_equals_law_support_and_reciprocity_and_mass_formula():
    xs = (0.0516, BEAM.L - 0.05 + 0.0012)
    _, sups = law_setup(LAW, 5.0, 45.0, BEAM, xs)
    w = 2 * np.pi * np.array([10.0, 500.0, 3000.0]) - 3j
    for mine, ref in zip(_supports(LAW, xs), sups):
        np.testing.assert_allclose(mine.matrix(w), ref.matrix(w), rtol=1e-14, atol=0)
    cb = ContinuousBeam(BEAM, timoshenko(), _supports(LAW, xs), (), PTS)
    w = 2 * np.pi * np.linspace(5.0, 3600.0, 300) - 5j
    H = cb.receptance(w, PTS, DIRS, PTS, DIRS)
    assert np.max(np.abs(H - np.swapaxes(H, 1, 2))) < 1e-12 * np.max(np.abs(H))
    # a 4 g point mass in the matrix equals A_j0 / (1 + m A_jj) from the bare beam (the simulator's formula)
    m = 0.004
    cbm = ContinuousBeam(BEAM, timoshenko(), _supports(LAW, xs), [PointMass(0.35, 0.0, m)], PTS)
    acc = -(w**2)[:, None, None] * H
    loaded = -(w**2) * cbm.receptance(w, 0.0, "w", 0.35, "w")[:, 0, 0]
    formula = acc[:, 2, 0] / (1 + m * acc[:, 2, 2])
    assert np.max(np.abs(loaded - formula) / np.abs(formula)) < 1e-10
    # the mass matters: 0.35 m without it differs by far more
    assert np.max(np.abs(acc[:, 2, 0] - formula) / np.abs(formula)) > 1e-3


def test_timoshenko_fe_converges_to_the_continuous_beam_as_h_squared():
    """FE with 30/60 elements: the error drops about 4x, and Richardson's extrapolation is 4x closer still."""
    xs = (0.0516, BEAM.L - 0.05 + 0.0012)
    _, sups = law_setup(LAW, 5.0, 45.0, BEAM, xs)
    system = BeamSystem(BEAM, list(sups), theory=timoshenko())
    f = np.geomspace(20.0, 3500.0, 16)
    w = 2 * np.pi * f - 1j / 0.2
    ref = ContinuousBeam(BEAM, timoshenko(), _supports(LAW, xs), (), PTS[:4]).receptance(w, 0.0, "w", PTS[:4], "w")
    fe = {n: fe_frf_array(system, f, 0.0, PTS[:4], n_elements=n, kind="receptance", exp_window_tau=0.2)
          for n in (30, 60)}
    err = {n: np.median(np.abs(h - ref) / np.abs(ref)) for n, h in fe.items()}
    assert 2.8 < err[30] / err[60] < 5.5, err
    rich = (4 * fe[60] - fe[30]) / 3
    assert np.median(np.abs(rich - ref) / np.abs(ref)) < 0.25 * err[60]
    # the Timoshenko effect itself is far larger than the 60-element error (Euler is another structure)
    eul = ContinuousBeam(BEAM, euler(), _supports(LAW, xs), (), PTS[:4]).receptance(w, 0.0, "w", PTS[:4], "w")
    assert np.median(np.abs(eul - ref) / np.abs(ref)) > 20 * err[60]


SMALL = S.measurement_setup(points=(S.MeasurementPoint(3, 0.1, "w"),), n_samples=4000, n_impacts=3,
                            double_hits=0, overloads=0, force_noise=0.0, response_noise=0.0)


def test_continuous_transient_is_independent_of_the_simulation_period():
    assert SMALL.resolved_engine == "continuous"
    d4 = S.simulate_hammer_test(SMALL.with_changes(adc_bits=0), seed=5)  # no quantisation: the raw transient
    d6 = S.simulate_hammer_test(SMALL.with_changes(adc_bits=0, pad=6), seed=5)
    x4, x6 = d4.runs[0].response, d6.runs[0].response
    assert np.max(np.abs(x4 - x6)) < 1e-6 * np.max(np.abs(x4))  # measured 2e-7
    assert d4.split_poles_hz.size == 0


def test_continuous_windowed_records_reproduce_the_model_frf():
    d = S.simulate_hammer_test(SMALL, seed=1)
    run = d.runs[0]
    r = A.estimate_frf(run.force, run.response, SMALL.fs, pre_trigger=SMALL.pre_trigger, tau=0.1, f_max=3500)
    f = r.frf.f[1:]
    model = S.model_frf(SMALL, f, tau=0.1).data[:, 0, 0]
    h = r.h1[1:, 0, 0]
    err = np.abs(h - model) / np.abs(model)
    assert np.median(err[f > 20]) < 3e-3, np.median(err[f > 20])
    assert np.percentile(err[f > 20], 90) < 2e-2
    # the paper's model of the same test (Euler, hysteretic at the declared positions) is far off
    paper = S.model_frf(S.HammerTestSetup(points=SMALL.points, n_samples=4000), f, tau=0.1).data[:, 0, 0]
    assert np.median(np.abs(h - paper)[f > 20] / np.abs(paper)[f > 20]) > 10 * np.median(err[f > 20])


def test_setup_validation_and_round_trip():
    assert S.HammerTestSetup().resolved_engine == "exact"
    assert S.HammerTestSetup.from_dict(SMALL.to_dict()) == SMALL
    with pytest.raises(DataError, match="engine 'exact'"):
        S.HammerTestSetup(theory="timoshenko", engine="exact")
    with pytest.raises(DataError, match="support_offsets"):
        S.HammerTestSetup(support_offsets=(0.06, 0.0))
    with pytest.raises(DataError, match="support_law"):
        S.HammerTestSetup(support_law={"law": "fractional", "k0": 1e5, "d": 0.5, "tau": 1e-4, "alpha": 0.5})
    assert S.measurement_setup().x_supports() == pytest.approx((0.0516, BEAM.L - 0.05 + 0.0012), abs=1e-15)


@pytest.mark.slow
def test_virtual_fig4_frf_own_model_case_matches_the_exact_engine_within_the_noise():
    """The benchmark generator (continuous engine) on the paper's own model vs the exact engine's windowed model."""
    from ematk.virtual_test import power_law_mount, virtual_fig4_frf

    frf = virtual_fig4_frf("euler", None, seed=1, R=7.0, sensor_mass_kg=0.006, declared_sensor_mass_kg=0.004)
    assert frf.data.shape == (3601, 5, 1) and frf.metadata["accelerometer_mass_kg"] == 0.004
    assert frf.metadata["virtual_test"]["accelerometer_mass"] == 0.006
    f = frf.f[20:3501]
    exact = S.HammerTestSetup(accelerometer_mass=0.006, points=(S.MeasurementPoint(3, 0.1, "w"),))
    ref = S.model_frf(exact, f, tau=0.2).data[:, 0, 0]
    err = np.abs(frf.get("3Z+", "1Z+")[20:3501] - ref) / np.abs(ref)
    assert np.median(err) < 0.012, np.median(err)
    # the power-law mount: kbar 45 (f/100)^0.08 exactly, eta 0.12 (f/100)^0.1 to 1e-3
    from ematk.beam.laws import eta_curve, kbar_curve

    law = power_law_mount()
    fq = np.array([20.0, 100.0, 700.0, 3000.0])
    np.testing.assert_allclose(kbar_curve(law, fq, BEAM), 45.0 * (fq / 100) ** 0.08, rtol=1e-9)
    np.testing.assert_allclose(eta_curve(law, fq), 0.12 * (fq / 100) ** 0.1, rtol=1e-3)


@pytest.mark.slow
def test_exact_and_continuous_engines_give_the_same_records():
    """Euler beam on hysteretic mounts: the exact solver with split-pole transients and the continuous
    solver with numerical Laplace transients (two solvers, two transient methods) give the same records."""
    base = S.HammerTestSetup(points=(S.MeasurementPoint(3, 0.1, "w"), S.MeasurementPoint(7, BEAM.L, "u")),
                             n_samples=4000, n_impacts=2, double_hits=0, overloads=0, force_noise=0.0,
                             response_noise=0.0, adc_bits=0)
    a = S.simulate_hammer_test(base, seed=3)
    b = S.simulate_hammer_test(base.with_changes(engine="continuous"), seed=3)
    for ra, rb in zip(a.runs, b.runs):
        np.testing.assert_array_equal(ra.force, rb.force)
        # measured 4e-5 of the peak at the end face with 0.5 s records (5.5e-6 with 1 s records, 7e-7 at
        # 0.1 m): the exact engine's local pole fits (its own period test allows 1e-4); the continuous
        # engine is period-independent to 2e-7.  The noise is 2e-4 of the range.
        assert np.max(np.abs(ra.response - rb.response)) < 1e-4 * np.max(np.abs(ra.response))
