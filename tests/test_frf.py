"""The FRF container: shapes, exact kind conversions, selection, pandas round trip."""

import numpy as np
import pytest

from ematk import FRF, DataError


def sdof(f, k=1.0e4, m=1.0, gamma=0.05):
    """Closed-form hysteretic SDOF receptance [m/N]."""
    omega = 2 * np.pi * f
    return 1.0 / (k * (1 + 1j * gamma) - omega**2 * m)


@pytest.fixture
def two_by_two():
    f = np.linspace(0.0, 50.0, 101)
    H = np.stack(
        [np.stack([sdof(f), 2 * sdof(f)], -1), np.stack([3 * sdof(f), sdof(f, k=2e4)], -1)], 1
    )
    coh = np.clip(np.abs(np.cos(f))[:, None, None] * np.ones((1, 2, 2)), 0, 1)
    return FRF(f, H, ["1Z+", "2Z+"], ["1Z+", "3X-"], kind="receptance", coherence=coh,
               metadata={"test": "unit"})


def test_shapes_and_promotion():
    f = np.arange(1.0, 11.0)
    frf = FRF(f, sdof(f), "1Z+", "1Z+")
    assert frf.shape == (10, 1, 1)
    assert frf.n_f == 10 and frf.n_out == 1 and frf.n_in == 1
    np.testing.assert_allclose(frf.omega, 2 * np.pi * f, rtol=0, atol=0)
    with pytest.raises(DataError, match="shape"):
        FRF(f, np.zeros((9, 1, 1)), "1Z+", "1Z+")
    with pytest.raises(DataError, match="increasing"):
        FRF(f[::-1], sdof(f), "1Z+", "1Z+")
    with pytest.raises(DataError, match="kind"):
        FRF(f, sdof(f), "1Z+", "1Z+", kind="inertance-ish")


def test_arrays_are_read_only_copies():
    f = np.arange(1.0, 4.0)
    d = np.ones(3, complex)
    frf = FRF(f, d, "1Z+", "1Z+")
    d[0] = 5
    assert frf.data[0, 0, 0] == 1
    with pytest.raises(ValueError):
        frf.data[0, 0, 0] = 2


def test_kind_conversions_are_exact(two_by_two):
    H = two_by_two
    omega = H.omega[:, None, None]
    A = H.to_kind("accelerance")
    V = H.to_kind("mobility")
    np.testing.assert_array_equal(A.data, H.data * (1j * omega) ** 2)
    np.testing.assert_array_equal(V.data, H.data * (1j * omega))
    assert A.units["data"] == "m/s^2/N" and V.units["data"] == "m/s/N"
    back = A.to_kind("receptance")
    # 0 Hz line cannot be recovered from accelerance: NaN, and it is reported
    assert np.all(np.isnan(back.data[0]))
    assert back.metadata["undefined_lines"] == [0]
    np.testing.assert_allclose(back.data[1:], H.data[1:], rtol=1e-14)
    np.testing.assert_allclose(V.to_kind("accelerance").data, A.data, rtol=1e-14)


def test_band_and_select(two_by_two):
    b = two_by_two.band(10.0, 20.0)
    assert b.f[0] == 10.0 and b.f[-1] == 20.0 and b.n_f == 21
    assert b.coherence.shape == b.shape
    s = two_by_two.select(response=["2Z+"], reference=["3X-"])
    assert s.shape == (101, 1, 1)
    np.testing.assert_array_equal(s.data[:, 0, 0], two_by_two.data[:, 1, 1])
    np.testing.assert_array_equal(two_by_two.get("1Z+", "3X-"), two_by_two.data[:, 0, 1])
    with pytest.raises(DataError, match="response DOF 9Z"):
        two_by_two.select(response=["9Z+"])
    with pytest.raises(DataError, match="no line"):
        two_by_two.band(60.0, 70.0)


def test_dataframe_round_trip(two_by_two):
    df = two_by_two.to_dataframe()
    assert len(df) == 101 * 4
    assert set(df.columns) >= {"f_hz", "response", "reference", "real", "imag", "coherence"}
    back = FRF.from_dataframe(df.sample(frac=1.0, random_state=1))
    assert back == two_by_two
    assert back.metadata["test"] == "unit"


def test_dict_round_trip(two_by_two):
    assert FRF.from_dict(two_by_two.to_dict()) == two_by_two


def test_copy_is_deep_for_units_and_metadata(two_by_two):
    c = two_by_two.copy()
    assert c.units is not two_by_two.units and c.units["original"] is not two_by_two.units["original"]
    c.units["original"]["data"] = "g/lbf"
    c.metadata["test"] = "changed"
    assert "data" not in two_by_two.units["original"] and two_by_two.metadata["test"] == "unit"
