"""`ematk batch` on a real dask LocalCluster (2 worker processes): rows equal `ematk update --json`, a bad
file becomes an error row, resume skips unchanged files, a killed worker's file is re-run, and the HTML
report is self-contained and escapes file names."""

from __future__ import annotations

import functools
import json
import logging
import re
import shutil
from pathlib import Path

import pytest

from ematk.campaign import read_results, run_campaign
from ematk.campaign._faults import kill_worker_once, raise_once
from ematk.cli import main

pytest.importorskip("distributed")

MEAS = Path(__file__).resolve().parents[2] / "measurements"
SRC = MEAS / "beam_fig4_frf.uff"
# a cheap identification (one channel, 300 lines, no global stage): ~1 s of CPU per file
OPTS = ["--band", "20", "1000", "--global-stage", "none", "--response", "3Z+", "--reference", "1Z+"]
OPTIONS = {"band": [20.0, 1000.0], "global_stage": "none", "response": ["3Z+"], "reference": ["1Z+"]}
EVIL = "<script>alert(1)<script>&\"q.uff"


@pytest.fixture(scope="module")
def cluster():
    import dask
    from dask.distributed import LocalCluster

    from ematk.campaign.runner import WORKER_CONFIG

    with dask.config.set(WORKER_CONFIG), LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR, env={"OPENBLAS_NUM_THREADS": "1"}) as c:
        yield c


