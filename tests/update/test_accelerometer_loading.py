"""``identify_supports(accelerometer_dofs="auto")``: the data say how the sensor mass loads its point.

Data: the independent continuous-beam virtual test (time records, H1, 8 averages) of the
measurement set's physics (Timoshenko, fractional mounts 1-2 mm off) with the 4 g accelerometer
as a rigid body on u and w.  The identification's model is the dynamic stiffness method.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import Beam
from ematk.beam.laws import law_from_dict
from ematk.errors import UpdateError
from ematk.simulate import MEASUREMENT_LAW, MEASUREMENT_OFFSETS_M
from ematk.update import identify_supports
from ematk.update.identification import LOADING_DELTA_CHI2
from ematk.virtual_test import virtual_fig4_frf


@pytest.fixture(scope="module")
def rigid_sensor_frf():
    return virtual_fig4_frf(law=dict(MEASUREMENT_LAW), offsets_m=MEASUREMENT_OFFSETS_M, seed=11,
                            accelerometer_dofs="translational")


def test_rigid_sensor_is_recognised_and_the_mounts_recovered(rigid_sensor_frf):
    r = identify_supports(rigid_sensor_frf, support_law="fractional", n_fit_lines=400)
    chk = r.accelerometer_check
    assert r.accelerometer_dofs == "translational" == chk["chosen"]
    # the end sensor 7X+ also loads the tip in bending: measured-direction loading is far off
    assert chk["translational"] < chk["measured"] - 100 * LOADING_DELTA_CHI2
    assert r.adequate is True
    law = law_from_dict(dict(MEASUREMENT_LAW))
    sc = r.support_curve
    f = np.asarray(sc["f_hz"])
    k = law.k(2 * np.pi * f)
    kbar_true = k.real / Beam.paper().flexural_stiffness_scale
    ci = np.asarray(sc["kbar_ci95"])
    for fc in (100.0, 300.0, 1000.0):
        i = int(np.argmin(np.abs(f - fc)))
        assert ci[i, 0] <= kbar_true[i] <= ci[i, 1], (fc, ci[i], kbar_true[i])
    assert r.to_dict()["accelerometer_dofs"] == "translational"


def test_bad_loading_name(rigid_sensor_frf):
    with pytest.raises(UpdateError, match="accelerometer_dofs"):
        identify_supports(rigid_sensor_frf, accelerometer_dofs="rigid")
