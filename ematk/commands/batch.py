"""``ematk batch FILES_OR_GLOBS... --out DIR``: identify many test files in parallel (dask.distributed).

Every file goes through exactly the identification of ``ematk update`` (the
same options, the same defaults: :func:`ematk.campaign.identify_file`), one
dask task per file, on a LocalCluster of ``--workers`` single-threaded
processes or on a running cluster (``--scheduler tcp://host:port``).

Outputs in DIR: ``results.jsonl`` (one ``ematk update --json`` object per
file plus ``file``, ``status`` ok / inadequate / error, ``input_sha256``,
``options_sha256``), ``summary.csv`` (one flat row per file) and the
self-contained ``summary.html`` (table, support curves, control chart with
robust +-3 sigma limits, outliers flagged); with ``--joint`` also
``joint.json``, the joint identification across the tests
(:mod:`ematk.campaign.joint`: shared values, between-test scatter, offsets).

A bad file gives an ``error`` row and the others go on; a lost worker's file
is re-run; a rerun skips the files whose bytes and options did not change
(counted as ``skipped``).  With ``--json`` one summary object is printed on
stdout.  Exit code 0 when every file is ``ok``, 1 when a file is
``inadequate`` or ``error``, 2 for a usage error (no input file ...).
See docs/batch.md.
"""

from __future__ import annotations

import argparse
import json
import sys

HELP = "identify many test files in parallel (dask.distributed), resumable, with a campaign report"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``batch`` arguments (and all identification options of ``ematk update``) to ``parser``."""
    from .update import add_update_options

    parser.add_argument("files", nargs="+", metavar="FILE_OR_GLOB",
                        help="measured FRF files or glob patterns (quote them: 'tests/**/*.uff')")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="campaign folder: results.jsonl, summary.csv, summary.html (created if missing)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2, metavar="N",
                       help="worker processes of the local cluster, one thread each (default 2)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="address of a running dask scheduler, e.g. tcp://scheduler-host:8786 (files and DIR on a "
                       "file system every worker sees under the same path)")
    parser.add_argument("--retries", type=int, default=2,
                        help="re-runs of a file whose task raised an unexpected exception (default 2); a lost "
                        "worker's file is re-run in any case")
    parser.add_argument("--force", action="store_true",
                        help="re-run every file, also those already identified with the same bytes and options")
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar (it is shown on stderr when stderr is a terminal)")
    parser.add_argument("--json", action="store_true", help="print the campaign summary as one JSON object")
    parser.add_argument("--joint", action="store_true",
                        help="joint identification across the tests (random-effects REML): shared values, "
                        "between-test scatter vs measurement noise, per-test offsets -> DIR/joint.json and a "
                        "section of summary.html")
    group = parser.add_argument_group("identification options (as ematk update)")
    add_update_options(group, output=False)


def run(args: argparse.Namespace) -> int:
    """Run the campaign; returns 0 when every file is ok, 1 otherwise."""
    from ..campaign import options_from_args, run_campaign

    summary = run_campaign(
        args.files, args.out, options_from_args(args),
        workers=args.workers, scheduler=args.scheduler, retries=args.retries, force=args.force,
        progress=False if args.no_progress else None, joint=bool(getattr(args, "joint", False)),
    )
    if args.json:
        json.dump(summary, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(f"{summary['files']} files: {summary['ok']} ok, {summary['inadequate']} inadequate, "
              f"{summary['error']} error ({summary['ran']} identified, {summary['skipped']} skipped unchanged) "
              f"in {summary['wall_time_s']:.1f} s")
        for e in summary["errors"]:
            print(f"  error: {e['file']}: {e['error']}")
        for o in summary.get("outliers", []):
            print(f"  outlier: {o['file']}: {', '.join(o['params'])}")
        for pat in summary["unmatched_patterns"]:
            print(f"  no file matched {pat!r}")
        j = summary.get("joint")
        if j is not None:
            if j.get("error"):
                print(f"joint: {j['error']}")
            else:
                print(f"joint ({j['n_tests']} tests, {j['support_law'] or 'params'}): " + ", ".join(
                    f"{n} = {j['mu'][n]:.6g} +- {j['mu_stderr'][n]:.3g} (between-test SD {j['between_sd'][n]:.3g}, "
                    f"I2 {100 * j['I2'][n]:.0f} %)" for n in j["names"]))
            print(f"joint:   {j['joint_json']}")
        print(f"results: {summary['results']}")
        if "summary_html" in summary:
            print(f"report:  {summary['summary_html']} and {summary['summary_csv']}")
    return 0 if summary["ok"] == summary["files"] else 1
