"""The one mode-pairing function reproduces the four pairings ematk had (issue 12).

Each of the old functions is frozen below as it was before the switch (so these
tests stay meaningful once update/objectives.py, report/compare.py and
beam/sweep.py call :func:`ematk.modal.pairing.pair_modes`): their own test cases
give the same pairs, and so do random inputs.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from ematk.errors import DataError
from ematk.modal import make_modes
from ematk.modal.mac import mac
from ematk.modal.pairing import pair_modes


# ----------------------------------------------------- the four old pairings, frozen
def _old_objectives(f_test, f_model, mac_tm=None):
    f_t = np.asarray(f_test, dtype=float)
    f_m = np.asarray(f_model, dtype=float)
    cost = np.abs(np.log(f_m[None, :] / f_t[:, None]))
    if mac_tm is not None:
        cost = cost + (1.0 - np.asarray(mac_tm, dtype=float))
    rows, cols = linear_sum_assignment(cost)
    pair = np.full(f_t.size, -1, dtype=int)
    pair[rows] = cols
    return pair


def _old_compare(f_test, f_model, mac=None, *, max_rel_df=0.15, min_mac=0.3, mac_weight=1.0):
    ft = np.asarray(f_test, dtype=float).reshape(-1)
    fm = np.asarray(f_model, dtype=float).reshape(-1)
    if ft.size == 0 or fm.size == 0:
        return []
    if np.any(~np.isfinite(ft)) or np.any(ft <= 0):
        raise DataError("test frequencies must be finite and > 0 Hz to pair modes")
    rel = np.abs(fm[None, :] - ft[:, None]) / ft[:, None]
    rel = np.where(np.isfinite(rel), rel, 1e6)
    cost = rel.copy()
    m = None
    if mac is not None:
        m = np.asarray(mac, dtype=float)
        cost = cost + mac_weight * (1.0 - np.nan_to_num(m, nan=0.0))
    allowed = rel <= max_rel_df
    limit = max_rel_df
    if m is not None:
        allowed &= np.nan_to_num(m, nan=0.0) >= min_mac
        limit = max_rel_df + mac_weight * (1.0 - min_mac)
    nt, nm = cost.shape
    big = 1e6
    full = np.full((nt + nm, nm + nt), big)
    full[:nt, :nm] = np.where(allowed, cost, big)
    full[:nt, nm:] = limit
    full[nt:, :nm] = limit
    full[nt:, nm:] = 0.0
    rows, cols = linear_sum_assignment(full)
    return sorted((int(i), int(j)) for i, j in zip(rows, cols) if i < nt and j < nm and allowed[i, j])


def _old_sweep_link(M, lam_pred, lam_cand):
    scale = np.maximum(np.abs(lam_pred), 1e-300)[:, None]
    dist = np.abs(lam_cand[None, :] - lam_pred[:, None]) / scale
    rows, cols = linear_sum_assignment(-M + 1e-3 * np.minimum(dist, 10.0))
    idx = np.empty(lam_pred.size, int)
    idx[rows] = cols
    return idx


def _old_table_pair(fa, fb, m, max_df_rel=0.1, min_mac=0.0, mac_weight=1.0):
    dfr = np.abs(fa[:, None] - fb[None, :]) / np.abs(fb[None, :])
    cost = dfr + (0.0 if m is None else mac_weight * (1.0 - m))
    ia, ib = linear_sum_assignment(cost)
    return sorted((int(i), int(j)) for i, j in zip(ia, ib)
                  if dfr[i, j] <= max_df_rel and (m is None or m[i, j] >= min_mac))


# ------------------------------------------------------------ update/objectives.py
def test_objectives_cases():
    f_t = np.array([10.0, 20.0, 30.0])
    f_m = np.array([31.0, 9.5, 21.0, 50.0])
    np.testing.assert_array_equal(pair_modes(f_t, f_m, metric="log").index_a, [1, 2, 0])
    mac_tm = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0]])
    got = pair_modes(np.array([10.0, 20.0, 22.0]), np.array([10.0, 11.0, 21.0, 21.5]), mac=mac_tm,
                     metric="log").index_a
    np.testing.assert_array_equal(got, [0, 3, 2])
    np.testing.assert_array_equal(pair_modes(f_t, np.array([19.0]), metric="log").index_a, [-1, 0, -1])


def test_objectives_random_equivalence():
    rng = np.random.default_rng(1)
    for _ in range(200):
        n_t, n_m = rng.integers(1, 7, size=2)
        f_t = np.sort(rng.uniform(10, 500, n_t))
        f_m = rng.uniform(10, 500, n_m)
        m = rng.uniform(0, 1, (n_t, n_m)) if rng.random() < 0.5 else None
        np.testing.assert_array_equal(pair_modes(f_t, f_m, mac=m, metric="log").index_a,
                                      _old_objectives(f_t, f_m, m))


# --------------------------------------------------------------- report/compare.py
def _compare(f_t, f_m, m=None, max_rel_df=0.15, min_mac=0.3, mac_weight=1.0):
    return pair_modes(f_t, f_m, mac=m, rel_tol=max_rel_df, mac_min=min_mac, mac_weight=mac_weight).pairs


def test_compare_cases():
    assert _compare([10.0, 20.0, 30.0], [19.5, 31.0, 9.9, 45.0]) == [(0, 2), (1, 0), (2, 1)]
    assert _compare([10.0, 100.0], [10.2, 150.0]) == [(0, 0)]
    assert _compare([], [1.0]) == []
    f_true = [77.3, 79.4, 220.1, 279.4, 476.2, 873.7]
    f_fit = [220.09, 279.20, 475.80, 872.85, 873.65]
    assert _compare(f_true, f_fit, max_rel_df=0.02) == [(2, 0), (3, 1), (4, 2), (5, 4)]
    with pytest.raises(DataError):
        _compare([0.0], [1.0])
    f_t, f_m = [100.0, 104.0], [101.0, 102.0]
    assert _compare(f_t, f_m) == [(0, 0), (1, 1)]
    assert _compare(f_t, f_m, np.array([[0.05, 0.95], [0.9, 0.1]])) == [(0, 1), (1, 0)]
    assert _compare([100.0], [101.0], np.array([[0.1]])) == []


def test_compare_random_equivalence():
    rng = np.random.default_rng(2)
    for _ in range(300):
        n_t, n_m = rng.integers(0, 7, size=2)
        f_t = rng.uniform(10, 100, n_t)
        f_m = f_t[rng.integers(0, max(n_t, 1), n_m)] * rng.uniform(0.8, 1.2, n_m) if n_t else rng.uniform(10, 100, n_m)
        m = rng.uniform(0, 1, (n_t, n_m)) if rng.random() < 0.5 else None
        if m is not None and m.size:
            m[rng.random(m.shape) < 0.1] = np.nan
        tol, mm, w = rng.choice([0.02, 0.1, 0.15]), rng.choice([0.0, 0.3, 0.8]), rng.choice([0.5, 1.0])
        assert _compare(f_t, f_m, m, tol, mm, w) == _old_compare(f_t, f_m, m, max_rel_df=tol, min_mac=mm,
                                                                 mac_weight=w)


# ------------------------------------------------------------------- beam/sweep.py
def test_sweep_link_equivalence():
    """The sweep's tracking: MAC first, a small eigenvalue-continuity tie-break (complex lambda^2)."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        n_p = int(rng.integers(1, 6))
        n_c = n_p + int(rng.integers(0, 4))
        shapes_p = rng.standard_normal((n_p, 12)) + 1j * rng.standard_normal((n_p, 12))
        perm = rng.permutation(n_c)
        shapes_c = rng.standard_normal((n_c, 12)) + 0j
        shapes_c[perm[:n_p]] = shapes_p + 0.3 * rng.standard_normal((n_p, 12))
        lam_p = (2 * np.pi * rng.uniform(10, 300, n_p)) ** 2 * (1 + 0.01j)
        lam_c = (2 * np.pi * rng.uniform(10, 300, n_c)) ** 2 * (1 + 0.02j)
        M = mac(shapes_p, shapes_c, layout="modes_points")
        got = pair_modes(lam_p, lam_c, mac=M, f_weight=1e-3, f_cap=10.0).index_a
        np.testing.assert_array_equal(got, _old_sweep_link(M, lam_p, lam_c))
        # the same through shapes (n_modes, n_points)
        got_s = pair_modes(lam_p, lam_c, shapes_a=shapes_p, shapes_b=shapes_c, f_weight=1e-3, f_cap=10.0)
        np.testing.assert_array_equal(got_s.index_a, got)
        assert got_s.pairs == [(i, int(j)) for i, j in enumerate(got)]


