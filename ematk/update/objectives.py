"""What the update minimises: residuals, weights, the parameter space and the
picklable problem object behind :func:`ematk.update.update`.

Everything here is a pure function of arrays, or a small picklable class
holding arrays and a model builder, so that global-stage evaluations can be
sent to a :class:`concurrent.futures.Executor` (threads, processes or a
cluster).  The public entry point is :mod:`ematk.update`.  Measures of the
fit quality (FRAC, residual per band) are in :mod:`ematk.update.diagnostics`,
the peak picking for start values in :mod:`ematk.update.start`.

Conventions: FRF arrays are ``(n_f, n_out, n_in)``, frequencies in Hz, time
dependence ``e^{+i omega t}``.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import UpdateError
from ..frf import KIND_POWER

__all__ = [
    "complex_residual",
    "logmag_residual",
    "coherence_weights",
    "relative_scale",
    "convert_kind",
    "pair_modes",
    "ParameterSpace",
    "Problem",
    "CostJob",
    "ValuesCostJob",
    "ScalarCost",
    "LocalJob",
]


def _lmfit():
    """The lmfit module, imported on first use (``import lmfit`` loads matplotlib)."""
    import lmfit

    return lmfit

#: Coherence weights are computed from gamma^2 clipped to this value, so a
#: perfect coherence (e.g. synthetic data) gives a large but finite weight.
COHERENCE_CLIP = 0.999


# ---------------------------------------------------------------- residuals
def complex_residual(model: np.ndarray, test: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Weighted complex FRF residual with real and imaginary parts stacked.

    Parameters
    ----------
    model, test : ndarray, complex, same shape
        Model and measured FRF values (SI units of their common kind).
    weight : ndarray, real, broadcastable to ``test``
        Weight of each line [1 / unit of the FRF]; a relative residual uses
        ``weight = w / |test|``.

    Returns
    -------
    ndarray, float, shape (2 * test.size,)
        ``[Re(weight * (model - test)).ravel(), Im(...).ravel()]``: the
        complex difference split explicitly into two real halves (lmfit's
        own complex handling is not relied on).
    """
    d = (np.asarray(model) - np.asarray(test)) * weight
    d = d.reshape(-1)
    return np.concatenate([d.real, d.imag])


