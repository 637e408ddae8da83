"""The exact solver models Euler beams on constant supports: anything else is refused, never solved as Euler."""

import numpy as np
import pytest

from ematk.beam import exact_frf_array, exact_modes, paper_setup, timoshenko
from ematk.errors import ModelError


def test_timoshenko_system_is_refused_by_the_exact_solver():
    system = paper_setup(34.0, 7.2, 0.1).with_theory(timoshenko())
    with pytest.raises(ModelError, match="model='fe'"):
        exact_modes(system, n_modes=3)
    with pytest.raises(ModelError, match="timoshenko"):
        exact_frf_array(system, np.array([100.0, 200.0]), [0.0], [0.1])


def test_euler_system_still_solves():
    m = exact_modes(paper_setup(34.0, 7.2, 0.1), n_modes=3)
    # README / paper Table 2 (exact model): 62.09, 70.70, 194.03 Hz
    np.testing.assert_allclose(m.f_hz, [62.09, 70.70, 194.03], atol=0.006)