def test_sweep_rigid_mode_with_zero_eigenvalue():
    """A tracked rigid mode (lambda^2 = 0) is paired like the sweep's floor of |lambda| did."""
    M = np.array([[0.9, 0.1], [0.2, 0.95]])
    lam_p = np.array([0.0 + 0j, 4e5 + 4e3j])
    lam_c = np.array([1e-3 + 0j, 4.1e5 + 4e3j])
    got = pair_modes(lam_p, lam_c, mac=M, f_weight=1e-3, f_cap=10.0).index_a
    np.testing.assert_array_equal(got, _old_sweep_link(M, lam_p, lam_c))
    np.testing.assert_array_equal(got, [0, 1])


def test_sweep_degenerate_shapes_broken_by_eigenvalue():
    """Two candidates with the same shape: the eigenvalue closer to the prediction wins."""
    phi = np.array([[1.0, 2.0, 3.0]])
    cand = np.vstack([phi, phi])
    lam_pred = np.array([1000.0 + 10j])
    lam_c = np.array([1500.0 + 10j, 1010.0 + 10j])
    r = pair_modes(lam_pred, lam_c, shapes_a=phi, shapes_b=cand, f_weight=1e-3, f_cap=10.0)
    assert r.pairs == [(0, 1)] and r.mac[0] == pytest.approx(1.0)


