"""The exact solver models Euler beams on constant supports: anything else is refused, never solved as Euler."""

import numpy as np
import pytest

from ematk.beam import exact_frf_array, exact_modes, paper_setup, timoshenko
from ematk.errors import ModelError


def test_timoshenko_system_is_never_solved_as_euler():
    system = paper_setup(34.0, 7.2, 0.1).with_theory(timoshenko())
    # the Euler solver itself refuses it ...
    with pytest.raises(ModelError, match="model='fe'"):
        system.check_exact()
    # ... and the public exact functions solve it as Timoshenko (issue 13: the dynamic stiffness method)
    m = exact_modes(system, n_modes=3)
    assert m.f_hz[2] < 194.03 * (1 - 1e-3)  # Euler 194.03 Hz; Timoshenko 193.72 Hz (FE, 80 elements)
    f = np.array([100.0, 200.0])
    h_t = exact_frf_array(system, f, [0.0], [0.1])
    h_e = exact_frf_array(paper_setup(34.0, 7.2, 0.1), f, [0.0], [0.1])
    assert np.all(np.abs(h_t / h_e - 1) > 1e-4)


def test_euler_system_still_solves():
    m = exact_modes(paper_setup(34.0, 7.2, 0.1), n_modes=3)
    # README / paper Table 2 (exact model): 62.09, 70.70, 194.03 Hz
    np.testing.assert_allclose(m.f_hz, [62.09, 70.70, 194.03], atol=0.006)
