"""Support-curve plots: kbar(f) and eta(f) with their confidence bands, |k_t|(f) with the ISO 10846
one-third-octave levels, optionally beside a known truth.

The inputs are the plain mappings of the ``ematk update --json`` object (``support_curve``,
``iso10846``; see :mod:`ematk.update.curves`): lists of numbers, ``None`` for a missing value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ...errors import DataError
from ._base import _COLORS, PlotResult, _label_frequency_axes, _new_axes

__all__ = ["curve_arrays", "plot_support_curve", "plot_stiffness_magnitude"]


def _floats(x: Any, shape_of: np.ndarray | None = None) -> np.ndarray | None:
    if x is None:
        return None
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        return None
    if shape_of is not None and a.shape[:1] != shape_of.shape:
        return None
    return a


def curve_arrays(curve: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """A ``support_curve`` mapping as float arrays (``None`` entries -> NaN; bad or absent keys left out).

    Parameters
    ----------
    curve : mapping
        ``f_hz`` [Hz] and any of ``kbar``, ``kbar_ci95`` ``[[lo, hi], ...]``, ``eta``, ``eta_ci95``,
        ``k_t_n_per_m`` [N/m], ``k_t_ci95``.

    Returns
    -------
    dict
        ``f_hz`` (n,), the values (n,) and the bands (n, 2) that have the length of ``f_hz``.

    Raises
    ------
    DataError
        Without a one-dimensional ``f_hz``.
    """
    f = _floats(curve.get("f_hz"))
    if f is None or f.ndim != 1 or f.size == 0:
        raise DataError("support curve: needs a one-dimensional 'f_hz' list")
    out = {"f_hz": f}
    for key in ("kbar", "eta", "k_t_n_per_m"):
        v = _floats(curve.get(key), f)
        if v is not None and v.ndim == 1:
            out[key] = v
    for key in ("kbar_ci95", "eta_ci95", "k_t_ci95"):
        v = _floats(curve.get(key), f)
        if v is not None and v.shape == (f.size, 2):
            out[key] = v
    return out


def _band_and_line(a: Any, f: np.ndarray, y: np.ndarray | None, ci: np.ndarray | None, color: str,
                   label: str, level_label: str) -> tuple[list, Any]:
    lines, fill = [], None
    if ci is not None:
        fill = a.fill_between(f, ci[:, 0], ci[:, 1], color=color, alpha=0.25, lw=0, label=level_label)
    if y is not None:
        (ln,) = a.plot(f, y, color=color, lw=1.6, label=label)
        lines.append(ln)
    return lines, fill


def _truth_lines(a: Any, truth: Mapping[str, Any] | None, key: str) -> list:
    if not truth:
        return []
    f = _floats(truth.get("f_hz"))
    y = _floats(truth.get(key), f) if f is not None else None
    if f is None or y is None or y.ndim != 1:
        return []
    (ln,) = a.plot(f, y, "o", color="k", ms=4, mfc="none", label=str(truth.get("label", "truth")))
    return [ln]


def plot_support_curve(
    curve: Mapping[str, Any],
    *,
    truth: Mapping[str, Any] | None = None,
    label: str = "identified",
    level: float = 0.95,
    logy: bool = False,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """kbar(f) and eta(f) of an identified support with their confidence bands.

    Parameters
    ----------
    curve : mapping
        The ``support_curve`` object: ``f_hz`` [Hz], ``kbar`` (``Re k_t* L^3 / EI``) [-],
        ``kbar_ci95`` ``[[lo, hi], ...]``, ``eta`` (``Im k* / Re k*``) [-], ``eta_ci95``.
        A missing quantity leaves its axes empty with a note.
    truth : mapping, optional
        ``f_hz`` [Hz], ``kbar``, ``eta`` of a known truth (e.g. at the one-third-octave
        centres), drawn as open circles.
    label : str
        Legend label of the identified curve.
    level : float
        Probability of the bands, for the legend.
    logy : bool
        Logarithmic kbar axis.
    title : str, optional
        Title of the first axes.
    ax : sequence of two Axes, optional
        Axes to draw into (kbar, eta).

    Returns
    -------
    PlotResult
        ``axes = (kbar axes, eta axes)``; ``lines[i]`` = (identified line, truth markers if
        given); ``artists["bands"]`` = the two band patches (``None`` where no band).
    """
    c = curve_arrays(curve)
    fig, axs = _new_axes(2, ax, (7.0, 5.5))
    f = c["f_hz"]
    lines, bands = [], []
    ll = f"{round(100 * level)} % band"
    for a, key, ylabel in ((axs[0], "kbar", "k̄(f) = Re k_t L³/EI [-]"), (axs[1], "eta", "η(f) = Im k/Re k [-]")):
        ls, fill = _band_and_line(a, f, c.get(key), c.get(f"{key}_ci95"), _COLORS[0], label, ll)
        ls += _truth_lines(a, truth, key)
        if key not in c:
            a.text(0.5, 0.5, f"no {key} in this result", transform=a.transAxes, ha="center", va="center")
        lines.append(tuple(ls))
        bands.append(fill)
        a.set_xscale("log")
        _label_frequency_axes(a, ylabel, (float(f.min()), float(f.max())) if f.size > 1 else None,
                              title if a is axs[0] else None)
        if ls:
            a.legend(loc="best", fontsize="small")
    if logy and "kbar" in c:
        axs[0].set_yscale("log")
    return PlotResult(fig, axs, tuple(lines), {"bands": tuple(bands)})


def plot_stiffness_magnitude(
    curve: Mapping[str, Any],
    *,
    iso_rows: Sequence[Mapping[str, Any]] | None = None,
    truth: Mapping[str, Any] | None = None,
    level: float = 0.95,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """``|k_t*|(f)`` [N/m] with its band and the one-third-octave band levels ``10^(L_k/20)``.

    Parameters
    ----------
    curve : mapping
        ``f_hz`` [Hz], ``k_t_n_per_m`` [N/m], ``k_t_ci95`` (see :func:`plot_support_curve`).
    iso_rows : sequence of mapping, optional
        ``iso10846`` rows (``f_lo_hz``, ``f_hi_hz``, ``L_k_db``): each band drawn as a
        horizontal step at ``10^(L_k / 20)`` N/m across the band.
    truth : mapping, optional
        ``f_hz`` and ``k_t_n_per_m`` of a known truth.
    level : float
        Probability of the band, for the legend.
    title : str, optional
        Axes title.
    ax : Axes, optional
        Axes to draw into.

    Returns
    -------
    PlotResult
        ``lines[0]`` = (identified line, band-level steps if any, truth markers if any);
        ``artists["band"]`` = the band patch or None.
    """
    c = curve_arrays(curve)
    fig, axs = _new_axes(1, ax, (7.0, 3.6))
    a = axs[0]
    f = c["f_hz"]
    ls, fill = _band_and_line(a, f, c.get("k_t_n_per_m"), c.get("k_t_ci95"), _COLORS[0], "|k_t| identified",
                              f"{round(100 * level)} % band")
    if iso_rows:
        try:
            edges = np.array([[float(r["f_lo_hz"]), float(r["f_hi_hz"])] for r in iso_rows])
            lev = 10.0 ** (np.array([float(r["L_k_db"]) for r in iso_rows]) / 20.0)
        except (KeyError, TypeError, ValueError):
            edges = lev = None
        if edges is not None and edges.size:
            x = np.column_stack([edges, np.full(len(lev), np.nan)]).ravel()
            y = np.column_stack([lev, lev, np.full(len(lev), np.nan)]).ravel()
            (st,) = a.plot(x, y, color=_COLORS[1], lw=2.2, label="1/3-octave level 10^(L_k/20)")
            ls.append(st)
    ls += _truth_lines(a, truth, "k_t_n_per_m")
    if "k_t_n_per_m" not in c:
        a.text(0.5, 0.5, "no |k_t| in this result", transform=a.transAxes, ha="center", va="center")
    a.set_xscale("log")
    if "k_t_n_per_m" in c and np.nanmin(c["k_t_n_per_m"]) > 0:
        a.set_yscale("log")
    _label_frequency_axes(a, "|k_t*(f)| [N/m]", (float(f.min()), float(f.max())) if f.size > 1 else None, title)
    if ls:
        a.legend(loc="best", fontsize="small")
    return PlotResult(fig, axs, (tuple(ls),), {"band": fill})
