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


def test_console_main_quick_exit_flushes_output_runs_atexit_and_keeps_the_code(tmp_path):
    """console_main ends the process by os._exit: the whole JSON arrives, atexit handlers ran, codes 0 and 2."""
    path = Path(__file__).resolve().parents[1] / "measurements" / "beam_fig4_frf.uff"
    code = ("import atexit, sys; from ematk.cli import console_main; "
            "atexit.register(lambda: print('atexit ran', file=sys.stderr)); "
            "sys.argv = ['ematk'] + sys.argv[1:]; console_main(); print('not reached')")
    r = subprocess.run([sys.executable, "-c", code, "info", str(path), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)  # complete: the buffered stdout was flushed before os._exit
    assert any(d["number"] == 58 for d in doc["datasets"])
    assert "atexit ran" in r.stderr and "not reached" not in r.stdout
    bad = tmp_path / "broken.uff"
    bad.write_bytes(b"    -1\n    58\nonly a header line\n")
    r = subprocess.run([sys.executable, "-c", code, "info", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "broken.uff" in r.stderr and "atexit ran" in r.stderr


# --------------------------------------------------------------------------- issue 16 item 4: bounded options
MEAS = Path(__file__).resolve().parents[1] / "measurements"
FRF_FILE = str(MEAS / "beam_fig4_frf.uff")
TIME_FILE = str(MEAS / "beam_fig4_time.uff")


def _refused(capsys, argv, *needles):
    """The command exits 2 with one line on stderr naming the option, and writes nothing to stdout."""
    assert main(argv) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert "Traceback" not in cap.err and cap.err.count("\n") == 1, cap.err
    for n in needles:
        assert n in cap.err, cap.err


@pytest.mark.parametrize("argv, flag", [
    (["modes", "--n-modes", "1000000000000"], "--n-modes"),
    (["modes", "--n", "1000000000000"], "--n-modes"),  # the old flag, an alias
    (["modes", "--n-modes", "0"], "--n-modes"),
    (["modes", "--n-modes", "-3"], "--n-modes"),
    (["modes", "--model", "fe", "--n-elements", "100000"], "--n-elements"),
    (["modes", "--model", "fe", "--elements", "100000"], "--n-elements"),
    (["modes", "--model", "fe", "--elements", "0"], "--n-elements"),
    (["modes", "--fmax", "1e12"], "--fmax"),
    (["modes", "--fmax", "nan"], "--fmax"),
    (["modes", "--fmax", "0"], "--fmax"),
    (["modes", "--theta", "nan"], "--theta"),
    (["modes", "--kbar", "inf"], "--kbar"),
    (["modes", "--R", "nan"], "--R"),
    (["modes", "--gamma=-inf"], "--gamma"),
    (["modes", "--gamma2", "nan"], "--gamma2"),
    (["modes", "--x-supports", "nan", "0.8"], "--x-supports"),
])
def test_modes_bounds(capsys, argv, flag):
    _refused(capsys, argv, flag)


@pytest.mark.parametrize("argv, flag", [
    (["fit", FRF_FILE, "--method", "rfp", "--extra", "-5"], "--extra"),
    (["fit", FRF_FILE, "--extra", "1000000"], "--extra"),
    (["fit", FRF_FILE, "--n-modes", "0"], "--n-modes"),
    (["fit", FRF_FILE, "--modes", "1000000000"], "--n-modes"),  # the old flag, an alias
    (["fit", FRF_FILE, "--band", "nan", "1000"], "--band"),
    (["fit", FRF_FILE, "--band", "100", "inf"], "--band"),
    (["fit", FRF_FILE, "--band", "500", "100"], "--band"),
    (["fit", FRF_FILE, "--window-tau", "nan"], "--window-tau"),
    (["fit", FRF_FILE, "--df", "0"], "--df"),
    (["fit", FRF_FILE, "--f0", "nan"], "--f0"),
])
def test_fit_bounds(capsys, argv, flag):
    _refused(capsys, argv, flag)


@pytest.mark.parametrize("argv, flag", [
    (["--seed", "-1"], "--seed"),
    (["--seed", str(2**63)], "--seed"),
    (["--tau", "nan"], "--tau"),
    (["--f-max", "inf"], "--f-max"),
    (["--f-max", "-10"], "--f-max"),
])
def test_simulate_bounds(capsys, tmp_path, argv, flag):
    _refused(capsys, ["simulate", "--out", str(tmp_path / "d"), *argv], flag)
    assert not (tmp_path / "d").exists()  # checked before the output directory is made


@pytest.mark.parametrize("argv, flag", [
    (["--band", "nan", "1000"], "--band"),
    (["--band", "1000", "10"], "--band"),
    (["--update-band", "10", "inf"], "--update-band"),
    (["--window-tau", "nan"], "--window-tau"),
    (["--window-tau", "0"], "--window-tau"),
    (["--accelerometer-mass", "-1"], "--accelerometer-mass"),
    (["--accelerometer-mass", "nan"], "--accelerometer-mass"),
    (["--x-supports", "0.05", "nan"], "--x-supports"),
])
def test_report_bounds(capsys, tmp_path, argv, flag):
    _refused(capsys, ["report", FRF_FILE, "--out", str(tmp_path / "r"), *argv], flag)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("argv, flag", [
    (["--f-max", "nan"], "--f-max"),
    (["--f-max", "0"], "--f-max"),
    (["--pre-trigger", "-1"], "--pre-trigger"),
    (["--window", "exp:nan"], "--window"),
    (["--window", "exp:inf"], "--window"),
])
def test_frf_bounds(capsys, tmp_path, argv, flag):
    _refused(capsys, ["frf", TIME_FILE, "-o", str(tmp_path / "o.uff"), *argv], flag)
    assert not (tmp_path / "o.uff").exists()


def test_unparseable_numbers_are_one_line_usage_errors(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["modes", "--n-modes", "1e12"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--n-modes" in err and "invalid int value" in err


@pytest.mark.parametrize("command, new, old", [("modes", "--n-modes", "--n"), ("modes", "--n-elements", "--elements"),
                                               ("fit", "--n-modes", "--modes")])
def test_old_count_flags_are_documented_aliases(capsys, command, new, old):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"{new} N, {old} N" in text and f"{old} is an alias of {new}" in text


def test_old_and_new_count_flags_give_the_same_modes(capsys):
    outs = []
    for argv in (["--n-modes", "4", "--model", "fe", "--n-elements", "12"],
                 ["--n", "4", "--model", "fe", "--elements", "12"]):
        assert main(["modes", *argv, "--json"]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1] and len(outs[0]["modes"]) == 4 and outs[0]["n_elements"] == 12


_MEAS = Path(__file__).resolve().parents[1] / "measurements" / "beam_fig4_frf.uff"


@pytest.mark.parametrize("command", [["fit", "--method", "polymax"], ["update"], ["report", "--out", "OUT"]])
def test_input_size_limit_flag_on_every_reading_command(command, tmp_path, capsys):
    """Issue 16 item 3: the input-size limit has its override flag on fit, update and report too."""
    argv = [a if a != "OUT" else str(tmp_path / "rep") for a in command]
    code = main([argv[0], str(_MEAS), *argv[1:], "--max-input-size", "1K"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--max-input-size" in err[0] and "1024 bytes" in err[0]
    assert not (tmp_path / "rep").exists()


def test_lenient_flag_reads_a_file_with_a_wrong_unit_label(tmp_path, capsys):
    """Issue 15 item 6: --lenient on fit: a UFF whose ordinate label is not a unit (``g's``) fails by
    default naming the label, and is read from its specific data types with --lenient."""
    text = _MEAS.read_text(encoding="latin-1")
    bad = text.replace("        12    0    0    0 Accelerance          m/s^2               ",
                       "        12    0    0    0 Accelerance          g's                 ", 1)
    assert bad != text
    p = tmp_path / "label.uff"
    p.write_text(bad, encoding="latin-1")
    args = ["fit", str(p), "--method", "polymax", "--band", "20", "500", "--json"]
    assert main(args) == 2
    assert "g's" in capsys.readouterr().err
    assert main([*args, "--lenient"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["modes"]
    # the reader's warning reaches the user as one tidy note line, not a Python warning with file and line
    notes = [s for s in cap.err.splitlines() if s.startswith("note: ")]
    assert len(notes) == 1 and "g's" in notes[0] and "UserWarning" not in cap.err
