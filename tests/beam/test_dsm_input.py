"""Bad input on the exact (dsm) path: ematk's own errors naming the parameter."""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.errors import DataError, ModelError

BEAM = b.Beam.paper()
L = BEAM.L
KT = 34.0 * BEAM.flexural_stiffness_scale


@pytest.mark.parametrize("kw, name", [({"kappa": 0.0}, "kappa"), ({"kappa": -0.5}, "kappa"),
                                      ({"nu": 0.5}, "nu"), ({"nu": -1.0}, "nu"), ({"kappa": np.nan}, "kappa")])
def test_bad_theory_parameters(kw, name):
    with pytest.raises(ModelError, match=name):
        b.paper_setup(34.0, 7.2, 0.1).with_theory(b.timoshenko(**kw))


@pytest.mark.parametrize("make, name", [
    (lambda: b.FractionalLaw(KT, 0.5, 2e-4, 0.45), "d"),
    (lambda: b.FractionalLaw(KT, 4.0, 2e-4, 1.2), "alpha"),
    (lambda: b.FractionalLaw(-KT, 4.0, 2e-4, 0.45), "k0"),
    (lambda: b.FractionalLaw(KT, 4.0, 0.0, 0.45), "tau"),
    (lambda: b.HystereticLaw(KT, -0.1), "gamma"),
    (lambda: b.ViscousLaw(KT, -1.0), "c"),
])
def test_non_physical_law_parameters(make, name):
    with pytest.raises(ModelError, match=rf"parameter {name}\b"):
        law = make()
        b.exact_frf_array(b.BeamSystem(BEAM, b.law_setup(law, beam=BEAM)[1], b.timoshenko()), [100.0], 0.0, 0.0)


def test_bad_matrix_support_and_positions():
    bad = b.MatrixSupport(0.1, func=lambda w: np.zeros((2, 2)))
    system = b.BeamSystem(BEAM, (bad,), b.timoshenko())
    with pytest.raises(ModelError, match="func"):
        b.exact_frf_array(system, [10.0], 0.0, 0.0)
    ok = b.BeamSystem(BEAM, b.law_setup(b.FractionalLaw(KT, 4.0, 2e-4, 0.45), beam=BEAM)[1], b.timoshenko())
    with pytest.raises(DataError, match="x_response"):
        b.exact_frf_array(ok, [10.0], 0.0, 2 * L)
    with pytest.raises(DataError, match="f must"):
        b.exact_frf_array(ok, [-1.0], 0.0, 0.0)
    with pytest.raises(DataError, match="exp_window_tau"):
        b.exact_frf_array(ok, [10.0], 0.0, 0.0, exp_window_tau=-1.0)
    with pytest.raises(DataError, match="accelerometer"):
        b.exact_loaded_frf_array(ok, [10.0], 0.0, 0.0, accelerometer_mass=-1.0)
