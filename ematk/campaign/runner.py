"""Run a campaign: many files through :func:`ematk.campaign.identify.identify` on dask.distributed.

:func:`run_campaign` expands the inputs, skips the files already identified
with the same input bytes and options, submits the others as one dask task
per file (on a :class:`distributed.LocalCluster` of single-threaded worker
processes, or on an existing cluster given by its scheduler address), writes
each finished file to ``DIR/results.jsonl`` as it arrives and finally the
campaign report ``DIR/summary.csv`` and ``DIR/summary.html``.

Failure handling:

* a file ematk cannot identify (unreadable, malformed, inconsistent options,
  ...) raises an :class:`ematk.errors.EmatkError` inside the task; the task
  returns an ``error`` row with that one-line message;
* a worker lost mid-task (killed, crashed, out of memory, machine gone): the
  scheduler re-runs the task on another worker (up to
  ``distributed.scheduler.allowed-failures`` times, default 3, then the file
  gets an ``error`` row ``KilledWorker``);
* any other exception in a task is retried ``retries`` times (dask
  ``retries=``) and then recorded as an ``error`` row;
* interrupt and rerun: the finished rows are already on disk; files whose
  SHA-256 and options hash match an ``ok`` / ``inadequate`` row are skipped
  (``error`` rows are always re-run).

The workers read the files by absolute path: on a multi-machine cluster the
files and the output folder must be on a file system that the client and
every worker see under the same path.
"""

from __future__ import annotations

import glob
import logging
import os
import socket
import sys
import time
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import DataError, EmatkError
from .identify import _num, identify, normalise_options
from .results import ResultsLog, campaign_lock, error_row, make_row, options_sha256, sha256_file

__all__ = ["WORKER_CONFIG", "WORKER_ENV", "expand_inputs", "run_campaign", "run_job"]

