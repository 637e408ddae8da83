"""Benchmark: ematk rfp / grfp / PolyMAX next to sdypy-EMA (LSCF and its LSFD) on the same data.

Sections (all in one run, same data for both tools):

* ``measured``: the three measured beam accelerances
  ``../shared/data/pyuff/meas_point_{1,2,3}.txt`` (1 accelerometer, 3 hammer
  points), band 20-995 Hz.  ematk ``polymax`` (default: automatic selection
  and ML pole update included) against sdypy-EMA's LSCF poles
  (``pol_order_high=60``), and LSCF + ``select_closest_poles`` at the peaks of
  the summed magnitude + ``get_constants`` (LSFD).  Minimum time over
  ``--repeat`` runs, modes found, frequencies.
* ``random``: ``--systems`` random systems of :mod:`ematk.modal.random_systems`
  (5-6 modes 60-900 Hz, a pair 2 % apart at eta 0.01, the others eta
  0.005-0.1, 6 responses, complex noise ``--noise`` of each FRF's RMS, kinds
  cycling accelerance/mobility/receptance) x ``--draws`` noise draws each.
  Per method (polymax, rfp on the driving point, grfp; each with and
  without the refinement; circle fit and peak picking on all responses):
  modes with modal SNR >= 6 (the rule of
  :mod:`ematk.modal.selection`) found / missed, spurious modes, close pairs
  resolved / flagged, largest relative errors of f and eta, time; and the
  fraction of found modes whose 95 % intervals ``f +- 1.96 f_std`` and
  ``eta +- 1.96 eta_std`` hold the truth (with its binomial standard error,
  and for the close-pair modes alone), the std of ``error / stated std``,
  and the median ratio of the stated ``f_std`` and ``eta_std`` and the rms
  errors to the Cramér-Rao bound at the truth
  (:func:`ematk.modal.crb.cramer_rao`).  Peak picking states no standard
  deviations (its modes are counted under "no std").  sdypy-EMA (LSCF + LSFD) on the same
  data gets its poles picked at the *true* frequencies (an advantage: it has
  no automatic selection, and no standard deviations).
* ``ml``: the maximum-likelihood estimator that polymax and grfp end at
  (:func:`ematk.modal.lsfd.lsfd_arrays`, ``refine=True``), started at the true
  poles, on ``--ml-systems`` x ``--ml-draws`` further draws: the coverage of
  its intervals with many more intervals than the random section affords.
* ``memory``: PolyMAX on 300 FRFs x 4097 lines (and with ``--big`` 2000 x
  4097): time and peak of ``tracemalloc`` against the target ``20 x data + 500 MB``.

Usage::

    python benchmarks/bench_modal.py               # all sections, table
    python benchmarks/bench_modal.py --quick       # fewer systems / draws
    python benchmarks/bench_modal.py --json        # one JSON object
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

from ematk import FRF, modal
from ematk.io import read_csv_frf
from ematk.modal import ModalTable
from ematk.modal.crb import cramer_rao
from ematk.modal.poles import viscous_to_hysteretic
from ematk.modal.random_systems import match_modes, modal_snr, random_system
from ematk.modal.selection import SNR_MIN

pm = importlib.import_module("ematk.modal.lscf")

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "pyuff"
BAND = (20.0, 995.0)
KINDS = ("accelerance", "mobility", "receptance")
METHODS = ("polymax", "polymax_no_refine", "rfp", "rfp_no_refine", "grfp", "grfp_no_refine", "circle", "peak")


def fit(method: str, frf: FRF) -> ModalTable:
    refine = not method.endswith("_no_refine")
    name = method.replace("_no_refine", "")
    if name == "rfp":
        return modal.rfp(frf.select(response=["1Z+"], reference=["1Z+"]), refine=refine)
    if name == "grfp":
        return modal.global_rfp(frf, refine=refine)
    if name in ("circle", "peak"):
        with warnings.catch_warnings():  # under-resolved bandwidths (peak picking)
            warnings.simplefilter("ignore", UserWarning)
            return (modal.circle_fit if name == "circle" else modal.peak_picking)(frf)
    return pm.polymax(frf, refine=refine)


def timed(fn, repeat: int = 1):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


# ---------------------------------------------------------------- measured
def measured(repeat: int) -> dict:
    from scipy.signal import find_peaks
    from sdypy import EMA

    frfs = [read_csv_frf(DATA / f"meas_point_{k}.txt", f0=0.0, df=1.0, kind="accelerance",
                         response="100Z+", reference=f"{k}Z+") for k in (1, 2, 3)]
    frf = FRF(frfs[0].f, np.concatenate([x.data for x in frfs], axis=2), ["100Z+"],
              [str(x.reference[0]) for x in frfs], kind="accelerance")
    H = np.array([x.data[:, 0, 0] for x in frfs])
    f = np.asarray(frfs[0].f)

    def sdypy_poles():
        m = EMA.Model(frf=H, freq=f, lower=BAND[0], upper=BAND[1], pol_order_high=60, frf_form="accelerance")
        m.get_poles("lscf", show_progress=False)
        return m

    s = np.abs(H).sum(axis=0)
    s[0] = 0.0
    pk, _ = find_peaks(s, prominence=5 * np.median(s))
    pk = pk[(f[pk] > BAND[0]) & (f[pk] < BAND[1])]

    def sdypy_full():
        m = sdypy_poles()
        m.select_closest_poles(f[pk])
        m.get_constants(whose_poles="own", FRF_ind="all")
        return m

    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):
        warnings.simplefilter("ignore")
        # interleaved repeats (the same load for both tools), minimum kept
        t_e = t_raw = t_p = t_f = np.inf
        for _ in range(repeat):
            table, t = timed(lambda: pm.polymax(frf, BAND))
            t_e = min(t_e, t)
            _, t = timed(sdypy_poles)
            t_p = min(t_p, t)
            _, t = timed(lambda: pm.polymax(frf, BAND, refine=False))
            t_raw = min(t_raw, t)
            m, t = timed(sdypy_full)
            t_f = min(t_f, t)
    fr, _ = viscous_to_hysteretic(np.asarray(m.nat_freq), np.asarray(m.nat_xi))
    return {
        "ematk_polymax_s": t_e,
        "ematk_polymax_no_refine_s": t_raw,
        "sdypy_lscf_poles_s": t_p,
        "sdypy_lscf_lsfd_s": t_f,
        "ratio_vs_sdypy_lscf": t_e / t_p,
        "ratio_vs_sdypy_lscf_lsfd": t_e / t_f,
        "ematk_f_hz": table.f_hz.tolist(),
        "ematk_f_std_hz": table.f_std.tolist(),
        "sdypy_f_hz": np.asarray(fr).tolist(),
        "per_frf": {
            method: [fit_single(method, x).f_hz.size for x in frfs] for method in ("rfp", "polymax")
        },
    }


def fit_single(method: str, frf: FRF) -> ModalTable:
    return modal.rfp(frf, BAND) if method == "rfp" else pm.polymax(frf, BAND)


# ------------------------------------------------------------------ random
def sdypy_random(s) -> tuple[np.ndarray, np.ndarray, float]:
    from sdypy import EMA

    H = s.H[:, :, 0].T
    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):  # sdypy's progress bars
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        m = EMA.Model(frf=H, freq=s.f, lower=float(s.f[0]), upper=float(s.f[-1]), pol_order_high=60,
                      frf_form=s.kind)
        m.get_poles("lscf", show_progress=False)
        m.select_closest_poles(s.f_hz)
        m.get_constants(whose_poles="own", FRF_ind="all")
        dt = time.perf_counter() - t0
    fr, eta = viscous_to_hysteretic(np.asarray(m.nat_freq), np.asarray(m.nat_xi))
    return np.asarray(fr), np.asarray(eta), dt


def truth_table(s) -> ModalTable:
    lam2 = (2 * np.pi * s.f_hz) ** 2 * (1 + 1j * s.eta)
    return ModalTable(lambda2=lam2, residues=s.A[:, :, None],
                      response=[f"{j}Z+" for j in range(1, s.A.shape[1] + 1)], reference=["1Z+"])


def _counter() -> dict:
    return dict(fits=0, clear=0, found_clear=0, missed=0, spurious=0, weak=0, found_weak=0,
                pairs=0, pairs_resolved=0, pairs_flagged=0, time_s=0.0, max_f_rel_err=0.0,
                max_eta_rel_err=0.0, z_f=[], z_eta=[], std_over_crb=[], err_over_crb=[], eta_std_over_crb=[],
                eta_err_over_crb=[], z_eta_pair=[], n_inf=0)


def random_section(n_systems: int, n_draws: int, noise: float, methods: tuple = METHODS) -> dict:
    """Random systems x noise draws: detection counts, accuracy, 95 % coverage, CRB ratios.

    System ``k`` is :func:`random_system` (seed ``500 + k``, kinds cycling), draw ``d`` its
    noise redrawn with seed ``10_000 + 100 k + d``.  Counts are over modes with modal SNR >=
    SNR_MIN ("clear"; rfp: the SNR of its one FRF); coverage over every true mode found:
    ``|est - true| < 1.96 std``.  sdypy-EMA (LSCF + LSFD, poles picked at the *true*
    frequencies: it has no automatic selection) on the same data.
    """
    methods = tuple(m for m in methods if m != "sdypy") + (("sdypy",) if "sdypy" in methods else ())
    out = {m: _counter() for m in methods}
    for k in range(n_systems):
        base = random_system(500 + k, KINDS[k % 3], noise=noise, df=1.0)
        tt = truth_table(base)
        bounds = {"all": cramer_rao(base.f, tt, base.kind, base.sigma[:, None]),
                  "one": cramer_rao(base.f, tt, base.kind, base.sigma[:1, None], response=["1Z+"],
                                    reference=["1Z+"])}
        snr_one = modal_snr(base.f, base.f_hz, base.eta, base.A[:, :1], base.sigma[:1], base.kind)
        for d in range(n_draws):
            s = base.redraw(10_000 + 100 * k + d)
            for method in methods:
                c = out[method]
                if method == "sdypy":
                    f_est, eta_est, dt = sdypy_random(s)
                    table = None
                else:
                    table, dt = timed(lambda method=method, s=s: fit(method, s.frf()))
                    f_est, eta_est = table.f_hz, table.eta
                single = method.startswith("rfp")
                snr = snr_one if single else base.snr
                bound = bounds["one" if single else "all"]
                hit, spur = match_modes(s.f_hz, s.eta, f_est)
                clear = snr >= SNR_MIN
                c["fits"] += 1
                c["clear"] += int(clear.sum())
                c["found_clear"] += int(np.sum(hit[clear] >= 0))
                c["missed"] += int(np.sum(hit[clear] < 0))
                c["weak"] += int(np.sum(~clear))
                c["found_weak"] += int(np.sum(hit[~clear] >= 0))
                c["spurious"] += int(spur.sum())
                c["time_s"] += dt
                a, b = s.pair
                if clear[a] and clear[b]:
                    c["pairs"] += 1
                    both = hit[a] >= 0 and hit[b] >= 0
                    c["pairs_resolved"] += int(both)
                    flag = None if table is None else table.extra.get("pair")
                    if flag is not None and both:
                        c["pairs_flagged"] += int(bool(flag[hit[a]]) and bool(flag[hit[b]]))
                for i, j in enumerate(hit):
                    if j < 0:
                        continue
                    c["max_f_rel_err"] = max(c["max_f_rel_err"], float(abs(f_est[j] / s.f_hz[i] - 1)))
                    c["max_eta_rel_err"] = max(c["max_eta_rel_err"], float(abs(eta_est[j] / s.eta[i] - 1)))
                    if table is None:
                        continue
                    c["err_over_crb"].append((f_est[j] - s.f_hz[i]) / bound.f_std[i])
                    c["eta_err_over_crb"].append((eta_est[j] - s.eta[i]) / bound.eta_std[i])
                    fs, es = float(table.f_std[j]), float(table.eta_std[j])
                    if not (np.isfinite(fs) and np.isfinite(es) and fs > 0 and es > 0):
                        c["n_inf"] += 1  # no interval (peak picking: no uncertainty model)
                        continue
                    c["z_f"].append((f_est[j] - s.f_hz[i]) / fs)
                    c["z_eta"].append((eta_est[j] - s.eta[i]) / es)
                    if i in (a, b):
                        c["z_eta_pair"].append(c["z_eta"][-1])
                    c["std_over_crb"].append(fs / bound.f_std[i])
                    c["eta_std_over_crb"].append(es / bound.eta_std[i])
        # progress (and a partial record if the run is cut short)
        part = {m: {key: (float(np.mean(np.abs(np.asarray(v)) < 1.96)) if key in ("z_f", "z_eta") and v else v)
                    for key, v in c.items() if key in _SCALARS + ("z_f", "z_eta")}
                for m, c in out.items()}
        print(f"random: system {k + 1}/{n_systems} done: {json.dumps(_finite(part))}", file=sys.stderr, flush=True)
    for c in out.values():
        zf, ze, zp = (np.asarray(c.pop(k)) for k in ("z_f", "z_eta", "z_eta_pair"))
        r, e = np.asarray(c.pop("std_over_crb")), np.asarray(c.pop("err_over_crb"))
        re, ee = np.asarray(c.pop("eta_std_over_crb")), np.asarray(c.pop("eta_err_over_crb"))
        c["intervals"] = int(zf.size)
        c["coverage_f"] = _cover(zf)
        c["coverage_eta"] = _cover(ze)
        # binomial standard error of a 95 % coverage measured on this many intervals
        c["coverage_se"] = float(np.sqrt(0.95 * 0.05 / zf.size)) if zf.size else float("nan")
        c["pair_intervals"] = int(zp.size)
        c["coverage_eta_pair"] = _cover(zp)
        c["sd_z_f"] = float(np.std(zf)) if zf.size else float("nan")
        c["sd_z_eta"] = float(np.std(ze)) if ze.size else float("nan")
        c["median_f_std_over_crb"] = float(np.median(r)) if r.size else float("nan")
        c["rms_f_error_over_crb"] = float(np.sqrt(np.mean(e**2))) if e.size else float("nan")
        c["median_eta_std_over_crb"] = float(np.median(re)) if re.size else float("nan")
        c["rms_eta_error_over_crb"] = float(np.sqrt(np.mean(ee**2))) if ee.size else float("nan")
    return out


_SCALARS = ("fits", "clear", "found_clear", "missed", "spurious", "weak", "found_weak", "pairs",
            "pairs_resolved", "pairs_flagged", "time_s", "max_f_rel_err", "max_eta_rel_err", "n_inf")


def _cover(z: np.ndarray) -> float:
    """Fraction of intervals ``est +- 1.96 std`` that hold the truth (z = error / std)."""
    return float(np.mean(np.abs(z) < 1.96)) if z.size else float("nan")


# ---------------------------------------------------------------------- ml
def ml_section(n_systems: int, n_draws: int, noise: float) -> dict:
    """Coverage of the ML estimator itself over many draws (no selection: started at the truth).

    The automatic selection of polymax and grfp ends at the maximum-likelihood poles of
    :func:`ematk.modal.lsfd.lsfd_arrays` (``refine=True``) with their covariance; this section
    runs that estimator alone from the *true* poles (cheap: 0.1-0.4 s per fit) on many more
    draws than the random section can afford, to separate the calibration of ``s^2 (J^T J)^-1``
    from the sampling error of a small benchmark.  System ``k`` as in the random section, draw
    ``d`` with noise seed ``20_000 + 100 k + d`` (other draws than the random section's).
    Coverage overall, for the close-pair modes and the others, the std of
    ``z = error / stated std`` and the median stated eta_std / CRB.
    """
    from ematk.modal.lsfd import lsfd_arrays

    z = {"f": [], "eta": [], "pair": [], "ratio_eta": [], "ratio_f": []}
    t0 = time.perf_counter()
    for k in range(n_systems):
        base = random_system(500 + k, KINDS[k % 3], noise=noise, df=1.0)
        bound = cramer_rao(base.f, truth_table(base), base.kind, base.sigma[:, None])
        lam2 = (2 * np.pi * base.f_hz) ** 2 * (1 + 1j * base.eta)
        for d in range(n_draws):
            s = base.redraw(20_000 + 100 * k + d)
            out = lsfd_arrays(s.f, s.H, lam2, s.kind, refine=True)
            f_est = np.sqrt(out["lambda2"].real) / (2 * np.pi)
            eta_est = out["lambda2"].imag / out["lambda2"].real
            z["f"] += list((f_est - s.f_hz) / out["f_std"])
            z["eta"] += list((eta_est - s.eta) / out["eta_std"])
            z["pair"] += [i in s.pair for i in range(s.f_hz.size)]
            z["ratio_eta"] += list(out["eta_std"] / bound.eta_std)
            z["ratio_f"] += list(out["f_std"] / bound.f_std)
    zf, ze, pr = np.asarray(z["f"]), np.asarray(z["eta"]), np.asarray(z["pair"], bool)
    return {"systems": n_systems, "draws": n_draws, "intervals": int(zf.size),
            "coverage_f": _cover(zf), "coverage_eta": _cover(ze),
            "coverage_se": float(np.sqrt(0.95 * 0.05 / max(zf.size, 1))),
            "pair_intervals": int(pr.sum()), "coverage_eta_pair": _cover(ze[pr]),
            "coverage_eta_other": _cover(ze[~pr]), "sd_z_f": float(np.std(zf)), "sd_z_eta": float(np.std(ze)),
            "sd_z_eta_pair": float(np.std(ze[pr])), "sd_z_eta_other": float(np.std(ze[~pr])),
            "median_f_std_over_crb": float(np.median(z["ratio_f"])),
            "median_eta_std_over_crb": float(np.median(z["ratio_eta"])),
            "time_s": time.perf_counter() - t0}


# ------------------------------------------------------------------ memory
def memory_case(n_out: int) -> dict:
    s = random_system(3, "accelerance", n_out=n_out, f_min=20.0, f_max=1000.0, df=980.0 / 4096)
    frf = s.frf()
    del s
    data_mb = frf.data.nbytes / 1e6
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        table = pm.polymax(frf)
        result = f"{table.n_modes} modes"
    except Exception as exc:  # noqa: BLE001 - the benchmark reports any failure
        result = f"{type(exc).__name__}: {exc}"
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return {"n_out": n_out, "n_f": int(frf.n_f), "data_mb": data_mb, "peak_mb": peak,
            "limit_mb": 20 * data_mb + 500, "time_s": dt, "result": result}


def _finite(x):
    """NaN -> None (strict JSON)."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--noise", type=float, default=0.01, help="noise std / FRF RMS [-]")
    ap.add_argument("--systems", type=int, default=12, help="random systems")
    ap.add_argument("--draws", type=int, default=5, help="noise draws of each random system")
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats (minimum is kept)")
    ap.add_argument("--quick", action="store_true", help="4 systems, 2 draws, 1 repeat")
    ap.add_argument("--big", action="store_true", help="also 2000 FRFs x 4097 lines")
    ap.add_argument("--sections", default="measured,random,ml,memory")
    ap.add_argument("--ml-systems", type=int, default=16, help="systems of the ml section")
    ap.add_argument("--ml-draws", type=int, default=25, help="noise draws per system of the ml section")
    ap.add_argument("--methods", default=",".join(METHODS + ("sdypy",)),
                    help="methods of the random section (sdypy = sdypy-EMA LSCF + LSFD)")
    args = ap.parse_args(argv)
    if args.quick:
        args.systems, args.draws, args.repeat = 4, 2, 1
    sections = args.sections.split(",")
    out: dict = {"noise": args.noise}
    if "measured" in sections:
        out["measured"] = measured(args.repeat)
    if "random" in sections:
        out["random"] = random_section(args.systems, args.draws, args.noise,
                                       tuple(m for m in args.methods.split(",") if m))
    if "ml" in sections:
        out["ml"] = ml_section(args.ml_systems, args.ml_draws, args.noise)
    if "memory" in sections:
        out["memory"] = [memory_case(300)] + ([memory_case(2000)] if args.big else [])
    if args.json:
        print(json.dumps(_finite(out)))
        return 0
    w = sys.stdout.write
    if "measured" in out:
        m = out["measured"]
        w("measured beam FRFs (3 references), band 20-995 Hz\n")
        w(f"  ematk polymax {m['ematk_polymax_s']:.3f} s (refine=False {m['ematk_polymax_no_refine_s']:.3f} s); "
          f"sdypy LSCF poles {m['sdypy_lscf_poles_s']:.3f} s, LSCF+LSFD {m['sdypy_lscf_lsfd_s']:.3f} s; "
          f"ratio {m['ratio_vs_sdypy_lscf']:.2f} / {m['ratio_vs_sdypy_lscf_lsfd']:.2f}\n")
        w(f"  ematk f [Hz] {np.round(m['ematk_f_hz'], 2)}  f_std {np.round(m['ematk_f_std_hz'], 4)}\n")
        w(f"  sdypy f [Hz] {np.round(m['sdypy_f_hz'], 2)}\n")
        w(f"  modes per single FRF: {m['per_frf']}\n")
    if "random" in out:
        w(f"\nrandom systems: {args.systems} systems x {args.draws} noise draws, noise {args.noise:g}; "
          f"clear = modal SNR >= {SNR_MIN:g}\n")
        w(f"  {'method':18s} {'clear':>5s} {'found':>5s} {'missed':>6s} {'spur':>4s} {'weak':>4s} "
          f"{'wfound':>6s} {'pairs':>5s} {'resolv':>6s} {'flag':>4s} {'max df/f':>9s} {'max deta/eta':>12s} "
          f"{'time s':>7s}\n")
        for k, c in out["random"].items():
            w(f"  {k:18s} {c['clear']:5d} {c['found_clear']:5d} {c['missed']:6d} {c['spurious']:4d} "
              f"{c['weak']:4d} {c['found_weak']:6d} {c['pairs']:5d} {c['pairs_resolved']:6d} "
              f"{c['pairs_flagged']:4d} {c['max_f_rel_err']:9.2e} {c['max_eta_rel_err']:12.2e} {c['time_s']:7.1f}\n")
        w("  (sdypy: LSCF + LSFD with the poles picked at the true frequencies; no automatic selection)\n")
        w("\n  95 % intervals (every true mode found), next to the Cramer-Rao bound at the truth\n")
        w("  (n: intervals; no std: modes found without a finite std; se: binomial standard error of a\n"
          "  95 % coverage on n intervals; sd z: std of error / stated std, 1 if calibrated; CRB of the\n"
          "  data each method fits: rfp the driving point, the others all responses)\n")
        w(f"  {'method':18s} {'n':>5s} {'no std':>6s} {'cov f':>6s} {'cov eta':>7s} {'se':>6s} {'eta pair':>8s} "
          f"{'sd z f':>6s} {'sd z eta':>8s} {'f_std/CRB':>9s} {'f err/CRB':>9s} {'eta_std/CRB':>11s} "
          f"{'eta err/CRB':>11s}\n")
        w(f"  {'':18s} {'':5s} {'':6s} {'':6s} {'':7s} {'':6s} {'':8s} {'':6s} {'':8s} {'median':>9s} "
          f"{'rms':>9s} {'median':>11s} {'rms':>11s}\n")
        for k in [m for m in out["random"] if m != "sdypy"]:
            c = out["random"][k]
            w(f"  {k:18s} {c['intervals']:5d} {c['n_inf']:6d} {c['coverage_f']:6.3f} {c['coverage_eta']:7.3f} "
              f"{c['coverage_se']:6.3f} {c['coverage_eta_pair']:8.3f} {c['sd_z_f']:6.2f} {c['sd_z_eta']:8.2f} "
              f"{c['median_f_std_over_crb']:9.2f} {c['rms_f_error_over_crb']:9.2f} "
              f"{c['median_eta_std_over_crb']:11.2f} {c['rms_eta_error_over_crb']:11.2f}\n")
    if "ml" in out:
        c = out["ml"]
        w(f"\nML estimator alone (started at the true poles): {c['systems']} systems x {c['draws']} draws, "
          f"{c['intervals']} intervals ({c['pair_intervals']} close-pair modes), {c['time_s']:.0f} s\n")
        w(f"  coverage f {c['coverage_f']:.3f}, eta {c['coverage_eta']:.3f} (se {c['coverage_se']:.3f}); "
          f"eta pair modes {c['coverage_eta_pair']:.3f}, others {c['coverage_eta_other']:.3f}\n")
        w(f"  sd z f {c['sd_z_f']:.3f}, eta {c['sd_z_eta']:.3f} (pair {c['sd_z_eta_pair']:.3f}, others "
          f"{c['sd_z_eta_other']:.3f}); median f_std/CRB {c['median_f_std_over_crb']:.3f}, "
          f"eta_std/CRB {c['median_eta_std_over_crb']:.3f}\n")
    if "memory" in out:
        w("\nmemory (tracemalloc peak)\n")
        for r in out["memory"]:
            w(f"  {r['n_out']} x {r['n_f']}: data {r['data_mb']:.0f} MB, peak {r['peak_mb']:.0f} MB "
              f"(target {r['limit_mb']:.0f} MB), {r['time_s']:.1f} s, {r['result']}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
