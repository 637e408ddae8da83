"""Bad input gives ematk.errors.FormatError naming file, dataset and line/byte -- and nothing else."""

from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest
from ematk_io_fixtures import DATA, SPEC_OTHER
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ematk.errors import EmatkError, FormatError
from ematk.io import UFFRecord, format_uff, read_uff
from ematk.io.uff import _parse_uff


def _rec(t=6, even=True, n=9, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.standard_normal(n)
    if t in (5, 6):
        y = y + 1j * rng.standard_normal(n)
    x = np.arange(n) * 0.5 if even else np.cumsum(rng.uniform(0.5, 1.0, n))
    return UFFRecord(58, {"func_type": 4, "rsp_node": 2, "rsp_dir": 3, "ref_node": 1, "ref_dir": 3,
                          "ord_data_type": t, "ordinate_axis_units_lab": "m/s²"}, x=x, y=y)


ASCII = format_uff([_rec(6, True), _rec(2, False, 8, 1)])
BINARY = format_uff([_rec(6, False, 5, 2), _rec(5, True, 7, 3)], binary=True, byte_order=">")


def _check(buf, path="corrupt.uff", strict=True):
    """Either a consistent valid result or exactly FormatError."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            recs = _parse_uff(buf, path, strict=strict)
    except FormatError as exc:
        assert str(exc).startswith(path), str(exc)
        assert exc.path == path
        return None
    for r in recs:
        assert isinstance(r, UFFRecord)
        if r.number == 58:
            assert r.x.shape == r.y.shape == (r.header["num_pts"],)
            assert np.all(np.isfinite(r.x)) and np.all(np.isfinite(r.y))
    return recs


def _replace_line(buf: bytes, i: int, new: bytes) -> bytes:
    lines = buf.split(b"\n")
    lines[i] = new
    return b"\n".join(lines)


def _err(buf, *match):
    with pytest.raises(FormatError) as exc:
        _parse_uff(buf, "bad.uff")
    for m in match:
        assert m in str(exc.value), str(exc.value)
    return exc.value


def test_valid_inputs_parse():
    assert len(_check(ASCII)) == 2 and len(_check(BINARY)) == 2


def test_truncated_ascii_every_line():
    lines = ASCII.split(b"\n")
    for i in range(1, len(lines) - 2):
        cut = b"\n".join(lines[:i]) + b"\n"
        if lines[i - 1].strip() == b"-1" and sum(s.strip() == b"-1" for s in lines[:i]) % 2 == 0:
            assert len(_check(cut)) == 1  # cut right after a complete dataset: a valid file
            continue
        e = _err(cut)
        assert e.record is not None and (e.line is not None or e.offset is not None)


def test_truncated_binary_every_byte_region():
    for cut in range(10, len(BINARY) - 8, 7):
        e = _err(BINARY[:cut])
        assert e.record in (0, 1)


def test_short_and_overlong_data_lines():
    lines = ASCII.split(b"\n")
    i = 13  # first data line of dataset 0
    _err(_replace_line(ASCII, i, lines[i][:-20]), "dataset 0", "line 14", "short data line")
    _err(_replace_line(ASCII, i, lines[i] + b"  1.000000000000E+00"), "dataset 0", "line 14", "over-long")


def test_wrong_field_width_in_header():
    lines = ASCII.split(b"\n")
    # record 7: shift the point count by two columns
    shifted = b"  " + lines[8][:-2]
    e = _err(_replace_line(ASCII, 8, shifted), "dataset 0", "line 9")
    assert e.line == 9
    # record 6: non-numeric node
    _err(_replace_line(ASCII, 7, lines[7].replace(b"         2   3", b"        2x   3")), "response node")


def test_nan_and_inf_tokens():
    lines = ASCII.split(b"\n")
    for tok in (b"                 NaN", b"                 inf", b"           -Infinity"):
        _err(_replace_line(ASCII, 14, tok + lines[14][20:]), "line 15", "non-finite")
    nan_bin = format_uff([_rec(4, True, 3)], binary=True)
    k = nan_bin.index(b"\n", nan_bin.index(b"    0    0    0    0")) + 1  # data after record 11
    k = len(nan_bin) - len(b"    -1\n") - 8 * 3
    bad = nan_bin[:k] + np.array([np.nan], "<f8").tobytes() + nan_bin[k + 8 :]
    _err(bad, "non-finite", f"byte {k}")


def test_point_count_disagrees():
    lines = ASCII.split(b"\n")
    rec7 = lines[8]
    more = rec7[:10] + b"        10" + rec7[20:]
    _err(_replace_line(ASCII, 8, more), "dataset 0", "point count disagrees")
    fewer = rec7[:10] + b"         7" + rec7[20:]
    _err(_replace_line(ASCII, 8, fewer), "dataset 0", "point count disagrees")


def test_binary_byte_count_disagrees():
    lines = BINARY.split(b"\n")
    idl = lines[1]
    wrong = idl[:31] + b"64".rjust(12) + idl[43:]
    _err(_replace_line(BINARY, 1, wrong), "dataset 0", "byte count disagrees")


@pytest.mark.parametrize("binary", [False, True])
def test_header_claiming_1e12_points_does_not_allocate(binary):
    buf = format_uff([_rec(6, True, 4)], binary=binary)
    lines = buf.split(b"\n")
    rec7 = lines[8]
    lines[8] = rec7[:10] + b"9999999999" + rec7[20:]  # 10 digits: all the I10 field holds
    if binary:
        lines[1] = lines[1][:31] + str(16 * 10**12).encode().rjust(12) + lines[1][43:]
    bad = b"\n".join(lines)
    tracemalloc.start()
    with pytest.raises(FormatError) as exc:
        _parse_uff(bad, "huge.uff")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 2_000_000, peak
    assert "huge.uff, dataset 0" in str(exc.value)


def test_garbage_and_missing_files(tmp_path):
    _err(b"hello world\n", "does not start with")
    _err(b"    -1\n  abc\n", "not an integer")
    _err(b"    -1\n    58\nonly one line\n", "truncated")
    p = tmp_path / "nope.uff"
    with pytest.raises(FormatError, match="cannot read file"):
        read_uff(p)
    empty = tmp_path / "empty.uff"
    empty.write_bytes(b"")
    assert read_uff(empty) == []


def test_unknown_dataset_is_skipped_with_warning():
    buf = b"    -1\n  9999\nwhatever -1 stuff\n    -1\n" + ASCII
    with pytest.warns(UserWarning, match=r"skipping UFF dataset 9999 \(dataset index 0\)"):
        recs = _parse_uff(buf, "u.uff")
    assert [r.number for r in recs] == [58, 58]


def test_cli_error_is_one_line_without_traceback(tmp_path, capsys):
    from ematk.cli import main

    p = tmp_path / "bad.uff"
    p.write_bytes(ASCII[: len(ASCII) // 2])
    assert main(["info", str(p)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and str(p) in err and "dataset 0" in err
    assert err.count("\n") == 1


# --------------------------------------------------------------- random corruption
def _real_files():
    names = ["non_ascii_header.uff", "time-history-not-all-columns-filled.uff",
             "uff55 sample_test record10.uff", "TestLab 161 164 18 15 82.uff", "uff55_translation.uff",
             "mesh_Oros-modal_uff15_uff2412.uff", "heat_engine_housing.uff"]
    return [(DATA / n).read_bytes() for n in names]


BASES = [ASCII, BINARY, SPEC_OTHER.encode(), format_uff([_rec(4, False, 11, 5)]),
         format_uff([_rec(2, True, 13, 6)], binary=True, byte_order="<")] + _real_files()

_ops = st.sampled_from(["truncate", "delete", "insert", "flip", "digit", "dupline", "dropline", "space"])


@st.composite
def corruption(draw):
    base = draw(st.sampled_from(range(len(BASES))))
    buf = bytearray(BASES[base])
    for _ in range(draw(st.integers(1, 3))):
        op = draw(_ops)
        n = len(buf)
        if n == 0:
            break
        i = draw(st.integers(0, n - 1))
        if op == "truncate":
            del buf[i:]
        elif op == "delete":
            del buf[i : i + draw(st.integers(1, 40))]
        elif op == "insert":
            buf[i:i] = draw(st.binary(min_size=1, max_size=20))
        elif op == "flip":
            buf[i] = draw(st.integers(0, 255))
        elif op == "digit":
            buf[i] = draw(st.sampled_from(b"0123456789 -+.EeDnaNif\n\r\x00\xb2"))
        elif op in ("dupline", "dropline"):
            lines = bytes(buf).split(b"\n")
            j = draw(st.integers(0, len(lines) - 1))
            if op == "dupline":
                lines.insert(j, lines[j])
            else:
                del lines[j]
            buf = bytearray(b"\n".join(lines))
        else:  # shift a field by inserting a space
            buf[i:i] = b" "
    return bytes(buf)


@settings(max_examples=400, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(corruption(), st.booleans())
def test_random_corruption_gives_result_or_format_error(buf, strict):
    try:
        _check(buf, strict=strict)
    except EmatkError as exc:  # any other ematk error type is a failure too
        raise AssertionError(f"{type(exc).__name__}: {exc}") from exc


@settings(max_examples=150, derandomize=True, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_after_delimiter(tail):
    _check(b"    -1\n    58\n" + tail)
    _check(b"    -1\n    58b     1     2          11          16     0     0           0           0\n" + tail)


@settings(max_examples=120, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                                     HealthCheck.function_scoped_fixture])
@given(corruption())
def test_random_corruption_through_the_file_reader(tmp_path, buf):
    """Same property through read_uff (memory-mapped file), headers-only too."""
    p = tmp_path / "c.uff"
    p.write_bytes(buf)
    for headers_only in (False, True):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                recs = read_uff(p, headers_only=headers_only)
        except FormatError as exc:
            assert str(exc).startswith(str(p))
            continue
        assert all(isinstance(r, UFFRecord) for r in recs)
