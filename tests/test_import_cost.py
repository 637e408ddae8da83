"""Lean imports of the ``ematk update`` path (issue 14 item 8: the fixed cost of a 3 s command).

Each check runs a fresh interpreter, imports a group of modules and lists which heavy packages that
pulled into ``sys.modules``.  A heavy top-level import re-added anywhere on the path (``import
scipy.linalg`` in ``beam/fe``, an eager ``from .report import ...`` in ``campaign/__init__``,
matplotlib, pandas, dask, h5py...) makes the list non-empty and the test fail.  No timing is asserted
(measured on the 2-core machine, warm: scipy.linalg 0.25-0.3 s, scipy.optimize 0.3 s beyond it,
numba 0.25-0.3 s, matplotlib 0.5 s, pandas 0.4 s).

The CLI's own run then imports what the identification needs (scipy.optimize for the polish, numba
for the compiled solves); ``tests/update/test_update_import_path.py`` checks that a whole run still
imports neither lmfit, scipy.stats, pandas nor matplotlib.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Packages that no module of the update path may import at module level.
HEAVY = ("scipy", "numba", "llvmlite", "matplotlib", "pandas", "dask", "distributed", "h5py", "lmfit")

_CODE = """
import json, sys
for m in sys.argv[1].split(","):
    __import__(m)
heavy = tuple(sys.argv[2].split(","))
print(json.dumps(sorted(m for m in sys.modules if m in heavy or m.startswith(tuple(h + "." for h in heavy))
                        or m in sys.argv[3].split(","))))
"""


def _loaded(modules: list[str], also: tuple[str, ...] = ()) -> list[str]:
    """Heavy packages (and ``also``) in ``sys.modules`` of a fresh interpreter after importing ``modules``."""
    r = subprocess.run([sys.executable, "-c", _CODE, ",".join(modules), ",".join(HEAVY), ",".join(also)],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_the_update_command_imports_no_heavy_package_before_it_runs():
    # what `ematk update FILE` imports to parse its options: no scipy at all, no numba, and of the
    # campaign package only the identification (not the results log, the runner or the summary pages)
    loaded = _loaded(["ematk.cli", "ematk.commands.update", "ematk.campaign", "ematk.campaign.identify",
                      "ematk.update", "ematk.update.identification", "ematk.io"],
                     also=("ematk.campaign.report", "ematk.campaign.results", "ematk.campaign.runner",
                           "ematk.modal", "ematk.report"))
    assert loaded == [], loaded


def test_the_beam_model_imports_neither_scipy_nor_numba():
    # ematk.beam (the FE modules included) imports scipy.linalg and numba only when a function needs them
    loaded = _loaded(["ematk.beam", "ematk.beam.fe", "ematk.beam.rigid", "ematk.beam.exact",
                      "ematk.update.isolator"])
    assert loaded == [], loaded


def test_the_campaign_names_still_load_on_first_use():
    # the lazy package: every public name resolves (its module imported on first access), and
    # `identify` is the function, not the submodule of the same name
    code = ("import sys, ematk.campaign as c\n"
            "assert 'ematk.campaign.runner' not in sys.modules\n"
            "assert callable(c.identify) and not isinstance(c.identify, type(sys))\n"
            "missing = [n for n in c.__all__ if getattr(c, n, None) is None]\n"
            "assert not missing, missing\n"
            "assert 'ematk.campaign.runner' in sys.modules and 'ematk.campaign.report' in sys.modules\n"
            "from ematk.campaign import identify, run_campaign, STATUSES\n"
            "assert identify is c.identify and run_campaign is c.run_campaign\n"
            "print('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr[-2000:]
