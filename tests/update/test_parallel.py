"""ematk.update.parallel.ForkWorker: the same results as a loop, in input order, errors raised in the parent."""

import os

import numpy as np
import pytest

from ematk.errors import UpdateError
from ematk.update import parallel
from ematk.update.parallel import ForkWorker


def _f(x):
    if x == 13:
        raise UpdateError("thirteen")
    return np.sin(np.arange(50) * x), os.getpid()


def test_same_values_in_order_and_second_process(monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "2")  # fork even on a busy machine
    items = [0.1 * k for k in range(9)]
    with ForkWorker(_f) as w:
        got = w.map(items)
        again = w.map(items[:3])
    for x, (v, _) in zip(items, got):
        np.testing.assert_array_equal(v, _f(x)[0])
    assert [v[0].tolist() for v in again] == [v[0].tolist() for v in got[:3]]
    pids = {pid for _, pid in got}
    if parallel.parallel_available():
        assert len(pids) == 2 and os.getpid() in pids
    else:
        assert pids == {os.getpid()}


def test_child_error_is_raised_and_worker_stays_usable(monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "2")
    with ForkWorker(_f) as w:
        with pytest.raises(UpdateError, match="thirteen"):
            w.map([1.0, 2.0, 13, 4.0])  # 13 and 4.0 go to the child
        assert len(w.map([1.0, 2.0])) == 2
        with pytest.raises(UpdateError, match="thirteen"):
            w.map([13, 2.0])  # the parent's own error: the child's answer is still read
        np.testing.assert_array_equal(w.map([3.0, 5.0])[1][0], _f(5.0)[0])


def test_sequential_when_asked(monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "1")
    assert not parallel.parallel_available()
    with ForkWorker(_f) as w:
        assert {pid for _, pid in w.map([1.0, 2.0, 3.0])} == {os.getpid()}


def test_sequential_by_default(monkeypatch):
    # forking did not pay on the quiet 2-core machine (parallel_available's notes): opt-in only
    monkeypatch.delenv("EMATK_WORKERS", raising=False)
    assert not parallel.parallel_available()
