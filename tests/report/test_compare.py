"""Mode pairing, % differences, band metrics and coherence summary."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import DataError
from ematk.report.compare import (
    band_metrics,
    coherence_summary,
    default_bands,
    pair_modes,
    percent_difference,
)


def test_pair_by_frequency_one_to_one():
    assert pair_modes([10.0, 20.0, 30.0], [19.5, 31.0, 9.9, 45.0]) == [(0, 2), (1, 0), (2, 1)]
    # a test mode with no model mode within 15 % stays unpaired
    assert pair_modes([10.0, 100.0], [10.2, 150.0]) == [(0, 0)]
    assert pair_modes([], [1.0]) == []
    # a spurious extra model mode is left unpaired instead of shifting the others (regression)
    f_true = [77.3, 79.4, 220.1, 279.4, 476.2, 873.7]
    f_fit = [220.09, 279.20, 475.80, 872.85, 873.65]
    assert pair_modes(f_true, f_fit, max_rel_df=0.02) == [(2, 0), (3, 1), (4, 2), (5, 4)]
    with pytest.raises(DataError):
        pair_modes([0.0], [1.0])


def test_pair_uses_mac_for_close_modes():
    # two close model modes: frequency alone pairs test 0 with model 0, MAC says model 1
    f_t = [100.0, 104.0]
    f_m = [101.0, 102.0]
    assert pair_modes(f_t, f_m) == [(0, 0), (1, 1)]
    mac = np.array([[0.05, 0.95], [0.9, 0.1]])
    assert pair_modes(f_t, f_m, mac) == [(0, 1), (1, 0)]
    # a pair with too low MAC is dropped
    assert pair_modes([100.0], [101.0], np.array([[0.1]])) == []


def test_percent_difference():
    np.testing.assert_allclose(percent_difference([110.0, 45.0], [100.0, 50.0]), [10.0, -10.0])
    assert np.isnan(percent_difference(1.0, 0.0))


def test_band_metrics_against_hand_values():
    f = np.linspace(1, 100, 100)
    h = np.exp(1j * f / 10) * (1 + f)
    same = band_metrics(f, h, f, h, [(1, 50), (50, 100), (200, 300)])
    assert same[0].residual == 0 and same[0].frac == pytest.approx(1.0) and same[0].log_mag_rms == 0
    assert same[2].n_lines == 0 and np.isnan(same[2].residual)
    scaled = band_metrics(f, h, f, 2 * h, [(1, 100)])[0]
    assert scaled.residual == pytest.approx(1.0)  # ||2h - h|| / ||h||
    assert scaled.frac == pytest.approx(1.0)  # FRAC is blind to scale
    assert scaled.log_mag_rms == pytest.approx(np.log10(2.0))
    # model on a different grid is interpolated
    fm = np.linspace(0, 101, 1000)
    interp = band_metrics(f, 1 + f + 0j, fm, 1 + fm + 0j, [(1, 100)])[0]
    assert interp.residual < 1e-12
    edges = default_bands(10, 1000, 2)
    np.testing.assert_allclose(edges, [(10, 100), (100, 1000)])


def test_coherence_summary():
    f = np.arange(10.0)
    c = np.ones((10, 2))
    c[3, 1] = 0.5
    c[7, 1] = 0.8
    rows = coherence_summary(f, c, ["a", "b"], threshold=0.9)
    assert rows[0]["share_below"] == 0 and rows[0]["min"] == 1.0
    assert rows[1]["min"] == 0.5 and rows[1]["f_at_min"] == 3.0
    assert rows[1]["share_below"] == pytest.approx(0.2)
    assert rows[1]["mean"] == pytest.approx((8 + 0.5 + 0.8) / 10)
    rows = coherence_summary(f, c, ["a", "b"], band=(5, 9))
    assert rows[1]["min"] == 0.8


def test_band_residual_is_the_updates_one_definition():
    """The report's residual per band is ematk.update's band_residuals: same number, bands and lines."""
    from ematk.update.diagnostics import band_residuals

    rng = np.random.default_rng(2)
    f = np.linspace(3.0, 1000.0, 700)
    t = (rng.standard_normal((f.size, 2, 1)) + 1j * rng.standard_normal((f.size, 2, 1))) * (1 + f[:, None, None])
    m = t * (1 + 0.1 * rng.standard_normal(t.shape))
    # default: the update's octave bands; pooled over channels as the update pools them
    ref = band_residuals(f, m, t)
    got = band_metrics(f, t, f, m)
    assert [(b.f_min, b.f_max, b.n_lines) for b in got] == [(r["f_min"], r["f_max"], r["n_lines"]) for r in ref]
    np.testing.assert_array_equal([b.residual for b in got], [r["residual"] for r in ref])
    # one channel, given contiguous bands: [lo, hi) with the last band closed, each line counted once
    edges = [3.0, 100.0, 300.0, 1000.0]
    one = band_metrics(f, t[:, 0, 0], f, m[:, 0, 0], list(zip(edges[:-1], edges[1:])))
    ref1 = band_residuals(f, m[:, :1], t[:, :1], edges)
    np.testing.assert_array_equal([b.residual for b in one], [r["residual"] for r in ref1])
    assert sum(b.n_lines for b in one) == f.size
    # by hand: ||m - t|| / ||t|| over 100 <= f < 300
    sel = (f >= 100) & (f < 300)
    hand = np.linalg.norm(m[sel, 0, 0] - t[sel, 0, 0]) / np.linalg.norm(t[sel, 0, 0])
    assert one[1].residual == pytest.approx(hand, rel=1e-12) and one[1].n_lines == int(sel.sum())
    # NaN lines are left out, not propagated
    tn = t[:, 0, 0].copy()
    tn[5] = np.nan
    assert np.isfinite(band_metrics(f, tn, f, m[:, 0, 0], [(3.0, 1000.0)])[0].residual)
    with pytest.raises(DataError):
        band_metrics(f, t, f, m, [(10.0, 5.0)])
