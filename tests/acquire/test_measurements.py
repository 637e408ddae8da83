"""The committed measurement set: reproducible, lab-like, consistent with its truth, not the paper's model."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ematk import simulate as S
from ematk.cli import main
from ematk.commands.simulate import FILES
from ematk.io import read_csv_coherence, read_csv_frf, read_frf, read_uff, write_uff

MEAS = Path(__file__).resolve().parents[2] / "measurements"


#: Tolerances of the value comparison between a regenerated measurement set and the committed one.
#: They survive the last-bit differences of floating point between CPUs and libraries: before the
#: 24-bit quantisation such differences are far below one step, so a sample lands at most one
#: quantisation step (LSB = input range / 2**23) away, plus the float32 storage rounding; the FRFs,
#: estimated from those samples and written with 6 significant digits (E13.5, %.6e), then differ by
#: far less than the stated tolerances (measured across two CPUs: 1.02 LSB, 2.2e-8 of the channel peak,
#: 3.4e-5 relative at antiresonances, 9.4e-6 in coherence).
LSB_STEPS = 1.0
FRF_RTOL = 1e-4  # relative to |H| at the line
FRF_ATOL_OF_PEAK = 1e-6  # relative to the channel's largest |H|
COHERENCE_ATOL = 5e-5
TRUTH_RTOL = 1e-8  # truth.json floats (model outputs rounded to 9-10 significant digits)


def _assert_time_records_close(a: Path, b: Path, truth: dict) -> None:
    """Same datasets and headers; every sample within one quantisation step (plus float32 rounding)."""
    ra, rb = read_uff(a), read_uff(b)
    assert [r.number for r in ra] == [r.number for r in rb]
    bits = 24
    for x, y in zip(ra, rb):
        _assert_headers_close(x.header, y.header)
        if x.number != 58:
            continue
        point = truth["points"][int(x.header["load_case_id"]) - 1]
        force = x.header.get("ordinate_spec_data_type") == 13
        lsb = (point["range_force_N"] if force else point["range_response_m_s2"]) / 2.0 ** (bits - 1)
        va, vb = np.asarray(x.y, dtype=float), np.asarray(y.y, dtype=float)
        f32 = 0.5 * (np.spacing(np.abs(va).astype(np.float32)) + np.spacing(np.abs(vb).astype(np.float32)))
        excess = np.abs(va - vb) - (LSB_STEPS * lsb + f32)
        assert excess.max() <= 0, (x.header.get("id1"), float(np.max(np.abs(va - vb)) / lsb))


def _assert_headers_close(ha: dict, hb: dict) -> None:
    assert set(ha) == set(hb)
    for k, v in ha.items():
        if isinstance(v, float):
            assert v == pytest.approx(hb[k], rel=1e-12, abs=0.0), k
        else:
            assert v == hb[k], k


def _assert_frfs_close(fa, fb) -> None:
    assert [str(d) for d in fa.response] == [str(d) for d in fb.response]
    assert [str(d) for d in fa.reference] == [str(d) for d in fb.reference]
    np.testing.assert_allclose(fa.f, fb.f, rtol=1e-12, atol=0)
    peak = np.abs(fa.data).max(axis=0, keepdims=True)
    err = np.abs(fa.data - fb.data) - (FRF_RTOL * np.abs(fa.data) + FRF_ATOL_OF_PEAK * peak)
    assert err.max() <= 0, float(np.max(np.abs(fa.data - fb.data) / peak))
    if fa.coherence is not None or fb.coherence is not None:
        np.testing.assert_allclose(fa.coherence, fb.coherence, rtol=0, atol=COHERENCE_ATOL)


def _assert_json_close(a, b, path: str = "") -> None:
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), path
        for k in a:
            _assert_json_close(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (u, v) in enumerate(zip(a, b)):
            _assert_json_close(u, v, f"{path}[{i}]")
    elif isinstance(a, float) and not isinstance(a, bool):
        assert b == pytest.approx(a, rel=TRUTH_RTOL, abs=1e-300), path
    else:
        assert a == b, path


@pytest.mark.slow
def test_regeneration_reproduces_every_file_within_cross_cpu_tolerances(tmp_path, capsys):
    """``ematk simulate --seed 2026`` gives the committed files back, value by value (not byte by byte).

    A failure here after a change of the beam model or the simulator means the committed set no
    longer matches the code: regenerate it with ``ematk simulate --seed 2026 --out measurements``.
    """
    assert main(["simulate", "--seed", "2026", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["averages"] == [8, 8, 8, 8, 8]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(FILES)
    truth = json.loads((MEAS / "truth.json").read_text())
    _assert_json_close(truth, json.loads((tmp_path / "truth.json").read_text()))
    _assert_time_records_close(MEAS / "beam_fig4_time.uff", tmp_path / "beam_fig4_time.uff", truth)
    _assert_frfs_close(read_frf(MEAS / "beam_fig4_frf.uff"), read_frf(tmp_path / "beam_fig4_frf.uff"))
    ua, ub = read_uff(MEAS / "beam_fig4_frf.uff"), read_uff(tmp_path / "beam_fig4_frf.uff")
    assert [r.number for r in ua] == [r.number for r in ub]
    for x, y in zip(ua, ub):
        _assert_headers_close(x.header, y.header)  # ID lines (processing line), DOFs, units, dates
    _assert_frfs_close(read_csv_frf(MEAS / "beam_fig4_frf.csv"), read_csv_frf(tmp_path / "beam_fig4_frf.csv"))
    ca = read_csv_coherence(MEAS / "beam_fig4_coherence.csv")
    cb = read_csv_coherence(tmp_path / "beam_fig4_coherence.csv")
    np.testing.assert_allclose(ca.coherence, cb.coherence, rtol=0, atol=COHERENCE_ATOL)
    total = sum((MEAS / n).stat().st_size for n in FILES)
    assert total < 6e6


def test_value_comparison_can_fail(tmp_path):
    """The tolerances above are tight enough to see a change of one sample by 2 LSB or an FRF by 1e-3."""
    truth = json.loads((MEAS / "truth.json").read_text())
    recs = read_uff(MEAS / "beam_fig4_time.uff")
    i = next(k for k, r in enumerate(recs) if r.number == 58 and r.header.get("ordinate_spec_data_type") == 13)
    y = np.array(recs[i].y, dtype=float)
    y[100] += 2 * truth["points"][0]["range_force_N"] / 2.0**23
    recs[i].y = y
    write_uff(tmp_path / "t.uff", recs, binary=True, byte_order="<")
    with pytest.raises(AssertionError):
        _assert_time_records_close(MEAS / "beam_fig4_time.uff", tmp_path / "t.uff", truth)
    frf = read_frf(MEAS / "beam_fig4_frf.uff")
    data = frf.data.copy()
    data[1000, 1, 0] *= 1 + 1e-3
    with pytest.raises(AssertionError):
        _assert_frfs_close(frf, frf.replace(data=data))
    with pytest.raises(AssertionError):
        _assert_json_close(truth, dict(truth, accelerometer_mass_kg=truth["accelerometer_mass_kg"] * (1 + 1e-6)))


def test_frf_command_reproduces_the_committed_frf_file(tmp_path, capsys):
    out = tmp_path / "frf.uff"
    args = ["frf", str(MEAS / "beam_fig4_time.uff"), "-o", str(out), "--window", "exp:0.2", "--f-max", "3600",
            "--json"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    produced = out.read_bytes()
    # the accelerometer mass travels from the time records (ID line 4 `sensor_mass_kg=`) into the
    # FRF file's processing line, with the window and the rejected-impact count
    line = b"estimator=H1 averages=8 window=exp tau_s=0.2 sensor_mass_kg=0.004 rejected=10\n"
    assert produced.count(line) == 10  # 5 FRFs + 5 coherences
    # the values (not the bytes: the last printed digit may differ between CPUs) and every header
    _assert_frfs_close(read_frf(MEAS / "beam_fig4_frf.uff"), read_frf(out))
    ua, ub = read_uff(MEAS / "beam_fig4_frf.uff"), read_uff(out)
    assert [r.number for r in ua] == [r.number for r in ub]
    for x, y in zip(ua, ub):
        _assert_headers_close(x.header, y.header)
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
    sup = truth["supports"]
    assert truth["seed"] == 2026 and sup["x_supports_nominal_m"] == [0.05, 0.9144 - 0.05]
    # the files declare the nominal mount positions; the true ones are 1-2 mm away
    assert frf.metadata["nodes"][2][0] == pytest.approx(0.05) and frf.metadata["nodes"][4][0] == pytest.approx(0.8644)
    off = np.array(sup["x_supports_m"]) - np.array(sup["x_supports_nominal_m"])
    np.testing.assert_allclose(off, sup["support_offsets_m"], atol=1e-12)
    assert np.all((np.abs(off) >= 1e-3) & (np.abs(off) <= 2e-3))
    assert truth["beam"]["theory"]["name"] == "timoshenko" and sup["law"]["law"] == "fractional"
    assert truth["engine"].startswith("continuous")


def test_committed_frf_matches_the_true_structure_through_the_window_and_not_the_papers_model():
    """A_31 of the file against the true structure (continuous engine, same window); the paper's model is far off."""
    truth = json.loads((MEAS / "truth.json").read_text())
    frf = read_frf(MEAS / "beam_fig4_frf.uff").band(1.0, 3500.0)
    setup = S.measurement_setup()
    assert setup.transverse_law().to_dict() == truth["supports"]["law"]
    assert list(setup.x_supports()) == pytest.approx(truth["supports"]["x_supports_m"], abs=1e-12)
    one = setup.with_changes(points=(S.MeasurementPoint(3, 0.1, "w"),))
    tau = truth["frf_processing"]["exponential_tau_s"]
    model = S.model_frf(one, frf.f, tau=tau).data[:, 0, 0]
    meas = frf.get("3Z+", "1Z+")
    err = np.abs(meas - model) / np.abs(model)
    sel = frf.f > 20
    assert np.median(err[sel]) < 0.012, np.median(err[sel])
    coh = frf.coherence[:, 1, 0]
    assert np.median(coh[sel]) > 0.99
    # the error is the H1 noise: within 3 (median |z| of a complex Gaussian is 0.83) coherence-based
    # standard deviations sqrt((1 - coh) / (2 n_avg coh)) |H| at most lines
    sd = np.sqrt((1 - coh) / (2 * 8 * coh))
    assert np.median(err[sel] / sd[sel]) < 2.0
    # the paper's model of the same test (Euler beam, constant mounts with the true kbar and eta at
    # 100 Hz, declared positions) is many times worse where the mounts matter (20-600 Hz)
    low = (frf.f > 20) & (frf.f < 600)
    sup = truth["supports"]
    paper = S.HammerTestSetup(kbar=sup["kbar"], gamma=sup["gamma"], R=sup["R"], points=one.points)
    wrong = S.model_frf(paper, frf.f, tau=tau).data[:, 0, 0]
    assert np.median(np.abs(meas - wrong)[low] / np.abs(wrong)[low]) > 5 * np.median(err[low])
    # and a 10 % softer mount law is clearly worse too
    law = dict(sup["law"], k0=0.9 * sup["law"]["k0"])
    soft = S.model_frf(one.with_changes(support_law=law), frf.f, tau=tau).data[:, 0, 0]
    assert np.median(np.abs(meas - soft)[low] / np.abs(soft)[low]) > 3 * np.median(err[low])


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
            # the 4 g accelerometer at 3Z+ and the fit of heavily damped modes (eta up to 0.17) move the
            # frequency by a small share of the half-power bandwidth eta f
            assert abs(f_cor[k] / f_true[j] - 1) < max(1e-3, 0.02 * eta_true[j]), (f_cor[k], f_true[j])
            added = 2.0 / (2 * np.pi * f_true[j] * tau)
            assert eta_app[k] - eta_true[j] > 0.5 * added  # the window's bias, visible
            assert abs(eta_cor[k] / eta_true[j] - 1) < 0.03, (band, f_cor[k], eta_cor[k], eta_true[j])
