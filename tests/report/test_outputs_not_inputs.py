"""Issue 16 item 1: no command overwrites one of its inputs, whatever output name collides.

``ematk report IN --out DIR`` writes ``DIR/report.html``, one ``DIR/<figure>.png`` per figure and,
with ``--pdf``, ``DIR/report.pdf``; ``ematk frf IN -o OUT`` writes OUT.  Each case puts a copy of a
real lab file under one of those names, runs the command on it and checks the exit code 2, the one-line
message (no traceback) and that the input is byte-identical afterwards (and nothing else was written).
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

from ematk.cli import main
from ematk.errors import DataError
from ematk.report.content import FIGURE_STEMS, comparison_document
from ematk.report.html import build_report, report_paths

from .test_content import _inputs

MEAS = Path(__file__).resolve().parents[2] / "measurements"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _expect_refusal(capsys, argv, victim: Path, before: str, out_dir: Path) -> None:
    listing = sorted(os.listdir(out_dir))
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err
    assert "refusing to overwrite input file" in err and "Traceback" not in err
    assert err.count("\n") == 1  # one line
    assert _sha(victim) == before  # the input is untouched
    assert sorted(os.listdir(out_dir)) == listing  # and nothing was written next to it


@pytest.mark.parametrize("name", ["report.html", "coherence.png", "stabilization.png", "frf_realimag.png",
                                  "frf_magphase.png", "frf_channels.png", "residuals.png", "mode_shapes.png",
                                  "complex_plane.png"])
def test_report_refuses_an_output_name_that_is_its_input(tmp_path, capsys, name):
    victim = tmp_path / name
    shutil.copyfile(MEAS / "beam_fig4_frf.uff", victim)
    before = _sha(victim)
    _expect_refusal(capsys, ["report", victim, "--out", tmp_path], victim, before, tmp_path)


def test_report_refuses_the_pdf_name_only_with_pdf(tmp_path, capsys):
    victim = tmp_path / "report.pdf"
    shutil.copyfile(MEAS / "beam_fig4_frf.uff", victim)
    before = _sha(victim)
    _expect_refusal(capsys, ["report", victim, "--out", tmp_path, "--pdf"], victim, before, tmp_path)


def test_report_refuses_a_hard_link_to_its_input(tmp_path, capsys):
    src = tmp_path / "lab" / "test.uff"
    src.parent.mkdir()
    shutil.copyfile(MEAS / "beam_fig4_frf.uff", src)
    out = tmp_path / "out"
    out.mkdir()
    os.link(src, out / "coherence.png")
    before = _sha(src)
    _expect_refusal(capsys, ["report", src, "--out", out], src, before, out)


def test_report_refuses_through_a_symlinked_directory(tmp_path, capsys):
    victim = tmp_path / "report.html"
    shutil.copyfile(MEAS / "beam_fig4_frf.uff", victim)
    (tmp_path / "alias").symlink_to(tmp_path, target_is_directory=True)
    before = _sha(victim)
    _expect_refusal(capsys, ["report", victim, "--out", tmp_path / "alias"], victim, before, tmp_path)


def test_figure_stems_cover_every_figure_of_a_document(synthetic_frfs):
    doc = comparison_document(_inputs(synthetic_frfs))
    stems = [b.stem for b in doc.figures()]
    assert stems and set(stems) <= set(FIGURE_STEMS)


def test_build_report_checks_every_output_before_writing_anything(synthetic_frfs, tmp_path):
    doc = comparison_document(_inputs(synthetic_frfs))
    stems = [b.stem for b in doc.figures()]
    assert [p.name for p in report_paths(tmp_path, stems=stems, pdf=True)] == (
        ["report.html"] + [f"{s}.png" for s in stems] + ["report.pdf"])
    victim = tmp_path / f"{stems[-1]}.png"  # the last file written: the check must come first
    victim.write_bytes(b"input data")
    with pytest.raises(DataError, match="refusing to overwrite input file"):
        build_report(doc, tmp_path, inputs=[victim])
    assert sorted(os.listdir(tmp_path)) == [victim.name] and victim.read_bytes() == b"input data"
    files = build_report(doc, tmp_path / "ok", inputs=[victim])  # other names: written
    assert files.html.exists() and len(files.pngs) == len(stems)


def test_frf_refuses_to_write_onto_its_input(tmp_path, capsys):
    victim = tmp_path / "t.uff"
    shutil.copyfile(MEAS / "beam_fig4_time.uff", victim)
    before = _sha(victim)
    _expect_refusal(capsys, ["frf", victim, "-o", victim], victim, before, tmp_path)
    link = tmp_path / "link.uff"
    os.link(victim, link)
    _expect_refusal(capsys, ["frf", victim, "-o", link], victim, before, tmp_path)
