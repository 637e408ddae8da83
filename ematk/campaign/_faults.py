"""Fault-injection tasks for the tests of :func:`ematk.campaign.run_campaign` (not for production use).

They live in the package (not in tests/) so that worker processes can import
them by name.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from .runner import run_job

__all__ = ["kill_worker_once", "raise_once"]


def kill_worker_once(file: str, path: str, options: dict[str, Any], options_hash: str, *,
                     marker_dir: str, victim: str) -> dict[str, Any]:
    """Like :func:`run_job`, but the first attempt on the file named ``victim`` kills its worker process.

    The first attempt creates ``marker_dir/killed-<pid>`` and leaves with
    ``os._exit`` (no clean-up, as a crash or an OOM kill); a later attempt
    (on a restarted or another worker) sees a marker and runs normally.
    """
    if os.path.basename(path) == victim:
        markers = list(Path(marker_dir).glob("killed-*"))
        if not markers:
            (Path(marker_dir) / f"killed-{os.getpid()}").write_text("killed\n")
            os._exit(17)
    return run_job(file, path, options, options_hash)


def raise_once(file: str, path: str, options: dict[str, Any], options_hash: str, *,
               marker_dir: str) -> dict[str, Any]:
    """Like :func:`run_job`, but the first attempt on every file raises :class:`RuntimeError` (for ``retries=``)."""
    marker = Path(marker_dir) / (os.path.basename(path) + ".raised")
    if not marker.exists():
        marker.write_text("raised\n")
        raise RuntimeError("transient failure (test)")
    return run_job(file, path, options, options_hash)
