"""Stabilisation-diagram flags and automatic pole selection (clustering)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import make_modes, synthetic_frf
from ematk.modal.stabilization import StabilizationDiagram, build_diagram, select_poles

pm = importlib.import_module("ematk.modal.lscf")


def pole(f_hz, zeta):
    wn = 2 * np.pi * np.asarray(f_hz, float)
    z = np.asarray(zeta, float)
    return wn * (np.sqrt(1 - z**2) + 1j * z)


def crafted(seed=0, n_orders=30):
    """Two physical poles (one close pair member each side of 1 %) + scattered spurious poles."""
    rng = np.random.default_rng(seed)
    per = []
    true_f = np.array([200.0, 202.0, 500.0])
    true_z = np.array([0.005, 0.005, 0.02])
    for p in range(1, n_orders + 1):
        fp = true_f * (1 + 2e-4 * rng.standard_normal(3))
        zp = true_z * (1 + 0.02 * rng.standard_normal(3))
        spur_f = rng.uniform(100, 900, 4)
        spur_z = rng.uniform(0.01, 0.2, 4)
        wp = pole(np.concatenate([fp, spur_f]), np.concatenate([zp, spur_z]))
        order = np.argsort(wp.real)
        per.append((p, wp[order], np.ones((wp.size, 1), complex)))
    return per, true_f, true_z


def test_flags_and_selection_on_crafted_poles():
    per, true_f, true_z = crafted()
    d = build_diagram(per, (100.0, 900.0), 0.0, "accelerance", 1)
    assert d.order.size == sum(w.size for _, w, _ in per)
    assert not np.any(d.stable_f[d.order == 1])  # first order has no predecessor
    sel = select_poles(d)
    assert sel.index.size == 3  # exactly the physical poles, the two 1 % apart kept apart
    assert np.allclose(d.f_hz[sel.index], true_f * np.sqrt(1 - 2 * true_z**2), rtol=1e-3)
    assert np.all(sel.cluster_size >= 0.3 * 30)
    # deterministic
    sel2 = select_poles(build_diagram(per, (100.0, 900.0), 0.0, "accelerance", 1))
    assert np.array_equal(sel.index, sel2.index)
    # n_modes keeps the largest clusters
    assert select_poles(d, n_modes=2).index.size == 2
    # a cluster seen in too few orders is not physical
    assert select_poles(d, min_fraction=1.01).index.size == 0


def test_medoid_is_a_member_and_central():
    per, _, _ = crafted(seed=1)
    d = build_diagram(per, (100.0, 900.0), 0.0, "receptance", 1)
    sel = select_poles(d)
    for i, m in zip(sel.index, sel.members):
        assert i in m
        assert np.all(d.stable[m])
        assert abs(d.f_hz[i] - np.median(d.f_hz[m])) < 3 * np.std(d.f_hz[m])


def test_build_diagram_needs_orders():
    with pytest.raises(DataError):
        build_diagram([], (0.0, 1.0), 0.0, "receptance", 1)


def test_polymax_stabilization_diagram_data():
    phi = np.array([[1.0, 0.8, 0.6], [0.7, -0.6, 1.0], [0.4, 1.0, -0.7], [-0.5, 0.5, 0.9]])
    truth = make_modes([150.0, 400.0, 700.0], phi, eta=[0.01, 0.03, 0.005], reference_index=[0, 1])
    f = np.arange(50.0, 900.0, 1.0)
    frf = synthetic_frf(f, truth, kind="accelerance", noise=0.01, seed=72)
    d = pm.stabilization(frf, band=(60.0, 880.0), orders=range(2, 25))
    assert d.band[0] >= 60.0 and d.band[1] <= 880.0
    n = d.order.size
    for a in (d.omega_p, d.f_hz, d.eta, d.zeta, d.stable_f, d.stable_damping, d.stable_vector):
        assert a.shape == (n,)
    assert d.participation.shape == (n, 2)
    assert np.all(d.omega_p.imag > 0)  # physical poles in the e^{+i omega t} omega-plane
    assert np.all(d.stable_damping <= d.stable_f)
    lam2 = d.omega_p**2
    assert np.allclose(d.f_hz, np.sqrt(lam2.real) / (2 * np.pi))
    assert np.allclose(d.eta, lam2.imag / lam2.real)
    # stable poles near each true mode at most orders
    for fr in truth.f_hz:
        near = d.stable & (np.abs(d.f_hz / fr - 1) < 0.002)
        assert np.unique(d.order[near]).size >= 10
    sel = select_poles(d)
    assert sel.index.size == 3
    assert np.allclose(d.f_hz[sel.index], truth.f_hz, rtol=2e-3)
    back = StabilizationDiagram.from_dict(d.to_dict())
    assert np.array_equal(back.omega_p, d.omega_p)
    assert np.array_equal(back.stable, d.stable)
    df = d.to_dataframe()
    assert len(df) == n and set(["order", "f_hz", "eta", "stable"]) <= set(df.columns)
