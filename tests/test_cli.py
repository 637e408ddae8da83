"""CLI plumbing: every subcommand exists and has --help; errors are one line, exit 2, no traceback."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ematk.cli import COMMANDS, _available, main


def test_every_command_is_built():
    assert sorted(_available()) == sorted(COMMANDS)


def test_top_level_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_subcommand_has_help(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: ematk " + name in out


@pytest.mark.parametrize("name", ["info", "fit", "update", "report", "modes", "frf", "simulate"])
def test_reporting_subcommands_offer_json(name, capsys):
    with pytest.raises(SystemExit):
        main([name, "--help"])
    assert "--json" in capsys.readouterr().out


def test_bare_command_prints_usage_and_exits_2(capsys):
    assert main([]) == 2
    assert "usage: ematk" in capsys.readouterr().err


def test_broken_pipe_is_not_a_traceback(monkeypatch, capfd):
    """`ematk ... --json | head`: the reader closing the pipe ends the command quietly."""
    import ematk.commands.info as info

    def closed_pipe(args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(info, "run", closed_pipe)
    assert main(["info", "whatever.uff"]) == 0
    assert "Traceback" not in capfd.readouterr().err


def test_unknown_command_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code == 2


def test_bad_file_gives_one_line_error_and_exit_2(tmp_path):
    bad = tmp_path / "broken.uff"
    bad.write_bytes(b"    -1\n    58\nonly a header line\n")
    r = subprocess.run([sys.executable, "-m", "ematk.cli", "info", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "broken.uff" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_info_json_on_a_real_file():
    path = Path(__file__).resolve().parents[1] / "measurements" / "beam_fig4_frf.uff"
    r = subprocess.run([sys.executable, "-m", "ematk.cli", "info", str(path), "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    frfs = [d for d in doc["datasets"] if d["number"] == 58 and d["function"] == "frf"]
    assert frfs and all(d["reference"] == "1Z+" and d["x_unit"] == "Hz" for d in frfs)


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "ematk.cli", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("ematk ")
