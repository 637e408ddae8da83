"""Benchmark: ematk PolyMAX vs sdypy-EMA LSCF on identical synthetic FRFs.

Both tools get the same noisy accelerances of a system with known modes
(hysteretic, seeded noise relative to each FRF's RMS) in the same run.
sdypy-EMA's poles are picked with ``select_closest_poles`` at the *true*
natural frequencies in the band (an advantage for the peer: ematk selects its poles
automatically); its residues come from its ``get_constants`` (LSFD), so both
timings include poles and residues.  sdypy reports viscous (f_n, zeta); they
are converted to the hysteretic (f_r, eta) of the truth by
``lambda^2 = omega_p^2`` (:func:`ematk.modal.poles.viscous_to_hysteretic`).

Scenarios: grid starting at 0 Hz (sdypy's home ground) and at 100.5 Hz (a
grid that does not contain 0 Hz nor multiples of the spacing).

Usage::

    python benchmarks/bench_modal.py            # table
    python benchmarks/bench_modal.py --json     # one JSON object
"""

from __future__ import annotations

import argparse
import importlib
import json
import time
import warnings

import numpy as np

from ematk.modal import make_modes, synthetic_frf
from ematk.modal.poles import viscous_to_hysteretic

pm = importlib.import_module("ematk.modal.lscf")

F_HZ = np.array([90.0, 230.0, 236.0, 410.0, 640.0, 870.0])
ETA = np.array([0.01, 0.01, 0.01, 0.08, 0.005, 0.03])
N_OUT = 5


def make_case(f0: float, noise: float, seed: int):
    rng = np.random.default_rng(seed)
    phi = rng.standard_normal((N_OUT, F_HZ.size))
    phi[0] = np.sign(phi[0]) * np.maximum(np.abs(phi[0]), 0.3)
    truth = make_modes(F_HZ, phi, eta=ETA, modal_mass=0.02 / ETA, reference_index=[0])
    f = np.arange(f0, 1000.0 + 1e-9, 1.0)
    frf = synthetic_frf(f, truth, kind="accelerance", noise=noise, seed=seed + 1)
    return truth, frf


def run_ematk(frf):
    t0 = time.perf_counter()
    table = pm.polymax(frf)
    dt = time.perf_counter() - t0
    return table.f_hz, table.eta, dt


def run_sdypy(frf, lower: float, approx_f_hz: np.ndarray):
    from sdypy import EMA

    H = np.asarray(frf.data[:, :, 0]).T  # (n_out, n_f)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        m = EMA.Model(
            frf=H,
            freq=np.asarray(frf.f),
            lower=lower,
            upper=1000.0,
            pol_order_high=60,
            frf_form="accelerance",
        )
        m.get_poles("lscf", show_progress=False)
        m.select_closest_poles(approx_f_hz)
        m.get_constants(whose_poles="own", FRF_ind="all")
        dt = time.perf_counter() - t0
    fr, eta = viscous_to_hysteretic(np.asarray(m.nat_freq), np.asarray(m.nat_xi))
    return fr, eta, dt


def match(f_est, eta_est, truth):
    """Relative errors of the estimate nearest to each true mode (NaN if none within 2 %)."""
    ef = np.full(truth.n_modes, np.nan)
    ee = np.full(truth.n_modes, np.nan)
    f_est = np.asarray(f_est, float)
    eta_est = np.asarray(eta_est, float)
    ok = np.isfinite(f_est) & np.isfinite(eta_est)
    f_est, eta_est = f_est[ok], eta_est[ok]
    for r, fr in enumerate(truth.f_hz):
        if f_est.size == 0:
            break
        j = int(np.argmin(np.abs(f_est - fr)))
        if abs(f_est[j] / fr - 1) < 0.02:
            ef[r] = f_est[j] / fr - 1
            ee[r] = eta_est[j] / truth.eta[r] - 1
    return ef, ee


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
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3, help="timing repeats (minimum is kept)")
    args = ap.parse_args(argv)

    out = {
        "noise": args.noise,
        "seed": args.seed,
        "f_hz": F_HZ.tolist(),
        "eta": ETA.tolist(),
        "scenarios": {},
    }
    for name, f0 in (("grid_0Hz", 0.0), ("grid_100.5Hz", 100.5)):
        truth, frf = make_case(f0, args.noise, args.seed)
        lower = max(5.0, f0)
        ours = [run_ematk(frf) for _ in range(args.repeat)]
        peer = [run_sdypy(frf, lower, F_HZ[F_HZ > lower]) for _ in range(args.repeat)]
        t_e = min(o[2] for o in ours)
        t_s = min(p[2] for p in peer)
        ef_e, ee_e = match(ours[0][0], ours[0][1], truth)
        ef_s, ee_s = match(peer[0][0], peer[0][1], truth)
        n_e = int(np.asarray(ours[0][0]).size)
        modes_in_band = truth.f_hz >= f0
        sc = {
            "n_modes_true": int(np.sum(modes_in_band)),
            "n_modes_ematk": n_e,
            "ematk": {"time_s": t_e, "f_rel_err": ef_e.tolist(), "eta_rel_err": ee_e.tolist()},
            "sdypy": {"time_s": t_s, "f_rel_err": ef_s.tolist(), "eta_rel_err": ee_s.tolist()},
            "time_ratio_ematk_over_sdypy": t_e / t_s,
        }
        ok = modes_in_band
        with np.errstate(invalid="ignore"):
            sc["ematk_at_least_as_accurate_every_mode"] = bool(
                np.all(np.abs(ef_e[ok]) <= np.nan_to_num(np.abs(ef_s[ok]), nan=np.inf))
                and np.all(np.abs(ee_e[ok]) <= np.nan_to_num(np.abs(ee_s[ok]), nan=np.inf))
            )
        out["scenarios"][name] = sc

    if args.json:
        print(json.dumps(_finite(out)))
        return 0
    print(f"ematk PolyMAX vs sdypy-EMA LSCF, noise {args.noise:g} x RMS, seed {args.seed}")
    for name, sc in out["scenarios"].items():
        print(f"\n{name}: true modes {sc['n_modes_true']}, ematk found {sc['n_modes_ematk']}")
        print(
            f"{'f_hz':>8} {'eta':>7} | {'ematk df/f':>11} {'deta/eta':>9} | {'sdypy df/f':>11} {'deta/eta':>9}"
        )
        for r in range(F_HZ.size):
            e, s = sc["ematk"], sc["sdypy"]
            print(
                f"{F_HZ[r]:8.1f} {ETA[r]:7.3f} | {e['f_rel_err'][r]:11.2e} {e['eta_rel_err'][r]:9.2e} | "
                f"{s['f_rel_err'][r]:11.2e} {s['eta_rel_err'][r]:9.2e}"
            )
        print(
            f"time: ematk {sc['ematk']['time_s']:.3f} s, sdypy {sc['sdypy']['time_s']:.3f} s "
            f"(ratio {sc['time_ratio_ematk_over_sdypy']:.2f}); ematk at least as accurate on every mode: "
            f"{sc['ematk_at_least_as_accurate_every_mode']}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
