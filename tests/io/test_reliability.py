"""Issue 16, io part: nothing dropped silently, special files and sizes, safe outputs.

Each test names the row of the issue it covers.
"""

from __future__ import annotations

import json
import os
import stat
import threading
import warnings

import numpy as np
import pytest

from ematk.cli import main
from ematk.errors import DataError, FormatError
from ematk.io import (
    UFFRecord,
    check_not_input,
    describe_file,
    format_uff,
    open_input,
    read_csv_coherence,
    read_csv_frf,
    read_frf,
    read_uff,
    write_bytes,
    write_uff,
)
from ematk.io._atomic import clean_stale_temporaries
from ematk.io._units import G0, parse_unit


def _h(**kw):
    h = {"func_type": 4, "rsp_node": 2, "rsp_dir": 3, "ref_node": 1, "ref_dir": 3, "ord_data_type": 6,
         "ordinate_spec_data_type": 12, "orddenom_spec_data_type": 13,
         "ordinate_axis_units_lab": "m/s^2", "orddenom_axis_units_lab": "N", "abscissa_axis_units_lab": "Hz"}
    h.update(kw)
    return h


X = np.arange(1.0, 9.0)
Y = (1.0 + 2.0j) * X


def _frf_file(tmp_path, name="f.uff", **kw):
    p = tmp_path / name
    write_uff(p, [UFFRecord(58, _h(**kw), x=X, y=Y)])
    return p


def _run_with_guard(fn, seconds=60.0):
    """Run ``fn`` in a thread; fail (instead of hanging the suite) if it does not return."""
    box: dict = {}

    def target():
        try:
            box["value"] = fn()
        except BaseException as exc:  # handed to the test thread
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), "the call blocked"
    if "error" in box:
        raise box["error"]
    return box.get("value")


# ------------------------------------------------------------- row 3: unit labels
@pytest.mark.parametrize("label", ["g's", "V", "Pa"])
def test_unknown_or_non_frf_unit_label_strict_error_names_label_file_dataset(tmp_path, label):
    p = _frf_file(tmp_path, ordinate_axis_units_lab=label)
    with pytest.raises(FormatError) as exc:
        read_frf(p)
    msg = str(exc.value)
    assert repr(label) in msg and msg.startswith(f"{p}, dataset 0:"), msg
    assert exc.value.path == str(p) and exc.value.record == 0
    assert isinstance(exc.value, DataError)  # callers that caught the old DataError still do


@pytest.mark.parametrize("label", ["g's", "V", "Pa"])
def test_unknown_unit_label_lenient_warns_naming_label_and_dataset(tmp_path, label):
    p = _frf_file(tmp_path, ordinate_axis_units_lab=label)
    with pytest.warns(UserWarning) as rec:
        frf = read_frf(p, strict=False)
    msgs = [str(w.message) for w in rec]
    assert any(repr(label) in m and "dataset 0" in m for m in msgs), msgs
    # the specific data types (12 / 13: acceleration over force) decide, scale 1 (no dataset 164)
    assert frf.kind == "accelerance"
    np.testing.assert_array_equal(frf.data[:, 0, 0], Y)


def test_unit_label_position_is_the_dataset_index_in_the_file(tmp_path):
    recs = [UFFRecord(82, {"trace_num": 1, "color": 0, "id": "t"}, data={"nodes": np.array([1, 2])}),
            UFFRecord(58, _h(), x=X, y=Y), UFFRecord(58, _h(rsp_node=3, ordinate_axis_units_lab="V"), x=X, y=Y)]
    p = tmp_path / "two.uff"
    write_uff(p, recs)
    with pytest.raises(FormatError, match=r"dataset 2: unit label 'V'"):
        read_frf(p)


def test_mg_is_a_thousandth_of_standard_gravity(tmp_path):
    scale, dims = parse_unit("mg")
    assert dims == (1, -2, 0) and scale == pytest.approx(9.80665e-3, rel=1e-15)
    p = _frf_file(tmp_path, ordinate_axis_units_lab="mg")
    frf = read_frf(p)
    np.testing.assert_allclose(frf.data[:, 0, 0], Y * 1e-3 * G0, rtol=1e-15)
    assert frf.kind == "accelerance"


