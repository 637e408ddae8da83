"""FRF plots: overlays of test and model FRFs, per-channel panels, coherence, residuals per band."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...errors import DataError
from ._base import _COLORS, _DASHES, PlotResult, _label_frequency_axes, _new_axes

__all__ = ["frf_trace", "plot_frf_overlay", "plot_frf_channels", "plot_coherence", "plot_residuals"]


def frf_trace(
    frf: Any, response: Any = None, reference: Any = None, kind: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """One FRF channel as ``(f [Hz], H complex)`` arrays.

    Parameters
    ----------
    frf : ematk.FRF or tuple (f, H)
        An FRF object, or a pair of arrays: frequency [Hz] and complex values
        (already in the wanted kind).
    response, reference : str or DOF, optional
        Channel of an FRF object; needed when it holds more than one.
    kind : str, optional
        Convert an FRF object to this kind first ("receptance", "mobility",
        "accelerance").

    Returns
    -------
    f : ndarray, shape (n_f,)
        Frequency [Hz].
    H : ndarray, shape (n_f,)
        Complex FRF values [SI unit of the kind].
    """
    if hasattr(frf, "data") and hasattr(frf, "f"):
        if kind is not None and kind != frf.kind:
            frf = frf.to_kind(kind)
        if response is not None or reference is not None:
            sub = frf.select(
                None if response is None else [response],
                None if reference is None else [reference],
            )
        else:
            sub = frf
        if sub.data.shape[1] * sub.data.shape[2] != 1:
            raise DataError(
                f"FRF holds {sub.data.shape[1]}x{sub.data.shape[2]} channels; "
                "give response= and reference= to choose one"
            )
        return np.asarray(sub.f, dtype=float), np.asarray(sub.data[:, 0, 0])
    try:
        f, h = frf
    except (TypeError, ValueError) as exc:
        raise DataError("an FRF trace must be an ematk.FRF or a pair (f, H)") from exc
    f = np.asarray(f, dtype=float).reshape(-1)
    h = np.asarray(h).reshape(-1)
    if f.shape != h.shape:
        raise DataError(f"f has {f.size} lines but H has {h.size} values")
    return f, h.astype(complex)


def _ylabel(kind: str | None) -> str:
    units = {"receptance": "m/N", "mobility": "m/s/N", "accelerance": "m/s²/N"}
    return f"{kind} [{units[kind]}]" if kind in units else "FRF"


def plot_frf_overlay(
    frfs: Sequence[Any],
    labels: Sequence[str] | None = None,
    *,
    response: Any = None,
    reference: Any = None,
    kind: str | None = None,
    style: str = "realimag",
    markers: Sequence[bool] | None = None,
    f_range: tuple[float, float] | None = None,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Overlay FRFs (test and models), in the paper's Fig. 4b,c / 5 style.

    Parameters
    ----------
    frfs : sequence of ematk.FRF or (f, H) pairs
        Traces to overlay; each may have its own frequency axis [Hz].
    labels : sequence of str, optional
        Legend label of each trace.
    response, reference : str or DOF, optional
        Channel to draw from FRF objects holding several.
    kind : str, optional
        Convert FRF objects to this kind first (pairs are drawn as given).
    style : {"realimag", "magphase"}
        ``"realimag"``: axes[0] real part and axes[1] imaginary part against
        f [Hz] (Fig. 4b,c); ``"magphase"``: axes[0] magnitude (log scale) and
        axes[1] phase [deg] in (-180, 180].
    markers : sequence of bool, optional
        Draw trace i with "+" markers instead of a line (default: only the
        first trace of several, i.e. the test, as the paper's "(+)").
    f_range : (float, float), optional
        Frequency limits of the x axis [Hz].
    title : str, optional
        Title of the top axes.
    ax : sequence of two Axes, optional
        Axes to draw into; a new figure is made if omitted.

    Returns
    -------
    PlotResult
        ``lines[0][i]`` / ``lines[1][i]`` are trace i in the top / bottom axes;
        their ``get_ydata()`` are exactly ``H.real`` / ``H.imag`` (realimag)
        or ``abs(H)`` / ``degrees(angle(H))`` (magphase).
    """
    if style not in ("realimag", "magphase"):
        raise DataError(f"style must be 'realimag' or 'magphase', got {style!r}")
    frfs = list(frfs)
    if not frfs:
        raise DataError("plot_frf_overlay needs at least one FRF")
    labels = list(labels) if labels is not None else [f"FRF {i + 1}" for i in range(len(frfs))]
    if len(labels) != len(frfs):
        raise DataError(f"{len(frfs)} FRFs but {len(labels)} labels")
    if markers is None:
        markers = [i == 0 and len(frfs) > 1 for i in range(len(frfs))]
    fig, axs = _new_axes(2, ax, (7.0, 5.0))
    top, bot = [], []
    shown_kind = kind
    for i, (trace, label) in enumerate(zip(frfs, labels)):
        if shown_kind is None and hasattr(trace, "kind"):
            shown_kind = trace.kind
        f, h = frf_trace(trace, response, reference, kind)
        if style == "realimag":
            y0, y1 = h.real, h.imag
        else:
            y0, y1 = np.abs(h), np.degrees(np.angle(h))
        fmt: dict[str, Any] = {"color": _COLORS[i % len(_COLORS)], "label": label}
        if markers[i]:
            fmt.update(marker="+", linestyle="none", markersize=4)
        else:
            fmt.update(linestyle=_DASHES[(i - sum(markers[:i])) % len(_DASHES)], linewidth=1.2)
        top.append(axs[0].plot(f, y0, **fmt)[0])
        bot.append(axs[1].plot(f, y1, **fmt)[0])
    unit = _ylabel(shown_kind)
    if style == "realimag":
        axs[0].set_ylabel(f"Re {unit}")
        axs[1].set_ylabel(f"Im {unit}")
    else:
        axs[0].set_yscale("log")
        axs[0].set_ylabel(f"|{unit}|")
        axs[1].set_ylabel("phase [deg]")
        axs[1].set_ylim(-185, 185)
        axs[1].set_yticks([-180, -90, 0, 90, 180])
    axs[1].set_xlabel("frequency f [Hz]")
    for a in axs:
        a.grid(True, alpha=0.3)
        if f_range is not None:
            a.set_xlim(*f_range)
    if title:
        axs[0].set_title(title)
    legend = axs[0].legend(loc="best", fontsize="small")
    return PlotResult(fig, axs, (tuple(top), tuple(bot)), {"legend": legend})


