"""Modal plots: stabilisation diagram, mode shapes along the beam, complex-plane (Argand) view."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ...errors import DataError
from ._base import _COLORS, _DASHES, PlotResult, _get, _label_frequency_axes, _new_axes

__all__ = ["plot_stabilization", "plot_mode_shapes", "plot_complex_plane"]



def _stab_long_format(stab_data: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flatten stabilization data to (order, f_hz, status) per pole.

    status: 0 new/unstable, 1 stable in frequency, 2 stable in f and damping,
    3 stable in f, damping and vector (fully stable).
    """
    orders = _get(stab_data, "order", "orders", "model_order", "model_orders")
    f_hz = _get(stab_data, "f_hz", "f")
    if orders is None or f_hz is None:
        raise DataError("stabilization data needs 'order(s)' and 'f_hz' (per pole or per order)")
    status = _get(stab_data, "status", "stability")
    stable_f = _get(stab_data, "stable_f")
    if status is None and stable_f is not None:
        # ematk.modal StabilizationDiagram: boolean flags per pole
        sf = np.asarray(stable_f, dtype=bool)
        sd = np.asarray(_get(stab_data, "stable_damping"), dtype=bool) & sf
        sv = np.asarray(_get(stab_data, "stable_vector"), dtype=bool) & sd
        status = sf.astype(int) + sd.astype(int) + sv.astype(int)
    if isinstance(f_hz, np.ndarray) and f_hz.dtype != object and np.ndim(f_hz) == 1:
        o = np.asarray(orders, dtype=float).reshape(-1)
        fr = np.asarray(f_hz, dtype=float)
        if o.size != fr.size:
            raise DataError("per-pole stabilization data: 'order' and 'f_hz' lengths differ")
    else:
        # one list of poles per model order
        f_list = [np.asarray(x, dtype=float).reshape(-1) for x in f_hz]
        orders = np.asarray(orders, dtype=float).reshape(-1)
        if len(f_list) != orders.size:
            raise DataError("stabilization data: one frequency list per model order expected")
        o = np.concatenate([np.full(x.size, oo) for x, oo in zip(f_list, orders)]) if f_list else np.zeros(0)
        fr = np.concatenate(f_list) if f_list else np.zeros(0)
        if status is not None and not (
            isinstance(status, np.ndarray) and status.ndim == 1 and status.size == fr.size
        ):
            status = np.concatenate([np.asarray(s).reshape(-1) for s in status]) if len(status) else []
    if status is None:
        st = np.zeros(fr.size, dtype=int)
    else:
        st = _status_codes(np.asarray(status).reshape(-1))
        if st.size != fr.size:
            raise DataError("stabilization data: 'status' must have one entry per pole")
    return o, fr, st


def _status_codes(status: np.ndarray) -> np.ndarray:
    if status.dtype.kind in "iub":
        return status.astype(int)
    if status.dtype.kind == "f":
        return status.astype(int)
    table = {
        "o": 0,
        "new": 0,
        "unstable": 0,
        "u": 0,
        "f": 1,
        "frequency": 1,
        "d": 2,
        "damping": 2,
        "fd": 2,
        "v": 2,
        "s": 3,
        "stable": 3,
        "fdv": 3,
    }
    out = np.zeros(status.size, dtype=int)
    for i, s in enumerate(status.astype(str)):
        key = s.strip().lower()
        if key not in table:
            raise DataError(f"unknown stabilization status {s!r}")
        out[i] = table[key]
    return out


