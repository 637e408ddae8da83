"""UFF datasets 2412 (elements), 2414 (analysis results), 2467 (groups), 2400 (model header), 1858 (qualifiers).

pyuff (a test dependency) is the oracle on the real files and on a spec-conforming text; where pyuff
misreads (an element with more than 8 nodes spans several lines) the expected values are written out.
"""

from __future__ import annotations

import contextlib
import io
import json
import warnings

import numpy as np
import pytest
import pyuff

from ematk.cli import main
from ematk.errors import FormatError
from ematk.io import describe_file, read_uff
from ematk.io.uff import READ_DATASETS, UFFSkipWarning

SYNTH = """\
    -1
  2400
          12     1     0           1
Model name here
part no 7
 0 1 0 0 1 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
20-Dec-26 12:34:56            0           0           0
           3
    -1
    -1
  1858
           1           0           1           0           0           0
     0     4     3     2     0     0     0     0     0     0     0     0
  0.0000000E+00  0.0000000E+00  0.0000000E+00  1.0240000E+03  0.0000000E+00
  0.0000000E+00  0.0000000E+00  0.0000000E+00  0.0000000E+00  2.5000000E-01
  0.0000000E+00  0.0000000E+00  0.0000000E+00  0.0000000E+00  0.0000000E+00
X+    Z-
NONE
    -1
    -1
  2467
         1         0         0         0         0         0         0         3
group one
         8         1         0         0         8         2         0         0
         8         5         0         0
         2         0         0         0         0         0         0         2
second
         7        11         0         0         7        12         0         0
    -1
    -1
  2412
        11        21         1         1         7         2
         0         1         1
         1         2
        12       115         1         1         7        20
         1         2         3         4         5         6         7         8
         9        10        11        12        13        14        15        16
        17        18        19        20
        13        44         0         0         1         4
         1         2         3         4
    -1
    -1
  2414
         7
Mode 1
         1
NONE
NONE
NONE
NONE
NONE
         1         2         2         8         5         3
         1         0         1         0         1         1         0         0
         0         0
  0.00000E+00  1.23450E+02  6.01630E+05  1.00000E+00  1.00000E-02  0.00000E+00
  0.00000E+00  0.00000E+00  0.00000E+00  0.00000E+00  0.00000E+00  0.00000E+00
         1
  1.00000E+00  0.00000E+00 -2.00000E+00  5.00000E-01  3.00000E-01  0.00000E+00
         2
 -4.00000E-01  1.00000E-01  5.00000E+00  0.00000E+00  6.00000E+00 -2.00000E+00
    -1
"""


def _pyuff(path):
    with contextlib.redirect_stdout(io.StringIO()):  # pyuff's 2467 reader prints
        sets = pyuff.UFF(str(path)).read_sets()
    return [sets] if isinstance(sets, dict) else sets


def _elements_pyuff(d: dict) -> dict[int, tuple[int, list[int]]]:
    """{element: (descriptor, node labels)} from pyuff's 2412 dict."""
    out = {}
    for key, items in d.items():
        if isinstance(key, int):
            for e in items:
                out[e["element_nums"]] = (e["fe_descriptor"], list(e["nodes_nums"]))
    return out


def _elements_ours(r) -> dict[int, tuple[int, list[int]]]:
    d = r.data
    return {int(e): (int(t), d["connectivity"][d["offsets"][k] : d["offsets"][k + 1]].tolist())
            for k, (e, t) in enumerate(zip(d["element"], d["fe_descriptor"]))}


@pytest.mark.parametrize("name", ["heat_engine_housing.uff", "mesh_Oros-modal_uff15_uff2412.uff"])
def test_real_files_elements_and_results_match_pyuff(pyuff_data, name):
    path = pyuff_data / name
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing skipped any more
        ours = read_uff(path)
    theirs = _pyuff(path)
    assert [r.number for r in ours] == [d["type"] for d in theirs]
    for a, b in zip(ours, theirs):
        if a.number == 2412:
            assert _elements_ours(a) == _elements_pyuff(b)
            assert a.data["n_nodes"].tolist() == [len(v[1]) for v in _elements_pyuff(b).values()]
        if a.number == 2414:
            assert a.header["analysis_dataset_name"] == b["analysis_dataset_name"] == "Temperature"
            for k in ("dataset_location", "model_type", "analysis_type", "data_characteristic", "result_type",
                      "data_type", "number_of_data_values_for_the_data_component"):
                assert a.header[k] == b[k], k
            np.testing.assert_array_equal(a.data["node"], b["node_nums"])
            np.testing.assert_array_equal(a.data["values"], np.array(b["data_at_node"]))


