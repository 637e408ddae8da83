"""Fuzz suite of the readers (issue 16, item 6): corrupted UFF (ASCII 58 and binary 58b), CSV and MAT files.

Every case writes a corrupted file and reads it with the strict readers.  It
asserts exactly one of two outcomes:

* a clean ematk error -- :class:`FormatError` or :class:`DataError` whose
  message names the file -- and nothing else (any other exception type fails
  the case), or
* data equal to the decoding of the uncorrupted file.  The corruptions are
  chosen so that a reader that decodes them without an error must give the
  original data: they hit fields that do not change the data (ID lines,
  entity names, axis labels, comments, blank lines, the MAT header text) or
  make the file invalid (a byte no number holds, a shifted field, a line too
  many or too few, a stray ``-1``, a wrong point count, NaN, a repeated
  frequency line, a broken zlib stream).  Truncation is compared with the
  decoding of the datasets (MAT: variables) still complete.

Corruptions that give another *valid* file are left out because no reader
can see them: a changed digit of a value, a changed byte of binary 58b or
uncompressed MAT data, a CSV cut at a row boundary, a node line removed from
a node list.  Each case also checks that the input file's sha256 is
unchanged.  The runs are deterministic (``derandomize=True``, no example
database); :data:`COUNTS` holds the outcome counts (``-s`` prints them).
"""

from __future__ import annotations

import hashlib
import io
import os
import re
import warnings
from collections import Counter

import numpy as np
import pytest
from ematk_io_fixtures import SPEC_OTHER
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ematk.errors import DataError, FormatError
from ematk.io import UFFRecord, format_uff, read_csv_coherence, read_csv_frf, read_mat_frf, read_uff
from ematk.io.uff_frf import records_to_frf

