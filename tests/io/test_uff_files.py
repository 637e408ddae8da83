"""Every third-party file in ../shared/data/pyuff reads; values equal pyuff's where pyuff is right."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyuff  # test oracle, part of the test extras

from ematk.errors import FormatError
from ematk.io import read_frf, read_uff
from ematk.io.uff import READ_DATASETS

UFF_FILES = [
    "Sample_UFF58_ascii.uff",
    "TestLab 161 164 18 15 82.uff",
    "heat_engine_housing.uff",
    "mesh_Oros-modal_uff15_uff2412.uff",
    "non_ascii_header.uff",
    "sample_dataset58_psd.uff",
    "time-history-not-all-columns-filled.uff",
    "uff55 sample_test record10.uff",
    "uff55_translation.uff",
]


def _pyuff_sets(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sets = pyuff.UFF(str(path)).read_sets()
    return [sets] if isinstance(sets, dict) else sets


def test_data_folder_is_complete(pyuff_data):
    have = {p.name for p in pyuff_data.glob("*.uff")}
    assert set(UFF_FILES) | {"dataset_milestone_in_header.uff"} == have


@pytest.mark.parametrize("name", UFF_FILES)
def test_file_reads_and_matches_pyuff(pyuff_data, name):
    path = pyuff_data / name
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ours = read_uff(path)
    theirs = [d for d in _pyuff_sets(path) if d["type"] in READ_DATASETS]
    assert [r.number for r in ours] == [d["type"] for d in theirs]
    assert not caught  # every dataset of these files is read (2412 / 2414: tests/io/test_uff_fe_datasets.py)
    for a, b in zip(ours, theirs):
        if a.number == 58:
            np.testing.assert_array_equal(a.x, b["x"])
            np.testing.assert_array_equal(a.y, b["data"])
            assert a.header["num_pts"] == b["num_pts"] == a.y.size
            for key in ("func_type", "rsp_node", "rsp_dir", "ref_node", "ref_dir", "ord_data_type"):
                assert a.header[key] == b[key], key
        elif a.number in (15, 2411):
            np.testing.assert_array_equal(a.data["node"], np.asarray(b["node_nums"]))
            np.testing.assert_array_equal(a.data["xyz"], np.c_[b["x"], b["y"], b["z"]])
        elif a.number == 55:
            np.testing.assert_array_equal(a.data["node"], b["node_nums"])
            np.testing.assert_array_equal(a.data["values"], np.c_[b["r1"], b["r2"], b["r3"]])
        elif a.number == 18:
            np.testing.assert_array_equal(a.data["origin"], b["ref_o"])
            np.testing.assert_array_equal(a.data["x_point"], b["x_point"])
            np.testing.assert_array_equal(a.data["xz_point"], b["xz_point"])
            assert a.data["name"] == b["cs_name"]
        elif a.number in (151, 164):
            for k, v in a.header.items():
                if isinstance(b[k], str):
                    assert v == b[k], k
                else:
                    assert float(v or 0) == float(b[k]), k
        elif a.number == 82:
            n = a.header["n_nodes"]
            np.testing.assert_array_equal(a.data["nodes"], np.asarray(b["nodes"])[:n])
            # pyuff keeps the zero padding of the last line; the declared count is what we keep
            assert not np.any(np.asarray(b["nodes"])[n:])


def test_non_ascii_units_latin1(pyuff_data):
    """Latin-1 byte 0xB2 is a superscript two; pyuff turns it into U+FFFD."""
    (psd,) = read_uff(pyuff_data / "sample_dataset58_psd.uff")
    assert psd.header["ordinate_axis_units_lab"] == "g²/Hz"
    assert psd.header["func_type"] == 9
    (theirs,) = _pyuff_sets(pyuff_data / "sample_dataset58_psd.uff")
    assert "\ufffd" in theirs["ordinate_axis_units_lab"]  # pyuff mangles it
    (frf,) = read_uff(pyuff_data / "non_ascii_header.uff")
    assert frf.header["ordinate_axis_units_lab"] == "(1/N)*(m/s²)"


def test_non_ascii_units_utf8(pyuff_data):
    """UTF-8 two-byte superscript two, in a file whose last data line is short."""
    (rec,) = read_uff(pyuff_data / "time-history-not-all-columns-filled.uff")
    assert rec.header["ordinate_axis_units_lab"] == "m/s²"
    assert rec.header["id1"] == "1x : m/s²"
    assert rec.y.size == 13 and rec.y[-1] == -5.84096


def test_testlab_geometry(pyuff_data):
    recs = read_uff(pyuff_data / "TestLab 161 164 18 15 82.uff")
    nodes = next(r for r in recs if r.number == 15)
    assert nodes.data["node"].tolist() == list(range(1, 37))
    np.testing.assert_array_equal(nodes.data["xyz"][0], [-2.4, -0.95, 0.0])
    traces = [r for r in recs if r.number == 82]
    assert [t.header["id"] for t in traces] == ["Massif", "Stator", "Dalle"]
    assert traces[0].data["nodes"].tolist() == [2, 5, 6, 3, 4, 1, 2, 3, 0]
    units = next(r for r in recs if r.number == 164)
    assert units.header["temp_offset"] == -273.15  # Fortran D exponent


def test_complex_mode_shape_record(pyuff_data):
    (rec,) = read_uff(pyuff_data / "uff55 sample_test record10.uff")
    h = rec.header
    assert h["analysis_type"] == 3 and h["mode_n"] == 1
    assert h["eig"] == complex(-0.1111111, 41.11111)  # fields that touch: "4.111111E+03-3.111111E+03"
    assert h["modal_a"] == complex(4111.111, -3111.111)
    assert rec.data["values"].dtype == complex
    np.testing.assert_array_equal(rec.data["node"], [111111, 60101])


def test_point_count_disagreeing_with_data_is_an_error(pyuff_data):
    """The file declares 2 508 876 points but holds 42 values: strict reading refuses."""
    path = pyuff_data / "dataset_milestone_in_header.uff"
    with pytest.raises(FormatError) as exc:
        read_uff(path)
    msg = str(exc.value)
    assert "dataset_milestone_in_header.uff" in msg and "dataset 0" in msg and "line 14" in msg
    assert "2508876" in msg
    # lenient mode reads the data that are there, with a warning, like pyuff
    with pytest.warns(UserWarning, match="2508876"):
        (rec,) = read_uff(path, strict=False)
    (theirs,) = _pyuff_sets(path)
    np.testing.assert_array_equal(rec.y, theirs["data"])
    np.testing.assert_array_equal(rec.x, theirs["x"])
    assert rec.header["num_pts"] == 42 and rec.header["num_pts_declared"] == 2508876
    assert rec.header["id1"].startswith("M.REDON")


def test_headers_only_does_not_parse_data(pyuff_data):
    (rec,) = read_uff(pyuff_data / "Sample_UFF58_ascii.uff", headers_only=True)
    assert rec.x is None and rec.y is None
    assert rec.header["num_pts"] == 79292


def test_read_frf_non_ascii(pyuff_data):
    frf = read_frf(pyuff_data / "non_ascii_header.uff")
    assert frf.kind == "accelerance"
    assert frf.units["data"] == "m/s^2/N"
    assert frf.units["original"]["ordinate"] == "(1/N)*(m/s²)"
    (rec,) = read_uff(pyuff_data / "non_ascii_header.uff")
    np.testing.assert_array_equal(frf.data[:, 0, 0], rec.y)
    np.testing.assert_array_equal(frf.f, rec.x)
