"""The roving accelerometer as a rigid point mass on u and w (``accelerometer_dofs="translational"``).

Reference: the independent continuous-beam solver (:mod:`ematk.virtual_beam`) with the mass
in its dynamic stiffness matrix (``PointMass(x, m_u=m, m_w=m)``), not the formula under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk.beam import exact_loaded_frf_array, paper_setup
from ematk.errors import DataError
from ematk.simulate import continuous_accelerances, measurement_setup
from ematk.virtual_beam import PointMass

F_HZ = np.linspace(10.0, 3600.0, 300)


def _rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def test_model_and_virtual_test_equal_the_mass_in_the_continuous_beam():
    s = measurement_setup(accelerometer_dofs="translational")  # Timoshenko, fractional mounts, offsets
    w = 2 * np.pi * F_HZ
    m = s.accelerometer_mass
    virt = continuous_accelerances(s, w, m)
    system = s.make_system()
    for j, p in enumerate(s.points):
        X = s.continuous_model(masses=[PointMass(p.x, m, m)]).receptance(w, [s.x_force], ["w"], [p.x], [p.direction])
        ref = -(w**2) * X[:, 0, 0]
        model = exact_loaded_frf_array(system, F_HZ, [s.x_force], [p.x], "w", p.direction, accelerometer_mass=m,
                                       accelerometer_dofs="translational")[:, 0, 0]
        assert _rel(virt[:, j], ref) < 1e-9
        assert _rel(model, ref) < 1e-8


def test_the_axial_end_channel_is_where_it_matters():
    # measured-direction loading vs the rigid body: small on the bending channels, order one on 7X+ above 1 kHz
    s = measurement_setup(accelerometer_dofs="translational")
    w = 2 * np.pi * F_HZ
    both = continuous_accelerances(s, w, s.accelerometer_mass)
    one = continuous_accelerances(s.with_changes(accelerometer_dofs="measured"), w, s.accelerometer_mass)
    dirs = [p.direction for p in s.points]
    for j, d in enumerate(dirs):
        e = _rel(both[:, j], one[:, j])
        if d == "w":
            assert e < 2e-3
        else:
            hi = F_HZ > 1000
            # 12 Hz lines step over most lightly damped peaks: 0.16 here, 1.0-1.25 per band on 0.5 Hz lines
            assert _rel(both[hi, j], one[hi, j]) > 0.1


def test_euler_exact_path_static_line_window_and_bad_value():
    sysm = paper_setup(45.0, 7.0, 0.12, 45.0, x_supports=(0.05, 0.8644))
    f = np.concatenate([[0.0], F_HZ])
    m = 0.004
    xr = [0.9144, 0.35]
    out = exact_loaded_frf_array(sysm, f, [0.0], xr, "w", ["u", "w"], accelerometer_mass=m,
                                 accelerometer_dofs="translational")
    bare = exact_loaded_frf_array(sysm, f[:1], [0.0], xr, "w", ["u", "w"])
    np.testing.assert_allclose(out[0], bare[0], rtol=1e-12, atol=0)  # no inertia force at 0 Hz
    # zero mass: the bare FRF; the same mass with the window: finite everywhere
    np.testing.assert_allclose(
        exact_loaded_frf_array(sysm, F_HZ, [0.0], xr, "w", ["u", "w"], accelerometer_mass=0.0,
                               accelerometer_dofs="translational"),
        exact_loaded_frf_array(sysm, F_HZ, [0.0], xr, "w", ["u", "w"]), rtol=1e-12)
    win = exact_loaded_frf_array(sysm, F_HZ, [0.0], xr, "w", ["u", "w"], accelerometer_mass=m, exp_window_tau=0.2,
                                 accelerometer_dofs="translational")
    assert np.all(np.isfinite(win))
    with pytest.raises(DataError, match="accelerometer_dofs"):
        exact_loaded_frf_array(sysm, F_HZ, [0.0], xr, "w", "w", accelerometer_mass=m, accelerometer_dofs="all")
    with pytest.raises(DataError, match="accelerometer_dofs"):
        measurement_setup(accelerometer_dofs="rotational")
