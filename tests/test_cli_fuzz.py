"""Fuzz of the command-line options (issue 16 item 6): every combination of hostile and ordinary values
gives one of two outcomes -- a clean result (exit 0/1) or a one-line ematk error (exit 2) -- never a
traceback, and the input file is never changed."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ematk.cli import main

MEAS = Path(__file__).resolve().parents[1] / "measurements" / "beam_fig4_frf.uff"

#: Numbers a user or a script might pass: special values, out-of-range values and ordinary ones.
HOSTILE = st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e12", "1e-300", "-0", "1e308", "abc", "", "0x10"])
ORDINARY_FLOAT = st.floats(0.01, 200.0).map(lambda v: f"{v:.6g}")
NUMBER = st.one_of(HOSTILE, ORDINARY_FLOAT)
SMALL_INT = st.one_of(st.sampled_from(["-5", "0", "1e3", "2.5", "99999999999999999999", "nan"]),
                      st.integers(1, 12).map(str))

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run(argv: list[str]) -> int:
    """Exit code of ``ematk ARGV`` (argparse usage errors leave main() as SystemExit(2), as for the console)."""
    try:
        return int(main(argv))
    except SystemExit as exc:
        return int(exc.code)


def _check_outcome(code: int, err: str) -> None:
    assert code in (0, 1, 2)
    assert "Traceback" not in err
    if code == 2:
        lines = [s for s in err.splitlines() if s.strip() and not s.startswith("note: ")]
        assert len(lines) == 1 and lines[0].startswith("ematk "), err


@SETTINGS
@given(kbar=NUMBER, R=NUMBER, theta=NUMBER, gamma=NUMBER, n_modes=SMALL_INT,
       model=st.sampled_from(["exact", "fe", "rigid"]), n_el=SMALL_INT)
def test_modes_options_fuzz(capsys, kbar, R, theta, gamma, n_modes, model, n_el):
    argv = ["modes", "--kbar", kbar, "--R", R, "--theta", theta, "--gamma", gamma, "--n-modes", n_modes,
            "--model", model, "--n-elements", n_el, "--json"]
    capsys.readouterr()  # the fixture spans all examples: start each one empty
    code = _run(argv)
    _check_outcome(code, capsys.readouterr().err)


@SETTINGS
@given(lo=NUMBER, hi=NUMBER, extra=SMALL_INT, tau=st.one_of(HOSTILE, st.just("0.2")),
       method=st.sampled_from(["rfp", "grfp", "polymax", "circle", "peak"]))
def test_fit_options_fuzz(capsys, lo, hi, extra, tau, method):
    before = _sha(MEAS)
    capsys.readouterr()
    argv = ["fit", str(MEAS), "--method", method, "--band", lo, hi, "--extra", extra, "--window-tau", tau,
            "--response", "3Z+", "--reference", "1Z+", "--json"]
    code = _run(argv)
    _check_outcome(code, capsys.readouterr().err)
    assert _sha(MEAS) == before


@pytest.mark.parametrize("argv", [
    ["update", str(MEAS), "--theta", "nan"], ["update", str(MEAS), "--band", "inf", "5"],
    ["update", str(MEAS), "--vary", "kbar,x9"], ["update", str(MEAS), "--x-supports", "-1", "0.5"],
    ["update", str(MEAS), "--objective", "nonsense"], ["simulate", "--seed", "-1"],
    ["simulate", "--seed", "1e40"], ["report", str(MEAS), "--out", str(MEAS)],
    ["frf", str(MEAS), "-o", str(MEAS)], ["info", str(MEAS), "--max-input-size", "-3"],
])
def test_hostile_single_options(capsys, argv):
    before = _sha(MEAS)
    code = _run(argv)
    _check_outcome(code, capsys.readouterr().err)
    assert code == 2
    assert _sha(MEAS) == before
