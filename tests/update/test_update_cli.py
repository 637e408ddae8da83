"""`ematk update FILE` end to end on a UFF file written by ematk.io, and the HDF5 store."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _beam_data import X_SUPPORTS, noisy_test

from ematk.cli import main
from ematk.io import load_store, save_store, write_frf
from ematk.update import PaperBeamBuilder, UpdateResult, update

TRUTH = {"kbar": 34.0, "R": 7.2, "gamma": 0.1}  # the paper's Table 2 case
#: the paper's model (the defaults are Timoshenko, an automatic law and fitted positions)
PAPER = ["--theory", "euler", "--support-law", "hysteretic", "--fixed-positions"]


@pytest.fixture(scope="module")
def uff_file(tmp_path_factory):
    frf = noisy_test(TRUTH, 7, f=np.geomspace(2.0, 3500.0, 800))
    path = tmp_path_factory.mktemp("upd") / "hammer.uff"
    write_frf(path, frf)
    return path


def test_cli_update_json_from_file_geometry(uff_file, capsys):
    code = main(["update", str(uff_file), *PAPER, "--response", "3Z+", "--reference", "1Z+",
                 "--x-supports", str(X_SUPPORTS[0]), str(X_SUPPORTS[1]), "--band", "2", "3500",
                 "--no-progress", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    d = json.loads(out)
    assert d["success"] is True and d["nfev"] > 0 and 0.99 < d["frac"] <= 1.0
    assert set(d["params"]) == {"kbar", "R", "gamma"}
    for k, tol in (("kbar", 0.01), ("R", 0.01), ("gamma", 0.02)):
        assert d["params"][k]["value"] == pytest.approx(TRUTH[k], rel=tol), k
        assert d["params"][k]["stderr"] > 0


def test_cli_update_report_with_positions_given(uff_file, capsys):
    code = main(["update", str(uff_file), *PAPER, "--x-response", "0.1", "--x-reference", "0.0",
                 "--x-supports", str(X_SUPPORTS[0]), str(X_SUPPORTS[1]), "--vary", "kbar,R,gamma",
                 "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0
    assert "[[Model update]]" in out and "kbar:" in out and "[[Variables]]" in out


def test_cli_bad_input_exits_2(uff_file, capsys):
    assert main(["update", str(uff_file), "--vary", "kbar,nonsense", "--no-progress"]) == 2
    assert "nonsense" in capsys.readouterr().err
    assert main(["update", str(uff_file), "--band", "500", "100", "--no-progress"]) == 2


def test_update_result_in_hdf5_store(tmp_path):
    frf = noisy_test(TRUTH, 8, f=np.geomspace(2.0, 3500.0, 300))
    r = update(frf, PaperBeamBuilder.from_frf(frf, x_supports=X_SUPPORTS), progress=False, n_starts=8)
    path = tmp_path / "project.h5"
    save_store(path, {"update": r})
    back = load_store(path)["update"]
    assert isinstance(back, UpdateResult)
    assert back.values == r.values and back.stderr == r.stderr and back.warnings == r.warnings
    np.testing.assert_array_equal(back.correl, r.correl)
    assert back.band_residuals == r.band_residuals
    np.testing.assert_array_equal(back.model_frf[0].data, r.model_frf[0].data)
    assert back.params["kbar"].stderr == r.params["kbar"].stderr


@pytest.mark.parametrize("args, flag", [
    (["--theta", "nan"], "--theta"),
    (["--theta", "120"], "--theta"),
    (["--model", "fe", "--n-elements", "100000"], "--n-elements"),
    (["--n-elements", "0"], "--n-elements"),
    (["--band", "5", "nan"], "--band F_MAX"),
    (["--band", "-5", "100"], "--band F_MIN"),
    (["--window-tau", "-1"], "--window-tau"),
    (["--accelerometer-mass", "inf"], "--accelerometer-mass"),
    (["--x-supports", "0", "inf"], "--x-supports"),
])
def test_cli_update_option_bounds_are_one_line_errors(tmp_path, args, flag, capsys):
    """Issue 16 rows 7-8: every option that sizes a model or enters it is checked before the file is
    read (the file here does not even exist), with a one-line error naming the flag and exit 2."""
    assert main(["update", str(tmp_path / "absent.uff"), *args, "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and flag in err[0] and "Traceback" not in err[0]
