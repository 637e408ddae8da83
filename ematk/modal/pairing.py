"""The one mode-pairing function of ematk: :func:`pair_modes`.

Pairs the modes of a set ``a`` (e.g. test modes, or the modes tracked at the
previous step of a sweep) with those of a set ``b`` (model modes, another
estimator, the candidates of the next step) one-to-one, by frequency (or
complex eigenvalue) with an optional MAC criterion, by an optimal
assignment (Hungarian algorithm, :func:`scipy.optimize.linear_sum_assignment`).

Cost of pairing mode ``i`` of ``a`` with mode ``j`` of ``b``::

    cost_ij = f_weight * min(d_ij, f_cap) + mac_weight * (1 - MAC_ij)

with the frequency distance ``d_ij`` of ``metric``: ``"rel"``
``|b_j - a_i| / |a_i|`` or ``"log"`` ``|ln(b_j / a_i)|`` (the MAC term only
when shapes or a MAC matrix are given).  A pair is *allowed* when
``|b_j - a_i| / |a_i| <= rel_tol`` and (with a MAC) ``MAC_ij >= mac_min``.

* Without limits (``rel_tol = inf`` and no MAC limit), every mode of the
  smaller set is paired: the minimum-cost rectangular assignment.
* With limits, pairs that are not allowed are never formed, and a mode may
  stay unpaired: leaving a mode unpaired costs the largest cost an allowed
  pair can have (``f_weight * d(rel_tol) + mac_weight * (1 - mac_min)``), so
  a mode is never forced onto a far partner because the other set has
  fewer modes (a square problem with one dummy partner per mode).

The four pairings ematk had are calls of this function (tests in
``tests/modal/test_pairing.py`` reproduce each on its own test cases)::

    # ematk.update.objectives.pair_modes(f_test, f_model, mac_tm)
    pair_modes(f_test, f_model, mac=mac_tm, metric="log").index_a
    # ematk.report.compare.pair_modes(f_test, f_model, mac, max_rel_df=, min_mac=, mac_weight=)
    pair_modes(f_test, f_model, mac=mac, rel_tol=max_rel_df, mac_min=min_mac, mac_weight=mac_weight).pairs
    # ematk.beam.sweep._link: the assignment of tracked modes to candidates
    pair_modes(lam_pred, lam_cand, mac=M, f_weight=1e-3, f_cap=10.0).index_a
    # ModalTable.pair(other, max_df_rel=, min_mac=, mac_weight=) (distance relative to other)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["ModePairs", "pair_modes"]

#: cost of a pair that is not allowed (never chosen while an allowed alternative exists)
_BIG = 1e6
_METRICS = ("rel", "log")


@dataclass(frozen=True)
class ModePairs:
    """Result of :func:`pair_modes`.

    Attributes
    ----------
    pairs : list of (int, int)
        ``(index in a, index in b)`` of every pair, sorted by the index in ``a``.
    index_a : ndarray of int, shape (n_a,)
        Index in ``b`` of the partner of each mode of ``a`` (-1: unpaired).
    index_b : ndarray of int, shape (n_b,)
        Index in ``a`` of the partner of each mode of ``b`` (-1: unpaired).
    unpaired_a, unpaired_b : ndarray of int
        Modes of ``a`` / ``b`` without a partner.
    df_rel : ndarray, shape (n_pairs,)
        ``|b_j - a_i| / |a_i|`` of every pair [-].
    mac : ndarray, shape (n_pairs,) or None
        MAC of every pair [-] (None without shapes / MAC).

    Iterating over the result, ``len`` and indexing go over ``pairs``.
    """

    pairs: list
    index_a: np.ndarray
    index_b: np.ndarray
    unpaired_a: np.ndarray
    unpaired_b: np.ndarray
    df_rel: np.ndarray
    mac: np.ndarray | None

    def __iter__(self):
        return iter(self.pairs)

    def __len__(self) -> int:
        return len(self.pairs)

    def __getitem__(self, k):
        return self.pairs[k]


def _values(x: Any, name: str) -> np.ndarray:
    a = np.asarray(x)
    if a.ndim > 1:
        raise DataError(f"{name} must be one value per mode (1-D), got shape {a.shape}")
    a = a.reshape(-1)
    if np.iscomplexobj(a):
        a = a.astype(complex)
        if a.size and not np.all(np.isfinite(a)):
            raise DataError(f"{name}: eigenvalues must be finite to pair modes")
        return a
    try:
        a = a.astype(float)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name} must be numbers (frequencies [Hz] or eigenvalues), got {x!r}") from exc
    return a


def _mac_matrix(shapes_a, shapes_b, mac, n_a: int, n_b: int) -> np.ndarray | None:
    if mac is not None:
        if shapes_a is not None or shapes_b is not None:
            raise DataError("give either mac= or shapes_a=/shapes_b=, not both")
        m = np.asarray(mac, dtype=float)
        if m.shape != (n_a, n_b):
            raise DataError(f"mac must have shape ({n_a}, {n_b}) (modes of a, modes of b), got {m.shape}")
        return np.nan_to_num(m, nan=0.0)
    if shapes_a is None and shapes_b is None:
        return None
    if shapes_a is None or shapes_b is None:
        raise DataError("MAC pairing needs both shapes_a and shapes_b")
    from .mac import mac as _mac

    sa = np.asarray(shapes_a)
    sb = np.asarray(shapes_b)
    sa = sa[None, :] if sa.ndim == 1 else sa
    sb = sb[None, :] if sb.ndim == 1 else sb
    if sa.ndim != 2 or sb.ndim != 2 or sa.shape[0] != n_a or sb.shape[0] != n_b:
        raise DataError(f"shapes_a / shapes_b must be (n_modes, n_points) with {n_a} / {n_b} modes, "
                        f"got {sa.shape} / {sb.shape}")
    if sa.shape[1] != sb.shape[1]:
        raise DataError(f"shapes_a and shapes_b must be on the same points: {sa.shape[1]} vs {sb.shape[1]}")
    return np.nan_to_num(_mac(sa, sb, layout="modes_points"), nan=0.0)


def pair_modes(
    f_a: Any,
    f_b: Any,
    *,
    shapes_a: Any = None,
    shapes_b: Any = None,
    mac: Any = None,
    metric: str = "rel",
    rel_tol: float = np.inf,
    mac_min: float = 0.0,
    mac_weight: float = 1.0,
    f_weight: float = 1.0,
    f_cap: float = np.inf,
) -> ModePairs:
    """One-to-one pairing of two mode sets by frequency and optionally MAC (module docstring).

    Parameters
    ----------
    f_a : array_like, shape (n_a,)
        Natural frequencies [Hz] of set a (real, finite, > 0), or complex
        eigenvalues ``lambda^2`` [rad^2/s^2] (finite; distances
        ``|b - a| / max(|a|, 1e-300)``, so a rigid mode ``lambda^2 = 0`` pairs too).
        The relative distance is taken relative to ``a``.
    f_b : array_like, shape (n_b,)
        The same quantity for set b (non-finite values are never paired).
    shapes_a, shapes_b : array_like, shape (n_a, n_points) / (n_b, n_points), optional
        Mode shapes on the same points, one row per mode (any unit); the
        MAC (:func:`ematk.modal.mac.mac`) enters the cost.
    mac : array_like, shape (n_a, n_b), optional
        A MAC matrix instead of the shapes [-] (NaN counts as 0).
    metric : {"rel", "log"}
        Frequency distance in the cost: ``|b - a| / |a|`` or ``|ln(b / a)|``
        (``"log"`` needs real positive values).
    rel_tol : float
        Largest relative difference ``|b - a| / |a|`` of a pair [-]
        (default: no limit).
    mac_min : float
        Smallest MAC of a pair [-] (used only with shapes / a MAC).
    mac_weight : float
        Weight of ``1 - MAC`` in the cost [-].
    f_weight : float
        Weight of the frequency distance in the cost [-] (small: pairing by
        shape, the frequency breaks ties).
    f_cap : float
        The frequency distance in the cost is capped at this value [-].

    Returns
    -------
    ModePairs
        ``pairs`` (sorted by the index in ``a``), ``index_a``/``index_b``
        (-1 = unpaired), the unpaired modes, ``df_rel`` and ``mac`` of the pairs.

    Raises
    ------
    DataError
        Frequencies of ``a`` not finite and > 0 (or eigenvalues not
        finite), shapes or MAC of the wrong shape, an unknown metric or a
        negative tolerance/weight.
    """
    from scipy.optimize import linear_sum_assignment

    if metric not in _METRICS:
        raise DataError(f"metric must be one of {_METRICS}, got {metric!r}")
    for name, v in (("rel_tol", rel_tol), ("mac_weight", mac_weight), ("f_weight", f_weight),
                    ("f_cap", f_cap)):
        if not (float(v) >= 0):
            raise DataError(f"{name} must be >= 0, got {v!r}")
    a = _values(f_a, "f_a")
    b = _values(f_b, "f_b")
    n_a, n_b = a.size, b.size
    M = _mac_matrix(shapes_a, shapes_b, mac, n_a, n_b)
    empty = ModePairs([], np.full(n_a, -1), np.full(n_b, -1), np.arange(n_a), np.arange(n_b),
                      np.zeros(0), None if M is None else np.zeros(0))
    if n_a == 0 or n_b == 0:
        return empty
    if np.iscomplexobj(a) or np.iscomplexobj(b):
        if metric == "log":
            raise DataError("metric='log' needs real frequencies > 0")
        a, b = a.astype(complex), b.astype(complex)
        scale = np.maximum(np.abs(a), 1e-300)  # a zero eigenvalue (rigid mode) is paired too
    else:
        if not np.all(np.isfinite(a) & (a > 0)):
            raise DataError("f_a: frequencies must be finite and > 0 Hz to pair modes")
        scale = a
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        rel = np.abs(b[None, :] - a[:, None]) / scale[:, None]
        if metric == "log":
            dist = np.abs(np.log(b[None, :] / a[:, None]))
            d_tol = max(abs(np.log1p(rel_tol)), abs(np.log1p(-rel_tol)) if rel_tol < 1 else np.inf)
        else:
            dist = rel
            d_tol = float(rel_tol)
    finite = np.isfinite(rel) & np.isfinite(dist)
    rel = np.where(finite, rel, np.inf)
    cost = f_weight * np.minimum(np.where(finite, dist, np.inf), f_cap)
    if M is not None:
        cost = cost + mac_weight * (1.0 - M)
    allowed = finite & (rel <= rel_tol)
    mac_limited = M is not None and mac_min > 0
    if mac_limited:
        allowed &= M >= mac_min
    cost = np.where(allowed, cost, _BIG)
    limited = np.isfinite(rel_tol) or mac_limited
    if not limited and allowed.all():
        rows, cols = linear_sum_assignment(cost)
    else:
        # square problem with a dummy partner per mode: leaving a mode unpaired costs `limit`
        limit = f_weight * min(d_tol, f_cap) + (mac_weight * (1.0 - mac_min) if M is not None else 0.0)
        if not np.isfinite(limit):
            limit = 0.25 * _BIG  # no limit: pair every allowed mode that can be
        full = np.full((n_a + n_b, n_b + n_a), _BIG)
        full[:n_a, :n_b] = cost
        full[:n_a, n_b:] = limit
        full[n_a:, :n_b] = limit
        full[n_a:, n_b:] = 0.0
        rows, cols = linear_sum_assignment(full)
        keep = (rows < n_a) & (cols < n_b)
        rows, cols = rows[keep], cols[keep]
    ok = allowed[rows, cols]
    rows, cols = rows[ok], cols[ok]
    order = np.argsort(rows, kind="stable")
    rows, cols = rows[order], cols[order]
    index_a = np.full(n_a, -1)
    index_b = np.full(n_b, -1)
    index_a[rows] = cols
    index_b[cols] = rows
    return ModePairs(
        pairs=[(int(i), int(j)) for i, j in zip(rows, cols)],
        index_a=index_a,
        index_b=index_b,
        unpaired_a=np.flatnonzero(index_a < 0),
        unpaired_b=np.flatnonzero(index_b < 0),
        df_rel=rel[rows, cols],
        mac=None if M is None else M[rows, cols],
    )
