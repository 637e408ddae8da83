"""ematk.update.sobol reproduces scipy.stats.qmc.Sobol (the multi-start's candidates) without importing scipy.stats."""

import numpy as np
import pytest

from ematk.update.sobol import sobol_points


@pytest.mark.parametrize("d", [1, 2, 5, 7, 12])
@pytest.mark.parametrize("m", [0, 1, 3, 5])
@pytest.mark.parametrize("seed", [0, 1, 12345])
def test_points_are_scipys(d, m, seed):
    from scipy.stats import qmc

    ref = qmc.Sobol(d=d, scramble=True, seed=seed).random_base2(m)
    got = sobol_points(d, m, seed)
    assert got.shape == ref.shape == (2**m, d)
    # dyadic rationals k / 2^30: the same numbers exactly
    np.testing.assert_array_equal(got, ref)


def test_points_fill_the_box():
    x = sobol_points(3, 6, 0)
    assert np.all((x >= 0) & (x < 1))
    # a (0, m, d)-net property of Sobol': each half of each axis holds half of the points
    assert all(np.count_nonzero(x[:, j] < 0.5) == 32 for j in range(3))