# ------------------------------------------------------------ modal/table.py pair
PHI = np.array([[1.0, 0.5, 0.2], [0.6, -0.8, 0.5], [0.3, 0.4, -0.9]])


def test_table_pair_cases():
    t = make_modes([100.0, 180.0, 300.0], PHI, eta=0.02)
    other = make_modes([301.0, 99.5, 181.0], PHI[:, [2, 0, 1]], eta=0.02)
    assert t.pair(other) == [(0, 1), (1, 2), (2, 0)]
    assert t.pair(other, max_df_rel=0.001) == []
    # the old rectangular assignment dropped both pairs here; now the allowed one is kept
    a = make_modes([38.0, 34.0], PHI[:, :2], eta=0.02)
    b = make_modes([26.0, 32.0], PHI[:, 1:], eta=0.02)
    assert _old_table_pair(a.f_hz, b.f_hz, None) == []
    assert a.pair(b.replace(shapes=None)) == [(1, 1)]


def test_table_pair_random_agrees_where_the_old_assignment_was_feasible():
    rng = np.random.default_rng(4)
    n_same = 0
    for _ in range(200):
        n_a, n_b = rng.integers(1, 6, size=2)
        fb = np.sort(rng.uniform(50, 500, n_b))
        fa = fb[rng.integers(0, n_b, n_a)] * rng.uniform(0.97, 1.03, n_a)
        res = pair_modes(fb, fa, rel_tol=0.1)
        new = sorted((i, j) for j, i in res.pairs)
        old = _old_table_pair(fa, fb, None)
        # every old pair is allowed, and the new pairing is never smaller
        assert len(new) >= len(old)
        assert all(abs(fa[i] - fb[j]) / fb[j] <= 0.1 for i, j in new)
        n_same += new == old
    assert n_same > 150  # the two agree except where the old one forced a far partner


# --------------------------------------------------------------------- the result
def test_result_fields_and_errors():
    r = pair_modes([10.0, 20.0, 30.0], [29.0, 10.5], rel_tol=0.1)
    assert list(r) == r.pairs == [(0, 1), (2, 0)] and len(r) == 2 and r[0] == (0, 1)
    np.testing.assert_array_equal(r.index_a, [1, -1, 0])
    np.testing.assert_array_equal(r.index_b, [2, 0])
    np.testing.assert_array_equal(r.unpaired_a, [1])
    assert r.unpaired_b.size == 0 and r.mac is None
    np.testing.assert_allclose(r.df_rel, [0.05, 1 / 30])
    e = pair_modes([], [1.0])
    assert e.pairs == [] and e.unpaired_b.tolist() == [0]
    with pytest.raises(DataError, match="f_a"):
        pair_modes([np.nan], [1.0])
    with pytest.raises(DataError, match="mac must have shape"):
        pair_modes([1.0], [1.0], mac=np.ones((2, 2)))
    with pytest.raises(DataError, match="metric"):
        pair_modes([1.0], [1.0], metric="abs")
    with pytest.raises(DataError, match="same points"):
        pair_modes([1.0], [1.0], shapes_a=np.ones((1, 3)), shapes_b=np.ones((1, 4)))
    # a non-finite mode of b is never paired
    assert pair_modes([10.0, 20.0], [np.nan, 20.5]).pairs == [(1, 1)]
