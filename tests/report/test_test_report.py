"""The test-side modal report (issue 15 item 5): any FRF file, no beam model.

The synthetic structure is a lumped mass-spring plate (a different model from
every estimator: FRFs from the matrices by a direct solve per line, 1 % noise)
written with ematk.io as UFF 58 + 2411 nodes + 2412 quad elements into
tmp_path; its truth is the matrices' eigen-solution.  Real files are read from
../shared/data/pyuff (never copied).
"""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import numpy as np
import pytest

from ematk.cli import main
from ematk.io import Geometry, UFFRecord, frf_to_records, read_frf, read_geometry, write_uff
from ematk.modal import add_noise, frf_from_matrices
from ematk.report.geometry3d import decode_f32, nodal_shapes
from ematk.report.test_report import beam_layout_problem, run_test_report

SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "pyuff"
MEAS = Path(__file__).resolve().parents[2] / "measurements"


def plate_model(nx: int = 3, ny: int = 3, seed: int = 3):
    """Masses on a grid, grounded springs and springs between neighbours; quads of the grid."""
    rng = np.random.default_rng(seed)
    n = nx * ny
    xy = np.array([(0.2 * i, 0.15 * j) for j in range(ny) for i in range(nx)])
    M = np.diag(rng.uniform(0.8, 1.3, n))
    K = np.zeros((n, n))

    def link(a, b, k):
        K[a, a] += k
        K[b, b] += k
        K[a, b] -= k
        K[b, a] -= k

    quads = []
    for j in range(ny):
        for i in range(nx):
            a = j * nx + i
            K[a, a] += 6e4 * rng.uniform(0.7, 1.3)
            if i + 1 < nx:
                link(a, a + 1, 4e5 * rng.uniform(0.8, 1.2))
            if j + 1 < ny:
                link(a, a + nx, 4e5 * rng.uniform(0.8, 1.2))
            if i + 1 < nx and j + 1 < ny:
                quads.append([a, a + 1, a + nx + 1, a + nx])
    return xy, M, K, np.array(quads)


def truth(M, K):
    """Natural frequencies [Hz] and mass-normalised real shapes (n, n_modes) of the undamped plate."""
    ms = np.sqrt(np.diag(M))
    w2, v = np.linalg.eigh(K / ms[:, None] / ms[None, :])
    return np.sqrt(w2) / (2 * np.pi), v / ms[:, None]


def write_plate(path: Path, *, eta: float = 0.02, noise: float = 0.01, n_f: int = 601, f_max: float = 300.0,
                extra_node: bool = True) -> dict:
    """The plate's accelerances at every node (Z, every fifth DOF measured along -Z) as UFF with 2411 + 2412."""
    xy, M, K, quads = plate_model()
    n = len(xy)
    labels = [f"{k + 1}Z-" if k % 4 == 1 else f"{k + 1}Z+" for k in range(n)]
    f = np.linspace(0.0, f_max, n_f)
    frf = frf_from_matrices(f, M, K, D=eta * K, reference_index=[0], kind="accelerance", response=labels)
    sign = np.array([-1.0 if lab.endswith("-") else 1.0 for lab in labels])
    data = add_noise(frf.data * sign[None, :, None] * sign[0], noise, seed=11)  # a "-" DOF measures -z
    nodes = {k + 1: [float(xy[k, 0]), float(xy[k, 1]), 0.0] for k in range(n)}
    if extra_node:
        nodes[99] = [0.2, 0.15, -0.3]  # a stand below the middle: geometry only, no DOF
    recs = frf_to_records(frf.replace(data=data, metadata={"nodes": nodes, "name": "plate"}))
    q = quads + 1
    conn = list(q.reshape(-1))
    desc = [44] * len(q)
    offsets = list(range(0, 4 * len(q) + 1, 4))
    if extra_node:
        conn += [5, 99]
        desc.append(11)  # a rod from the middle node to the stand
        offsets.append(offsets[-1] + 2)
    recs.append(UFFRecord(2412, {}, data={
        "element": np.arange(1, len(desc) + 1), "fe_descriptor": np.array(desc), "connectivity": np.array(conn),
        "offsets": np.array(offsets), "n_nodes": np.diff(offsets)}))
    write_uff(path, recs)
    f_true, phi = truth(M, K)
    return {"labels": labels, "f_true": f_true, "phi": phi, "nodes": nodes, "M": M, "K": K}


