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


#: True support values of the synthetic lab file.
TRUTH = {"kbar": 60.0, "R": 6.0, "gamma": 0.12}


def make_lab_frf(seed: int = 3, noise: float = 0.01):
    """A lab-like FRF set of the Fig. 4 test from the exact model, with noise and coherence.

    Hammer at node 1 (x = 0, transverse), accelerometer at x = 0.1 m (node 3,
    Fig. 4's point 3) and four more transverse points, plus one axial point
    at the far end; supports 0.05 m inside each end.
    """
    from ematk.beam import Beam, exact_frf_array, paper_setup

    beam = Beam.paper()
    L = float(beam.L)
    system = paper_setup(TRUTH["kbar"], TRUTH["R"], TRUTH["gamma"], theta_deg=45.0,
                         x_supports=(0.05, L - 0.05), beam=beam)
    f = np.arange(4.0, 1000.0 + 1e-9, 2.0)
    xw = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    w = exact_frf_array(system, f, [0.0], xw, force_dir="w", response_dir="w", kind="accelerance")
    u = exact_frf_array(system, f, [0.0], [L], force_dir="w", response_dir="u", kind="accelerance")
    data = np.concatenate([np.asarray(w).reshape(f.size, -1, 1), np.asarray(u).reshape(f.size, -1, 1)], axis=1)
    rng = np.random.default_rng(seed)
    scale = noise * np.sqrt(np.mean(np.abs(data) ** 2, axis=0, keepdims=True))
    data = data + scale * (rng.standard_normal(data.shape) + 1j * rng.standard_normal(data.shape)) / np.sqrt(2)
    snr = np.abs(data) ** 2 / (scale**2 + np.abs(data) ** 2 * 1e-4)
    coh = snr / (1 + snr)
    nodes = {1: [0.0, 0.0, 0.0], 2: [0.05, 0.0, 0.0], 3: [0.1, 0.0, 0.0], 4: [0.3, 0.0, 0.0],
             5: [0.5, 0.0, 0.0], 6: [0.7, 0.0, 0.0], 7: [0.9, 0.0, 0.0], 8: [L, 0.0, 0.0]}
    response = ["3Z+", "4Z+", "5Z+", "6Z+", "7Z+", "8X+"]
    return FRF(f, data, response, ["1Z+"], kind="accelerance", coherence=coh,
               metadata={"nodes": nodes, "name": "synthetic Fig. 4 test",
                         "rejected_impacts": [{"point": 3, "impact": 7, "reason": "double hit"}]})


@pytest.fixture(scope="session")
def lab_file(tmp_path_factory):
    """The synthetic lab FRF set written as a UFF file (through ematk.io)."""
    from ematk.io import write_frf

    path = tmp_path_factory.mktemp("lab") / "fig4_synthetic.unv"
    write_frf(path, make_lab_frf())
    return path
