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


def own_model_chain(n_draws: int = 3) -> None:
    """The false-alarm case: ematk's own Euler/hysteretic model through the time-domain chain
    (:func:`ematk.virtual_test.virtual_fig4_frf`), fitted with the paper's model: adequate, truth covered."""
    from ematk.virtual_test import virtual_fig4_frf

    n_ok = 0
    for seed in range(n_draws):
        frf = virtual_fig4_frf(theory="euler", seed=seed)
        r = identify_supports(frf, theory="euler", support_law="hysteretic", fixed_positions=True,
                              n_fit_lines=300, global_stage=None)
        z = {n: (r.params[n]["value"] - t) / r.params[n]["stderr"] for n, t in (("kbar", 45.0), ("R", 5.0),
                                                                                ("gamma", 0.12))}
        n_ok += bool(r.adequate)
        print(f"own model, seed {seed}: adequate {r.adequate}, chi2/dof {r.update.chi2_reduced:.3g}, "
              + ", ".join(f"z({n}) {v:+.2f}" for n, v in z.items()))
    print(f"own model through the chain: adequate in {n_ok} of {n_draws} draws")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
    own_model_chain()
