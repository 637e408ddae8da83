"""ematk.update as a package: rigid-bar start physics, provenance, parameter values, old stores.

The rigid-bar matrices of the start values (:func:`ematk.beam.rigid.rigid_body_matrices`)
are checked against the independent closed forms of the symmetric set-up and Eq. 36, and
against the general rigid-body formulation of :mod:`ematk.beam.rigid` (``rigid_matrices``
of a :func:`paper_setup` system).
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np
import pytest
from _update_models import TwoDofBuilder

import ematk.update as upd
from ematk import FRF
from ematk.beam import Beam, paper_setup
from ematk.beam.rigid import rigid_body_frequencies, rigid_body_matrices, rigid_body_modes, rigid_matrices
from ematk.errors import DataError, UpdateError
from ematk.io import load_store, save_store
from ematk.update.objectives import _AllValues, pair_modes

BEAM = Beam.paper()
MASS = float(BEAM.rho * BEAM.A * BEAM.L)
L = float(BEAM.L)
EI = float(BEAM.E * BEAM.I)


def _symmetric_closed_form(kt, R, theta_deg, d):
    """Rigid frequencies [Hz] of supports at L/2 -+ d, derived by hand (not from the 3x3 assembly).

    Transverse translation decouples: omega^2 = 2 kt k22 / m.  Axial translation and
    rotation couple through K_u,theta = -2 d kt k12: a 2x2 problem with
    a = 2 kt k11 / m, c = 2 kt k22 d^2 / J, b = -2 d kt k12 / sqrt(m J), J = m L^2 / 12.
    """
    th = math.radians(theta_deg)
    c_, s_ = math.cos(th), math.sin(th)
    k11, k22, k12 = R * c_**2 + s_**2, R * s_**2 + c_**2, (R - 1) * s_ * c_
    J = MASS * L**2 / 12
    a = 2 * kt * k11 / MASS
    c = 2 * kt * k22 * d**2 / J
    b = -2 * d * kt * k12 / math.sqrt(MASS * J)
    root = math.sqrt((a - c) ** 2 + 4 * b * b)
    w2 = sorted([(a + c - root) / 2, (a + c + root) / 2, 2 * kt * k22 / MASS])
    return np.sqrt(w2) / (2 * np.pi)


@pytest.mark.parametrize("kbar, R", [(34.0, 7.2), (3.0, 1.0), (100.0, 40.0)])
def test_rigid_frequencies_eq36_at_the_ends(kbar, R):
    """Supports at the ends, 45 deg: Eq. 36 written out here."""
    c = kbar * EI / (MASS * L**3)
    s = math.sqrt(R * R - R + 1)
    w2 = sorted([2 * c * (R + 1 - s), c * (R + 1), 2 * c * (R + 1 + s)])
    want = np.sqrt(w2) / (2 * np.pi)
    got = rigid_body_frequencies(MASS, L, kbar * EI / L**3, R, 45.0, (0.0, L))
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # the default positions are the ends
    np.testing.assert_allclose(rigid_body_frequencies(MASS, L, kbar * EI / L**3, R), want, rtol=1e-12)


@pytest.mark.parametrize("theta, inset", [(45.0, 0.05), (30.0, 0.2), (70.0, 0.0)])
def test_rigid_frequencies_symmetric_closed_form(theta, inset):
    kt = 34.0 * EI / L**3
    got = rigid_body_frequencies(MASS, L, kt, 7.2, theta, (inset, L - inset))
    np.testing.assert_allclose(got, _symmetric_closed_form(kt, 7.2, theta, L / 2 - inset), rtol=1e-12)


@pytest.mark.parametrize("theta, xs", [(45.0, (0.05, L - 0.05)), (30.0, (0.02, 0.7)), (60.0, (0.3, L))])
def test_rigid_matrices_same_physics_as_beam_rigid(theta, xs):
    """The start-value matrices equal rigid_matrices(paper_setup(...)) (undamped) at any positions."""
    kbar, R = 34.0, 7.2
    M, K = rigid_body_matrices(MASS, L, kbar * EI / L**3, R, theta, xs)
    sysm = paper_setup(kbar, R, 0.0, theta_deg=theta, x_supports=xs, beam=BEAM)
    K_ref, M_ref, T = rigid_matrices(sysm)
    np.testing.assert_array_equal(T, np.eye(3))
    np.testing.assert_allclose(M, M_ref, rtol=1e-14)
    np.testing.assert_allclose(K, K_ref.real, rtol=1e-12, atol=1e-9 * np.abs(K_ref).max())
    np.testing.assert_allclose(K_ref.imag, 0.0, atol=1e-9 * np.abs(K_ref).max())
    f_ref = np.sort(rigid_body_modes(sysm).f_hz)
    np.testing.assert_allclose(rigid_body_frequencies(MASS, L, kbar * EI / L**3, R, theta, xs), f_ref, rtol=1e-10)


def test_rigid_functions_reexported_from_update():
    assert upd.rigid_body_matrices is rigid_body_matrices
    assert upd.rigid_body_frequencies is rigid_body_frequencies


# ------------------------------------------------------------------ provenance
def test_window_and_mass_provenance():
    meta = {"window": {"response": "exponential", "exponential_tau_s": 0.2}, "accelerometer_mass_kg": 0.004}
    s = upd.window_and_mass(meta)
    assert (s.window_tau, s.window_source, s.accelerometer_mass, s.accelerometer_mass_source) == (
        0.2, "file", 0.004, "file")
    s = upd.window_and_mass(meta, window_tau=0.5, accelerometer_mass=0.0)
    assert (s.window_tau, s.window_source, s.accelerometer_mass, s.accelerometer_mass_source) == (
        0.5, "option", 0.0, "option")
    s = upd.window_and_mass(meta, use_file_window=False, use_file_mass=False)
    assert (s.window_tau, s.window_source, s.accelerometer_mass, s.accelerometer_mass_source) == (
        None, "off", 0.0, "off")
    s = upd.window_and_mass({})
    assert (s.window_tau, s.window_source, s.accelerometer_mass, s.accelerometer_mass_source) == (
        None, "none", 0.0, "none")
    with pytest.raises(UpdateError):
        upd.window_and_mass(meta, window_tau=-1.0)
    with pytest.raises(UpdateError):
        upd.window_and_mass(meta, accelerometer_mass=-0.001)
    with pytest.raises(DataError):
        upd.window_and_mass({"accelerometer_mass_kg": "heavy"})


def test_from_frf_uses_the_provenance_rule():
    f = np.linspace(10.0, 100.0, 5)
    meta = {"window": {"response": "exponential", "exponential_tau_s": 0.25}, "accelerometer_mass_kg": 0.006,
            "nodes": {1: [0.0, 0, 0], 2: [0.1, 0, 0]}}
    frf = FRF(f, np.ones((5, 1, 1), complex), ["2Z+"], ["1Z+"], kind="accelerance", metadata=meta)
    b = upd.PaperBeamBuilder.from_frf(frf)
    assert (b.window_tau, b.accelerometer_mass) == (0.25, 0.006)
    b = upd.PaperBeamBuilder.from_frf(frf, use_file_window=False, accelerometer_mass=0.0)
    assert (b.window_tau, b.accelerometer_mass) == (None, 0.0)
    assert upd.check_window_tau(None) is None and upd.check_window_tau("0.5") == 0.5
    for bad in (0.0, float("nan"), "x"):
        with pytest.raises(UpdateError):
            upd.check_window_tau(bad)


# ---------------------------------------------------------- parameter values
def test_all_values_equal_a_fresh_copy_and_thread_safe():
    """The reused working copy gives what copying the template each time gives, in any thread."""
    p = TwoDofBuilder().default_params()
    p.add("k3", expr="2 * k1 + k2")
    p["scale"].value = 2.5
    vals = _AllValues(p)

    def fresh(v):
        q = p.copy()
        for n, x in v.items():
            q[n].value = x
        q.update_constraints()
        return {n: float(r.value) for n, r in q.items()}

    rng = np.random.default_rng(3)
    points = [{"k1": float(a), "k2": float(b), "gamma": 0.01} for a, b in rng.uniform(2e3, 2e6, (40, 2))]
    for v in points:
        assert vals(v) == fresh(v)
    # a value out of bounds is clipped, as by lmfit
    assert vals({"k1": 1e9, "k2": 1.0, "gamma": 0.01}) == fresh({"k1": 1e9, "k2": 1.0, "gamma": 0.01})
    # the template's fixed values are read at every call
    p["scale"].value = 4.0
    assert vals(points[0])["scale"] == 4.0
    with ThreadPoolExecutor(max_workers=4) as ex:
        got = list(ex.map(vals, points * 5))
    assert got == [fresh(v) for v in points * 5]
    assert threading.active_count() >= 1


def test_pair_modes_frequency_and_mac():
    f_t = np.array([10.0, 20.0, 30.0])
    f_m = np.array([31.0, 9.5, 21.0, 50.0])
    np.testing.assert_array_equal(pair_modes(f_t, f_m), [1, 2, 0])
    # a MAC that contradicts the nearest frequency wins when the frequency cost is small
    mac_tm = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0]])
    np.testing.assert_array_equal(pair_modes(np.array([10.0, 20.0, 22.0]), np.array([10.0, 11.0, 21.0, 21.5]),
                                             mac_tm), [0, 3, 2])
    # more test modes than model modes: the unpaired one is -1
    np.testing.assert_array_equal(pair_modes(f_t, np.array([19.0])), [-1, 0, -1])


# --------------------------------------------------------------- old stores
def _retag(path, old_tag):
    with h5py.File(path, "r+") as h5:
        def visit(name, obj):
            if obj.attrs.get("__kind__") == "object":
                obj.attrs["__type__"] = old_tag
        h5["items"].visititems(visit)


def _tags(path):
    with h5py.File(path, "r") as h5:
        return [h5["items"][k].attrs.get("__type__") for k in h5["items"]]


@pytest.mark.parametrize("tag", ["ematk.update:UpdateResult", "ematk.update.result:UpdateResult"])
def test_store_with_the_old_module_tag_still_loads(tmp_path, tag):
    """Stores written before ematk.update became a package tag 'ematk.update:UpdateResult'.

    The package still writes that tag (the class's public module is ematk.update); a tag
    naming the defining file also resolves.
    """
    b = TwoDofBuilder()
    f = np.linspace(5.0, 300.0, 200)
    frf = FRF(f, b({"k1": 2e5, "k2": 8e4, "gamma": 0.03, "scale": 1.0}, f), ["1Z+", "2Z+"], ["1Z+"],
              kind="accelerance")
    r = upd.update(frf, b, progress=False, n_starts=4, modal_table=False)
    assert r.to_dict()["type"] == "UpdateResult"
    path = tmp_path / "old.h5"
    save_store(path, {"update": r})
    assert _tags(path) == ["ematk.update:UpdateResult"]
    _retag(path, tag)
    assert _tags(path) == [tag]
    back = load_store(path)["update"]
    assert isinstance(back, upd.UpdateResult)
    assert back.values == r.values and back.var_names == r.var_names
    np.testing.assert_array_equal(back.model_frf[0].data, r.model_frf[0].data)


def test_old_sweep_result_tag_loads_as_parameter_sweep(tmp_path):
    sw = upd.ParameterSweep(["k1"], [np.array([1.0, 2.0])], np.array([3.0, 1.0]), 2, 0.1)
    path = tmp_path / "sweep.h5"
    save_store(path, {"sweep": sw})
    assert _tags(path) == ["ematk.update:ParameterSweep"]
    _retag(path, "ematk.update:SweepResult")
    back = load_store(path)["sweep"]
    assert isinstance(back, upd.ParameterSweep) and upd.SweepResult is upd.ParameterSweep
    assert back.best == {"k1": 2.0}
    np.testing.assert_array_equal(back.cost, sw.cost)
