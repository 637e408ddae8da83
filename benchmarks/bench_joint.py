"""Statistical study of ``ematk batch --joint`` (:func:`ematk.campaign.joint.joint_estimate`).

Usage::

    python benchmarks/bench_joint.py                 # 200 campaigns of 15 tests, 3 parameters
    python benchmarks/bench_joint.py --campaigns 500 --tests 10 --between diagonal --json

Synthetic campaigns drawn from a known mu (kbar, R, gamma), a known between-test
(mount-to-mount) SD per parameter and per-test within-test standard errors
(2-10 % of the value, independent per test); the estimator sees only the rows.

Printed:

1. coverage of mu's 95 % interval per parameter (goal >= 0.9) and the ratio of
   the median estimated between-test SD to the truth (goal ~1);
2. the same with no mount scatter: the fraction of campaigns whose REML
   between-test SD is exactly 0, and the Kolmogorov-Smirnov p-value of
   Cochran's Q p-values against uniform (goal: not small);
3. the REML / DerSimonian-Laird ratio of the median between-test SDs (the
   two estimators of the same quantity, in the same run).

Measured (200 campaigns of 15 tests, seed 2026; kbar / R / gamma): coverage
0.965 / 0.940 / 0.950; median SD / truth 0.96 / 0.98 / 0.94 (full T), REML/DL
1.04 / 1.07 / 0.98; no scatter: KS p 0.32 / 0.57 / 0.38, SD exactly 0 in
12 / 10 / 11 % of campaigns (full T) and 62 / 58 / 64 % (``--between diagonal``).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from scipy import stats

from ematk.campaign.joint import joint_estimate

NAMES = ("kbar", "R", "gamma")
MU = np.array([100.0, 2.0, 0.05])
TAU = np.array([8.0, 0.1, 0.005])


def campaign(rng: np.random.Generator, k: int, tau: np.ndarray) -> list[dict]:
    rows = []
    for i in range(k):
        se = MU * rng.uniform(0.02, 0.1, MU.size)
        y = MU + rng.normal(0.0, 1.0, MU.size) * tau + rng.normal(0.0, 1.0, MU.size) * se
        rows.append({"file": f"t{i}.uff", "status": "ok",
                     "params": {n: {"value": float(v), "stderr": float(s)} for n, v, s in zip(NAMES, y, se)}})
    return rows


def study(n_campaigns: int, k: int, seed: int, between: str = "full") -> dict:
    rng = np.random.default_rng(seed)
    cover = np.zeros(MU.size)
    sd, sd_dl = [], []
    for _ in range(n_campaigns):
        j = joint_estimate(campaign(rng, k, TAU), between=between)
        cover += [j["mu_ci95"][n][0] <= m <= j["mu_ci95"][n][1] for n, m in zip(NAMES, MU)]
        sd.append([j["between_sd"][n] for n in NAMES])
        sd_dl.append([j["between_sd_dl"][n] for n in NAMES])
    zero, ps = [], []
    for _ in range(n_campaigns):
        j = joint_estimate(campaign(rng, k, 0 * TAU), between=between)
        zero.append([j["between_sd"][n] == 0.0 for n in NAMES])
        ps.append([j["p_homogeneity"][n] for n in NAMES])
    ps = np.array(ps)
    med, med_dl = np.median(sd, axis=0), np.median(sd_dl, axis=0)
    return {
        "campaigns": n_campaigns, "tests": k, "between": between,
        "coverage_mu95": dict(zip(NAMES, (cover / n_campaigns).tolist())),
        "median_between_sd_over_truth": dict(zip(NAMES, (med / TAU).tolist())),
        "reml_over_dl_median_sd": dict(zip(NAMES, (med / med_dl).tolist())),
        "no_scatter_fraction_sd_zero": dict(zip(NAMES, np.mean(zero, axis=0).tolist())),
        "no_scatter_ks_p_of_Q_pvalues": dict(zip(NAMES, [float(stats.kstest(ps[:, i], "uniform").pvalue)
                                                       for i in range(MU.size)])),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaigns", type=int, default=200)
    ap.add_argument("--tests", type=int, default=15)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--between", choices=("full", "diagonal"), default="full")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    res = study(a.campaigns, a.tests, a.seed, a.between)
    if a.json:
        print(json.dumps(res))
        return
    print(f"{res['campaigns']} campaigns of {res['tests']} tests, parameters {', '.join(NAMES)}, T {res['between']}")
    for key, val in res.items():
        if isinstance(val, dict):
            print(f"  {key:32s} " + "  ".join(f"{n} {v:.3f}" for n, v in val.items()))


if __name__ == "__main__":
    main()
