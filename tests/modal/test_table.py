"""ModalTable: derived quantities, serialisation, pairing, MAC and synthesis."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.errors import DataError
from ematk.modal import ModalTable, make_modes, mpc
from ematk.modal.poles import lambda2_from_f_eta

PHI = np.array([[1.0, 0.8, 0.5], [0.6, -0.7, 1.0], [0.3, 0.9, -0.8]])


def table():
    t = make_modes([100.0, 180.0, 300.0], PHI, eta=[0.01, 0.03, 0.05], reference_index=[0, 1])
    return t.replace(f_std=[0.1, 0.2, 0.3], eta_std=[1e-4, 2e-4, 3e-4], method="test",
                     band=(50.0, 400.0), lower_residual=np.full((3, 2), 1e-3 + 0j),
                     extra={"score": np.array([1.0, 2.0, 3.0]), "note": "x"})


def test_derived_quantities():
    t = table()
    assert np.allclose(t.f_hz, [100.0, 180.0, 300.0])
    assert np.allclose(t.eta, [0.01, 0.03, 0.05])
    assert np.allclose(t.zeta, np.sin(np.arctan(t.eta) / 2))
    assert np.allclose(t.f_n_hz, t.f_hz * (1 + t.eta**2) ** 0.25)
    assert np.all(t.omega_pole.imag > 0)
    assert np.allclose(t.zeta_std, 0.5 * t.eta_std, rtol=0.01)
    assert t.lambda2.flags.writeable is False
    with pytest.raises(AttributeError):
        t.method = "other"  # frozen


def test_shapes_are_mass_normalised_from_driving_point():
    t = make_modes([100.0, 180.0, 300.0], PHI, eta=0.02, modal_mass=[2.0, 1.0, 0.5])
    # phi_j = A_j1 / sqrt(A_11) = PHI / sqrt(m_r) up to sign
    expected = PHI / np.sqrt([2.0, 1.0, 0.5])
    assert np.allclose(np.abs(t.shapes), np.abs(expected))
    assert np.allclose(t.mpc, 1.0) and np.allclose(t.mpd, 0.0, atol=1e-6)
    assert t.dofs == ("1Z+", "2Z+", "3Z+")


def test_roving_hammer_shapes_along_references():
    # one response, three references: shapes by reciprocity along the references
    res = np.einsum("r,kr->rk", PHI[0], PHI)[:, None, :]  # (n_modes, 1, 3)
    t = ModalTable(lambda2=lambda2_from_f_eta([100.0, 180.0, 300.0], 0.02), residues=res,
                   response=["1Z+"], reference=["1Z+", "2Z+", "3Z+"])
    assert t.shapes.shape == (3, 3) and t.dofs == ("1Z+", "2Z+", "3Z+")
    truth = make_modes([100.0, 180.0, 300.0], PHI, eta=0.02)
    assert np.allclose(np.diag(t.mac(truth)), 1.0)


def test_dict_round_trip_and_dataframe():
    t = table()
    d = t.to_dict()
    assert d["type"] == "ModalTable" and isinstance(d["lambda2"], np.ndarray)
    t2 = ModalTable.from_dict(d)
    for name in ("lambda2", "f_std", "eta_std", "residues", "shapes", "lower_residual"):
        assert np.array_equal(getattr(t2, name), getattr(t, name))
    assert t2.response == t.response and t2.reference == t.reference and t2.dofs == t.dofs
    assert t2.method == "test" and t2.band == (50.0, 400.0) and t2.upper_residual is None
    assert np.array_equal(t2.extra["score"], [1.0, 2.0, 3.0]) and t2.extra["note"] == "x"
    # bytes as an HDF5 store may return them
    d_bytes = dict(d, method=b"test", response=[b"1Z+", b"2Z+", b"3Z+"])
    assert ModalTable.from_dict(d_bytes).response == t.response
    df = t.to_dataframe()
    assert list(df.columns) == ["f_hz", "eta", "zeta", "f_n_hz", "f_std", "eta_std", "mpc", "mpd"]
    assert np.allclose(df["f_hz"], t.f_hz) and df.attrs["method"] == "test"
    recs = t.to_records()
    assert recs[1]["f_hz"] == pytest.approx(180.0) and set(recs[0]) == {
        "f_hz", "eta", "zeta", "f_std", "eta_std", "mpc"}


def test_select_pair_and_mac():
    t = table()
    sub = t.select([2, 0])
    assert np.allclose(sub.f_hz, [300.0, 100.0]) and np.allclose(sub.extra["score"], [3.0, 1.0])
    assert sub.residues.shape == (2, 3, 2)
    # pairing: permuted, slightly shifted copy
    other = make_modes([301.0, 99.5, 181.0], PHI[:, [2, 0, 1]], eta=0.02)
    pairs = t.pair(other)
    assert pairs == [(0, 1), (1, 2), (2, 0)]
    assert t.pair(other, max_df_rel=0.001) == []
    m = t.mac(other)
    assert np.allclose([m[i, j] for i, j in pairs], 1.0)
    assert np.allclose(np.diag(t.mac()), 1.0)


def test_synthesize_with_residuals_and_subsets():
    t = table()
    f = np.linspace(10.0, 400.0, 300)
    w = 2 * np.pi * f
    full = t.synthesize(f, kind="receptance")
    ref = np.einsum("fr,rij->fij", 1 / (t.lambda2[None] - (w**2)[:, None]), t.residues)
    ref = ref - 1e-3 / (w**2)[:, None, None]
    assert np.allclose(full.data, ref)
    none = t.synthesize(f, kind="receptance", lower_residual=None)
    assert np.allclose(none.data - full.data, 1e-3 / (w**2)[:, None, None])
    up = np.full((3, 2), 2e-7)
    acc = t.synthesize(f, kind="accelerance", upper_residual=up, response=["2Z+"], reference=["1Z+"])
    assert acc.shape == (f.size, 1, 1)
    assert np.allclose(acc.data[:, 0, 0], -(w**2) * (ref[:, 1, 0] + 2e-7))


def test_validation():
    with pytest.raises(DataError):
        ModalTable(lambda2=[1.0 + 1j, 2.0 + 1j], f_std=[1.0])
    with pytest.raises(DataError):
        ModalTable(lambda2=[1.0 + 1j], residues=np.ones((2, 1, 1)))
    with pytest.raises(DataError):
        ModalTable(lambda2=[1.0 + 1j], damping="coulomb")
    with pytest.raises(DataError):
        ModalTable(lambda2=[1.0 + 1j]).synthesize([1.0])
    assert np.isnan(mpc(np.zeros(3))[0])


def test_to_uff_round_trip(tmp_path):
    from ematk.io import read_uff

    t = table()
    path = tmp_path / "modes.uff"
    t.to_uff(path)
    r55 = [r for r in read_uff(path) if r.number == 55]
    assert len(r55) == 3
    for rec in r55:
        m = int(rec.header["mode_n"]) - 1
        s = complex(rec.header["eig"])  # s_r = i omega_r sqrt(1 + i eta_r)
        lam2 = -(s**2)
        assert np.isclose(np.sqrt(lam2.real) / (2 * np.pi), t.f_hz[m], rtol=2e-5)  # UFF fields keep ~6 digits
        assert np.isclose(lam2.imag / lam2.real, t.eta[m], rtol=1e-4)
        vals = np.asarray(rec.data["values"])
        assert np.allclose(vals[:, 2], t.shapes[:, m], rtol=1e-5)  # Z column of nodes 1..3


def test_hdf5_store_round_trip(tmp_path):
    from ematk.io import load, save

    t = table()
    path = tmp_path / "project.h5"
    save(path, t, name="modes")
    t2 = load(path, "modes")
    assert isinstance(t2, ModalTable)
    for name in ("lambda2", "f_std", "eta_std", "residues", "shapes", "lower_residual"):
        assert np.array_equal(getattr(t2, name), getattr(t, name))
    assert t2.dofs == t.dofs and t2.method == t.method and t2.band == t.band
    assert np.array_equal(t2.extra["score"], t.extra["score"])
