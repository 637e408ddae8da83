"""CSV DOF labels and the real-valued (coherence) layout; file-system errors as DataError; messages."""

from __future__ import annotations

import errno
import json
from pathlib import Path

import numpy as np
import pytest

from ematk import FRF
from ematk.cli import main
from ematk.dof import DOF
from ematk.errors import DataError, FormatError
from ematk.io import (
    UFFRecord,
    atomic_path,
    atomic_write,
    file_size,
    make_dir,
    read_csv_coherence,
    read_csv_frf,
    read_frf,
    read_uff,
    write_bytes,
    write_uff,
)
from ematk.io import format_csv_frf as frf_csv

F = np.arange(0.0, 40.0, 2.5)
RESP = ["1Z+", "3Z-", "7X+"]
REF = ["1Z+", "12RY-"]


def _frf(seed=0):
    rng = np.random.default_rng(seed)
    data = rng.standard_normal((F.size, 3, 2)) + 1j * rng.standard_normal((F.size, 3, 2))
    coh = rng.uniform(0.0, 1.0, (F.size, 3, 2))
    return FRF(F, data, RESP, REF, kind="accelerance", coherence=coh)


def test_frf_csv_labels_and_data_round_trip(tmp_path):
    """The writer of ``ematk simulate`` (%.6e) -> read_csv_frf: DOFs from the header, data to 6 digits."""
    frf = _frf()
    p = tmp_path / "a.csv"
    p.write_bytes(frf_csv(frf, frf.data, "A"))
    assert p.read_text().splitlines()[0].split(",")[1] == "A 1Z+/1Z+ re"
    back = read_csv_frf(p)
    assert [str(d) for d in back.response] == RESP and [str(d) for d in back.reference] == REF
    assert back.shape == frf.shape and back.metadata["layout"] == "real_imag"
    np.testing.assert_allclose(back.data, frf.data, rtol=1e-5, atol=0)
    np.testing.assert_array_equal(back.f, F)
    # explicit labels still win
    again = read_csv_frf(p, response=[f"{k}Y+" for k in range(1, 7)], reference="9Z+")
    assert again.shape == (F.size, 6, 1) and str(again.response[5]) == "6Y+"


def test_coherence_csv_real_layout(tmp_path):
    frf = _frf(1)
    p = tmp_path / "coh.csv"
    p.write_bytes(frf_csv(frf, frf.coherence, "coherence"))
    c = read_csv_coherence(p)
    assert c.response == tuple(DOF.parse(r) for r in RESP) and c.reference == tuple(DOF.parse(r) for r in REF)
    np.testing.assert_array_equal(c.f, F)
    assert c.coherence.shape == frf.shape and c.coherence.dtype == float
    np.testing.assert_allclose(c.coherence, frf.coherence, rtol=1e-5, atol=1e-300)
    attached = frf.replace(coherence=c.coherence)
    np.testing.assert_allclose(attached.coherence, frf.coherence, rtol=1e-5)
    with pytest.raises(FormatError, match="read_csv_coherence") as exc:
        read_csv_frf(p)
    assert str(exc.value).startswith(str(p))


def test_missing_pair_is_nan_and_duplicates_or_mismatched_pairs_fail(tmp_path):
    p = tmp_path / "sparse.csv"
    p.write_text("f_hz,H 1Z+/1Z+ re,H 1Z+/1Z+ im,H 2Z+/3X+ re,H 2Z+/3X+ im\n1,1,2,3,4\n2,5,6,7,8\n")
    frf = read_csv_frf(p)
    assert [str(d) for d in frf.response] == ["1Z+", "2Z+"] and [str(d) for d in frf.reference] == ["1Z+", "3X+"]
    np.testing.assert_array_equal(frf.get("1Z+", "1Z+"), [1 + 2j, 5 + 6j])
    np.testing.assert_array_equal(frf.get("2Z+", "3X+"), [3 + 4j, 7 + 8j])
    assert np.all(np.isnan(frf.get("2Z+", "1Z+"))) and np.all(np.isnan(frf.get("1Z+", "3X+")))
    dup = tmp_path / "dup.csv"
    dup.write_text("f_hz,H 1Z+/1Z+ re,H 1Z+/1Z+ im,H 1Z+/1Z+ re,H 1Z+/1Z+ im\n1,1,2,3,4\n")
    with pytest.raises(FormatError, match="two columns hold the channel 1Z\\+/1Z\\+"):
        read_csv_frf(dup)
    odd = tmp_path / "odd.csv"
    odd.write_text("f_hz,H 1Z+/1Z+ re,H 2Z+/1Z+ im\n1,1,2\n")
    with pytest.raises(FormatError, match="name different channels"):
        read_csv_frf(odd)


