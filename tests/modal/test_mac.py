"""MAC, auto-MAC, MPC and MPD against closed forms, in the layout (n_modes, n_points)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import ModalTable, auto_mac, lambda2_from_f_eta, mac, mpc, mpd

RNG = np.random.default_rng(7)
A = RNG.normal(size=(3, 5)) + 1j * RNG.normal(size=(3, 5))  # 3 modes on 5 points
B = RNG.normal(size=(4, 5)) + 1j * RNG.normal(size=(4, 5))  # 4 modes on the same 5 points


def _mac_by_hand(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The definition written out, one row per mode."""
    out = np.empty((a.shape[0], b.shape[0]))
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            num = abs(sum(np.conj(a[i, k]) * b[j, k] for k in range(a.shape[1]))) ** 2
            out[i, j] = num / (np.sum(np.abs(a[i]) ** 2) * np.sum(np.abs(b[j]) ** 2))
    return out


def test_mac_identity_scaling_and_orthogonality():
    rng = np.random.default_rng(1)
    phi = rng.standard_normal((3, 6))  # 3 modes on 6 points
    q = np.linalg.qr(phi.T)[0].T  # orthonormal rows
    m = mac(q, q * np.array([2.0, -1.0 + 3j, 0.1])[:, None], layout="modes_points")  # scaling: same MAC
    assert np.allclose(m, np.eye(3), atol=1e-12)
    am = auto_mac(phi, layout="modes_points")
    assert am.shape == (3, 3)
    assert np.allclose(np.diag(am), 1.0)
    assert np.allclose(am, am.T)
    # closed form for two real vectors (1-D: one mode each, no layout question)
    a, b = np.array([1.0, 2.0, 0.0]), np.array([1.0, 0.0, 1.0])
    assert np.isclose(mac(a, b)[0, 0], (a @ b) ** 2 / ((a @ a) * (b @ b)))


def test_mac_rows_are_modes_non_square():
    """(3, 5) against (4, 5): 3 x 4 MAC of the rows; the old layout could not even read it."""
    M = mac(A, B)
    assert M.shape == (3, 4)
    np.testing.assert_allclose(M, _mac_by_hand(A, B), rtol=1e-12)
    assert 0 < M.min() and M.max() < 0.9  # random shapes: neither the trivial 0 nor 1


def test_mac_same_shape_read_by_rows_with_explicit_layout():
    """Two (3, 5) sets: the result is 3 x 3 over the rows, not the 5 x 5 of the old column reading."""
    A2 = A * np.array([1.0, 2j, -0.5])[:, None] + 0.3 * B[:3]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an explicit layout is never warned about
        M = mac(A, A2, layout="modes_points")
        old = mac(A.T, A2.T, layout="points_modes")
    np.testing.assert_allclose(M, _mac_by_hand(A, A2), rtol=1e-12)
    np.testing.assert_array_equal(old, M)  # points_modes reads one column per mode
    cols = mac(A, A2, layout="points_modes")  # the same arrays read the old way: 5 x 5, other values
    assert cols.shape == (5, 5)


def test_mac_old_layout_detected_with_deprecation_warning():
    """(5, 3) against (5, 4) fits only (n_points, n_modes): read that way, with a warning."""
    with pytest.warns(DeprecationWarning, match=r"old layout \(n_points, n_modes\)") as rec:
        M = mac(A.T, B.T)
    assert rec[0].filename == __file__  # the warning points at the caller's line, not into ematk
    np.testing.assert_allclose(M, _mac_by_hand(A, B), rtol=1e-12)
    with pytest.warns(DeprecationWarning):  # one 1-D mode against an old (n_points, n_modes) set
        m1 = mac(A[0], B.T)
    np.testing.assert_allclose(m1, _mac_by_hand(A[:1], B), rtol=1e-12)


def test_mac_square_and_same_shape_never_guessed():
    """Both layouts fit: read as (n_modes, n_points), and a FutureWarning says so."""
    S = RNG.normal(size=(4, 4))
    T = RNG.normal(size=(4, 4))
    with pytest.warns(FutureWarning, match=r"layout='modes_points'"):
        M = mac(S, T)
    np.testing.assert_allclose(M, _mac_by_hand(S, T), rtol=1e-12)
    assert not np.allclose(M, _mac_by_hand(S.T, T.T))  # the column reading differs: no silent equivalence
    with pytest.warns(FutureWarning):
        auto_mac(S)
    with pytest.warns(FutureWarning):
        mpc(S)


