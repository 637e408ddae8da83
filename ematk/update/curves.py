"""What the isolator user reads: the identified support curve with its 95 % band, and the same
per one-third-octave band in ISO 10846 terms.

Pure functions of an identified :class:`~ematk.beam.laws.SupportLaw` and the covariance of its
parameters (no plotting, no files):

:func:`support_curve`
    ``kbar(f) = Re k_t*(2 pi f) L^3 / (EI)`` [-], ``eta(f) = Im k_t* / Re k_t*`` [-] and
    ``|k_t*(2 pi f)|`` [N/m] on a frequency axis, each with a confidence band, as the JSON-ready
    ``support_curve`` object of ``ematk update --json``.
:func:`iso10846_rows`
    The dynamic transfer stiffness level ``L_k = 20 lg(|k| / 1 N/m)`` dB and ``eta`` per
    one-third-octave band (IEC 61260-1 base-10 bands, nominal labels), with bands.

Uncertainty
-----------
The parameters are propagated in the *working space* of the law: ``u = ln theta`` for every
parameter whose :class:`~ematk.beam.laws.ParamSpec` has ``log=True`` (stiffnesses, times, ``d``),
``u = theta`` for the others (loss factors, ``alpha``).  ``cov`` may be given in the law's
natural units (``cov_space="natural"``: transformed to ``u`` by the Jacobian ``1 / theta``),
or already in ``ln`` / ``log10`` of the log-flagged parameters (``"log"``, ``"log10"``).

* ``method="delta"`` (default): first-order propagation.  The Jacobian of the outputs with
  respect to ``u`` is taken by central differences (one-sided next to a physical bound), one
  law evaluation per step, each vectorised over all frequencies.  The outputs are linearised
  in ``ln kbar``, ``ln |k|`` and ``L_k`` (dB), and in ``eta`` itself, so the stiffness bands are
  positive and asymmetric, the loss-factor band symmetric.  For the hysteretic law with a
  log-space covariance this is exact (``ln kbar = ln k0 - ln(EI/L^3)``, ``eta = gamma``).
* ``method="mc"``: the check.  ``n_draws`` draws ``u ~ N(u_hat, C_u)`` (draws outside the
  physical bounds rejected and counted: the distribution is truncated there, which is where the
  two methods part for a parameter near its bound), the curves of every draw, and the
  ``(1 -+ level) / 2`` percentiles at every frequency.  For a small covariance it agrees with
  the delta method (``tests/update/test_curves.py``).

Parameters of ``names`` that the law does not have (``R``, ``x1`` ... of a full update
covariance) are ignored (listed in ``ignored_params``); law parameters missing from ``names``
get zero variance (listed in ``missing_params``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..beam.components import Beam
from ..beam.laws import SupportLaw, as_law, stiffness_levels, third_octave_centres, third_octave_edges
from ..errors import DataError, ModelError

__all__ = [
    "COV_SPACES",
    "NOMINAL_THIRD_OCTAVE",
    "curve_frequencies",
    "iso10846_rows",
    "nominal_third_octave",
    "support_curve",
]

#: Spaces ``cov`` may be given in (see the module notes).
COV_SPACES = ("natural", "log", "log10")

#: IEC 61260-1 nominal mid-band labels of one decade of one-third-octave bands (times 10^n).
NOMINAL_THIRD_OCTAVE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)

#: Lines per one-third-octave band in the band averages (as :func:`~ematk.beam.laws.stiffness_levels`).
N_PER_BAND = 32


# ---------------------------------------------------------------------------
# Frequencies and bands
# ---------------------------------------------------------------------------
def curve_frequencies(f_lines: object = None, *, band: Sequence[float] | None = None, n_points: int = 200) -> np.ndarray:
    """Log-spaced frequencies [Hz] from the lowest line to the band top.

    Parameters
    ----------
    f_lines : array_like, optional
        Frequency lines of the test [Hz]; the lowest positive one (inside ``band``) is the start.
    band : (float, float), optional
        Fitted band ``(f_min, f_max)`` [Hz]; without it the highest line is the top.
    n_points : int
        Number of points (>= 2).

    Returns
    -------
    ndarray, shape (n_points,)
        ``logspace(f_lo, f_hi)`` [Hz].

    Raises
    ------
    DataError
        If neither gives a positive range, or ``n_points < 2``.
    """
    if int(n_points) < 2:
        raise DataError(f"support curve: n_points must be >= 2, got {n_points!r}")
    lo = hi = None
    if band is not None:
        if len(band) != 2:
            raise DataError(f"support curve: band must be (f_min, f_max) [Hz], got {band!r}")
        lo, hi = float(band[0]), float(band[1])
    if f_lines is not None:
        f = np.asarray(f_lines, float).ravel()
        f = f[np.isfinite(f) & (f > 0)]
        if band is not None:
            f = f[(f >= lo) & (f <= hi)]
        if f.size:
            lo = float(f.min())
            hi = float(f.max()) if band is None else hi
    if lo is None or hi is None or not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise DataError(f"support curve: need a positive frequency range (lines or band), got {lo!r} - {hi!r} Hz")
    return np.logspace(np.log10(lo), np.log10(hi), int(n_points))


def nominal_third_octave(f_centre_hz: object) -> np.ndarray:
    """IEC 61260-1 nominal label [Hz] of exact base-10 one-third-octave centres ``1000 10^(x/10)``.

    ``794.3 -> 800``, ``316.2 -> 315``, ``1995 -> 2000`` (the R10 series 1, 1.25, 1.6, 2, 2.5,
    3.15, 4, 5, 6.3, 8 times a power of ten).
    """
    c = np.asarray(f_centre_hz, float)
    x = np.rint(10.0 * np.log10(c / 1000.0)).astype(int) + 30  # band index from 1 Hz
    decade, step = np.divmod(x, 10)
    return np.asarray(NOMINAL_THIRD_OCTAVE)[step] * 10.0 ** decade


def _bands_inside(f_min: float, f_max: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres and edges [Hz] of the one-third-octave bands lying fully inside ``[f_min, f_max]``."""
    try:
        f_min, f_max = float(f_min), float(f_max)
    except (TypeError, ValueError):
        raise DataError(f"ISO 10846 rows: f_min, f_max must be numbers [Hz], got {f_min!r}, {f_max!r}") from None
    if not (np.isfinite(f_min) and np.isfinite(f_max) and 0 < f_min < f_max):
        raise DataError(f"ISO 10846 rows: need 0 < f_min < f_max [Hz], got {f_min!r}, {f_max!r}")
    c = third_octave_centres(f_min, f_max)
    lo, hi = third_octave_edges(c)
    tol = 1e-9
    keep = (lo >= f_min * (1 - tol)) & (hi <= f_max * (1 + tol))
    return c[keep], lo[keep], hi[keep]


