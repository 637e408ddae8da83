"""A second core for independent model evaluations: :class:`ForkWorker`.

The finite-difference Jacobian of the polish evaluates the model at ``n``
parameter vectors that do not depend on each other, and so do the
multi-start candidates.  On a 2-core machine (the goal of issue 14 item 8)
half of them run in a forked child process while the parent runs the other
half.  The child is forked once per worker (after the model, its compiled
kernels and caches are loaded: nothing is pickled but the inputs and the
results), so the cost of a map is two pipe messages.

Each value is computed by the same function on the same input as in the
sequential loop, so the results are the same numbers (no reduction across
items, results returned in input order).  Without ``os.fork`` (Windows),
outside the main thread (a dask worker's task, a thread pool), in a daemonic
process (no children allowed), with one CPU, on a busy machine (no idle
core: :data:`LOAD_MARGIN`), unless ``EMATK_WORKERS=2`` asks for it (the default is sequential:
:func:`parallel_available`), or when the child fails, :meth:`ForkWorker.map` runs sequentially in the
parent.
"""

from __future__ import annotations

import os
import pickle
import traceback
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["ForkWorker", "ForkedCall", "parallel_available", "task_fork_available"]


def _n_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: A child is forked only while fewer than this many other tasks are running (Linux: the runnable count
#: of ``/proc/loadavg`` minus this process, at the moment of the fork; elsewhere the 1-minute load average
#: minus 1) per spare CPU: on a busy machine there is no idle core, and the child's evaluations cost more
#: CPU than the parent's (its model caches miss: measured on measurements/, the child spent 1.7-1.9 s CPU on
#: what saved the parent 0.7-1.0 s).  ``EMATK_WORKERS=2`` forks regardless.
LOAD_MARGIN = 0.5


def _others_running() -> float:
    """Tasks running now besides this one (``/proc/loadavg``'s runnable count - 1; else the load average - 1)."""
    try:
        with open("/proc/loadavg", encoding="ascii") as fh:
            return float(fh.read().split()[3].split("/")[0]) - 1.0
    except (OSError, IndexError, ValueError):
        try:
            return os.getloadavg()[0] - 1.0
        except OSError:  # pragma: no cover - no load figure: assume idle
            return 0.0


def parallel_available() -> bool:
    """Whether :class:`ForkWorker` forks a child: only with ``EMATK_WORKERS=2`` (opt-in), fork, >= 2 CPUs, the
    main thread, not a daemonic process.

    Opt-in because it did not pay: on the quiet 2-core machine (load 1-2) ``ematk update
    measurements/beam_fig4_frf.uff`` took 6.8 s wall / 8.6 s CPU forked against 5.9-6.4 s wall / 6.0-6.4 s CPU
    sequential (the child's model caches miss, so its half of the evaluations costs about twice the parent's).
    """
    env = os.environ.get("EMATK_WORKERS", "").strip()
    if env != "2":
        return False
    if not hasattr(os, "fork") or _n_cpus() < 2:
        return False
    if env != "2" and _others_running() > _n_cpus() - 1 - LOAD_MARGIN:
        return False
    import multiprocessing
    import threading

    # only from the main thread (a task of a dask worker or of a thread pool runs in another thread: forking a
    # process whose other threads may hold locks is not safe) and not in a daemonic process (no children)
    return threading.current_thread() is threading.main_thread() and not multiprocessing.current_process().daemon


def task_fork_available() -> bool:
    """Whether :class:`ForkedCall` forks: fork, >= 2 CPUs, an idle core now, the main thread, not a daemonic process.

    For whole tasks (a candidate law's fit, 0.5-1 s; a sub-band refit), unlike :class:`ForkWorker`'s
    single model evaluations (milliseconds, opt-in): the child starts with every cache of the parent
    at the moment of the fork, and one pipe message each way costs about 1 ms against the task's
    hundreds.  ``EMATK_WORKERS=1`` never forks, ``EMATK_WORKERS=2`` forks without the idle-core test
    (:data:`LOAD_MARGIN`).
    """
    env = os.environ.get("EMATK_WORKERS", "").strip()
    if env == "1" or not hasattr(os, "fork") or _n_cpus() < 2:
        return False
    if env != "2" and _others_running() > _n_cpus() - 1 - LOAD_MARGIN:
        return False
    import multiprocessing
    import threading

    # only with no other Python thread alive (a lock held by another thread at the fork stays held in the
    # child: a progress bar's monitor, a dask thread), from the main thread, not in a daemonic process
    return (threading.active_count() == 1 and threading.current_thread() is threading.main_thread()
            and not multiprocessing.current_process().daemon)


#: :meth:`ForkedCall.result` waits for the child at most this factor times the time since the fork (and at
#: least :data:`CHILD_WAIT_MIN_S`); then the child is ended and the value computed in the caller.
CHILD_WAIT_FACTOR = 10.0
CHILD_WAIT_MIN_S = 60.0


def _fork(body: Callable[[Any], None], duplex: bool) -> tuple[Any, int] | None:
    """Fork a child that runs ``body(its pipe end)`` and exits; returns ``(the parent's pipe end, pid)``, or None.

    The parent keeps its own end only (the child's is closed here, so a dead child reads as EOF); the child
    never returns into the caller's code (``os._exit``, 1 on any exception).
    """
    import multiprocessing

    try:
        parent, child = multiprocessing.get_context("fork").Pipe(duplex=duplex)
        pid = os.fork()
    except (OSError, ValueError):  # pragma: no cover - no fork possible now
        return None
    if pid == 0:  # pragma: no cover - the child
        code = 0
        try:
            parent.close()
            body(child)
        except BaseException:  # noqa: BLE001 - the child never returns into the parent's code
            code = 1
        finally:
            os._exit(code)
    child.close()
    return parent, pid


def _reap(pid: int | None, kill: bool) -> None:
    """Wait for child ``pid`` (None: nothing), ended first with SIGKILL when ``kill``."""
    if pid is None:
        return
    if kill:
        try:
            os.kill(pid, 9)
        except (ProcessLookupError, PermissionError):
            pass
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:  # pragma: no cover
        pass


def _close_quietly(self) -> None:  # pragma: no cover - a worker's __del__ at interpreter shutdown
    try:
        self.close()
    except Exception:  # noqa: BLE001 - interpreter shutdown
        pass


class ForkedCall:
    """``fn()`` in a forked child while the caller goes on; :meth:`result` waits for it.

    Without an idle core (:func:`task_fork_available`), or when the fork or the child fails before it
    answers (or does not answer within :data:`CHILD_WAIT_FACTOR` times the time since the fork),
    :meth:`result` calls ``fn()`` in the caller: the same value either way (``fn`` is run on the
    parent's state at the moment of the fork; nothing it changes in the child reaches the parent but
    its return value, which must pickle).  An exception of ``fn`` in the child is raised by
    :meth:`result`.  Use as a context manager, or call :meth:`result` (or :meth:`close`) exactly once.

    Parameters
    ----------
    fn : callable
        ``() -> result``.
    """

    def __init__(self, fn: Callable[[], Any]) -> None:
        self.fn = fn
        self._conn = None
        self._pid = None
        self._t0 = 0.0
        self._done = False
        self._value: Any = None
        if task_fork_available():
            self._start()

    def __enter__(self) -> "ForkedCall":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    @property
    def forked(self) -> bool:
        """Whether a child is computing ``fn()``."""
        return self._conn is not None

    def _start(self) -> None:
        def answer(conn) -> None:  # pragma: no cover - runs in the forked child
            os.environ["TQDM_DISABLE"] = "1"  # the caller's progress bars only (no two bars on one terminal)
            try:
                msg = ("ok", self.fn())
            except Exception as exc:  # noqa: BLE001 - sent back and raised in the parent
                msg = ("err", exc)
            try:
                data = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - a value or an exception that does not pickle
                data = pickle.dumps(("err", RuntimeError(traceback.format_exc())))
            conn.send_bytes(data)

        forked = _fork(answer, duplex=False)
        if forked is None:  # pragma: no cover - no fork possible now
            return
        self._conn, self._pid = forked
        import time

        self._t0 = time.monotonic()

    def result(self) -> Any:
        """``fn()``'s value (from the child, or computed now); raises what ``fn`` raised."""
        if self._done:
            return self._value
        msg = None
        if self._conn is not None:
            import time

            wait = max(CHILD_WAIT_MIN_S, CHILD_WAIT_FACTOR * (time.monotonic() - self._t0))
            try:
                if self._conn.poll(wait):  # a child that hangs (a lock it inherited) is not waited for forever
                    # the parent's own pickle of the child's answer (our process, our code): not file data
                    msg = pickle.loads(self._conn.recv_bytes())
            except (EOFError, OSError, pickle.UnpicklingError):
                msg = None
            self.close()
        if msg is None:
            msg = ("ok", self.fn())
        self._done = True
        kind, val = msg
        if kind == "err":
            raise val
        self._value = val
        return val

    def close(self) -> None:
        """Stop waiting: close the pipe, end and reap the child (idempotent)."""
        conn, pid = self._conn, self._pid
        self._conn = self._pid = None
        if conn is not None:
            conn.close()
        _reap(pid, kill=True)

    __del__ = _close_quietly  # safety net


def _child_loop(conn, fn) -> None:  # pragma: no cover - runs in the forked child
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            break
        if msg is None:
            break
        out = []
        try:
            for x in msg:
                try:
                    out.append(("ok", fn(x)))
                except Exception as exc:  # noqa: BLE001 - sent back and raised in the parent
                    try:
                        pickle.dumps(exc)
                        out.append(("err", exc))
                    except Exception:  # noqa: BLE001 - an exception that does not pickle
                        out.append(("err", RuntimeError(traceback.format_exc())))
            conn.send(out)
        except (BrokenPipeError, OSError):
            break


class ForkWorker:
    """Evaluate ``fn`` over lists of inputs, the second half in a forked child.

    Parameters
    ----------
    fn : callable
        ``input -> result``; inputs and results must pickle (dicts of floats, arrays).
    tasks : bool
        The inputs are whole tasks (local fits): fork when a core is idle (:func:`task_fork_available`)
        instead of only on ``EMATK_WORKERS=2`` (:func:`parallel_available`, for single evaluations).

    Notes
    -----
    Use as a context manager (or call :meth:`close`): the child exits when the
    worker closes or the parent exits.
    """

    def __init__(self, fn: Callable[[Any], Any], tasks: bool = False) -> None:
        self.fn = fn
        self._conn = None
        self._pid = None
        self._broken = not (task_fork_available() if tasks else parallel_available())

    def __enter__(self) -> "ForkWorker":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _start(self) -> bool:
        if self._broken:
            return False
        if self._conn is not None:
            return True
        forked = _fork(lambda conn: _child_loop(conn, self.fn), duplex=True)
        if forked is None:  # pragma: no cover - no fork possible now
            self._broken = True
            return False
        self._conn, self._pid = forked
        return True

    def map(self, items: Sequence[Any]) -> list[Any]:
        """``[fn(x) for x in items]``, the last ``len(items) // 2`` computed by the child."""
        items = list(items)
        n_child = len(items) // 2
        if n_child == 0 or not self._start():
            return [self.fn(x) for x in items]
        n_parent = len(items) - n_child
        try:
            self._conn.send(items[n_parent:])
        except (BrokenPipeError, OSError, pickle.PicklingError, TypeError, AttributeError):
            self._fail()
            return [self.fn(x) for x in items]
        try:
            first = [self.fn(x) for x in items[:n_parent]]
        finally:  # the child's answer is always read (an error here must not leave it in the pipe)
            try:
                rest = self._conn.recv()
            except (EOFError, OSError):
                self._fail()
                rest = None
        if rest is None:
            rest = [("ok", self.fn(x)) for x in items[n_parent:]]
        out = list(first)
        for kind, val in rest:
            if kind == "err":
                raise val
            out.append(val)
        return out

    def _fail(self) -> None:
        self.close()
        self._broken = True

    def close(self) -> None:
        """Stop the child (idempotent)."""
        conn, pid = self._conn, self._pid
        self._conn = self._pid = None
        if conn is not None:
            try:
                conn.send(None)
            except (BrokenPipeError, OSError):
                pass
            conn.close()
        _reap(pid, kill=False)

    __del__ = _close_quietly  # safety net