@pytest.fixture(scope="module")
def plate_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("plate")
    info = write_plate(d / "plate.uff")
    run = run_test_report(d / "plate.uff", d / "out")
    return run, info, d


def _embedded(html: str) -> dict:
    m = re.search(r'<script type="application/json" class="mv-data">(.*?)</script>', html, re.S)
    assert m, "the mode view's data block is missing"
    return json.loads(m.group(1).replace("<\\/", "</"))


def test_modes_match_the_plate(plate_report):
    run, info, _ = plate_report
    f_true = info["f_true"]
    t = run.table
    assert t.n_modes == f_true.size  # every mode of the 9-DOF plate, nothing spurious
    f = np.sort(t.f_hz)
    # the plate's damping is eta = 0.02 (D = 0.02 K): f_r = omega_r / 2 pi is the undamped one
    assert np.max(np.abs(f - f_true) / f_true) < 2e-3
    assert np.allclose(t.eta, 0.02, atol=2e-3)
    # the standard deviations are finite and the truth lies within a few of them (a few draws: 5 sigma)
    assert np.all(np.isfinite(t.f_std)) and np.all(t.f_std > 0)
    assert np.all(np.abs(f - f_true) < 5 * t.f_std[np.argsort(t.f_hz)] + 1e-3 * f_true * 0.1)


def test_html_sections_tables_and_self_contained(plate_report):
    run, _, _ = plate_report
    html = run.files.html.read_text(encoding="utf-8")
    for title in ("Data", "Stabilisation diagram", "Modes", "AutoMAC", "Measured and synthesised FRFs",
                  "Mode shapes"):
        assert f"<h2>{title}</h2>" in html
    for table in ("data_summary", "channels", "modes", "automac", "shapes"):
        assert f'data-table="{table}"' in html
    assert not re.search(r"""\b(?:src|href)\s*=\s*["']?(?:https?:|//|file:)""", html)
    assert "<canvas" in html and 'class="mv-mode"' in html
    # the AutoMAC of well-separated modes: 1 on the diagonal, small elsewhere
    mac = run.table.mac()
    assert np.allclose(np.diag(mac), 1.0) and np.max(mac - np.diag(np.diag(mac))) < 0.3
    # 9 channels: the synthesis error per channel is of the order of the 1 % noise
    assert run.table.synthesis_error < 0.03
    assert sorted(p.name for p in run.files.pngs) == ["automac.png", "stabilisation.png", "synthesis.png"]
    assert run.notes == []  # no reason, no window, a clean geometry, and the fit warned of nothing


def test_embedded_shapes_are_the_true_modes_on_the_nodes(plate_report):
    """Decoded view data: coordinates of every node, z motion = the true mode (DOF signs applied), stand still."""
    run, info, _ = plate_report
    d = _embedded(run.files.html.read_text(encoding="utf-8"))
    geom = run.geometry
    assert d["n_nodes"] == geom.n_nodes == 10 and d["n_modes"] == run.table.n_modes
    xyz = decode_f32(d["xyz"]).reshape(-1, 3)
    assert np.allclose(xyz, geom.xyz, atol=1e-6)
    sh = decode_f32(d["shapes"]).reshape(d["n_modes"], d["n_nodes"], 3, 2)
    z = sh[..., 2, 0] + 1j * sh[..., 2, 1]
    assert np.all(sh[..., :2, :] == 0)  # Z DOFs only: no X/Y motion
    stand = list(geom.node).index(99)
    assert np.all(z[:, stand] == 0) and stand not in d["measured"]
    phi = info["phi"]  # (9, 9) true shapes of nodes 1..9, global +z
    order = np.argsort(run.table.f_hz)
    for r, m in enumerate(order):
        zr = z[m, :9]
        mac = abs(np.vdot(phi[:, r], zr)) ** 2 / (np.vdot(zr, zr).real * phi[:, r] @ phi[:, r])
        assert mac > 0.99, (r, mac)  # a wrong sign at the "-" DOFs would break this
    lines = np.frombuffer(__import__("base64").b64decode(d["lines"]), dtype="<i4").reshape(-1, 2)
    assert len(lines) == geom.n_lines == 12 + 1  # 4 quads share 12 edges, plus the rod to the stand


