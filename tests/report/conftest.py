"""Shared fixtures of the report tests (synthetic data, no other ematk part needed)."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import FRF


def sdof_sum(f, modes):
    """Receptance of a sum of hysteretic SDOFs: sum A_r / (w_r^2 (1 + i eta_r) - w^2)."""
    w = 2 * np.pi * np.asarray(f)
    h = np.zeros(w.shape, complex)
    for f_r, eta, a in modes:
        wr = 2 * np.pi * f_r
        h += a / (wr**2 * (1 + 1j * eta) - w**2)
    return h


@pytest.fixture
def synthetic_frfs():
    """Test-like (noisy, with coherence) and model accelerances of a 3-mode system."""
    rng = np.random.default_rng(7)
    f = np.linspace(5.0, 800.0, 600)
    modes = [(62.0, 0.03, 1.0), (240.0, 0.02, 0.7), (530.0, 0.015, 0.5)]
    h = sdof_sum(f, modes)
    acc = -((2 * np.pi * f) ** 2) * h
    noise = 0.02 * np.abs(acc) * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    coh = np.clip(1.0 - 0.3 * np.exp(-(((f - 150.0) / 20.0) ** 2)) - 0.01 * rng.random(f.size), 0, 1)
    test = FRF(
        f,
        acc + noise,
        ["3Z+"],
        ["1Z+"],
        kind="accelerance",
        coherence=coh,
        metadata={"name": "synthetic <test> & co"},
    )
    model = FRF(
        f,
        -((2 * np.pi * f) ** 2) * sdof_sum(f, [(61.0, 0.03, 1.0), (243.0, 0.02, 0.7), (525.0, 0.015, 0.5)]),
        ["3Z+"],
        ["1Z+"],
        kind="accelerance",
    )
    return test, model, modes

