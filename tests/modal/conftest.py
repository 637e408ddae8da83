"""Shared synthetic systems with known modes for the modal-estimation tests."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.modal import make_modes

#: three DOF shapes used by most tests (well conditioned, no node at DOF 1)
PHI3 = np.array([[1.0, 0.8, 0.5], [0.6, -0.7, 1.0], [0.3, 0.9, -0.8]])


def separated(damping: str = "hysteretic"):
    """3 well separated modes, 100/180/300 Hz; eta 0.01/0.03/0.05 or zeta 0.005/0.015/0.025."""
    if damping == "hysteretic":
        return make_modes([100.0, 180.0, 300.0], PHI3, eta=[0.01, 0.03, 0.05])
    return make_modes([100.0, 180.0, 300.0], PHI3, zeta=[0.005, 0.015, 0.025])


def close_pair():
    """Two modes 1 % apart (200 and 202 Hz, eta 0.005) plus one at 320 Hz."""
    phi = np.array([[1.0, 0.7, 0.5], [0.5, -1.0, 1.0], [-0.6, 0.4, 0.8]])
    return make_modes([200.0, 202.0, 320.0], phi, eta=[0.005, 0.005, 0.02])


def heavy():
    """Heavy damping: 100/250/420 Hz with eta 0.1/0.15/0.2."""
    return make_modes([100.0, 250.0, 420.0], PHI3, eta=[0.1, 0.15, 0.2])


@pytest.fixture
def phi3():
    return PHI3.copy()


def rel_err(est: np.ndarray, true: np.ndarray) -> np.ndarray:
    """Relative error |est/true - 1| (elementwise)."""
    return np.abs(np.asarray(est) / np.asarray(true) - 1.0)
