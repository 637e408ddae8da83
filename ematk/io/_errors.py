"""The error a reader raises for bad data in a file: both a FormatError and a DataError.

Data that cannot form an FRF (a negative or non-increasing frequency axis,
coherence outside [0, 1], unknown unit labels ...) is a property of the file,
so the message names the file and the dataset or line like every
:class:`~ematk.errors.FormatError`; it is also a
:class:`~ematk.errors.DataError`, so code that caught the DataError that
:class:`ematk.FRF` raised for the same data keeps working.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError, FormatError

__all__ = ["InputDataError", "check_frequency_axis", "check_coherence"]


class InputDataError(FormatError, DataError):
    """Bad data in an input file (see the module docstring); ``path``/``record``/``line`` as FormatError."""


def check_frequency_axis(
    f: np.ndarray,
    *,
    path: str,
    record: int | None = None,
    first_line: int | None = None,
    what: str = "frequency",
    allow_negative: bool = False,
) -> None:
    """Raise :class:`InputDataError` unless ``f`` [Hz] is finite, >= 0 and strictly increasing.

    Parameters
    ----------
    f : numpy.ndarray
        The axis read from the file [Hz].
    path : str
        File name for the message.
    record : int, optional
        Dataset index in the file (UFF).
    first_line : int, optional
        One-based line of ``f[0]`` in a text file (one value per line); the
        message then names the line of the first bad value.
    what : str
        Name of the axis in the message.
    allow_negative : bool
        Accept negative values (a CSV first column may be a time axis with
        a pre-trigger, read through :func:`ematk.io.read_csv_frf`).
    """
    f = np.asarray(f, dtype=float).reshape(-1)

    def fail(msg: str, k: int) -> None:
        line = None if first_line is None else first_line + k
        raise InputDataError(msg, path=path, record=record, line=line)

    bad = ~np.isfinite(f)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        fail(f"{what} axis value {k} is {f[k]} (not finite)", k)
    neg = f < 0
    if neg.any() and not allow_negative:
        k = int(np.flatnonzero(neg)[0])
        fail(f"{what} axis value {k} is {f[k]:.6g} Hz: a frequency axis cannot be negative", k)
    if f.size > 1:
        step = np.diff(f) <= 0
        if step.any():
            k = int(np.flatnonzero(step)[0]) + 1
            fail(
                f"FRF frequency axis must be strictly increasing: value {k} is {f[k]:.9g} Hz "
                f"after {f[k - 1]:.9g} Hz",
                k,
            )


def check_coherence(c: np.ndarray, *, path: str, record: int | None = None, first_line: int | None = None) -> None:
    """Raise :class:`InputDataError` unless every non-NaN coherence value is finite and in [0, 1].

    A rounding margin of 1e-6 is allowed beyond both ends (single-precision
    files); NaN marks a missing channel and is accepted.
    """
    c = np.asarray(c, dtype=float)
    flat = c.reshape(c.shape[0], -1) if c.ndim > 1 else c.reshape(-1, 1)
    bad = np.isinf(flat) | (flat < -1e-6) | (flat > 1 + 1e-6)
    if bad.any():
        k, j = (int(v) for v in np.argwhere(bad)[0])
        line = None if first_line is None else first_line + k
        raise InputDataError(
            f"coherence value {flat[k, j]:.6g} at frequency line {k} is outside [0, 1]",
            path=path,
            record=record,
            line=line,
        )
