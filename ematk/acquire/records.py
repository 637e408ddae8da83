"""Impact records: shapes, trigger and main-pulse detection on the force channel."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import DataError

__all__ = ["as_records", "detect_trigger", "pulse_extent"]


def as_records(force: Any, response: Any) -> tuple[np.ndarray, np.ndarray]:
    """Bring force and response records to the shapes used internally.

    Parameters
    ----------
    force : array_like, shape (n_samples,) or (n_impacts, n_samples)
        Force records [N].
    response : array_like, shape (n_samples,), (n_impacts, n_samples) or (n_impacts, n_channels, n_samples)
        Response records (e.g. acceleration [m/s^2]).

    Returns
    -------
    force : ndarray, shape (n_impacts, n_samples)
    response : ndarray, shape (n_impacts, n_channels, n_samples)

    Raises
    ------
    DataError
        If the shapes do not agree or the data are not finite.
    """
    f = np.asarray(force, dtype=float)
    x = np.asarray(response, dtype=float)
    if f.ndim == 1:
        f = f[None, :]
    if f.ndim != 2:
        raise DataError(f"force records must have shape (n_impacts, n_samples), got {f.shape}")
    if x.ndim == 1:
        x = x[None, None, :]
    elif x.ndim == 2:
        x = x[:, None, :]
    if x.ndim != 3:
        raise DataError(
            f"response records must have shape (n_impacts, n_channels, n_samples), got {x.shape}"
        )
    if x.shape[0] != f.shape[0] or x.shape[2] != f.shape[1]:
        raise DataError(
            f"force records {f.shape} and response records {x.shape} disagree in impacts or samples"
        )
    if f.shape[1] < 8:
        raise DataError(f"records have only {f.shape[1]} samples")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(x))):
        raise DataError("time records contain NaN or Inf")
    return f, x


# --------------------------------------------------------------------------- trigger
def detect_trigger(force: np.ndarray, level: float = 0.05) -> np.ndarray:
    """Index of the first sample whose magnitude reaches ``level`` times the peak.

    Parameters
    ----------
    force : ndarray, shape (n_impacts, n_samples)
        Force records [N].
    level : float
        Trigger level as a fraction of each impact's peak ``max|f|`` [-].

    Returns
    -------
    ndarray of int, shape (n_impacts,)
        Trigger sample of each impact.
    """
    a = np.abs(np.atleast_2d(force))
    thr = level * a.max(axis=1, keepdims=True)
    return np.argmax(a >= thr, axis=1)


def pulse_extent(force: np.ndarray, level: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Main force pulse of each impact: start, peak and end samples.

    The pulse is the contiguous run of samples around the largest ``|f|``
    whose magnitude is at least ``level`` times that peak.

    Parameters
    ----------
    force : ndarray, shape (n_impacts, n_samples)
        Force records [N].
    level : float
        Fraction of the peak that delimits the pulse [-].

    Returns
    -------
    start, peak, end : ndarray of int, shape (n_impacts,)
        First sample of the pulse, sample of the peak, and one past the last
        sample of the pulse.
    """
    a = np.abs(np.atleast_2d(force))
    n = a.shape[1]
    peak = np.argmax(a, axis=1)
    thr = level * a[np.arange(a.shape[0]), peak]
    below = a < thr[:, None]
    idx = np.arange(n)[None, :]
    after = below & (idx > peak[:, None])
    end = np.where(after.any(axis=1), np.argmax(after, axis=1), n)
    before = below & (idx < peak[:, None])
    last_before = n - 1 - np.argmax(before[:, ::-1], axis=1)
    start = np.where(before.any(axis=1), last_before + 1, 0)
    return start, peak, end
