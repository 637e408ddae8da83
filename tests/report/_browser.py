"""Open an HTML file in headless Chromium and report what the browser saw."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")

_PROBE = """
<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var out = {
    images: imgs.map(function (im) {
      return {loaded: im.complete && im.naturalWidth > 0, w: im.naturalWidth, h: im.naturalHeight};
    }),
    tables: Array.prototype.slice.call(document.querySelectorAll('table')).map(function (t) {
      return {name: t.getAttribute('data-table'), rows: t.rows.length};
    })
  };
  var pre = document.createElement('pre');
  pre.id = 'ematk-probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def find_chromium() -> str | None:
    for c in CHROMIUM_CANDIDATES:
        if Path(c).exists():
            return c
    return shutil.which("chromium")


def require_chromium() -> str:
    """Chromium path; fails in CI (env CI set) when missing, skips otherwise."""
    exe = find_chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("headless Chromium is required in CI (apt-get install chromium)")
        pytest.skip("chromium not installed")
    return exe


def probe_html(html_path: Path, exe: str, timeout: float = 60.0) -> dict:
    """Load a copy of ``html_path`` with a probe script; return images/tables seen."""
    text = Path(html_path).read_text(encoding="utf-8")
    assert "</body>" in text
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "probe.html"
        page.write_text(text.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
        profile = Path(tmp) / "profile"
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            f"--user-data-dir={profile}",
            "--virtual-time-budget=10000",
            "--dump-dom",
            page.as_uri(),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    m = re.search(r'<pre id="ematk-probe">(.*?)</pre>', proc.stdout, re.S)
    assert m, f"probe not found in Chromium output (rc={proc.returncode}): {proc.stderr[-2000:]}"
    raw = m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")
    return json.loads(raw)
