"""Speed of ``ematk batch`` (issue 17): N files on a LocalCluster of W workers vs serial.

Usage::

    python benchmarks/bench_batch.py            # human-readable
    python benchmarks/bench_batch.py --json     # one JSON object (seconds, ratio)
    python benchmarks/bench_batch.py --n-files 8 --workers 2 --band 100 1500 --global-stage none

Data: ``--n-files`` copies (different names) of ``measurements/beam_fig4_frf.uff``
in a temporary folder; each is identified with the same ``ematk update``
options (default: ``--band 100 1500 --global-stage none``, all channels).

Measured:

1. ``serial_s``: the same jobs (:func:`ematk.campaign.identify_file`) one
   after another in this process.
2. ``parallel_s``: :func:`ematk.campaign.run_campaign` on a LocalCluster of
   ``--workers`` single-threaded worker processes (``OPENBLAS_NUM_THREADS=1``,
   the worker configuration of ``ematk batch``: no profiler, slow ticks),
   from submit to the last row on disk (hashing, scheduling, results log;
   the report is timed apart as ``report_s``).
3. ``ratio = serial_s / parallel_s`` (goal >= 1.7 for 8 files on 2 workers).
4. ``cpu_per_file_ratio``: CPU time (user + system) of the files on the
   workers over that of the serial run: about 1 when the parallel run does
   the same work per file.  On a machine shared with other jobs the wall-time
   ratio depends on the CPU share the run gets; this one does not.

Warm-up, not timed, so that both sides are measured in the steady state of a
campaign: one identification in this process before the serial run, and one
on every worker before the parallel run (imports and the numba kernels, which
are loaded from their disk cache under ``ematk/beam/__pycache__``).
``cluster_start_s`` and ``warm_s`` are reported.  ``load_average`` is reported
because the machine may be shared: on an overloaded machine the ratio says
little.  The parallel values are checked against the serial ones.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

SRC = Path(__file__).resolve().parents[1] / "measurements" / "beam_fig4_frf.uff"


def _warm(path: str, options: dict) -> int:
    from ematk.campaign import identify_file

    identify_file(path, options)
    return os.getpid()


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n-files", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--band", nargs=2, type=float, default=[100.0, 1500.0])
    ap.add_argument("--global-stage", default="none", choices=("multistart", "de", "none"))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    import dask
    from dask.distributed import Client, LocalCluster

    from ematk.campaign import identify_file, normalise_options, read_results, run_campaign, write_reports
    from ematk.campaign.runner import WORKER_CONFIG, WORKER_ENV

    options = normalise_options({"band": list(args.band), "global_stage": args.global_stage})
    load_before = os.getloadavg()
    out: dict = {"n_files": args.n_files, "workers": args.workers, "options": options,
                 "cpu_count": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
        tmp = Path(tmp)
        files = []
        for i in range(args.n_files):
            p = tmp / f"mount_{i:02d}.uff"
            shutil.copy(SRC, p)
            files.append(str(p))

        t = time.perf_counter()
        _warm(files[0], options)
        out["warm_serial_s"] = time.perf_counter() - t
        t, c = time.perf_counter(), os.times()
        serial = [identify_file(p, options) for p in files]
        out["serial_s"] = time.perf_counter() - t
        c1 = os.times()
        out["serial_cpu_s"] = (c1.user - c.user) + (c1.system - c.system)

        t = time.perf_counter()
        with dask.config.set(WORKER_CONFIG), LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                          silence_logs=logging.ERROR, env=dict(WORKER_ENV)) as cluster, Client(cluster) as client:
            out["cluster_start_s"] = time.perf_counter() - t
            t = time.perf_counter()
            workers = list(client.scheduler_info()["workers"])
            pids = client.gather([client.submit(_warm, files[0], options, workers=[w], allow_other_workers=False,
                                                pure=False) for w in workers])
            out["warm_workers_s"] = time.perf_counter() - t
            assert len(set(pids)) == args.workers
            t = time.perf_counter()
            s = run_campaign(files, tmp / "campaign", options, scheduler=cluster.scheduler_address,
                             progress=False, report=False)
            out["parallel_s"] = time.perf_counter() - t
        rows = {r["path"]: r for r in read_results(tmp / "campaign" / "results.jsonl")}
        t = time.perf_counter()
        write_reports([rows[p] for p in files], tmp / "campaign", options=options)
        out["report_s"] = time.perf_counter() - t
        assert s["ok"] == args.n_files, s
        for p, ref in zip(files, serial):
            for n, v in ref["params"].items():
                got = rows[p]["params"][n]["value"]
                assert abs(got - v["value"]) <= 1e-9 * abs(v["value"]), (p, n, got, v)
        out["pids_used"] = sorted({rows[p]["pid"] for p in files})
        out["parallel_cpu_s"] = sum(rows[p]["cpu_s"] for p in files)
    out["ratio"] = out["serial_s"] / out["parallel_s"]
    out["per_file_serial_s"] = out["serial_s"] / args.n_files
    out["cpu_per_file_ratio"] = out["parallel_cpu_s"] / out["serial_cpu_s"]
    out["load_average"] = {"before": load_before, "after": os.getloadavg()}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{args.n_files} files, options band={args.band} global_stage={args.global_stage}, "
              f"{os.cpu_count()} CPUs, load average before {load_before[0]:.2f}")
        print(f"  serial (this process, warm):           {out['serial_s']:8.2f} s "
              f"({out['per_file_serial_s']:.2f} s/file)")
        print(f"  parallel ({args.workers} LocalCluster workers, warm):  {out['parallel_s']:8.2f} s")
        print(f"  speed-up serial/parallel:              {out['ratio']:8.2f}x  (goal >= 1.7x for 8 files on 2 workers)")
        print(f"  CPU time per file, workers / serial:   {out['cpu_per_file_ratio']:8.2f}  "
              f"(1 = no parallel overhead; the ratio is then bounded by the CPU share this job gets)")
        print(f"  not timed: cluster start {out['cluster_start_s']:.1f} s, worker warm-up {out['warm_workers_s']:.1f} s,"
              f" serial warm-up {out['warm_serial_s']:.1f} s; report {out['report_s']:.2f} s")
    return out


if __name__ == "__main__":
    main()
