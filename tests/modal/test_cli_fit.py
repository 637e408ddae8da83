"""``ematk fit``: human table, JSON contract, errors; measured and synthetic files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import rel_err, separated

from ematk.cli import main
from ematk.modal import synthetic_frf

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "pyuff"
MEAS = [DATA / f"meas_point_{i}.txt" for i in (1, 2, 3)]


def run_json(capsys, *argv):
    code = main(["fit", *map(str, argv), "--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out)


@pytest.fixture
def uff_file(tmp_path):
    from ematk.io import write_frf

    truth = separated()
    frf = synthetic_frf(np.linspace(50.0, 400.0, 701), truth, kind="accelerance", noise=0.01, seed=7)
    path = tmp_path / "synthetic.uff"
    write_frf(path, frf)
    return path, truth


def _fit_args(path, method: str) -> list:
    """``ematk fit`` arguments for three modes (rfp: one FRF, 2Z+/1Z+)."""
    args = [path, "--method", method, "--modes", "3"]
    if method == "rfp":
        args += ["--response", "2Z+", "--reference", "1Z+"]
    return args


@pytest.mark.parametrize("method", ["rfp", "grfp", "circle", "polymax"])
def test_json_on_synthetic_uff(capsys, uff_file, method):
    path, truth = uff_file
    args = _fit_args(path, method)
    out = run_json(capsys, *args)
    assert out["method"] == method
    modes = out["modes"]
    assert len(modes) == 3
    assert set(modes[0]) >= {"f_hz", "eta", "zeta", "f_std", "eta_std", "mpc"}
    f = np.array([m["f_hz"] for m in modes])
    eta = np.array([m["eta"] for m in modes])
    assert rel_err(np.sort(f), truth.f_hz).max() < 5e-4
    assert rel_err(eta[np.argsort(f)], truth.eta).max() < 0.03
    assert all(m["f_std"] is None or m["f_std"] > 0 for m in modes)


@pytest.mark.parametrize("method", ["rfp", "grfp"])
def test_no_refine_flag_keeps_linear_rfp(capsys, uff_file, method):
    """Default: ML pole update (JSON "refined": true); --no-refine: the linear RFP poles."""
    from ematk.io import read_frf
    from ematk.modal import global_rfp, rfp

    path, truth = uff_file
    args = _fit_args(path, method)
    ml = run_json(capsys, *args)
    lin = run_json(capsys, *args, "--no-refine")
    assert ml["refined"] is True and lin["refined"] is False
    # the same numbers as the library calls
    frf = read_frf(path)
    if method == "rfp":
        ref = rfp(frf, n_modes=3, response="2Z+", reference="1Z+", refine=False)
    else:
        ref = global_rfp(frf, n_modes=3, refine=False)
    f_lin = np.sort([m["f_hz"] for m in lin["modes"]])
    np.testing.assert_allclose(f_lin, np.sort(ref.f_hz), rtol=1e-12)
    f_ml = np.sort([m["f_hz"] for m in ml["modes"]])
    assert not np.allclose(f_ml, f_lin, rtol=1e-9)
    assert rel_err(f_ml, truth.f_hz).max() < 5e-4
    assert main(["fit", str(path), *map(str, args[1:]), "--no-refine"]) == 0
    assert "poles: linear RFP" in capsys.readouterr().out


def test_human_table_and_band(capsys, uff_file):
    path, _ = uff_file
    assert main(["fit", str(path), "--method", "grfp", "--band", "150", "400"]) == 0
    out = capsys.readouterr().out
    assert "f [Hz]" in out and "eta" in out and "MPC" in out
    rows = [line.split() for line in out.splitlines() if line.split() and line.split()[0].isdigit()]
    f = np.array([float(r[1]) for r in rows])
    assert f.size == 2 and rel_err(f, [180.0, 300.0]).max() < 2e-4


@pytest.mark.skipif(not MEAS[0].exists(), reason="shared pyuff data not present")
def test_measured_text_files_agree(capsys):
    """Roving-hammer accelerances: each FRF alone and all three together agree."""
    per_file = []
    for path in MEAS:
        out = run_json(capsys, path, "--df", "1", "--band", "20", "1000", "--modes", "6")
        per_file.append(np.array(sorted(m["f_hz"] for m in out["modes"])))
    # modes seen by every file (meas_point_3 is near a node of the 142 Hz mode)
    common = [f for f in per_file[0] if all(np.min(np.abs(p - f)) < 0.5 for p in per_file[1:])]
    assert len(common) >= 4
    for f in common:
        found = [p[np.argmin(np.abs(p - f))] for p in per_file]
        assert np.ptp(found) / f < 2e-4  # within 0.02 % across the three FRFs


def test_errors_exit_2(capsys, tmp_path, uff_file):
    assert main(["fit", str(tmp_path / "missing.uff")]) == 2
    assert "no such file" in capsys.readouterr().err
    path, _ = uff_file
    assert main(["fit", str(path), "--method", "rfp", "--band", "1000", "2000"]) == 2
    assert "error" in capsys.readouterr().err


def test_fit_error_names_the_file(capsys, recwarn):
    """Circle fit on 1 Hz lines with eta ~ 0.001: FitError, reported with the file name."""
    path = MEAS[0]
    assert main(["fit", str(path), "--f0", "0", "--df", "1", "--method", "circle", "--band", "5", "1000"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "circle fit failed" in err
    # the starting values' (peak picking) resolution warnings are not leaked
    assert not [w for w in recwarn if "peak_picking" in str(w.message)]


def test_window_tau_that_removes_all_damping_is_a_clear_error(tmp_path, capsys):
    """Issue 16 row 14: ``fit --window-tau 1e-9`` gave exit 0 with every f_hz null; a window that
    would have added more damping than the fit found is an error naming the value and the flag."""
    from ematk.cli import main

    path = Path(__file__).resolve().parents[2] / "measurements" / "beam_fig4_frf.uff"
    code = main(["fit", str(path), "--method", "polymax", "--band", "20", "1000", "--window-tau", "1e-9"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "tau = 1e-09 s (--window-tau)" in err[0] and "corrected loss factor < 0" in err[0]


def test_fit_shows_each_modes_snr_and_flags_the_close_pair(tmp_path, capsys):
    """Issue 15 item 1: the automatic selection's evidence reaches the user: every mode's SNR, and the
    close pair of a random system (2 % apart, truth known) flagged in the table and in the JSON."""
    from ematk.cli import main
    from ematk.frf import FRF
    from ematk.io import write_frf
    from ematk.modal import random_system

    sys_ = random_system(3, n_out=6, noise=0.01)
    outs = [f"{k + 2}Z+" for k in range(sys_.H.shape[1])]
    p = tmp_path / "pair.uff"
    write_frf(p, FRF(sys_.f, sys_.H, outs, ["1Z+"], kind=sys_.kind))
    assert main(["fit", str(p), "--method", "polymax", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)["modes"]
    f_true = sys_.f_hz[list(sys_.pair)]
    flagged = [m["f_hz"] for m in modes if m["pair"]]
    # both members of the true pair are found and flagged; no mode far from the pair is flagged
    for ft in f_true:
        assert any(abs(fm / ft - 1) < 2e-3 for fm in flagged)
    assert all(min(abs(fm / f_true - 1)) < 0.05 for fm in flagged)
    assert all(m["snr"] is not None and m["snr"] > 3 for m in modes)
    assert main(["fit", str(p), "--method", "polymax"]) == 0
    text = capsys.readouterr().out
    assert "SNR  pair" in text and "yes" in text and "pair: a close pair" in text


@pytest.mark.parametrize("method", ["polymax", "rfp", "grfp", "circle"])
def test_no_refine_is_honoured_by_every_method(capsys, uff_file, method):
    """--no-refine changes the poles of polymax/rfp/grfp/circle ("refined": false) and keeps
    finite standard deviations; polymax/rfp/grfp keep the SNR and pair columns."""
    path, truth = uff_file
    args = _fit_args(path, method)
    ml = run_json(capsys, *args)
    lin = run_json(capsys, *args, "--no-refine")
    assert ml["refined"] is True and lin["refined"] is False
    f_ml = np.sort([m["f_hz"] for m in ml["modes"]])
    f_lin = np.sort([m["f_hz"] for m in lin["modes"]])
    assert f_lin.size == 3 and not np.allclose(f_ml, f_lin, rtol=1e-9)
    assert rel_err(f_lin, truth.f_hz).max() < 1e-3
    assert all(m["f_std"] is not None and m["f_std"] > 0 for m in lin["modes"])
    if method != "circle":
        assert all(m["snr"] > 6 and m["pair"] is False for m in lin["modes"])
    assert main(["fit", str(path), *map(str, args[1:]), "--no-refine"]) == 0
    out = capsys.readouterr().out
    assert "SNR" in out if method != "circle" else "f_std" in out
    if method == "polymax":
        assert "poles: PolyMAX (--no-refine" in out


@pytest.mark.skipif(not MEAS[0].exists(), reason="shared pyuff data not present")
def test_messages_name_cli_flags(capsys):
    """A text file without a frequency column: the error names --f0/--df, not Python arguments."""
    assert main(["fit", str(MEAS[0])]) == 2
    err = capsys.readouterr().err
    assert "--f0" in err and "--df" in err and "f0=" not in err and "pass f=" not in err


def test_polymax_default_band_drops_the_0_hz_line(capsys, tmp_path):
    """A grid from 0 Hz: polymax fits from the first line above 0 Hz (the table's band says so)."""
    from ematk.io import write_frf

    frf = synthetic_frf(np.linspace(0.0, 400.0, 801), separated(), kind="accelerance", noise=0.01, seed=3)
    path = tmp_path / "zero.uff"
    write_frf(path, frf)
    out = run_json(capsys, path, "--method", "polymax")
    assert out["band"][0] == pytest.approx(0.5) and len(out["modes"]) == 3
