"""Pure helpers of the report chain (no other ematk part needed)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from ematk import FRF, DataError
from ematk.commands import report as cmd
from ematk.report.pipeline import _overlay_channel, _x_supports, rejected_impacts_from_metadata


def test_command_interface():
    assert isinstance(cmd.HELP, str) and "\n" not in cmd.HELP
    p = argparse.ArgumentParser()
    cmd.add_arguments(p)
    a = p.parse_args(["file.unv", "--pdf", "--out", "d", "--band", "20", "3000", "--json"])
    assert a.test_file == "file.unv" and a.pdf and a.out == "d" and a.band == [20.0, 3000.0] and a.json
    assert a.model == "auto" and a.method == "polymax" and a.vary is None  # auto: paper on a beam file
    assert a.theory == "timoshenko" and a.support_law == "auto" and not a.fixed_positions  # as ematk update
    b = p.parse_args(["f.uff", "--theory", "euler", "--support-law", "hysteretic", "--fixed-positions"])
    assert (b.theory, b.support_law, b.fixed_positions) == ("euler", "hysteretic", True)
    with pytest.raises(SystemExit):
        p.parse_args(["f", "--model", "nonsense"])
    with pytest.raises(SystemExit):
        p.parse_args(["f", "--theory", "bernoulli"])


def test_rejected_impacts_forms():
    assert rejected_impacts_from_metadata({}) == []
    rows = rejected_impacts_from_metadata({"rejected_impacts": [{"point": 3, "impact": 2, "reason": "double hit"}]})
    assert rows == [{"point": 3, "impact": 2, "reason": "double hit"}]
    rows = rejected_impacts_from_metadata({"rejected": {"3Z+": [{"impact": 1, "reason": "overload"}], "4Z+": 7}})
    assert rows == [{"channel": "3Z+", "impact": 1, "reason": "overload"}, {"channel": "4Z+", "impact": 7}]


def test_overlay_channel_prefers_fig4_point():
    f = np.linspace(1, 10, 10)
    frf = FRF(f, np.ones((10, 3, 1)), ["2Z+", "3Z+", "5X+"], ["1Z+"],
              metadata={"nodes": {1: [0, 0, 0], 2: [0.3, 0, 0], 3: [0.1, 0, 0], 5: [0.1, 0, 0]}})
    assert _overlay_channel(frf, None, None) == ("3Z+", "1Z+")
    assert _overlay_channel(frf, "2Z+", None) == ("2Z+", "1Z+")
    with pytest.raises(DataError):
        _overlay_channel(frf, "9Z+", "1Z+")


def test_support_positions():
    assert _x_supports("paper", 0.9144, {}, None) == pytest.approx((0.05, 0.8644))
    assert _x_supports("paper-ends", 0.9144, {}, None) == (0.0, 0.9144)
    assert _x_supports("paper", 0.9144, {"x_supports": [0.04, 0.87]}, None) == (0.04, 0.87)
    assert _x_supports("paper", 0.9144, {}, (0.1, 0.8)) == (0.1, 0.8)


def test_rejected_impacts_from_acquire_runs():
    meta = {"runs": [{"reference": "1Z+", "responses": ["3Z+"], "rejected_impacts": [
        {"index": 1, "codes": ["double_hit"], "reasons": ["double hit: second pulse"]}]},
        {"reference": "1Z+", "responses": ["5Z+"], "rejected_impacts": []}]}
    assert rejected_impacts_from_metadata(meta) == [
        {"responses": "3Z+", "reference": "1Z+", "impact": 2, "reason": "double hit: second pulse"}]


def test_window_tau_from_metadata():
    from ematk.update import window_tau_from_metadata

    assert window_tau_from_metadata({}) is None
    assert window_tau_from_metadata({"window": {"response": "exponential", "exponential_tau_s": 0.2}}) == 0.2
    assert window_tau_from_metadata({"window": "exp:0.1"}) == 0.1
    assert window_tau_from_metadata({"exponential_tau_s": "0.3"}) == 0.3


class _Captured(Exception):
    pass


@pytest.mark.parametrize("given, expected", [(None, 0.004), (0.002, 0.002), (0.0, 0.0)])
def test_report_takes_the_accelerometer_mass_from_the_file_unless_overridden(monkeypatch, tmp_path, given,
                                                                               expected):
    """The update inside ``run_report`` gets a mass-loaded builder: the file's 4 g, or the override."""
    from pathlib import Path

    import ematk.update
    from ematk.report.pipeline import run_report

    meas = Path(__file__).resolve().parents[2] / "measurements"

    def fake_update(test, builder, *args, **kwargs):
        raise _Captured(builder)

    monkeypatch.setattr(ematk.update, "update", fake_update)
    with pytest.raises(_Captured) as info:
        run_report(meas / "beam_fig4_frf.uff", out_dir=tmp_path, accelerometer_mass=given, band=(5.0, 1000.0))
    builder = info.value.args[0]
    assert builder.accelerometer_mass == pytest.approx(expected)
    assert builder.x_supports == pytest.approx((0.05, 0.9144 - 0.05))


def test_report_rejects_a_negative_accelerometer_mass(tmp_path):
    from pathlib import Path

    from ematk.report.pipeline import run_report

    meas = Path(__file__).resolve().parents[2] / "measurements"
    with pytest.raises(DataError, match="accelerometer mass"):
        run_report(meas / "beam_fig4_frf.uff", out_dir=tmp_path, accelerometer_mass=-1.0, band=(5.0, 1000.0))


def test_command_has_the_accelerometer_mass_option():
    p = argparse.ArgumentParser()
    cmd.add_arguments(p)
    assert p.parse_args(["f.uff"]).accelerometer_mass is None
    assert p.parse_args(["f.uff", "--accelerometer-mass", "0.004"]).accelerometer_mass == 0.004
