"""``ematk.update.start.find_peaks_prominence`` against ``scipy.signal.find_peaks`` (the reference it replaces)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

from ematk.update.start import find_peaks_prominence


@pytest.mark.parametrize("seed", range(6))
def test_same_peaks_as_scipy(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 3000))
    x = np.cumsum(rng.standard_normal(n)) + 5 * np.sin(np.linspace(0, 40, n))
    if seed % 2:  # quantised: flat runs (plateau peaks, ties at the bases)
        x = np.round(x)
    for prom in (0.0, 0.5, 3.0, 20.0):
        np.testing.assert_array_equal(find_peaks_prominence(x, prom), find_peaks(x, prominence=prom)[0])


def test_edges_and_plateaus():
    cases = [np.array([1.0, 2.0, 2.0, 2.0, 1.0]), np.array([3.0, 1.0, 3.0]), np.array([1.0, 2.0, 2.0]),
             np.array([0.0, 5.0, 0.0, 5.0, 0.0]), np.ones(6), np.array([1.0, 3.0, 2.0, 3.0, 1.0, 4.0, 0.0])]
    for x in cases:
        for prom in (0.0, 1.0, 2.5):
            np.testing.assert_array_equal(find_peaks_prominence(x, prom), find_peaks(x, prominence=prom)[0])
    assert find_peaks_prominence(np.array([1.0, 2.0, 2.0, 2.0, 1.0]), 1.0).tolist() == [2]
