"""Identification benchmark (issue 14 item 9): bias, stated error and coverage of ``ematk update``.

Usage::

    ./run python benchmarks/bench_update.py                 # 2 draws per case, both configurations
    ./run python benchmarks/bench_update.py --configs new --randomise --draws 10 \
        --cases own,power,fractional,offsets,mass --save runs.jsonl          # the coverage study
    ./run python benchmarks/bench_update.py --from-saved a.jsonl b.jsonl     # summarise saved runs
    ./run python benchmarks/bench_update.py --cases own,fractional --json
    ./run python benchmarks/bench_update.py --new-options '{"support_law": "fractional"}'

Data: :func:`ematk.virtual_test.virtual_fig4_frf` (the whole virtual test:
time records, hammer pulses, noise, 4 g roving accelerometer, exponential
window tau = 0.2 s, H1 of 8 impacts, Fig. 4 channels, 1-3600 Hz), solved by
the independent continuous-beam solver (:mod:`ematk.virtual_beam`), one seed
per draw.  Cases (all on a Timoshenko beam, a real beam, except ``euler``):

=========== =============================================================
euler       Euler beam, hysteretic mounts (the paper model's own data)
own         hysteretic mounts kbar=45 R=7 gamma=0.12 (the new defaults' own family)
power       power-law mount kbar = 45 (f/100)^0.08, eta = 0.12 (f/100)^0.1 (a bands law that
            follows none of the candidate laws)
fractional  fractional Zener mounts (the measurement set's law), R=5
offsets     as ``own`` with the mounts +2 mm / -2 mm off the declared positions
mass        as ``own`` with a 6 g accelerometer while the file says 4 g
maxwell     two-arm generalised Maxwell mount (loss peaks near 80-200 and 600-1500 Hz): a smooth
            curve that no parametric candidate follows and that is not a spline (the ``bands``
            candidate's test)
=========== =============================================================

``--randomise`` draws the physics per draw as well (:func:`case_setup`): kbar
U(30, 60), gamma U(0.08, 0.16), R U(4, 8), offsets U(-1, 1) mm (``offsets``:
1.5-2.5 mm of random sign), power-law exponents U(0.04, 0.12) / U(0.05, 0.15),
fractional k0 x U(0.7, 1.4), d U(2, 4), tau x e^U(-1, 1), alpha U(0.35, 0.6):
the coverage is then over draws of the physics, not only of the noise.

Each case is identified with two option sets, side by side: ``today``
(``--theory euler --support-law hysteretic --fixed-positions``: ``ematk
update``'s model before issue 14, ``--old-options``) and ``new`` (``ematk
update``'s defaults: Timoshenko, law by BIC, positions fitted;
``--new-options``).  Compared quantities: kbar and eta at 100, 300 and 1000 Hz
(from the JSON ``support_curve`` with its ``kbar_ci95`` / ``eta_ci95``) and R.
Printed per case, configuration and quantity: the bias (mean relative error
over draws), the rms relative error, the stated error (mean relative
half-width of the 95 % interval / 1.96), the coverage (draws whose 95 %
interval holds the truth), ``z rms`` (rms of error / stated error: 1 for
calibrated intervals, below 1 for conservative ones), ``adequate`` per draw
and the chosen laws; and per configuration the median time per update [s].

Measured 2026-12-21 (branch h-cover, load average 10-14 on the shared 2-core
machine, one process per case; a draw = virtual test + update took 1-3 min
wall), new defaults, ``--randomise``, 16 draws per case (seeds 110-117,
120-127); coverage of the 95 % intervals of kbar@100/300/1000, eta@100/300/1000
and R, z rms in brackets:

=========== ========== ==================================================== ==========
case        adequate   coverage                                             z rms
=========== ========== ==================================================== ==========
own         16/16 true 16/16 every quantity                                 0.18-0.51
fractional  16/16 true 16/16 every quantity                                 0.21-0.30
offsets     16/16 true 16/16 every quantity                                 0.13-0.29
mass        16/16 false 16/16 every quantity (the warning names the mass)   0.04-0.48
power       16/16 false kbar 9, 4, 3; eta 9, 14, 2; R 5 (of 16)             1.2-27
=========== ========== ==================================================== ==========

``power`` (a mount none of the candidate laws follows) was not covered: the
bias of the law family, see ``docs/identification.md`` ("Coverage").  With the
non-parametric ``bands`` candidate (branch h-bands, same seeds, one process at a
time, load 6-12, median update 14-15 s):

=========== ========== ==================================================== ==========
case        adequate   coverage                                             z rms
=========== ========== ==================================================== ==========
power       16/16 true kbar 16, 16, 16; eta 12, 15, 16; R 16 (bands 16)     0.25-1.58
maxwell     16/16 true kbar 16, 16, 16; eta 16, 16, 16; R 15 (bands 16)     0.28-1.01
own         4/4 true   4/4 every quantity (``--bands always``: hyst. 4)     0.22-0.41
fractional  4/4 true   4/4 every quantity (``--bands always``: frac. 4)     0.17-0.43
=========== ========== ==================================================== ==========

(power's eta@100 misses: its mount is a non-causal bands law, whose windowed
"measurement" depends on the simulator's Laplace shift; see the docs.)
``today`` on the same data (2 draws per case): errors 2-430 %, stated
20-24000 %, ``adequate: false`` in every draw.

BLAS threads are limited to one (``OPENBLAS_NUM_THREADS=1``): small matrices,
shared machine.  The default run (2 draws x 5 cases x 2 configurations) takes
about 4 min on 2 idle cores (a virtual test ~5 s, an update ~8-10 s today).
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

F_REF = (100.0, 300.0, 1000.0)
CASES = ("euler", "own", "power", "fractional", "offsets", "mass", "maxwell")
#: Cases on a Timoshenko beam (a real beam): the coverage study of the new defaults.
COVERAGE_CASES = ("own", "power", "fractional", "offsets", "mass")
#: ematk update's options for the paper's model (the defaults before issue 14).
OLD_OPTIONS: dict = {"theory": "euler", "support_law": "hysteretic", "fixed_positions": True}
#: The new defaults of issue 14 (``ematk update``'s defaults: Timoshenko, auto law, fitted positions).
NEW_OPTIONS: dict = {}


def case_setup(name: str, rng: np.random.Generator | None = None) -> dict:
    """Keywords of :func:`ematk.virtual_test.virtual_fig4_frf` of one case.

    With ``rng`` the physics of the draw is random too (:data:`RANDOM_RANGES`):
    mount parameters, ``R`` and the true minus declared positions, so that the
    coverage is over draws of the physics, not only of the noise.
    """
    from ematk.simulate import MEASUREMENT_LAW
    from ematk.virtual_test import power_law_mount

    def u(lo, hi, fixed):
        return float(fixed if rng is None else rng.uniform(lo, hi))

    off_small = 0.0 if rng is None else 1e-3
    kbar, gamma, R = u(30.0, 60.0, 45.0), u(0.08, 0.16, 0.12), u(4.0, 8.0, 7.0)
    offs = (u(-off_small, off_small, 0.0), u(-off_small, off_small, 0.0))
    hyst = {"theory": "timoshenko", "law": None, "R": R, "kbar": kbar, "gamma": gamma, "offsets_m": offs}
    frac = dict(MEASUREMENT_LAW)
    if rng is not None:
        frac.update(k0=MEASUREMENT_LAW["k0"] * rng.uniform(0.7, 1.4), d=rng.uniform(2.0, 4.0),
                    tau=MEASUREMENT_LAW["tau"] * np.exp(rng.uniform(-1.0, 1.0)), alpha=rng.uniform(0.35, 0.6))
    offs2 = (0.002, -0.002) if rng is None else tuple(float(v) for v in rng.choice([-1, 1], 2) * rng.uniform(
        0.0015, 0.0025, 2))
    table = {
        "euler": {"theory": "euler", "law": None, "R": R, "kbar": kbar, "gamma": gamma, "offsets_m": offs},
        "own": hyst,
        "power": dict(hyst, law=power_law_mount(kbar_100=kbar, kbar_exp=u(0.04, 0.12, 0.08), eta_100=gamma,
                                                 eta_exp=u(0.05, 0.15, 0.1))),
        "fractional": {"theory": "timoshenko", "law": frac, "R": u(4.0, 8.0, 5.0), "offsets_m": offs},
        "offsets": dict(hyst, offsets_m=offs2),
        "mass": dict(hyst, sensor_mass_kg=0.006, declared_sensor_mass_kg=0.004),
        "maxwell": dict(hyst, law=_maxwell_mount(kbar, rng)),
    }
    if name not in table:
        raise SystemExit(f"unknown case {name!r}; known: {', '.join(table)}")
    return table[name]


def _maxwell_mount(kbar: float, rng: np.random.Generator | None) -> dict:
    """A two-arm generalised Maxwell mount (no parametric candidate's family, not a spline): static ``kbar``,
    arms of ``a_j kbar`` with loss peaks at ``f_j`` (a U(0.15, 0.35), f_1 U(80, 200) Hz, f_2 U(600, 1500) Hz)."""
    from ematk.beam import Beam
    from ematk.beam.laws import MaxwellLaw

    s = float(Beam.paper().flexural_stiffness_scale)
    a = (0.25, 0.25) if rng is None else tuple(rng.uniform(0.15, 0.35, 2))
    fj = (120.0, 900.0) if rng is None else (rng.uniform(80.0, 200.0), rng.uniform(600.0, 1500.0))
    return MaxwellLaw(kbar * s, tuple(float(x * kbar * s) for x in a),
                      tuple(float(1.0 / (2 * np.pi * f)) for f in fj)).to_dict()


def truth_of(kw: dict) -> dict:
    """True kbar(f), eta(f) at :data:`F_REF` and R of a case."""
    from ematk.beam import Beam
    from ematk.beam.laws import HystereticLaw, eta_curve, kbar_curve, law_from_dict

    beam = Beam.paper()
    law = kw.get("law")
    if law is None:
        law = HystereticLaw.from_kbar(kw.get("kbar", 45.0), kw.get("gamma", 0.12), beam)
    elif isinstance(law, dict):
        law = law_from_dict(law)
    out = {f"kbar@{f:g}": float(kbar_curve(law, [f], beam)[0]) for f in F_REF}
    out.update({f"eta@{f:g}": float(eta_curve(law, [f])[0]) for f in F_REF})
    out["R"] = float(kw["R"])
    return out


def estimates_of(record: dict) -> dict:
    """``{quantity: (value, lo95, hi95)}`` from an ``ematk update --json`` record."""
    out = {}
    sc = record.get("support_curve")
    if isinstance(sc, dict) and sc.get("f_hz"):
        f = np.asarray(sc["f_hz"], float)
        for key, name in (("kbar", "kbar"), ("eta", "eta")):
            v = np.asarray(sc[key], float)
            ci = np.asarray(sc.get(f"{key}_ci95") or np.full((f.size, 2), np.nan), float)
            for fr in F_REF:
                if f[0] <= fr <= f[-1]:
                    out[f"{name}@{fr:g}"] = (float(np.interp(np.log(fr), np.log(f), v)),
                                             float(np.interp(np.log(fr), np.log(f), ci[:, 0])),
                                             float(np.interp(np.log(fr), np.log(f), ci[:, 1])))
    params = record.get("params") or {}

    def band(p):
        v, s = float(p["value"]), float(p.get("stderr") or np.nan)
        return (v, v - 1.96 * s, v + 1.96 * s)

    for fr in F_REF:
        if "kbar" in params and f"kbar@{fr:g}" not in out:
            out[f"kbar@{fr:g}"] = band(params["kbar"])
        if "gamma" in params and f"eta@{fr:g}" not in out:
            out[f"eta@{fr:g}"] = band(params["gamma"])
    if "R" in params:
        out["R"] = band(params["R"])
    return out


def identify(path: str, options: dict) -> tuple[dict | None, float, str | None]:
    """``identify_file(path, options)``: (record, seconds, error message or None)."""
    from ematk.campaign.identify import identify_file
    from ematk.errors import EmatkError

    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rec = identify_file(path, options)
    except EmatkError as exc:
        return None, time.perf_counter() - t0, str(exc)
    return rec, time.perf_counter() - t0, None


def run(cases, draws: int, configs: dict, seed0: int = 100, progress: bool = True, save: str | None = None,
        randomise: bool = False) -> dict:
    from ematk.io import write_frf
    from ematk.virtual_test import virtual_fig4_frf

    out: dict = {"cases": {}, "time_s": {c: [] for c in configs}, "errors": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            rows: dict = {c: [] for c in configs}
            truths = []
            for k in range(draws):
                kw = case_setup(case, np.random.default_rng([seed0 + k, CASES.index(case)]) if randomise else None)
                truth = truth_of(kw)
                truths.append(truth)
                frf = virtual_fig4_frf(seed=seed0 + k, **kw)
                path = os.path.join(tmp, f"{case}_{k}.uff")
                write_frf(path, frf)
                for cname, opts in configs.items():
                    if cname in out["errors"]:
                        continue
                    rec, dt, err = identify(path, opts)
                    if err is not None and "unknown update option" in err:
                        out["errors"][cname] = err
                        continue
                    out["time_s"][cname].append(dt)
                    if save:
                        keep = {"case": case, "draw": k, "seed": seed0 + k, "config": cname, "seconds": dt,
                                "error": err, "truth": truth}
                        if rec is not None:
                            keep.update({q: rec.get(q) for q in ("support_law", "adequate", "adequacy", "params",
                                                                 "law_scores", "chi2_reduced", "x_supports_m",
                                                                 "stderr_kind")})
                            keep["est"] = estimates_of(rec)
                        with open(save, "a", encoding="utf-8") as fh:
                            fh.write(json.dumps(keep, default=float) + "\n")
                    rows[cname].append({"error": err} if rec is None else
                                       {"est": estimates_of(rec), "adequate": rec.get("adequate"),
                                        "success": rec.get("success"), "support_law": rec.get("support_law"),
                                        "law_scores": rec.get("law_scores")})
                    if progress:
                        est = rows[cname][-1].get("est", {})
                        brief = ", ".join(f"{q} {est[q][0]:.4g} (true {truth[q]:.4g})" for q in
                                          ("kbar@100", "eta@100", "R") if q in est)
                        if rec is not None:
                            brief += f"; law {rec.get('support_law')}, adequate {rec.get('adequate')}; " + ", ".join(
                                f"{s['law']} chi2/dof {s['chi2_reduced']:.3g}" for s in rec.get("law_scores") or [])
                        print(f"[{case} draw {k} {cname}] {dt:.1f} s: {err or brief}", file=sys.stderr, flush=True)
            out["cases"][case] = {"truths": truths, "draws": rows}
    return out


def load_saved(paths) -> dict:
    """The :func:`run` structure from the lines of earlier ``--save`` runs (one line per draw and config)."""
    out: dict = {"cases": {}, "time_s": {}, "errors": {}}
    seen = set()
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            for line in fh:
                d = json.loads(line)
                key = (d["case"], d["seed"], d["config"])
                if key in seen:
                    continue
                seen.add(key)
                cd = out["cases"].setdefault(d["case"], {"truths": {}, "draws": {}})
                cd["truths"][d["seed"]] = d["truth"]
                row = {"error": d["error"]} if d.get("error") else {
                    "est": {q: tuple(v) for q, v in d["est"].items()}, "adequate": d.get("adequate"),
                    "support_law": d.get("support_law"), "law_scores": d.get("law_scores")}
                cd["draws"].setdefault(d["config"], {})[d["seed"]] = row
                out["time_s"].setdefault(d["config"], []).append(d["seconds"])
    for cd in out["cases"].values():
        # per configuration its own draws (a configuration run on fewer seeds is not counted as failing)
        cd["truths_by_config"] = {c: [cd["truths"][k] for k in sorted(rows)] for c, rows in cd["draws"].items()}
        cd["draws"] = {c: [rows[k] for k in sorted(rows)] for c, rows in cd["draws"].items()}
        cd["truths"] = [cd["truths"][k] for k in sorted(cd["truths"])]
    return out


def summarise(res: dict) -> dict:
    """Bias, rms error, stated error and coverage per case / configuration / quantity."""
    summ: dict = {}
    for case, cd in res["cases"].items():
        for cname, rows in cd["draws"].items():
            truths = cd.get("truths_by_config", {}).get(cname, cd["truths"])
            ok = [(r, t) for r, t in zip(rows, truths) if "est" in r]
            entry = {"n_draws": len(rows), "n_failed": len(rows) - len(ok),
                     "adequate": [r.get("adequate") for r, _ in ok],
                     "laws": [r.get("support_law") for r, _ in ok],
                     # the non-parametric candidate: draws where it was fitted, and its chi2/dof there
                     "bands_fitted": sum(1 for r, _ in ok if any(s.get("law") == "bands"
                                                                 for s in r.get("law_scores") or [])),
                     "bands_chi2_reduced": [s["chi2_reduced"] for r, _ in ok for s in r.get("law_scores") or []
                                            if s.get("law") == "bands"]}
            for q in truths[0]:
                pairs = [(r["est"][q], t[q]) for r, t in ok if q in r["est"]]
                if not pairs:
                    continue
                v = np.array([x[0][0] for x in pairs])
                lo = np.array([x[0][1] for x in pairs])
                hi = np.array([x[0][2] for x in pairs])
                tv = np.array([x[1] for x in pairs])
                rel = v / tv - 1
                entry[q] = {"bias": float(np.mean(rel)), "rms": float(np.sqrt(np.mean(rel**2))),
                            "stated": float(np.nanmean((hi - lo) / 2 / 1.96 / abs(tv))),
                            "covered": int(np.sum((lo <= tv) & (tv <= hi))), "n": int(v.size),
                            "z_rms": float(np.sqrt(np.nanmean(((v - tv) / ((hi - lo) / 2 / 1.96)) ** 2)))}
            summ.setdefault(case, {})[cname] = entry
    return summ


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="identification benchmark: bias, stated error, coverage")
    p.add_argument("--draws", type=int, default=2, help="draws (seeds) per case (default 2)")
    p.add_argument("--cases", default=",".join(CASES), help=f"comma-separated subset of {','.join(CASES)}")
    p.add_argument("--old-options", default=json.dumps(OLD_OPTIONS),
                   help="JSON of ematk update options for today's model (default: %(default)s)")
    p.add_argument("--new-options", default=json.dumps(NEW_OPTIONS),
                   help="JSON of ematk update options of the new defaults (default: %(default)s)")
    p.add_argument("--seed", type=int, default=100, help="seed of the first draw")
    p.add_argument("--randomise", action="store_true",
                   help="draw the physics per draw too (mount parameters, R, position offsets; see case_setup)")
    p.add_argument("--configs", default="today,new", help="comma-separated configurations to run (today, new)")
    p.add_argument("--save", default=None, metavar="PATH",
                   help="append one JSON line per draw and configuration (record essentials) to PATH")
    p.add_argument("--from-saved", nargs="+", default=None, metavar="PATH",
                   help="summarise the lines of earlier --save runs instead of running (e.g. runs per case in parallel)")
    p.add_argument("--json", action="store_true", help="one JSON object")
    a = p.parse_args(argv)
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    for c in cases:
        case_setup(c)
    all_configs = {"today": json.loads(a.old_options), "new": json.loads(a.new_options)}
    configs = {c.strip(): all_configs[c.strip()] for c in a.configs.split(",") if c.strip()}
    t0 = time.perf_counter()
    if a.from_saved:
        res = load_saved(a.from_saved)
        configs = {c: all_configs.get(c, {}) for c in res["time_s"]}
    else:
        res = run(cases, int(a.draws), configs, a.seed, save=a.save, randomise=a.randomise)
    summ = summarise(res)
    med = {c: (float(np.median(v)) if v else None) for c, v in res["time_s"].items()}
    result = {"randomise": bool(a.randomise), "summary": summ, "median_update_s": med, "errors": res["errors"],
              "draws": int(a.draws), "configs": configs, "total_s": time.perf_counter() - t0,
              "load_average": os.getloadavg() if hasattr(os, "getloadavg") else None}
    if a.json:
        print(json.dumps(result, default=float))
        return 0
    print(f"identification benchmark: {a.draws if not a.from_saved else 'saved'} draw(s) per case, configs "
          f"{json.dumps(configs)}, physics {'random per draw' if a.randomise else 'fixed'}")
    for cname, err in res["errors"].items():
        print(f"  [{cname}] not run: {err}")
    print(f"{'case':11s} {'config':6s} {'quantity':10s} {'bias %':>9s} {'rms %':>9s} {'stated %':>9s} "
          f"{'coverage':>9s} {'z rms':>6s}  adequate / law")
    for case, per in summ.items():
        for cname, e in per.items():
            adequate = "".join(str(x)[0] for x in e["adequate"]) or "-"
            laws = [str(x)[:4] for x in e["laws"]]
            adequate += " " + ", ".join(f"{lw} {laws.count(lw)}" for lw in sorted(set(laws)))
            first = True
            for q, m in e.items():
                if not isinstance(m, dict):
                    continue
                print(f"{case:11s} {cname:6s} {q:10s} {100 * m['bias']:9.2f} {100 * m['rms']:9.2f} "
                      f"{100 * m['stated']:9.3f} {m['covered']:>4d}/{m['n']:<4d} {m['z_rms']:6.2f}  "
                      f"{adequate if first else ''}")
                first = False
            if e["bands_fitted"]:
                bc = np.asarray(e["bands_chi2_reduced"], float)
                print(f"{case:11s} {cname:6s} bands fitted in {e['bands_fitted']} of {len(e['laws'])} draws, "
                      f"chosen in {e['laws'].count('bands')}; its chi2/dof {np.nanmin(bc):.3g}..{np.nanmax(bc):.3g}")
            if e["n_failed"]:
                print(f"{case:11s} {cname:6s} {e['n_failed']} of {e['n_draws']} update(s) failed")
    base = med.get("today")
    for cname, v in med.items():
        ratio = f" ({v / base:.2f} x today)" if v and base else ""
        print(f"median time per update [{cname}]: {v if v is None else f'{v:.2f} s'}{ratio}")
    print(f"total {result['total_s']:.0f} s, load average {result['load_average']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
