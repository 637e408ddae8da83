"""Range checks of numeric options, shared by the CLI (``commands/``) and the library (``campaign/``).

One function, so a flag's error message reads the same whichever layer checks it.
"""

from __future__ import annotations

import math
from typing import Any

from .errors import DataError

__all__ = ["check_number"]


def check_number(value: Any, flag: str, lo: float | None = None, hi: float | None = None, *,
                 lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float | None:
    """``float(value)`` when it is a finite number in range (None passes through), else :class:`DataError`.

    Parameters
    ----------
    value : float, str or None
        Parsed option value.
    flag : str
        Option name for the message, e.g. ``"--window-tau"``.
    lo, hi : float, optional
        Bounds (None: unbounded on that side, but always finite).
    lo_open, hi_open : bool
        Exclude the bound itself.
    unit : str
        Unit shown in the message, e.g. ``"s"``.

    Returns
    -------
    float or None
        The value as a float.

    Raises
    ------
    DataError
        Naming ``flag``, the accepted range and the value given.
    """
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise DataError(f"{flag} must be a number, got {value!r}") from None
    ok = math.isfinite(v)
    if ok and lo is not None:
        ok = v > lo if lo_open else v >= lo
    if ok and hi is not None:
        ok = v < hi if hi_open else v <= hi
    if not ok:
        u = f" {unit}" if unit else ""
        parts = []
        if lo is not None:
            parts.append(f"{'>' if lo_open else '>='} {lo:g}{u}")
        if hi is not None:
            parts.append(f"{'<' if hi_open else '<='} {hi:g}{u}")
        want = "a finite number" + (" " + " and ".join(parts) if parts else "")
        raise DataError(f"{flag} must be {want}, got {value!r}")
    return v
