"""Identified modes written as UFF 2414 (and 55) and read back (issue 15 item 4).

Checked against ematk's own 2414 reader, against pyuff's reader and writer
(the pinned test dependency), and on the real FE file of ../shared
(heat_engine_housing.uff: 2411, 2412, 2414), read in place.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import pyuff  # noqa: E402  (pinned test dependency: a missing pyuff fails, never skips)

from ematk.cli import main
from ematk.errors import DataError
from ematk.io import (
    UFFRecord,
    format_uff,
    modes_to_uff2414,
    read_modes_uff,
    read_uff,
    records_to_modes,
    write_modes_uff,
    write_uff,
)

SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "pyuff"
MEAS = Path(__file__).resolve().parents[2] / "measurements"


def _modes(seed: int = 0, rot: bool = False):
    rng = np.random.default_rng(seed)
    dofs = ["1Z+", "2Y-", "1X+", "3Z-", "4X-", "4Y+"] + (["2RY+"] if rot else [])
    f = np.array([12.5, 88.123456, 1234.5678])
    eta = np.array([0.0031, 0.0452, 0.1])
    shapes = rng.standard_normal((len(dofs), 3)) + 1j * rng.standard_normal((len(dofs), 3))
    return f, eta, shapes, dofs


def _expected(shapes, dofs):
    """Shapes per (node, +direction) after the sign of each DOF label."""
    out = {}
    for r, d in enumerate(dofs):
        key = f"{d[:-1]}+"
        out[key] = shapes[r] * (-1 if d.endswith("-") else 1)
    return out


@pytest.mark.parametrize("dataset", [2414, 55])
def test_round_trip(tmp_path, dataset):
    f, eta, shapes, dofs = _modes()
    p = tmp_path / "modes.uff"
    write_modes_uff(p, f, eta, shapes, dofs, dataset=dataset, geometry={1: [0, 0, 0], 2: [1, 0, 0], 3: [0, 1, 0],
                                                                          4: [0, 0, 1]})
    m = read_modes_uff(p)
    assert m.dataset == dataset
    # 2414: frequency and loss factor from their own fields (7 digits); 55: from the complex eigenvalue
    assert np.allclose(m.f_hz, f, rtol=1e-6) and np.allclose(m.eta, eta, rtol=2e-5)
    exp = _expected(shapes, dofs)
    assert sorted(m.dofs) == sorted(exp)
    for k, d in enumerate(m.dofs):
        assert np.allclose(m.shapes[k], exp[d], rtol=2e-6, atol=1e-6 * np.abs(shapes).max())
    recs = read_uff(p)
    assert recs[0].number == 2411 and sorted(recs[0].data["node"].tolist()) == [1, 2, 3, 4]


def test_2414_header_fields_as_the_spec_names_them():
    f, eta, shapes, dofs = _modes()
    recs = modes_to_uff2414(f, eta, shapes, dofs)
    text = format_uff(recs).decode()
    back = [r for r in read_uff_bytes(text) if r.number == 2414]
    for m, r in enumerate(back):
        h = r.header
        assert (h["analysis_type"], h["dataset_location"], h["data_type"], h["data_characteristic"],
                h["result_type"], h["number_of_data_values_for_the_data_component"]) == (3, 1, 5, 2, 8, 3)
        assert h["mode_number"] == m + 1
        assert h["frequency"] == pytest.approx(f[m], rel=1e-6)
        assert h["hysteretic_damping"] == pytest.approx(eta[m], rel=1e-6)
        # s = i omega_p, omega_p = omega_r sqrt(1 + i eta): Re s < 0 (damped), Im s ~ omega_r
        wp = 2 * np.pi * f[m] * np.sqrt(1 + 1j * eta[m])
        assert h["complex_eigenvalue"] == pytest.approx(1j * wp, rel=1e-5)
        assert h["viscous_damping"] == pytest.approx(wp.imag / abs(wp), rel=1e-5)
        assert r.data["values"].shape == (4, 3)


def read_uff_bytes(text: str):
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".uff", delete=False) as fh:
        fh.write(text)
    try:
        return read_uff(fh.name)
    finally:
        Path(fh.name).unlink()


def test_rotations_need_six_components_and_normal_modes_are_real(tmp_path):
    f, eta, shapes, dofs = _modes(rot=True)
    with pytest.raises(DataError, match="n_components=6"):
        modes_to_uff2414(f, eta, shapes, dofs, n_components=3)
    recs = modes_to_uff2414(f, eta, shapes, dofs)
    assert recs[0].header["data_characteristic"] == 3 and recs[0].data["values"].shape[1] == 6
    write_uff(tmp_path / "m6.uff", recs)
    m = read_modes_uff(tmp_path / "m6.uff")
    assert "2RY+" in m.dofs and np.allclose(m.shapes[m.dofs.index("2RY+")], shapes[-1], rtol=1e-5)  # E13.5: 6 digits
    real = modes_to_uff2414(f, eta, np.abs(shapes) * np.exp(0.3j), dofs[:-1] + ["2Z+"], complex_modes=False)
    assert real[0].header["analysis_type"] == 2 and not np.iscomplexobj(real[0].data["values"])
    # a mode with one phase is written as its real shape (rotated by that phase), magnitudes kept
    assert np.allclose(np.abs(real[0].data["values"]).max(), np.abs(shapes[:, 0]).max())


def test_pyuff_reads_ematk_2414(tmp_path):
    f, eta, shapes, dofs = _modes(1)
    p = tmp_path / "modes.uff"
    write_modes_uff(p, f, eta, shapes, dofs)
    sets = pyuff.UFF(str(p)).read_sets()
    assert [s["type"] for s in sets] == [2414, 2414, 2414]
    exp = _expected(shapes, dofs)
    for m, s in enumerate(sets):
        assert s["analysis_type"] == 3 and s["data_type"] == 5
        assert s["record12_field2"] == pytest.approx(f[m], rel=1e-6)
        assert s["record12_field6"] == pytest.approx(eta[m], rel=1e-6)
        vals = {int(n): v for n, v in zip(s["node_nums"], s["data_at_node"])}
        for node in (1, 2, 3, 4):
            c = vals[node][0::2] + 1j * vals[node][1::2]
            for j, ax in enumerate("XYZ"):
                want = exp.get(f"{node}{ax}+", np.zeros(3))[m]
                assert c[j] == pytest.approx(want, rel=1e-5, abs=1e-6)  # E13.5 for negatives


def test_ematk_reads_pyuff_written_2414(tmp_path):
    """pyuff's writer (analysis type 5, named x/y/z complex fields) -> ematk's reader and records_to_modes."""
    rng = np.random.default_rng(3)
    nodes = np.array([3, 7, 9])
    x, y, z = (rng.standard_normal(3) + 1j * rng.standard_normal(3) for _ in range(3))
    ds = pyuff.prepare_2414(
        analysis_dataset_label=1, analysis_dataset_name="response at 123.4 Hz", dataset_location=1,
        id1="pyuff", id2="NONE", id3="NONE", id4="NONE", id5="NONE", model_type=1, analysis_type=5,
        data_characteristic=2, result_type=8, data_type=5, number_of_data_values_for_the_data_component=3,
        design_set_id=1, iteration_number=0, solution_set_id=1, boundary_condition=0, load_set=1, mode_number=0,
        time_step_number=0, frequency_number=1, creation_option=1, number_retained=1, time=0.0, frequency=123.4,
        eigenvalue=0.0, modal_mass=0.0, viscous_damping=0.0, hysteretic_damping=0.0, real_part_eigenvalue=0.0,
        imaginary_part_eigenvalue=0.0, real_part_of_modal_A_or_modal_mass=0.0,
        imaginary_part_of_modal_A_or_modal_mass=0.0, real_part_of_modal_B_or_modal_mass=0.0,
        imaginary_part_of_modal_B_or_modal_mass=0.0, node_nums=nodes, x=x, y=y, z=z)
    p = tmp_path / "pyuff.uff"
    pyuff.UFF(str(p)).write_sets(ds, mode="overwrite")
    (rec,) = read_uff(p)
    assert rec.header["frequency"] == pytest.approx(123.4) and rec.header["analysis_type"] == 5
    assert np.allclose(rec.data["values"], np.column_stack([x, y, z]), rtol=1e-5, atol=1e-6)
    m = records_to_modes([rec])
    assert m.f_hz[0] == pytest.approx(123.4) and "9Z+" in m.dofs


def test_real_fe_file_rewritten_by_ematk_reads_the_same(tmp_path):
    """heat_engine_housing.uff (../shared: 2411 nodes, 2412 elements, 2414 results) -> ematk writer -> same data."""
    src = SHARED / "heat_engine_housing.uff"
    recs = read_uff(src)
    keep = [r for r in recs if r.number in (2411, 2412, 2414)]
    assert [r.number for r in keep] == [2411, 2412, 2414]
    out = tmp_path / "rewritten.uff"
    write_uff(out, keep)
    back = read_uff(out)
    for a, b in zip(keep, back):
        assert a.number == b.number
        for key in a.data:
            assert np.allclose(np.asarray(a.data[key]), np.asarray(b.data[key]), rtol=1e-6), (a.number, key)
    h0, h1 = keep[2].header, back[2].header
    for key in ("analysis_type", "dataset_location", "data_type", "result_type", "int_values"):
        assert h0[key] == h1[key]
    # and pyuff reads ematk's 2412 and 2414 like the original
    ours, orig = pyuff.UFF(str(out)).read_sets(), pyuff.UFF(str(src)).read_sets()
    o12 = next(s for s in orig if s["type"] == 2412)
    e12 = next(s for s in ours if s["type"] == 2412)
    for key in o12:
        if isinstance(o12[key], dict):
            for k2 in o12[key]:
                assert np.array_equal(np.asarray(o12[key][k2]), np.asarray(e12[key][k2])), (key, k2)
    o14 = next(s for s in orig if s["type"] == 2414)
    e14 = next(s for s in ours if s["type"] == 2414)
    assert np.allclose(np.concatenate(o14["data_at_node"]), np.concatenate(e14["data_at_node"]), rtol=1e-6)


def test_never_overwrites_the_input(tmp_path):
    f, eta, shapes, dofs = _modes()
    victim = tmp_path / "in.uff"
    victim.write_bytes(b"precious")
    with pytest.raises(DataError):
        write_modes_uff(victim, f, eta, shapes, dofs, inputs=[victim])
    assert victim.read_bytes() == b"precious"
    with pytest.raises(DataError):
        write_modes_uff(tmp_path / "x.uff", f, eta, shapes, dofs, dataset=58)
    with pytest.raises(DataError):
        write_modes_uff(tmp_path / "x.uff", [np.nan, 1, 2], eta, shapes, dofs)
    assert not (tmp_path / "x.uff").exists()


def test_2412_elements_round_trip():
    d = {"element": np.array([1, 2, 3]), "fe_descriptor": np.array([11, 44, 41]),
         "connectivity": np.array([1, 2, 1, 2, 3, 4, 2, 3, 4]), "offsets": np.array([0, 2, 6, 9]),
         "n_nodes": np.array([2, 4, 3]), "beam": np.array([[0, 1, 1], [-1, -1, -1], [-1, -1, -1]])}
    (back,) = read_uff_bytes(format_uff([UFFRecord(2412, {}, data=d)]).decode())
    for key in ("element", "fe_descriptor", "connectivity", "offsets", "n_nodes"):
        assert np.array_equal(back.data[key], d[key]), key
    assert back.data["beam"][0].tolist() == [0, 1, 1]


@pytest.mark.parametrize("fmt", ["2414", "55"])
def test_fit_modes_out(tmp_path, capsys, fmt):
    out = tmp_path / f"modes_{fmt}.uff"
    src = MEAS / "beam_fig4_frf.uff"
    rc = main(["fit", str(src), "--method", "polymax", "--band", "150", "700", "--json",
               "--modes-out", str(out), "--modes-format", fmt])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    js = json.loads(cap.out)
    m = read_modes_uff(out)
    assert m.dataset == int(fmt)
    assert np.allclose(m.f_hz, [r["f_hz"] for r in js["modes"]], rtol=1e-6)
    assert np.allclose(m.eta, [r["eta"] for r in js["modes"]], rtol=1e-4, atol=1e-7)
    nodes = next(r for r in read_uff(out) if r.number == 2411)
    assert set(int(n) for n in nodes.data["node"]) >= {int(d[:-2]) for d in m.dofs}


def test_fit_modes_out_refuses_the_input(tmp_path, capsys):
    src = tmp_path / "frf.uff"
    src.write_bytes((MEAS / "beam_fig4_frf.uff").read_bytes())
    before = src.read_bytes()
    rc = main(["fit", str(src), "--method", "polymax", "--band", "150", "700", "--modes-out", str(src)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and src.read_bytes() == before