def plot_frf_channels(
    frfs: Sequence[Any],
    labels: Sequence[str] | None = None,
    *,
    kind: str | None = None,
    f_range: tuple[float, float] | None = None,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Magnitude of every channel of several FRF sets, one axes per channel.

    Parameters
    ----------
    frfs : sequence of ematk.FRF
        FRF sets with the same channels (response/reference labels); the
        first is the test (drawn with "+" markers).
    labels : sequence of str, optional
        Legend label of each set.
    kind : str, optional
        Convert every set to this kind first.
    f_range : (float, float), optional
        Frequency limits [Hz].
    title : str, optional
        Figure title.
    ax : sequence of Axes, optional
        One axes per channel (response-major order).

    Returns
    -------
    PlotResult
        ``axes[c]`` is channel c = (response o, reference i) in the order of
        the first set; ``lines[c][s]`` is set s, its ydata ``|H|``.
    """
    frfs = list(frfs)
    if not frfs:
        raise DataError("plot_frf_channels needs at least one FRF set")
    labels = list(labels) if labels is not None else [f"FRF {i + 1}" for i in range(len(frfs))]
    if len(labels) != len(frfs):
        raise DataError(f"{len(frfs)} FRF sets but {len(labels)} labels")
    first = frfs[0]
    chans = [(str(r), str(q)) for r in first.response for q in first.reference]
    n = len(chans)
    if ax is None:
        from matplotlib.figure import Figure

        ncol = 2 if n > 1 else 1
        nrow = int(np.ceil(n / ncol))
        fig = Figure(figsize=(9.0, 2.2 * nrow + 0.6), layout="constrained")
        grid = fig.subplots(nrow, ncol, squeeze=False, sharex=True)
        axs = tuple(grid.ravel()[:n])
        for extra in grid.ravel()[n:]:
            extra.set_visible(False)
    else:
        fig, axs = _new_axes(n, ax, (1, 1))
    lines = []
    for c, (resp, ref) in enumerate(chans):
        a = axs[c]
        row = []
        for s_i, (frf, lab) in enumerate(zip(frfs, labels)):
            f, h = frf_trace(frf, resp, ref, kind)
            fmt: dict[str, Any] = {"color": _COLORS[s_i % len(_COLORS)], "label": lab}
            if s_i == 0 and len(frfs) > 1:
                fmt.update(marker="+", linestyle="none", markersize=3)
            else:
                fmt.update(linestyle=_DASHES[(s_i - 1) % len(_DASHES)], linewidth=1.0)
            row.append(a.plot(f, np.abs(h), **fmt)[0])
        lines.append(tuple(row))
        a.set_yscale("log")
        a.set_title(f"{resp}/{ref}", fontsize="small")
        a.grid(True, alpha=0.3)
        if f_range is not None:
            a.set_xlim(*f_range)
    for a in axs[-2:] if n > 1 else axs:
        a.set_xlabel("frequency f [Hz]")
        a.xaxis.set_tick_params(labelbottom=True)
    axs[0].set_ylabel(f"|{_ylabel(kind or getattr(first, 'kind', None))}|")
    legend = axs[0].legend(loc="best", fontsize="x-small")
    if title:
        fig.suptitle(title)
    return PlotResult(fig, axs, tuple(lines), {"legend": legend})


def plot_coherence(
    frf: Any,
    labels: Sequence[str] | None = None,
    *,
    threshold: float | None = 0.9,
    f_range: tuple[float, float] | None = None,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Ordinary coherence of every channel against frequency.

    Parameters
    ----------
    frf : ematk.FRF or tuple (f, coherence)
        FRF object with ``coherence`` (one line per response/reference pair,
        labelled ``"response/reference"``), or a pair: frequency [Hz] and
        coherence [-] of shape (n_f,) or (n_f, n_channels).
    labels : sequence of str, optional
        Labels of the channels (default from the DOF labels).
    threshold : float or None
        Draw a dotted horizontal line at this coherence [-] (not in ``lines``).
    f_range : (float, float), optional
        Frequency limits [Hz].
    title : str, optional
        Axes title.
    ax : Axes, optional
        Axes to draw into.

    Returns
    -------
    PlotResult
        ``lines[0][j]`` is channel j; its ydata equal the coherence values.
    """
    if hasattr(frf, "coherence") and hasattr(frf, "f"):
        if frf.coherence is None:
            raise DataError("this FRF has no coherence")
        f = np.asarray(frf.f, dtype=float)
        coh = np.asarray(frf.coherence, dtype=float).reshape(f.size, -1)
        auto = [f"{r}/{q}" for r in frf.response for q in frf.reference]
    else:
        try:
            f, coh = frf
        except (TypeError, ValueError) as exc:
            raise DataError("coherence input must be an FRF or a pair (f, coherence)") from exc
        f = np.asarray(f, dtype=float).reshape(-1)
        coh = np.asarray(coh, dtype=float).reshape(f.size, -1)
        auto = [f"channel {j + 1}" for j in range(coh.shape[1])]
    labels = list(labels) if labels is not None else auto
    if len(labels) != coh.shape[1]:
        raise DataError(f"{coh.shape[1]} coherence channels but {len(labels)} labels")
    fig, axs = _new_axes(1, ax, (7.0, 3.0))
    a = axs[0]
    lines = tuple(
        a.plot(f, coh[:, j], color=_COLORS[j % len(_COLORS)], linewidth=1.0, label=labels[j])[0]
        for j in range(coh.shape[1])
    )
    if threshold is not None:
        a.axhline(threshold, color="0.4", linestyle=":", linewidth=0.8)
    a.set_ylim(0.0, 1.05)
    _label_frequency_axes(a, "coherence [-]", f_range, title)
    legend = a.legend(loc="lower right", fontsize="small", ncol=max(1, min(4, len(lines) // 4)))
    return PlotResult(fig, axs, (lines,), {"legend": legend})


def plot_residuals(
    bands: Sequence[str],
    values: Any,
    labels: Sequence[str] | None = None,
    *,
    ylabel: str = "normalised residual [-]",
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Residual (or FRAC) per frequency band as grouped bars.

    Parameters
    ----------
    bands : sequence of str
        Band names, e.g. ``["20-500 Hz", "500-1500 Hz"]``.
    values : array_like, shape (n_bands,) or (n_bands, n_series)
        Value per band and series (e.g. initial and updated model) [-].
    labels : sequence of str, optional
        Series labels.
    ylabel : str
        Axis label.
    title : str, optional
        Axes title.
    ax : Axes, optional
        Axes to draw into.

    Returns
    -------
    PlotResult
        ``lines`` is empty; ``artists["bars"][s]`` is the BarContainer of
        series s, with bar heights equal to ``values[:, s]``.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    bands = [str(b) for b in bands]
    if v.shape[0] != len(bands):
        raise DataError(f"{len(bands)} bands but values has {v.shape[0]} rows")
    labels = list(labels) if labels is not None else [f"series {s + 1}" for s in range(v.shape[1])]
    fig, axs = _new_axes(1, ax, (6.0, 3.2))
    a = axs[0]
    width = 0.8 / v.shape[1]
    pos = np.arange(len(bands))
    bars = [
        a.bar(
            pos + (s - (v.shape[1] - 1) / 2) * width,
            v[:, s],
            width,
            color=_COLORS[s % len(_COLORS)],
            label=labels[s],
        )
        for s in range(v.shape[1])
    ]
    a.set_xticks(pos)
    a.set_xticklabels(bands, fontsize="small")
    a.set_ylabel(ylabel)
    a.grid(True, axis="y", alpha=0.3)
    if title:
        a.set_title(title)
    legend = a.legend(loc="best", fontsize="small")
    return PlotResult(fig, axs, ((),), {"bars": bars, "legend": legend})