# ---------------------------------------------------- row 6: stray -1, bad numbers
def _two_datasets():
    return format_uff([UFFRecord(58, _h(), x=X, y=Y), UFFRecord(58, _h(rsp_node=3), x=X, y=2 * Y)])


def _insert_after_first(buf: bytes, extra: bytes) -> bytes:
    lines = buf.split(b"\n")
    ends = [i for i, s in enumerate(lines) if s.strip() == b"-1"]
    k = ends[1]  # closing delimiter of the first dataset
    return b"\n".join(lines[: k + 1] + [extra] + lines[k + 1 :])


def test_stray_delimiter_is_a_format_error_in_strict_mode_and_skipped_in_lenient(tmp_path):
    clean = _two_datasets()
    bad = _insert_after_first(clean, b"    -1")
    p = tmp_path / "stray.uff"
    p.write_bytes(bad)
    for headers_only in (False, True):
        with pytest.raises(FormatError, match="stray '    -1' line") as exc:
            read_uff(p, headers_only=headers_only)
        assert exc.value.path == str(p) and exc.value.record == 1 and exc.value.line is not None
    with pytest.warns(UserWarning, match="stray"):
        recs = read_uff(p, strict=False)
    ref = read_uff(_write(tmp_path / "clean.uff", clean))
    assert [r.header["rsp_node"] for r in recs] == [2, 3]  # nothing dropped
    for a, b in zip(recs, ref):
        np.testing.assert_array_equal(a.y, b.y)
    assert main(["info", str(p)]) == 2


def _write(p, data: bytes):
    p.write_bytes(data)
    return p


@pytest.mark.parametrize("number", [b"   -58", b"     0", b"   -15"])
def test_invalid_dataset_number_is_a_format_error(tmp_path, number):
    clean = _two_datasets()
    lines = clean.split(b"\n")
    ends = [i for i, s in enumerate(lines) if s.strip() == b"-1"]
    lines[ends[2] + 1] = number  # the number line of the second dataset
    p = _write(tmp_path / "neg.uff", b"\n".join(lines))
    with pytest.raises(FormatError, match=f"dataset number {int(number)} is not valid") as exc:
        read_uff(p)
    assert exc.value.record == 1
    with pytest.warns(UserWarning, match="dataset 1: dataset number"):
        recs = read_uff(p, strict=False)
    assert [r.header["rsp_node"] for r in recs] == [2]


# ----------------------------------------------------- row 12: info exit codes
@pytest.mark.parametrize("declared", [6, 10])
def test_info_exits_2_on_a_point_count_mismatch(tmp_path, capsys, declared):
    buf = format_uff([UFFRecord(58, _h(ord_data_type=4), x=X, y=X * 2)])
    bad = buf.replace(b"         4         8         1", f"         4{declared:10d}         1".encode())
    assert bad != buf
    p = _write(tmp_path / "count.uff", bad)
    assert main(["info", str(p)]) == 2
    assert "point count disagrees" in capsys.readouterr().err
    assert main(["info", "--lenient", str(p)]) == 0
    out = capsys.readouterr().out
    notes = [s for s in out.splitlines() if s.startswith("note:")]
    assert len(notes) == 1 and "8" in notes[0]  # one note, printed once, with the actual count


# --------------------------------------------- rows 11, 14, 15: values and messages
def test_negative_abscissa_is_rejected_naming_file_and_dataset(tmp_path):
    p = tmp_path / "neg.uff"
    write_uff(p, [UFFRecord(58, _h(), x=X - 5.0, y=Y)])
    assert read_uff(p)[0].header["abscissa_min"] == -4.0  # the record itself is read as written
    with pytest.raises(FormatError, match="cannot be negative") as exc:
        read_frf(p)
    assert str(exc.value).startswith(f"{p}, dataset 0:")


@pytest.mark.parametrize("bad", [-5.0, 5e30, 1.5])
def test_coherence_outside_0_1_is_rejected(tmp_path, bad):
    coh = np.full(X.size, 0.9)
    coh[3] = bad
    hc = _h(func_type=6, ord_data_type=4, ordinate_axis_units_lab="NONE", orddenom_axis_units_lab="NONE")
    p = tmp_path / "coh.uff"
    write_uff(p, [UFFRecord(58, _h(), x=X, y=Y), UFFRecord(58, hc, x=X, y=coh)])
    with pytest.raises(FormatError, match=r"coherence value .* at frequency line 3 is outside \[0, 1\]") as exc:
        read_frf(p)
    assert exc.value.record == 1 and exc.value.path == str(p)


