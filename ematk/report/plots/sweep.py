"""Parameter-sweep plots: frequencies and loss factors over a swept support parameter."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...errors import DataError
from ._base import _COLORS, PlotResult, _new_axes

__all__ = ["plot_sweep", "plot_sweep_panels"]


def plot_sweep(
    param: Any,
    values: Any,
    labels: Sequence[str] | None = None,
    *,
    reference: Any = None,
    reference_label: str = "reference",
    xlabel: str = "k̄ [-]",
    ylabel: str = "f [Hz]",
    logx: bool = True,
    logy: bool = False,
    markers: bool = False,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Modal quantities against a swept parameter (Figs. 6, 9, 10 maps).

    Parameters
    ----------
    param : array_like, shape (n_p,)
        Swept parameter values, e.g. non-dimensional stiffness kbar [-].
    values : array_like, shape (n_p,) or (n_p, n_modes)
        Tracked quantity per mode: f [Hz], eta / gamma [-], delta_r [-] ...
        NaN entries leave gaps.
    labels : sequence of str, optional
        Label of each mode (default ``"r = 1"``, ...).
    reference : array_like, shape of ``values``, optional
        A second formulation drawn dashed in the same colours (e.g. the
        rigid-body formulation against the elastic one, Fig. 6).
    reference_label : str
        Legend suffix of the reference curves.
    xlabel, ylabel : str
        Axis labels (with units).
    logx, logy : bool
        Logarithmic axes.
    markers : bool
        Draw with markers (Fig. 10 style) instead of lines.
    title : str, optional
        Axes title.
    ax : Axes, optional
        Axes to draw into.

    Returns
    -------
    PlotResult
        ``lines[0]`` are the modes' lines (values[:, r] as ydata), followed by
        the reference lines when given.
    """
    p = np.asarray(param, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if v.shape[0] != p.size:
        raise DataError(f"values must have n_p = {p.size} rows, got {v.shape}")
    n_modes = v.shape[1]
    labels = list(labels) if labels is not None else [f"r = {r + 1}" for r in range(n_modes)]
    if len(labels) != n_modes:
        raise DataError(f"{n_modes} modes but {len(labels)} labels")
    fig, axs = _new_axes(1, ax, (6.0, 4.0))
    a = axs[0]
    marks = ("s", "o", ".", "^", "v", "D", "x", "+", "*")
    lines = []
    for r in range(n_modes):
        fmt: dict[str, Any] = {"color": _COLORS[r % len(_COLORS)], "label": labels[r]}
        if not markers:  # beyond the colour cycle, modes differ by line style ("--" is the reference's)
            fmt["linestyle"] = ("-", "-.", ":")[(r // len(_COLORS)) % 3]
        if markers:
            fmt.update(
                marker=marks[r % len(marks)],
                linestyle="none",
                markersize=4,
                markerfacecolor="none" if marks[r % len(marks)] in "so" else None,
            )
        lines.append(a.plot(p, v[:, r], **fmt)[0])
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        if ref.ndim == 1:
            ref = ref[:, None]
        if ref.shape != v.shape:
            raise DataError(f"reference must have the shape of values {v.shape}, got {ref.shape}")
        for r in range(n_modes):
            lines.append(
                a.plot(
                    p,
                    ref[:, r],
                    color=_COLORS[r % len(_COLORS)],
                    linestyle="--",
                    label=f"{labels[r]} ({reference_label})",
                )[0]
            )
    if logx:
        a.set_xscale("log")
    if logy:
        a.set_yscale("log")
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    a.grid(True, which="both", alpha=0.3)
    if title:
        a.set_title(title)
    legend = a.legend(loc="best", fontsize="small")
    return PlotResult(fig, axs, (tuple(lines),), {"legend": legend})



def plot_sweep_panels(
    param: Any,
    values: Any,
    groups: Sequence[Sequence[int]],
    labels: Sequence[str] | None = None,
    *,
    panel_titles: Sequence[str] | None = None,
    title: str | None = None,
    ax: Any = None,
    **kwargs: Any,
) -> PlotResult:
    """Tracked modal quantities in one panel per group of modes (the paper's Figs. 9, 10).

    Parameters
    ----------
    param : array_like, shape (n_p,)
        Swept parameter values, e.g. kbar [-].
    values : array_like, shape (n_p, n_modes)
        Tracked quantity per mode (unit as ``ylabel``).
    groups : sequence of sequence of int
        Mode (column) indices of each panel, e.g. ``[(0, 1, 2), (3, 4, 5), (6, 7, 8)]``
        for (a) the rigid-body modes r = 1-3 and (b), (c) the elastic ones.
    labels : sequence of str, optional
        Label of every mode (default ``"r = 1"``, ...).
    panel_titles : sequence of str, optional
        One title per panel (default ``"(a)"``, ``"(b)"``, ...).
    title : str, optional
        Figure title.
    ax : sequence of Axes, optional
        ``len(groups)`` axes to draw into (default: a new figure, panels side by side).
    **kwargs
        Passed to :func:`plot_sweep` (``ylabel``, ``logx``, ``logy``, ``markers``,
        ``reference_label`` ...); a ``reference`` array of the shape of ``values``
        is split into the same groups.

    Returns
    -------
    PlotResult
        ``axes[i]`` is panel ``i``; ``lines[i]`` its modes' lines in group order.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 2:
        raise DataError(f"values must be (n_p, n_modes), got shape {v.shape}")
    n_modes = v.shape[1]
    groups = [list(g) for g in groups]
    if not groups or any(not g for g in groups):
        raise DataError("groups must be non-empty lists of mode indices")
    flat = [i for g in groups for i in g]
    if min(flat) < 0 or max(flat) >= n_modes:
        raise DataError(f"group indices must lie in 0..{n_modes - 1}, got {groups}")
    labels = list(labels) if labels is not None else [f"r = {r + 1}" for r in range(n_modes)]
    if len(labels) != n_modes:
        raise DataError(f"{n_modes} modes but {len(labels)} labels")
    titles = list(panel_titles) if panel_titles is not None else [f"({chr(97 + i)})" for i in range(len(groups))]
    if len(titles) != len(groups):
        raise DataError(f"{len(groups)} panels but {len(titles)} panel titles")
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(4.0 * len(groups), 3.6), layout="constrained")
        axs = tuple(fig.subplots(1, len(groups), squeeze=False)[0])
    else:
        axs = tuple(np.ravel(np.asarray(ax, dtype=object)))
        if len(axs) != len(groups):
            raise DataError(f"this plot needs {len(groups)} axes, got {len(axs)}")
        fig = axs[0].figure
    ref = kwargs.pop("reference", None)
    if ref is not None:
        ref = np.asarray(ref, dtype=float)
        if ref.shape != v.shape:
            raise DataError(f"reference must have the shape of values {v.shape}, got {ref.shape}")
    lines, legends = [], []
    for a, g, t in zip(axs, groups, titles):
        rg = None if ref is None else ref[:, g]
        res = plot_sweep(param, v[:, g], [labels[i] for i in g], reference=rg, title=t, ax=a, **kwargs)
        lines.append(res.lines[0])
        legends.append(res.artists["legend"])
    if title:
        fig.suptitle(title)
    return PlotResult(fig, axs, tuple(lines), {"legends": tuple(legends)})