def plot_stabilization(
    stab_data: Any,
    *,
    frf: Any = None,
    selected_f_hz: Sequence[float] | None = None,
    f_range: tuple[float, float] | None = None,
    title: str | None = None,
    ax: Any = None,
) -> PlotResult:
    """Stabilization diagram: poles' frequencies against model order.

    Parameters
    ----------
    stab_data : mapping or object
        Either per pole (``order`` (n,), ``f_hz`` (n,), optional ``status``
        (n,)) or per model order (``orders`` (n_o,), ``f_hz`` a list of
        arrays, optional ``status`` a list of arrays).  ``status`` codes:
        0 / "o" new, 1 / "f" stable in frequency, 2 / "d" stable in f and
        damping, 3 / "s" fully stable (f, damping and vector).  An
        :class:`ematk.modal.lscf.StabilizationDiagram` (per-pole
        ``order``, ``f_hz`` and boolean ``stable_f``, ``stable_damping``,
        ``stable_vector``) is accepted as it is.
    frf : ematk.FRF, optional
        Draws the mean magnitude over channels (log, right axis) behind the
        poles, as usual for a stabilization chart.
    selected_f_hz : sequence of float, optional
        Frequencies [Hz] of the selected physical poles (vertical lines).
    f_range : (float, float), optional
        Frequency limits [Hz].
    title : str, optional
        Axes title.
    ax : Axes, optional
        Axes to draw into.

    Returns
    -------
    PlotResult
        ``lines[0]`` has one marker line per status class present, in the
        order new, f, f+d, stable; their (xdata, ydata) are (f_hz, order) of
        the poles of that class.  ``artists["magnitude"]`` is the FRF line.
    """
    o, fr, st = _stab_long_format(stab_data)
    fig, axs = _new_axes(1, ax, (7.0, 4.0))
    a = axs[0]
    styles = [
        (0, "new", {"marker": "o", "markerfacecolor": "none", "color": "0.6", "markersize": 3}),
        (1, "stable f", {"marker": "x", "color": "#ff7f0e", "markersize": 4}),
        (
            2,
            "stable f, damping",
            {"marker": "^", "markerfacecolor": "none", "color": "#2ca02c", "markersize": 4},
        ),
        (3, "stable", {"marker": "+", "color": "#d62728", "markersize": 6}),
    ]
    lines = []
    for code, label, fmt in styles:
        m = st == code
        if np.any(m):
            lines.append(a.plot(fr[m], o[m], linestyle="none", label=label, **fmt)[0])
    artists: dict[str, Any] = {}
    if frf is not None:
        a2 = a.twinx()
        mag = np.mean(np.abs(np.asarray(frf.data)).reshape(frf.data.shape[0], -1), axis=1)
        artists["magnitude"] = a2.plot(frf.f, mag, color="0.2", linewidth=0.8, alpha=0.6)[0]
        a2.set_yscale("log")
        a2.set_ylabel("mean |FRF|")
        artists["twin"] = a2
    if selected_f_hz is not None:
        artists["selected"] = [
            a.axvline(x, color="#d62728", linewidth=0.6, alpha=0.5)
            for x in np.asarray(selected_f_hz, dtype=float)
        ]
    _label_frequency_axes(a, "model order", f_range, title)
    if lines:
        artists["legend"] = a.legend(loc="upper left", fontsize="small")
    return PlotResult(fig, axs, (tuple(lines),), artists)


def _shape_arrays(
    x: Any, shapes: Any, layout: str | None, func: str, n_modes: int | None = None
) -> tuple[np.ndarray | None, list[str], list[np.ndarray]]:
    """Components of ``shapes`` as ``(n_modes, n_x)`` arrays (ematk's mode-shape layout).

    The sizes known here (``x``: the number of points; ``labels``: the number of modes) tell
    the old layout ``(n_x, n_modes)`` from the new one (:func:`ematk.modal.shape_layout.mode_rows`);
    when they do not (``x`` None and no labels, or ``n_modes == n_x``), the components are read
    as ``(n_modes, n_x)`` with a :class:`FutureWarning` unless ``layout`` is given.
    """
    from ...modal.shape_layout import mode_rows

    x = None if x is None else np.asarray(x, dtype=float).reshape(-1)
    if isinstance(shapes, Mapping):
        names = [str(k) for k in shapes]
        arrs = [np.asarray(v) for v in shapes.values()]
    else:
        names = ["W"]
        arrs = [np.asarray(shapes)]
    if not arrs:
        raise DataError(f"{func}: no shape component given")
    n_x = None if x is None else x.size
    out = [mode_rows(arr, f"shape component {name!r}", layout=layout, n_modes=n_modes, n_points=n_x, func=func)
           for name, arr in zip(names, arrs)]
    if len({a.shape for a in out}) != 1:
        raise DataError(f"{func}: all shape components need the same (n_modes, n_x), got "
                        f"{[a.shape for a in out]}")
    return x, names, out