SETTINGS = dict(derandomize=True, database=None, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

#: Outcome counts per generator, filled by the tests: {"uff_ascii": Counter(error=.., equal=..), ...}.
COUNTS: dict[str, Counter] = {}


def _sha(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def _clean_error(exc: BaseException, path) -> None:
    assert isinstance(exc, (FormatError, DataError)), f"{type(exc).__name__}: {exc}"
    assert str(path) in str(exc), f"the message does not name the file: {exc}"


# =================================================================== UFF
def _uff_records(seed: int, t_frf: int, t_coh: int, even: bool, n: int) -> list[UFFRecord]:
    rng = np.random.default_rng(seed)
    x = np.arange(1, n + 1) * 0.5 if even else np.cumsum(rng.uniform(0.5, 1.0, n))
    recs = [
        UFFRecord(151, {"model_name": "fuzz", "description": "base", "db_app": "ematk",
                        "date_db_created": "20-Dec-26", "time_db_created": "12:00:00",
                        "date_db_saved": "20-Dec-26", "time_db_saved": "12:00:00",
                        "date_file_written": "20-Dec-26", "time_file_written": "12:00:00"}),
        UFFRecord(164, {"units_code": 1, "units_description": "SI", "temp_mode": 2,
                        "length": 1.0, "force": 1.0, "temp": 1.0, "temp_offset": 273.15}),
    ]
    for node in (2, 3):
        h = {"id1": "fuzz record", "id2": f"FRF {node}Z+/1Z+", "func_type": 4, "rsp_node": node, "rsp_dir": 3,
             "ref_node": 1, "ref_dir": 3, "ord_data_type": t_frf, "rsp_ent_name": "beam", "ref_ent_name": "hammer",
             "ordinate_spec_data_type": 12, "orddenom_spec_data_type": 13, "abscissa_spec_data_type": 18,
             "abscissa_axis_lab": "Frequency", "abscissa_axis_units_lab": "Hz",
             "ordinate_axis_lab": "Accelerance", "ordinate_axis_units_lab": "m/s^2",
             "orddenom_axis_lab": "Force", "orddenom_axis_units_lab": "N"}
        y = rng.standard_normal(n) + 1j * rng.standard_normal(n)
        recs.append(UFFRecord(58, h, x=x, y=y))
        hc = dict(h, id2=f"Coherence {node}Z+/1Z+", func_type=6, ord_data_type=t_coh,
                  ordinate_axis_lab="Coherence", ordinate_axis_units_lab="NONE")
        recs.append(UFFRecord(58, hc, x=x, y=rng.uniform(0.0, 1.0, n)))
    return recs


UFF_ASCII = [
    format_uff(_uff_records(1, 6, 4, True, 16)),
    format_uff(_uff_records(2, 5, 2, False, 11)),
]
UFF_BINARY = [
    format_uff(_uff_records(3, 6, 4, True, 16), binary=True, byte_order="<"),
    format_uff(_uff_records(4, 5, 2, False, 9), binary=True, byte_order=">"),
]
# with node, units, trace-line, mode-shape and coordinate-system datasets (and a skipped 2412)
UFF_MIXED = [SPEC_OTHER.encode() + format_uff(_uff_records(5, 6, 4, True, 8)[2:])]


def _binary_regions(buf: bytes) -> list[tuple[int, int]]:
    """Byte ranges of the 58b data blocks (where a changed byte gives another valid file)."""
    out = []
    pos = 0
    while True:
        j = buf.find(b"    58b", pos)
        if j < 0:
            return out
        idline = buf[j : buf.find(b"\n", j)]
        n_bytes = int(idline[31:43])
        p = buf.find(b"\n", j) + 1
        for _ in range(11):
            p = buf.find(b"\n", p) + 1
        out.append((p, p + n_bytes))
        pos = p + n_bytes


def _lines(buf: bytes) -> list[bytes]:
    return buf.split(b"\n")


_FLOAT_TOKEN = re.compile(rb"-?\d\.\d+E[+-]\d\d")


def _value_fields(buf: bytes) -> list[tuple[int, int]]:
    """(start, width) of the real values of lines made of E-format numbers only (58 data, 164, 15 ...)."""
    out = []
    off = 0
    for line in _lines(buf):
        toks = list(re.finditer(rb"\S+", line))
        if toks and all(_FLOAT_TOKEN.fullmatch(t.group()) for t in toks):
            out += [(off + t.start(), t.end() - t.start()) for t in toks]
        off += len(line) + 1
    return out


_UFF_OPS = ["question", "truncate", "dupline", "dropline", "stray", "count", "nan", "number", "crlf_end"]


@st.composite
def uff_case(draw, bases: list[bytes], kind: str):
    base_i = draw(st.integers(0, len(bases) - 1))
    buf = bases[base_i]
    ops = list(_UFF_OPS)
    if kind == "mixed":  # a removed / repeated node line gives another valid node list
        ops = [o for o in ops if o not in ("dupline", "dropline")]
    if kind == "binary":
        ops = [o for o in ops if o != "nan"]
    op = draw(st.sampled_from(ops))
    lines = _lines(buf)
    if op == "question":  # a byte no number, delimiter or unit label holds
        regions = _binary_regions(buf)
        i = draw(st.integers(0, len(buf) - 1).filter(lambda k: not any(a <= k < b for a, b in regions)))
        new = buf[:i] + b"?" + buf[i + 1 :]
    elif op == "truncate":
        new = buf[: draw(st.integers(0, len(buf) - 1))]
    elif op in ("dupline", "dropline"):
        j = draw(st.integers(0, len(lines) - 2))
        new_lines = list(lines)
        if op == "dupline":
            new_lines.insert(j, lines[j])
        else:
            del new_lines[j]
        new = b"\n".join(new_lines)
    elif op == "stray":
        j = draw(st.integers(0, len(lines) - 1))
        new = b"\n".join(lines[:j] + [b"    -1"] + lines[j:])
    elif op == "count":  # record 7 of one 58: another point count
        rec7 = [j + 7 for j, s in enumerate(lines) if s.rstrip() == b"    58" or s.startswith(b"    58b")]
        j = draw(st.sampled_from(rec7))
        n = int(lines[j][10:20])
        m = draw(st.integers(1, 2 * n + 2).filter(lambda v: v != n))
        new_lines = list(lines)
        new_lines[j] = lines[j][:10] + f"{m:10d}".encode() + lines[j][20:]
        new = b"\n".join(new_lines)
    elif op == "nan":
        fields = _value_fields(buf)
        k, w = draw(st.sampled_from(fields))
        tok = draw(st.sampled_from([b"NaN", b"inf", b"-inf", b"nan", b"1_0E+00"])).rjust(w)
        new = buf[:k] + tok + buf[k + w :]
    elif op == "number":  # a dataset number that is no dataset number
        starts = [j + 1 for j, s in enumerate(lines[:-1]) if s.strip() == b"-1" and lines[j + 1].strip() != b"-1"]
        j = draw(st.sampled_from(starts))
        num = draw(st.sampled_from([b"    -1", b"   -58", b"     0", b"   -15"]))
        new_lines = list(lines)
        new_lines[j] = num + lines[j][6:]
        new = b"\n".join(new_lines)
    else:  # "crlf_end": one line ends in \r\n (decoded as before, or refused)
        j = draw(st.integers(0, len(lines) - 2))
        new_lines = list(lines)
        new_lines[j] = lines[j] + b"\r"
        new = b"\n".join(new_lines)
    return base_i, op, new


def _uff_decode(path):
    """(records, frf or the FormatError/DataError of the FRF step) with the strict readers."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the skipped 2412 of the mixed base
        recs = read_uff(path)
    try:
        frf = records_to_frf(recs, source=str(path))
    except (FormatError, DataError) as exc:
        return recs, exc
    return recs, frf


def _same_record(a: UFFRecord, b: UFFRecord) -> None:
    assert a.number == b.number
    if a.number == 58:
        for k in ("func_type", "rsp_node", "rsp_dir", "ref_node", "ref_dir", "ord_data_type", "num_pts"):
            assert a.header[k] == b.header[k], k
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.y, b.y)
    else:
        da, db = a.data or {}, b.data or {}
        assert sorted(da) == sorted(db)
        for k in da:
            np.testing.assert_array_equal(np.asarray(da[k]), np.asarray(db[k]))
        if a.number == 164:
            for k in ("length", "force", "temp", "temp_offset", "units_code"):
                assert a.header[k] == b.header[k]


def _same_frf(a, b) -> None:
    np.testing.assert_array_equal(a.f, b.f)
    np.testing.assert_array_equal(a.data, b.data)
    assert a.response == b.response and a.reference == b.reference and a.kind == b.kind
    assert (a.coherence is None) == (b.coherence is None)
    if a.coherence is not None:
        np.testing.assert_array_equal(a.coherence, b.coherence)


def _uff_outcome(path, clean_bufs, base_i, op, new, clean_path) -> str:
    path.write_bytes(new)
    before = _sha(path)
    try:
        recs, frf = _uff_decode(path)
    except (FormatError, DataError) as exc:
        _clean_error(exc, path)
        assert _sha(path) == before
        return "error"
    assert _sha(path) == before
    clean_path.write_bytes(clean_bufs[base_i])
    ref_recs, _ = _uff_decode(clean_path)
    if op == "truncate":  # the complete datasets before the cut
        assert len(recs) <= len(ref_recs)
        ref_recs = ref_recs[: len(recs)]
    else:
        assert len(recs) == len(ref_recs), (op, [r.number for r in recs])
    for a, b in zip(recs, ref_recs):
        _same_record(a, b)
    if isinstance(frf, Exception):
        _clean_error(frf, path)
        return "error"
    try:
        ref_frf = records_to_frf(ref_recs, source=str(clean_path))
    except (FormatError, DataError):
        raise AssertionError(f"{op}: the corrupted file gives an FRF, its uncorrupted part none") from None
    _same_frf(frf, ref_frf)
    return "equal"


def _run_uff(tmp_path, bases, kind, n):
    counts = Counter()

    @settings(max_examples=n, **SETTINGS)
    @given(uff_case(bases, kind))
    def run(case):
        base_i, op, new = case
        out = _uff_outcome(tmp_path / "c.uff", bases, base_i, op, new, tmp_path / "clean.uff")
        counts[out] += 1
        counts[f"{op}:{out}"] += 1

    run()
    COUNTS[f"uff_{kind}"] = counts
    print(f"\nuff_{kind}: {dict(counts)}")
    return counts


def test_fuzz_uff_ascii(tmp_path):
    c = _run_uff(tmp_path, UFF_ASCII, "ascii", 250)
    assert c["error"] > 0 and c["equal"] > 0 and c["error"] + c["equal"] == 250
    assert c["stray:error"] > 0 and c["count:error"] > 0 and c["nan:error"] > 0


def test_fuzz_uff_binary(tmp_path):
    c = _run_uff(tmp_path, UFF_BINARY, "binary", 150)
    assert c["error"] > 0 and c["equal"] > 0 and c["error"] + c["equal"] == 150


def test_fuzz_uff_mixed_datasets(tmp_path):
    c = _run_uff(tmp_path, UFF_MIXED, "mixed", 120)
    assert c["error"] > 0 and c["equal"] > 0 and c["error"] + c["equal"] == 120


# =================================================================== CSV
def _csv_bases() -> list[bytes]:
    rng = np.random.default_rng(7)
    f = (np.arange(0, 24) * 1.25).tolist()
    h = (rng.standard_normal((24, 2)) + 1j * rng.standard_normal((24, 2))).tolist()
    head = "f_hz,A 2Z+/1Z+ re,A 2Z+/1Z+ im,A 3Z+/1Z+ re,A 3Z+/1Z+ im\n"
    rows = "".join(f"{f[i]!r},{h[i][0].real!r},{h[i][0].imag!r},{h[i][1].real!r},{h[i][1].imag!r}\n"
                   for i in range(len(f)))
    ri = (head + rows).encode()
    cplx = "".join(f"{f[i]!r}\t{h[i][0]!r}\t{h[i][1]!r}\n" for i in range(len(f))).encode()
    coh = rng.uniform(0, 1, (24, 2)).tolist()
    chead = "f_hz;coherence 2Z+/1Z+;coherence 3Z+/1Z+\n"
    crow = "".join(f"{f[i]!r};{coh[i][0]!r};{coh[i][1]!r}\n" for i in range(len(f)))
    return [ri, cplx, (chead + crow).encode()]


CSV_BASES = _csv_bases()
_CSV_OPS = ["question", "duprow", "swaprows", "nan", "extrafield", "dropfield", "comment", "blank",
            "trailing_space", "range"]


@st.composite
def csv_case(draw):
    base_i = draw(st.integers(0, len(CSV_BASES) - 1))
    buf = CSV_BASES[base_i]
    lines = buf.split(b"\n")[:-1]
    first = 0 if base_i == 1 else 1  # data rows start after the header
    ops = [o for o in _CSV_OPS if o != "range" or base_i == 2]
    op = draw(st.sampled_from(ops))
    j = draw(st.integers(first, len(lines) - 1))
    sep = {0: b",", 1: b"\t", 2: b";"}[base_i]
    new_lines = list(lines)
    if op == "question":
        row = lines[j]
        k = draw(st.integers(0, len(row) - 1))
        new_lines[j] = row[:k] + b"?" + row[k + 1 :]
    elif op == "duprow":
        new_lines.insert(j, lines[j])
    elif op == "swaprows":
        j = min(j, len(lines) - 2)
        new_lines[j], new_lines[j + 1] = lines[j + 1], lines[j]
    elif op in ("nan", "range"):
        toks = lines[j].split(sep)
        if op == "nan":
            k = draw(st.integers(0, len(toks) - 1))
            toks[k] = draw(st.sampled_from([b"nan", b"inf", b"-inf", b"NaN", b"1_0"]))
        else:
            k = draw(st.integers(1, len(toks) - 1))
            toks[k] = draw(st.sampled_from([b"1.5", b"-0.25", b"5e30", b"-5"]))
        new_lines[j] = sep.join(toks)
    elif op == "extrafield":
        new_lines[j] = lines[j] + sep + b"1.0"
    elif op == "dropfield":
        toks = lines[j].split(sep)
        k = draw(st.integers(0, len(toks) - 1))
        new_lines[j] = sep.join(toks[:k] + toks[k + 1 :])
    elif op == "comment":
        new_lines.insert(j, b"# a comment, 1.0, 2.0")
    elif op == "blank":
        new_lines.insert(j, b"")
    else:  # trailing_space
        new_lines[j] = lines[j] + b"  "
    return base_i, op, b"\n".join(new_lines) + b"\n"


def _csv_read(path, base_i):
    if base_i == 2:
        c = read_csv_coherence(path)
        return c.f, c.coherence, c.response, c.reference
    r = read_csv_frf(path)
    return r.f, r.data, r.response, r.reference


def test_fuzz_csv(tmp_path):
    counts = Counter()
    path, clean = tmp_path / "c.csv", tmp_path / "clean.csv"

    @settings(max_examples=200, **SETTINGS)
    @given(csv_case())
    def run(case):
        base_i, op, new = case
        path.write_bytes(new)
        before = _sha(path)
        try:
            got = _csv_read(path, base_i)
        except (FormatError, DataError) as exc:
            _clean_error(exc, path)
            out = "error"
        else:
            clean.write_bytes(CSV_BASES[base_i])
            ref = _csv_read(clean, base_i)
            np.testing.assert_array_equal(got[0], ref[0])
            np.testing.assert_array_equal(got[1], ref[1])
            assert got[2] == ref[2] and got[3] == ref[3]
            out = "equal"
        assert _sha(path) == before
        counts[out] += 1
        counts[f"{op}:{out}"] += 1

    run()
    COUNTS["csv"] = counts
    print(f"\ncsv: {dict(counts)}")
    assert counts["error"] > 0 and counts["equal"] > 0 and counts["error"] + counts["equal"] == 200
    for op in ("duprow", "swaprows", "nan", "range"):
        assert counts[f"{op}:equal"] == 0, op  # these never give a valid file
    for op in ("comment", "blank"):
        assert counts[f"{op}:error"] == 0, op  # these never change the data


# =================================================================== MAT
def _mat_bases() -> list[bytes]:
    import scipy.io

    rng = np.random.default_rng(11)
    f = np.arange(1.0, 33.0)
    h = rng.standard_normal((32, 2)) + 1j * rng.standard_normal((32, 2))
    coh = rng.uniform(0, 1, (32, 2))
    out = []
    for comp in (True, False):
        bio = io.BytesIO()
        scipy.io.savemat(bio, {"f": f, "H": h, "coherence": coh}, do_compression=comp)
        out.append(bio.getvalue())
    return out


MAT_BASES = _mat_bases()


@st.composite
def mat_case(draw):
    base_i = draw(st.integers(0, 1))
    buf = bytearray(MAT_BASES[base_i])
    compressed = base_i == 0
    op = draw(st.sampled_from(["flip", "truncate", "header"] if compressed else ["truncate", "header"]))
    if op == "flip":  # anywhere: zlib's checksum guards the compressed data
        i = draw(st.integers(0, len(buf) - 1))
        buf[i] ^= 1 << draw(st.integers(0, 7))
    elif op == "header":  # the 116-byte text and 8-byte subsystem offset, then version / endian bytes
        i = draw(st.integers(0, 127))
        buf[i] = draw(st.integers(0, 255).filter(lambda v: v != buf[i]))
    else:
        del buf[draw(st.integers(0, len(buf) - 1)) :]
    return base_i, op, bytes(buf)


def test_fuzz_mat(tmp_path):
    counts = Counter()
    path, clean = tmp_path / "c.mat", tmp_path / "clean.mat"

    @settings(max_examples=200, **SETTINGS)
    @given(mat_case())
    def run(case):
        base_i, op, new = case
        path.write_bytes(new)
        before = _sha(path)
        try:
            got = read_mat_frf(path)
        except (FormatError, DataError) as exc:
            _clean_error(exc, path)
            out = "error"
        else:
            clean.write_bytes(MAT_BASES[base_i])
            ref = read_mat_frf(clean)
            np.testing.assert_array_equal(got.f, ref.f)
            np.testing.assert_array_equal(got.data, ref.data)
            if op == "truncate" and got.coherence is None:
                out = "equal"  # the cut removed the last variable (coherence): the rest is intact
            else:
                np.testing.assert_array_equal(got.coherence, ref.coherence)
                out = "equal"
        assert _sha(path) == before
        counts[out] += 1
        counts[f"{op}:{out}"] += 1

    run()
    COUNTS["mat"] = counts
    print(f"\nmat: {dict(counts)}")
    assert counts["error"] > 0 and counts["equal"] > 0 and counts["error"] + counts["equal"] == 200
    assert counts["flip:error"] > 0


@pytest.fixture(autouse=True, scope="module")
def _print_counts():
    yield
    if COUNTS:
        total = {k: (v["error"], v["equal"]) for k, v in COUNTS.items()}
        print("\nfuzz outcome counts (error, equal):", total, os.linesep)
