"""Plot functions: they draw exactly the data given, into given or new axes."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from ematk import FRF, DataError
from ematk.report import plots


def test_import_does_not_load_matplotlib():
    code = "import sys, ematk, ematk.report, ematk.report.plots; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("module", ["ematk.update", "ematk.commands.update"])
def test_update_import_loads_neither_lmfit_nor_matplotlib(module):
    """lmfit imports matplotlib (lmfit/model.py): ematk.update must import lmfit on first use only."""
    code = (f"import sys, {module}; "
            "print('matplotlib' in sys.modules, 'lmfit' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False False"


def test_frf_overlay_realimag_lines_equal_input(synthetic_frfs):
    test, model, _ = synthetic_frfs
    res = plots.plot_frf_overlay([test, model], ["test", "model"])
    assert len(res.axes) == 2 and len(res.lines[0]) == 2
    for line, frf in zip(res.lines[0], (test, model)):
        np.testing.assert_array_equal(line.get_xdata(), frf.f)
        np.testing.assert_array_equal(line.get_ydata(), frf.data[:, 0, 0].real)
    for line, frf in zip(res.lines[1], (test, model)):
        np.testing.assert_array_equal(line.get_ydata(), frf.data[:, 0, 0].imag)
    # test drawn with '+' markers (paper's key), model as a line
    assert res.lines[0][0].get_marker() == "+" and res.lines[0][0].get_linestyle() == "None"
    assert res.lines[0][1].get_linestyle() == "-"
    assert [t.get_text() for t in res.artists["legend"].get_texts()] == ["test", "model"]


def test_frf_overlay_magphase_and_kind_conversion(synthetic_frfs):
    test, model, _ = synthetic_frfs
    res = plots.plot_frf_overlay([model], style="magphase", kind="receptance")
    h = model.data[:, 0, 0] / -((2 * np.pi * model.f) ** 2)
    np.testing.assert_allclose(res.lines[0][0].get_ydata(), np.abs(h), rtol=1e-12)
    np.testing.assert_allclose(res.lines[1][0].get_ydata(), np.degrees(np.angle(h)), rtol=1e-12, atol=1e-9)
    assert res.axes[0].get_yscale() == "log"
    assert "receptance" in res.axes[0].get_ylabel()


def test_frf_overlay_into_given_axes_and_pairs():
    from matplotlib.figure import Figure

    fig = Figure()
    axs = fig.subplots(2, 1)
    f = np.linspace(1, 10, 10)
    h = np.exp(1j * f)
    res = plots.plot_frf_overlay([(f, h)], ["a"], ax=axs)
    assert res.figure is fig and res.axes[0] is axs[0]
    np.testing.assert_array_equal(res.lines[1][0].get_ydata(), h.imag)
    with pytest.raises(DataError):
        plots.plot_frf_overlay([(f, h)], ax=axs[0])  # needs two axes
    with pytest.raises(DataError):
        plots.plot_frf_overlay([(f, h[:-1])])


def test_frf_overlay_channel_selection():
    f = np.linspace(1, 10, 10)
    data = np.stack([np.ones(10) * (k + 1) for k in range(2)], axis=1)[:, :, None] * (1 + 1j)
    frf = FRF(f, data, ["3Z+", "4Z+"], ["1Z+"])
    with pytest.raises(DataError, match="channels"):
        plots.plot_frf_overlay([frf])
    res = plots.plot_frf_overlay([frf], response="4Z+", reference="1Z+")
    np.testing.assert_array_equal(res.lines[0][0].get_ydata(), np.full(10, 2.0))


def test_coherence_lines(synthetic_frfs):
    test, _, _ = synthetic_frfs
    res = plots.plot_coherence(test)
    (line,) = res.lines[0]
    np.testing.assert_array_equal(line.get_ydata(), test.coherence[:, 0, 0])
    assert line.get_label() == "3Z+/1Z+"
    with pytest.raises(DataError):
        plots.plot_coherence(FRF(test.f, test.data, ["3Z+"], ["1Z+"]))
    f = np.arange(5.0)
    c = np.linspace(0, 1, 10).reshape(5, 2)
    res = plots.plot_coherence((f, c), ["a", "b"])
    np.testing.assert_array_equal(res.lines[0][1].get_ydata(), c[:, 1])


def test_stabilization_classes():
    data = {
        "order": np.array([2, 4, 4, 6, 6, 6]),
        "f_hz": np.array([10.0, 10.1, 20.0, 10.1, 20.1, 33.0]),
        "status": np.array([0, 1, 0, 3, 2, 0]),
    }
    res = plots.plot_stabilization(data, selected_f_hz=[10.1])
    lines = res.lines[0]
    assert [ln.get_label() for ln in lines] == ["new", "stable f", "stable f, damping", "stable"]
    np.testing.assert_array_equal(lines[0].get_xdata(), [10.0, 20.0, 33.0])
    np.testing.assert_array_equal(lines[0].get_ydata(), [2, 4, 6])
    np.testing.assert_array_equal(lines[3].get_xdata(), [10.1])
    # per-order format with string status
    per_order = {"orders": [2, 4], "f_hz": [[10.0], [10.0, 20.0]], "status": [["o"], ["s", "f"]]}
    res = plots.plot_stabilization(per_order)
    assert [ln.get_label() for ln in res.lines[0]] == ["new", "stable f", "stable"]
    np.testing.assert_array_equal(res.lines[0][2].get_ydata(), [4])


def test_mode_shapes_and_normalisation():
    """Components (n_modes, n_x), one row per mode, as Modes.shapes(x) returns them."""
    x = np.linspace(0, 1, 21)
    W = np.stack([np.sin(np.pi * x), np.sin(2 * np.pi * x)]) * np.exp(1j * 0.7)  # (2 modes, 21 points)
    U = 0.2 * np.stack([np.cos(np.pi * x), np.cos(2 * np.pi * x)]) * np.exp(1j * 0.7)
    res = plots.plot_mode_shapes(x, {"U": U, "W": W}, part="imag")
    assert len(res.axes) == 2 and len(res.lines[1]) == 2
    np.testing.assert_array_equal(res.lines[1][0].get_ydata(), W[0].imag)
    np.testing.assert_array_equal(res.lines[1][1].get_ydata(), W[1].imag)
    res = plots.plot_mode_shapes(x, {"U": U, "W": W}, normalize=True)
    # rotated back to real, unit peak (each mode by its own largest entry)
    np.testing.assert_allclose(res.lines[1][0].get_ydata(), np.sin(np.pi * x), atol=1e-12)
    np.testing.assert_allclose(res.lines[0][1].get_ydata(), 0.2 * np.cos(2 * np.pi * x), atol=1e-12)
    with pytest.raises(DataError):
        plots.plot_mode_shapes(x[:-1], {"W": W})
    with pytest.raises(DataError):  # 3 labels for 2 modes
        plots.plot_mode_shapes(x, {"W": W}, ["a", "b", "c"])


def test_mode_shapes_of_a_beam_model_and_the_old_layout():
    """Fed straight from Modes.shapes(x); the old (n_x, n_modes) is read with a DeprecationWarning."""
    from ematk.beam import exact_modes, paper_setup

    sysm = paper_setup(34.0, 7.2, 0.05)
    x = np.linspace(0.0, sysm.beam.L, 31)
    sh = exact_modes(sysm, n_modes=4).shapes(x)
    res = plots.plot_mode_shapes(x, {"U": sh.u, "W": sh.w})
    assert len(res.lines[1]) == 4
    for r in range(4):
        np.testing.assert_array_equal(res.lines[1][r].get_ydata(), sh.w[r].real)
    with pytest.warns(DeprecationWarning, match="old layout"):
        old = plots.plot_mode_shapes(x, {"U": sh.u.T, "W": sh.w.T})
    np.testing.assert_array_equal(old.lines[1][2].get_ydata(), sh.w[2].real)
    # square (3 modes on 3 points): both layouts fit; read as rows, with a FutureWarning, never guessed
    x3 = x[[0, 15, 30]]
    w3 = exact_modes(sysm, n_modes=3).shapes(x3).w
    with pytest.warns(FutureWarning, match="modes_points"):
        sq = plots.plot_mode_shapes(x3, {"W": w3})
    np.testing.assert_array_equal(sq.lines[0][1].get_ydata(), w3[1].real)
    cols = plots.plot_mode_shapes(x3, {"W": w3}, layout="points_modes")
    np.testing.assert_array_equal(cols.lines[0][1].get_ydata(), w3[:, 1].real)


def test_complex_plane():
    n = 40
    w = np.exp(1j * 0.3) * np.linspace(-1, 1, n)  # a normal mode: a line
    u = 0.5 * np.exp(1j * np.linspace(0, 2 * np.pi, n))  # a complex one: a circle
    comps = {"w": np.stack([w, u]), "u": np.stack([u, w])}  # (2 modes, 40 points)
    res = plots.plot_complex_plane(comps, ["r = 4", "r = 5"])
    assert len(res.axes) == 2 and [len(r) for r in res.lines] == [2, 2]
    np.testing.assert_array_equal(res.lines[0][0].get_xdata(), w.real)
    np.testing.assert_array_equal(res.lines[0][0].get_ydata(), w.imag)
    np.testing.assert_array_equal(res.lines[1][1].get_ydata(), w.imag)
    assert res.axes[1].get_title() == "r = 5"
    # the labels give the number of modes: the old (n_x, n_modes) is told apart and read with a warning
    with pytest.warns(DeprecationWarning):
        old = plots.plot_complex_plane({k: v.T for k, v in comps.items()}, ["r = 4", "r = 5"])
    np.testing.assert_array_equal(old.lines[1][0].get_xdata(), u.real)
    # without labels nothing tells the layouts apart: rows, and a FutureWarning (or layout=)
    with pytest.warns(FutureWarning):
        plots.plot_complex_plane(comps)
    assert len(plots.plot_complex_plane(comps, layout="modes_points").axes) == 2


def test_sweep_and_reference():
    k = np.logspace(-3, 3, 30)
    v = np.stack([np.sqrt(k), 2 * np.sqrt(k)], axis=1)
    v[3, 1] = np.nan
    res = plots.plot_sweep(k, v, reference=v * 1.1, ylabel="f [Hz]")
    lines = res.lines[0]
    assert len(lines) == 4
    np.testing.assert_array_equal(lines[1].get_ydata(), v[:, 1])
    np.testing.assert_array_equal(lines[3].get_ydata(), 1.1 * v[:, 1])
    assert lines[2].get_linestyle() == "--" and res.axes[0].get_xscale() == "log"
    with pytest.raises(DataError):
        plots.plot_sweep(k, v[:-1])


def test_residual_bars():
    res = plots.plot_residuals(["a", "b", "c"], [[1.0, 0.5], [2.0, 0.4], [3.0, 0.1]], ["initial", "updated"])
    heights = [b.get_height() for b in res.artists["bars"][1]]
    assert heights == [0.5, 0.4, 0.1]


def test_figure_png_is_png(synthetic_frfs):
    test, model, _ = synthetic_frfs
    png = plots.figure_png(plots.plot_frf_overlay([test, model]).figure, dpi=50)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    import io

    from matplotlib.image import imread

    img = imread(io.BytesIO(png))
    assert img.shape[0] > 100 and img.shape[1] > 100


def test_frf_channels_grid():
    f = np.linspace(1, 10, 10)
    data = (np.arange(1, 4)[None, :, None] * (1 + 1j)) * np.ones((10, 3, 1))
    test = FRF(f, data, ["1Z+", "2Z+", "3X+"], ["1Z+"])
    model = test.replace(data=2 * data)
    res = plots.plot_frf_channels([test, model], ["test", "model"])
    assert len(res.axes) == 3 and [len(r) for r in res.lines] == [2, 2, 2]
    np.testing.assert_allclose(res.lines[2][1].get_ydata(), 2 * 3 * np.sqrt(2))
    assert res.axes[1].get_title() == "2Z+/1Z+" and res.axes[0].get_yscale() == "log"


def test_complex_plane_equal_aspect():
    # a nearly real mode (Im/Re = 1e-3): with independent autoscaling its thin
    # line would fill the axes like an ellipse; equal scales keep it a line
    x = np.linspace(0.0, 1.0, 50)
    w = np.sin(np.pi * x) * (1 + 1e-3j)
    res = plots.plot_complex_plane({"w": w}, ["r = 1"])
    a = res.axes[0]
    assert a.get_aspect() == 1.0 and a.get_adjustable() == "datalim"
    plots.figure_png(res.figure, dpi=res.figure.dpi)  # draws: "datalim" widens the limits, not the box
    (x0, x1), (y0, y1) = a.get_xlim(), a.get_ylim()
    bbox = a.get_window_extent()
    # data units per pixel are the same along both axes
    np.testing.assert_allclose((x1 - x0) / bbox.width, (y1 - y0) / bbox.height, rtol=1e-6)


def test_sweep_modes_beyond_colour_cycle_differ_in_style():
    k = np.logspace(-2, 2, 10)
    v = np.outer(np.sqrt(k), np.arange(1, 10))  # 9 modes, one more than the 8 colours
    res = plots.plot_sweep(k, v, reference=2 * v)
    lines = res.lines[0]
    first, ninth = lines[0], lines[8]
    assert first.get_color() == ninth.get_color()
    assert (first.get_linestyle(), ninth.get_linestyle()) == ("-", "-.")
    assert lines[9 + 8].get_linestyle() == "--"  # the reference keeps its own style


def test_plot_sweep_panels_groups_modes_as_the_paper():
    """Figs. 9/10 layout: one panel per mode group, each panel's lines carry exactly that
    group's columns, titled (a), (b), (c); bad groups are refused."""
    k = np.logspace(-2, 3, 30)
    v = np.outer(np.log10(k) + 3.0, np.arange(1, 10))
    res = plots.plot_sweep_panels(k, v, [(0, 1, 2), (3, 4, 5), (6, 7, 8)], markers=True, ylabel="delta_r [-]")
    assert len(res.axes) == 3 and len(res.lines) == 3
    assert [a.get_title() for a in res.axes] == ["(a)", "(b)", "(c)"]
    for g, lines in zip(((0, 1, 2), (3, 4, 5), (6, 7, 8)), res.lines):
        assert [ln.get_label() for ln in lines] == [f"r = {r + 1}" for r in g]
        for r, ln in zip(g, lines):
            np.testing.assert_array_equal(ln.get_ydata(), v[:, r])
    assert all(a.get_xscale() == "log" for a in res.axes)
    with pytest.raises(DataError):
        plots.plot_sweep_panels(k, v, [(0, 9)])
    with pytest.raises(DataError):
        plots.plot_sweep_panels(k, v, [(0,)], panel_titles=["a", "b"])


def test_plot_sweep_panels_splits_the_reference_by_group():
    """Fig. 6 layout: one mode per panel, each with its own dashed reference curve."""
    k = np.logspace(-3, 3, 12)
    v = np.outer(k, [1.0, 2.0, 3.0])
    res = plots.plot_sweep_panels(k, v, [(0,), (1,), (2,)], reference=0.9 * v, reference_label="rigid")
    for r, lines in enumerate(res.lines):
        assert len(lines) == 2  # the mode and its reference
        np.testing.assert_array_equal(lines[1].get_ydata(), 0.9 * v[:, r])
        assert lines[1].get_linestyle() == "--" and lines[1].get_label() == f"r = {r + 1} (rigid)"
    with pytest.raises(DataError):
        plots.plot_sweep_panels(k, v, [(0,)], reference=v[:, :2])