def plot_mode_shapes(
    x: Any,
    shapes: Any,
    labels: Sequence[str] | None = None,
    *,
    part: str = "real",
    normalize: bool = False,
    x_unit: str = "m",
    title: str | None = None,
    ax: Any = None,
    layout: str | None = None,
) -> PlotResult:
    """Mode shapes along the beam, one axes per component (Fig. 8 style).

    Parameters
    ----------
    x : array_like, shape (n_x,)
        Positions along the beam [m] (or normalised, see ``x_unit``).
    shapes : mapping of str to array, or array
        Components, e.g. ``{"U": U, "W": W}``, each (n_modes, n_x), one row per mode
        (ematk's mode-shape layout, as returned by ``Modes.shapes(x)``), or (n_x,) for
        one mode; complex eigenfunction values [-]; a bare array is taken as "W".
    labels : sequence of str, optional
        Label of each mode (default ``"r = 1"``, ...).
    part : {"real", "imag", "abs"}
        Which part of the complex values is drawn.
    normalize : bool
        If True, each mode is first rotated by the phase of its largest
        entry over all components and scaled to unit peak magnitude (so that
        a nearly real mode is drawn with its shape, whatever its phase).
    x_unit : str
        Unit label of x ("m", or "-" for x/L).
    title : str, optional
        Title of the top axes.
    ax : sequence of Axes, optional
        One axes per component, in the order of ``shapes``.
    layout : {None, "modes_points", "points_modes"}
        Layout of the components: ``"modes_points"`` (n_modes, n_x), ``"points_modes"``
        (n_x, n_modes) (the layout before issue 12).  None: (n_modes, n_x); components
        that fit only (n_x, n_modes) given ``x`` (and ``labels``) are read that way with
        a :class:`DeprecationWarning`; square ones (n_modes = n_x) are read as
        (n_modes, n_x) with a :class:`FutureWarning` (never guessed).

    Returns
    -------
    PlotResult
        ``axes[c]`` is component c; ``lines[c][r]`` is mode r, its ydata the
        chosen part of the (optionally normalised) values.
    """
    if part not in ("real", "imag", "abs"):
        raise DataError(f"part must be 'real', 'imag' or 'abs', got {part!r}")
    x, names, arrs = _shape_arrays(x, shapes, layout, "plot_mode_shapes",
                                   None if labels is None else len(labels))
    n_modes = arrs[0].shape[0]
    if normalize:
        stacked = np.concatenate(arrs, axis=1)  # (n_modes, n_components * n_x)
        idx = np.argmax(np.abs(stacked), axis=1)
        peak = stacked[np.arange(n_modes), idx]
        scale = np.where(peak == 0, 1.0, peak)
        arrs = [a / scale[:, None] for a in arrs]
    labels = list(labels) if labels is not None else [f"r = {r + 1}" for r in range(n_modes)]
    if len(labels) != n_modes:
        raise DataError(f"{n_modes} modes but {len(labels)} labels")
    fn = {"real": np.real, "imag": np.imag, "abs": np.abs}[part]
    fig, axs = _new_axes(len(names), ax, (8.0, 2.4 * len(names) + 0.6))
    lines = []
    for c, (name, arr) in enumerate(zip(names, arrs)):
        a = axs[c]
        lines.append(
            tuple(
                a.plot(
                    x,
                    fn(arr[r]),
                    color=_COLORS[r % len(_COLORS)],
                    linestyle=_DASHES[(r // len(_COLORS)) % len(_DASHES)],
                    label=labels[r],
                )[0]
                for r in range(n_modes)
            )
        )
        a.axhline(0.0, color="0.5", linewidth=0.6, linestyle="--")
        a.set_ylabel(f"{part}({name}) [-]" if part != "real" else f"{name} [-]")
        a.grid(True, alpha=0.3)
    axs[-1].set_xlabel(f"x [{x_unit}]")
    if title:
        axs[0].set_title(title)
    legend = axs[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0.0)
    return PlotResult(fig, axs, tuple(lines), {"legend": legend})


def plot_complex_plane(
    shapes: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = None,
    ax: Any = None,
    layout: str | None = None,
) -> PlotResult:
    """Eigenfunction values in the complex plane, one axes per mode (Fig. 11).

    A normal (real) mode puts every point on one straight line through the
    origin; a complex mode spreads them over an ellipse.  Both axes of every
    mode use the same scale (``set_aspect("equal", "datalim")``), so the
    shape of the point cloud is not distorted by autoscaling.

    Parameters
    ----------
    shapes : mapping of str to array, or array
        Components, e.g. ``{"w": W, "u": U}``, each (n_modes, n_x), one row per mode
        (ematk's mode-shape layout), or (n_x,) for one mode; complex values [-] sampled
        along the beam; a bare array is "w".
    labels : sequence of str, optional
        Title of each mode's axes (default ``"r = 1"``, ...); their number is the
        number of modes, which tells the old layout (n_x, n_modes) from the new one.
    title : str, optional
        Figure title.
    ax : sequence of Axes, optional
        One axes per mode.
    layout : {None, "modes_points", "points_modes"}
        As for :func:`plot_mode_shapes`.  Without ``x`` only ``labels`` tell the two
        layouts apart: a 2-D component without ``labels`` and without ``layout`` is read
        as (n_modes, n_x) with a :class:`FutureWarning`.

    Returns
    -------
    PlotResult
        ``lines[r][c]`` is component c of mode r; its (xdata, ydata) are the
        real and imaginary parts of the values.
    """
    _, names, arrs = _shape_arrays(None, shapes, layout, "plot_complex_plane",
                                   None if labels is None else len(labels))
    n_modes = arrs[0].shape[0]
    labels = list(labels) if labels is not None else [f"r = {r + 1}" for r in range(n_modes)]
    if len(labels) != n_modes:
        raise DataError(f"{n_modes} modes but {len(labels)} labels")
    if ax is None:
        from matplotlib.figure import Figure

        ncol = min(3, n_modes)
        nrow = int(np.ceil(n_modes / ncol))
        fig = Figure(figsize=(3.2 * ncol, 3.0 * nrow + 0.4), layout="constrained")
        grid = fig.subplots(nrow, ncol, squeeze=False)
        axs = tuple(grid.ravel()[:n_modes])
        for extra in grid.ravel()[n_modes:]:
            extra.set_visible(False)
    else:
        fig, axs = _new_axes(n_modes, ax, (1, 1))
    marks = ("o", "+", "x", "s")
    lines = []
    for r in range(n_modes):
        a = axs[r]
        row = []
        for c, (name, arr) in enumerate(zip(names, arrs)):
            fmt = {
                "marker": marks[c % len(marks)],
                "linestyle": "none",
                "markersize": 4,
                "color": _COLORS[c % len(_COLORS)],
                "label": name,
            }
            if fmt["marker"] in "os":
                fmt["markerfacecolor"] = "none"
            row.append(a.plot(arr[r].real, arr[r].imag, **fmt)[0])
        lines.append(tuple(row))
        a.axhline(0.0, color="0.6", linewidth=0.5)
        a.axvline(0.0, color="0.6", linewidth=0.5)
        a.set_title(labels[r], fontsize="medium")
        a.set_xlabel("real")
        a.set_ylabel("imaginary")
        a.grid(True, alpha=0.3)
        # equal scales (limits adjusted, box kept): a nearly real mode is drawn
        # as a straight line and an ellipse keeps its true axis ratio (Fig. 11)
        a.set_aspect("equal", "datalim")
    if n_modes:
        axs[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    return PlotResult(fig, axs, tuple(lines))
