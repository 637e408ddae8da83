"""Small model builders for testing :mod:`ematk.update` (picklable, top level)."""

from __future__ import annotations

import lmfit
import numpy as np


class TwoDofBuilder:
    """Ground - k1 - m1 - k2 - m2 chain with hysteretic loss factor ``gamma`` on both springs.

    Returns accelerance ``(n_f, 2, 1)``: responses at m1, m2, force at m1.
    ``scale`` (a parameter that multiplies k1 as ``k1 * scale``) lets tests build
    a deliberately unidentifiable pair.
    """

    kind = "accelerance"

    def __init__(self, m1: float = 1.0, m2: float = 0.5) -> None:
        self.m1 = m1
        self.m2 = m2

    def default_params(self) -> lmfit.Parameters:
        p = lmfit.Parameters()
        p.add("k1", value=5e4, min=1e3, max=1e7)
        p.add("k2", value=5e4, min=1e3, max=1e7)
        p.add("gamma", value=0.05, min=1e-3, max=0.5)
        p.add("scale", value=1.0, min=0.1, max=10.0, vary=False)
        return p

    def __call__(self, values, f):
        w2 = (2 * np.pi * np.asarray(f, dtype=float)) ** 2
        g = 1 + 1j * values["gamma"]
        k1 = values["k1"] * values.get("scale", 1.0) * g
        k2 = values["k2"] * g
        a = k1 + k2 - w2 * self.m1
        d = k2 - w2 * self.m2
        det = a * d - k2 * k2
        h11 = d / det
        h21 = k2 / det
        out = np.stack([h11, h21], axis=1)[:, :, None]
        return -w2[:, None, None] * out
