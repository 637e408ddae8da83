"""CSV / text and MATLAB importers."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ematk.errors import DataError, FormatError
from ematk.io import read_csv_frf, read_frf, read_mat_frf


@pytest.mark.parametrize("name", ["meas_point_1.txt", "meas_point_2.txt", "meas_point_3.txt"])
def test_measured_points_one_complex_value_per_line(pyuff_data, name):
    path = pyuff_data / name
    expected = np.array([complex(s) for s in path.read_text().split()])  # Python's own parser as oracle
    frf = read_frf(path, f0=0.0, df=1.0, response="1Z+", reference="2Z+")
    assert frf.n_f == 1001 and frf.shape == (1001, 1, 1)
    np.testing.assert_array_equal(frf.data[:, 0, 0], expected)
    np.testing.assert_array_equal(frf.f, np.arange(1001.0))
    assert frf.kind == "accelerance" and str(frf.response[0]) == "1Z+"
    f = np.arange(1001.0)
    same = read_csv_frf(path, f=f)
    np.testing.assert_array_equal(same.data, frf.data)


def test_real_imag_with_header(tmp_path):
    f = np.linspace(5, 50, 10)
    h = (1 + 2j) * f
    p = tmp_path / "ri.csv"
    p.write_text("Frequency [Hz],Real,Imag\n" + "".join(f"{float(a)!r},{float(b.real)!r},{float(b.imag)!r}\n" for a, b in zip(f, h)))
    frf = read_csv_frf(p, kind="mobility")
    np.testing.assert_array_equal(frf.f, f)
    np.testing.assert_array_equal(frf.data[:, 0, 0], h)
    assert frf.kind == "mobility" and frf.metadata["columns"] == ["frequency [hz]", "real", "imag"]


def test_mag_phase_degrees_and_radians(tmp_path):
    f = np.arange(1.0, 6.0)
    mag = np.array([1.0, 2.0, 0.5, 4.0, 3.0])
    ph = np.array([0.0, 90.0, -45.0, 180.0, 30.0])
    p = tmp_path / "mp.txt"
    p.write_text("freq;magnitude;phase_deg\n" + "".join(f"{a};{m};{q}\n" for a, m, q in zip(f, mag, ph)))
    frf = read_csv_frf(p)
    np.testing.assert_allclose(frf.data[:, 0, 0], mag * np.exp(1j * np.deg2rad(ph)), rtol=1e-15, atol=1e-15)
    q = tmp_path / "mp_rad.txt"
    q.write_text("".join(f"{a}\t{m}\t{float(np.deg2rad(x))!r}\n" for a, m, x in zip(f, mag, ph)))
    frf = read_csv_frf(q, layout="mag_phase", phase_unit="rad")
    np.testing.assert_allclose(frf.data[:, 0, 0], mag * np.exp(1j * np.deg2rad(ph)), rtol=1e-15, atol=1e-15)


def test_whitespace_two_channels_no_header(tmp_path):
    f = np.arange(1.0, 5.0)
    a = np.array([1 + 1j, 2 - 1j, 3 + 0.5j, -1 - 1j])
    p = tmp_path / "two.dat"
    p.write_text("".join(f"  {x}  {u.real} {u.imag}   {2 * u.real} {2 * u.imag}\n" for x, u in zip(f, a)))
    frf = read_csv_frf(p, response=["1Z+", "2Z+"], reference="9Z-")
    assert frf.shape == (4, 2, 1)
    np.testing.assert_array_equal(frf.get("2Z+", "9Z-"), 2 * a)


def test_complex_with_frequency_column_and_i_suffix(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("f,H\n1.0,1+2i\n2.0,-3.5-0.25i\n3.0,4\n4.0,-2j\n")
    frf = read_csv_frf(p)
    np.testing.assert_array_equal(frf.data[:, 0, 0], [1 + 2j, -3.5 - 0.25j, 4, -2j])


def test_bad_text_rows_name_the_line(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("f,re,im\n1,2,3\n2,x,4\n")
    with pytest.raises(FormatError, match=r"bad.csv, line 3"):
        read_csv_frf(p)
    p.write_text("f,re,im\n1,2,3\n2,nan,4\n")
    with pytest.raises(FormatError, match="line 3"):
        read_csv_frf(p)
    p.write_text("(1+2j)\n(3+4j)\n(5+zj)\n")
    with pytest.raises(FormatError, match="line 3"):
        read_csv_frf(p, f0=0, df=1)
    p.write_text("(1+2j)\n(3+4j)\n")
    with pytest.raises(DataError, match="f="):
        read_csv_frf(p)
    p.write_text("")
    with pytest.raises(FormatError):
        read_csv_frf(p)


def _mat_data():
    rng = np.random.default_rng(3)
    f = np.linspace(1, 200, 64)
    h = rng.standard_normal((64, 2, 3)) + 1j * rng.standard_normal((64, 2, 3))
    coh = rng.uniform(0, 1, (64, 2, 3))
    return f, h, coh


def test_mat_v5(tmp_path):
    import scipy.io

    f, h, coh = _mat_data()
    p = tmp_path / "v5.mat"
    scipy.io.savemat(p, {"freq": f, "FRF": np.transpose(h, (1, 2, 0)), "coherence": coh})
    frf = read_mat_frf(p, kind="receptance")
    np.testing.assert_array_equal(frf.f, f)
    np.testing.assert_array_equal(frf.data, h)
    np.testing.assert_array_equal(frf.coherence, coh)
    assert frf.kind == "receptance" and frf.shape == (64, 2, 3)
    assert read_frf(p).shape == (64, 2, 3)


def test_mat_v73_hdf5(tmp_path):
    import h5py

    f, h, _ = _mat_data()
    p = tmp_path / "v73.mat"
    with h5py.File(p, "w", userblock_size=512) as h5:
        # MATLAB writes column-major arrays, complex as a (real, imag) compound
        h5.create_dataset("f", data=f.reshape(1, -1).T.T.reshape(1, -1).T.copy().T)
        comp = np.empty(h.T.shape, dtype=[("real", "<f8"), ("imag", "<f8")])
        comp["real"], comp["imag"] = h.T.real, h.T.imag
        h5.create_dataset("H", data=comp)
    with open(p, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 14 00:00:00 2026 HDF5 schema 1.00 .")
    frf = read_mat_frf(p)
    np.testing.assert_array_equal(frf.f, f)
    np.testing.assert_array_equal(frf.data, h)


def test_mat_errors(tmp_path):
    import scipy.io

    p = tmp_path / "x.mat"
    scipy.io.savemat(p, {"a": np.ones(3)})
    with pytest.raises(DataError, match="f_key"):
        read_mat_frf(p)
    p.write_bytes(b"not a mat file at all" * 10)
    with pytest.raises(FormatError):
        read_mat_frf(p)


_CSV = "freq,real,imag\n" + "".join(f"{k * 0.5},{np.sin(k):.6f},{np.cos(k):.6e}\n" for k in range(1, 30))


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.integers(0, len(_CSV) - 1), st.binary(max_size=6), st.integers(0, 8))
def test_random_csv_corruption_raises_only_ematk_errors(tmp_path_factory, pos, junk, cut):
    text = _CSV.encode()
    bad = text[:pos] + junk + text[pos + cut :]
    p = tmp_path_factory.mktemp("csv") / "c.csv"
    p.write_bytes(bad)
    try:
        frf = read_csv_frf(p)
    except (FormatError, DataError):
        return
    assert np.all(np.isfinite(frf.data)) and np.all(np.diff(frf.f) > 0)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.integers(0, 400), st.binary(min_size=1, max_size=8))
def test_random_mat_corruption_raises_only_ematk_errors(tmp_path_factory, pos, junk):
    import io

    import scipy.io

    buf = io.BytesIO()
    f, h, _ = _mat_data()
    scipy.io.savemat(buf, {"f": f, "H": h})
    raw = buf.getvalue()
    pos = pos % len(raw)
    p = tmp_path_factory.mktemp("mat") / "m.mat"
    p.write_bytes(raw[:pos] + junk + raw[pos + len(junk) :])
    try:
        read_mat_frf(p)
    except (FormatError, DataError):
        pass
