"""modal._blas: one OpenBLAS thread inside the ML pole update of small data, restored after."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.modal import _blas


def test_small_data_run_with_one_thread_and_the_count_is_restored():
    fns = _blas._openblas()
    if fns is None:
        pytest.skip("numpy is not linked to a bundled OpenBLAS (nothing to limit)")
    set_n, get_n = fns
    before = int(get_n())
    seen = {}

    @_blas.small_blas
    def probe(_, data):
        seen[data.size] = int(get_n())
        return data.sum()

    small = np.ones(10)
    big = np.ones(_blas.SMALL_BLAS_ELEMENTS)
    assert probe(None, small) == 10.0
    probe(None, big)
    assert seen[small.size] == 1
    assert seen[big.size] == before  # large problems keep numpy's threads
    assert int(get_n()) == before

    @_blas.small_blas
    def fails(_, data):
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        fails(None, small)
    assert int(get_n()) == before
