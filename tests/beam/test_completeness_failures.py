"""The completeness proof must fail loudly when a root is missing or found twice.

The root finder is sabotaged (one root dropped, or one root replaced by a copy of its
neighbour); ``exact_modes`` must then report ``complete=False`` and warn, never a
plausible-looking table with ``complete=True``.
"""

import numpy as np
import pytest

import ematk.beam.exact as ex
from ematk.beam import exact_modes, paper_setup
from ematk.errors import ModelWarning

SYSTEM = paper_setup(34.0, 7.2, 0.1, theta_deg=45.0)


def _sabotage(monkeypatch, change):
    orig_fast, orig_cont = ex._fast_roots, ex._continue

    def fast(lay, roots0, br, same):
        r, c, n = orig_fast(lay, roots0, br, same)
        return (r, c, n) if r is None else change(r, c, n)

    def cont(lay, roots0, same):
        return change(*orig_cont(lay, roots0, same))

    monkeypatch.setattr(ex, "_fast_roots", fast)
    monkeypatch.setattr(ex, "_continue", cont)


def test_intact_solution_is_complete_without_warning(recwarn):
    m = exact_modes(SYSTEM, n=10)
    assert m.complete
    assert not [w for w in recwarn if issubclass(w.category, ModelWarning)]


def test_dropped_root_is_detected(monkeypatch):
    _sabotage(monkeypatch, lambda r, c, n: (np.delete(r, 3), np.delete(c, 3), n))
    with pytest.warns(ModelWarning, match="NOT verified"):
        m = exact_modes(SYSTEM, n=10)
    assert not m.complete


def test_duplicated_root_is_detected(monkeypatch):
    def dup(r, c, n):
        r = r.copy()
        r[3] = r[2]  # two tracks on the same root, the true 4th root lost
        return r, c, n

    _sabotage(monkeypatch, dup)
    with pytest.warns(ModelWarning, match="NOT verified"):
        m = exact_modes(SYSTEM, n=10)
    assert not m.complete
    assert m.counts["max_residual"] > 1e-9
