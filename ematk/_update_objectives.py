"""Residuals, weights, goodness-of-fit measures and the picklable problem
object behind :func:`ematk.update.update`.

Everything here is a pure function of arrays, or a small picklable class
holding arrays and a model builder, so that global-stage evaluations can be
sent to a :class:`concurrent.futures.Executor` (threads, processes or a
cluster).  The public entry point is :mod:`ematk.update`.

Conventions: FRF arrays are ``(n_f, n_out, n_in)``, frequencies in Hz, time
dependence ``e^{+i omega t}``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .errors import UpdateError
from .frf import KIND_POWER

__all__ = [
    "complex_residual",
    "logmag_residual",
    "coherence_weights",
    "relative_scale",
    "frac",
    "band_residuals",
    "convert_kind",
    "pick_peaks",
    "ParameterSpace",
    "Problem",
]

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


# ----------------------------------------------------------- goodness of fit
def frac(model: np.ndarray, test: np.ndarray) -> np.ndarray:
    """Frequency response assurance criterion per channel.

    ``FRAC = |sum(conj(H_t) H_m)|^2 / (sum |H_t|^2 * sum |H_m|^2)`` over the
    frequency axis; 1 for identical shapes and scale-independent.

    Parameters
    ----------
    model, test : ndarray, complex, shape (n_f, n_out, n_in)

    Returns
    -------
    ndarray, float, shape (n_out, n_in)
        FRAC values [-] in 0..1.
    """
    num = np.abs(np.sum(np.conj(test) * model, axis=0)) ** 2
    den = np.sum(np.abs(test) ** 2, axis=0) * np.sum(np.abs(model) ** 2, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def band_residuals(
    f: np.ndarray, model: np.ndarray, test: np.ndarray, edges: Sequence[float] | None = None
) -> list[dict[str, float]]:
    """Normalised residual ``||H_m - H_t|| / ||H_t||`` in frequency bands.

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz].
    model, test : ndarray, complex, shape (n_f, n_out, n_in)
    edges : sequence of float, optional
        Band edges [Hz]; default octave bands (powers of two times 1 Hz)
        covering ``f``.

    Returns
    -------
    list of dict
        ``{"f_min": ..., "f_max": ..., "n_lines": ..., "residual": ...}`` per
        non-empty band, ``residual`` dimensionless (0 = perfect match).
    """
    f = np.asarray(f, dtype=float)
    if edges is None:
        lo = max(f[0], 1e-3)
        k0 = int(np.floor(np.log2(lo)))
        k1 = int(np.ceil(np.log2(max(f[-1], lo) * (1 + 1e-12))))
        edges = [2.0**k for k in range(k0, k1 + 1)]
        edges[0] = min(edges[0], f[0])
    edges = np.asarray(edges, dtype=float)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (f >= a) & ((f < b) | ((b == edges[-1]) & (f <= b)))
        if not np.any(sel):
            continue
        num = np.sqrt(np.sum(np.abs(model[sel] - test[sel]) ** 2))
        den = np.sqrt(np.sum(np.abs(test[sel]) ** 2))
        out.append(
            {
                "f_min": float(a),
                "f_max": float(b),
                "n_lines": int(sel.sum()),
                "residual": float(num / den) if den > 0 else float("nan"),
            }
        )
    return out


def pick_peaks(
    f: np.ndarray, data: np.ndarray, n_max: int = 12, prominence_db: float = 3.0, weight: np.ndarray | None = None
):
    """Resonance peaks of a (multi-channel) FRF by peak picking.

    Peaks of the channel-summed magnitude ``sum |H|`` whose prominence exceeds
    ``prominence_db`` are kept; the loss factor of each is estimated from its
    half-power bandwidth ``eta ~ (f_hi - f_lo) / f_peak`` (NaN where a
    half-power point is not found within the neighbouring valleys).

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz].
    data : ndarray, complex, shape (n_f, n_out, n_in) or (n_f,)
        FRF values (any kind; accelerance works best for peak picking).
    n_max : int
        Largest number of peaks returned (lowest frequencies first).
    prominence_db : float
        Minimum prominence [dB] of a peak (after 3-line smoothing of the dB curve).
    weight : ndarray, optional
        Per-line weights (e.g. from the coherence), shape of ``data``; lines
        below 0.2 times the median weight are bridged by interpolation.

    Returns
    -------
    f_peak : ndarray
        Peak frequencies [Hz], increasing.
    eta : ndarray
        Half-power loss-factor estimates [-] (NaN where undetermined).
    """
    from scipy.signal import find_peaks

    f = np.asarray(f, dtype=float)
    mag = np.abs(np.asarray(data)).reshape(f.size, -1).sum(axis=1)
    mag = np.maximum(mag, np.finfo(float).tiny)
    if weight is not None:
        # drop low-coherence lines (noise spikes) by interpolating over them
        w = np.asarray(weight, dtype=float).reshape(f.size, -1).mean(axis=1)
        good = w >= 0.2 * np.median(w)
        if good.sum() >= 3:
            mag = np.exp(np.interp(f, f[good], np.log(mag[good])))
    db = 20 * np.log10(mag)
    db = np.convolve(np.pad(db, 1, mode="edge"), np.ones(3) / 3, mode="valid")  # 3-line smoothing
    idx, props = find_peaks(db, prominence=prominence_db)
    idx = np.sort(idx)[:n_max]
    if idx.size == 0:
        return np.zeros(0), np.zeros(0)
    eta = np.full(idx.size, np.nan)
    for j, i in enumerate(idx):  # loop over a handful of peaks, not frequency lines
        half = mag[i] / np.sqrt(2.0)
        left = np.flatnonzero(mag[:i] < half)
        right = np.flatnonzero(mag[i:] < half)
        if left.size and right.size:
            a, b = left[-1], i + right[0]
            # linear interpolation of the crossing points
            fa = np.interp(half, [mag[a], mag[a + 1]], [f[a], f[a + 1]])
            fb = np.interp(half, [mag[b], mag[b - 1]], [f[b], f[b - 1]])
            eta[j] = (fb - fa) / f[i]
    return f[idx], eta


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


def _all_values(params, vary_values: Mapping[str, float]) -> dict[str, float]:
    """Values of every parameter (fixed, varying and constrained) for given varying values."""
    p = params.copy()
    for n, v in vary_values.items():
        p[n].value = v
    p.update_constraints()
    return {n: float(q.value) for n, q in p.items()}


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
        Residual terms: ``"complex"``, ``"logmag"`` and/or ``"modal"``.
    params : lmfit.Parameters
        Parameter template (fixed values, expressions).
    modal : dict or None
        Modal target for the ``"modal"`` term: ``f_hz``, ``eta``, optional
        ``shapes`` (n_modes, n_dof) and ``weights`` (w_f, w_eta, w_mac), and
        ``builder`` (index of the builder whose ``modes`` are compared).
    """

    def __init__(self, builders, f, data, weights, kinds, objective, params, modal=None) -> None:
        self.builders = list(builders)
        self.f = [np.asarray(x, dtype=float) for x in f]
        self.data = [np.asarray(x, dtype=complex) for x in data]
        self.weights = [np.asarray(x, dtype=float) for x in weights]
        self.kinds = list(kinds)
        self.objective = tuple(objective)
        self.params = params
        self.modal = modal
        self.scales = [relative_scale(d) for d in self.data]

    def decimated(self, n_lines: int) -> "Problem":
        """Same problem on at most ``n_lines`` lines per FRF (log-spaced selection)."""
        f_new, d_new, w_new = [], [], []
        for f, d, w in zip(self.f, self.data, self.weights):
            if f.size > n_lines:
                target = np.geomspace(max(f[0], 1e-6), f[-1], n_lines)
                idx = np.unique(np.clip(np.searchsorted(f, target), 0, f.size - 1))
            else:
                idx = np.arange(f.size)
            f_new.append(f[idx])
            d_new.append(d[idx])
            w_new.append(w[idx])
        return Problem(self.builders, f_new, d_new, w_new, self.kinds, self.objective, self.params, self.modal)

    def with_objective(self, objective: Sequence[str]) -> "Problem":
        """Same data with other residual terms."""
        return Problem(
            self.builders, self.f, self.data, self.weights, self.kinds, tuple(objective), self.params, self.modal
        )

    def values(self, vary_values: Mapping[str, float]) -> dict[str, float]:
        """All parameter values for the given varying ones."""
        return _all_values(self.params, vary_values)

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
        need_frf = any(t in ("complex", "logmag") for t in self.objective)
        models = self.model(values) if need_frf else None
        for term in self.objective:
            if term == "complex":
                for m, d, w, s in zip(models, self.data, self.weights, self.scales):
                    # per-FRF normalisation by sqrt(n) keeps several FRFs comparable
                    parts.append(complex_residual(m, d, w * s) / np.sqrt(d.size))
            elif term == "logmag":
                for m, d, w in zip(models, self.data, self.weights):
                    parts.append(logmag_residual(m, d, w) / np.sqrt(d.size))
            elif term == "modal":
                parts.append(self.modal_residual(values))
            else:
                raise UpdateError(f"unknown objective term {term!r}")
        r = np.concatenate(parts)
        if not np.all(np.isfinite(r)):
            raise UpdateError(f"model returned non-finite values at {dict(values)}")
        return r

    def modal_residual(self, values: Mapping[str, float]) -> np.ndarray:
        """Relative frequency, loss-factor and (1 - MAC) residual against the modal target."""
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
        pair = _pair_modes(f_t, f_m, shp_t, shp_m)
        r_f = np.where(pair >= 0, (f_m[np.maximum(pair, 0)] - f_t) / f_t, 1.0)
        eta_scale = np.maximum(np.abs(eta_t), 1e-3)
        r_eta = np.where(pair >= 0, (np.asarray(eta_m)[np.maximum(pair, 0)] - eta_t) / eta_scale, 1.0)
        r_eta = np.where(np.isfinite(eta_t), r_eta, 0.0)
        parts = [w_f * r_f, w_eta * r_eta]
        if shp_t is not None and shp_m is not None and np.shape(shp_t)[1] > 1:
            mac = _mac(np.asarray(shp_t), np.asarray(shp_m)[np.maximum(pair, 0)])
            parts.append(w_mac * np.where(pair >= 0, 1.0 - mac, 1.0))
        return np.concatenate(parts)


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise modal assurance criterion of complex shapes a, b (n_modes, n_dof)."""
    num = np.abs(np.sum(np.conj(a) * b, axis=1)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=1) * np.sum(np.abs(b) ** 2, axis=1)
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def _pair_modes(f_t, f_m, shp_t=None, shp_m=None) -> np.ndarray:
    """Index of the model mode paired with each test mode (-1 if none).

    Pairs by MAC when shapes with more than one DOF are available (ties and
    single-DOF shapes by nearest frequency); each model mode is used once.
    """
    f_t = np.asarray(f_t, dtype=float)
    f_m = np.asarray(f_m, dtype=float)
    cost = np.abs(np.log(f_m[None, :] / f_t[:, None]))
    if shp_t is not None and shp_m is not None and np.shape(shp_t)[1] > 1:
        a = np.asarray(shp_t)
        b = np.asarray(shp_m)
        num = np.abs(np.conj(a) @ b.T) ** 2
        den = np.outer(np.sum(np.abs(a) ** 2, 1), np.sum(np.abs(b) ** 2, 1))
        mac = num / np.where(den > 0, den, 1.0)
        cost = cost + (1.0 - mac)
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(cost)
    pair = np.full(f_t.size, -1, dtype=int)
    pair[rows] = cols
    return pair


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