# ---------------------------------------------------------------------------
# Covariance in the working space
# ---------------------------------------------------------------------------
def _working_space(law: SupportLaw) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(theta, is_log, lower, upper)``: the log flags used (log-flagged and positive)."""
    theta = law.to_vector()
    lo, hi, lg = law.bounds()
    return theta, lg & (theta > 0), lo, hi


def _to_theta(u: np.ndarray, is_log: np.ndarray) -> np.ndarray:
    return np.where(is_log, np.exp(np.where(is_log, u, 0.0)), u)


def _to_u(theta: np.ndarray, is_log: np.ndarray) -> np.ndarray:
    return np.where(is_log, np.log(np.where(is_log, theta, 1.0)), theta)


def _law_covariance(
    law: SupportLaw, cov: object, names: Sequence[str], cov_space: str, theta: np.ndarray, is_log: np.ndarray
) -> tuple[np.ndarray, list[str], list[str]]:
    """Covariance of the law's vector in the working space ``u``; missing and ignored names."""
    if cov_space not in COV_SPACES:
        raise DataError(f"support curve: cov_space must be one of {COV_SPACES}, got {cov_space!r}")
    names = [str(n) for n in names]
    if len(set(names)) != len(names):
        raise DataError(f"support curve: names must be unique, got {names}")
    C = np.atleast_2d(np.asarray(cov, float)) if len(names) else np.zeros((0, 0))
    if C.shape != (len(names), len(names)):
        raise DataError(f"support curve: cov must be ({len(names)}, {len(names)}) to match names, got {C.shape}")
    if not np.all(np.isfinite(C)):
        raise DataError("support curve: cov has non-finite entries")
    if not np.allclose(C, C.T, rtol=1e-8, atol=1e-300):
        raise DataError("support curve: cov must be symmetric")
    vnames = law.vector_names()
    idx = [names.index(n) if n in names else -1 for n in vnames]
    missing = [n for n, i in zip(vnames, idx) if i < 0]
    ignored = [n for n in names if n not in vnames]
    n = len(vnames)
    Cu = np.zeros((n, n))
    have = np.array([i >= 0 for i in idx], bool)
    if have.any():
        sel = np.array([i for i in idx if i >= 0])
        Cu[np.ix_(have, have)] = C[np.ix_(sel, sel)]
    if np.any(np.diag(Cu) < 0):
        raise DataError("support curve: cov has negative variances")
    # to the working space u
    if cov_space == "natural":
        s = np.where(is_log, 1.0 / np.where(is_log, theta, 1.0), 1.0)
    elif cov_space == "log10":
        s = np.where(is_log, np.log(10.0), 1.0)
    else:
        s = np.ones(n)
    Cu = Cu * s[:, None] * s[None, :]
    return Cu, missing, ignored


