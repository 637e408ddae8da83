"""Time windows of an impact test: the force window and the exponential window.

The damping an exponential window adds and its exact correction live in
:mod:`ematk.windows` (shared with :mod:`ematk.modal.window`); they are re-exported here.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError
from ..windows import correct_exponential_window, exponential_window_added_eta

__all__ = [
    "force_window",
    "exponential_window",
    "exponential_window_added_eta",
    "correct_exponential_window",
]


def force_window(
    n_samples: int,
    start: np.ndarray | int,
    stop: np.ndarray | int,
    taper: int = 0,
) -> np.ndarray:
    """Rectangular force window with half-cosine tapers outside ``[start, stop)``.

    Parameters
    ----------
    n_samples : int
        Record length [samples].
    start, stop : int or ndarray of int, shape (n_impacts,)
        First sample with weight 1 and one past the last sample with weight 1.
    taper : int
        Length of each half-cosine taper [samples]; 0 gives a rectangular window.

    Returns
    -------
    ndarray, shape (n_impacts, n_samples)
        Window values in 0..1.
    """
    start = np.atleast_1d(np.asarray(start, dtype=float))
    stop = np.atleast_1d(np.asarray(stop, dtype=float))
    idx = np.arange(n_samples, dtype=float)[None, :]
    inside = (idx >= start[:, None]) & (idx < stop[:, None])
    w = inside.astype(float)
    if taper > 0:
        # distance (in samples) outside the flat part
        d_lo = start[:, None] - idx
        d_hi = idx - (stop[:, None] - 1.0)
        d = np.maximum(d_lo, d_hi)
        ramp = (d > 0) & (d <= taper)
        w = np.where(ramp, 0.5 * (1.0 + np.cos(np.pi * d / (taper + 1.0))), w)
    return w


def exponential_window(n_samples: int, fs: float, tau: float, t0: np.ndarray | float = 0.0) -> np.ndarray:
    """Exponential window ``w(t) = exp(-(t - t0) / tau)``.

    The window is not clipped to 1 before ``t0``: applied to force and
    response alike it then shifts every pole by exactly ``i / tau`` (see the
    module notes).  In a record with a short pre-trigger the values before
    ``t0`` exceed 1 only slightly (``exp(t_pre / tau)``).

    Parameters
    ----------
    n_samples : int
        Record length [samples].
    fs : float
        Sample rate [Hz].
    tau : float
        Time constant [s], > 0.
    t0 : float or ndarray, shape (n_impacts,)
        Start time of the decay [s] (usually the trigger time).

    Returns
    -------
    ndarray, shape (n_t0, n_samples)
    """
    if not tau > 0:
        raise DataError(f"exponential window time constant must be > 0 s, got {tau!r}")
    t = np.arange(n_samples) / float(fs)
    t0 = np.atleast_1d(np.asarray(t0, dtype=float))
    return np.exp(-(t[None, :] - t0[:, None]) / tau)
