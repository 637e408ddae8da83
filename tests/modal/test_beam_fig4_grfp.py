"""grfp (the default of ``ematk fit``) on the project's measured-like file finds the clear modes.

``measurements/beam_fig4_frf.uff``: 5 accelerances (1Z+, 3Z+, 5Z+, 6Z+, 7X+ over 1Z+), H1 of 8
averages, exponential window tau = 0.2 s, a roving 4 g accelerometer: each response row is a
slightly different system, so the common-pole model has a large model error at the sharp modes
(the linear RFP spent two roots each on 2060 and 2839 Hz and none on 468 / 860 Hz; grfp used to
return 5 of the 9 clear modes in 1-3600 Hz and 4 in 300-3600 Hz).

Reference: the true modes of the bare structure in ``measurements/truth.json``
(``modes_bare_structure``, an independent continuous Timoshenko-beam solver), not another
estimator.  The clear modes in 1-3600 Hz are all true modes but 73.71 Hz (0.34 half-power
bandwidths of its 77.94 Hz neighbour, eta 0.159: not resolved in this band by PolyMAX either)
and 3723 Hz (outside the band).

Tolerances:

* f within 1 %: the 4 g sensor (0.04 % of the beam's 9.3 kg) shifts the frequencies by about
  0.1 % at most (measured on this file: -0.16 to +0.04 %); the heavily damped, overlapping
  197.5 / 261.9 Hz pair (half-power bandwidths 33 and 35 Hz, 64 Hz apart) is biased by up to
  0.7 % (measured +0.66 % at 263.6 Hz, as PolyMAX).
* eta within 15 % of ``eta_true + 2 / (omega tau)`` (the window's added damping, exact):
  measured -5.3 to +5.8 % (per-response model error of the common-pole model).
* No reported mode that is not a true mode (each within 1 % of a distinct true mode), and the
  window correction leaves every loss factor positive (``ematk fit`` refuses the table otherwise).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ematk.io.formats import read_frf
from ematk.modal.estimate import estimate_modes
from ematk.modal.window import correct_table

ROOT = Path(__file__).resolve().parents[2]
FILE = ROOT / "measurements" / "beam_fig4_frf.uff"
TRUTH = ROOT / "measurements" / "truth.json"
BAND = (1.0, 3600.0)  # the CLI default band of this file
NOT_CLEAR_HZ = (73.7071106, 3723.45744)  # unresolved neighbour of 77.94 Hz; outside the band


@pytest.fixture(scope="module")
def frf():
    return read_frf(FILE)


@pytest.fixture(scope="module")
def truth():
    modes = json.loads(TRUTH.read_text())["modes_bare_structure"]
    return np.asarray(modes["f_hz"], float), np.asarray(modes["eta"], float)


def _tau(frf) -> float:
    return float(frf.metadata["window"]["exponential_tau_s"])


def _check(table, truth, tau, clear_hz):
    f_true, eta_true = truth
    f = np.asarray(table.f_hz)
    # every reported mode is a true mode (within 1 %), no true mode twice
    rel = np.abs(f[:, None] / f_true[None, :] - 1.0)
    match = np.argmin(rel, axis=1)
    assert np.all(rel[np.arange(f.size), match] < 0.01), np.round(f, 1)
    assert np.unique(match).size == f.size, np.round(f, 1)
    # every clear true mode is reported
    found = f_true[match]
    missing = [fc for fc in clear_hz if not np.any(np.isclose(found, fc))]
    assert not missing, (missing, np.round(f, 1))
    # loss factors: the true ones plus the window's 2 / (omega tau)
    eta_win = eta_true[match] + 2.0 / (2 * np.pi * f_true[match] * tau)
    assert np.all(np.abs(np.asarray(table.eta) / eta_win - 1.0) < 0.15), (np.round(f, 1), table.eta / eta_win)
    corrected = correct_table(table, tau)
    assert np.all(np.isfinite(corrected.f_hz) & (corrected.eta > 0)), corrected.eta


@pytest.mark.slow
def test_grfp_default_band_finds_the_clear_true_modes(frf, truth):
    f_true = truth[0]
    clear = [fc for fc in f_true if BAND[0] <= fc <= BAND[1] and not np.any(np.isclose(fc, NOT_CLEAR_HZ))]
    assert len(clear) == 9
    table = estimate_modes(frf, "grfp", BAND)
    _check(table, truth, _tau(frf), clear)


def test_grfp_1_1000_hz_finds_the_clear_true_modes(frf, truth):
    # was 4 modes (77.9 Hz missing); 73.71 Hz is not required (see module docstring)
    f_true = truth[0]
    clear = [fc for fc in f_true if 75.0 <= fc <= 1000.0]
    assert len(clear) == 5
    _check(estimate_modes(frf, "grfp", (1.0, 1000.0)), truth, _tau(frf), clear)
