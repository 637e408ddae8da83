"""``ematk info FILE [--json]``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from ematk import FRF
from ematk.cli import main
from ematk.io import describe_file, write_frf

KEYS = ["number", "function", "response", "reference", "n", "x_min", "x_max", "x_unit", "y_unit"]


def test_json_of_a_written_frf_file(tmp_path, capsys):
    f = np.arange(4097) * 0.78125
    frf = FRF(f, np.ones((4097, 1, 1)) * (1 + 1j), ["3Z+"], ["1Z+"], coherence=np.full((4097, 1, 1), 0.9))
    p = tmp_path / "t.uff"
    write_frf(p, frf)
    assert main(["info", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["file", "datasets", "skipped"] and out["file"] == str(p) and out["skipped"] == []
    ds = out["datasets"]
    assert [d["number"] for d in ds] == [151, 164, 58, 58]
    assert all(list(d) == KEYS for d in ds)
    assert ds[2] == {"number": 58, "function": "frf", "response": "3Z+", "reference": "1Z+", "n": 4097,
                     "x_min": 0.0, "x_max": 3200.0, "x_unit": "Hz", "y_unit": "m/s^2/N"}
    assert ds[3]["function"] == "coherence" and ds[3]["y_unit"] == ""


def test_real_files(pyuff_data, capsys):
    assert main(["info", str(pyuff_data / "sample_dataset58_psd.uff"), "--json"]) == 0
    (d,) = json.loads(capsys.readouterr().out)["datasets"]
    assert d["function"] == "psd" and d["y_unit"] == "g²/Hz" and d["n"] == 3201 and d["x_max"] == 3200.0
    s = describe_file(pyuff_data / "Sample_UFF58_ascii.uff")
    (d,) = s["datasets"]
    assert d["function"] == "time" and d["x_unit"] == "s" and d["y_unit"] == "Pa" and d["n"] == 79292
    assert d["x_max"] == pytest.approx(79291 * 1.52588e-05, rel=1e-12)
    assert main(["info", str(pyuff_data / "heat_engine_housing.uff")]) == 0
    table = capsys.readouterr().out
    assert "2411" in table and "nodes" in table and "2412" in table and "elements" in table
    assert "2414" in table and "results" in table and "note:" not in table


def test_text_and_store_files(pyuff_data, tmp_path, capsys):
    assert main(["info", str(pyuff_data / "meas_point_1.txt"), "--json"]) == 0
    (d,) = json.loads(capsys.readouterr().out)["datasets"]
    assert d["n"] == 1001 and d["function"] == "frf"
    p = tmp_path / "p.h5"
    write_frf(p, FRF([1.0, 2.0], [1j, 2j], ["1Z+"], ["2Z+"], kind="mobility"))
    assert main(["info", str(p), "--json"]) == 0
    (d,) = json.loads(capsys.readouterr().out)["datasets"]
    assert d["y_unit"] == "m/s/N" and d["response"] == "1Z+"


def test_errors_exit_2(tmp_path, capsys, pyuff_data):
    assert main(["info", str(tmp_path / "missing.uff")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["info", str(pyuff_data / "dataset_milestone_in_header.uff")]) == 2
    err = capsys.readouterr().err
    assert "point count disagrees" in err and "Traceback" not in err
    assert main(["info", "--lenient", "--json", str(pyuff_data / "dataset_milestone_in_header.uff")]) == 0
    (d,) = json.loads(capsys.readouterr().out)["datasets"]
    assert d["n"] == 42 and d["function"] == "time" and d["y_unit"] == "Pa"
    assert d["response"] == "1X+" and d["reference"] is None  # reference node -1 = unused


def test_help_runs_as_a_program():
    out = subprocess.run([sys.executable, "-m", "ematk.cli", "info", "--help"], capture_output=True, text=True,
                         check=True).stdout
    assert "--json" in out and "FILE" in out
