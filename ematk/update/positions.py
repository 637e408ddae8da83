"""Fitted support positions: widen the range when the optimum sits on its edge.

The identification fits ``x1``, ``x2`` within ``+-position_range`` of the
declared positions (:data:`~ematk.update.isolator.POSITION_RANGE_M`).  A
mount that really sits at or beyond that edge (the issue's own example is
5 mm off) puts the optimum on the bound, and the adequacy check then calls it
a runaway although the parameters are right (measured on the continuous-beam
virtual test, offsets +5.0 / -4.8 mm, range 5 mm: x1 = 54.9992 mm against
55.0 mm true, ``adequate: false`` "at a bound: x1").  The positions are
identifiable to < 1 um, so an edge optimum means the range was too small:
:func:`refit_positions` doubles it (up to :data:`POSITION_RANGE_MAX_M`) and
refits from the optimum until no position is on an edge.  An optimum still on
the edge at the largest range stays a runaway for the adequacy check.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["POSITION_RANGE_MAX_M", "EDGE_FRACTION", "positions_at_edge", "widen_position_bounds",
           "refit_positions"]

#: Largest half-width [m] the position range is widened to (the Fig. 4 mounts are 50 mm inside the ends).
POSITION_RANGE_MAX_M = 0.02
#: A position within this fraction of the range's width from an edge is on the edge [-].
EDGE_FRACTION = 0.01

_NAMES = ("x1", "x2")


def positions_at_edge(params: Any, values: dict[str, float], x_declared: Sequence[float], L: float,
                      fraction: float = EDGE_FRACTION) -> list[str]:
    """Names of the varied positions within ``fraction`` of an edge of their range (not at a beam end).

    Parameters
    ----------
    params : Parameters
        The fit's parameters (bounds ``min``/``max`` [m]).
    values : dict
        The optimum [m].
    x_declared : (float, float)
        Declared positions [m].
    L : float
        Beam length [m] (a bound at 0 or L is the beam's end, not the range's).
    fraction : float
        Edge tolerance as a fraction of the range's width [-].
    """
    out = []
    for name in _NAMES[: len(x_declared)]:
        if name not in params or not params[name].vary or name not in values:
            continue
        lo, hi = float(params[name].min), float(params[name].max)
        tol = fraction * (hi - lo)
        x = float(values[name])
        if (x - lo < tol and lo > 0.0) or (hi - x < tol and hi < L):
            out.append(name)
    return out


def widen_position_bounds(params: Any, x_declared: Sequence[float], half_width: float, L: float) -> Any:
    """A copy of ``params`` with ``x1``, ``x2`` bounded by ``declared +- half_width`` [m] (inside ``[0, L]``)."""
    p = params.copy()
    for name, x0 in zip(_NAMES, x_declared):
        if name in p and p[name].vary:
            p[name].set(min=max(0.0, float(x0) - half_width), max=min(float(L), float(x0) + half_width))
    return p


def refit_positions(fit: Callable[[Any, dict[str, float]], Any], params: Any, result: Any,
                    x_declared: Sequence[float], L: float, half_width: float,
                    max_half_width: float = POSITION_RANGE_MAX_M) -> tuple[Any, Any, float]:
    """Refit with a doubled position range while a position sits on its range's edge.

    Parameters
    ----------
    fit : callable
        ``fit(params, start_values) -> result`` (a local fit from ``start_values``).
    params : Parameters
        The parameters ``result`` was fitted with.
    result : UpdateResult
        Its fit (``values``).
    x_declared : (float, float)
        Declared positions [m].
    L : float
        Beam length [m].
    half_width : float
        The range's half-width [m] of ``params``.
    max_half_width : float
        Widest half-width [m].

    Returns
    -------
    (result, params, half_width)
        The last fit, its parameters and range (unchanged when no position was on an edge).
    """
    hw = float(half_width)
    while hw > 0 and hw < max_half_width and positions_at_edge(params, result.values, x_declared, L):
        hw = min(2.0 * hw, float(max_half_width))
        params = widen_position_bounds(params, x_declared, hw, L)
        result = fit(params, dict(result.values))
    return result, params, hw
