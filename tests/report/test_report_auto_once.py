"""``ematk report --model auto`` reads the file once and hands the FRFs to the beam chain."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ematk.cli import main

ROOT = Path(__file__).resolve().parents[2]
MEAS = ROOT / "measurements" / "beam_fig4_frf.uff"


class _Run:
    def summary(self) -> str:
        return "fake run"


def test_auto_passes_the_read_frf_to_the_beam_chain(monkeypatch, tmp_path, capsys):
    import ematk.io as eio
    import ematk.report.pipeline as pipeline

    seen = {}

    def fake_run_report(test_file, **kw):
        seen["file"] = test_file
        seen.update(kw)
        return _Run()

    monkeypatch.setattr(pipeline, "run_report", fake_run_report)
    assert main(["report", str(MEAS), "--out", str(tmp_path / "rep")]) == 0
    assert "fake run" in capsys.readouterr().out
    frf = seen["frf"]
    ref = eio.read_frf(MEAS)
    # the same FRFs and geometry as the chain's own read would give
    assert frf.data.shape == ref.data.shape
    np.testing.assert_allclose(frf.data, ref.data, rtol=0, atol=0)
    assert list(frf.response) == list(ref.response) and list(frf.reference) == list(ref.reference)
    assert set(frf.metadata["nodes"]) == set(ref.metadata["nodes"])
    assert seen["model"] == "paper"
