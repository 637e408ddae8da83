"""Synthetic hammer-test data for the beam updating tests (FE truth, noise, coherence dips)."""

from __future__ import annotations

import numpy as np
from _fe_truth import L0, truth_accelerance

from ematk import FRF

X_SUPPORTS = (0.05, L0 - 0.05)  # supports 0.05 m inside each end (the Fig. 4 test)


def draw_truth(seed: int) -> dict[str, float]:
    """Random true support values: kbar log-uniform in 1..1000, R in 1..20, gamma in 0.02..0.3."""
    rng = np.random.default_rng(seed)
    return {
        "kbar": float(10 ** rng.uniform(0.0, 3.0)),
        "R": float(rng.uniform(1.0, 20.0)),
        "gamma": float(rng.uniform(0.02, 0.3)),
    }


def noisy_test(truth, seed, f=None, x_response=(0.1,), noise=0.02, n_avg=10, floor=0.03, n_elements=240):
    """FE-truth accelerance with 2 % noise plus coherence dips at antiresonances.

    The response channel has a noise floor of ``floor`` times the local
    (1/3-octave smoothed) FRF level, so the coherence
    ``g2 = |H|^2 / (|H|^2 + floor^2)`` dips where the FRF dips below its
    trend (antiresonances); the FRF error then has the H1 random-error level
    ``sqrt(noise^2 + (1 - g2) / (2 n_avg g2))`` (capped at 100 %).
    """
    f = np.geomspace(2.0, 3500.0, 1000) if f is None else np.asarray(f, float)
    rng = np.random.default_rng(1000 + seed)
    H = truth_accelerance(f, truth["kbar"], truth["R"], truth["gamma"], x_supports=X_SUPPORTS,
                          x_response=x_response, theta_deg=truth.get("theta", 45.0), n_elements=n_elements)
    lg = np.log(np.abs(H))
    k = max(1, int(f.size / np.log2(f[-1] / f[0]) / 6))
    ker = np.ones(2 * k + 1) / (2 * k + 1)
    trend = np.exp(np.apply_along_axis(lambda c: np.convolve(np.pad(c, k, mode="edge"), ker, mode="valid"), 0, lg))
    fl = floor * trend
    g2 = np.abs(H) ** 2 / (np.abs(H) ** 2 + fl**2)
    eps = np.minimum(np.sqrt(noise**2 + (1 - g2) / (2 * n_avg * g2)), 1.0)
    n = (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    nodes = {1: [0.0, 0.0, 0.0]}
    resp = []
    for j, x in enumerate(x_response):
        nodes[3 + j] = [float(x), 0.0, 0.0]
        resp.append(f"{3 + j}Z+")
    return FRF(f, H * (1 + eps * n), resp, ["1Z+"], kind="accelerance", coherence=g2,
               metadata={"nodes": nodes, "truth": dict(truth)})
