"""Shared Fig. 4 support default, the poor-fit flag, the accelerometer mass from the file, and
interval coverage of ``ematk update`` on the simulated Fig. 4 test (``measurements/truth.json``)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

import ematk.update
from ematk import FRF, DataError
from ematk.beam import Beam
from ematk.cli import main
from ematk.commands import report as report_cmd
from ematk.commands import update as update_cmd
from ematk.io import read_frf
from ematk.report.pipeline import _x_supports
from ematk.update import (
    FIG4_SUPPORT_INSET,
    PaperBeamBuilder,
    UpdateWarning,
    accelerometer_mass_from_metadata,
    fig4_supports,
    update,
)

MEAS = Path(__file__).resolve().parents[2] / "measurements"
FRF_FILE = MEAS / "beam_fig4_frf.uff"
TRUTH = json.loads((MEAS / "truth.json").read_text())


#: the paper's model (the defaults are Timoshenko, an automatic law and fitted positions)
PAPER = ["--theory", "euler", "--support-law", "hysteretic", "--fixed-positions"]


def _json_update(capsys, *args):
    code = main(["update", str(FRF_FILE), *PAPER, *args, "--json"])
    captured = capsys.readouterr()
    return code, json.loads(captured.out), captured.err


# ------------------------------------------------------------------ shared support default
def test_one_fig4_support_default_for_update_and_report():
    L = float(Beam.paper().L)
    assert FIG4_SUPPORT_INSET == 0.05
    assert fig4_supports(L) == pytest.approx((0.05, L - 0.05))
    # the simulated test declares these supports (its mounts sit 1.6 and 1.2 mm off them)
    assert fig4_supports(L) == pytest.approx(tuple(TRUTH["supports"]["x_supports_nominal_m"]), abs=1e-12)
    # ematk report (--model paper) and ematk update use the same default
    assert _x_supports("paper", L, {}, None) == fig4_supports(L)
    for cmd in (update_cmd, report_cmd):
        p = argparse.ArgumentParser()
        cmd.add_arguments(p)
        assert "0.05 m inside each end" in " ".join(p.format_help().split())


# ------------------------------------------------------------- coverage against the truth
@pytest.fixture(scope="module")
def fig4_update():
    """`ematk update` on the committed Fig. 4 FRFs (a Timoshenko FE with fractional mounts 1.6 / 1.2 mm off
    the declared positions, through the time-domain chain), all channels, the defaults with the law fixed
    to the fractional one (auto picks it too, at three times the cost), file window and mass."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["update", str(FRF_FILE), "--support-law", "fractional", "--json"])
    return code, json.loads(buf.getvalue())


def test_update_defaults_take_supports_window_and_mass_from_fig4_and_file(fig4_update):
    code, d = fig4_update
    assert code == 0 and d["success"] is True and d["fit_ok"] is True and d["poor_fit"] is False
    assert d["beam_theory"] == "timoshenko" and d["support_law"] == "fractional"
    assert d["x_supports_declared_m"] == pytest.approx(TRUTH["supports"]["x_supports_nominal_m"])
    # the fitted positions find the true ones (1.6 and 1.2 mm off the declared)
    assert d["x_supports_m"] == pytest.approx(TRUTH["supports"]["x_supports_m"], abs=1e-4)
    assert d["window_source"] == "file" and d["window_tau_s"] == TRUTH["frf_processing"]["exponential_tau_s"]
    assert d["accelerometer_mass_source"] == "file"
    assert d["accelerometer_mass_kg"] == TRUTH["accelerometer_mass_kg"]
    assert d["adequate"] is True, d["adequacy"]["reasons"]


def test_update_standard_errors_cover_the_truth(fig4_update):
    """|value - truth| <= 4 stated standard errors for the law's parameters and R (measured before the
    bias term of the window: |z| 1.4-1.6)."""
    _, d = fig4_update
    law = TRUTH["supports"]["law"]
    scale = float(Beam.paper().flexural_stiffness_scale)
    truth = {"kbar": law["k0"] / scale, "d": law["d"], "tau": law["tau"], "alpha": law["alpha"],
             "R": TRUTH["supports"]["R"]}
    for name, tv in truth.items():
        p = d["params"][name]
        z = (p["value"] - tv) / p["stderr"]
        assert abs(z) <= 4.0, (name, p, tv, z)


# ------------------------------------------------------------------------- poor-fit flag
def test_supports_at_the_ends_are_a_poor_fit_of_the_fig4_test(capsys):
    """The reviewer's case: supports at 0 and L on the Fig. 4 data converge 'successfully' to a
    meaningless point (R at its bound, FRAC 0.29); the result must say so."""
    code, d, err = _json_update(capsys, "--response", "3Z+", "--reference", "1Z+", "--band", "1", "1000",
                                "--x-supports", "0", str(float(Beam.paper().L)))
    assert code == 1
    assert d["success"] is False and d["fit_ok"] is False and d["poor_fit"] is True
    assert d["frac_min"] < 0.9
    assert any(w.startswith("poor fit: FRAC") for w in d["warnings"])
    assert d["x_supports_m"] == [0.0, pytest.approx(float(Beam.paper().L))]
    assert err == ""  # --json: no progress bars on stderr


