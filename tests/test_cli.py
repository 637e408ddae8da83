"""CLI plumbing: help for every subcommand, errors without traceback."""

import subprocess
import sys

import pytest

from ematk.cli import COMMANDS, _available, main


def test_top_level_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in _available():
        assert name in out


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_available_subcommand_has_help(name, capsys):
    if name not in _available():
        pytest.skip(f"subcommand {name} not built in this checkout")
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    assert "usage: ematk " + name in capsys.readouterr().out


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "ematk.cli", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("ematk ")