@pytest.fixture(scope="module")
def update_json():
    """`ematk update FILE --json` with the same options, in this process (the reference)."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["update", str(SRC), *OPTS, "--json"])
    assert code == 0
    return json.loads(buf.getvalue())


@pytest.fixture()
def files(tmp_path):
    d = tmp_path / "in"
    d.mkdir()
    shutil.copy(SRC, d / "a.uff")
    shutil.copy(SRC, d / EVIL)
    (d / "bad.uff").write_text("this is not a universal file\n")
    return d


def _same_as_update(row, ref):
    """Every key of the update object is in the row with the same value (wall_time apart)."""
    for k, v in ref.items():
        if k == "wall_time":
            continue
        assert k in row, k
        if k == "params":
            assert set(row[k]) == set(v)
            for n, pv in v.items():
                assert row[k][n]["value"] == pytest.approx(pv["value"], rel=1e-12), n
                assert row[k][n]["stderr"] == pytest.approx(pv["stderr"], rel=1e-9), n
        elif isinstance(v, float):
            assert row[k] == pytest.approx(v, rel=1e-12), k
        elif k == "fixed":
            assert row[k] == pytest.approx(v, rel=1e-12)
        else:
            assert row[k] == v, k


def test_rows_equal_update_bad_file_is_error_row_and_resume(cluster, files, update_json, tmp_path, capsys):
    out = tmp_path / "campaign"
    s = run_campaign([str(files / "*.uff")], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False)
    assert (s["files"], s["ran"], s["skipped"], s["ok"], s["inadequate"], s["error"]) == (3, 3, 0, 2, 0, 1)
    rows = {Path(r["file"]).name: r for r in read_results(out / "results.jsonl")}
    assert set(rows) == {"a.uff", EVIL, "bad.uff"}
    for name in ("a.uff", EVIL):
        assert rows[name]["status"] == "ok"
        _same_as_update(rows[name], update_json)
        assert rows[name]["band_hz"] == [20.0, 1000.0]
        assert len(rows[name]["input_sha256"]) == 64 and rows[name]["options_sha256"] == s["options_sha256"]
    # the error row carries the one-line message that `ematk update` prints for the same file
    assert main(["update", str(files / "bad.uff"), *OPTS, "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert rows["bad.uff"]["status"] == "error"
    assert err == f"ematk update: error: {rows['bad.uff']['error']}"
    assert "\n" not in rows["bad.uff"]["error"]
    # summary.csv: one flat row per file
    csv_lines = (out / "summary.csv").read_text().splitlines()
    assert len(csv_lines) == 4 and csv_lines[0].startswith("file,status,")
    # summary.html: self-contained (no external resource), file names escaped
    page = (out / "summary.html").read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", page, flags=re.I)
    assert "http://" not in page and "https://" not in page
    assert "<script" not in page.lower()
    assert "&lt;script&gt;alert(1)&lt;script&gt;&amp;&quot;q.uff" in page
    imgs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(imgs) == 2 and all(s.startswith("data:image/png;base64,") for s in imgs)

    # rerun: the unchanged files are skipped (the error row is tried again)
    s2 = run_campaign([str(files / "*.uff")], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False)
    assert (s2["ran"], s2["skipped"], s2["ok"], s2["error"]) == (1, 2, 2, 1)
    assert len(read_results(out / "results.jsonl")) == 3  # compacted: one row per file
    # change one file: only it (and the error) run again; new hash in its row
    old_sha = rows["a.uff"]["input_sha256"]
    with open(files / "a.uff", "ab") as fh:  # one more (blank) record line at the end: other bytes, same data
        fh.write(b"\n")
    s3 = run_campaign([str(files / "*.uff")], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False)
    new = {Path(r["file"]).name: r for r in read_results(out / "results.jsonl")}
    assert (s3["ran"], s3["skipped"]) == (2, 1)
    assert new["a.uff"]["input_sha256"] != old_sha and new["a.uff"]["status"] == "ok"
    assert new[EVIL]["pid"] == rows[EVIL]["pid"] and new[EVIL]["elapsed_s"] == rows[EVIL]["elapsed_s"]
    # other options: nothing is skipped
    s4 = run_campaign([str(files / "a.uff")], out, dict(OPTIONS, vary="kbar,gamma"),
                      scheduler=cluster.scheduler_address, progress=False, report=False)
    assert (s4["ran"], s4["skipped"]) == (1, 0)


def test_worker_killed_mid_task_file_is_rerun(cluster, files, tmp_path):
    markers = tmp_path / "markers"
    markers.mkdir()
    out = tmp_path / "campaign"
    job = functools.partial(kill_worker_once, marker_dir=str(markers), victim="a.uff")
    s = run_campaign([str(files / "a.uff"), str(files / "bad.uff")], out, OPTIONS,
                     scheduler=cluster.scheduler_address, progress=False, job=job, report=False)
    killed = list(markers.glob("killed-*"))
    assert len(killed) == 1  # the first attempt did kill its worker
    assert (s["ok"], s["error"]) == (1, 1)
    rows = {Path(r["file"]).name: r for r in read_results(out / "results.jsonl")}
    assert rows["a.uff"]["status"] == "ok"
    assert str(rows["a.uff"]["pid"]) != killed[0].name.split("-", 1)[1]  # done by another process


def test_task_exception_is_retried_then_recorded(cluster, files, tmp_path):
    out = tmp_path / "campaign"
    m1 = tmp_path / "m1"
    m1.mkdir()
    s = run_campaign([str(files / "a.uff")], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False,
                     job=functools.partial(raise_once, marker_dir=str(m1)), retries=1, report=False)
    assert (s["ok"], s["error"]) == (1, 0)
    m2 = tmp_path / "m2"
    m2.mkdir()
    s = run_campaign([str(files / "a.uff")], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False,
                     job=functools.partial(raise_once, marker_dir=str(m2)), retries=0, report=False, force=True)
    assert (s["ok"], s["error"]) == (0, 1)
    assert s["errors"][0]["error"] == "RuntimeError: transient failure (test)"


def test_cli_batch_on_its_own_local_cluster(files, tmp_path, capsys):
    out = tmp_path / "campaign"
    code = main(["batch", str(files / "a.uff"), str(files / "bad.uff"), str(files / "missing.uff"), "--out", str(out),
                 "--workers", "1", *OPTS, "--json"])
    s = json.loads(capsys.readouterr().out)
    assert code == 1  # two files are errors
    assert (s["files"], s["ok"], s["error"], s["ran"], s["skipped"]) == (3, 1, 2, 3, 0)
    assert "No such file" in {Path(e["file"]).name: e["error"] for e in s["errors"]}["missing.uff"]
    assert Path(s["summary_html"]).is_file() and Path(s["summary_csv"]).is_file()
    code = main(["batch", str(files / "a.uff"), "--out", str(out), *OPTS, "--json"])  # nothing to run
    s = json.loads(capsys.readouterr().out)
    assert code == 0 and (s["files"], s["skipped"], s["ran"], s["ok"]) == (1, 1, 0, 1)


def test_cli_batch_no_input_is_usage_error(tmp_path, capsys):
    assert main(["batch", str(tmp_path / "*.uff"), "--out", str(tmp_path / "o")]) == 2
    assert "no input file" in capsys.readouterr().err
