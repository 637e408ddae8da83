"""Accelerometer mass-loading correction of measured accelerances."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["correct_mass_loading"]


def correct_mass_loading(accelerance: Any, mass: Any, point_accelerance: Any = None) -> np.ndarray:
    """Remove the inertia of a (roving) accelerometer from measured accelerances.

    With an accelerometer of mass ``m_a`` at response point j the structure
    feels ``F_k - m_a a_j``, so ``A_meas,jk = A_jk / (1 + m_a A_jj)``.  The
    correction is ``A_jk = A_meas,jk (1 + m_a A_jj)``; for a driving point
    (j = k, ``A_jj = A_jk``) it reduces to ``A = A_meas / (1 - m_a A_meas)``.

    Assumptions: the accelerometer is a rigid point mass acting only in its
    measurement direction (no rotary inertia, no cross-axis mass), the FRF is
    an accelerance [m/s^2/N] in SI units, and the force is measured between
    hammer and structure (the hammer mass plays no role).

    Parameters
    ----------
    accelerance : array_like, shape (n_f, ...)
        Measured accelerance [m/s^2/N].
    mass : float or array_like broadcastable to ``accelerance``
        Accelerometer mass [kg] (e.g. one value per response channel).
    point_accelerance : array_like, optional
        Measured driving-point accelerance ``A_meas,jj`` at the accelerometer
        position [m/s^2/N]; None means ``accelerance`` *is* a driving point.

    Returns
    -------
    ndarray
        Accelerance of the bare structure [m/s^2/N].
    """
    a = np.asarray(accelerance, dtype=complex)
    m = np.asarray(mass, dtype=float)
    if np.any(m < 0):
        raise DataError("accelerometer mass must be >= 0 kg")
    if point_accelerance is None:
        return a / (1.0 - m * a)
    ajj_meas = np.asarray(point_accelerance, dtype=complex)
    ajj = ajj_meas / (1.0 - m * ajj_meas)
    return a * (1.0 + m * ajj)
