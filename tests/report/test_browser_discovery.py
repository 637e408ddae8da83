"""The browser tests find Chromium, and under CI=true they fail instead of skipping without it."""

from __future__ import annotations

import os
import stat
import subprocess
from pathlib import Path

import pytest

from . import _browser

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def no_chromium(monkeypatch, tmp_path):
    monkeypatch.setattr(_browser, "CHROMIUM_CANDIDATES", (str(tmp_path / "none"),))
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("EMATK_CHROMIUM", raising=False)


def test_missing_chromium_fails_under_ci(no_chromium, monkeypatch):
    monkeypatch.setenv("CI", "true")
    assert _browser.find_chromium() is None
    with pytest.raises(pytest.fail.Exception, match="required under CI=true"):
        _browser.require_chromium()


@pytest.mark.parametrize("ci", [None, "", "false", "0"])
def test_missing_chromium_skips_outside_ci_and_says_how_to_get_it(no_chromium, monkeypatch, ci):
    if ci is None:
        monkeypatch.delenv("CI", raising=False)
    else:
        monkeypatch.setenv("CI", ci)
    with pytest.raises(pytest.skip.Exception, match="apt-get install chromium"):
        _browser.require_chromium()


def test_ematk_chromium_and_path_are_used(no_chromium, monkeypatch, tmp_path):
    fake = tmp_path / "chromium-browser"
    fake.write_text("#!/bin/sh\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    assert _browser.find_chromium() == str(fake)  # found on PATH
    other = tmp_path / "mychrome"
    other.write_text("#!/bin/sh\n")
    other.chmod(other.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("EMATK_CHROMIUM", str(other))
    assert _browser.require_chromium() == str(other)
    monkeypatch.setenv("EMATK_CHROMIUM", str(tmp_path / "missing"))
    assert _browser.find_chromium() is None  # an explicit, wrong path is not silently replaced


def test_run_script_says_how_to_get_chromium_when_it_cannot_install(tmp_path):
    """`./run`'s ensure_browser, with no browser and installing turned off: a clear message, exit 0."""
    script = (ROOT / "run").read_text()
    funcs = script[script.index("find_browser() {"):script.index('cmd="${1:-help}"')]
    env = {"PATH": f"{tmp_path}:/usr/bin:/bin", "EMATK_NO_BROWSER_INSTALL": "1", "HOME": str(tmp_path)}
    # hide any installed browser: a PATH whose chromium names resolve to nothing
    shim = tmp_path / "bin"
    shim.mkdir()
    for name in ("bash", "cat", "id"):
        target = subprocess.run(["bash", "-c", f"command -v {name}"], capture_output=True, text=True).stdout.strip()
        os.symlink(target, shim / name)
    env["PATH"] = str(shim)
    r = subprocess.run([str(shim / "bash"), "-c", funcs + "\nensure_browser; echo rc=$? EMATK_CHROMIUM=${EMATK_CHROMIUM:-}"],
                       capture_output=True, text=True, env=env, timeout=30)
    assert "rc=0 EMATK_CHROMIUM=" in r.stdout and r.stdout.strip().endswith("EMATK_CHROMIUM="), r.stdout
    assert "no headless Chromium found" in r.stderr and "apt-get install chromium" in r.stderr
    assert "EMATK_CHROMIUM" in r.stderr


def test_run_script_exports_the_browser_it_finds(tmp_path):
    script = (ROOT / "run").read_text()
    funcs = script[script.index("find_browser() {"):script.index('cmd="${1:-help}"')]
    fake = tmp_path / "chromium"
    fake.write_text("#!/bin/sh\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    env = {"PATH": f"{tmp_path}:/usr/bin:/bin", "EMATK_NO_BROWSER_INSTALL": "1"}
    r = subprocess.run(["bash", "-c", funcs + "\nensure_browser; echo $EMATK_CHROMIUM"],
                       capture_output=True, text=True, env=env, timeout=30)
    assert r.stdout.strip() == str(fake) and r.stderr == ""