def test_spec_text_matches_pyuff(tmp_path):
    p = tmp_path / "synth.uff"
    p.write_text(SYNTH)
    ours = {r.number: r for r in read_uff(p)}
    theirs = {d["type"]: d for d in _pyuff(p)}
    assert sorted(ours) == [1858, 2400, 2412, 2414, 2467]
    for n in (2400, 1858):
        for k, v in ours[n].header.items():
            assert v == theirs[n][k], (n, k)
    g = ours[2467].data
    tg = theirs[2467]["groups"]
    assert g["group"].tolist() == [t["group_number"] for t in tg] == [1, 2]
    assert g["name"] == [t["group_name"] for t in tg] == ["group one", "second"]
    for k, (a, b) in enumerate(zip(g["offsets"][:-1], g["offsets"][1:])):
        np.testing.assert_array_equal(g["entity_tag"][a:b], tg[k]["entity_tag"])
        np.testing.assert_array_equal(g["entity_type"][a:b], tg[k]["entity_type_code"])
    r = ours[2414]
    t = theirs[2414]
    assert (r.header["frequency"], r.header["mode_number"], r.header["viscous_damping"]) == (123.45, 1, 0.01)
    assert r.header["frequency"] == t["record12_field2"]
    flat = np.array(t["data_at_node"])  # pyuff: real and imaginary parts interleaved
    np.testing.assert_array_equal(r.data["values"], flat[:, 0::2] + 1j * flat[:, 1::2])
    assert r.data["values"].shape == (2, 3)


def test_elements_beam_record_and_more_than_eight_nodes(tmp_path):
    p = tmp_path / "synth.uff"
    p.write_text(SYNTH)
    (e,) = [r for r in read_uff(p) if r.number == 2412]
    assert _elements_ours(e) == {11: (21, [1, 2]), 12: (115, list(range(1, 21))), 13: (44, [1, 2, 3, 4])}
    assert e.data["beam"].tolist() == [[0, 1, 1], [-1, -1, -1], [-1, -1, -1]]
    assert e.data["color"].tolist() == [7, 7, 1]
    # pyuff reads only the first line of the 20 node labels and then mistakes the next line for an element
    assert 9 in _elements_pyuff(next(d for d in _pyuff(p) if d["type"] == 2412))


def test_truncated_element_list_names_dataset_and_line(tmp_path):
    bad = SYNTH.replace("        17        18        19        20\n", "")
    p = tmp_path / "bad.uff"
    p.write_text(bad)
    with pytest.raises(FormatError, match="element 12: 20 integers|node labels") as exc:
        read_uff(p)
    assert exc.value.record == 3 and exc.value.line is not None and exc.value.path == str(p)


def test_data_at_points_is_skipped_and_listed_with_the_reason(tmp_path, capsys):
    text = SYNTH.replace("Mode 1\n         1\n", "Mode 1\n         5\n")
    p = tmp_path / "points.uff"
    p.write_text(text)
    with pytest.warns(UFFSkipWarning, match="dataset 2414 \\(dataset index 4\\): dataset location 5"):
        recs = read_uff(p)
    assert [r.number for r in recs] == [2400, 1858, 2467, 2412]
    assert main(["info", "--json", str(p)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["skipped"] == [{"index": 4, "number": 2414, "reason": "dataset location 5 (data at points) is not supported"}]


def test_info_json_lists_every_skipped_dataset(tmp_path, capsys):
    text = SYNTH + "    -1\n  2477\nsomething\n    -1\n    -1\n  9999\nmore\n    -1\n"
    p = tmp_path / "skip.uff"
    p.write_text(text)
    assert main(["info", "--json", str(p)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["skipped"] == [{"index": 5, "number": 2477, "reason": "not supported"},
                              {"index": 6, "number": 9999, "reason": "not supported"}]
    assert [d["number"] for d in out["datasets"]] == [2400, 1858, 2467, 2412, 2414]
    assert main(["info", str(p)]) == 0
    notes = [s for s in capsys.readouterr().out.splitlines() if s.startswith("note:")]
    assert len(notes) == 2 and "2477" in notes[0] and "9999" in notes[1]
    with pytest.warns(UFFSkipWarning):
        assert describe_file(p)["skipped"][0]["number"] == 2477
    assert set(READ_DATASETS) >= {1858, 2400, 2412, 2414, 2467}
