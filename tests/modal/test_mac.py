"""MAC, auto-MAC, MPC and MPD against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import auto_mac, mac, mpc, mpd


def test_mac_identity_scaling_and_orthogonality():
    rng = np.random.default_rng(1)
    phi = rng.standard_normal((6, 3))
    q, _ = np.linalg.qr(phi)
    m = mac(q, q * np.array([2.0, -1.0 + 3j, 0.1]))  # complex scaling does not change MAC
    assert np.allclose(m, np.eye(3), atol=1e-12)
    am = auto_mac(phi)
    assert np.allclose(np.diag(am), 1.0)
    assert np.allclose(am, am.T)
    # closed form for two real vectors
    a, b = np.array([1.0, 2.0, 0.0]), np.array([1.0, 0.0, 1.0])
    assert np.isclose(mac(a, b)[0, 0], (a @ b) ** 2 / ((a @ a) * (b @ b)))


def test_mac_dimension_mismatch():
    with pytest.raises(DataError):
        mac(np.ones((3, 2)), np.ones((4, 2)))


def test_mpc_real_and_circular_modes():
    real = np.array([1.0, -0.5, 0.3, 2.0])
    assert np.isclose(mpc(real * np.exp(0.7j))[0], 1.0)  # mono-phase at any rotation
    # components in quadrature with equal moments: fully complex
    circ = np.array([1.0, 1j, -1.0, -1j])
    assert np.isclose(mpc(circ)[0], 0.0, atol=1e-12)
    # two components 90 deg apart with magnitudes 1 and a: MPC = ((1 - a^2)/(1 + a^2))^2
    a = 0.5
    assert np.isclose(mpc(np.array([1.0, 1j * a]))[0], ((1 - a**2) / (1 + a**2)) ** 2)


def test_mpd_known_angle():
    assert np.isclose(mpd(np.array([1.0, -2.0, 0.5]) * np.exp(0.3j))[0], 0.0, atol=1e-6)
    # two equal components at +-delta around a common line: MPD = delta
    delta = np.radians(10.0)
    phi = np.array([np.exp(1j * delta), np.exp(-1j * delta)]) * np.exp(0.4j)
    assert np.isclose(mpd(phi)[0], 10.0, atol=1e-9)
    assert mpd(np.ones((3, 2))).shape == (2,)
