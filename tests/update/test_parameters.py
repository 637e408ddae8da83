"""ematk.update.Parameters: the part of lmfit.Parameters' behaviour that ematk uses, checked against lmfit."""

import copy
import math
import pickle

import lmfit
import pytest

from ematk.errors import UpdateError
from ematk.update import Parameters


def _both():
    a, b = Parameters(), lmfit.Parameters()
    for p in (a, b):
        p.add("k", value=30.0, min=0.1, max=1e4)
        p.add("g", value=5.0, min=1e-3, max=1.0)  # clipped into the bounds
        p.add("r", value=2.0, min=5.0, max=1.0)  # bounds swapped
        p.add("t", value=1.0, vary=False)
        p.add("g2", expr="g")
        p.add("s", expr="2 * k + sqrt(r)")
    return a, b


def test_values_bounds_and_expressions_as_lmfit():
    a, b = _both()
    assert list(a) == list(b)
    for n in a:
        assert a[n].value == pytest.approx(b[n].value, rel=1e-15), n
        assert (a[n].min, a[n].max) == (b[n].min, b[n].max), n
        assert bool(a[n].vary) == bool(b[n].vary), n
    a["k"].value = 1e5  # clipped on set
    b["k"].value = 1e5
    assert a["k"].value == b["k"].value == 1e4
    a["k"].set(value=40.0, min=35.0)
    b["k"].set(value=40.0, min=35.0)
    a.update_constraints()
    assert a["s"].value == pytest.approx(b["s"].value, rel=1e-15) == 2 * 40.0 + math.sqrt(2.0)  # r = 2 within the swapped bounds [1, 5]
    assert a.valuesdict() == pytest.approx(b.valuesdict(), rel=1e-15)


def test_copy_and_pickle_are_independent():
    a, _ = _both()
    c = a.copy()
    c["k"].value = 99.0
    assert a["k"].value == 30.0
    d = copy.deepcopy(a)
    assert d.valuesdict() == a.valuesdict()
    e = pickle.loads(pickle.dumps(a))
    e["g"].value = 0.5
    e.update_constraints()
    assert e["g2"].value == 0.5 and a["g2"].value == 1.0


def test_to_lmfit_and_dumps_round_trip():
    a, _ = _both()
    back = lmfit.Parameters().loads(a.dumps())
    assert back.valuesdict() == pytest.approx(a.valuesdict(), rel=1e-15)
    assert back["g2"].expr == "g"


@pytest.mark.parametrize("expr", ["__import__('os')", "k.real", "open('x')", "[k]", "k if g else r"])
def test_expressions_are_arithmetic_only(expr):
    p = Parameters()
    p.add("k", value=1.0)
    with pytest.raises(UpdateError, match="expression"):
        p.add("x", expr=expr)


def test_min_equal_max_is_refused():
    with pytest.raises(UpdateError, match="min == max"):
        Parameters().add("k", value=1.0, min=2.0, max=2.0)
