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


# ----------------------------------------------------------------------------------------- ForkedCall
def _task(x):
    if x == 13:
        raise UpdateError("thirteen")
    return np.cos(np.arange(200) * x), os.getpid()


def test_forked_call_value_pid_and_errors(monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "2")  # fork without the idle-core test
    assert parallel.task_fork_available() == (hasattr(os, "fork") and parallel._n_cpus() >= 2)
    with parallel.ForkedCall(lambda: _task(0.3)) as call:
        mine = _task(0.7)  # the caller goes on meanwhile
        value, pid = call.result()
        assert call.result()[1] == pid  # a second call returns the same value
    np.testing.assert_array_equal(value, _task(0.3)[0])
    assert mine[1] == os.getpid()
    if parallel.task_fork_available():
        assert pid != os.getpid()
    with parallel.ForkedCall(lambda: _task(13)) as call, pytest.raises(UpdateError, match="thirteen"):
        call.result()


def test_forked_call_sequential_when_asked_and_child_death(monkeypatch):
    monkeypatch.setenv("EMATK_WORKERS", "1")
    assert not parallel.task_fork_available()
    with parallel.ForkedCall(lambda: _task(0.5)) as call:
        assert not call.forked
        assert call.result()[1] == os.getpid()
    # a child that dies before it answers: the value is computed in the caller
    monkeypatch.setenv("EMATK_WORKERS", "2")
    if not parallel.task_fork_available():
        pytest.skip("no fork on this platform")  # pragma: no cover
    calls = []

    def dies():
        calls.append(os.getpid())
        if len(calls) == 1 and os.getpid() != parent:
            os._exit(3)
        return "done"

    parent = os.getpid()
    with parallel.ForkedCall(dies) as call:
        assert call.forked
        assert call.result() == "done"
    assert calls == [parent]  # the child's call happened in the child; the parent's own here


def test_forked_call_no_idle_core(monkeypatch):
    monkeypatch.delenv("EMATK_WORKERS", raising=False)
    monkeypatch.setattr(parallel, "_others_running", lambda: 5.0)  # a busy machine
    assert not parallel.task_fork_available()
    monkeypatch.setattr(parallel, "_others_running", lambda: 0.0)
    assert parallel.task_fork_available() == (hasattr(os, "fork") and parallel._n_cpus() >= 2)


def test_forked_call_hung_child_and_other_threads(monkeypatch):
    import threading
    import time

    monkeypatch.setenv("EMATK_WORKERS", "2")
    if not parallel.task_fork_available():
        pytest.skip("no fork on this platform")  # pragma: no cover
    parent = os.getpid()

    def hangs_in_child():
        if os.getpid() != parent:
            time.sleep(60)  # e.g. a lock inherited from another thread
            return "the child's, after waiting for it"
        return "computed by the caller"

    monkeypatch.setattr(parallel, "CHILD_WAIT_MIN_S", 0.5)
    monkeypatch.setattr(parallel, "CHILD_WAIT_FACTOR", 1.0)
    with parallel.ForkedCall(hangs_in_child) as call:
        assert call.forked
        pid = call._pid
        assert call.result() == "computed by the caller"  # not waited for: the caller's own value
    with pytest.raises(ChildProcessError):  # the child was ended and reaped
        os.waitpid(pid, os.WNOHANG)
    # another Python thread alive: no fork (its locks would stay held in the child)
    stop = threading.Event()
    th = threading.Thread(target=stop.wait)
    th.start()
    try:
        assert not parallel.task_fork_available()
        with parallel.ForkedCall(lambda: os.getpid()) as call:
            assert not call.forked and call.result() == parent
    finally:
        stop.set()
        th.join()
