"""Plot functions of ematk (matplotlib, imported lazily).

Every function follows the style of python-control's ``ctrlplot``: it takes
an optional ``ax=`` (one :class:`matplotlib.axes.Axes` or a sequence of them,
as many as the plot needs), draws into it, and returns a small
:class:`PlotResult` holding the figure, the axes and the drawn lines, so that
callers (and tests) can restyle or check the data.

Without ``ax`` a new :class:`matplotlib.figure.Figure` is created directly
(no ``pyplot``, no global state, no GUI backend): the figure can be saved
with :func:`figure_png` or shown in a notebook by evaluating
``result.figure``.

The functions accept the shared contracts (:class:`ematk.FRF`) and plain
numpy arrays, so they do not depend on the modal or beam packages.

Examples
--------
>>> import numpy as np
>>> from ematk.report.plots import plot_frf_overlay
>>> f = np.linspace(1.0, 100.0, 50)
>>> H = 1.0 / (1e4 * (1 + 0.05j) - (2 * np.pi * f) ** 2)
>>> res = plot_frf_overlay([(f, H)], ["model"], style="magphase")
>>> len(res.axes), len(res.lines[0])
(2, 1)
"""

from __future__ import annotations

import io as _io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = [
    "PlotResult",
    "figure_png",
    "frf_trace",
    "plot_frf_overlay",
    "plot_coherence",
    "plot_frf_channels",
    "plot_stabilization",
    "plot_mode_shapes",
    "plot_complex_plane",
    "plot_sweep",
    "plot_residuals",
]

#: Line styles cycled over traces: test data first (markers, as the paper's
#: "+" for the experiment), models as lines.
_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
_DASHES = ("-", "--", "-.", ":")


@dataclass
class PlotResult:
    """What a plot function drew.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure holding the axes.
    axes : tuple of matplotlib.axes.Axes
        The axes drawn into, in a fixed order documented by each function.
    lines : tuple of tuple of matplotlib.lines.Line2D
        ``lines[i]`` are the lines drawn in ``axes[i]``, in trace order.
    artists : dict
        Other artists by name (e.g. ``"colorbar"``, ``"legend"``).
    """

    figure: Any
    axes: tuple
    lines: tuple
    artists: dict = field(default_factory=dict)


def _new_axes(n: int, ax: Any, figsize: tuple[float, float], sharex: bool = True) -> tuple:
    """Return (figure, axes tuple of length n), creating a Figure if ax is None."""
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, layout="constrained")
        axs = fig.subplots(n, 1, sharex=sharex, squeeze=False)[:, 0]
        return fig, tuple(axs)
    if hasattr(ax, "plot"):
        axs = (ax,)
    else:
        axs = tuple(np.ravel(np.asarray(ax, dtype=object)))
    if len(axs) != n:
        raise DataError(f"this plot needs {n} axes, got {len(axs)}")
    return axs[0].figure, axs


