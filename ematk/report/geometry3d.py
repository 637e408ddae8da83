"""Mode shapes on the test geometry: an animated, rotatable 3-D view inside the HTML report.

:func:`nodal_shapes` turns a modal table's shapes at its DOFs (``"3Z+"``,
``"12X-"``: node, direction, sign) into one complex 3-vector per geometry node
(global axes, through each node's displacement coordinate system); nodes
without a measured DOF get zero and stay still.  :func:`mode_view` makes the
:class:`~ematk.report.html.Widget` block: a ``<canvas>`` drawn by a small
inline script (canvas 2D, no library, no network), a mode selector, an
amplitude slider and a pause button; drag with the mouse (or a finger) to
rotate, the wheel zooms, double-click resets the view.

The data are embedded once as JSON with base64 float32 arrays (coordinates,
shapes as interleaved real/imaginary parts, normalised per mode to a largest
nodal amplitude of 1 and rounded to 4 significant digits) and int32 line
indices.  The canvas carries ``data-frames`` (frames drawn),
``data-mode`` (index of the mode drawn), ``data-yaw``/``data-pitch`` (view
angles [rad]) so that a browser test can see that it draws.
"""

from __future__ import annotations

import base64
import itertools
import json
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..dof import DOF
from ..errors import DataError
from .html import Widget

__all__ = ["nodal_shapes", "mode_view", "plot_mode_shapes_3d", "encode_f32", "decode_f32"]

_COL = {"X": 0, "Y": 1, "Z": 2}
_ids = itertools.count(1)


