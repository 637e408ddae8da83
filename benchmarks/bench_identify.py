"""Wall time and results of the isolator identification on ``measurements/`` (issue 14 items 7-8).

Runs :func:`ematk.update.identify_supports` with the paper's model (Euler, hysteretic, fixed
positions; the baseline, measured in the same run) and with the defaults (Timoshenko, auto law,
fitted positions), and prints the time of each, their ratio, the chosen law, the scores and the
adequacy verdict.  ``python benchmarks/bench_identify.py [FILE]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import ematk
from ematk.update import identify_supports

ROOT = Path(__file__).resolve().parents[1]


def main(path: str | None = None) -> None:
    frf = ematk.read_frf(path or ROOT / "measurements" / "beam_fig4_frf.uff")
    rows = []
    for label, kw in (("paper (euler, hysteretic, fixed positions)",
                       {"theory": "euler", "support_law": "hysteretic", "fixed_positions": True}),
                      ("defaults (timoshenko, auto, fitted positions)", {})):
        t0 = time.perf_counter()
        r = identify_supports(frf, **kw)
        dt = time.perf_counter() - t0
        rows.append((label, dt, r))
        print(f"{label}: {dt:.2f} s, law {r.support_law}, adequate {r.adequate}, "
              f"chi2/dof {r.update.chi2_reduced:.3g}, nfev {r.update.nfev}")
        print("  " + r.report().replace("\n", "\n  "))
    base = rows[0][1]
    for label, dt, _ in rows:
        print(f"{label}: {dt / base:.2f} x the paper model's time")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