def figure_png(figure: Any, dpi: int = 100) -> bytes:
    """Render a matplotlib figure to PNG bytes (no file is written).

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        Figure to render (rendered with the Agg canvas).
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    bytes
        The PNG file content (starts with ``b"\\x89PNG"``).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if figure.canvas is None or not isinstance(figure.canvas, FigureCanvasAgg):
        FigureCanvasAgg(figure)
    buf = _io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


# ---------------------------------------------------------------------- FRFs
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


def _label_frequency_axes(a: Any, ylabel: str, f_range: tuple[float, float] | None, title: str | None) -> None:
    """Label, grid and limit a single axes with frequency on x.

    Parameters
    ----------
    a : Axes
        Axes to finish.
    ylabel : str
        Label of the y axis.
    f_range : (float, float) or None
        Frequency limits [Hz]; ``None`` keeps the automatic limits.
    title : str or None
        Axes title; empty or ``None`` sets none.
    """
    a.set_xlabel("frequency f [Hz]")
    a.set_ylabel(ylabel)
    a.grid(True, alpha=0.3)
    if f_range is not None:
        a.set_xlim(*f_range)
    if title:
        a.set_title(title)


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


# ------------------------------------------------------------ stabilization
def _get(obj: Any, *names: str) -> Any:
    for name in names:
        if isinstance(obj, Mapping) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return None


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


# ------------------------------------------------------------- mode shapes
def _shape_arrays(x: Any, shapes: Any) -> tuple[np.ndarray, list[str], list[np.ndarray]]:
    x = np.asarray(x, dtype=float).reshape(-1)
    if isinstance(shapes, Mapping):
        names = [str(k) for k in shapes]
        arrs = [np.asarray(v) for v in shapes.values()]
    else:
        names = ["W"]
        arrs = [np.asarray(shapes)]
    out = []
    for name, arr in zip(names, arrs):
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[0] != x.size:
            raise DataError(
                f"shape component {name!r} must be (n_x={x.size},) or (n_x, n_modes), got {arr.shape}"
            )
        out.append(arr.astype(complex))
    n_modes = {a.shape[1] for a in out}
    if len(n_modes) != 1:
        raise DataError("all shape components need the same number of modes")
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
) -> PlotResult:
    """Mode shapes along the beam, one axes per component (Fig. 8 style).

    Parameters
    ----------
    x : array_like, shape (n_x,)
        Positions along the beam [m] (or normalised, see ``x_unit``).
    shapes : mapping of str to array, or array
        Components, e.g. ``{"U": U, "W": W}``, each (n_x,) or (n_x, n_modes),
        complex eigenfunction values [-]; a bare array is taken as "W".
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

    Returns
    -------
    PlotResult
        ``axes[c]`` is component c; ``lines[c][r]`` is mode r, its ydata the
        chosen part of the (optionally normalised) values.
    """
    if part not in ("real", "imag", "abs"):
        raise DataError(f"part must be 'real', 'imag' or 'abs', got {part!r}")
    x, names, arrs = _shape_arrays(x, shapes)
    n_modes = arrs[0].shape[1]
    if normalize:
        stacked = np.concatenate(arrs, axis=0)
        idx = np.argmax(np.abs(stacked), axis=0)
        peak = stacked[idx, np.arange(n_modes)]
        scale = np.where(peak == 0, 1.0, peak)
        arrs = [a / scale[None, :] for a in arrs]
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
                    fn(arr[:, r]),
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
) -> PlotResult:
    """Eigenfunction values in the complex plane, one axes per mode (Fig. 11).

    A normal (real) mode puts every point on one straight line through the
    origin; a complex mode spreads them over an ellipse.  Both axes of every
    mode use the same scale (``set_aspect("equal", "datalim")``), so the
    shape of the point cloud is not distorted by autoscaling.

    Parameters
    ----------
    shapes : mapping of str to array, or array
        Components, e.g. ``{"w": W, "u": U}``, each (n_x,) or (n_x, n_modes)
        complex values [-] sampled along the beam; a bare array is "w".
    labels : sequence of str, optional
        Title of each mode's axes (default ``"r = 1"``, ...).
    title : str, optional
        Figure title.
    ax : sequence of Axes, optional
        One axes per mode.

    Returns
    -------
    PlotResult
        ``lines[r][c]`` is component c of mode r; its (xdata, ydata) are the
        real and imaginary parts of the values.
    """
    if isinstance(shapes, Mapping):
        first = np.asarray(next(iter(shapes.values())))
    else:
        first = np.asarray(shapes)
    n_x = first.shape[0]
    _, names, arrs = _shape_arrays(np.zeros(n_x), shapes)
    n_modes = arrs[0].shape[1]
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
            row.append(a.plot(arr[:, r].real, arr[:, r].imag, **fmt)[0])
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


# ------------------------------------------------------------------ sweeps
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