# ---------------------------------------------------------------------------
# Propagation (delta method and Monte Carlo), generic over the outputs
# ---------------------------------------------------------------------------
_Outputs = Callable[[SupportLaw, float], dict[str, np.ndarray]]


def _z(level: float) -> float:
    from scipy.special import ndtri  # scipy.stats.norm.ppf without importing scipy.stats (1 s)

    level = float(level)
    if not 0 < level < 1:
        raise DataError(f"support curve: level must lie in (0, 1), got {level!r}")
    return float(ndtri(0.5 + 0.5 * level))


def _safe_law(law: SupportLaw, theta: np.ndarray) -> SupportLaw | None:
    try:
        return law.with_vector(theta)
    except ModelError:
        return None


def _delta_bands(law, outputs: _Outputs, R: float, Cu, var_R, theta, is_log, level):
    """``{name: (value, lo, hi)}`` by first-order propagation in the working space."""
    z = _z(level)
    base = outputs(law, R)
    u0 = _to_u(theta, is_log)
    var = {k: np.zeros_like(v, dtype=float) for k, v in base.items()}
    active = np.flatnonzero(np.diag(Cu) > 0)
    J = {k: np.zeros(v.shape + (u0.size,)) for k, v in base.items()}
    for i in active:
        h = 1e-5 if is_log[i] else 1e-5 * max(abs(u0[i]), 1e-3)
        up = u0.copy()
        up[i] += h
        dn = u0.copy()
        dn[i] -= h
        lp = _safe_law(law, _to_theta(up, is_log))
        lm = _safe_law(law, _to_theta(dn, is_log))
        if lp is None and lm is None:
            raise ModelError(f"support curve: cannot step parameter {law.vector_names()[i]} inside its bounds")
        op = outputs(lp, R) if lp is not None else base
        om = outputs(lm, R) if lm is not None else base
        width = (h if lp is not None else 0.0) + (h if lm is not None else 0.0)
        for k in base:
            J[k][..., i] = (op[k] - om[k]) / width
    out = {}
    for k, v in base.items():
        var[k] = np.einsum("...i,ij,...j->...", J[k], Cu, J[k])
        if k == "ln_k_l" and var_R > 0:  # ln k_l = ln R + ln |k_t|
            var[k] = var[k] + var_R / R**2
        sd = np.sqrt(np.maximum(var[k], 0.0))
        out[k] = (v, v - z * sd, v + z * sd)
    return out


