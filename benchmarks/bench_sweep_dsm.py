"""Speed of ``sweep_modes`` on dsm systems (issue 13): full counted solves vs warm starts, one run.

Usage::

    python benchmarks/bench_sweep_dsm.py [--repeat N] [--points N]

A kbar sweep (Table 2 geometry, R 7.2, gamma 0.1, Timoshenko theory, 6 modes tracked, log-spaced
kbar 1 ... 1000), timed in alternation (median and min of ``--repeat`` runs after a warm-up):

* ``old_full``: a full counted solve at every value with the mode-by-mode shapes of
  ``DSMModes.shapes`` (the former path: no warm start on dsm systems);
* ``full``: a full counted solve at every value, shapes batched over the modes
  (``dsm.shapes.batched_shapes``);
* ``warm``: Newton from the previous roots (``dsm_refine``, secant predictor in ``log lambda^2``),
  a full counted solve where Newton fails and at every ``verify_every``-th value.

Ratios are against ``full`` of the same run.  Second section: a law sweep (fractional mounts, the
stiffness scale ``k0`` swept over 10 values, 10 ... 100 ``EI / L^3``, 5 modes), full law solves
(frozen counted problem, homotopy, argument-principle count at every value) against warm starts.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import ematk.beam as b
from ematk.beam.sweep import sweep_modes


def _build(k: float):
    return b.paper_setup(k, 7.2, 0.1).with_theory(b.timoshenko())


def _build_law(k: float):
    kt = b.Beam.paper().flexural_stiffness_scale
    law = b.FractionalLaw(k * kt, 3.0, 2e-4, 0.45, 0.0)
    beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=b.Beam.paper())
    return b.BeamSystem(beam, sup, b.timoshenko())


def _old_shapes(m, x, side="right"):
    return m.shapes(x, side=side)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--points", type=int, default=30)
    args = ap.parse_args()
    vals = np.geomspace(1.0, 1000.0, args.points)
    import ematk.beam.dsm.shapes as shp

    batched = shp.batched_shapes

    def run(kind: str):
        shp.batched_shapes = _old_shapes if kind == "old_full" else batched
        t = time.perf_counter()
        res = sweep_modes(_build, vals, 6, warm_start=(kind == "warm"))
        return time.perf_counter() - t, res

    for kind in ("old_full", "full", "warm"):  # warm-up (numba compile, caches)
        run(kind)
    times: dict = {"old_full": [], "full": [], "warm": []}
    out = {}
    for _ in range(args.repeat):
        for kind in times:
            dt, res = run(kind)
            times[kind].append(dt)
            out[kind] = res
    shp.batched_shapes = batched
    err = float(np.max(np.abs(out["warm"].lambda2 / out["full"].lambda2 - 1)))
    med = {k: float(np.median(v)) for k, v in times.items()}
    mn = {k: float(np.min(v)) for k, v in times.items()}
    print(f"kbar sweep, {args.points} values, 6 modes, Timoshenko (median / min of {args.repeat}):")
    for k in times:
        r = out[k]
        print(f"  {k:9s} {med[k]:7.3f} s / {mn[k]:7.3f} s   ratio to full {med[k] / med['full']:5.2f} / "
              f"{mn[k] / mn['full']:5.2f}   solves {r.n_solves}, full {r.n_full}")
    print(f"  warm vs full: max |lambda2 ratio - 1| = {err:.1e}")
    lv = np.geomspace(10.0, 100.0, 10)
    lt: dict = {False: [], True: []}
    lr = {}
    for i in range(args.repeat + 1):
        for warm in (False, True):
            t = time.perf_counter()
            lr[warm] = sweep_modes(_build_law, lv, 5, warm_start=warm)
            if i:  # the first round warms up
                lt[warm].append(time.perf_counter() - t)
    lerr = float(np.max(np.abs(lr[True].lambda2 / lr[False].lambda2 - 1)))
    print(f"law sweep (fractional k0, 10 values, 5 modes), median / min of {args.repeat}:")
    for warm in (False, True):
        print(f"  {'warm' if warm else 'full':9s} {np.median(lt[warm]):7.3f} s / {np.min(lt[warm]):7.3f} s   ratio to "
              f"full {np.median(lt[warm]) / np.median(lt[False]):5.2f} / {np.min(lt[warm]) / np.min(lt[False]):5.2f}   "
              f"full solves {lr[warm].n_full}")
    print(f"  warm vs full: max |lambda2 ratio - 1| = {lerr:.1e}")


if __name__ == "__main__":
    main()
