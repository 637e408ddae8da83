"""``ematk.modal.estimate_modes``: the one name -> estimator map of ``ematk fit`` and the reports."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import rel_err, separated

from ematk.commands.fit import METHODS
from ematk.errors import FitError
from ematk.modal import synthetic_frf
from ematk.modal.estimate import ESTIMATORS, estimate_modes


def test_cli_choices_are_the_estimators():
    # commands/fit.py writes the names out (importing ematk.modal at CLI start costs seconds)
    assert tuple(METHODS) == tuple(ESTIMATORS)


@pytest.mark.parametrize("method", ESTIMATORS)
def test_every_estimator_finds_the_three_modes(method):
    truth = separated()
    frf = synthetic_frf(np.linspace(50.0, 400.0, 701), truth, kind="accelerance", noise=0.005, seed=3)
    if method == "rfp":
        frf = frf.select(response=[str(frf.response[1])], reference=[str(frf.reference[0])])
    table = estimate_modes(frf, method, (60.0, 380.0), 3)
    assert table.n_modes == 3
    # independent truth: the synthetic system's natural frequencies (peak picking is the coarsest: 0.5 %)
    assert np.all(rel_err(np.sort(table.f_hz), truth.f_hz) < (5e-3 if method == "peak" else 1e-3))


def test_polymax_keeps_its_diagram_and_bad_names_fail():
    truth = separated()
    frf = synthetic_frf(np.linspace(50.0, 400.0, 701), truth, kind="accelerance", noise=0.005, seed=4)
    assert getattr(estimate_modes(frf, "polymax", (60.0, 380.0)), "diagram", None) is not None
    with pytest.raises(FitError, match="unknown modal method 'lscf'"):
        estimate_modes(frf, "lscf")
    with pytest.raises(FitError, match="rfp fits one FRF"):
        estimate_modes(frf, "rfp")
