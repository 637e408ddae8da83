"""UFF <-> FRF: kind and SI units from the labels, coherence pairing, nodes, round trips, dataset 55 export."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import FRF
from ematk.errors import DataError
from ematk.io import UFFRecord, modes_to_uff55, read_frf, read_uff, write_frf, write_uff

G0, LBF, INCH = 9.80665, 4.4482216152605, 0.0254


def _frf_rec(resp, ref, y, x, num="m/s^2", den="N", spec=(12, 13), func=4, xunit="Hz"):
    h = {"func_type": func, "rsp_node": resp[0], "rsp_dir": resp[1], "ref_node": ref[0], "ref_dir": ref[1],
         "ordinate_axis_units_lab": num, "orddenom_axis_units_lab": den, "abscissa_axis_units_lab": xunit,
         "ordinate_spec_data_type": spec[0], "orddenom_spec_data_type": spec[1], "ord_data_type": 6}
    return UFFRecord(58, h, x=np.asarray(x, float), y=np.asarray(y))


F = np.arange(1.0, 11.0)
Y = (np.arange(10) + 1) * (1 - 0.5j)


@pytest.mark.parametrize(
    "num,den,kind,scale",
    [
        ("m/s^2", "N", "accelerance", 1.0),
        ("g", "lbf", "accelerance", G0 / LBF),
        ("g", "N", "accelerance", G0),
        ("mm/s", "N", "mobility", 1e-3),
        ("in/s", "lbf", "mobility", INCH / LBF),
        ("in", "lbf", "receptance", INCH / LBF),
        ("mm", "N", "receptance", 1e-3),
        ("m/s²/N", "NONE", "accelerance", 1.0),
        ("(1/N)*(m/s²)", "NONE", "accelerance", 1.0),
        ("g/N", "", "accelerance", G0),
        ("m/(N s)", "NONE", "mobility", 1.0),
    ],
)
def test_kind_and_si_scale_from_labels(tmp_path, num, den, kind, scale):
    p = tmp_path / "u.uff"
    write_uff(p, [_frf_rec((2, 3), (1, 3), Y, F, num=num, den=den, spec=(1, 0))])
    frf = read_frf(p)
    assert frf.kind == kind
    np.testing.assert_allclose(frf.data[:, 0, 0], Y * scale, rtol=1e-12)
    assert frf.units["original"]["ordinate"] == num
    assert frf.units["data"] == {"accelerance": "m/s^2/N", "mobility": "m/s/N", "receptance": "m/N"}[kind]


def test_spec_data_types_and_164_without_labels(tmp_path):
    units = UFFRecord(164, {"units_code": 9, "units_description": "mm N", "temp_mode": 2,
                            "length": 1000.0, "force": 1.0, "temp": 1.0, "temp_offset": 273.15})
    nodes = UFFRecord(15, {}, data={"node": np.array([2, 1]), "xyz": np.array([[1000.0, 0, 0], [0, 500.0, -250.0]])})
    p = tmp_path / "mm.uff"
    write_uff(p, [units, nodes, _frf_rec((2, 3), (1, 3), Y, F, num="NONE", den="NONE", spec=(11, 13))])
    frf = read_frf(p)
    assert frf.kind == "mobility"
    np.testing.assert_allclose(frf.data[:, 0, 0], Y / 1000.0, rtol=1e-12)  # mm/s per N -> m/s per N
    assert frf.metadata["nodes"] == {2: [1.0, 0.0, 0.0], 1: [0.0, 0.5, -0.25]}


def test_unknown_units_need_kind(tmp_path):
    p = tmp_path / "k.uff"
    write_uff(p, [_frf_rec((2, 3), (1, 3), Y, F, num="NONE", den="NONE", spec=(0, 0))])
    with pytest.raises(DataError, match="kind="):
        read_frf(p)
    frf = read_frf(p, kind="receptance")
    assert frf.kind == "receptance"
    np.testing.assert_array_equal(frf.data[:, 0, 0], Y)


def test_matrix_assembly_and_coherence_pairing(tmp_path):
    recs = [
        _frf_rec((1, 3), (10, 3), Y, F),
        _frf_rec((2, -3), (10, 3), 2 * Y, F),
        _frf_rec((1, 3), (11, 1), 3 * Y, F),
        _frf_rec((2, -3), (10, 3), np.arange(10) / 16, F, num="NONE", den="NONE", spec=(0, 0), func=6),
        _frf_rec((5, 3), (10, 3), np.linspace(0, 1, 10), F, num="NONE", den="NONE", spec=(0, 0), func=1),
    ]
    recs[3].header["ord_data_type"] = 4
    p = tmp_path / "m.uff"
    write_uff(p, recs)
    frf = read_frf(p)
    assert [str(d) for d in frf.response] == ["1Z+", "2Z-"]
    assert [str(d) for d in frf.reference] == ["10Z+", "11X+"]
    np.testing.assert_array_equal(frf.get("2Z-", "10Z+"), 2 * Y)
    np.testing.assert_array_equal(frf.get("1Z+", "11X+"), 3 * Y)
    assert np.all(np.isnan(frf.data[:, 1, 1])) and frf.metadata["missing"] == ["2Z-/11X+"]
    np.testing.assert_array_equal(frf.coherence[:, 1, 0], np.arange(10) / 16)
    assert np.all(np.isnan(frf.coherence[:, 0, 0]))


def test_inconsistent_frfs_are_refused(tmp_path):
    p = tmp_path / "x.uff"
    write_uff(p, [_frf_rec((1, 3), (10, 3), Y, F), _frf_rec((2, 3), (10, 3), Y, F + 0.5)])
    with pytest.raises(DataError, match="different frequency axis"):
        read_frf(p)
    write_uff(p, [_frf_rec((1, 3), (10, 3), Y, F), _frf_rec((1, 3), (10, 3), Y, F)])
    with pytest.raises(DataError, match="both hold"):
        read_frf(p)
    write_uff(p, [_frf_rec((1, 3), (10, 3), Y, F), _frf_rec((2, 3), (10, 3), Y, F, num="m/s")])
    with pytest.raises(DataError, match="different kinds"):
        read_frf(p)


def _frf(seed=0, n_f=397):
    rng = np.random.default_rng(seed)
    f = np.linspace(1.0, 100.0, n_f)  # spacing 0.25 exactly
    f[1:] += rng.uniform(0, 0.01, n_f - 1)  # uneven
    data = rng.standard_normal((n_f, 2, 2)) + 1j * rng.standard_normal((n_f, 2, 2))
    coh = rng.uniform(0, 1, (n_f, 2, 2))
    return FRF(f, data * 1e-3, ["1Z+", "3X-"], ["1Z+", "7Y+"], kind="mobility", coherence=coh,
               metadata={"name": "hammer test µ²", "nodes": {1: [0.0, 0.1, 0.2], 3: [1.5, -2.0, 0.0], 7: [0, 0, 1]}})


def test_write_read_frf_binary_is_lossless(tmp_path):
    frf = _frf()
    p = tmp_path / "b.uff"
    write_frf(p, frf, binary=True)
    back = read_frf(p)
    assert back == frf  # f, data, coherence, DOFs, kind bit for bit
    assert back.metadata["name"] == "hammer test µ²"
    assert back.metadata["nodes"] == {1: [0.0, 0.1, 0.2], 3: [1.5, -2.0, 0.0], 7: [0.0, 0.0, 1.0]}
    assert [r.number for r in read_uff(p)][:3] == [151, 164, 15]


def test_write_read_frf_ascii_at_printed_precision(tmp_path):
    frf = _frf(1)
    p = tmp_path / "a.uff"
    write_frf(p, frf)
    back = read_frf(p)
    np.testing.assert_allclose(back.data, frf.data, rtol=5e-13, atol=0)
    np.testing.assert_allclose(back.coherence, frf.coherence, rtol=5e-13, atol=0)
    np.testing.assert_allclose(back.f, frf.f, rtol=5e-6, atol=0)  # uneven abscissa is E13.5
    p2 = tmp_path / "a2.uff"
    write_frf(p2, back)
    again = read_frf(p2)
    assert again == back  # the printed values are a fixed point


def test_even_axis_written_even_only_when_exact(tmp_path):
    f = np.arange(4097) * 0.78125
    frf = FRF(f, np.ones(4097) * (1 + 1j), ["1Z+"], ["1Z+"])
    p = tmp_path / "e.uff"
    write_frf(p, frf)
    rec = [r for r in read_uff(p) if r.number == 58][0]
    assert rec.header["abscissa_spacing"] == 1
    np.testing.assert_array_equal(rec.x, f)
    f2 = np.arange(10) * 0.1953125  # 0.1953125 needs 7 digits: written uneven
    write_frf(p, FRF(f2, np.ones(10), ["1Z+"], ["1Z+"]), binary=True)
    rec = [r for r in read_uff(p) if r.number == 58][0]
    assert rec.header["abscissa_spacing"] == 0
    np.testing.assert_array_equal(rec.x, f2)


def test_write_frf_refuses_its_input(tmp_path):
    p = tmp_path / "in.uff"
    write_frf(p, _frf())
    frf = read_frf(p)
    before = p.read_bytes()
    with pytest.raises(DataError, match="input"):
        write_frf(p, frf)
    with pytest.raises(DataError, match="input"):
        write_frf(tmp_path / "." / "in.uff", frf.band(2.0, 50.0))
    assert p.read_bytes() == before


def test_modes_to_uff55_round_trip(tmp_path):
    f_hz = np.array([12.5, 80.25])
    eta = np.array([0.02, 0.005])
    shapes = np.array([[1.0 + 0.1j, 0.5], [-0.25j, 1.0], [0.75, -0.5 + 0.5j]])
    recs = modes_to_uff55(f_hz, eta, shapes, ["1Z+", "2Z+", "2X-"], name="beam")
    p = tmp_path / "modes.uff"
    write_uff(p, recs)
    back = read_uff(p)
    assert [r.number for r in back] == [55, 55]
    for m, r in enumerate(back):
        assert r.header["analysis_type"] == 3 and r.header["mode_n"] == m + 1
        np.testing.assert_array_equal(r.data["node"], [1, 2])
        v = r.data["values"]
        np.testing.assert_allclose(v[0], [0, 0, shapes[0, m]], rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(v[1], [-shapes[2, m], 0, shapes[1, m]], rtol=1e-5, atol=1e-6)
        s = r.header["eig"]
        # s = i omega sqrt(1 + i eta): s^2 = -omega^2 (1 + i eta)
        lam2 = -(s**2)
        omega = 2 * np.pi * f_hz[m]
        np.testing.assert_allclose(lam2.real, omega**2, rtol=2e-5)
        np.testing.assert_allclose(lam2.imag / lam2.real, eta[m], rtol=2e-4)
    with pytest.raises(DataError):
        modes_to_uff55(f_hz, eta, shapes[:2], ["1Z+", "2Z+", "2X-"])


def test_fixed_dates_give_identical_bytes(tmp_path):
    frf = _frf(2)
    write_frf(tmp_path / "a.uff", frf, date="01-Jan-26", time_of_day="12:00:00")
    write_frf(tmp_path / "b.uff", frf, date="01-Jan-26", time_of_day="12:00:00")
    assert (tmp_path / "a.uff").read_bytes() == (tmp_path / "b.uff").read_bytes()
    (h151,) = [r.header for r in read_uff(tmp_path / "a.uff") if r.number == 151]
    assert h151["date_file_written"] == "01-Jan-26" and h151["time_db_created"] == "12:00:00"


def test_processing_line_round_trips_the_exponential_window(tmp_path):
    """How an FRF was estimated (estimator, averages, exponential window) survives UFF: a later
    fit must know the window's time constant, since it adds 2/(omega tau) to every loss factor."""
    meta = {"name": "hammer", "estimator": "H1", "averages": 8,
            "window": {"response": "exponential", "exponential_tau_s": 0.2, "force": "rectangular"},
            "rejected_impacts": [{"index": 3}, {"index": 7}]}
    frf = FRF(F, Y, ["3Z+"], ["1Z+"], kind="accelerance", metadata=meta)
    p = tmp_path / "w.uff"
    write_frf(p, frf)
    assert read_uff(p)[-1].header["id4"] == "estimator=H1 averages=8 window=exp tau_s=0.2 rejected=2"
    back = read_frf(p)
    assert back.metadata["estimator"] == "H1" and back.metadata["averages"] == 8
    assert back.metadata["window"] == {"type": "exponential", "exponential_tau_s": 0.2}  # canonical form
    assert back.metadata["n_rejected_impacts"] == 2