def test_coherence_at_the_ends_is_accepted(tmp_path):
    coh = np.linspace(0.0, 1.0, X.size)
    hc = _h(func_type=6, ord_data_type=4, ordinate_axis_units_lab="NONE", orddenom_axis_units_lab="NONE")
    p = tmp_path / "coh.uff"
    write_uff(p, [UFFRecord(58, _h(), x=X, y=Y), UFFRecord(58, hc, x=X, y=coh)])
    got = read_frf(p).coherence[:, 0, 0]
    assert got[0] == 0.0 and got[-1] == 1.0
    np.testing.assert_allclose(got, coh, rtol=1e-11)  # E20.12 in the file


def test_non_increasing_axis_names_file_dataset_and_point(tmp_path):
    x = X.copy()
    x[5] = x[4]
    p = tmp_path / "dup.uff"
    write_uff(p, [UFFRecord(58, _h(abscissa_spacing=0), x=x, y=Y)])
    with pytest.raises(FormatError, match="strictly increasing: value 5 is 5 Hz after 5 Hz") as exc:
        read_frf(p)
    assert str(exc.value).startswith(f"{p}, dataset 0:") and isinstance(exc.value, DataError)


def test_csv_axis_and_coherence_errors_name_the_line(tmp_path):
    p = _write(tmp_path / "f.csv", b"f,re,im\n0,1,0\n2,1,0\n1,1,0\n")
    with pytest.raises(FormatError, match="strictly increasing") as exc:
        read_csv_frf(p)
    assert exc.value.line == 4 and str(exc.value).startswith(f"{p}, line 4:")
    p = _write(tmp_path / "n.csv", b"f,re,im\n1,1,0\ninf,1,0\n")
    with pytest.raises(FormatError, match="not a finite number") as exc:
        read_csv_frf(p)
    assert exc.value.line == 3
    # a negative first column stays readable: the frf command reads time records with a pre-trigger here
    assert read_csv_frf(_write(tmp_path / "t.csv", b"t,re,im\n-1,1,0\n2,1,0\n")).f[0] == -1.0
    p = _write(tmp_path / "c.csv", b"f,coherence 1Z+/1Z+\n0,0.5\n1,-5\n")
    with pytest.raises(FormatError, match="outside") as exc:
        read_csv_coherence(p)
    assert exc.value.line == 3


def test_frf_construction_errors_from_a_reader_name_the_file(tmp_path):
    # a DOF label FRF() cannot parse: the reader's error names the file
    p = _write(tmp_path / "lab.csv", b"f,a re,a im,b re,b im\n1,1,0,2,0\n2,1,0,2,0\n")
    with pytest.raises(FormatError, match="lab.csv") as exc:
        read_csv_frf(p, response=["1Z+", "no such dof!"])
    assert str(exc.value).startswith(str(p)) and isinstance(exc.value, DataError)


# ------------------------------------------------- rows 4, 5, 10: special files
def _pipe_path(data: bytes):
    r, w = os.pipe()

    def feed():
        with os.fdopen(w, "wb") as fh:
            fh.write(data)

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    return r, t


@pytest.mark.parametrize("name", ["beam_fig4_frf.uff", "beam_fig4_frf.csv"])
def test_a_pipe_reads_like_the_file(name):
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "measurements" / name
    want = read_frf(path)
    r, t = _pipe_path(path.read_bytes())
    try:
        got = _run_with_guard(lambda: read_frf(f"/dev/fd/{r}"))
        again = describe_file(f"/dev/fd/{r}")  # the drained pipe: the same bytes, held
    finally:
        os.close(r)
        t.join(10)
    np.testing.assert_array_equal(got.f, want.f)
    np.testing.assert_array_equal(got.data, want.data)  # no byte lost to the format sniffing
    assert len(again["datasets"]) == len(describe_file(path)["datasets"])


