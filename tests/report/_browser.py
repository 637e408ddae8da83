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
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
HOW_TO_GET = ("install one from the system's packages (e.g. `sudo apt-get install chromium`; `./run test` "
              "does it when run as root) or set EMATK_CHROMIUM=/path/to/chromium")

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
    """Path of a headless-capable Chromium: ``$EMATK_CHROMIUM``, the usual paths, then PATH."""
    env = os.environ.get("EMATK_CHROMIUM")
    if env:
        return env if os.access(env, os.X_OK) and Path(env).is_file() else None
    for c in CHROMIUM_CANDIDATES:
        if Path(c).exists():
            return c
    for name in CHROMIUM_NAMES:
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def in_ci() -> bool:
    """True under a CI run (``CI`` set to anything but empty, 0, false or no)."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def require_chromium() -> str:
    """Chromium path; without one the test FAILS under CI (``CI=true``) and is skipped otherwise."""
    exe = find_chromium()
    if exe is None:
        if in_ci():
            pytest.fail(f"headless Chromium is required under CI=true: {HOW_TO_GET}")
        pytest.skip(f"no headless Chromium: {HOW_TO_GET}")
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