def test_names_without_dof_tokens_keep_the_numbered_labels(tmp_path):
    p = tmp_path / "units.csv"
    p.write_text("f [Hz],H m/s^2/N re,H m/s^2/N im,G re,G im\n1,1,2,3,4\n2,5,6,7,8\n")
    frf = read_csv_frf(p)
    assert [str(d) for d in frf.response] == ["1+", "2+"] and [str(d) for d in frf.reference] == ["1+"]
    np.testing.assert_array_equal(frf.data[:, 1, 0], [3 + 4j, 7 + 8j])


def test_info_lists_both_csv_layouts(tmp_path, capsys):
    frf = _frf(2)
    a, c = tmp_path / "a.csv", tmp_path / "c.csv"
    a.write_bytes(frf_csv(frf, frf.data, "A"))
    c.write_bytes(frf_csv(frf, frf.coherence, "coherence"))
    for path, function in ((a, "frf"), (c, "coherence")):
        assert main(["info", str(path), "--json"]) == 0
        ds = json.loads(capsys.readouterr().out)["datasets"]
        assert [d["function"] for d in ds] == [function] * 6
        assert [(d["response"], d["reference"]) for d in ds] == [(r, f) for f in REF for r in RESP]
        assert all(d["n"] == F.size and d["x_max"] == F[-1] for d in ds)


