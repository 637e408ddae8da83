"""Quality gates: planted double hits and overloads are caught, clean impacts never rejected."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import acquire as A

from ._synth import example_system, impacts

FS = 4096.0


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("tip", ["hard", "medium"])
def test_double_hit_and_overload_detection_across_seeds(seed, tip):
    duration = {"hard": 0.3e-3, "medium": 1.0e-3}[tip]
    rng = np.random.default_rng(seed)
    idx = rng.permutation(10)
    dh, ov = int(idx[0]), int(idx[1])
    force, resp, info = impacts(example_system(), 10, rng, duration=duration, force_noise=3e-4,
                                response_noise=1e-3, double_hits=(dh,), overloads=(ov,))
    gates = A.GateSettings(band=(20.0, 800.0))
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, gates=gates)
    codes = {c.index: set(c.codes) for c in r.checks}
    assert codes[dh] == {"double_hit"}, (codes, info["double"])
    assert "overload" in codes[ov]
    assert codes[ov] <= {"overload", "double_hit"}  # a clipped top may look like two pulses
    clean = set(range(10)) - {dh, ov}
    assert all(codes[i] == set() for i in clean), codes
    assert sorted(r.rejected) == sorted([dh, ov])
    assert r.n_averages == 8
    meta = r.frf.metadata
    assert meta["averages"] == 8 and meta["impacts"] == 10
    assert sorted(d["index"] for d in meta["rejected_impacts"]) == sorted([dh, ov])
    assert any("double hit" in s for s in r.rejected[dh])


@pytest.mark.parametrize("seed", range(4))
def test_overload_with_known_full_scale(seed):
    """With the input ranges known, overload is found from samples at full scale."""
    rng = np.random.default_rng(100 + seed)
    ov = int(rng.integers(10))
    force, resp, info = impacts(example_system(), 10, rng, force_noise=3e-4, response_noise=1e-3,
                                overloads=(ov,))
    gates = A.GateSettings(full_scale_force=info["fs_force"], full_scale_response=float(info["fs_resp"].max()),
                           flat_top_samples=10**9)  # disable the flat-top test
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, gates=gates)
    assert sorted(r.rejected) == [ov]
    assert "overload" in r.checks[ov].codes


def test_clean_impacts_all_accepted_and_average_unchanged_by_gating():
    rng = np.random.default_rng(42)
    force, resp, _ = impacts(example_system(), 10, rng, force_noise=3e-4, response_noise=1e-3)
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    assert r.rejected == {}
    r_all = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, reject=False)
    np.testing.assert_array_equal(r.h1, r_all.h1)


def test_rejected_impacts_are_excluded_from_the_average():
    rng = np.random.default_rng(9)
    force, resp, _ = impacts(example_system(), 10, rng, force_noise=3e-4, response_noise=1e-3,
                             double_hits=(3,), overloads=(6,))
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    keep = [i for i in range(10) if i not in (3, 6)]
    r_keep = A.estimate_frf(force[keep], resp[keep], FS, pre_trigger=0.01, f_max=1600)
    np.testing.assert_allclose(r.h1, r_keep.h1, rtol=1e-12)
    np.testing.assert_allclose(r.frf.coherence, r_keep.frf.coherence, rtol=1e-12)
    # and including them does damage the estimate (so the gate matters)
    r_all = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, reject=False)
    exact = example_system().accelerance(r.frf.f).T[:, :, None]
    sel = r.frf.f > 20
    err_keep = np.median(np.abs(r.h1[sel] - exact[sel]) / np.abs(exact[sel]))
    err_all = np.median(np.abs(r_all.h1[sel] - exact[sel]) / np.abs(exact[sel]))
    assert err_all > 2 * err_keep


def test_result_round_trips_through_a_plain_dict():
    rng = np.random.default_rng(9)
    force, resp, _ = impacts(example_system(), 4, rng, force_noise=3e-4, response_noise=1e-3, double_hits=(1,))
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, tau=0.5,
                       gates=A.GateSettings(band=(20.0, 1600.0)))
    back = A.AcquisitionResult.from_dict(r.to_dict())
    assert back.frf == r.frf and back.checks == r.checks and back.settings == r.settings
    np.testing.assert_array_equal(back.hv, r.hv)
    assert back.rejected == r.rejected and back.tau == 0.5
