"""Speed of the beam models (issue 3), all ratios measured in one run.

Usage::

    python benchmarks/bench_beam.py          # human-readable
    python benchmarks/bench_beam.py --json   # one JSON object (seconds, ratios)

Measured (median wall time of repeated runs, after one warm-up call):

1. Exact eigen-solve of the first 10 modes of the Table 2 case with the
   completeness proof, against the 18-element FE eigen-solve of the same case
   (goal: ratio < 1), like with like, in two settings, timed in alternation:

   * warm (``exact_eigen_s`` / ``fe18_eigen_s``, ``exact_vs_fe18_ratio``):
     the same system solved again -- the exact solver reuses its per-system
     constants (layout, assembly maps), the FE model is built once and only
     its eigen-solve (``FEModel.modes``) is timed;
   * cold (``exact_eigen_cold_s`` / ``fe18_eigen_cold_s``,
     ``exact_vs_fe18_cold_ratio``): a new system on every call (kbar changed by
     1e-7 relative, as in an updating loop that varies kbar, R or gamma) --
     ``exact_modes`` against ``fe_modes`` (mesh, assembly and eigen-solve);
   * for information, a new support geometry on every call (the Fig. 4 layout,
     supports 0.05 m inside the ends moved by up to 1 mm, as in an update of the
     support positions): ``exact_eigen_newgeom_s`` / ``fe18_eigen_newgeom_s``.
2. ``equal_accuracy``: the FE mesh that reaches a given relative frequency
   accuracy on every mode up to 3 kHz (the exact model agrees with a
   Richardson-extrapolated FE to ~1e-8, so it is at least that accurate),
   found from the measured h^-2 convergence and checked; its build and
   eigen-solve time (sparse shift-invert, the fastest FE path) over the cold
   exact solve of the same band (goal >= 100x).  ``fe_error_by_mesh`` shows
   why no FE mesh reaches the exact model's accuracy: beyond ~600 elements
   round-off (in the near-rigid support modes) exceeds the discretisation
   error; ``fe_mode_error_by_mesh`` shows it per mode: the flexural modes
   converge fast and are then lost to round-off, the axial mode (linear rod
   elements) converges as h^2, so no single mesh serves both.
3. ``exact_frf_3500_s``: exact direct accelerance at 3500 lines (goal < 20 ms).
4. ``sweep_200x9_s``: 200-point kbar sweep tracking 9 modes, exact model
   with warm starts (goal < 1 s); the 18-element FE sweep for reference.
5. ``model_eval_*``: one evaluation of the mass-loaded Fig. 4 test model as an
   updating loop needs it (force at x = 0, four ``w`` and one ``u`` response,
   4 g accelerometer, exponential window, 5..3600 Hz): ``_pairs_s`` as
   ``ematk.update`` did it before issue 12 (one ``exact_frf_array`` call, layout
   and solve per direction pair, then per direction the full driving-point
   matrix of which only the diagonal is used) against ``_joint_s``: one call
   with a direction per output and one :func:`exact_driving_point_array` call,
   and ``_loaded_s``: :func:`exact_loaded_frf_array` (force and response points in
   one layout, one solve per line); ``model_eval_max_rel_diff`` is the largest
   relative difference from the per-pair result.

6. Issue 13 (dynamic stiffness method, ``ematk.beam.dsm``), the Fig. 4 layout (supports 0.05 m
   inside the ends, force at 0, responses at 0, 0.1, 0.35, 0.6 (w) and L (u)), exponential window,
   3500 lines 5..3600 Hz, accelerance:

   * ``dsm_timo_frf_s`` / ``exact_euler_frf_s`` (``dsm_timo_over_euler_frf``, goal <= 1.5): the
     Timoshenko direct FRF against today's Euler exact FRF of the same system, in alternation;
   * ``dsm_law_frf_s`` (goal < 20 ms): the same with fractional-law supports (Timoshenko; the member
     matrices cached from the previous call, as in an updating loop that varies the supports;
     ``dsm_law_frf_cold_s`` without the cache; ``dsm_law_over_euler_frf``: against the Euler exact
     FRF in alternation, the ratio that survives the machine's load) and
     ``dsm_law_loaded_s`` with a 4 g accelerometer (``exact_loaded_frf_array``, the updating
     engine's call);
   * ``dsm_timo_modes_s`` / ``exact_euler_modes_s`` (``dsm_timo_over_euler_modes``, goal <= 1.5):
     10 modes of the Table 2 case (the dsm's eigen-solve is seeded and counted by the
     Wittrick-Williams count, :mod:`ematk.beam.dsm.count`: no FE); ``dsm_timo_modes_fe_seeded_s``
     the former FE-seeded path (24 + 48 elements) for comparison;
   * ``fe_timo_frf_by_mesh``: the Timoshenko FE direct FRF at 20, 40, 80, 160 elements, its time
     and its largest error relative to the peak against the dsm (the FE of equal accuracy);
   * ``dsm_timo_over_euler_modes_cpu``: the same eigen-solve ratio by CPU time (``process_time``;
     on the shared machine wall time is hit unevenly by the load); ``..._cold_cpu``: a new system
     on every call (neither the Euler layout cache nor the dsm nodal-model cache hits);
     ``dsm_reference_over_fast_modes_cpu``: the numpy reference path of the counted solve
     (``dsm.modes._FAST = False``) over the compiled one;
     ``dsm_timo_over_euler_modes_3500``: the Table 2 case's modes to 3500 Hz (``f_max``);
     ``fe_timo_modes_by_mesh``: Timoshenko FE modes at 20, 40, 80 (160) elements, time and largest
     frequency error against the dsm (the FE of equal accuracy for the eigen-solve);
   * ``dsm_law_modes_s``: the modes to 4 kHz of the measurements/ system (fractional mounts, laws at
     the complex eigenvalue; counted by the argument principle, ``dsm_law_modes_complete``) against
     ``fe_law_modes_by_mesh`` (the FE law modes at 12 and 20 elements, the report's former engine).

``--dsm-only`` runs section 6 alone; ``load_avg_start`` / ``load_avg_end`` are the 1-minute load averages.

BLAS threads are limited to one (``OPENBLAS_NUM_THREADS=1`` unless already
set): the matrices here are small, and on a shared machine multithreaded
BLAS made a 100x100 eigen-solve ten times slower.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

#: Largest FE mesh tried for the equal-accuracy comparison [-] (round-off grows as n^4).
MAX_ELEMENTS = 2000


def _median_time(fn, repeat: int) -> float:
    fn()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def _paired_median(fa, fb, repeat: int, clock=time.perf_counter) -> tuple[float, float]:
    """Median times of ``fa`` and ``fb`` [s] by ``clock`` (wall time), called in alternation (same machine load)."""
    fa()
    fb()
    ta, tb = [], []
    for _ in range(repeat):
        t = clock()
        fa()
        ta.append(clock() - t)
        t = clock()
        fb()
        tb.append(clock() - t)
    return float(np.median(ta)), float(np.median(tb))


class _Perturbed:
    """A new ``paper_setup`` system on every call (kbar scaled by 1 + 1e-7 each time)."""

    def __init__(self, kbar: float, R: float, gamma: float) -> None:
        self.kbar, self.R, self.gamma = kbar, R, gamma

    def __call__(self):
        from ematk.beam import paper_setup

        self.kbar *= 1.0 + 1e-7
        return paper_setup(self.kbar, self.R, self.gamma)


def _max_rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.sqrt(a.real) / np.sqrt(b.real) - 1)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--repeat", type=int, default=7, help="timed repetitions per item")
    parser.add_argument("--quick", action="store_true", help="skip the large equal-accuracy meshes")
    parser.add_argument("--dsm-only", action="store_true", help="only section 6 (issue 13, the dsm)")
    args = parser.parse_args(argv)

    from ematk.beam import paper_setup
    from ematk.beam.exact import (
        exact_driving_point_array,
        exact_frf_array,
        exact_loaded_frf_array,
        exact_modes,
    )
    from ematk.beam.fe import FEModel, fe_frf_array, fe_modes
    from ematk.beam.sweep import sweep_modes

    out: dict = {"blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"), "load_avg_start": os.getloadavg()[0]}
    system = paper_setup(34.0, 7.2, 0.1)
    if args.dsm_only:
        _dsm_section(args, out)
        return _print(args, out)

    # 1. exact vs 18-element FE eigen-solve, warm and cold
    ex10 = exact_modes(system, n_modes=10)
    out["exact_complete"] = bool(ex10.complete)
    out["exact_path"] = ex10.counts["path"]
    fe18 = FEModel(system, 18)
    rep = 5 * args.repeat
    out["exact_eigen_s"], out["fe18_eigen_s"] = _paired_median(
        lambda: exact_modes(system, n_modes=10), lambda: fe18.modes(n_modes=10), rep
    )
    out["exact_vs_fe18_ratio"] = out["exact_eigen_s"] / out["fe18_eigen_s"]
    new_ex, new_fe = _Perturbed(34.0, 7.2, 0.1), _Perturbed(34.0, 7.2, 0.1)
    out["exact_eigen_cold_s"], out["fe18_eigen_cold_s"] = _paired_median(
        lambda: exact_modes(new_ex(), n_modes=10), lambda: fe_modes(new_fe(), n_elements=18, n_modes=10), rep
    )
    out["exact_vs_fe18_cold_ratio"] = out["exact_eigen_cold_s"] / out["fe18_eigen_cold_s"]
    rng = np.random.default_rng(0)
    x_new = [(0.05 + 1e-3 * rng.random(), 0.8644 - 1e-3 * rng.random()) for _ in range(2 * args.repeat + 2)]
    it_ex, it_fe = iter(x_new), iter(x_new)
    out["exact_eigen_newgeom_s"], out["fe18_eigen_newgeom_s"] = _paired_median(
        lambda: exact_modes(paper_setup(34.0, 7.2, 0.1, x_supports=next(it_ex)), n_modes=10),
        lambda: fe_modes(paper_setup(34.0, 7.2, 0.1, x_supports=next(it_fe)), n_elements=18, n_modes=10),
        2 * args.repeat,
    )

    # 2. FE mesh of equal accuracy up to 3 kHz
    ex3k = exact_modes(system, f_max=3000.0)
    n3k = ex3k.lambda2.size
    new_3k = _Perturbed(34.0, 7.2, 0.1)
    out["exact_eigen_3khz_s"] = _median_time(lambda: exact_modes(new_3k(), f_max=3000.0), args.repeat)

    def fe_err(ne: int) -> float:
        lam = FEModel(system, ne).modes(n_modes=n3k).lambda2
        return _max_rel(lam, ex3k.lambda2)

    e1, e2 = fe_err(40), fe_err(80)
    p = float(np.log2(e1 / e2))  # observed convergence order in h
    eq = []
    targets = (1e-5,) if args.quick else (1e-5, 3e-6, 1e-6)
    for tol in targets:
        ne = min(int(np.ceil(80 * (e2 / tol) ** (1 / p))), MAX_ELEMENTS)
        err = fe_err(ne)
        while err > tol and ne < MAX_ELEMENTS:
            ne_next = min(int(ne * 1.15) + 1, MAX_ELEMENTS)
            err_next = fe_err(ne_next)
            if err_next >= err:
                break  # round-off regime: a finer mesh is less accurate
            ne, err = ne_next, err_next
        model = FEModel(system, ne)
        t_fe = _median_time(lambda m=model: m.modes(n_modes=n3k), max(2, args.repeat // 3))
        t_build = _median_time(lambda n_el=ne: FEModel(system, n_el), 2)
        eq.append(
            {
                "target_rel_error": tol,
                "n_elements": ne,
                "n_dof": int(model.T.shape[1]),
                "fe_rel_error": err,
                "reached": bool(err <= tol),
                "fe_eigen_s": t_fe,
                "fe_build_s": t_build,
                "fe_over_exact": (t_fe + t_build) / out["exact_eigen_3khz_s"],
            }
        )
    # best accuracy any FE mesh reaches in double precision (round-off grows with the mesh)
    scan = {ne: fe_err(ne) for ne in (150, 300, 600, 1200)}
    out["fe_error_by_mesh"] = {str(k): v for k, v in scan.items()}
    # per mode: the flexural modes converge fast and are then lost to round-off, the
    # axial mode (linear rod elements) converges as h^2 -- no single mesh serves both
    per_mode = {}
    for ne in (300, 1200, 4800) if not args.quick else (300, 1200):
        lam = FEModel(system, ne).modes(n_modes=n3k).lambda2
        per_mode[str(ne)] = np.abs(np.sqrt(lam.real) / np.sqrt(ex3k.lambda2.real) - 1).tolist()
    out["fe_mode_error_by_mesh"] = per_mode
    out["f_modes_3khz_hz"] = ex3k.f_hz.tolist()
    out["fe_best_rel_error"] = float(min(scan.values()))
    out["fe_convergence_order"] = p
    out["n_modes_3khz"] = int(n3k)
    out["equal_accuracy"] = eq

    # 3. exact direct accelerance at 3500 lines
    f = np.linspace(1.0, 3500.0, 3500)
    out["exact_frf_3500_s"] = _median_time(lambda: exact_frf_array(system, f, 0.0, 0.1), args.repeat)
    out["fe18_frf_3500_s"] = _median_time(lambda: fe_frf_array(system, f, 0.0, 0.1, 18), max(2, args.repeat // 2))

    # 4. 200-point kbar sweep, 9 tracked modes
    kbars = np.logspace(-3, 5, 200)

    def builder(k: float):
        return paper_setup(k, 10.0, 0.1)

    t = time.perf_counter()
    res = sweep_modes(builder, kbars, 9, model="exact")
    out["sweep_200x9_s"] = time.perf_counter() - t
    out["sweep_solves"] = int(res.n_solves)
    out["sweep_full_solves"] = int(res.n_full)
    out["sweep_min_mac"] = float(res.mac.min())
    t = time.perf_counter()
    sweep_modes(builder, kbars, 9, model="fe", n_elements=18)
    out["sweep_fe18_200x9_s"] = time.perf_counter() - t

    # 5. one evaluation of the mass-loaded Fig. 4 model: per direction pair vs joint
    sys4 = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, 0.8644))
    f4 = np.arange(5.0, 3600.0, 1.0)
    x_out = np.array([0.0, 0.1, 0.35, 0.6, 0.9144])
    d_out = ["w", "w", "w", "w", "u"]
    m_acc, tau4 = 0.004, 0.25

    def eval_pairs() -> np.ndarray:
        h = np.empty((f4.size, x_out.size, 1), complex)
        for rdir in dict.fromkeys(d_out):
            oo = [o for o, d in enumerate(d_out) if d == rdir]
            h[:, oo, :] = exact_frf_array(sys4, f4, [0.0], x_out[oo], "w", rdir, exp_window_tau=tau4)
        for rdir in dict.fromkeys(d_out):
            oo = [o for o, d in enumerate(d_out) if d == rdir]
            a_dp = exact_frf_array(sys4, f4, x_out[oo], x_out[oo], rdir, rdir, exp_window_tau=tau4)
            h[:, oo, :] /= (1.0 + m_acc * np.diagonal(a_dp, axis1=1, axis2=2))[:, :, None]
        return h

    def eval_joint() -> np.ndarray:
        h = exact_frf_array(sys4, f4, [0.0], x_out, "w", d_out, exp_window_tau=tau4)
        a_jj = exact_driving_point_array(sys4, f4, x_out, d_out, exp_window_tau=tau4)
        return h / (1.0 + m_acc * a_jj)[:, :, None]

    def eval_loaded() -> np.ndarray:
        return exact_loaded_frf_array(sys4, f4, [0.0], x_out, "w", d_out, exp_window_tau=tau4,
                                      accelerometer_mass=m_acc)

    out["model_eval_pairs_s"], out["model_eval_joint_s"] = _paired_median(eval_pairs, eval_joint, args.repeat)
    out["model_eval_loaded_s"] = _median_time(eval_loaded, args.repeat)
    out["model_eval_joint_over_pairs"] = out["model_eval_joint_s"] / out["model_eval_pairs_s"]
    out["model_eval_loaded_over_pairs"] = out["model_eval_loaded_s"] / out["model_eval_pairs_s"]
    h_p = eval_pairs()
    out["model_eval_max_rel_diff"] = max(
        float(np.max(np.abs(h - h_p) / np.abs(h_p))) for h in (eval_joint(), eval_loaded())
    )

    _dsm_section(args, out)

    out.setdefault("goals", {}).update({
        "exact_vs_fe18_ratio_lt_1": out["exact_vs_fe18_ratio"] < 1,
        "exact_vs_fe18_cold_ratio_lt_1": out["exact_vs_fe18_cold_ratio"] < 1,
        # at every accuracy an FE mesh actually reaches, is the FE >= 100x slower than exact?
        "equal_accuracy_ge_100x": bool(all(r["fe_over_exact"] >= 100 for r in eq if r["reached"])),
        # can any FE mesh reach the tightest target (the exact model is more accurate still)?
        "fe_reaches_tightest_target": bool(eq[-1]["reached"]),
        "exact_frf_3500_lt_20ms": out["exact_frf_3500_s"] < 0.020,
        "sweep_lt_1s": out["sweep_200x9_s"] < 1.0,
    })
    return _print(args, out)


def _dsm_section(args, out: dict) -> None:
    """Section 6 (issue 13): the dynamic stiffness method, Timoshenko and laws, ratios in this run."""
    import ematk.beam as eb
    from ematk.beam import paper_setup
    from ematk.beam.exact import exact_frf_array, exact_loaded_frf_array, exact_modes
    from ematk.beam.fe import fe_frf_array, fe_modes

    sys4 = paper_setup(34.0, 7.2, 0.1, x_supports=(0.05, 0.8644))
    x_out = np.array([0.0, 0.1, 0.35, 0.6, 0.9144])
    d_out = ["w", "w", "w", "w", "u"]
    m_acc, tau4 = 0.004, 0.25

    beam = sys4.beam
    law = eb.FractionalLaw(34.0 * beam.flexural_stiffness_scale, 4.0, 2.0e-4, 0.45, 0.05)
    f6 = np.linspace(5.0, 3600.0, 3500)
    sys_t = sys4.with_theory(eb.timoshenko())
    _, lsup = eb.law_setup(law, R=7.2, theta_deg=45.0, beam=beam, x_supports=(0.05, 0.8644))
    sys_law = eb.BeamSystem(beam, lsup, eb.timoshenko())
    out["dsm_timo_frf_s"], out["exact_euler_frf_s"] = _paired_median(
        lambda: exact_frf_array(sys_t, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4),
        lambda: exact_frf_array(sys4, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4), args.repeat)
    out["dsm_timo_over_euler_frf"] = out["dsm_timo_frf_s"] / out["exact_euler_frf_s"]
    from ematk.beam.dsm import nodal as dsm_nodal

    out["dsm_law_frf_s"] = _median_time(
        lambda: exact_frf_array(sys_law, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4), args.repeat)

    def law_cold():
        dsm_nodal._MEMBER_CACHE.clear()
        return exact_frf_array(sys_law, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4)

    out["dsm_law_frf_cold_s"] = _median_time(law_cold, args.repeat)
    out["dsm_law_frf_paired_s"], out["exact_euler_frf_paired_s"] = _paired_median(
        lambda: exact_frf_array(sys_law, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4),
        lambda: exact_frf_array(sys4, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4), args.repeat)
    out["dsm_law_over_euler_frf"] = out["dsm_law_frf_paired_s"] / out["exact_euler_frf_paired_s"]
    out["dsm_law_loaded_s"] = _median_time(
        lambda: exact_loaded_frf_array(sys_law, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4,
                                       accelerometer_mass=m_acc), args.repeat)
    t2 = paper_setup(34.0, 7.2, 0.1)
    out["dsm_timo_modes_s"], out["exact_euler_modes_s"] = _paired_median(
        lambda: exact_modes(t2.with_theory(eb.timoshenko()), n_modes=10), lambda: exact_modes(t2, n_modes=10),
        max(3, args.repeat // 2))
    out["dsm_timo_over_euler_modes"] = out["dsm_timo_modes_s"] / out["exact_euler_modes_s"]
    from ematk.beam.dsm import modes as dsm_modes_mod

    def fe_seeded():
        saved = dsm_modes_mod._counted_modes
        dsm_modes_mod._counted_modes = lambda *a: None  # the fallback path (FE seeds and FE count)
        try:
            return exact_modes(t2.with_theory(eb.timoshenko()), n_modes=10)
        finally:
            dsm_modes_mod._counted_modes = saved

    out["dsm_timo_modes_fe_seeded_s"] = _median_time(fe_seeded, max(3, args.repeat // 2))
    h_ref = exact_frf_array(sys_t, f6, [0.0], x_out, "w", d_out, exp_window_tau=tau4)
    rows = []
    for ne in (20, 40, 80) if args.quick else (20, 40, 80, 160):
        t = time.perf_counter()
        h_fe = fe_frf_array(sys_t, f6, [0.0], x_out, ne, "w", d_out, exp_window_tau=tau4)
        rows.append({"n_elements": ne, "s": time.perf_counter() - t,
                     "max_err_rel_peak": float(np.max(np.abs(h_fe - h_ref) / np.max(np.abs(h_ref), axis=0)))})
        rows[-1]["fe_over_dsm"] = rows[-1]["s"] / out["dsm_timo_frf_s"]
    out["fe_timo_frf_by_mesh"] = rows

    # eigen-solve: the same ratio by CPU time (the shared machine's load hits wall time unevenly)
    out["dsm_timo_modes_cpu_s"], out["exact_euler_modes_cpu_s"] = _paired_median(
        lambda: exact_modes(t2.with_theory(eb.timoshenko()), n_modes=10), lambda: exact_modes(t2, n_modes=10),
        max(5, args.repeat), clock=time.process_time)
    out["dsm_timo_over_euler_modes_cpu"] = out["dsm_timo_modes_cpu_s"] / out["exact_euler_modes_cpu_s"]
    # cold: a new system on every call (kbar scaled by 1 + 1e-7), so neither solver reuses its cached
    # layout / nodal models; CPU time
    new_t, new_e = _Perturbed(34.0, 7.2, 0.1), _Perturbed(34.0, 7.2, 0.1)
    out["dsm_timo_modes_cold_cpu_s"], out["exact_euler_modes_cold_cpu_s"] = _paired_median(
        lambda: exact_modes(new_t().with_theory(eb.timoshenko()), n_modes=10), lambda: exact_modes(new_e(), n_modes=10),
        max(5, args.repeat), clock=time.process_time)
    out["dsm_timo_over_euler_modes_cold_cpu"] = out["dsm_timo_modes_cold_cpu_s"] / out["exact_euler_modes_cold_cpu_s"]

    # the numpy reference path of the counted solve (dsm.modes._FAST = False), same run, CPU time
    def reference_path():
        dsm_modes_mod._FAST = False
        try:
            return exact_modes(t2.with_theory(eb.timoshenko()), n_modes=10)
        finally:
            dsm_modes_mod._FAST = True

    out["dsm_timo_modes_reference_cpu_s"], _ = _paired_median(
        reference_path, lambda: exact_modes(t2, n_modes=10), max(5, args.repeat), clock=time.process_time)
    out["dsm_reference_over_fast_modes_cpu"] = out["dsm_timo_modes_reference_cpu_s"] / out["dsm_timo_modes_cpu_s"]
    # the paper system's modes to 3500 Hz
    t2t = t2.with_theory(eb.timoshenko())
    out["dsm_timo_modes_3500_s"], out["exact_euler_modes_3500_s"] = _paired_median(
        lambda: exact_modes(t2t, f_max=3500.0), lambda: exact_modes(t2, f_max=3500.0), max(3, args.repeat // 2))
    out["dsm_timo_over_euler_modes_3500"] = out["dsm_timo_modes_3500_s"] / out["exact_euler_modes_3500_s"]
    m_ref = exact_modes(t2t, f_max=3500.0)
    out["dsm_timo_modes_3500_complete"] = bool(m_ref.complete)
    rows = []
    for ne in (20, 40, 80) if args.quick else (20, 40, 80, 160):
        t = time.perf_counter()
        fm = fe_modes(t2t, n_elements=ne, n_modes=m_ref.n_modes)
        dt = time.perf_counter() - t
        rows.append({"n_elements": ne, "s": dt, "fe_over_dsm": dt / out["dsm_timo_modes_3500_s"],
                     "max_rel_f_err": float(np.max(np.abs(np.asarray(fm.f_hz) / m_ref.f_hz - 1)))})
    out["fe_timo_modes_by_mesh"] = rows
    # law modes (laws at the complex eigenvalue): the measurements/ system, dsm (counted) vs FE law modes
    law_m = eb.FractionalLaw(640e3, 3.0, 60e-6, 0.45, 0.0)
    _, lsup_m = eb.law_setup(law_m, R=5.0, theta_deg=45.0, beam=t2.beam, x_supports=(0.0516, 0.8656))
    sys_m = eb.BeamSystem(t2.beam, lsup_m, eb.timoshenko())
    out["dsm_law_modes_s"] = _median_time(lambda: exact_modes(sys_m, f_max=4000.0), 3)
    ml = exact_modes(sys_m, f_max=4000.0)
    out["dsm_law_modes_complete"] = bool(ml.complete)
    out["dsm_law_modes_n"] = int(ml.n_modes)
    rows = []
    for ne in (12, 20):
        t = time.perf_counter()
        fm = fe_modes(sys_m, n_elements=ne, f_max=4000.0)
        dt = time.perf_counter() - t
        n = min(fm.n_modes, ml.n_modes)
        rows.append({"n_elements": ne, "s": dt, "fe_over_dsm": dt / out["dsm_law_modes_s"], "n_modes": int(fm.n_modes),
                     "max_rel_f_err": float(np.max(np.abs(np.asarray(fm.f_hz)[:n] / ml.f_hz[:n] - 1))),
                     "max_abs_eta_err": float(np.max(np.abs(np.asarray(fm.eta)[:n] - ml.eta[:n])))})
    out["fe_law_modes_by_mesh"] = rows
    out["load_avg_end"] = os.getloadavg()[0]
    out.setdefault("goals", {}).update({
        "dsm_timo_over_euler_frf_le_1_5": out["dsm_timo_over_euler_frf"] <= 1.5,
        "dsm_law_frf_lt_20ms": out["dsm_law_frf_s"] < 0.020,
        "dsm_timo_over_euler_modes_le_1_5": out["dsm_timo_over_euler_modes"] <= 1.5,
        "dsm_timo_over_euler_modes_cpu_le_1_5": out["dsm_timo_over_euler_modes_cpu"] <= 1.5,
        "dsm_timo_over_euler_modes_3500_le_1_5": out["dsm_timo_over_euler_modes_3500"] <= 1.5,
        "dsm_law_modes_faster_than_fe20": out["dsm_law_modes_s"] < rows[-1]["s"],
    })


def _print(args, out: dict) -> int:
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            if k in ("fe_timo_frf_by_mesh", "fe_timo_modes_by_mesh", "fe_law_modes_by_mesh"):
                for row in v:
                    print(k + ":", ", ".join(f"{a}={b:.4g}" for a, b in row.items()))
            elif k == "equal_accuracy":
                for row in v:
                    print("equal accuracy:", ", ".join(f"{a}={b:.4g}" if isinstance(b, float) else f"{a}={b}" for a, b in row.items()))
            else:
                print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