def test_free_text_id_lines_of_other_programs_add_no_processing_metadata(tmp_path):
    p = tmp_path / "x.uff"
    rec = _frf_rec((3, 3), (1, 3), Y, F)
    rec.header.update(id1="run 12", id4="window=Hanning averages=ten")
    write_uff(p, [rec])
    meta = read_frf(p).metadata
    assert meta["window"] == {"type": "Hanning", "exponential_tau_s": None} and "averages" not in meta
    rec.header.update(id4="accelerometer 352C33 s/n 1234")
    write_uff(p, [rec])
    meta = read_frf(p).metadata
    assert "window" not in meta and "estimator" not in meta


def test_processing_line_round_trips_the_accelerometer_mass(tmp_path):
    """The roving accelerometer's mass survives UFF (ID line 4 ``sensor_mass_kg=``): a model of the
    test must load each response point with it.  The line stays within 80 characters; when all
    tokens do not fit, the informational ``rejected=`` count goes first, never the mass or window."""
    from ematk.io.uff_frf import parse_processing_line, processing_line

    meta = {"estimator": "H1", "averages": 8, "window": {"response": "exponential", "exponential_tau_s": 0.2},
            "rejected_impacts": [{"index": 3}, {"index": 7}], "accelerometer_mass_kg": 0.004}
    line = processing_line(meta)
    assert line == "estimator=H1 averages=8 window=exp tau_s=0.2 sensor_mass_kg=0.004 rejected=2"
    assert len(line) <= 80
    assert parse_processing_line(line)["accelerometer_mass_kg"] == 0.004
    frf = FRF(F, Y, ["3Z+"], ["1Z+"], kind="accelerance", metadata=meta)
    p = tmp_path / "m.uff"
    write_frf(p, frf)
    assert read_uff(p)[-1].header["id4"] == line
    back = read_frf(p)
    assert back.metadata["accelerometer_mass_kg"] == 0.004
    assert back.metadata["window"] == {"type": "exponential", "exponential_tau_s": 0.2}  # canonical form
    # room enough: every token is kept
    short = {"window": meta["window"], "accelerometer_mass_kg": 0.0125, "rejected_impacts": [1]}
    assert processing_line(short) == "window=exp tau_s=0.2 sensor_mass_kg=0.0125 rejected=1"
    assert parse_processing_line(processing_line(short))["accelerometer_mass_kg"] == 0.0125
    # never longer than 80 characters, never a cut token
    long = dict(meta, estimator="H1" * 20, averages=123456789, accelerometer_mass_kg=0.00412345678)
    line = processing_line(long)
    assert len(line) <= 80 and "sensor_mass_kg=0.00412346" in line and "tau_s=0.2" in line
    assert all("=" in t for t in line.split())
    # malformed or negative masses of other programs' lines are ignored, not guessed
    assert "accelerometer_mass_kg" not in parse_processing_line("sensor_mass_kg=4g")
    assert "accelerometer_mass_kg" not in parse_processing_line("sensor_mass_kg=-0.004")
