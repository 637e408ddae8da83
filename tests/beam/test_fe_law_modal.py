"""FE modal-expansion FRF with support laws (issue 13): against the direct FE FRF.

The reference, ``method="direct"``, solves ``(K(omega) - omega^2 M) q = F`` at every line with the
laws evaluated there: a different computation from the eigen-decomposition under test.
"""

from __future__ import annotations

import numpy as np
import pytest

import ematk.beam as b
from ematk.beam.fe.model import fe_frf_array

BEAM = b.Beam.paper()
KT = 34.0 * BEAM.flexural_stiffness_scale
MAXWELL = b.MaxwellLaw(KT, (KT, 0.5 * KT), (1.0e-3, 1.0e-4))
VISCOUS = b.ViscousLaw(KT, 0.02 * KT / 300.0)
FRAC = b.FractionalLaw(KT, 4.0, 2.0e-4, 0.45, 0.0)
F_HZ = np.linspace(5.0, 3000.0, 400)
XF, XR = [0.1, 0.5], [0.2, 0.7]


def _system(law, theory=None):
    beam, sup = b.law_setup(law, R=7.2, theta_deg=45.0, beam=BEAM)
    return b.BeamSystem(beam, sup, theory)


@pytest.mark.parametrize("law", [MAXWELL, VISCOUS], ids=["maxwell", "viscous"])
@pytest.mark.parametrize("theory", [None, b.timoshenko()], ids=["euler", "timoshenko"])
@pytest.mark.parametrize("tau", [None, 0.05], ids=["real", "window"])
def test_augmented_modal_expansion_equals_direct(law, theory, tau):
    """Every state mode (oscillatory pairs + relaxation roots): exact; measured <= 2e-9 of the peak."""
    s = _system(law, theory)
    Hd = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance", exp_window_tau=tau)
    Hm = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance", method="modal", exp_window_tau=tau)
    assert np.abs(Hm - Hd).max() <= 1e-8 * np.abs(Hd).max()
    # the kind conversion is applied on top
    Ha = fe_frf_array(s, F_HZ, XF, XR, 12, kind="accelerance", method="modal", exp_window_tau=tau)
    w = 2 * np.pi * F_HZ if tau is None else 2 * np.pi * F_HZ - 1j / tau
    np.testing.assert_allclose(Ha, -(w**2)[:, None, None] * Hm, rtol=1e-12)


def test_augmented_truncation_converges():
    """Dropping the high oscillatory modes leaves a residual that shrinks with the modes kept."""
    s = _system(MAXWELL)
    Hd = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance")
    err = [np.abs(fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance", method="modal", n_modes=n) - Hd).max()
           for n in (6, 12, 24)]
    assert err[0] > err[1] > err[2] > 0
    assert err[0] < 0.2 * np.abs(Hd).max()


def test_nonlinear_expansion_fractional_law_error_is_bounded():
    """Fractional law (branch cut, no finite augmentation): the nonlinear-eigenproblem expansion
    is an approximation.  Measured (12 elements, 400 lines, above 50 Hz, of the peak): 4.0e-3
    (4 modes), 9.7e-4 (10 modes), 9.9e-4 (16 modes: no further gain, the branch cut's non-modal
    part); 3.8e-3 including 5-50 Hz.  The mirror root at -conj(lambda) instead of the constant-law
    form gave 1.6e-3 (10 modes)."""
    s = _system(FRAC)
    Hd = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance")
    band = F_HZ > 50.0
    peak = np.abs(Hd).max()
    err = [np.abs(fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance", method="modal", n_modes=n)
                  - Hd)[band].max() / peak for n in (4, 10)]
    assert err[1] < 0.5 * err[0]
    assert err[1] < 2e-3


def test_nonlinear_expansion_bands_law_error_is_bounded():
    """Bands law (not analytic: frozen at Re lambda): the expansion's error does not shrink with the
    modes.  Measured (12 elements, 400 lines): 8.4e-3 (4 modes), 8.5e-3 (10 modes) of the peak."""
    law = b.BandsLaw((10.0, 100.0, 1000.0, 10000.0), (KT, 1.5 * KT, 2 * KT, 2.5 * KT), (0.05, 0.1, 0.15, 0.1))
    s = _system(law)
    Hd = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance")
    Hm = fe_frf_array(s, F_HZ, XF, XR, 12, kind="receptance", method="modal", n_modes=10)
    err = np.abs(Hm - Hd).max() / np.abs(Hd).max()
    assert 1e-4 < err < 1.5e-2  # an approximation: neither exact nor wrong by more than 1.5 %