def encode_f32(a: Any, digits: int = 4) -> str:
    """Base64 of ``a`` as little-endian float32, rounded to ``digits`` significant digits."""
    a = np.asarray(a, dtype=float).reshape(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        mag = np.where(a != 0, np.floor(np.log10(np.abs(a))), 0.0)
    scale = 10.0 ** (digits - 1 - mag)
    r = np.where(a != 0, np.round(a * scale) / scale, 0.0)
    return base64.b64encode(r.astype("<f4").tobytes()).decode("ascii")


def decode_f32(text: str) -> np.ndarray:
    """Inverse of :func:`encode_f32` (float64 array)."""
    return np.frombuffer(base64.b64decode(text), dtype="<f4").astype(float)


def nodal_shapes(geometry: Any, shapes: Any, dofs: Sequence[str]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Mode shapes as complex 3-vectors at the geometry's nodes (global axes).

    Parameters
    ----------
    geometry : ematk.io.Geometry
        Nodes, coordinates [m] and displacement coordinate systems.
    shapes : array_like of complex, shape (n_dof, n_modes)
        Shape values at ``dofs`` (a ModalTable's ``shapes``).
    dofs : sequence of str
        DOF label of each row; the sign flips the value (``3Z-`` measured
        along -Z), the direction picks the local axis, which the node's
        displacement coordinate system turns into global axes.  Rotational
        and scalar DOFs are not drawn.

    Returns
    -------
    vectors : ndarray of complex, shape (n_modes, n_nodes, 3)
        Global displacement of every node per mode [shape units]; zero at
        nodes without a measured translational DOF.
    measured : ndarray of bool, shape (n_nodes,)
        Nodes with at least one drawn DOF.
    notes : list of str
        DOFs that could not be drawn and why.
    """
    phi = np.asarray(shapes, dtype=complex)
    if phi.ndim == 1:
        phi = phi[:, None]
    if phi.shape[0] != len(dofs):
        raise DataError(f"{phi.shape[0]} shape rows for {len(dofs)} DOF labels")
    idx = geometry.index()
    out = np.zeros((phi.shape[1], geometry.n_nodes, 3), dtype=complex)
    measured = np.zeros(geometry.n_nodes, dtype=bool)
    no_node, other = [], []
    for r, label in enumerate(dofs):
        try:
            d = DOF.parse(label)
        except DataError:
            other.append(str(label))
            continue
        if d.direction not in _COL:
            other.append(str(d))
            continue
        if d.node not in idx:
            no_node.append(str(d))
            continue
        i = idx[d.node]
        axis = geometry.rotation[i][:, _COL[d.direction]]  # the local axis in global coordinates
        out[:, i, :] += d.sign * phi[r][:, None] * axis[None, :]
        measured[i] = True
    notes = []
    if no_node:
        notes.append(f"{len(no_node)} DOFs have no node in the geometry and are not drawn: "
                     + ", ".join(no_node[:6]) + (" ..." if len(no_node) > 6 else ""))
    if other:
        notes.append(f"{len(other)} rotational or scalar DOFs are not drawn: "
                     + ", ".join(other[:6]) + (" ..." if len(other) > 6 else ""))
    return out, measured, notes


def _normalised(vectors: np.ndarray) -> np.ndarray:
    """Each mode rotated so that its largest nodal component is real positive, scaled to a largest norm of 1."""
    v = np.array(vectors, dtype=complex)
    for m in range(v.shape[0]):
        flat = v[m].reshape(-1)
        k = int(np.argmax(np.abs(flat)))
        if flat[k] == 0:
            continue
        v[m] *= np.conj(flat[k]) / abs(flat[k])
        peak = float(np.max(np.linalg.norm(np.abs(v[m]), axis=1)))
        if peak > 0:
            v[m] /= peak
    return v


def mode_view(
    geometry: Any,
    vectors: Any,
    measured: Any,
    labels: Sequence[str],
    *,
    name: str = "mode-view",
    caption: str = "",
    width: int = 760,
    height: int = 480,
) -> Widget:
    """The animated, rotatable view of mode shapes on a geometry, as a report block.

    Parameters
    ----------
    geometry : ematk.io.Geometry
        Nodes (coordinates [m]) and wireframe lines.
    vectors : array_like of complex, shape (n_modes, n_nodes, 3)
        Nodal displacement vectors (:func:`nodal_shapes`).
    measured : array_like of bool, shape (n_nodes,)
        Nodes drawn as measured points.
    labels : sequence of str
        Text of each mode in the selector (e.g. ``"2: 243.1 Hz, eta 0.021"``).
    name : str
        Identifier (HTML ``data-widget``).
    caption : str
        Caption under the view.
    width, height : int
        Canvas size [px].

    Returns
    -------
    Widget
        HTML block (self-contained: inline script and data).
    """
    v = np.asarray(vectors, dtype=complex)
    if v.ndim != 3 or v.shape[1:] != (geometry.n_nodes, 3):
        raise DataError(f"vectors must be (n_modes, n_nodes={geometry.n_nodes}, 3), got {v.shape}")
    if len(labels) != v.shape[0]:
        raise DataError(f"{v.shape[0]} modes but {len(labels)} labels")
    v = _normalised(v)
    ri = np.stack([v.real, v.imag], axis=-1)  # (n_modes, n_nodes, 3, 2)
    xyz = np.asarray(geometry.xyz, float)
    payload = {
        "labels": [str(s) for s in labels],
        "n_nodes": int(geometry.n_nodes),
        "n_modes": int(v.shape[0]),
        "xyz": encode_f32(xyz, 6),
        "lines": base64.b64encode(geometry.line_index().astype("<i4").tobytes()).decode("ascii"),
        "shapes": encode_f32(ri),
        "measured": [int(i) for i in np.flatnonzero(np.asarray(measured, bool))],
    }
    uid = f"mv{next(_ids)}"
    # "<" only occurs inside JSON strings (labels): as \u003c it cannot end or open a script element
    data = json.dumps(payload, separators=(",", ":")).replace("<", "\\u003c")
    opts = "".join(f'<option value="{k}">{_esc(s)}</option>' for k, s in enumerate(labels))
    html = (
        f'<div class="modeview" id="{uid}" data-widget="{_esc(name)}">'
        f'<div class="mv-controls"><label>Mode <select class="mv-mode">{opts}</select></label> '
        '<label>Amplitude <input class="mv-amp" type="range" min="0" max="3" step="0.05" value="1"></label> '
        '<button type="button" class="mv-pause">Pause</button> '
        '<span class="mv-hint">drag to rotate, wheel to zoom, double-click to reset</span></div>'
        f'<canvas class="mv-canvas" width="{int(width)}" height="{int(height)}" data-frames="0" data-mode="0" '
        'tabindex="0" aria-label="animated mode shape"></canvas>'
        f'<script type="application/json" class="mv-data">{data}</script>'
        f"<script>{_JS}</script></div>"
    )
    text = "Animated mode shapes (open the HTML report): " + "; ".join(labels)
    return Widget(name=name, html=html, caption=caption, text=text)


def _esc(s: Any) -> str:
    import html as _html

    return _html.escape(str(s), quote=True)


# The viewer: canvas 2D, orthographic projection, yaw/pitch from pointer drags.  Runs once per widget
# (document.currentScript's parent).  u(t) = Re(phi e^{i w t}) with one period every 1.6 s.
_JS = r"""
(function () {
  var root = document.currentScript.parentNode;
  var cv = root.querySelector('.mv-canvas'), ctx = cv.getContext('2d');
  var D = JSON.parse(root.querySelector('.mv-data').textContent);
  function f32(s) { var b = atob(s), u = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i); return new Float32Array(u.buffer); }
  function i32(s) { var b = atob(s), u = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i); return new Int32Array(u.buffer); }
  var P = f32(D.xyz), S = f32(D.shapes), L = i32(D.lines), n = D.n_nodes;
  var meas = new Uint8Array(n); D.measured.forEach(function (k) { meas[k] = 1; });
  var c = [0, 0, 0], lo = [1e300, 1e300, 1e300], hi = [-1e300, -1e300, -1e300];
  for (var k = 0; k < n; k++) for (var j = 0; j < 3; j++) {
    lo[j] = Math.min(lo[j], P[3 * k + j]); hi[j] = Math.max(hi[j], P[3 * k + j]); }
  var size = 0; for (j = 0; j < 3; j++) { c[j] = 0.5 * (lo[j] + hi[j]); size = Math.max(size, hi[j] - lo[j]); }
  if (!(size > 0)) size = 1;
  var st = {yaw: -0.6, pitch: 0.5, zoom: 1, mode: 0, amp: 1, paused: false, t0: null, phase: 0};
  var sel = root.querySelector('.mv-mode'), amp = root.querySelector('.mv-amp');
  var btn = root.querySelector('.mv-pause');
  sel.addEventListener('change', function () { st.mode = parseInt(sel.value, 10) || 0; draw(); });
  amp.addEventListener('input', function () { st.amp = parseFloat(amp.value); draw(); });
  btn.addEventListener('click', function () { st.paused = !st.paused; btn.textContent = st.paused ? 'Play' : 'Pause'; });
  var drag = null;
  cv.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY];
    if (cv.setPointerCapture && e.pointerId !== undefined) { try { cv.setPointerCapture(e.pointerId); } catch (x) {} } });
  cv.addEventListener('pointermove', function (e) { if (!drag) return;
    st.yaw += 0.01 * (e.clientX - drag[0]); st.pitch += 0.01 * (e.clientY - drag[1]);
    st.pitch = Math.max(-1.57, Math.min(1.57, st.pitch)); drag = [e.clientX, e.clientY]; draw(); });
  function end() { drag = null; }
  cv.addEventListener('pointerup', end); cv.addEventListener('pointercancel', end);
  cv.addEventListener('wheel', function (e) { e.preventDefault();
    st.zoom *= Math.exp(-0.001 * e.deltaY); st.zoom = Math.max(0.2, Math.min(10, st.zoom)); draw(); }, {passive: false});
  cv.addEventListener('dblclick', function () { st.yaw = -0.6; st.pitch = 0.5; st.zoom = 1; draw(); });
  function project(x, y, z) {
    // Z up: yaw about Z, then pitch about the screen's horizontal axis
    var cy = Math.cos(st.yaw), sy = Math.sin(st.yaw), cp = Math.cos(st.pitch), sp = Math.sin(st.pitch);
    var X = cy * x - sy * y, Y = sy * x + cy * y;
    var Zs = cp * z - sp * Y, Yd = sp * z + cp * Y;
    var s = 0.8 * Math.min(cv.width, cv.height) / size * st.zoom;
    return [cv.width / 2 + s * X, cv.height / 2 - s * Zs, Yd];
  }
  function pos(k, cs, sn, a) {
    var o = ((st.mode * n + k) * 3) * 2, out = [0, 0, 0];
    for (var j = 0; j < 3; j++) out[j] = P[3 * k + j] - c[j] + a * (S[o + 2 * j] * cs - S[o + 2 * j + 1] * sn);
    return out;
  }
  function draw() {
    var w = cv.width, h = cv.height;
    ctx.fillStyle = '#ffffff'; ctx.fillRect(0, 0, w, h);
    var a = 0.12 * size * st.amp, cs = Math.cos(st.phase), sn = Math.sin(st.phase);
    var p0 = [], p1 = [];
    for (var k = 0; k < n; k++) {
      var q = [P[3 * k] - c[0], P[3 * k + 1] - c[1], P[3 * k + 2] - c[2]];
      p0.push(project(q[0], q[1], q[2])); var r = pos(k, cs, sn, a); p1.push(project(r[0], r[1], r[2]));
    }
    ctx.lineWidth = 1; ctx.strokeStyle = '#c8c8c8'; ctx.beginPath();
    for (var i = 0; i < L.length; i += 2) { ctx.moveTo(p0[L[i]][0], p0[L[i]][1]); ctx.lineTo(p0[L[i + 1]][0], p0[L[i + 1]][1]); }
    ctx.stroke();
    ctx.lineWidth = 2; ctx.strokeStyle = '#1f3b57'; ctx.beginPath();
    for (i = 0; i < L.length; i += 2) { ctx.moveTo(p1[L[i]][0], p1[L[i]][1]); ctx.lineTo(p1[L[i + 1]][0], p1[L[i + 1]][1]); }
    ctx.stroke();
    var rad = L.length ? 2.5 : 4;
    for (k = 0; k < n; k++) {
      ctx.fillStyle = meas[k] ? '#d62728' : '#9a9a9a';
      ctx.beginPath(); ctx.arc(p1[k][0], p1[k][1], meas[k] ? rad : rad * 0.7, 0, 6.2832); ctx.fill();
    }
    // axes triad, lower left
    var ax = [[1, 0, 0, 'X', '#d62728'], [0, 1, 0, 'Y', '#2ca02c'], [0, 0, 1, 'Z', '#1f77b4']];
    var o = project(0, 0, 0);
    ax.forEach(function (v) {
      var e = project(v[0] * size * 0.12 / st.zoom, v[1] * size * 0.12 / st.zoom, v[2] * size * 0.12 / st.zoom);
      var dx = e[0] - o[0], dy = e[1] - o[1];
      ctx.strokeStyle = v[4]; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(40, h - 40);
      ctx.lineTo(40 + dx, h - 40 + dy); ctx.stroke(); ctx.fillStyle = v[4]; ctx.font = '12px sans-serif';
      ctx.fillText(v[3], 42 + dx, h - 42 + dy);
    });
    ctx.fillStyle = '#222'; ctx.font = '14px sans-serif'; ctx.fillText(D.labels[st.mode] || '', 10, 20);
    cv.setAttribute('data-frames', String(parseInt(cv.getAttribute('data-frames'), 10) + 1));
    cv.setAttribute('data-mode', String(st.mode));
    cv.setAttribute('data-yaw', st.yaw.toFixed(4)); cv.setAttribute('data-pitch', st.pitch.toFixed(4));
  }
  function tick(ts) {
    if (st.t0 === null) st.t0 = ts;
    if (!st.paused) { st.phase = 2 * Math.PI * ((ts - st.t0) / 1600 % 1); draw(); }
    schedule();
  }
  function schedule() {
    if (window.requestAnimationFrame && !document.hidden) window.requestAnimationFrame(tick);
    else setTimeout(function () { tick(window.performance ? performance.now() : Date.now()); }, 100);
  }
  draw(); schedule();
})();
"""


def plot_mode_shapes_3d(geometry: Any, vectors: Any, measured: Any, labels: Sequence[str], *,
                        max_modes: int = 6, scale: float = 0.12):
    """Static 3-D wireframes of the first modes (for the PDF): undeformed grey, deformed blue.

    Parameters
    ----------
    geometry : ematk.io.Geometry
        Nodes [m] and lines.
    vectors : array_like of complex, shape (n_modes, n_nodes, 3)
        Nodal vectors (:func:`nodal_shapes`); each mode is drawn at its
        largest real deflection, ``scale`` times the model size.
    measured : array_like of bool, shape (n_nodes,)
        Measured nodes (red points).
    labels : sequence of str
        Title of each mode.
    max_modes : int
        At most this many modes (the first ones).
    scale : float
        Largest deflection as a fraction of the model size [-].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    v = _normalised(np.asarray(vectors, dtype=complex)).real
    n = min(v.shape[0], int(max_modes))
    ncol = min(3, max(n, 1))
    nrow = -(-max(n, 1) // ncol)
    fig = Figure(figsize=(3.3 * ncol, 3.0 * nrow + 0.3))
    xyz = np.asarray(geometry.xyz, float)
    size = float(np.max(np.ptp(xyz, axis=0))) or 1.0
    li = geometry.line_index()
    meas = np.asarray(measured, bool)
    for m in range(n):
        ax = fig.add_subplot(nrow, ncol, m + 1, projection="3d")
        p1 = xyz + scale * size * v[m]
        for a, b in li:
            ax.plot(*xyz[[a, b]].T, color="0.8", linewidth=0.6)
            ax.plot(*p1[[a, b]].T, color="#1f3b57", linewidth=1.0)
        ax.scatter(*p1[meas].T, color="#d62728", s=4)
        ax.scatter(*p1[~meas].T, color="0.6", s=3)
        ax.set_title(labels[m], fontsize="small")
        ax.set_axis_off()
        try:
            ax.set_box_aspect(np.maximum(np.ptp(np.vstack([xyz, p1]), axis=0), 0.05 * size))
        except (TypeError, ValueError):
            pass
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.95, wspace=0.0, hspace=0.1)
    return fig
