"""PolyMAX on measured accelerances (roving hammer, one accelerometer).

Data: ``../shared/data/pyuff/meas_point_{1,2,3}.txt`` (from the pyuff
project): one complex value per line, ``(re+imj)`` tokens, 1001 lines =
0..1000 Hz at 1 Hz; line 1 (0 Hz) is meaningless, so the fits use 5..1000 Hz.
They are read with :func:`ematk.io.read_csv_frf` (complex layout, f0/df).

Checks: the global fit (three FRFs, one common set of poles) and the three
single-FRF fits find the same modes, and so does the peer sdypy-EMA LSCF on
the same data (its poles picked with ``select_closest_poles`` at the CMIF-like
peaks of the summed magnitude, so that it does not depend on our result).
"""

from __future__ import annotations

import importlib
import warnings
from pathlib import Path

import numpy as np
import pytest

from ematk import FRF
from ematk.io import read_csv_frf

pm = importlib.import_module("ematk.modal.lscf")

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "pyuff"
BAND = (5.0, 1000.0)
RESPONSE = "100Z+"  # the fixed accelerometer (location not given with the data)


def read_points() -> list[FRF]:
    return [
        read_csv_frf(
            DATA / f"meas_point_{k}.txt",
            f0=0.0,
            df=1.0,
            kind="accelerance",
            response=RESPONSE,
            reference=f"{k}Z+",
        )
        for k in (1, 2, 3)
    ]


def combined(frfs: list[FRF]) -> FRF:
    data = np.concatenate([x.data for x in frfs], axis=2)
    return FRF(frfs[0].f, data, [RESPONSE], [str(x.reference[0]) for x in frfs], kind="accelerance")


def sdypy_lscf(frfs: list[FRF], rows):
    EMA = pytest.importorskip("sdypy.EMA")
    from scipy.signal import find_peaks

    H = np.array([x.data[:, 0, 0] for x in frfs])
    f = frfs[0].f
    s = np.abs(H).sum(axis=0)
    s[0] = 0.0
    pk, _ = find_peaks(s, prominence=5 * np.median(s))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = EMA.Model(
            frf=H[rows], freq=f, lower=BAND[0], upper=BAND[1], pol_order_high=60, frf_form="accelerance"
        )
        m.get_poles("lscf", show_progress=False)
        m.select_closest_poles(f[pk])
    return np.asarray(m.nat_freq, float), np.asarray(m.nat_xi, float)


@pytest.fixture(scope="module")
def fits():
    frfs = read_points()
    glob = pm.polymax(combined(frfs), band=BAND)
    single = [pm.polymax(x, band=BAND) for x in frfs]
    return frfs, glob, single


def test_files_read_as_expected():
    frfs = read_points()
    for k, x in enumerate(frfs, start=1):
        assert x.shape == (1001, 1, 1)
        assert x.f[0] == 0.0 and x.f[-1] == 1000.0
        first = complex(open(DATA / f"meas_point_{k}.txt").readline().strip())
        assert x.data[0, 0, 0] == first


def test_modes_agree_across_the_three_frfs(fits):
    _, glob, single = fits
    assert 5 <= glob.n_modes <= 8
    for t in single:
        for r in range(glob.n_modes):
            j = int(np.argmin(np.abs(t.f_hz - glob.f_hz[r])))
            assert abs(t.f_hz[j] / glob.f_hz[r] - 1) < 2e-4, (glob.f_hz[r], t.f_hz)
            assert abs(t.eta[j] / glob.eta[r] - 1) < 0.3, (glob.f_hz[r], glob.eta[r], t.eta[j])
        # at most one extra (weak / single-FRF) mode per FRF
        assert t.n_modes <= glob.n_modes + 1
    assert np.all(glob.mpc > 0.95)


def test_modes_agree_with_sdypy_lscf(fits):
    frfs, glob, single = fits
    for rows, table in [([0, 1, 2], glob), ([1], single[1])]:
        fn, xi = sdypy_lscf(frfs, rows)
        assert fn.size == glob.n_modes
        for a, z in zip(fn, xi):
            j = int(np.argmin(np.abs(table.f_n_hz - a)))
            # sdypy's raw LSCF pole vs our ML-updated pole: 0.02 % in f, 35 % in damping
            assert abs(table.f_n_hz[j] / a - 1) < 2e-4, (a, table.f_n_hz)
            assert abs(table.zeta[j] / z - 1) < 0.35, (a, z, table.zeta[j])
