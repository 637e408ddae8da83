"""``ematk frf``: record grouping rules and error handling."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.cli import main
from ematk.commands.frf import parse_window, records_to_runs
from ematk.errors import DataError
from ematk.io import UFFRecord, read_frf, write_uff

from ._synth import example_system, impacts

FS = 4096.0


def _time_records(force, resp, *, seq=True, force_label="N", spec=13, resp_label="g", lc=1):
    recs = []
    inc = 1.0 / FS
    for i in range(force.shape[0]):
        base = {"func_type": 1, "ver_num": i + 1 if seq else 0, "load_case_id": lc, "ref_node": 1, "ref_dir": 3,
                "abscissa_min": -0.01, "abscissa_inc": inc, "abscissa_spacing": 1, "ord_data_type": 4,
                "abscissa_axis_units_lab": "s"}
        recs.append(UFFRecord(58, dict(base, rsp_node=1, rsp_dir=3, ordinate_spec_data_type=spec,
                                       ordinate_axis_units_lab=force_label), y=force[i]))
        for c in range(resp.shape[1]):
            recs.append(UFFRecord(58, dict(base, rsp_node=2 + c, rsp_dir=3, ordinate_spec_data_type=12,
                                           ordinate_axis_units_lab=resp_label), y=resp[i, c] / 9.80665))
    return recs


def test_grouping_units_and_pre_trigger():
    force, resp, _ = impacts(example_system(), 4, np.random.default_rng(0), force_noise=1e-4, response_noise=1e-3)
    runs = records_to_runs(_time_records(force, resp))
    assert len(runs) == 1
    r = runs[0]
    assert r["reference"] == "1Z+" and r["responses"] == ["2Z+", "3Z+"] and r["kind"] == "accelerance"
    assert r["fs"] == pytest.approx(FS) and r["pre_trigger"] == pytest.approx(0.01)
    np.testing.assert_allclose(r["response"], resp)  # g -> m/s^2
    # without sequence numbers: file order; a force found by its unit label alone
    runs2 = records_to_runs(_time_records(force, resp, seq=False, spec=0, force_label="lbf"))
    np.testing.assert_allclose(runs2[0]["force"], force * 4.4482216152605)


def test_cli_writes_frf_and_reports_rejections(tmp_path, capsys):
    force, resp, _ = impacts(example_system(), 6, np.random.default_rng(1), force_noise=1e-5, response_noise=1e-4,
                             double_hits=(2,))
    src = tmp_path / "t.uff"
    write_uff(src, _time_records(force, resp))
    out = tmp_path / "f.uff"
    assert main(["frf", str(src), "-o", str(out), "--estimator", "H1", "--f-max", "1600"]) == 0
    text = capsys.readouterr().out
    assert "#2: double_hit" in text
    frf = read_frf(out)
    assert frf.n_out == 2 and frf.coherence is not None and frf.f[-1] == 1600.0
    exact = example_system().accelerance(frf.f).T
    sel = frf.f > 20
    assert np.median(np.abs(frf.data[sel, :, 0] - exact[sel]) / np.abs(exact[sel])) < 0.01


def test_cli_errors(tmp_path, capsys):
    force, resp, _ = impacts(example_system(), 2, np.random.default_rng(1))
    src = tmp_path / "t.uff"
    write_uff(src, _time_records(force, resp))
    assert main(["frf", str(src), "-o", str(tmp_path / "o.uff"), "--window", "hann"]) == 2
    assert "exp:TAU" in capsys.readouterr().err
    assert main(["frf", str(src), "-o", str(src)]) == 2  # never overwrite the input
    capsys.readouterr()
    no_force = [r for r in _time_records(force, resp) if r.header["rsp_node"] != 1]
    write_uff(tmp_path / "n.uff", no_force)
    assert main(["frf", str(tmp_path / "n.uff"), "-o", str(tmp_path / "o.uff")]) == 2
    assert "no force record" in capsys.readouterr().err
    assert parse_window("exp:0.25") == 0.25 and parse_window("none") is None
    with pytest.raises(DataError):
        parse_window("exp:-1")


def test_cli_reads_csv_time_records(tmp_path, capsys):
    force, resp, _ = impacts(example_system(), 4, np.random.default_rng(3), force_noise=1e-5, response_noise=1e-4)
    t = -0.01 + np.arange(force.shape[1]) / FS
    cols = [t]
    for i in range(4):
        cols += [force[i], resp[i, 0]]
    table = np.column_stack(cols)
    src = tmp_path / "t.csv"
    src.write_text("t_s," + ",".join(f"force_{i},acc_{i}" for i in range(4)) + "\n"
                   + "\n".join(",".join(f"{v:.12e}" for v in row) for row in table) + "\n")
    out = tmp_path / "f.uff"
    assert main(["frf", str(src), "-o", str(out), "--f-max", "1600", "--json"]) == 0
    frf = read_frf(out)
    assert [str(d) for d in frf.response] == ["2Z+"] and [str(d) for d in frf.reference] == ["1Z+"]
    exact = example_system().accelerance(frf.f)[0]
    sel = frf.f > 20
    assert np.median(np.abs(frf.data[sel, 0, 0] - exact[sel]) / np.abs(exact[sel])) < 0.01


@pytest.mark.parametrize("resp_label, force_label, bad", [("g's", "N", "g's"), ("V", "N", "V"), ("g", "V", "V"),
                                                          ("g", "Pa", "Pa")])
def test_unknown_or_wrong_unit_labels_of_time_records_are_errors(resp_label, force_label, bad):
    """Issue 16 row 3: a response labelled ``g's`` or ``V`` (or a force in ``V``/``Pa``) was read at scale 1
    without a word; now it is an error naming the label, the file and the dataset."""
    force, resp, _ = impacts(example_system(), 2, np.random.default_rng(1), force_noise=1e-4, response_noise=1e-3)
    recs = _time_records(force, resp, resp_label=resp_label, force_label=force_label)
    with pytest.raises(DataError, match=rf"{bad!r}.*lab.txt|lab.txt.*{bad!r}") as exc:
        records_to_runs(recs, source="lab.txt")
    assert "dataset" in str(exc.value)


def test_mg_response_label_is_a_thousandth_of_g():
    force, resp, _ = impacts(example_system(), 2, np.random.default_rng(2), force_noise=1e-4, response_noise=1e-3)
    runs = records_to_runs(_time_records(force, resp * 1e3, resp_label="mg"))
    np.testing.assert_allclose(runs[0]["response"], resp)  # mg -> m/s^2 (the records hold resp*1e3/g0 mg)
