"""Coverage of the support-curve bands of :mod:`ematk.update.curves` over many draws.

Usage::

    python benchmarks/bench_curves.py              # human-readable table
    python benchmarks/bench_curves.py --json       # one JSON object
    python benchmarks/bench_curves.py --draws 2000 --mc-draws 200

For every law (fractional Zener, two-arm Maxwell, five-knot bands) and every
relative parameter scatter (1 %, 5 %, 15 %, correlated), ``--draws`` estimates
``theta ~ N(truth, cov)`` are drawn (in the law's natural units; draws outside
the physical bounds are redrawn, and counted), the 95 % bands of kbar(f),
eta(f) and |k_t|(f) are computed at each estimate with the same ``cov``, and
the share of estimates whose band holds the truth is counted at 6 frequencies
from 20 to 3500 Hz:

* ``delta``: the delta method (default of :func:`support_curve`);
* ``mc``: the Monte-Carlo check (``--mc-draws`` estimates, 1000 samples each);
* ``width_ratio``: mean band width of the Monte-Carlo check over the delta
  method's at the truth (1 when the linearisation holds).

A calibrated 95 % band covers in 95 % of draws (binomial sd 1.3 % for 300
draws, 0.9 % for the default 600); the table shows the smallest coverage over
the 18 frequency-quantity pairs (so about 2 sd below the mean is expected) and
the mean.  The delta method is first order, in the log of the log-flagged
parameters and of kbar and |k_t|.

Measured (300 draws, 20 Monte-Carlo estimates, shared 2-core machine, 3 min)::

    law         rel sd delta min   mean  mc min   mean  w mc/delta
    fractional    0.01     0.950  0.968   0.950  0.983       0.982
    fractional    0.05     0.923  0.946   0.850  0.908       0.985
    fractional    0.15     0.927  0.954   0.900  0.919       0.996
    maxwell       0.01     0.940  0.953   0.900  0.989       1.003
    maxwell       0.05     0.927  0.945   0.900  0.978       1.004
    maxwell       0.15     0.927  0.947   0.850  0.953       1.002
    bands         0.01     0.927  0.950   0.850  0.972       0.999
    bands         0.05     0.943  0.954   0.850  0.956       0.996
    bands         0.15     0.937  0.954   0.900  0.972       1.005

The delta-method bands hold their 95 % up to 15 % parameter scatter (log
space keeps the stiffness curves nearly linear), and the Monte-Carlo check
agrees with them within 2 % in width (its own coverage, from only 20 estimates,
has a binomial sd of 5 %).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from ematk.beam import Beam
from ematk.beam.laws import BandsLaw, FractionalLaw, MaxwellLaw, log_knots
from ematk.errors import ModelError
from ematk.update.curves import support_curve

BEAM = Beam.paper()
S = BEAM.flexural_stiffness_scale
F_HZ = np.geomspace(20.0, 3500.0, 6)
KEYS = {"kbar": "kbar_ci95", "eta": "eta_ci95", "k_t_n_per_m": "k_t_ci95"}


def _laws():
    frac = FractionalLaw(k0=40.0 * S, d=2.5, tau=3e-4, alpha=0.4)
    maxw = MaxwellLaw(30.0 * S, (10.0 * S, 15.0 * S), (2e-3, 1e-4))
    fk = log_knots(20.0, 3500.0, 1.0)
    bands = BandsLaw(tuple(fk), tuple(40.0 * S * (fk / 100.0) ** 0.08), tuple(0.12 * (fk / 100.0) ** 0.1))
    return {"fractional": frac, "maxwell": maxw, "bands": bands}


def _cov(law, rel: float, rng) -> np.ndarray:
    """A correlated covariance with relative sd ``rel`` (of ``d - 1`` for ``d``)."""
    names = law.vector_names()
    theta = law.to_vector()
    scale = np.array([theta[i] - 1.0 if n == "d" else theta[i] for i, n in enumerate(names)])
    scale = np.where(scale > 0, scale, 0.0)  # a parameter at 0 (gamma0) is not identified here
    A = rng.standard_normal((len(names), len(names)))  # a random correlation matrix
    C = A @ A.T + len(names) * np.eye(len(names))
    d = np.sqrt(np.diag(C))
    corr = C / d[:, None] / d[None, :]
    sd = rel * scale
    return corr * sd[:, None] * sd[None, :]


def _draw(law, cov, rng, n):
    out, redrawn = [], 0
    theta = law.to_vector()
    while len(out) < n:
        for x in rng.multivariate_normal(theta, cov, size=n):
            try:
                out.append(law.with_vector(x))
            except ModelError:
                redrawn += 1
            if len(out) == n:
                break
    return out, redrawn


def _coverage(truth, cov, names, estimates, **kw):
    ref = support_curve(truth, np.zeros_like(cov), names, BEAM, F_HZ)
    hits = {k: np.zeros(F_HZ.size) for k in KEYS}
    for est in estimates:
        out = support_curve(est, cov, names, BEAM, F_HZ, **kw)
        for k, ck in KEYS.items():
            lo, hi = np.asarray(out[ck]).T
            t = np.asarray(ref[k])
            hits[k] += (lo <= t) & (t <= hi)
    cov_all = np.concatenate([h / len(estimates) for h in hits.values()])
    return float(cov_all.min()), float(cov_all.mean())


def run(n_draws: int, n_mc: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    rows = []
    for name, law in _laws().items():
        names = law.vector_names()
        for rel in (0.01, 0.05, 0.15):
            cov = _cov(law, rel, rng)
            t0 = time.perf_counter()
            est, redrawn = _draw(law, cov, rng, n_draws)
            dmin, dmean = _coverage(law, cov, names, est)
            t1 = time.perf_counter()
            mmin, mmean = _coverage(law, cov, names, est[:n_mc], method="mc", n_draws=1000, seed=1)
            t2 = time.perf_counter()
            d = support_curve(law, cov, names, BEAM, F_HZ)
            m = support_curve(law, cov, names, BEAM, F_HZ, method="mc", n_draws=4000, seed=2)
            ratio = float(np.mean([np.mean(np.diff(m[k], axis=1) / np.diff(d[k], axis=1)) for k in KEYS.values()]))
            rows.append({"law": name, "rel_sd": rel, "n_params": len(names), "draws": n_draws,
                         "redrawn": redrawn, "delta_cover_min": dmin, "delta_cover_mean": dmean,
                         "mc_draws": n_mc, "mc_cover_min": mmin, "mc_cover_mean": mmean,
                         "width_ratio_mc_over_delta": ratio, "delta_s_per_curve": (t1 - t0) / n_draws,
                         "mc_s_per_curve": (t2 - t1) / max(n_mc, 1)})
    return {"f_hz": F_HZ.tolist(), "level": 0.95, "rows": rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=600)
    ap.add_argument("--mc-draws", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    res = run(a.draws, a.mc_draws, a.seed)
    if a.json:
        print(json.dumps(res))
        return
    print(f"95 % bands of kbar, eta, |k_t| at {len(F_HZ)} frequencies 20-3500 Hz; coverage min / mean")
    print(f"{'law':11s} {'rel sd':>6s} {'draws':>5s} {'delta min':>9s} {'mean':>6s} {'mc n':>5s} {'mc min':>7s} "
          f"{'mean':>6s} {'w mc/delta':>10s} {'ms/curve':>8s}")
    for r in res["rows"]:
        print(f"{r['law']:11s} {r['rel_sd']:6.2f} {r['draws']:5d} {r['delta_cover_min']:9.3f} "
              f"{r['delta_cover_mean']:6.3f} {r['mc_draws']:5d} {r['mc_cover_min']:7.3f} {r['mc_cover_mean']:6.3f} "
              f"{r['width_ratio_mc_over_delta']:10.3f} {1e3 * r['delta_s_per_curve']:8.2f}")


if __name__ == "__main__":
    main()