def test_poor_fit_is_warned_and_flagged_by_the_api():
    frf = read_frf(FRF_FILE).select(["3Z+"], ["1Z+"]).band(1.0, 400.0)
    b = PaperBeamBuilder.from_frf(frf, x_supports=(0.0, float(Beam.paper().L)))
    with pytest.warns(UpdateWarning, match="poor fit: FRAC"):
        r = update(frf, b, progress=False, n_starts=8, modal_table=False)
    assert r.poor_fit and not r.success
    assert float(np.min(r.frac[0])) < 0.9
    assert any("poor fit" in w for w in r.warnings)
    assert "poor fit" in r.fit_report()
    back = type(r).from_dict(r.to_dict())
    assert back.poor_fit and not back.success
    # the same data with the right supports: a good fit, no flag (threshold at its default 0.9)
    good = update(frf, PaperBeamBuilder.from_frf(frf, x_supports=fig4_supports(float(Beam.paper().L))),
                  progress=False, n_starts=8, modal_table=False)
    # (the committed data come from a Timoshenko beam on fractional mounts: the paper's model is close, not exact)
    assert not good.poor_fit and good.success and float(np.min(good.frac[0])) > 0.99
    assert not any("poor fit" in w for w in good.warnings)
    # a stricter threshold than the achieved FRAC flags it
    strict = update(frf, PaperBeamBuilder.from_frf(frf, x_supports=fig4_supports(float(Beam.paper().L))),
                    progress=False, global_stage=None, start=dict(good.values), modal_table=False,
                    frac_threshold=1.0 + 1e-9)
    assert strict.poor_fit and not strict.success


# --------------------------------------------------------------- accelerometer mass
def test_accelerometer_mass_from_metadata():
    assert accelerometer_mass_from_metadata(None) is None
    assert accelerometer_mass_from_metadata({}) is None
    assert accelerometer_mass_from_metadata({"accelerometer_mass_kg": 0.004}) == 0.004
    assert accelerometer_mass_from_metadata({"sensor_mass_kg": "0.01"}) == 0.01
    assert accelerometer_mass_from_metadata({"accelerometer_mass_kg": 0.0}) == 0.0
    for bad in (-1.0, "heavy", float("nan")):
        with pytest.raises(DataError, match="accelerometer mass"):
            accelerometer_mass_from_metadata({"accelerometer_mass_kg": bad})


def test_builder_takes_the_mass_from_the_file_unless_overridden():
    f = np.linspace(10.0, 100.0, 10)
    meta = {"nodes": {1: [0.0, 0, 0], 3: [0.1, 0, 0]}, "accelerometer_mass_kg": 0.004}
    frf = FRF(f, np.ones(10), ["3Z+"], ["1Z+"], metadata=meta)
    assert PaperBeamBuilder.from_frf(frf).accelerometer_mass == 0.004
    assert PaperBeamBuilder.from_frf(frf, accelerometer_mass=0.01).accelerometer_mass == 0.01
    assert PaperBeamBuilder.from_frf(frf, accelerometer_mass=0.0).accelerometer_mass == 0.0
    assert PaperBeamBuilder.from_frf(frf, use_file_mass=False).accelerometer_mass == 0.0
    bare = FRF(f, np.ones(10), ["3Z+"], ["1Z+"], metadata={"nodes": meta["nodes"]})
    assert PaperBeamBuilder.from_frf(bare).accelerometer_mass == 0.0
    # the committed measurement file records its 4 g accelerometer (UFF 58 ID line 4)
    assert read_frf(FRF_FILE).metadata["accelerometer_mass_kg"] == TRUTH["accelerometer_mass_kg"]


def test_mass_loading_matches_the_simulators_model():
    """Builder with the file's mass == ematk.simulate.model_frf (mass-loaded, no window) at 3Z+."""
    from ematk import simulate as S

    frf = read_frf(FRF_FILE).select(["3Z+"], ["1Z+"]).band(5.0, 2000.0)
    b = PaperBeamBuilder.from_frf(frf, x_supports=fig4_supports(float(Beam.paper().L))).with_window(None)
    vals = {"kbar": 45.0, "R": 5.0, "gamma": 0.12}
    h = b(vals, frf.f)[:, 0, 0]
    # the simulator's own Euler / hysteretic model at the declared positions (the committed set uses a
    # Timoshenko FE with fractional mounts; this checks the mass loading, not that set)
    setup = S.HammerTestSetup(kbar=45.0, gamma=0.12, R=5.0, theory="euler", support_law=None,
                              support_offsets=(0.0, 0.0))
    one = setup.with_changes(points=(S.MeasurementPoint(3, 0.1, "w"),))
    ref = S.model_frf(one, frf.f).data[:, 0, 0]
    np.testing.assert_allclose(h, ref, rtol=1e-8)
    bare = S.model_frf(one, frf.f, mass_loaded=False).data[:, 0, 0]
    assert np.max(np.abs(h - bare) / np.abs(bare)) > 1e-2  # the mass matters


class _Captured(Exception):
    pass


@pytest.mark.parametrize("extra, mass, source, progress", [
    ([], 0.004, "file", False),
    (["--accelerometer-mass", "0.002"], 0.002, "option", False),
    (["--no-mass-loading"], 0.0, "none (--no-mass-loading)", False),
    (["--progress"], 0.004, "file", True),
])
def test_cli_mass_options_and_json_progress_default(monkeypatch, extra, mass, source, progress):
    seen = {}

    def fake_update(test, builder, *args, **kwargs):
        seen.update(builder=builder, progress=kwargs.get("progress"))
        raise _Captured

    monkeypatch.setattr(ematk.update, "update", fake_update)
    with pytest.raises(_Captured):
        main(["update", str(FRF_FILE), *PAPER, "--response", "3Z+", "--reference", "1Z+", "--json", *extra])
    assert seen["builder"].accelerometer_mass == mass
    assert seen["progress"] is progress  # --json: no progress bars unless --progress
    assert seen["builder"].x_supports == pytest.approx(fig4_supports(float(Beam.paper().L)))


def test_cli_rejects_a_negative_mass(capsys):
    assert main(["update", str(FRF_FILE), "--accelerometer-mass", "-0.004", "--json"]) == 2
    assert "--accelerometer-mass" in capsys.readouterr().err