def test_cli_auto_picks_the_test_side_report_with_one_note(plate_report, tmp_path, capsys):
    _, _, d = plate_report
    rc = main(["report", str(d / "plate.uff"), "--out", str(tmp_path / "r"), "--json", "--no-refine"])
    cap = capsys.readouterr()
    assert rc == 0
    notes = [ln for ln in cap.err.splitlines() if ln.startswith("note:")]
    assert len(notes) == 1 and "test-side" in notes[0] and "not on a beam axis" in notes[0]
    js = json.loads(cap.out)
    assert js["kind"] == "test" and len(js["modes"]) == 9 and js["geometry"]["n_nodes"] == 10
    assert js["estimator"] == "polymax"  # --no-refine honoured: the linear poles, not "polymax+ml"
    assert (tmp_path / "r" / "report.html").exists()


def test_beam_layout_problem():
    assert beam_layout_problem(read_frf(MEAS / "beam_fig4_frf.uff")) is None  # the Fig. 4 test: beam report
    assert "no node coordinates" in beam_layout_problem(read_frf(MEAS / "beam_fig4_frf.csv"))
    frf = read_frf(MEAS / "beam_fig4_frf.uff")
    nodes = dict(frf.metadata["nodes"])
    k = next(iter(nodes))
    nodes[k] = [nodes[k][0], 0.2, 0.0]
    assert "not on a beam axis" in beam_layout_problem(frf.replace(metadata={**frf.metadata, "nodes": nodes}))
    nodes[k] = [2.5, 0.0, 0.0]
    assert "0 .. 0.9144 m" in beam_layout_problem(frf.replace(metadata={**frf.metadata, "nodes": nodes}))


def test_model_none_on_a_beam_file_gives_the_test_side_report(tmp_path, capsys):
    """The simulated Fig. 4 test (measurements/, its truth in truth.json): the modes of 150-700 Hz with the
    loss factors of the bare structure once the file's exponential window (tau = 0.2 s) is corrected for."""
    rc = main(["report", str(MEAS / "beam_fig4_frf.uff"), "--model", "none", "--band", "150", "700",
               "--out", str(tmp_path / "r"), "--json"])
    cap = capsys.readouterr()
    assert rc == 0
    notes = [ln for ln in cap.err.splitlines() if ln.startswith("note:")]
    assert len(notes) == 1 and "--model none" in notes[0]
    js = json.loads(cap.out)
    assert js["kind"] == "test" and js["window_tau_s"] == pytest.approx(0.2)
    truth = json.loads((MEAS / "truth.json").read_text())["modes_bare_structure"]
    f_t, eta_t = np.array(truth["f_hz"]), np.array(truth["eta"])
    sel = (f_t > 150) & (f_t < 700)
    f_found = np.array([m["f_hz"] for m in js["modes"]])
    eta_found = np.array([m["eta"] for m in js["modes"]])
    assert f_found.size == sel.sum() == 3
    # the mounts of measurements/ are fractional (loss factor rising with frequency): the modes are roots
    # of a non-rational problem and a rational modal model fitted over the band places the heavily
    # damped ones slightly off (measured 0.28 % at 197 Hz, eta 0.17; 0.03 % at 468 Hz, eta 0.03); the
    # 4 g roving accelerometer adds well under 0.1 %.  These biases are not in f_std (statistical).
    rtol = np.where(eta_t[sel] > 0.1, 5e-3, 1e-3)
    assert np.all(np.abs(np.sort(f_found) - f_t[sel]) <= rtol * f_t[sel]), (np.sort(f_found), f_t[sel])
    assert np.allclose(eta_found[np.argsort(f_found)], eta_t[sel], rtol=0.05)


