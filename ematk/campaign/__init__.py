"""Campaigns: many test files identified like ``ematk update``, in parallel on dask.distributed.

* :mod:`.identify` -- one file + the ``ematk update`` options -> the update
  result and its ``--json`` object (:func:`identify_file`); ``ematk update``
  and ``ematk batch`` both call it.
* :mod:`.results` -- row status, hashes and the crash-safe ``results.jsonl``.
* :mod:`.runner` -- :func:`run_campaign` on a LocalCluster or an existing cluster.
* :mod:`.report` -- ``summary.csv`` and the self-contained ``summary.html``.

Importing this package imports neither dask, lmfit nor matplotlib, and of its modules only the light
:mod:`.identify` (eagerly: its function ``identify`` shadows the submodule's name); the names of the
other modules load their module on first use, so ``ematk update`` does not import the results log,
the runner or the summary pages.
"""

from typing import Any

from .identify import (
    Identification,
    default_options,
    identify,
    identify_file,
    normalise_options,
    options_from_args,
)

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

#: Public name -> the submodule that defines it (imported on first access).
_LAZY = {
    "control_limits": ".report",
    "find_outliers": ".report",
    "summary_csv_text": ".report",
    "summary_html": ".report",
    "write_reports": ".report",
    "RESULTS_NAME": ".results",
    "STATUSES": ".results",
    "ResultsLog": ".results",
    "fit_status": ".results",
    "options_sha256": ".results",
    "read_results": ".results",
    "sha256_file": ".results",
    "expand_inputs": ".runner",
    "run_campaign": ".runner",
    "run_job": ".runner",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value  # once: later lookups skip this function
        return value
    raise AttributeError(f"module 'ematk.campaign' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
