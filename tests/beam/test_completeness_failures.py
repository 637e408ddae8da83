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
    m = exact_modes(SYSTEM, n_modes=10)
    assert m.complete
    assert not [w for w in recwarn if issubclass(w.category, ModelWarning)]


def test_dropped_root_is_detected(monkeypatch):
    _sabotage(monkeypatch, lambda r, c, n: (np.delete(r, 3), np.delete(c, 3), n))
    with pytest.warns(ModelWarning, match="NOT verified"):
        m = exact_modes(SYSTEM, n_modes=10)
    assert not m.complete


def test_duplicated_root_is_detected(monkeypatch):
    def dup(r, c, n):
        r = r.copy()
        r[3] = r[2]  # two tracks on the same root, the true 4th root lost
        return r, c, n

    _sabotage(monkeypatch, dup)
    with pytest.warns(ModelWarning, match="NOT verified"):
        m = exact_modes(SYSTEM, n_modes=10)
    assert not m.complete
    assert m.counts["max_residual"] > 1e-9


def test_copy_of_a_counted_unreturned_root_cannot_replace_a_missing_one(monkeypatch):
    """With f_max just below the 512 Hz mode the argument principle counts that mode but
    it is not returned.  A root finder that loses the 194 Hz mode and finds the 512 Hz
    one twice keeps 'found == argument count'; the residual test over every counted
    root (a repeated root needs as many null vectors as copies) must catch it."""
    full = exact_modes(SYSTEM, n_modes=12)
    f_max = 0.999 * full.f_hz[4]  # 512.5 Hz mode counted, not returned
    intact = exact_modes(SYSTEM, f_max=f_max)
    assert intact.complete and intact.counts["found"] == intact.n_modes + 1

    def lose_194_find_512_twice(r, c, n):
        r = r.copy()
        f = np.sqrt(np.abs(r))  # monotone in f: pick the roots by rank
        order = np.argsort(f)
        r[order[2]] = r[order[4]]
        return r, c, n

    _sabotage(monkeypatch, lose_194_find_512_twice)
    with pytest.warns(ModelWarning, match="NOT verified"):
        m = exact_modes(SYSTEM, f_max=f_max)
    assert not m.complete
    assert m.counts["found"] == round(m.counts["argument"])  # the counts alone agree
    assert m.counts["max_residual"] > 1e-9