def test_csv_error_messages_show_the_token_not_a_numpy_repr(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("f_hz,H re,H im\n1,1.5,2\n2,1.699710e,3\n")
    with pytest.raises(FormatError) as exc:
        read_csv_frf(p)
    msg = str(exc.value)
    assert "'1.699710e' is not a finite number" in msg and "np.str_" not in msg and "line 3" in msg
    q = tmp_path / "badc.txt"
    q.write_text("(1+2j)\n(3+x4j)\n")
    with pytest.raises(FormatError) as exc:
        read_csv_frf(q, f0=0.0, df=1.0)
    assert "'(3+x4j)' is not a complex number" in str(exc.value) and "np.str_" not in str(exc.value)


# ------------------------------------------------------------------ write failures
def test_atomic_writers_raise_data_error_naming_path_and_reason(tmp_path):
    target = tmp_path / "missing_dir" / "x.uff"
    for opener in (atomic_write, atomic_path):
        with pytest.raises(DataError, match="No such file or directory") as exc:
            with opener(target):
                pass
        assert str(target) in str(exc.value)
    with pytest.raises(DataError, match="does not exist") as exc:
        write_bytes(target, b"x")
    assert str(target) in str(exc.value)
    with pytest.raises(DataError, match="cannot write") as exc:
        write_uff(target, [])
    assert str(target) in str(exc.value)


def test_oserror_while_writing_keeps_the_old_file(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(DataError, match="No space left on device") as exc:
        with atomic_write(target) as fh:
            fh.write(b"new")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert str(target) in str(exc.value) and isinstance(exc.value.__cause__, OSError)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bin"]  # no temporary file left


def test_make_dir_and_file_size(tmp_path):
    d = make_dir(tmp_path / "a" / "b")
    assert d.is_dir() and make_dir(d) == d  # exist_ok
    (d / "f").write_bytes(b"12345")
    assert file_size(d / "f") == 5
    blocker = tmp_path / "file"
    blocker.write_bytes(b"")
    with pytest.raises(DataError, match="cannot create folder") as exc:
        make_dir(blocker / "sub")
    assert str(blocker / "sub") in str(exc.value) and "Not a directory" in str(exc.value)
    with pytest.raises(DataError, match="No such file"):
        file_size(tmp_path / "nope")


def test_cli_write_failures_exit_2_without_traceback(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_bytes(b"")
    assert main(["simulate", "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert "cannot create folder" in err and str(blocker / "sub") in err and "Traceback" not in err
    src = Path(__file__).resolve().parents[2] / "measurements" / "beam_fig4_time.uff"
    out = tmp_path / "no_such_dir" / "x.uff"
    code = main(["frf", str(src), "-o", str(out), "--window", "exp:0.2", "--f-max", "200"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert f"cannot write {str(out)!r}: No such file or directory" in err


# ------------------------------------------------------------------ messages
def test_unknown_frf_units_name_file_and_dataset(tmp_path):
    h = {"func_type": 4, "rsp_node": 2, "rsp_dir": 3, "ref_node": 1, "ref_dir": 3, "ord_data_type": 6,
         "ordinate_axis_units_lab": "furlong", "orddenom_axis_units_lab": "fortnight"}
    good = dict(h, ordinate_axis_units_lab="m/s^2", orddenom_axis_units_lab="N", rsp_node=3)
    x = np.arange(1.0, 5.0)
    p = tmp_path / "units.uff"
    write_uff(p, [UFFRecord(58, good, x=x, y=x * 1j), UFFRecord(58, h, x=x, y=x * 1j)])
    with pytest.raises(DataError, match="unknown unit 'furlong'") as exc:
        read_frf(p)
    assert str(exc.value).startswith(f"{p}, dataset 1: ")
    with pytest.warns(UserWarning, match="dataset 1: unit label 'furlong'"):
        with pytest.raises(DataError, match="cannot tell the FRF kind") as exc:
            read_frf(p, strict=False)
    assert str(exc.value).startswith(f"{p}: dataset 1: ")


def test_point_count_error_says_how_to_read_anyway(pyuff_data, capsys):
    path = pyuff_data / "dataset_milestone_in_header.uff"
    for headers_only in (True, False):
        with pytest.raises(FormatError, match="point count disagrees") as exc:
            read_uff(path, headers_only=headers_only)
        assert "strict=False" in str(exc.value) and "--lenient" in str(exc.value)
    assert main(["info", str(path)]) == 2
    assert "--lenient" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["info", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "--lenient" in help_text and "exit code 2" in help_text and "strict=False" in help_text


# ------------------------------------------------------------------ dataset 55 digits
def test_uff55_reexport_keeps_the_seven_digits_of_a_third_party_file(pyuff_data, tmp_path):
    src = pyuff_data / "uff55 sample_test record10.uff"
    (rec,) = read_uff(src)
    out = tmp_path / "again.uff"
    write_uff(out, [rec])
    (back,) = read_uff(out)
    assert back.header["real_values"] == rec.header["real_values"]  # exact: -0.1111111 stays
    assert back.header["eig"] == complex(-0.1111111, 41.11111)
    np.testing.assert_array_equal(back.data["values"], rec.data["values"])
    # the data lines are the source's, character for character (13-column fields that touch)
    src_lines = [s for s in src.read_text().splitlines() if "E+" in s or "E-" in s]
    out_lines = [s for s in out.read_text().splitlines() if "E+" in s or "E-" in s]
    assert out_lines == src_lines
    import pyuff  # an independent fixed-width reader

    d = pyuff.UFF(str(out)).read_sets(0)
    assert d["eig"] == complex(-0.1111111, 41.11111)
    np.testing.assert_array_equal(d["node_nums"], [111111, 60101])
    np.testing.assert_array_equal(d["r3"], rec.data["values"][:, 2])


def test_uff55_values_too_wide_for_e13_6_fall_back_to_e13_5(tmp_path):
    vals = np.array([[-1.234567891e-150, 2.5e120, -0.1234567891]])
    rec = UFFRecord(55, {"analysis_type": 2, "int_values": [1, 1], "real_values": [0.0]},
                    data={"node": np.array([7]), "values": vals})
    out = tmp_path / "wide.uff"
    write_uff(out, [rec])
    line = out.read_text().splitlines()[-2]
    assert line == "-1.23457E-1502.500000E+120-1.234568E-01"  # 13 columns each
    (back,) = read_uff(out)
    np.testing.assert_array_equal(back.data["values"], [[-1.23457e-150, 2.5e120, -0.1234568]])
