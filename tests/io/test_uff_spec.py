"""Spec-style fixtures (hand-written UFF texts) and write -> read round trips."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from ematk_io_fixtures import SPEC_OTHER

from ematk.errors import DataError, FormatError
from ematk.io import UFFRecord, format_uff, read_uff, write_uff
from ematk.io.uff import _parse_uff

REC6 = "    4         0    0         0 NONE               3   3 NONE               1   3"
REC8 = "        18    0    0    0 Frequency            Hz"
REC9 = "        12    0    0    0 Acceleration         g"
REC10 = "        13    0    0    0 Force                lbf"
REC11 = "         0    0    0    0 NONE                 NONE"


def _uff58(rec7: str, data: list[str], rec6: str = REC6) -> bytes:
    lines = ["    -1", "    58", "H1 test", "NONE", "14-Dec-26 12:00:00", "NONE", "NONE", rec6, rec7,
             REC8, REC9, REC10, REC11, *data, "    -1"]
    return ("\n".join(lines) + "\n").encode()


def test_case1_real_single_even():
    text = _uff58(
        "         2         8         1  1.00000E+01  2.50000E-01  0.00000E+00",
        ["  1.00000E+00 -2.00000E+00  3.00000E+00  4.00000E-01 -5.00000E+00  6.00000E-02",
         "  7.00000E+00  8.00000E+00"],
    )
    (r,) = _parse_uff(text)
    assert r.header["func_type"] == 4 and r.header["rsp_node"] == 3 and r.header["ref_dir"] == 3
    np.testing.assert_array_equal(r.y, [1.0, -2.0, 3.0, 0.4, -5.0, 0.06, 7.0, 8.0])
    np.testing.assert_array_equal(r.x, 10.0 + 0.25 * np.arange(8))
    assert r.header["ordinate_axis_units_lab"] == "g"
    assert r.header["orddenom_axis_units_lab"] == "lbf"


def test_case2_real_single_uneven():
    text = _uff58(
        "         2         3         0  0.00000E+00  0.00000E+00  0.00000E+00",
        ["  1.00000E+00 -2.00000E+00  3.50000E+00  4.00000E-01  8.00000E+00  6.00000E-02"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.x, [1.0, 3.5, 8.0])
    np.testing.assert_array_equal(r.y, [-2.0, 0.4, 0.06])


def test_case3_complex_single_even():
    text = _uff58(
        "         5         4         1  0.00000E+00  5.00000E-01  0.00000E+00",
        ["  1.00000E+00 -2.00000E+00  3.00000E+00  4.00000E-01 -5.00000E+00  6.00000E-02",
         "  7.00000E+00  8.00000E+00"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.y, [1 - 2j, 3 + 0.4j, -5 + 0.06j, 7 + 8j])
    np.testing.assert_array_equal(r.x, [0.0, 0.5, 1.0, 1.5])


def test_case4_complex_single_uneven():
    text = _uff58(
        "         5         3         0  0.00000E+00  0.00000E+00  0.00000E+00",
        ["  1.00000E+00  2.00000E+00 -3.00000E+00  2.00000E+00  5.00000E+00  6.00000E+00",
         "  4.00000E+00  8.00000E+00  9.00000E+00"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.x, [1.0, 2.0, 4.0])
    np.testing.assert_array_equal(r.y, [2 - 3j, 5 + 6j, 8 + 9j])


def test_case5_real_double_even():
    text = _uff58(
        "         4         5         1  0.00000E+00  1.00000E+00  0.00000E+00",
        ["  1.234567890123E+00 -2.000000000001E-03  3.000000000000E+10 -4.500000000000E-20",
         "  9.999999999999E+99"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.y, [1.234567890123, -2.000000000001e-3, 3e10, -4.5e-20, 9.999999999999e99])


def test_case6_real_double_uneven():
    text = _uff58(
        "         4         3         0  0.00000E+00  0.00000E+00  0.00000E+00",
        ["  1.00000E+00  1.234567890123E+00  2.00000E+00 -2.000000000001E-03",
         "  4.00000E+00  5.000000000000E-01"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.x, [1.0, 2.0, 4.0])
    np.testing.assert_array_equal(r.y, [1.234567890123, -2.000000000001e-3, 0.5])


def test_case7_complex_double_even():
    text = _uff58(
        "         6         3         1  2.00000E+00  2.00000E+00  0.00000E+00",
        ["  1.234567890123E+00 -2.000000000001E-03  3.000000000000E+10 -4.500000000000E-20",
         "  1.000000000000E+00  0.000000000000E+00"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.y, [1.234567890123 - 2.000000000001e-3j, 3e10 - 4.5e-20j, 1 + 0j])
    np.testing.assert_array_equal(r.x, [2.0, 4.0, 6.0])


def test_case8_complex_double_uneven():
    text = _uff58(
        "         6         2         0  0.00000E+00  0.00000E+00  0.00000E+00",
        ["  1.00000E+00  1.234567890123E+00 -2.000000000001E-03",
         "  3.00000E+00 -0.000000000000E+00  7.000000000000E+00"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.x, [1.0, 3.0])
    np.testing.assert_array_equal(r.y, [1.234567890123 - 2.000000000001e-3j, -0.0 + 7j])
    assert np.signbit(r.y[1].real)


def test_fortran_d_exponent_and_touching_fields():
    text = _uff58(
        "         2         3         1  0.00000E+00  1.00000E+00  0.00000E+00",
        ["-1.00000E-100  2.50000D+01-3.25000E+000"],
    )
    (r,) = _parse_uff(text)
    np.testing.assert_array_equal(r.y, [-1e-100, 25.0, -3.25])


def test_binary_58b_big_endian_single_complex_uneven():
    rec6 = REC6
    header = "\n".join(
        ["    -1",
         "    58b     2     2          11          36     0     0           0           0",
         "NONE", "NONE", "NONE", "NONE", "NONE", rec6,
         "         5         3         0  0.00000E+00  0.00000E+00  0.00000E+00",
         REC8, REC9, REC10, REC11]) + "\n"
    vals = np.array([1.0, 2.0, -3.0, 2.5, 5.0, 6.0, 4.0, 8.0, 9.0], dtype=">f4")
    blob = header.encode() + vals.tobytes() + b"    -1\n"
    (r,) = _parse_uff(blob)
    assert r.header["binary"] and r.header["byte_ordering"] == 2
    np.testing.assert_array_equal(r.x, [1.0, 2.5, 4.0])
    np.testing.assert_array_equal(r.y, [2 - 3j, 5 + 6j, 8 + 9j])




def test_other_datasets_spec_text():
    with pytest.warns(UserWarning, match=r"dataset 2477 \(dataset index 7\)"):
        recs = _parse_uff(SPEC_OTHER.encode(), "spec.uff")
    assert [r.number for r in recs] == [151, 164, 15, 2411, 82, 55, 2420]
    h151 = recs[0].header
    assert h151["model_name"] == "model" and h151["program"] == "program line"
    assert h151["date_db_created"] == "14-Dec-26" and h151["time_file_written"] == "12:00:02"
    h164 = recs[1].header
    assert h164["units_code"] == 5 and h164["units_description"] == "mm (milli newton)"
    assert (h164["length"], h164["force"], h164["temp"], h164["temp_offset"]) == (1000.0, 1000.0, 1.0, 273.15)
    np.testing.assert_array_equal(recs[2].data["xyz"], [[1000.0, 0.0, -250.0], [0.0, 500.0, 0.0]])
    assert recs[2].data["color"].tolist() == [11, 11]
    np.testing.assert_array_equal(recs[3].data["xyz"], [[1.0, 2.0, 3.0]])
    assert recs[4].data["nodes"].tolist() == [1, 2, 0] and recs[4].header["id"] == "line one"
    h55 = recs[5].header
    assert (h55["analysis_type"], h55["mode_n"], h55["f_hz"], h55["modal_damp_his"]) == (2, 7, 125.0, 0.02)
    np.testing.assert_array_equal(recs[5].data["values"], [[1.0, -2.0, 0.3], [-0.4, 5.0, 6.0]])
    m = recs[6].data["matrix"][0]
    np.testing.assert_array_equal(m, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0, 0]])
    assert recs[6].data["name"] == ["CS one"] and recs[6].header["part_name"] == "part"


def test_other_datasets_round_trip(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        recs = _parse_uff(SPEC_OTHER.encode())
    p = tmp_path / "o.uff"
    write_uff(p, recs)
    again = read_uff(p)
    assert [r.number for r in again] == [r.number for r in recs]
    for a, b in zip(recs, again):
        assert a.header == b.header, a.number
        for k, v in (a.data or {}).items():
            if isinstance(v, np.ndarray):
                np.testing.assert_array_equal(v, b.data[k])
            else:
                assert v == b.data[k]
    assert format_uff(again) == p.read_bytes()  # second write is byte-identical


def _record(t: int, even: bool, n: int, seed: int) -> UFFRecord:
    rng = np.random.default_rng(seed)
    is_complex = t in (5, 6)
    y = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)
    if is_complex:
        y = y + 1j * rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)
    x = 0.5 + 0.25 * np.arange(n) if even else np.cumsum(rng.uniform(0.1, 2.0, n))
    h = {"func_type": 4 if is_complex else 1, "rsp_node": 7, "rsp_dir": -2, "ref_node": 3, "ref_dir": 1,
         "ord_data_type": t, "id1": "round trip ²", "ordinate_axis_units_lab": "m/s²",
         "orddenom_axis_units_lab": "N", "abscissa_axis_units_lab": "Hz", "z_axis_value": 1.5}
    return UFFRecord(58, h, x=x, y=y)


@pytest.mark.parametrize(
    "t,even,binary,order,n",
    [(t, e, b, o, n) for t, e, (b, o), n in itertools.product(
        (2, 4, 5, 6), (True, False), ((False, None), (True, "<"), (True, ">")), (1, 7, 13))],
)
def test_58_round_trip(tmp_path, t, even, binary, order, n):
    rec = _record(t, even, n, seed=t * 100 + n)
    p = tmp_path / "r.uff"
    write_uff(p, [rec], binary=binary, byte_order=order)
    (back,) = read_uff(p)
    h = back.header
    assert h["binary"] is binary and h["ord_data_type"] == t and h["num_pts"] == n
    assert h["id1"] == "round trip ²" and h["ordinate_axis_units_lab"] == "m/s²"
    assert (h["rsp_node"], h["rsp_dir"], h["ref_node"], h["ref_dir"]) == (7, -2, 3, 1)
    assert h["abscissa_spacing"] == (1 if even else 0) or n == 1
    single = t in (2, 5)
    if binary:
        if single:
            exp_y = rec.y.astype(np.complex64 if t == 5 else np.float32).astype(rec.y.dtype)
            exp_x = rec.x.astype(np.float32).astype(float) if not even else rec.x
        else:
            exp_y, exp_x = rec.y, rec.x
        if even and n > 1:
            exp_x = rec.x  # 0.5 + 0.25 k is exact in E13.5
    else:
        fmt = "13.5E" if single else "20.12E"

        def printed(v):
            return np.array([float(format(a, fmt)) for a in v])

        exp_y = printed(rec.y.real) + 1j * printed(rec.y.imag) if t in (5, 6) else printed(rec.y)
        exp_x = rec.x if even else np.array([float(f"{a:13.5E}") for a in rec.x])
    np.testing.assert_array_equal(back.y, exp_y)
    np.testing.assert_array_equal(back.x, exp_x)
    # the read record writes back to the very same bytes
    assert format_uff([back]) == p.read_bytes()


def test_pyuff_reads_our_files_and_we_read_pyuffs(tmp_path):
    import pyuff
    rec = _record(6, True, 50, seed=1)
    for binary in (False, True):
        p = tmp_path / f"ours{binary}.uff"
        write_uff(p, [rec], binary=binary)
        (theirs,) = [pyuff.UFF(str(p)).read_sets()]
        np.testing.assert_array_equal(theirs["data"], read_uff(p)[0].y)
    q = tmp_path / "pyuff.uff"
    d = pyuff.prepare_58(func_type=4, rsp_node=2, rsp_dir=3, ref_node=1, ref_dir=3, data=rec.y, x=rec.x,
                         id1="pyuff", rsp_ent_name="NONE", ref_ent_name="NONE", abscissa_spacing=1,
                         abscissa_spec_data_type=18, ordinate_spec_data_type=12, orddenom_spec_data_type=13)
    pyuff.UFF(str(q)).write_sets(d, mode="overwrite")
    (ours,) = read_uff(q)
    np.testing.assert_array_equal(ours.y, np.array([float(f"{v:20.11e}") for v in rec.y.real])
                                  + 1j * np.array([float(f"{v:20.11e}") for v in rec.y.imag]))
    qb = tmp_path / "pyuffb.uff"
    d["binary"] = 1
    pyuff.UFF(str(qb)).write_sets(d, mode="add")  # pyuff's "overwrite" mode loses 58b data
    # pyuff writes n_bytes = 8 * num_pts for complex data (half the real count)
    with pytest.raises(FormatError, match="byte count disagrees"):
        read_uff(qb)
    with pytest.warns(UserWarning, match="declares 400 bytes"):
        (ours_b,) = read_uff(qb, strict=False)
    np.testing.assert_array_equal(ours_b.y, rec.y)


def test_writer_refuses_bad_records(tmp_path):
    rec = _record(4, True, 5, 0)
    bad = UFFRecord(58, dict(rec.header), x=rec.x, y=np.array([1.0, np.nan, 2.0, 3.0, 4.0]))
    with pytest.raises(DataError, match="NaN"):
        format_uff([bad])
    with pytest.raises(DataError, match="longer than 80"):
        format_uff([UFFRecord(58, {**rec.header, "id1": "x" * 81}, x=rec.x, y=rec.y)])
    with pytest.raises(DataError, match="not supported"):
        format_uff([UFFRecord(2429, {})])
    with pytest.raises(DataError, match="lacks"):
        format_uff([UFFRecord(2412, {})])  # written since issue 15, but not without its elements
    p = tmp_path / "keep.uff"
    p.write_bytes(b"old")
    with pytest.raises(DataError):
        write_uff(p, [bad])
    assert p.read_bytes() == b"old"  # failed write leaves the file alone
    assert not [q for q in tmp_path.iterdir() if q.name.startswith(".")]  # no temp file left
    with pytest.raises(DataError, match="exists"):
        write_uff(p, [rec], overwrite=False)


def test_crlf_line_ends_and_padded_lines(tmp_path):
    recs = [_record(6, True, 9, 1), _record(2, False, 8, 2)]
    unix = format_uff(recs)
    crlf = unix.replace(b"\n", b"\r\n")
    padded = b"\n".join(line.ljust(80) if line.strip() else line for line in unix.split(b"\n"))
    ref = _parse_uff(unix)
    for variant in (crlf, padded):
        got = _parse_uff(variant)
        for a, b in zip(ref, got):
            np.testing.assert_array_equal(a.y, b.y)
            np.testing.assert_array_equal(a.x, b.x)
            assert a.header == b.header


@pytest.mark.parametrize("binary", [False, True])
def test_peak_memory_below_three_times_decoded(tmp_path, binary):
    import tracemalloc

    recs = [_record(6, True, 4097, s) for s in range(20)]
    p = tmp_path / "m.uff"
    write_uff(p, recs, binary=binary)
    tracemalloc.start()
    back = read_uff(p)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    decoded = sum(r.x.nbytes + r.y.nbytes for r in back)
    assert peak < 3 * decoded, (peak, decoded)


def test_headers_only_never_touches_the_values(tmp_path, monkeypatch):
    import ematk.io.uff.dataset58 as uff_mod

    p = tmp_path / "h.uff"
    write_uff(p, [_record(6, True, 500, 1), _record(4, False, 300, 2)])
    write_uff(tmp_path / "hb.uff", [_record(5, True, 500, 1)], binary=True)

    def boom(*a, **k):
        raise AssertionError("data parsed")

    monkeypatch.setattr(uff_mod, "parse_fixed", boom)
    monkeypatch.setattr(uff_mod, "_assemble_58", boom)
    recs = read_uff(p, headers_only=True) + read_uff(tmp_path / "hb.uff", headers_only=True)
    assert [r.header["num_pts"] for r in recs] == [500, 300, 500]
    assert all(r.x is None and r.y is None for r in recs)


def test_utf8_entity_name_padded_by_characters_or_by_bytes():
    rec7 = "         2         1         1  0.00000E+00  1.00000E+00  0.00000E+00"
    data = ["  1.00000E+00"]
    name = "Düse"  # 4 characters, 5 UTF-8 bytes
    chars = "    4         0    0         0 " + name.ljust(10) + "         3   3 NONE               1   3"
    as_bytes = (b"    4         0    0         0 " + name.encode().ljust(10)
                + b"         3   3 NONE               1   3")
    for rec6 in (chars.encode(), as_bytes):
        text = _uff58(rec7, data, rec6="@@REC6@@").replace(b"@@REC6@@", rec6)
        (r,) = _parse_uff(text)
        assert r.header["rsp_ent_name"] == "Düse"
        assert (r.header["rsp_node"], r.header["rsp_dir"], r.header["ref_node"]) == (3, 3, 1)
    latin1 = chars.encode("latin-1")
    (r,) = _parse_uff(_uff58(rec7, data, rec6="@@REC6@@").replace(b"@@REC6@@", latin1))
    assert r.header["rsp_ent_name"] == "Düse" and r.header["rsp_node"] == 3


def test_even_flag_with_irreproducible_axis_writes_uneven(tmp_path):
    rec = UFFRecord(58, {"func_type": 1, "abscissa_spacing": 1, "ord_data_type": 4},
                    x=np.arange(5) * 0.1953125 + 0.1953125, y=np.arange(5.0))
    with pytest.warns(UserWarning, match="uneven"):
        write_uff(tmp_path / "w.uff", [rec], binary=True)
    (back,) = read_uff(tmp_path / "w.uff")
    assert back.header["abscissa_spacing"] == 0
    np.testing.assert_array_equal(back.x, rec.x)


def test_fast_header_path_equals_detailed_parser(monkeypatch):
    from ematk_io_fixtures import DATA

    import ematk.io.uff.dataset58 as uff_mod

    bufs = [format_uff([_record(t, e, 5, t)]) for t in (2, 4, 5, 6) for e in (True, False)]
    bufs += [(DATA / n).read_bytes() for n in ("Sample_UFF58_ascii.uff", "sample_dataset58_psd.uff",
                                                 "non_ascii_header.uff", "time-history-not-all-columns-filled.uff")]
    fast = [[r.header for r in _parse_uff(b)] for b in bufs]
    monkeypatch.setattr(uff_mod, "_fast_58_header", lambda lines: None)
    slow = [[r.header for r in _parse_uff(b)] for b in bufs]
    assert fast == slow
