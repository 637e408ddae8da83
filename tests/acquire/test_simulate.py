"""The virtual hammer test: exact transients, consistency with the exact beam model, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import acquire as A
from ematk import simulate as S
from ematk.errors import DataError

# one point (the Fig. 4 point x = 0.1 m), 0.5 s records: fast but the same code path
SMALL = S.HammerTestSetup(points=(S.MeasurementPoint(3, 0.1, "w"),), n_samples=4000, n_impacts=3,
                          double_hits=0, overloads=0, force_noise=0.0, response_noise=0.0)


def test_half_sine_spectrum_matches_quadrature():
    T = 0.2e-3
    f = np.array([0.0, 700.0, 2500.0, 1 / (2 * T), 5000.0, 7500.0])  # includes the 0/0 line 1/(2T)
    t = np.linspace(0.0, T, 400001)
    x = 3.0 * np.sin(np.pi * t / T)
    ref = np.array([np.trapezoid(x * np.exp(-2j * np.pi * fk * (t + 0.01)), t) for fk in f])
    got = S.half_sine_spectrum(f, T, 3.0, delay=0.01)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * abs(ref[0]))


def test_pole_split_gives_the_transient_independent_of_the_period():
    """With the lightly damped poles split off, the record does not depend on the simulation period."""
    d4 = S.simulate_hammer_test(SMALL, seed=5)
    d6 = S.simulate_hammer_test(SMALL.with_changes(pad=6), seed=5)
    x4, x6 = d4.runs[0].response, d6.runs[0].response
    assert np.max(np.abs(x4 - x6)) < 1e-4 * np.max(np.abs(x4))
    # a plain periodic convolution of the same exact FRF is not a transient (modes ring past the period)
    d0 = S.simulate_hammer_test(SMALL.with_changes(light_decay=0.0), seed=5)
    assert np.max(np.abs(d0.runs[0].response - x4)) > 0.1 * np.max(np.abs(x4))
    # every mode with eta < 1e-3 below 4 kHz is among the split poles
    assert np.all(np.min(np.abs(np.array([1433.4, 2139.1, 2813.3, 2987.5, 3977.8])[:, None]
                                - d4.split_poles_hz[None, :]), axis=1) < 1.0)


@pytest.mark.parametrize("tau", [0.05, 0.1])
def test_windowed_records_reproduce_the_exact_model(tau):
    """Noise-free records, exponential window: H1 equals the exact model seen through the same window."""
    d = S.simulate_hammer_test(SMALL, seed=1)
    run = d.runs[0]
    r = A.estimate_frf(run.force, run.response, SMALL.fs, pre_trigger=SMALL.pre_trigger, tau=tau, f_max=3500)
    assert r.rejected == {}
    f = r.frf.f[1:]
    model_frf = S.model_frf(SMALL, f, tau=tau)
    assert model_frf.metadata["window"] == {"type": "exponential", "exponential_tau_s": tau}  # canonical form
    assert "exponential_tau_s" not in model_frf.metadata  # no second, top-level form
    model = model_frf.data[:, 0, 0]
    h = r.h1[1:, 0, 0]
    err = np.abs(h - model) / np.abs(model)
    assert np.median(err[f > 20]) < 3e-3, np.median(err[f > 20])
    assert np.percentile(err[f > 20], 90) < 2e-2
    # and it is far from the unwindowed FRF near the well damped low modes (the window adds damping)
    bare = S.model_frf(SMALL, f).data[:, 0, 0]
    low = (f > 60) & (f < 300)
    assert np.median(np.abs(h[low] - bare[low]) / np.abs(bare[low])) > 5 * np.median(err[low])


def test_model_frf_needs_grid_lines_with_a_window():
    with pytest.raises(DataError, match="grid"):
        S.model_frf(SMALL, np.array([100.3]), tau=0.1)


def test_simulation_is_deterministic_given_the_seed():
    a = S.simulate_hammer_test(SMALL, seed=11)
    b = S.simulate_hammer_test(SMALL, seed=11)
    c = S.simulate_hammer_test(SMALL, seed=12)
    np.testing.assert_array_equal(a.runs[0].force, b.runs[0].force)
    np.testing.assert_array_equal(a.runs[0].response, b.runs[0].response)
    assert not np.array_equal(a.runs[0].force, c.runs[0].force)


def test_planted_faults_are_caught_across_seeds():
    setup = SMALL.with_changes(n_impacts=10, double_hits=1, overloads=1, force_noise=1e-4, response_noise=2e-4)
    for seed in (1, 2, 3):
        d = S.simulate_hammer_test(setup, seed=seed)
        run = d.runs[0]
        r = A.estimate_frf(run.force, run.response, setup.fs, pre_trigger=setup.pre_trigger, tau=0.1,
                           f_max=3500)
        assert sorted(r.rejected) == sorted(run.double_hit + run.overload), (seed, r.rejected)
        assert {c for i in run.double_hit for c in r.checks[i].codes} == {"double_hit"}
        assert all("overload" in r.checks[i].codes for i in run.overload)


def test_tip_roll_off_gate_and_setup_validation():
    soft = SMALL.with_changes(tip="soft", n_impacts=2)
    d = S.simulate_hammer_test(soft, seed=1)
    run = d.runs[0]
    r = A.estimate_frf(run.force, run.response, soft.fs, pre_trigger=soft.pre_trigger, tau=0.1,
                       f_max=3500, reject=False)
    assert all("force_rolloff" in c.codes for c in r.checks)  # 2 ms tip: first zero at 750 Hz
    with pytest.raises(DataError, match="tip"):
        S.HammerTestSetup(tip="steel")
    assert S.HammerTestSetup.from_dict(SMALL.to_dict()) == SMALL


def test_simulate_command_presets_and_options():
    """--preset paper is the earlier set; single options change the preset; bad values are DataErrors."""
    import argparse

    from ematk.commands.simulate import add_arguments, setup_from_args

    p = argparse.ArgumentParser()
    add_arguments(p)

    def setup(*argv):
        return setup_from_args(p.parse_args(["--out", "x", *argv]))

    assert setup("--preset", "paper") == S.HammerTestSetup()
    assert setup() == S.measurement_setup()
    s = setup("--theory", "euler", "--support-law", "hysteretic", "--support-offsets", "0,0", "--R", "7")
    assert (s.theory, s.support_law, s.support_offsets, s.R) == ("euler", None, (0.0, 0.0), 7.0)
    assert s.resolved_engine == "exact"
    s = setup("--preset", "paper", "--support-law", '{"law": "viscous", "k0": 8e5, "c": 60}')
    assert s.support_law == {"law": "viscous", "k0": 8e5, "c": 60} and s.resolved_engine == "continuous"
    for bad in (["--support-law", "rubber"], ["--support-law", "{nope"], ["--support-offsets", "0.1"],
                ["--support-offsets", "0.07,0"], ["--support-law", '{"law": "fractional", "k0": 1}']):
        with pytest.raises(DataError):
            setup(*bad)
