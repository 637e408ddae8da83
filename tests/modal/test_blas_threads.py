"""modal._blas: the estimators run with one OpenBLAS thread, and the count is restored after."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.modal import _blas


def test_one_thread_inside_and_the_count_is_restored():
    fns = _blas._openblas()
    if fns is None:
        pytest.skip("numpy is not linked to a bundled OpenBLAS (nothing to limit)")
    _, get_n = fns
    before = int(get_n())
    seen = []

    @_blas.one_thread
    def probe(data):
        seen.append(int(get_n()))
        return data.sum()

    assert probe(np.ones(10)) == 10.0
    assert seen == [1]
    assert int(get_n()) == before

    @_blas.one_thread
    def fails():
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        fails()
    assert int(get_n()) == before


def test_estimators_are_wrapped():
    from ematk.modal import global_rfp, lscf, rfp, selection

    for fn in (lscf.polymax, rfp, global_rfp, selection.select_modes, selection.linear_uncertainty):
        assert getattr(fn, "__wrapped__", None) is not None, fn.__name__