def test_mac_dimension_mismatch_and_bad_layout():
    with pytest.raises(DataError, match="same points"):
        mac(np.ones((3, 2)), np.ones((4, 3)), layout="modes_points")
    with pytest.raises(DataError):
        mac(np.ones((3, 2)), np.ones((4, 3)))  # neither layout fits
    with pytest.raises(DataError, match="layout"):
        mac(A, B, layout="rows")
    with pytest.raises(DataError):
        mac(np.ones((2, 2, 2)), np.ones((2, 2)))


def test_mpc_real_and_circular_modes():
    real = np.array([1.0, -0.5, 0.3, 2.0])
    assert np.isclose(mpc(real * np.exp(0.7j))[0], 1.0)  # mono-phase at any rotation
    # components in quadrature with equal moments: fully complex
    circ = np.array([1.0, 1j, -1.0, -1j])
    assert np.isclose(mpc(circ)[0], 0.0, atol=1e-12)
    # two components 90 deg apart with magnitudes 1 and a: MPC = ((1 - a^2)/(1 + a^2))^2
    a = 0.5
    assert np.isclose(mpc(np.array([1.0, 1j * a]))[0], ((1 - a**2) / (1 + a**2)) ** 2)
    # one row per mode: the real and the circular mode together
    np.testing.assert_allclose(mpc(np.stack([real * np.exp(0.7j), circ]), layout="modes_points"), [1.0, 0.0],
                               atol=1e-12)


def test_mpd_known_angle():
    assert np.isclose(mpd(np.array([1.0, -2.0, 0.5]) * np.exp(0.3j))[0], 0.0, atol=1e-6)
    # two equal components at +-delta around a common line: MPD = delta
    delta = np.radians(10.0)
    phi = np.array([np.exp(1j * delta), np.exp(-1j * delta)]) * np.exp(0.4j)
    assert np.isclose(mpd(phi)[0], 10.0, atol=1e-9)
    # each row its own mean phase: a real mode at 0.3 rad and the +-10 deg mode
    rows = np.stack([np.array([1.0, -2.0]) * np.exp(0.3j), phi])
    np.testing.assert_allclose(mpd(rows, layout="modes_points"), [0.0, 10.0], atol=1e-6)
    assert mpd(np.ones((2, 3)), layout="modes_points").shape == (2,)
    assert mpd(np.ones((3, 2)), layout="points_modes").shape == (2,)


def test_modal_table_mac_takes_rows_and_warns_on_the_old_layout():
    """ModalTable.shapes stays (n_dof, n_modes); an array argument is (n_other, n_dof)."""
    phi = np.array([[1.0, 0.5], [0.2, -1.0], [0.7, 0.9]])  # (3 dof, 2 modes)
    t = ModalTable(lambda2=lambda2_from_f_eta([10.0, 30.0], 0.01), shapes=phi)
    other = np.stack([phi[:, 1], phi[:, 0], phi[:, 0] + phi[:, 1]])  # 3 modes (rows) on the 3 dofs: square
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        M = t.mac(other[:2])  # (2, 3): only rows fit the table's 3 dofs
    np.testing.assert_allclose(M, _mac_by_hand(phi.T, other[:2]), rtol=1e-12)
    np.testing.assert_allclose(np.diag(M[:, ::-1]), 1.0)
    with pytest.warns(DeprecationWarning):
        np.testing.assert_allclose(t.mac(other[:2].T), M, rtol=1e-12)
    with pytest.warns(FutureWarning):  # (3, 3) on 3 dofs: both readings fit
        np.testing.assert_allclose(t.mac(other), _mac_by_hand(phi.T, other), rtol=1e-12)
    np.testing.assert_allclose(np.diag(t.mac()), 1.0)
    np.testing.assert_allclose(t.mpc, 1.0)
    np.testing.assert_array_equal(t.shape_rows, phi.T)  # the table's shapes in the (n_modes, n_dof) layout
    np.testing.assert_allclose(mac(t.shape_rows, other[:2], layout="modes_points"), M, rtol=1e-12)