def test_info_reads_a_pipe(tmp_path, capsys):
    p = _frf_file(tmp_path)
    r, t = _pipe_path(p.read_bytes())
    try:
        assert _run_with_guard(lambda: main(["info", "--json", f"/dev/fd/{r}"])) == 0
    finally:
        os.close(r)
        t.join(10)
    (d,) = json.loads(capsys.readouterr().out)["datasets"]
    assert d["n"] == 8 and d["response"] == "2Z+"


def test_fifo_without_writer_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(FormatError, match="no writer"):
        _run_with_guard(lambda: read_uff(fifo))
    with pytest.raises(FormatError, match="no writer"):
        _run_with_guard(lambda: read_frf(tmp_path / "fifo"))


def test_fifo_with_a_writer_is_read(tmp_path):
    p = _frf_file(tmp_path)
    fifo = tmp_path / "fifo.uff"
    os.mkfifo(fifo)

    def writer():
        with open(fifo, "wb") as fh:  # blocks until the reader opens
            fh.write(p.read_bytes())

    t = threading.Thread(target=writer, daemon=True)
    t.start()
    import time

    deadline = time.monotonic() + 30
    while t.is_alive() and time.monotonic() < deadline:  # open() blocks in the writer until we read
        try:
            recs = _run_with_guard(lambda: read_uff(fifo))
            break
        except FormatError:  # the writer has not opened its end yet
            time.sleep(0.01)
    t.join(10)
    np.testing.assert_array_equal(recs[0].y, Y)


