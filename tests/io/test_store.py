"""HDF5 project store: lossless, atomic, never overwrites an input."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import FRF
from ematk.errors import DataError, FormatError
from ematk.io import load, load_store, read_frf, register_type, save, save_store, write_frf


@register_type
class _Params:
    def __init__(self, k, names):
        self.k, self.names = k, names

    def to_dict(self):
        return {"k": self.k, "names": self.names}

    @classmethod
    def from_dict(cls, d):
        return cls(d["k"], d["names"])


class _Unregistered:
    def to_dict(self):
        return {}

    @classmethod
    def from_dict(cls, d):
        return cls()


def _frf():
    f = np.linspace(1, 10, 7)
    data = (np.arange(7)[:, None, None] + 1j) * np.ones((7, 2, 1))
    data[3, 1, 0] = np.nan + 1j * np.nan
    return FRF(f, data, ["1Z+", "2RX-"], ["3Y+"], kind="receptance", coherence=np.full((7, 2, 1), 0.5),
               units={"original": {"ordinate": "m/s²"}},
               metadata={"name": "Prüfstand µ", "nodes": {1: [0.0, 0.1, 0.2], 12: [1.0, 2.0, 3.0]}, "avg": 8})


def _same(a, b):
    assert type(a) is type(b), (a, b)
    if isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, list | tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b)
    else:
        assert a == b


def test_nested_values_round_trip(tmp_path):
    value = {
        "a": np.arange(6, dtype=np.int32).reshape(2, 3),
        "c": np.array([1 + 2j, np.nan + 1j, -np.inf], dtype=np.complex128),
        "f32": np.float32(1.5),
        "s": "µ² ünïcödé",
        "u": np.array([["a", "µ"], ["", "long text"]]),
        "n": None,
        "t": (1, 2.5, "x", True),
        "l": [1, [2, {"deep": np.nan}]],
        3: "int key",
        2.5: "float key",
        "big": 2**70,
        "b": b"\x00\x01raw",
        "empty": np.zeros((0, 3)),
        "flag": False,
        "z": 1 - 1j,
        "raw": np.array([b"ab", b"c\x00d"]),
        "f16": np.arange(3, dtype=np.float16),
        "bools": np.array([True, False]),
    }
    p = tmp_path / "s.h5"
    save(p, value)
    _same(value, load(p))


def test_frf_and_objects_round_trip(tmp_path):
    frf = _frf()
    p = tmp_path / "proj.h5"
    save_store(p, {"test": frf, "params": _Params(2.5e6, ["k", "η"])})
    items = load_store(p)
    assert items["test"] == frf
    assert items["test"].metadata == frf.metadata and items["test"].units == frf.units
    assert items["params"].k == 2.5e6 and items["params"].names == ["k", "η"]
    assert read_frf(p, name="test") == frf


def test_refuses_overwrite_and_inputs(tmp_path):
    p = tmp_path / "p.h5"
    save(p, {"x": 1})
    with pytest.raises(DataError, match="exists"):
        save(p, {"x": 2})
    assert load(p) == {"x": 1}
    save(p, {"x": 2}, overwrite=True)
    assert load(p) == {"x": 2}
    with pytest.raises(DataError, match="input"):
        save(p, {"x": 3}, overwrite=True, inputs=[p])
    uff = tmp_path / "in.uff"
    clean = _frf()
    clean = FRF(clean.f, np.nan_to_num(clean.data), clean.response, clean.reference, kind=clean.kind,
                coherence=clean.coherence, metadata=clean.metadata)
    write_frf(uff, clean, binary=True)
    frf = read_frf(uff)
    with pytest.raises(DataError, match="input"):
        save_store(uff, {"frf": frf}, overwrite=True)  # its own source file
    write_frf(tmp_path / "copy.h5", frf)
    assert read_frf(tmp_path / "copy.h5") == frf


def test_failed_write_leaves_no_file(tmp_path):
    p = tmp_path / "f.h5"
    with pytest.raises(DataError, match="not registered"):
        save(p, _Unregistered())
    with pytest.raises(DataError, match="cannot store"):
        save(p, {"x": object()})
    assert list(tmp_path.iterdir()) == []


def test_unknown_types_in_file_are_refused(tmp_path):
    import h5py

    p = tmp_path / "evil.h5"
    save(p, _Params(1.0, []))
    with h5py.File(p, "r+") as h5:
        h5["items/i0"].attrs["__type__"] = "os:system"
    with pytest.raises(FormatError, match="allow-list"):
        load(p)
    q = tmp_path / "plain.h5"
    with h5py.File(q, "w") as h5:
        h5["x"] = 1
    with pytest.raises(FormatError, match="not an ematk project store"):
        load(q)
    (tmp_path / "junk.h5").write_bytes(b"junk")
    with pytest.raises(FormatError):
        load(tmp_path / "junk.h5")


def test_outputs_get_ordinary_file_permissions(tmp_path):
    """Atomic writes go through mkstemp (owner-only 0600); the output must get the usual mode."""
    import os
    import stat

    from ematk.io import write_text

    umask = os.umask(0o022)
    try:
        p = write_text(tmp_path / "new.txt", "x")
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
        os.chmod(p, 0o640)
        write_text(p, "y")  # replacing keeps the existing mode
        assert stat.S_IMODE(p.stat().st_mode) == 0o640
    finally:
        os.umask(umask)
