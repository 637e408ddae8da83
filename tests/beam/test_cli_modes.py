"""``ematk modes`` CLI: JSON output against Table 2 / Table 3, table output, input errors."""

from __future__ import annotations

import json

import numpy as np

from ematk.cli import main

TABLE2_EXACT_F = [62, 71, 194, 294, 513, 901, 1453, 2153, 2812, 2997]
TABLE2_FE_F = [62, 71, 194, 294, 512, 901, 1453, 2154, 2816, 3000]
TABLE2_ETA = [0.02, 0.10, 0.07, 0.07, 0.03, 0.01, 0.00, 0.00, 0.00, 0.00]
TABLE3_ROLLER = [0, 71, 307, 633, 1154, 1724, 2551, 2644, 3568]


def _json(capsys, argv: list[str]) -> dict:
    assert main(["modes", *argv, "--json"]) == 0
    out = capsys.readouterr().out
    return json.loads(out)


def test_json_table2_exact(capsys) -> None:
    d = _json(capsys, ["--kbar", "34", "--R", "7.2", "--theta", "45", "--gamma", "0.1"])
    assert d["model"] == "exact" and d["complete"] is True
    f = np.array([m["f_hz"] for m in d["modes"]])
    eta = np.array([m["eta"] for m in d["modes"]])
    assert f.size == 10
    assert np.all(np.abs(f - TABLE2_EXACT_F) <= 1.0), f
    assert np.all(np.abs(eta - TABLE2_ETA) <= 0.01), eta


def test_json_table2_fe_default_case(capsys) -> None:
    d = _json(capsys, ["--model", "fe", "--elements", "18"])
    f = np.array([m["f_hz"] for m in d["modes"]])
    assert d["model"] == "fe" and d["n_elements"] == 18
    assert np.all(np.abs(f - TABLE2_FE_F) <= 1.0), f


def test_json_roller_counts_rigid_zero(capsys) -> None:
    d = _json(capsys, ["--ends", "roller", "--theta", "45", "--n", "9", "--model", "fe", "--elements", "90"])
    f = np.array([m["f_hz"] for m in d["modes"]])
    assert f[0] == 0.0  # the rigid zero is listed with f_hz 0
    assert np.all(np.abs(f - TABLE3_ROLLER) <= 1.5), f


def test_json_rigid_and_fmax(capsys) -> None:
    d = _json(capsys, ["--model", "rigid", "--kbar", "0.001", "--R", "10", "--gamma", "0"])
    assert len(d["modes"]) == 3 and d["complete"] is True
    d = _json(capsys, ["--model", "fe", "--fmax", "300"])
    f = [m["f_hz"] for m in d["modes"]]
    assert len(f) == 4 and max(f) <= 300


def test_table_output(capsys) -> None:
    assert main(["modes", "--model", "fe", "--n", "3", "--x-supports", "0.05", "0.8644"]) == 0
    out = capsys.readouterr().out
    assert "f_r [Hz]" in out and "0.0500, 0.8644" in out
    assert len([ln for ln in out.splitlines() if ln.strip()[:1].isdigit()]) == 3


def test_input_errors_exit_2(capsys) -> None:
    assert main(["modes", "--ends", "pinned", "--kbar", "3"]) == 2
    assert "--kbar" in capsys.readouterr().err
    assert main(["modes", "--model", "fe", "--elements", "0"]) == 2
    assert main(["modes", "--x-supports", "0.1", "2.0"]) == 2
    assert "outside" in capsys.readouterr().err


def test_json_free_free_exact_table3(capsys) -> None:
    """Table 3 free-free: three rigid zeros, flexure 160..2139, then the 2807 Hz axial mode."""
    d = _json(capsys, ["--ends", "free", "--n", "9"])
    f = np.array([m["f_hz"] for m in d["modes"]])
    assert d["complete"] is True
    assert np.all(f[:3] == 0.0)
    assert np.all(np.abs(f[:8] - [0, 0, 0, 160, 442, 867, 1432, 2139]) <= 1.0), f
    assert abs(f[8] - 2807) <= 1.0  # longitudinal free-free column (the flexure column skips it)


# --- --theory (issue 13) ---------------------------------------------------------------------------
def test_theory_default_is_euler_and_timoshenko_lowers_the_upper_modes(capsys) -> None:
    import ematk.beam as b

    d_e = _json(capsys, [])
    assert d_e["theory"]["name"] == "euler"
    d_t = _json(capsys, ["--theory", "timoshenko"])
    assert d_t["theory"]["name"] == "timoshenko" and d_t["theory"]["shear"] and d_t["complete"] is True
    fe = np.array([m["f_hz"] for m in d_e["modes"]])
    ft = np.array([m["f_hz"] for m in d_t["modes"]])
    # against an independent model: the Timoshenko IIE FE of the same system (40 elements)
    ref = b.fe_modes(b.paper_setup(34.0, 7.2, 0.1, 45.0).with_theory(b.timoshenko()), n_elements=40, n_modes=10)
    np.testing.assert_allclose(ft, ref.f_hz, rtol=2e-3)
    assert abs(ft[-1] - 2849.3) < 1.0 and abs(fe[-1] - 2997.2) < 1.0  # issue 13: 2997 -> 2849 Hz


def test_theory_kappa_nu_and_fe_model(capsys) -> None:
    d = _json(capsys, ["--theory", "shear", "--kappa", "0.7", "--nu", "0.25", "--n-modes", "4"])
    assert d["theory"] == {"name": "timoshenko", "shear": True, "rotary_inertia": False, "kappa": 0.7, "nu": 0.25}
    d_fe = _json(capsys, ["--theory", "shear", "--kappa", "0.7", "--nu", "0.25", "--n-modes", "4",
                          "--model", "fe", "--n-elements", "40"])
    np.testing.assert_allclose([m["f_hz"] for m in d["modes"]], [m["f_hz"] for m in d_fe["modes"]], rtol=1e-4)
    assert main(["modes", "--theory", "timoshenko", "--n-modes", "3"]) == 0
    out = capsys.readouterr().out
    assert "theory: timoshenko" in out and "psi" in out


def test_theory_bad_input(capsys) -> None:
    assert main(["modes", "--theory", "timoshenko", "--kappa", "0"]) != 0
    assert "--kappa" in capsys.readouterr().err
    assert main(["modes", "--theory", "timoshenko", "--nu", "0.5"]) != 0
    assert "--nu" in capsys.readouterr().err
    assert main(["modes", "--theory", "timoshenko", "--model", "rigid"]) != 0
    assert "rigid" in capsys.readouterr().err
