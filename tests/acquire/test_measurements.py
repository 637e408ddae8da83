"""The committed measurement set: reproducible, lab-like, consistent with its truth."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from ematk import simulate as S
from ematk.cli import main
from ematk.commands.simulate import FILES
from ematk.io import read_csv_coherence, read_csv_frf, read_frf, read_uff

MEAS = Path(__file__).resolve().parents[2] / "measurements"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.slow
def test_regeneration_reproduces_every_file_byte_for_byte(tmp_path, capsys):
    assert main(["simulate", "--seed", "2026", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["averages"] == [8, 8, 8, 8, 8]
    for name in FILES:
        # a failure here after a change of the beam model or the simulator means the committed set
        # no longer matches the code: regenerate it with `ematk simulate --seed 2026 --out measurements`
        assert _sha(tmp_path / name) == _sha(MEAS / name), f"{name} differs from its regeneration"
    total = sum((MEAS / n).stat().st_size for n in FILES)
    assert total < 6e6


def test_frf_command_reproduces_the_committed_frf_file(tmp_path, capsys):
    out = tmp_path / "frf.uff"
    args = ["frf", str(MEAS / "beam_fig4_time.uff"), "-o", str(out), "--window", "exp:0.2", "--f-max", "3600",
            "--json"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    produced, committed = out.read_bytes(), (MEAS / "beam_fig4_frf.uff").read_bytes()
    # the accelerometer mass travels from the time records (ID line 4 `sensor_mass_kg=`) into the
    # FRF file's processing line, with the window and the rejected-impact count: byte for byte
    line = b"estimator=H1 averages=8 window=exp tau_s=0.2 sensor_mass_kg=0.004 rejected=10\n"
    assert produced.count(line) == 10  # 5 FRFs + 5 coherences
    assert produced == committed
    # the gates reject exactly the planted double hits and overloads of truth.json
    truth = json.loads((MEAS / "truth.json").read_text())
    for run, pt in zip(summary["runs"], truth["points"]):
        assert run["responses"] == [pt["dof"]]
        rejected = {d["index"]: set(d["codes"]) for d in run["rejected"]}
        assert set(rejected) == set(pt["double_hit_impacts"]) | set(pt["overloaded_impacts"])
        assert all(rejected[i] == {"double_hit"} for i in pt["double_hit_impacts"])
        assert all("overload" in rejected[i] for i in pt["overloaded_impacts"])
        assert run["averages"] == 8


def test_committed_files_have_the_lab_datasets_and_agree_with_each_other():
    recs = read_uff(MEAS / "beam_fig4_time.uff", headers_only=True)
    numbers = [r.number for r in recs]
    assert numbers[:3] == [151, 164, 15] and numbers.count(58) == 100
    assert all(r.header.get("binary") for r in recs if r.number == 58)
    frf = read_frf(MEAS / "beam_fig4_frf.uff")
    assert [str(d) for d in frf.response] == ["1Z+", "3Z+", "5Z+", "6Z+", "7X+"]
    assert [str(d) for d in frf.reference] == ["1Z+"] and frf.kind == "accelerance"
    assert frf.coherence is not None and frf.f[-1] == 3600.0 and frf.n_f == 3601
    assert frf.metadata["nodes"][3] == [0.1, 0.0, 0.0]
    csv = read_csv_frf(MEAS / "beam_fig4_frf.csv")
    assert csv.response == frf.response and csv.reference == frf.reference  # DOFs from the CSV header
    np.testing.assert_allclose(csv.data, frf.data, rtol=1e-5, atol=1e-6 * np.abs(frf.data).max())
    coh = read_csv_coherence(MEAS / "beam_fig4_coherence.csv")
    assert coh.response == frf.response and coh.reference == frf.reference
    np.testing.assert_array_equal(coh.f, frf.f)
    np.testing.assert_allclose(coh.coherence, frf.coherence, rtol=1e-5, atol=1e-12)
    readme = (MEAS / "README.md").read_text()
    assert "ematk simulate --seed 2026 --out measurements" in readme
    assert "simulated, not measured" in readme
    truth = json.loads((MEAS / "truth.json").read_text())
    assert truth["seed"] == 2026 and truth["supports"]["x_supports_m"] == [0.05, 0.9144 - 0.05]


def test_committed_frf_matches_the_exact_model_through_the_window():
    """The Fig. 4 FRF A_31 of the file against the exact model with the true supports (same window)."""
    truth = json.loads((MEAS / "truth.json").read_text())
    frf = read_frf(MEAS / "beam_fig4_frf.uff").band(1.0, 3500.0)
    setup = S.HammerTestSetup()
    assert setup.kbar == truth["supports"]["kbar"] and setup.gamma == truth["supports"]["gamma"]
    one = setup.with_changes(points=(S.MeasurementPoint(3, 0.1, "w"),))
    model = S.model_frf(one, frf.f, tau=truth["frf_processing"]["exponential_tau_s"]).data[:, 0, 0]
    meas = frf.get("3Z+", "1Z+")
    err = np.abs(meas - model) / np.abs(model)
    sel = frf.f > 20
    assert np.median(err[sel]) < 0.01, np.median(err[sel])
    coh = frf.coherence[:, 1, 0]
    assert np.median(coh[sel]) > 0.99
    # a wrong support stiffness is clearly worse where the supports matter (rigid-body-like and
    # first flexural modes, 20-600 Hz)
    low = (frf.f > 20) & (frf.f < 600)
    wrong = S.model_frf(one.with_changes(kbar=0.9 * setup.kbar), frf.f, tau=0.2).data[:, 0, 0]
    assert np.median(np.abs(meas - wrong)[low] / np.abs(wrong)[low]) > 5 * np.median(err[low])


def test_window_correction_recovers_true_loss_factors_from_the_committed_frf():
    """ematk.modal.rational on the Fig. 4 FRF, then correct_exponential_window: eta within 3 % of the truth."""
    from ematk.acquire import correct_exponential_window
    from ematk.modal import rfp

    truth = json.loads((MEAS / "truth.json").read_text())
    f_true = np.array(truth["modes_bare_structure"]["f_hz"])
    eta_true = np.array(truth["modes_bare_structure"]["eta"])
    tau = truth["frf_processing"]["exponential_tau_s"]
    frf = read_frf(MEAS / "beam_fig4_frf.uff")
    for band, n_modes in [((180, 330), 2), ((420, 540), 1), ((820, 930), 1), ((1380, 1480), 1)]:
        table = rfp(frf, band=band, n_modes=n_modes, response="3Z+", reference="1Z+")
        f_app, eta_app = np.asarray(table.f_hz), np.asarray(table.eta)
        f_cor, eta_cor = correct_exponential_window(f_app, eta_app, tau)
        for k in range(f_app.size):
            j = int(np.argmin(np.abs(f_true - f_cor[k])))
            assert abs(f_cor[k] / f_true[j] - 1) < 1e-3
            assert eta_app[k] / eta_true[j] - 1 > 0.05  # the window's bias
            assert abs(eta_cor[k] / eta_true[j] - 1) < 0.03, (band, f_cor[k], eta_cor[k], eta_true[j])