#: Environment of the local worker processes: one BLAS thread each (many small products; the
#: workers already use the cores).
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: dask configuration of the local workers.
#:
#: * dask's nannies start workers with ``MALLOC_TRIM_THRESHOLD_=65536``: glibc then returns freed
#:   memory to the system at every turn, and the many short-lived numpy arrays of a model evaluation
#:   cost an mmap/munmap and page faults each (measured: one identification 3.5 s -> 10-14 s wall,
#:   system time x10).  The workers keep the thread limits of dask's default but not that variable.
#: * A task runs for seconds to minutes of pure computation: the statistical profiler (a stack sample
#:   every 10 ms), the GIL monitor and the fast event-loop ticks only take the GIL from it.
#:
#: For workers started with ``dask worker`` see docs/batch.md.
WORKER_CONFIG = {
    "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1},
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def expand_inputs(patterns: Iterable[str | os.PathLike]) -> tuple[list[tuple[str, str]], list[str]]:
    """Expand files and glob patterns, in the order given, without duplicates.

    Parameters
    ----------
    patterns : iterable of str or path-like
        File names and glob patterns (``*``, ``?``, ``[...]``, ``**`` recursive).

    Returns
    -------
    files : list of (str, str)
        ``(name as given or matched, absolute path)``; a plain name that does
        not exist is kept (it becomes an ``error`` row).
    unmatched : list of str
        Glob patterns that matched no file.
    """
    files: dict[str, str] = {}
    unmatched = []
    for pat in patterns:
        pat = os.fspath(pat)
        if glob.has_magic(pat):
            hits = sorted(p for p in glob.glob(pat, recursive=True) if os.path.isfile(p))
            if not hits:
                unmatched.append(pat)
        else:
            hits = [pat]
        for h in hits:
            files.setdefault(os.path.abspath(h), h)
    return [(name, path) for path, name in files.items()], unmatched


_MALLOC_TUNED = False


def _tune_malloc() -> None:
    """Undo a small ``MALLOC_TRIM_THRESHOLD_`` in this process (glibc ``mallopt``), once.

    dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (unless
    configured otherwise, see :data:`WORKER_CONFIG`).  Setting it also freezes
    glibc's mmap threshold at 128 kiB, so every larger numpy temporary is an
    mmap/munmap with page faults: an identification took 3-4x longer.  This
    restores thresholds like glibc's adaptive maximum (32 MiB mmap, 64 MiB
    trim) in a worker started with that variable, e.g. by ``dask worker``.
    """
    global _MALLOC_TUNED
    if _MALLOC_TUNED:
        return
    _MALLOC_TUNED = True
    if not os.environ.get("MALLOC_TRIM_THRESHOLD_") or not sys.platform.startswith("linux"):
        return
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3  # <malloc.h>
        libc.mallopt(m_mmap_threshold, 32 * 1024 * 1024)
        libc.mallopt(m_trim_threshold, 64 * 1024 * 1024)
    except (OSError, AttributeError):  # not glibc: nothing to undo
        pass


def run_job(file: str, path: str, options: Mapping[str, Any], options_hash: str) -> dict[str, Any]:
    """Identify one file (the task a worker runs); returns its results row.

    An :class:`~ematk.errors.EmatkError` becomes an ``error`` row; any other
    exception propagates (dask retries the task).
    """
    _tune_malloc()
    t0, c0 = time.perf_counter(), os.times()
    extra = {"host": socket.gethostname(), "pid": os.getpid()}
    try:
        sha = sha256_file(path)
    except EmatkError as exc:
        return error_row(file, path, str(exc), error_type=type(exc).__name__, options_hash=options_hash,
                         extra=extra)
    try:
        ident = identify(path, options, progress=False)
    except EmatkError as exc:
        extra["elapsed_s"] = time.perf_counter() - t0
        return error_row(file, path, str(exc), error_type=type(exc).__name__, input_sha256=sha,
                         options_hash=options_hash, extra=extra)
    c1 = os.times()
    extra.update({"band_hz": [_num(v) for v in ident.band_hz], "elapsed_s": time.perf_counter() - t0,
                  "cpu_s": (c1.user - c0.user) + (c1.system - c0.system)})
    return make_row(file, path, ident.record, input_sha256=sha, options_hash=options_hash, extra=extra)


def _start_client(workers: int, scheduler: str | None):
    """(client, cluster or None) for a new LocalCluster or an existing scheduler."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="30s"), None
        except (OSError, TimeoutError) as exc:
            raise DataError(f"cannot connect to the dask scheduler {scheduler!r}: {exc}") from exc
    if int(workers) < 1:
        raise DataError(f"--workers {workers}: need at least one worker")
    os.environ.update({k: os.environ.get(k, v) for k, v in WORKER_ENV.items()})
    with dask.config.set(WORKER_CONFIG):  # the nannies keep this configuration for restarted workers
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.ERROR, env=dict(WORKER_ENV))
    try:
        return Client(cluster), cluster
    except BaseException:
        cluster.close()
        raise


def _task_error_row(file: str, path: str, exc: BaseException, options_hash: str, sha: str | None) -> dict:
    from distributed import KilledWorker

    if isinstance(exc, KilledWorker):
        msg = ("the worker processing this file died on every attempt (crash, out of memory or lost "
               f"machine): {exc}")
    else:
        msg = f"{type(exc).__name__}: {exc}"
    return error_row(file, path, msg, error_type=type(exc).__name__, input_sha256=sha, options_hash=options_hash)


def run_campaign(
    inputs: Sequence[str | os.PathLike],
    out_dir: str | os.PathLike,
    options: Mapping[str, Any] | None = None,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool | None = None,
    retries: int = 2,
    force: bool = False,
    job: Callable[..., dict] | None = None,
    report: bool = True,
    joint: bool = False,
) -> dict[str, Any]:
    """Identify every input file on dask.distributed; write results and the campaign report.

    Parameters
    ----------
    inputs : sequence of str or path-like
        Files and glob patterns (see :func:`expand_inputs`).
    out_dir : path-like
        Campaign folder: ``results.jsonl``, ``summary.csv``, ``summary.html``.
    options : mapping, optional
        ``ematk update`` options (missing ones take the CLI defaults).
    workers : int
        Worker processes of the LocalCluster (one thread each); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running dask scheduler, e.g. ``tcp://scheduler-host:8786``.
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).
    retries : int
        Re-runs of a task that raised an exception other than an EmatkError.
    force : bool
        Re-run every file, also the unchanged ones.
    job : callable, optional
        Task function with the signature of :func:`run_job` (tests inject faults with it).
    report : bool
        Write ``summary.csv`` and ``summary.html``.
    joint : bool
        Also the joint identification across the tests (:func:`ematk.campaign.joint.joint_estimate`):
        ``DIR/joint.json``, a section of ``summary.html`` and the summary's ``joint`` key.

    Returns
    -------
    dict
        The campaign summary printed by ``ematk batch --json``: ``files``,
        ``ran``, ``skipped``, ``ok``, ``inadequate``, ``error``, ``outliers``,
        ``errors``, output paths, ``options_sha256`` and ``wall_time_s``.
        ``ok + inadequate + error == files`` (skipped files count with their
        stored status) and ``ran + skipped == files``.

    Raises
    ------
    DataError
        No input file, an unknown option, a folder that cannot be written,
        another campaign writing the same folder, or no scheduler at ``scheduler``.
    """
    t0 = time.perf_counter()
    opts = normalise_options(options)
    ohash = options_sha256(opts)
    files, unmatched = expand_inputs(inputs)
    if not files:
        raise DataError("no input file" + (f" (no match for {', '.join(map(repr, unmatched))})" if unmatched else ""))
    job = job or run_job
    if progress is None:
        progress = sys.stderr.isatty()
    out = Path(out_dir)
    with campaign_lock(out):
        log = ResultsLog(out)
        order = [p for _, p in files]
        log.compact(order)  # drops a torn tail before anything is appended
        todo, skipped, unreadable = [], 0, 0
        for name, path in files:
            try:
                sha = sha256_file(path)
            except EmatkError as exc:  # missing or unreadable here: an error row, no task
                log.append(error_row(name, path, str(exc), error_type=type(exc).__name__, options_hash=ohash))
                unreadable += 1
                continue
            prev = log.rows.get(path)
            if (not force and prev is not None and prev.get("status") in ("ok", "inadequate")
                    and prev.get("input_sha256") == sha and prev.get("options_sha256") == ohash):
                if prev.get("file") != name:
                    prev = dict(prev, file=name)
                    log.rows[path] = prev
                skipped += 1
                continue
            todo.append((name, path, sha))
        counts = {"done": 0, "failed": 0}
        try:
            if todo:
                _run_tasks(todo, log, opts, ohash, job, workers=workers, scheduler=scheduler,
                           progress=bool(progress), retries=retries, counts=counts)
        finally:
            log.compact(order)
            rows = [log.rows[p] for p in order if p in log.rows]
            summary = {
                "out": os.fspath(out),
                "files": len(files),
                "ran": len(todo) + unreadable,
                "skipped": skipped,
                "ok": sum(r.get("status") == "ok" for r in rows),
                "inadequate": sum(r.get("status") == "inadequate" for r in rows),
                "error": sum(r.get("status") == "error" for r in rows),
                "unmatched_patterns": unmatched,
                "errors": [{"file": r["file"], "error": r.get("error")} for r in rows if r.get("status") == "error"],
                "results": os.fspath(log.path),
                "options_sha256": ohash,
            }
            joint_result = None
            if joint:
                from .report import write_joint

                joint_result = write_joint(rows, out)
                summary["joint"] = joint_result
            if report:
                from .report import write_reports

                summary.update(write_reports(rows, out, options=opts, joint=joint_result))
            summary["wall_time_s"] = time.perf_counter() - t0
    return summary


def _run_tasks(todo, log: ResultsLog, opts, ohash, job, *, workers, scheduler, progress, retries, counts) -> None:
    """Submit ``todo`` = [(name, path, sha)], append each row as it completes."""
    from dask.distributed import as_completed
    from tqdm.auto import tqdm

    client, cluster = _start_client(workers, scheduler)
    bar = tqdm(total=len(todo), desc="ematk batch", unit="file", file=sys.stderr, disable=not progress,
               dynamic_ncols=True)
    try:
        tag = uuid.uuid4().hex[:8]
        futures, meta = [], {}
        for i, (name, path, sha) in enumerate(todo):
            fut = client.submit(job, name, path, opts, ohash, key=f"ematk-batch-{tag}-{i}", pure=False,
                                retries=int(retries))
            futures.append(fut)
            meta[fut.key] = (name, path, sha)
        bar.set_postfix_str(f"done 0, failed 0, remaining {len(todo)}")
        for fut in as_completed(futures):
            name, path, sha = meta[fut.key]
            try:
                row = fut.result()
            except Exception as exc:  # the task failed after its retries, or its worker kept dying
                row = _task_error_row(name, path, exc, ohash, sha)
            fut.release()
            log.append(row)
            counts["done"] += 1
            counts["failed"] += row.get("status") == "error"
            bar.update(1)
            bar.set_postfix_str(f"done {counts['done']}, failed {counts['failed']}, "
                                f"remaining {len(todo) - counts['done']}", refresh=False)
    finally:
        bar.close()
        client.close()
        if cluster is not None:
            cluster.close()
