"""Fitted support positions on the edge of their range are refitted with a wider range (ematk.update.positions)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ematk.beam import Beam
from ematk.update.isolator import IsolatorBuilder
from ematk.update.positions import POSITION_RANGE_MAX_M, positions_at_edge, refit_positions

L = float(Beam.paper().L)
XS = (0.05, L - 0.05)


def _params(r=0.005):
    b = IsolatorBuilder(x_force=[0.0], x_response=[0.1], x_supports=XS, position_range=r)
    return b.default_params()


def _bounded_fit(truth):
    """A fit whose optimum is the truth clipped to the bounds (what a local fit does on a convex misfit)."""
    calls = []

    def fit(params, start):
        calls.append((params["x1"].min, params["x1"].max))
        v = dict(start)
        for n, x in truth.items():
            v[n] = float(np.clip(x, params[n].min, params[n].max))
        return SimpleNamespace(values=v)

    return fit, calls


def test_edge_detection():
    p = _params()
    assert positions_at_edge(p, {"x1": 0.05, "x2": XS[1]}, XS, L) == []
    assert positions_at_edge(p, {"x1": 0.054999, "x2": XS[1] - 0.00499}, XS, L) == ["x1", "x2"]
    fixed = IsolatorBuilder(x_force=[0.0], x_response=[0.1], x_supports=XS, position_range=0.005).default_params(
        fixed_positions=True)
    assert positions_at_edge(fixed, {"x1": 0.055, "x2": XS[1]}, XS, L) == []


def test_range_doubles_until_the_optimum_is_inside():
    truth = {"x1": 0.05 + 0.008, "x2": XS[1] - 0.007}
    fit, calls = _bounded_fit(truth)
    p = _params()
    first = fit(p, {"x1": XS[0], "x2": XS[1]})
    res, p2, hw = refit_positions(fit, p, first, XS, L, 0.005)
    assert hw == 0.01 and len(calls) == 2  # one widening: 5 -> 10 mm holds 8 and 7 mm
    assert abs(res.values["x1"] - truth["x1"]) < 1e-12 and abs(res.values["x2"] - truth["x2"]) < 1e-12
    assert positions_at_edge(p2, res.values, XS, L) == []


def test_a_position_beyond_the_largest_range_stays_on_the_edge():
    truth = {"x1": 0.05 + 0.03, "x2": XS[1]}
    fit, calls = _bounded_fit(truth)
    p = _params()
    res, p2, hw = refit_positions(fit, p, fit(p, {"x1": XS[0], "x2": XS[1]}), XS, L, 0.005)
    assert hw == POSITION_RANGE_MAX_M
    assert positions_at_edge(p2, res.values, XS, L) == ["x1"]  # still a runaway for the adequacy check


def test_mounts_beyond_the_default_range_are_found_end_to_end():
    # independent continuous-beam virtual test; the mounts 8 / -7 mm off (the default range is +-5 mm)
    from ematk.simulate import MEASUREMENT_LAW
    from ematk.update import identify_supports
    from ematk.virtual_test import virtual_fig4_frf

    frf = virtual_fig4_frf(law=dict(MEASUREMENT_LAW), offsets_m=(0.008, -0.007), seed=3)
    r = identify_supports(frf, support_law="fractional", n_fit_lines=400)
    assert abs(r.x_supports_m[0] - (XS[0] + 0.008)) < 2e-5
    assert abs(r.x_supports_m[1] - (XS[1] - 0.007)) < 2e-5
    assert r.adequate is True