def _mc_bands(law, outputs: _Outputs, R: float, Cu, var_R, theta, is_log, level, n_draws, seed):
    """``{name: (value, lo, hi)}`` from percentiles over draws ``u ~ N(u_hat, C_u)``."""
    n_draws = int(n_draws)
    if n_draws < 10:
        raise DataError(f"support curve: n_draws must be >= 10, got {n_draws!r}")
    rng = np.random.default_rng(seed)
    u0 = _to_u(theta, is_log)
    w, V = np.linalg.eigh(Cu)
    L = V * np.sqrt(np.maximum(w, 0.0))[None, :]
    U = u0[None, :] + rng.standard_normal((n_draws, u0.size)) @ L.T
    if R is None:
        Rs: list[float | None] = [None] * n_draws
    else:
        Rs = list(R + np.sqrt(var_R) * rng.standard_normal(n_draws)) if var_R > 0 else [R] * n_draws
    base = outputs(law, R)
    samples: dict[str, list[np.ndarray]] = {k: [] for k in base}
    rejected = 0
    for u, r in zip(U, Rs):
        lw = _safe_law(law, _to_theta(u, is_log))
        if lw is None or (r is not None and r <= 0):
            rejected += 1
            continue
        for k, v in outputs(lw, None if r is None else float(r)).items():
            samples[k].append(v)
    if len(samples[next(iter(base))]) < max(10, n_draws // 10):
        raise ModelError(f"support curve: {rejected} of {n_draws} Monte-Carlo draws fell outside the law's "
                         "bounds (the covariance is far too wide for the law)")
    q = [50.0 * (1.0 - level), 50.0 * (1.0 + level)]
    out = {}
    for k, v in base.items():
        lo, hi = np.percentile(np.asarray(samples[k]), q, axis=0)
        out[k] = (v, lo, hi)
    return out, rejected


def _propagate(law, cov, names, outputs, *, R, level, cov_space, method, n_draws, seed):
    law = as_law(law)
    theta, is_log, _, _ = _working_space(law)
    Cu, missing, ignored = _law_covariance(law, cov, names, cov_space, theta, is_log)
    names = [str(n) for n in names]
    var_R = 0.0
    if R is not None and "R" in names:
        i = names.index("R")
        var_R = float(np.asarray(cov, float)[i, i])
        if cov_space == "log":
            var_R *= R**2
        elif cov_space == "log10":
            var_R *= (np.log(10.0) * R) ** 2
        ignored = [n for n in ignored if n != "R"]
    info: dict[str, Any] = {"level": float(level), "missing_params": missing, "ignored_params": ignored,
                            "law": law.to_dict()}
    if method == "delta":
        bands = _delta_bands(law, outputs, R, Cu, var_R, theta, is_log, level)
        info["method"] = "delta"
    elif method == "mc":
        bands, rejected = _mc_bands(law, outputs, R, Cu, var_R, theta, is_log, level, n_draws, seed)
        info.update(method="monte_carlo", n_draws=int(n_draws), n_rejected=int(rejected))
    else:
        raise DataError(f"support curve: method must be 'delta' or 'mc', got {method!r}")
    return law, bands, info


def _pairs(lo: np.ndarray, hi: np.ndarray) -> list[list[float]]:
    return np.stack([np.asarray(lo, float), np.asarray(hi, float)], axis=-1).tolist()


# ---------------------------------------------------------------------------
# The support curve
# ---------------------------------------------------------------------------
def support_curve(
    law: SupportLaw | Mapping[str, Any],
    cov: object,
    names: Sequence[str],
    beam: Beam,
    f_hz: object = None,
    *,
    R: float | None = None,
    level: float = 0.95,
    band: Sequence[float] | None = None,
    n_points: int = 200,
    cov_space: str = "natural",
    method: str = "delta",
    n_draws: int = 4000,
    seed: int | None = 0,
) -> dict[str, Any]:
    """The identified transverse support curve with confidence bands (JSON-ready).

    Parameters
    ----------
    law : SupportLaw or dict
        The identified transverse law ``k_t*(omega)`` [N/m] (a dict as :meth:`SupportLaw.to_dict`).
    cov : array_like, shape (n, n)
        Covariance of the parameters ``names`` (units: see ``cov_space``).
    names : sequence of str
        Parameter names of ``cov``'s rows; those of ``law.vector_names()`` are used, others ignored.
    beam : Beam
        Supplies ``EI / L^3`` [N/m], the unit of ``kbar``.
    f_hz : array_like, optional
        Frequencies [Hz].  Default: :func:`curve_frequencies` over ``band`` (``n_points``
        log-spaced from the lowest line to the band top).
    R : float, optional
        Stiffness ratio ``k_l / k_t`` [-]: adds ``k_l_n_per_m`` = ``R |k_t|`` [N/m] and its band
        (with the variance of ``"R"`` from ``cov`` if named there).
    level : float
        Probability of the bands (0.95: the ``*_ci95`` keys keep their names at any level).
    band : (float, float), optional
        ``(f_min, f_max)`` [Hz] for the default frequency axis.
    n_points : int
        Points of the default frequency axis.
    cov_space : {"natural", "log", "log10"}
        ``cov`` in the law's natural units, or in ``ln`` / ``log10`` of its log-flagged
        parameters (the others natural).
    method : {"delta", "mc"}
        Delta method (default) or the Monte-Carlo check.
    n_draws : int
        Draws of the Monte-Carlo check.
    seed : int or None
        Seed of the Monte-Carlo draws.

    Returns
    -------
    dict
        ``f_hz`` [Hz], ``kbar`` [-], ``kbar_ci95`` ``[[lo, hi], ...]``, ``eta`` [-],
        ``eta_ci95``, ``k_t_n_per_m`` (``|k_t*|`` [N/m]), ``k_t_ci95`` [N/m]; with ``R``:
        ``k_l_n_per_m``, ``k_l_ci95``; and ``level``, ``method``, ``law`` (its dict),
        ``missing_params`` (law parameters without variance), ``ignored_params``,
        ``band_space`` (the space each band is linear in) and for ``"mc"`` ``n_draws``,
        ``n_rejected``.  Lists of floats only.

    Raises
    ------
    DataError
        For a covariance that does not match ``names``, a bad level, method or frequency axis.
    ModelError
        For a law that cannot be evaluated.
    """
    f = curve_frequencies(band=band, n_points=n_points) if f_hz is None else np.asarray(f_hz, float).ravel()
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise DataError("support curve: f_hz must be finite frequencies >= 0 [Hz]")
    if not isinstance(beam, Beam):
        raise DataError(f"support curve: beam must be an ematk Beam, got {type(beam).__name__}")
    if R is not None:
        R = float(R)
        if not (np.isfinite(R) and R > 0):
            raise DataError(f"support curve: R must be > 0, got {R!r}")
    scale = beam.flexural_stiffness_scale
    omega = 2.0 * np.pi * f
    k_probe = as_law(law).k(omega)
    log_kbar = bool(np.all(k_probe.real > 0))

    def outputs(lw: SupportLaw, r: float | None) -> dict[str, np.ndarray]:
        kk = lw.k(omega)
        kb = kk.real / scale
        out = {"kbar": np.log(kb) if log_kbar else kb, "eta": kk.imag / kk.real, "ln_k": np.log(np.abs(kk))}
        if r is not None:
            out["ln_k_l"] = np.log(r) + out["ln_k"]
        return out

    law, b, info = _propagate(law, cov, names, outputs, R=R, level=level, cov_space=cov_space, method=method,
                              n_draws=n_draws, seed=seed)
    tr = np.exp if log_kbar else (lambda x: x)
    kv, klo, khi = b["kbar"]
    ev, elo, ehi = b["eta"]
    mv, mlo, mhi = b["ln_k"]
    out: dict[str, Any] = {
        "f_hz": f.tolist(),
        "kbar": tr(kv).tolist(),
        "kbar_ci95": _pairs(tr(klo), tr(khi)),
        "eta": ev.tolist(),
        "eta_ci95": _pairs(elo, ehi),
        "k_t_n_per_m": np.exp(mv).tolist(),
        "k_t_ci95": _pairs(np.exp(mlo), np.exp(mhi)),
    }
    if R is not None:
        lv, llo, lhi = b["ln_k_l"]
        out["k_l_n_per_m"] = np.exp(lv).tolist()
        out["k_l_ci95"] = _pairs(np.exp(llo), np.exp(lhi))
    out.update(info)
    out["band_space"] = {"kbar": "log" if log_kbar else "linear", "eta": "linear", "k_t": "log"}
    return out


# ---------------------------------------------------------------------------
# ISO 10846 rows
# ---------------------------------------------------------------------------
def iso10846_rows(
    law: SupportLaw | Mapping[str, Any],
    cov: object,
    names: Sequence[str],
    beam: Beam,
    f_min: float,
    f_max: float,
    *,
    level: float = 0.95,
    cov_space: str = "natural",
    method: str = "delta",
    n_draws: int = 4000,
    seed: int | None = 0,
) -> list[dict[str, Any]]:
    """Dynamic transfer stiffness level and loss factor per one-third-octave band (ISO 10846 terms).

    Only bands lying **fully inside** ``[f_min, f_max]`` are given (a band half outside the fitted
    range would average an extrapolated law); an empty list when none fits.

    Parameters
    ----------
    law, cov, names, level, cov_space, method, n_draws, seed
        As :func:`support_curve`.
    beam : Beam
        The beam (kept for symmetry with :func:`support_curve`; ``L_k`` is in N/m).
    f_min, f_max : float
        Frequency range [Hz] (the fitted band).

    Returns
    -------
    list of dict
        One per band, rising: ``f_centre_hz`` (exact base-10 mid-band ``1000 10^(x/10)`` Hz,
        IEC 61260-1), ``f_nominal_hz`` (its nominal label), ``f_lo_hz``, ``f_hi_hz``
        (``f_m 10^(-+1/20)``), ``L_k_db`` (``10 lg <|k|^2> / (1 N/m)^2``, the mean of ``|k|^2``
        over the band as :func:`~ematk.beam.laws.stiffness_levels`), ``L_k_ci95`` [dB],
        ``eta`` (mean of ``Im k / Re k`` over the same lines), ``eta_ci95``, ``k_t_n_per_m``
        (``10^(L_k / 20)``, the band-rms ``|k|`` [N/m]).
    """
    if not isinstance(beam, Beam):
        raise DataError(f"ISO 10846 rows: beam must be an ematk Beam, got {type(beam).__name__}")
    c, lo, hi = _bands_inside(f_min, f_max)
    if c.size == 0:
        return []
    t = (np.arange(N_PER_BAND) + 0.5) / N_PER_BAND
    omega = 2.0 * np.pi * (lo[:, None] + (hi - lo)[:, None] * t[None, :])
    c_lo, c_hi = float(c[0]), float(c[-1])

    def outputs(lw: SupportLaw, r: float | None) -> dict[str, np.ndarray]:
        kk = lw.k(omega)
        _, L_k = stiffness_levels(lw, c_lo, c_hi, "power", N_PER_BAND)
        return {"L_k": L_k, "eta": (kk.imag / kk.real).mean(axis=1)}

    _, b, _ = _propagate(law, cov, names, outputs, R=None, level=level, cov_space=cov_space, method=method,
                         n_draws=n_draws, seed=seed)
    Lv, Llo, Lhi = b["L_k"]
    ev, elo, ehi = b["eta"]
    nominal = nominal_third_octave(c)
    return [
        {"f_centre_hz": float(c[j]), "f_nominal_hz": float(nominal[j]), "f_lo_hz": float(lo[j]),
         "f_hi_hz": float(hi[j]), "L_k_db": float(Lv[j]), "L_k_ci95": [float(Llo[j]), float(Lhi[j])],
         "eta": float(ev[j]), "eta_ci95": [float(elo[j]), float(ehi[j])],
         "k_t_n_per_m": float(10.0 ** (Lv[j] / 20.0))}
        for j in range(c.size)
    ]
