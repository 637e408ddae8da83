"""Automatic selection on the measured beam accelerances: the six modes for every method.

Data and reader as in ``test_measured.py`` (``../shared/data/pyuff/meas_point_{1,2,3}.txt``,
one accelerometer, three hammer points, 1 Hz lines).  Band 20-995 Hz.
The six modes (51.5, 142.2, 278.7, 460.4, 687.2, 958.5 Hz) are those sdypy-EMA's
LSCF finds on the same data (``test_measured.test_modes_agree_with_sdypy_lscf``).
Every method -- rfp on each FRF, grfp and PolyMAX on the three together and
PolyMAX on each -- must return exactly these, each within 0.05 % and with a
finite standard deviation below 5e-4 of f (the linear RFP jackknife used to
report 81.7 Hz for the 142.2 Hz mode of point 3).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_measured import combined, read_points

from ematk import modal
from ematk.modal.lscf import polymax

BAND = (20.0, 995.0)
F_REF = np.array([51.5, 142.2, 278.7, 460.4, 687.2, 958.5])


@pytest.fixture(scope="module")
def frfs():
    return read_points()


def check(table):
    assert table.n_modes == F_REF.size, np.round(table.f_hz, 2)
    assert np.all(np.abs(table.f_hz / F_REF - 1) < 5e-4), np.round(table.f_hz, 2)
    rel = table.f_std / table.f_hz
    assert np.all(np.isfinite(rel) & (rel > 0) & (rel < 5e-4)), table.f_std
    assert np.all(np.isfinite(table.eta_std) & (table.eta_std > 0) & (table.eta_std < table.eta)), table.eta_std


@pytest.mark.parametrize("k", [0, 1, 2])
def test_rfp_each_point(frfs, k):
    check(modal.rfp(frfs[k], BAND))


@pytest.mark.parametrize("k", [0, 1, 2])
def test_polymax_each_point(frfs, k):
    check(polymax(frfs[k], BAND))


def test_global_methods(frfs):
    frf = combined(frfs)
    a, b = modal.global_rfp(frf, BAND), polymax(frf, BAND)
    check(a)
    check(b)
    # the two global estimators reach the same ML poles within their std (measured data carry
    # model error: the FRF weights, estimated from the residual, depend slightly on the start)
    assert np.all(np.abs(a.f_hz - b.f_hz) < 3 * a.f_std), (a.f_hz - b.f_hz) / a.f_std


def test_polymax_default_band_drops_0hz(frfs):
    table = polymax(combined(frfs), refine=False)
    assert table.band[0] > 0