def test_real_measured_beam_frf(tmp_path, capsys):
    """../shared meas_point_3.txt (measured accelerance, 1 Hz lines): the modes sit on the |H| peaks."""
    path = SHARED / "meas_point_3.txt"
    rc = main(["report", str(path), "--f0", "0", "--df", "1", "--band", "20", "400", "--out", str(tmp_path / "r"),
               "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    js = json.loads(cap.out)
    f_found = np.array([m["f_hz"] for m in js["modes"]])
    # independent reference: the local maxima of |H| that stand 10x above the band's median
    frf = read_frf(path, f0=0.0, df=1.0, kind="accelerance")
    f, h = np.asarray(frf.f), np.abs(frf.data[:, 0, 0])
    band = (f >= 20) & (f <= 400)
    pk = [i for i in np.flatnonzero(band)[1:-1] if h[i] > h[i - 1] and h[i] > h[i + 1] and h[i] > 10 * np.median(h[band])]
    assert len(pk) == 3
    assert all(np.min(np.abs(f_found - f[i])) <= 1.0 for i in pk)  # a mode within one line of each peak
    # the strong modes (modal SNR > 20) are exactly those of the peaks; weaker ones carry their low SNR
    strong = np.sort([m["f_hz"] for m in js["modes"] if m["snr"] > 20])
    assert strong.size == 3 and np.all(np.abs(strong - f[pk]) <= 1.0)
    assert all(m["f_std"] is not None and m["f_std"] < 1.0 for m in js["modes"])
    # one FRF: 1-DOF shapes, for which a MAC is 1 by construction: no AutoMAC figure
    assert "automac.png" not in [Path(q).name for q in js["pngs"]]


def test_real_geometry_file_with_displacement_coordinate_systems(tmp_path):
    """Test.Lab's geometry (../shared): nodes 15, trace lines 82, a displacement system per node (18).

    SYS1 has its x axis along global -X and its xz plane through (-1, 0, -1) from the origin, so its z axis is
    global -Z: a measured 1Z+ moves node 1 along -Z (hand computation from the printed points).
    """
    geom = read_geometry(SHARED / "TestLab 161 164 18 15 82.uff")
    # trace lines by hand: 'Massif' 2-5-6-3-4-1-2-3 (7), 'Stator' two chains of 5 and 6 rungs (16),
    # 'Dalle' 34-33-36-35-32-31-34 and 33-32 (7); a 0 lifts the pen
    assert geom.n_nodes == 36 and geom.n_lines == 30
    assert np.allclose(geom.rotation[0][:, 2], [0, 0, -1], atol=1e-6)
    assert np.allclose(geom.rotation[0][:, 0], [-1, 0, 0], atol=1e-6)
    vec, measured, notes = nodal_shapes(geom, np.array([[1.0], [2.0]]), ["1Z+", "7X-"])
    assert np.allclose(vec[0, 0].real, [0, 0, -1], atol=1e-6) and measured.sum() == 2 and not notes
    # node 7's system (SYS7) has x along global +Z: 7X- moves it along -Z by 2
    assert np.allclose(vec[0, 6].real, -2 * geom.rotation[6][:, 0], atol=1e-6)


def test_geometry_option_uses_a_second_file(tmp_path):
    """FRFs at Test.Lab's nodes (synthetic, tmp_path) and its geometry read from ../shared with geometry=."""
    gfile = SHARED / "TestLab 161 164 18 15 82.uff"
    geom = read_geometry(gfile)
    nodes = [5, 6, 31, 32]  # corners of the 'Massif' trace
    rng = np.random.default_rng(2)
    n = len(nodes)
    M = np.diag(rng.uniform(1, 2, n))
    K = 1e6 * (np.eye(n) * 2.5 - 0.5) + np.diag(rng.uniform(0, 2e5, n))
    f = np.linspace(0, 400, 401)
    labels = [f"{k}Z+" for k in nodes]
    frf = frf_from_matrices(f, M, K, D=0.01 * K, reference_index=[0], kind="accelerance", response=labels)
    p = tmp_path / "frf_only.uff"
    write_uff(p, frf_to_records(frf.replace(data=add_noise(frf.data, 0.005, seed=4))))
    run = run_test_report(p, tmp_path / "out", geometry=gfile, refine=False, pdf=True)
    assert isinstance(run.geometry, Geometry) and run.geometry.n_nodes == geom.n_nodes
    d = _embedded(run.files.html.read_text(encoding="utf-8"))
    assert sorted(d["measured"]) == sorted(list(geom.node).index(k) for k in nodes)
    assert run.files.pdf is not None and run.files.pdf.read_bytes()[:4] == b"%PDF"
    assert "mode_shapes_3d.png" in [q.name for q in run.files.pngs]  # the PDF's static shapes


def test_outputs_never_overwrite_the_geometry_input(plate_report, tmp_path):
    from ematk.errors import DataError

    _, _, d = plate_report
    g = tmp_path / "report.html"
    g.write_bytes((d / "plate.uff").read_bytes())
    before = g.read_bytes()
    with pytest.raises(DataError):
        run_test_report(d / "plate.uff", tmp_path, geometry=g, refine=False)
    assert g.read_bytes() == before


def test_summary_is_text(plate_report):
    run, _, _ = plate_report
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        text = run.summary()
    assert buf.getvalue() == "" and "modes" in text and str(run.files.html) in text


def test_mode_view_escapes_file_text_and_refuses_external_resources():
    from ematk.errors import DataError
    from ematk.report.geometry3d import mode_view
    from ematk.report.html import Widget

    g = Geometry([1, 2], [[0, 0, 0], [1, 0, 0]], [[1, 2]])
    hostile = '</script><script>alert(1)</script> <!-- "x" &'
    w = mode_view(g, np.ones((1, 2, 3)), [True, False], [hostile])
    assert w.html.count("<script") == 2 and "alert(1)</script>" not in w.html
    assert _embedded(w.html)["labels"] == [hostile]
    with pytest.raises(DataError, match="external"):
        Widget("w", '<img src="https://example.org/x.png">')
    with pytest.raises(DataError):
        mode_view(g, np.ones((1, 3, 3)), [True, False], ["a"])  # 3 nodes of vectors for a 2-node geometry


def test_real_oros_mesh_element_edges():
    """OROS modal geometry (../shared: 96 nodes 15, 72 quads 2412): the walls of a box without top and bottom,
    a tube, so V - E + F = 0 (Euler characteristic of a cylinder): 96 - E + 72 = 0 gives E = 168 edges."""
    from ematk.io import read_uff

    path = SHARED / "mesh_Oros-modal_uff15_uff2412.uff"
    geom = read_geometry(path)
    quads = next(r for r in read_uff(path) if r.number == 2412).data
    assert geom.n_nodes == 96 and quads["element"].size == 72 and set(quads["n_nodes"].tolist()) == {4}
    assert geom.n_nodes - geom.n_lines + quads["element"].size == 0
    assert set(np.unique(geom.lines).tolist()) == set(geom.node.tolist())  # every node on the wireframe


def test_impossible_window_is_a_clean_error(plate_report, tmp_path, capsys):
    """tau = 1 ms adds 2 / (omega tau) > 0.5 to every loss factor of a plate with eta = 0.02: refused by name."""
    _, _, d = plate_report
    rc = main(["report", str(d / "plate.uff"), "--window-tau", "0.001", "--no-refine", "--out", str(tmp_path / "w")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and "--window-tau" in err[-1] and not (tmp_path / "w" / "report.html").exists()