def logmag_residual(model: np.ndarray, test: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Weighted log-magnitude residual ``weight * (ln|model| - ln|test|)``.

    Parameters
    ----------
    model, test : ndarray, complex, same shape
        Model and measured FRF values.
    weight : ndarray, real, broadcastable to ``test``
        Dimensionless weight of each line [-].

    Returns
    -------
    ndarray, float, shape (test.size,)
        Natural-log magnitude difference (a relative magnitude error for small
        differences).  Zero magnitudes are floored at the smallest positive
        double to keep the residual finite.
    """
    tiny = np.finfo(float).tiny
    lm = np.log(np.maximum(np.abs(model), tiny))
    lt = np.log(np.maximum(np.abs(test), tiny))
    return ((lm - lt) * weight).reshape(-1)


def coherence_weights(coherence: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    """Per-line weights from the ordinary coherence.

    The relative random error of an H1 estimate is (Bendat & Piersol)
    ``eps = sqrt((1 - gamma^2) / (2 n_avg gamma^2))``, so the weight of a line
    is ``1 / eps`` up to the constant ``sqrt(2 n_avg)``:
    ``w = sqrt(gamma^2 / (1 - gamma^2))``, with ``gamma^2`` clipped to
    ``[0, COHERENCE_CLIP]``.  Weights are normalised to a mean of one.

    Parameters
    ----------
    coherence : ndarray or None
        Ordinary coherence gamma^2 [-], values 0..1; None gives unit weights.
    shape : tuple
        Shape of the FRF data ``(n_f, n_out, n_in)``.

    Returns
    -------
    ndarray, float, shape ``shape``
        Non-negative weights [-] with mean 1 (all ones without coherence).
    """
    if coherence is None:
        return np.ones(shape)
    g2 = np.clip(np.nan_to_num(np.asarray(coherence, dtype=float), nan=0.0), 0.0, COHERENCE_CLIP)
    w = np.sqrt(g2 / (1.0 - g2))
    m = w.mean()
    if not np.isfinite(m) or m <= 0:
        raise UpdateError("coherence is zero on every line: nothing to fit")
    return np.broadcast_to(w / m, shape).copy()


def relative_scale(test: np.ndarray, floor: float = 1e-3) -> np.ndarray:
    """``1 / max(|test|, floor * rms|test|)`` per line, per channel.

    Dividing the complex difference by the measured magnitude turns it into a
    relative (approximately complex-logarithmic) error, so resonances do not
    dominate antiresonances by orders of magnitude and a noise level that is a
    fixed fraction of the FRF gives equal weight to all lines.

    Parameters
    ----------
    test : ndarray, complex, shape (n_f, n_out, n_in)
        Measured FRF.
    floor : float
        Lower limit of the magnitude used, as a fraction of each channel's RMS
        magnitude [-].

    Returns
    -------
    ndarray, float, same shape as ``test``
        Scale factors [1 / unit of the FRF].
    """
    mag = np.abs(test)
    rms = np.sqrt(np.mean(mag**2, axis=0, keepdims=True))
    rms = np.where(rms > 0, rms, 1.0)
    return 1.0 / np.maximum(mag, floor * rms)


def convert_kind(data: np.ndarray, f: np.ndarray, from_kind: str, to_kind: str) -> np.ndarray:
    """Multiply ``data`` (n_f, ...) by ``(i omega)^p`` to go from one FRF kind to another.

    Parameters
    ----------
    data : ndarray, complex, shape (n_f, ...)
        FRF values of ``from_kind``.
    f : ndarray, shape (n_f,)
        Frequency lines [Hz] (must be > 0 when dividing).
    from_kind, to_kind : {"receptance", "mobility", "accelerance"}

    Returns
    -------
    ndarray, complex
        Values of ``to_kind``.
    """
    p = KIND_POWER[to_kind] - KIND_POWER[from_kind]
    if p == 0:
        return data
    iw = 1j * 2.0 * np.pi * np.asarray(f, dtype=float)
    if p < 0 and np.any(iw == 0):
        raise UpdateError(f"cannot convert {from_kind} to {to_kind} at f = 0 Hz; use a band above 0 Hz")
    shape = (-1,) + (1,) * (np.ndim(data) - 1)
    return data * (iw**p).reshape(shape)


# ------------------------------------------------------------ parameter space
class ParameterSpace:
    """Map between the varying lmfit parameters and a unit box for global search.

    Parameters with positive bounds spanning more than a decade are searched
    in ``log10``, the others linearly.  ``x`` (the search vector) lives in
    ``[0, 1]^n``.

    Parameters
    ----------
    params : lmfit.Parameters
        Parameter set; every varying parameter needs finite bounds.
    """

    def __init__(self, params) -> None:
        names = [n for n, p in params.items() if p.vary and not p.expr]
        if not names:
            raise UpdateError("no parameter varies: set vary=True on at least one parameter")
        lo, hi, log = [], [], []
        for n in names:
            p = params[n]
            if not (np.isfinite(p.min) and np.isfinite(p.max)):
                raise UpdateError(
                    f"parameter {n!r} needs finite bounds (min, max) for the global stage; "
                    "set them or use global_stage=None"
                )
            use_log = p.min > 0 and p.max / p.min > 10.0
            log.append(use_log)
            lo.append(np.log10(p.min) if use_log else p.min)
            hi.append(np.log10(p.max) if use_log else p.max)
        self.names = names
        self.lo = np.array(lo, dtype=float)
        self.hi = np.array(hi, dtype=float)
        self.log = np.array(log, dtype=bool)

    @property
    def n(self) -> int:
        """Number of searched parameters."""
        return len(self.names)

    def to_values(self, x: np.ndarray) -> dict[str, float]:
        """Unit-box vector -> ``{name: value}`` of the varying parameters."""
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        y = self.lo + x * (self.hi - self.lo)
        y = np.where(self.log, 10.0**y, y)
        return {n: float(v) for n, v in zip(self.names, y)}

    def from_values(self, values: Mapping[str, float]) -> np.ndarray:
        """``{name: value}`` -> unit-box vector (clipped into the box)."""
        y = np.array([float(values[n]) for n in self.names])
        y = np.where(self.log, np.log10(np.maximum(y, 1e-300)), y)
        span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
        return np.clip((y - self.lo) / span, 0.0, 1.0)


class _AllValues:
    """``{varying name: value} -> {name: value}`` of every parameter (fixed, varying, constrained).

    The values are those of a copy of the template ``params`` with the given
    values set and the constraint expressions re-evaluated.  The copy is made
    once per thread (not once per evaluation) and reset from the template's
    current values at every call, so the result is the same as copying the
    template each time.  Picklable (the working copies are not pickled).
    """

    def __init__(self, params) -> None:
        self.params = params
        self._local = threading.local()

    def __getstate__(self) -> dict[str, Any]:
        return {"params": self.params}

    def __setstate__(self, state: Mapping[str, Any]) -> None:
        self.params = state["params"]
        self._local = threading.local()

    def __call__(self, vary_values: Mapping[str, float]) -> dict[str, float]:
        p = getattr(self._local, "params", None)
        if p is None:
            p = self._local.params = self.params.copy()
        for n, q in self.params.items():
            if n in vary_values:
                p[n].value = vary_values[n]
            elif q.expr is None:
                p[n].value = q.value
        p.update_constraints()
        return {n: float(q.value) for n, q in p.items()}


def _all_values(params, vary_values: Mapping[str, float]) -> dict[str, float]:
    """Values of every parameter (fixed, varying and constrained) for given varying values."""
    return _AllValues(params)(vary_values)


# -------------------------------------------------------------------- problem
class Problem:
    """Picklable least-squares problem: test FRFs, weights, builders, objective.

    Parameters
    ----------
    builders : list
        One model builder per test FRF (see :class:`ematk.update.ModelBuilder`).
    f : list of ndarray
        Frequency lines [Hz] of each test FRF (already band-limited).
    data : list of ndarray
        Measured FRF values ``(n_f, n_out, n_in)`` of each test, in ``kinds``.
    weights : list of ndarray
        Real per-line weights [-] (coherence and user weights), same shapes.
    kinds : list of str
        Kind of each test FRF.
    objective : tuple of str
        Residual terms: ``"complex"``, ``"noise"``, ``"logmag"`` and/or ``"modal"``.
        ``"noise"`` is the complex difference divided by the noise floor's
        standard deviation per Re/Im component (``noise_var``): its sum of
        squares is the chi-square (no per-FRF normalisation).
    params : lmfit.Parameters
        Parameter template (fixed values, expressions).
    modal : dict or None
        Modal target for the ``"modal"`` term: ``f_hz``, ``eta``, optional
        ``shapes`` (n_modes, n_dof) and ``weights`` (w_f, w_eta, w_mac), and
        ``builder`` (index of the builder whose ``modes`` are compared).
    noise_var : list of ndarray, optional
        Variance of Re and of Im of each value (same shapes as ``data``), for ``"noise"``.
    """

    def __init__(self, builders, f, data, weights, kinds, objective, params, modal=None, noise_var=None) -> None:
        self.builders = list(builders)
        self.f = [np.asarray(x, dtype=float) for x in f]
        self.data = [np.asarray(x, dtype=complex) for x in data]
        self.weights = [np.asarray(x, dtype=float) for x in weights]
        self.kinds = list(kinds)
        self.objective = tuple(objective)
        self.params = params
        self.modal = modal
        self.scales = [relative_scale(d) for d in self.data]
        self._all_values = _AllValues(params)
        #: variance of Re and of Im of each value (:func:`ematk.update.noise.noise_floor`), for the ``"noise"`` term
        self.noise_var = None if noise_var is None else [np.asarray(v, dtype=float) for v in noise_var]
        self._noise_w = None if noise_var is None else [
            np.where(np.isfinite(v) & (v > 0), 1.0 / np.sqrt(np.where(v > 0, v, 1.0)), 0.0) for v in self.noise_var
        ]

    def decimated(self, n_lines: int) -> "Problem":
        """Same problem on at most ``n_lines`` lines per FRF (log-spaced selection)."""
        f_new, d_new, w_new, v_new = [], [], [], []
        for i, (f, d, w) in enumerate(zip(self.f, self.data, self.weights)):
            if f.size > n_lines:
                target = np.geomspace(max(f[0], 1e-6), f[-1], n_lines)
                idx = np.unique(np.clip(np.searchsorted(f, target), 0, f.size - 1))
            else:
                idx = np.arange(f.size)
            f_new.append(f[idx])
            d_new.append(d[idx])
            w_new.append(w[idx])
            if self.noise_var is not None:
                v_new.append(self.noise_var[i][idx])
        return Problem(self.builders, f_new, d_new, w_new, self.kinds, self.objective, self.params, self.modal,
                       v_new if self.noise_var is not None else None)

    def with_objective(self, objective: Sequence[str]) -> "Problem":
        """Same data with other residual terms."""
        return Problem(
            self.builders, self.f, self.data, self.weights, self.kinds, tuple(objective), self.params, self.modal,
            self.noise_var,
        )

    def values(self, vary_values: Mapping[str, float]) -> dict[str, float]:
        """All parameter values for the given varying ones."""
        return self._all_values(vary_values)

    def model(self, values: Mapping[str, float]) -> list[np.ndarray]:
        """Model FRFs at the test lines, converted to each test's kind."""
        out = []
        for b, f, kind, d in zip(self.builders, self.f, self.kinds, self.data):
            h = np.asarray(b(values, f), dtype=complex)
            if h.shape != d.shape:
                raise UpdateError(f"model builder returned shape {h.shape}, test FRF has {d.shape}")
            out.append(convert_kind(h, f, getattr(b, "kind", kind), kind))
        return out

    def residual(self, values: Mapping[str, float]) -> np.ndarray:
        """Stacked residual vector for all parameter ``values`` (one model evaluation)."""
        parts = []
        need_frf = any(t in ("complex", "logmag", "noise") for t in self.objective)
        models = self.model(values) if need_frf else None
        for term in self.objective:
            if term == "complex":
                for m, d, w, s in zip(models, self.data, self.weights, self.scales):
                    # per-FRF normalisation by sqrt(n) keeps several FRFs comparable
                    parts.append(complex_residual(m, d, w * s) / np.sqrt(d.size))
            elif term == "noise":
                # the chi-square itself: (H_m - H_t) / sigma per Re/Im component, sigma from the noise floor
                if self._noise_w is None:
                    raise UpdateError("objective 'noise' needs the noise floor (noise_var)")
                for m, d, wn in zip(models, self.data, self._noise_w):
                    parts.append(complex_residual(m, d, wn))
            elif term == "logmag":
                for m, d, w in zip(models, self.data, self.weights):
                    parts.append(logmag_residual(m, d, w) / np.sqrt(d.size))
            elif term == "modal":
                parts.append(self.modal_residual(values))
            else:
                raise UpdateError(f"unknown objective term {term!r}")
        if "noise" in self.objective:  # a regularised law's prior rows (bands), in chi-square units, after the data
            pen = getattr(self.builders[0], "penalty_residual", None)
            if pen is not None:
                parts.append(np.asarray(pen(values), dtype=float))
        r = np.concatenate(parts)
        if not np.all(np.isfinite(r)):
            raise UpdateError(f"model returned non-finite values at {dict(values)}")
        return r

    def modal_residual(self, values: Mapping[str, float]) -> np.ndarray:
        """Relative frequency, loss-factor and (1 - MAC) residual against the modal target."""
        from ..modal.mac import mac  # (ematk.modal imports every estimator: not on the FRF objectives' path)

        if self.modal is None:
            raise UpdateError("objective 'modal' needs a modal target (modal_test=ModalTable)")
        tgt = self.modal
        b = self.builders[tgt.get("builder", 0)]
        if not hasattr(b, "modes"):
            raise UpdateError(f"model builder {type(b).__name__} has no modes() method for the modal objective")
        f_t = np.asarray(tgt["f_hz"], dtype=float)
        eta_t = np.asarray(tgt["eta"], dtype=float)
        w_f, w_eta, w_mac = tgt.get("weights", (1.0, 1.0, 1.0))
        f_m, eta_m, shp_m = b.modes(values, f_max=1.25 * float(np.max(f_t)))
        f_m = np.asarray(f_m, dtype=float)
        if f_m.size == 0:
            return np.full(3 * f_t.size, 10.0)
        shp_t = tgt.get("shapes")
        with_shapes = shp_t is not None and shp_m is not None and np.shape(shp_t)[1] > 1
        # MAC between all test and model shapes, both (n_modes, n_dof)
        mac_tm = mac(shp_t, shp_m, layout="modes_points") if with_shapes else None
        pair = pair_modes(f_t, f_m, mac_tm)
        r_f = np.where(pair >= 0, (f_m[np.maximum(pair, 0)] - f_t) / f_t, 1.0)
        eta_scale = np.maximum(np.abs(eta_t), 1e-3)
        r_eta = np.where(pair >= 0, (np.asarray(eta_m)[np.maximum(pair, 0)] - eta_t) / eta_scale, 1.0)
        r_eta = np.where(np.isfinite(eta_t), r_eta, 0.0)
        parts = [w_f * r_f, w_eta * r_eta]
        if with_shapes:
            mac_pairs = mac_tm[np.arange(f_t.size), np.maximum(pair, 0)]
            parts.append(w_mac * np.where(pair >= 0, 1.0 - mac_pairs, 1.0))
        return np.concatenate(parts)


def pair_modes(f_test: np.ndarray, f_model: np.ndarray, mac_tm: np.ndarray | None = None) -> np.ndarray:
    """Index of the model mode paired with each test mode (-1 if none).

    One-to-one assignment (:func:`scipy.optimize.linear_sum_assignment`)
    minimising ``|ln(f_model / f_test)| + (1 - MAC)`` (the MAC term when
    ``mac_tm`` is given); each model mode is used once, and every test mode
    is paired while model modes remain.  Unlike
    :meth:`ematk.modal.ModalTable.pair` and :func:`ematk.report.compare.pair_modes`
    no pair is dropped: the modal residual penalises a poor pair itself.  It is
    :func:`ematk.modal.pair_modes` with ``metric="log"`` and no tolerance.

    Parameters
    ----------
    f_test : ndarray, shape (n_t,)
        Test natural frequencies [Hz] (> 0).
    f_model : ndarray, shape (n_m,)
        Model natural frequencies [Hz] (> 0).
    mac_tm : ndarray, shape (n_t, n_m), optional
        MAC between test and model shapes [-] (:func:`ematk.modal.mac`).

    Returns
    -------
    ndarray of int, shape (n_t,)
        Model mode index per test mode, -1 where none is left.
    """
    from ..modal.pairing import pair_modes as _pair

    f_t = np.asarray(f_test, dtype=float).reshape(-1)
    f_m = np.asarray(f_model, dtype=float).reshape(-1)
    if f_t.size == 0 or f_m.size == 0:
        return np.full(f_t.size, -1, dtype=int)
    # the one pairing of ematk (modal/pairing.py), with no tolerance: no pair is dropped
    return np.asarray(_pair(f_t, f_m, mac=mac_tm, metric="log").index_a, dtype=int)


# ------------------------------------------------- picklable global-stage jobs
class CostJob:
    """``x (unit box) -> (cost, n_evals)``; picklable for executors."""

    def __init__(self, problem: Problem, space: ParameterSpace) -> None:
        self.problem = problem
        self.space = space

    def __call__(self, x: Any) -> tuple[float, int]:
        vals = self.problem.values(self.space.to_values(x))
        try:
            r = self.problem.residual(vals)
        except (UpdateError, ArithmeticError, ValueError):
            return float("inf"), 1
        return float(r @ r), 1


class ValuesCostJob:
    """``{name: value} -> (cost, n_evals)`` for parameter sweeps; picklable."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem

    def __call__(self, vary_values: Mapping[str, float]) -> tuple[float, int]:
        vals = self.problem.values(vary_values)
        try:
            r = self.problem.residual(vals)
        except (UpdateError, ArithmeticError, ValueError):
            return float("inf"), 1
        return float(r @ r), 1


class ScalarCost:
    """``x -> cost`` (for scipy's differential evolution); picklable."""

    def __init__(self, problem: Problem, space: ParameterSpace) -> None:
        self.job = CostJob(problem, space)

    def __call__(self, x: Any) -> float:
        c, _ = self.job(x)
        return c if np.isfinite(c) else 1e300


class LocalJob:
    """Local least-squares from one start in the unit box; picklable.

    Returns ``(x_best, cost, n_evals)`` from :func:`scipy.optimize.least_squares`
    (trust-region reflective, box [0, 1]).
    """

    def __init__(
        self, problem: Problem, space: ParameterSpace, max_nfev: int = 25, ftol: float = 1e-6, xtol: float = 1e-5
    ) -> None:
        self.problem = problem
        self.space = space
        self.max_nfev = int(max_nfev)
        self.ftol = float(ftol)
        self.xtol = float(xtol)

    def _res(self, x):
        vals = self.problem.values(self.space.to_values(x))
        return self.problem.residual(vals)

    def __call__(self, x0: Any) -> tuple[np.ndarray, float, int]:
        x0 = np.clip(np.asarray(x0, dtype=float), 1e-9, 1 - 1e-9)
        try:
            from scipy.optimize import least_squares  # lazy: keeps `import ematk.update` light

            sol = least_squares(
                self._res, x0, bounds=(0.0, 1.0), method="trf", max_nfev=self.max_nfev,
                x_scale=0.05, diff_step=1e-6, xtol=self.xtol, ftol=self.ftol,
            )
        except (UpdateError, ArithmeticError, ValueError):
            return x0, float("inf"), 1
        # nfev counts residual calls; the finite-difference Jacobian adds n per iteration
        n_evals = int(sol.nfev + (sol.njev or 0) * self.space.n)
        return sol.x, float(2.0 * sol.cost), n_evals
