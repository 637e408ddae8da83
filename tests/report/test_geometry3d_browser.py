"""The 3-D mode-shape view of the test-side report, in headless Chromium (fails, never skips, under CI=true).

A probe script waits for the view, reads the canvas pixels back, switches the
mode with the selector, drags with pointer events and checks that the
picture changes each time (and between two animation frames).
"""

from __future__ import annotations

import json
import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from ematk.io import frf_to_records, write_uff
from ematk.modal import add_noise, frf_from_matrices
from ematk.report.test_report import run_test_report

from ._browser import require_chromium
from .test_test_report import SHARED, write_plate

_PROBE = r"""
<script>
(function () {
  function snap(cv) {
    var d = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data, ink = 0, h = 0;
    for (var i = 0; i < d.length; i += 4) {
      if (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240) ink++;
      h = (h * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) % 1000000007;
    }
    return {ink: ink, hash: h, frames: parseInt(cv.getAttribute('data-frames'), 10),
            mode: cv.getAttribute('data-mode'), yaw: cv.getAttribute('data-yaw')};
  }
  function report(out) {
    var pre = document.createElement('pre'); pre.id = 'ematk-3d-probe';
    pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
  }
  window.addEventListener('load', function () {
    var views = document.querySelectorAll('.modeview');
    if (!views.length) { report({views: 0}); return; }
    var root = views[0], cv = root.querySelector('canvas'), sel = root.querySelector('select');
    var out = {views: views.length, options: sel.options.length, pixels: cv.width * cv.height};
    setTimeout(function () {
      out.a = snap(cv);
      var tries = 0;
      (function later() {
        // the same mode, later in the cycle: wait (up to 60 x 50 ms) for animation frames past the first
        // snapshot; a fixed delay saw no new frame once on a loaded machine (frames 4 and 4)
        var now = snap(cv);
        if (now.frames <= out.a.frames + 1 && ++tries < 60) { setTimeout(later, 50); return; }
        out.b = now;
        root.querySelector('.mv-pause').click();             // freeze the phase for the comparisons
        setTimeout(function () {
          out.paused = snap(cv);
          sel.value = '1'; sel.dispatchEvent(new Event('change'));
          out.mode1 = snap(cv);
          var r = cv.getBoundingClientRect(), x = r.left + 100, y = r.top + 100;
          cv.dispatchEvent(new PointerEvent('pointerdown', {clientX: x, clientY: y, bubbles: true, pointerId: 1}));
          cv.dispatchEvent(new PointerEvent('pointermove', {clientX: x + 80, clientY: y + 30, bubbles: true, pointerId: 1}));
          cv.dispatchEvent(new PointerEvent('pointerup', {clientX: x + 80, clientY: y + 30, bubbles: true, pointerId: 1}));
          out.dragged = snap(cv);
          report(out);
        }, 300);
      })();
    }, 700);
  });
})();
</script>
"""


def _probe(html_path: Path, exe: str) -> dict:
    text = Path(html_path).read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "probe.html"
        page.write_text(text.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--disable-dev-shm-usage", f"--user-data-dir={Path(tmp) / 'profile'}",
               "--virtual-time-budget=8000", "--dump-dom", page.as_uri()]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=90)
    m = re.search(r'<pre id="ematk-3d-probe">(.*?)</pre>', proc.stdout, re.S)
    assert m, f"probe not found in Chromium output (rc={proc.returncode}): {proc.stderr[-2000:]}"
    raw = m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")
    return json.loads(raw)


def _check(out: dict, n_modes: int) -> None:
    assert out["views"] == 1 and out["options"] == n_modes
    a, b, p, m1, dr = out["a"], out["b"], out["paused"], out["mode1"], out["dragged"]
    # drawn: wireframe and points cover part of the canvas, neither nothing nor everything
    assert 0.002 * out["pixels"] < a["ink"] < 0.5 * out["pixels"]
    assert b["frames"] > a["frames"] >= 2  # animated
    assert b["hash"] != a["hash"]          # the shape moves between two frames
    assert a["mode"] == "0" and m1["mode"] == "1" and m1["hash"] != p["hash"]  # mode switching redraws
    assert float(dr["yaw"]) == pytest.approx(float(m1["yaw"]) + 0.8, abs=1e-3)  # 80 px drag = 0.8 rad
    assert dr["hash"] != m1["hash"] and dr["mode"] == "1"


def test_plate_view_draws_animates_switches_and_rotates(tmp_path):
    exe = require_chromium()
    write_plate(tmp_path / "plate.uff")
    run = run_test_report(tmp_path / "plate.uff", tmp_path / "out", refine=False)
    _check(_probe(run.files.html, exe), run.table.n_modes)


def test_real_testlab_geometry_view(tmp_path):
    """FRFs at four nodes of the Test.Lab geometry (../shared, read in place) drawn on its 36 nodes."""
    exe = require_chromium()
    nodes = [5, 6, 31, 32]
    rng = np.random.default_rng(5)
    n = len(nodes)
    M = np.diag(rng.uniform(1, 2, n))
    K = 1e6 * (np.eye(n) * 2.5 - 0.5) + np.diag(rng.uniform(0, 2e5, n))
    f = np.linspace(0, 400, 401)
    frf = frf_from_matrices(f, M, K, D=0.01 * K, reference_index=[0], kind="accelerance",
                            response=[f"{k}Z+" for k in nodes])
    p = tmp_path / "frf.uff"
    write_uff(p, frf_to_records(frf.replace(data=add_noise(frf.data, 0.005, seed=6))))
    run = run_test_report(p, tmp_path / "out", geometry=SHARED / "TestLab 161 164 18 15 82.uff", refine=False)
    _check(_probe(run.files.html, exe), run.table.n_modes)