@pytest.mark.parametrize("dev", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_character_devices_are_refused(dev):
    if not os.path.exists(dev):
        pytest.skip(f"{dev} missing")
    for reader in (read_uff, read_frf, describe_file, read_csv_frf):
        with pytest.raises(FormatError, match="character device"):
            _run_with_guard(lambda r=reader: r(dev))


def test_folder_is_refused(tmp_path):
    with pytest.raises(FormatError, match="folder"):
        read_uff(tmp_path)


def test_input_size_limit_keyword_env_and_cli(tmp_path, monkeypatch, capsys):
    p = _frf_file(tmp_path)
    size = p.stat().st_size
    assert len(read_uff(p, max_bytes=size)) == 1
    with pytest.raises(FormatError, match=f"input is {size} bytes, more than the input-size limit of {size - 1}"):
        read_uff(p, max_bytes=size - 1)
    with pytest.raises(FormatError, match="input-size limit"):
        read_frf(p, max_bytes="0.5k")
    monkeypatch.setenv("EMATK_MAX_INPUT_BYTES", str(size - 1))
    with pytest.raises(FormatError, match="EMATK_MAX_INPUT_BYTES"):
        describe_file(p)
    assert main(["info", str(p)]) == 2
    assert main(["info", "--max-input-size", "1M", str(p)]) == 0
    capsys.readouterr()
    monkeypatch.delenv("EMATK_MAX_INPUT_BYTES")
    assert main(["info", "--max-input-size", "100", str(p)]) == 2
    assert "--max-input-size" in capsys.readouterr().err
    with pytest.raises(DataError, match="not a size"):
        read_uff(p, max_bytes="lots")


def test_sparse_file_beyond_the_default_limit_is_refused_before_reading(tmp_path):
    p = tmp_path / "huge.csv"
    with open(p, "wb") as fh:
        fh.truncate(3 * 1024**3)  # sparse: no disk space used
    for reader in (read_csv_frf, read_uff, describe_file):
        with pytest.raises(FormatError, match="more than the input-size limit of 2147483648"):
            reader(p)


def test_a_pipe_beyond_the_limit_is_refused(tmp_path):
    p = _frf_file(tmp_path)
    r, t = _pipe_path(p.read_bytes())
    try:
        with pytest.raises(FormatError, match="holds more, more than the input-size limit of 100"):
            _run_with_guard(lambda: read_uff(f"/dev/fd/{r}", max_bytes=100))
    finally:
        os.close(r)
        t.join(10)


def test_a_very_wide_csv_row_fails_at_once_naming_the_line(tmp_path):
    p = tmp_path / "wide.csv"
    row = ",".join(["1"] * 300_000)
    p.write_text("f,re,im\n1,2,3\n" + row + "\n")
    with pytest.raises(FormatError, match="row holds 300000 fields") as exc:
        read_csv_frf(p)
    assert exc.value.line == 3
    p.write_text(" ".join(["1"] * 300_000) + "\n")
    with pytest.raises(FormatError, match="row holds 300000 fields"):
        read_csv_frf(p)


# ------------------------------------------------- row 13: terminal control characters
def test_info_escapes_control_characters(tmp_path, capsys):
    evil = "\x1b[31mm/s^2\x1b[0m"
    p = tmp_path / "ansi.uff"
    write_uff(p, [UFFRecord(58, _h(ordinate_axis_units_lab=evil, id1="\x1b]0;title\x07"), x=X, y=Y)])
    assert main(["info", str(p)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b[31mm/s^2\\x1b[0m/N" in out
    assert main(["info", "--json", str(p)]) == 0
    data = json.loads(capsys.readouterr().out)  # JSON escapes them itself and keeps the label exact
    assert data["datasets"][0]["y_unit"] == evil + "/N"


# ------------------------------------------------- rows 1, 2: outputs
def test_writing_to_a_fifo_writes_through_and_keeps_the_fifo(tmp_path):
    fifo = tmp_path / "out.uff"
    os.mkfifo(fifo)
    recs = [UFFRecord(58, _h(), x=X, y=Y)]
    got = {}

    def reader():
        with open(fifo, "rb") as fh:
            got["data"] = fh.read()

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    import time

    deadline = time.monotonic() + 30
    while True:
        try:
            _run_with_guard(lambda: write_uff(fifo, recs))
            break
        except DataError as exc:  # the reader thread has not opened its end yet
            assert "no reader" in str(exc)
            assert time.monotonic() < deadline
            time.sleep(0.01)
    t.join(10)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert got["data"] == format_uff(recs)
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".tmp")]


def test_fifo_without_reader_is_refused_at_once(tmp_path):
    fifo = tmp_path / "out.uff"
    os.mkfifo(fifo)
    with pytest.raises(DataError, match="no reader"):
        _run_with_guard(lambda: write_uff(fifo, [UFFRecord(58, _h(), x=X, y=Y)]))
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_character_device_output_is_written_through_not_replaced(tmp_path):
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a /dev/null node of our own
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot create a device node here: {exc}")
    write_uff(node, [UFFRecord(58, _h(), x=X, y=Y)])
    write_bytes(node, b"abc")
    from ematk.io import save_store

    save_store(node, {"x": np.arange(3.0)}, overwrite=True)
    assert stat.S_ISCHR(os.stat(node).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["null"]


def test_folder_output_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(DataError, match="it is a folder"):
        write_bytes(tmp_path / "d", b"x")


def test_stale_temporaries_of_killed_writers_are_removed(tmp_path):
    target = tmp_path / "out.uff"
    dead = tmp_path / ".out.uff.2147483646.abcd1234.tmp"  # no such process
    live = tmp_path / f".out.uff.{os.getpid()}.zzzz9999.tmp"  # a concurrent writer: ours
    other = tmp_path / ".out.uff.123.abcd1234.tmp.tmp"  # another file's temporary name
    old_style = tmp_path / ".out.uff.k2j3h4g5.tmp"  # earlier naming, no pid: ignored
    for f in (dead, live, other, old_style):
        f.write_bytes(b"partial")
    write_uff(target, [UFFRecord(58, _h(), x=X, y=Y)])
    names = set(os.listdir(tmp_path))
    assert dead.name not in names
    assert {live.name, other.name, old_style.name, "out.uff"} <= names
    assert clean_stale_temporaries(target) == []
    assert len(read_uff(target)) == 1


def test_temporary_names_carry_the_pid(tmp_path, monkeypatch):
    import ematk.io._atomic as atomic

    seen = []
    real = atomic.tempfile.mkstemp

    def spy(*a, **k):
        fd, name = real(*a, **k)
        seen.append(os.path.basename(name))
        return fd, name

    monkeypatch.setattr(atomic.tempfile, "mkstemp", spy)
    write_bytes(tmp_path / "r.html", b"x")
    (name,) = seen
    assert name.startswith(f".r.html.{os.getpid()}.") and name.endswith(".tmp")


def test_check_not_input_sees_symlinks_and_hard_links(tmp_path):
    src = _frf_file(tmp_path, "in.uff")
    (tmp_path / "sym.uff").symlink_to(src)
    os.link(src, tmp_path / "hard.uff")
    (tmp_path / "dirlink").symlink_to(tmp_path, target_is_directory=True)
    for out in ("sym.uff", "hard.uff", "dirlink/in.uff", "./in.uff"):
        with pytest.raises(DataError, match="refusing to overwrite input file"):
            check_not_input(tmp_path / out, [src])
    check_not_input(tmp_path / "other.uff", [src])  # a new name is fine
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    check_not_input(loop, [src])  # a symlink loop is no input (and does not raise)
    with pytest.raises(DataError, match="refusing"):
        write_bytes(tmp_path / "hard.uff", b"x", inputs=[src])
    assert read_uff(src)[0].header["rsp_node"] == 2


def test_open_input_regular_file_is_lazy(tmp_path):
    p = _frf_file(tmp_path)
    src = open_input(p)
    assert not src.is_stream and src.size == p.stat().st_size and os.fspath(src) == str(p)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert src.head(6) == b"    -1"


# ------------------------------------------------- found by the fuzz suite
def test_a_damaged_first_row_is_not_taken_for_a_header(tmp_path):
    good = b"0.0\t(1+2j)\n1.0\t(3+4j)\n2.0\t(5+6j)\n"
    assert read_csv_frf(_write(tmp_path / "g.csv", good)).n_f == 3
    with pytest.raises(FormatError, match="line 1") as exc:  # was: line 1 read as a header, silently dropped
        read_csv_frf(_write(tmp_path / "b.csv", b"?.0" + good[3:]))
    assert exc.value.line == 1
    with pytest.raises(FormatError, match="line 1"):
        read_csv_frf(_write(tmp_path / "one.csv", b"(1+2?)\n(3+4j)\n"), f0=0.0, df=1.0)
    assert read_csv_frf(_write(tmp_path / "h.csv", b"H\n(1+2j)\n(3+4j)\n"), f0=0.0, df=1.0).n_f == 2


def test_a_comment_line_does_not_change_the_separator(tmp_path):
    text = b"f_hz;coherence 2Z+/1Z+\n# measured, 2026, ok\n0.0;0.5\n1.0;0.25\n"
    c = read_csv_coherence(_write(tmp_path / "c.csv", text))
    np.testing.assert_array_equal(c.coherence[:, 0, 0], [0.5, 0.25])


def test_a_broken_zlib_stream_in_a_mat_file_is_a_format_error(tmp_path):
    import io as _io

    import scipy.io

    from ematk.io import read_mat_frf

    bio = _io.BytesIO()
    scipy.io.savemat(bio, {"f": np.arange(1.0, 33.0), "H": np.ones(32) * (1 + 1j)}, do_compression=True)
    buf = bytearray(bio.getvalue())
    buf[200] ^= 0x10  # inside the compressed data of the first variable
    p = _write(tmp_path / "z.mat", bytes(buf))
    with pytest.raises(FormatError, match="not a readable MATLAB file") as exc:
        read_mat_frf(p)
    assert exc.value.path == str(p)


@pytest.mark.parametrize("label", ["g's", "V", "Pa"])
def test_resolve_unit_label_for_response_records(label):
    from ematk.io import resolve_unit_label

    motion = {(1, -2, 0), (1, -1, 0), (1, 0, 0)}
    with pytest.raises(FormatError, match=repr(label)) as exc:
        resolve_unit_label(label, motion, path="t.uff", record=4, what="response unit")
    assert str(exc.value).startswith("t.uff, dataset 4: response unit")
    with pytest.warns(UserWarning, match=f"t.uff: dataset 4: response unit {label!r}"):
        assert resolve_unit_label(label, motion, strict=False, path="t.uff", record=4, what="response unit") is None
    scale, dims = resolve_unit_label("mg", motion)
    assert dims == (1, -2, 0) and scale == pytest.approx(1e-3 * G0, rel=1e-15)
    assert resolve_unit_label("NONE", motion) is None and resolve_unit_label("", motion) is None
