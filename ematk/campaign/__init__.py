"""Campaigns: many test files identified like ``ematk update``, in parallel on dask.distributed.

* :mod:`.identify` -- one file + the ``ematk update`` options -> the update
  result and its ``--json`` object (:func:`identify_file`); ``ematk update``
  and ``ematk batch`` both call it.
* :mod:`.results` -- row status, hashes and the crash-safe ``results.jsonl``.
* :mod:`.runner` -- :func:`run_campaign` on a LocalCluster or an existing cluster.
* :mod:`.report` -- ``summary.csv`` and the self-contained ``summary.html``.

Importing this package imports neither dask, lmfit nor matplotlib.
"""

from .identify import (
    Identification,
    default_options,
    identify,
    identify_file,
    normalise_options,
    options_from_args,
)
from .report import control_limits, find_outliers, summary_csv_text, summary_html, write_reports
from .results import (
    RESULTS_NAME,
    STATUSES,
    ResultsLog,
    fit_status,
    options_sha256,
    read_results,
    sha256_file,
)
from .runner import expand_inputs, run_campaign, run_job

__all__ = [
    "Identification",
    "RESULTS_NAME",
    "STATUSES",
    "ResultsLog",
    "control_limits",
    "default_options",
    "expand_inputs",
    "find_outliers",
    "fit_status",
    "identify",
    "identify_file",
    "normalise_options",
    "options_from_args",
    "options_sha256",
    "read_results",
    "run_campaign",
    "run_job",
    "sha256_file",
    "summary_csv_text",
    "summary_html",
    "write_reports",
]
