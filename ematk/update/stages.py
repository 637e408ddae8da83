"""The search stages of :func:`ematk.update.update`: the global stage on a cheap
objective (scrambled-Sobol multi-start + local least squares, or differential
evolution) and the Levenberg-Marquardt polish (lmfit's ``leastsq`` as
:mod:`ematk.update.leastsq`, without importing lmfit; lmfit itself only for
profile-likelihood confidence intervals).

Every stage takes a :class:`~ematk.update.objectives.Problem` and returns the
best point and the number of model evaluations it used; candidates go through
an optional :class:`concurrent.futures.Executor`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import UpdateError
from .leastsq import leastsq_fit
from .objectives import CostJob, LocalJob, ParameterSpace, Problem, ScalarCost, _lmfit
from .parallel import ForkWorker
from .parameters import is_lmfit_parameters

if TYPE_CHECKING:  # pragma: no cover
    from concurrent.futures import Executor  # annotations only (concurrent.futures + logging: 6 ms)

    import lmfit

__all__ = ["global_stage", "polish", "JACOBIAN_BATCH", "JACOBIAN_WORKERS", "MAP_WORKERS"]

#: The polish forms its forward-difference Jacobian itself (MINPACK's ``fdjac2`` step for step, passed to
#: ``lmder``) instead of inside ``lmdif``: the same iterates, and the columns can be evaluated together.
JACOBIAN_BATCH = True
#: ... on two cores (:class:`ematk.update.parallel.ForkWorker`; sequential without fork or with one CPU).
JACOBIAN_WORKERS = True
#: Independent jobs without an executor (multi-start candidates and local fits, sweep points) on two cores.
MAP_WORKERS = True


def global_stage(
    problem: Problem,
    params: lmfit.Parameters,
    method: str,
    *,
    n_starts: int = 32,
    n_local: int = 1,
    n_lines_global: int = 128,
    de_options: Mapping[str, Any] | None = None,
    executor: Executor | None = None,
    seed: int | None = 0,
    progress: bool = True,
) -> dict[str, int]:
    """Global search on the cheap objective; moves ``params``' varied values to the best point.

    The cheap objective is the log-magnitude residual (plus any other non-complex
    term of ``problem``) on at most ``n_lines_global`` log-spaced lines per FRF.

    Parameters
    ----------
    problem : Problem
        The full problem (its template is ``params``).
    params : lmfit.Parameters
        Start values in, best global values out (modified in place).
    method : {"multistart", "de"}
        Scrambled-Sobol multi-start with local least squares, or
        :func:`scipy.optimize.differential_evolution`.
    n_starts, n_local, n_lines_global, de_options, executor, seed, progress
        As for :func:`ematk.update.update`.

    Returns
    -------
    dict
        Model evaluations ``{"global": n, "local": n}``.
    """
    if method not in ("multistart", "de"):
        raise UpdateError(f"global_stage must be 'multistart', 'de' or None, got {method!r}")
    objective = problem.objective
    space = ParameterSpace(params)
    cheap_terms = tuple(t for t in objective if t not in ("complex", "noise")) or ("logmag",)
    if ("complex" in objective or "noise" in objective) and "logmag" not in cheap_terms:
        cheap_terms = ("logmag",) + tuple(t for t in cheap_terms if t != "logmag")
    cheap = problem.decimated(n_lines_global).with_objective(cheap_terms)
    x_start = space.from_values({n: params[n].value for n in space.names})
    nfev = {"global": 0, "local": 0}
    if method == "multistart":
        x_best, n_g, n_l = _multistart(cheap, space, x_start, n_starts, n_local, executor, seed, progress)
        nfev["global"] += n_g
        nfev["local"] += n_l
    else:
        x_best, n_g = _de(cheap, space, x_start, de_options, executor, seed)
        nfev["global"] += n_g
    for n, v in space.to_values(x_best).items():
        params[n].value = float(np.clip(v, params[n].min, params[n].max))
    return nfev


def polish(
    problem: Problem,
    params: lmfit.Parameters,
    n_var: int,
    *,
    max_nfev: int | None = None,
    progress: bool = True,
    conf_interval: bool = False,
    conf_sigmas: Sequence[float] = (1.0, 2.0),
    worker: ForkWorker | None = None,
) -> tuple[Any, dict[str, list[tuple[float, float]]] | None, dict[str, int], list[str]]:
    """Levenberg-Marquardt polish of the full objective (:func:`ematk.update.leastsq.leastsq_fit`).

    Parameters
    ----------
    problem : Problem
        The full problem.
    params : lmfit.Parameters
        Start point (not modified).
    n_var : int
        Number of varied parameters (default evaluation limit ``200 (n_var + 1)``).
    max_nfev, progress, conf_interval, conf_sigmas
        As for :func:`ematk.update.update`.
    worker : ForkWorker, optional
        Evaluates ``problem.residual`` on the second core (default: one made here).

    Returns
    -------
    res : ematk.update.leastsq.LeastSqResult or lmfit.minimizer.MinimizerResult
        The polish (best parameters, standard errors, correlations); lmfit's result with ``conf_interval``.
    ci : dict or None
        ``{name: [(probability, value), ...]}`` of :func:`lmfit.conf_interval`.
    nfev : dict
        ``{"polish": n}`` and, if requested, ``{"conf_interval": n}``.
    messages : list of str
        Warnings (confidence intervals not available).
    """
    counter = {"n": 0}
    bar = None
    if progress:
        bar = _bar(desc="update polish", unit="eval", delay=1.0, leave=False)

    def fcn(p: lmfit.Parameters) -> np.ndarray:
        counter["n"] += 1
        if bar is not None:
            bar.update(1)
        return problem.residual(p.valuesdict())

    ci = None
    wmsgs: list[str] = []
    nfev: dict[str, int] = {}
    try:
        if not conf_interval:
            # lmfit's leastsq step for step (ematk.update.leastsq), without importing lmfit; the Jacobian's
            # columns on two cores (ematk.update.parallel: the same numbers as one after the other)
            own = worker is None
            wk = ForkWorker(problem.residual) if own else worker
            try:
                def batch(vals: list[dict[str, float]]) -> list[np.ndarray]:
                    counter["n"] += len(vals)
                    if bar is not None:
                        bar.update(len(vals))
                    return wk.map(vals) if JACOBIAN_WORKERS else [problem.residual(v) for v in vals]

                res = leastsq_fit(fcn, params, max_nfev=max_nfev or 200 * (n_var + 1),
                                  batch=batch if JACOBIAN_BATCH else None)
            finally:
                if own:
                    wk.close()
            nfev["polish"] = counter["n"]
        else:
            lmfit = _lmfit()
            lp = params if is_lmfit_parameters(params) else params.to_lmfit()
            mini = lmfit.Minimizer(fcn, lp, nan_policy="raise")
            res = mini.minimize(method="leastsq", max_nfev=max_nfev or 200 * (n_var + 1))
            nfev["polish"] = counter["n"]
            if bar is not None:
                bar.set_description("update confidence intervals")
            try:
                raw = lmfit.conf_interval(mini, res, sigmas=list(conf_sigmas))
                ci = {k: [(float(a), float(b)) for a, b in v] for k, v in raw.items()}
            except (lmfit.minimizer.MinimizerException, ValueError, RuntimeError) as exc:
                wmsgs.append(f"confidence intervals could not be computed: {exc}")
            nfev["conf_interval"] = counter["n"] - nfev["polish"]
    finally:
        if bar is not None:
            bar.close()
    return res, ci, nfev, wmsgs


def _multistart(cheap, space, x_start, n_starts, n_local, executor, seed, progress):
    """Quasi-random candidates -> best ``n_local`` -> local least squares; returns (x, n_global, n_local)."""
    from .sobol import sobol_points

    n_sobol = max(int(n_starts), 0)
    cand = [np.asarray(x_start, dtype=float)]
    if n_sobol:
        m = int(np.ceil(np.log2(max(n_sobol, 2))))
        sob = sobol_points(space.n, m, seed)[:n_sobol]  # = scipy.stats.qmc.Sobol(...).random_base2(m)
        cand.extend(list(sob))
    job = CostJob(cheap, space)
    costs = []
    for c, n in _progress(_map(executor, job, cand), len(cand), "update global", progress):
        costs.append((c, n))
    n_g = sum(n for _, n in costs)
    c_arr = np.array([c for c, _ in costs])
    order = np.argsort(c_arr)
    picks = [cand[i] for i in order[: max(1, int(n_local))] if np.isfinite(c_arr[i])]
    if not picks:
        raise UpdateError("the model could not be evaluated at any global-stage candidate")
    if 0 not in order[: max(1, int(n_local))]:
        picks.append(cand[0])  # always refine the data-driven start as well
    local = LocalJob(cheap, space)
    outs = list(_progress(_map(executor, local, picks, tasks=True), len(picks), "update local", progress))
    n_l = sum(o[2] for o in outs)
    best = min(outs, key=lambda o: o[1])
    return best[0], n_g, n_l


def _de(cheap, space, x_start, de_options, executor, seed):
    """Differential evolution on the cheap objective; returns (x, n_evals)."""
    from scipy.optimize import differential_evolution

    opts = {"maxiter": 25, "popsize": 10, "tol": 1e-4, "polish": False, "init": "sobol"}
    opts.update(dict(de_options or {}))
    if executor is not None:
        opts["workers"] = executor.map
        opts["updating"] = "deferred"
    sol = differential_evolution(
        ScalarCost(cheap, space), bounds=[(0.0, 1.0)] * space.n, seed=seed, x0=np.clip(x_start, 0, 1), **opts
    )
    return sol.x, int(sol.nfev)


def _map(executor: Executor | None, fn, items, tasks: bool = False):
    """``map(fn, items)`` on ``executor``; without one, on two cores (:class:`~ematk.update.parallel.ForkWorker`).

    ``tasks``: the items are whole local fits (hundreds of milliseconds each), forked whenever a core is
    idle (:func:`~ematk.update.parallel.task_fork_available`); single evaluations only with
    ``EMATK_WORKERS=2`` (:func:`~ematk.update.parallel.parallel_available`).
    """
    if executor is None:
        items = list(items)
        if MAP_WORKERS and len(items) > 1:
            with ForkWorker(fn, tasks=tasks) as worker:
                return worker.map(items)
        return map(fn, items)
    return executor.map(fn, items)


def _progress(iterable, total: int, desc: str, enabled: bool):
    if not enabled:
        return iterable
    return _bar(iterable, total=total, desc=desc, delay=1.0, leave=False)


def _bar(*args, **kwargs):
    """A tqdm bar without tqdm's monitor thread (a live thread keeps :class:`~ematk.update.parallel.ForkedCall`
    from forking; the bars here are updated at every evaluation, the monitor has nothing to do)."""
    from tqdm.auto import tqdm

    tqdm.monitor_interval = 0
    return tqdm(*args, **kwargs)
