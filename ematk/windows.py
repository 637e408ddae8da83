"""The exponential window of impact testing: its added damping, its exact correction and its metadata.

A low-level module (it imports only numpy and :mod:`ematk.errors`) shared by
the FRF estimation (:mod:`ematk.acquire`), the simulator, the modal-table
correction (:mod:`ematk.modal.window`), the models and the file readers.

Exponential window and damping
------------------------------
A free decay ``x(t) = sum_r c_r exp(i p_r t)`` (pole ``p_r`` in the upper half
plane, ``p_r = omega_r sqrt(1 + i eta_r)`` so that ``p_r^2 = lambda_r^2 =
omega_r^2 (1 + i eta_r)``) multiplied by ``w(t) = exp(-(t - t0) / tau)`` becomes
``sum_r c_r' exp(i (p_r + i / tau) t)``: every pole moves up by ``1 / tau``.
Because ``exp(-(t - t0)/tau) = exp(-(t - s)/tau) exp(-(s - t0)/tau)``, windowing
force *and* response with the same exponential gives exactly the FRF of the
windowed impulse response ``h(t) exp(-t / tau)`` (the constant
``exp(t0 / tau)`` cancels).  For a lightly damped mode ``Im p_r = omega_r
eta_r / 2 = zeta_r omega_r``, so the window adds

* a viscous damping ratio ``zeta_added = 1 / (omega_r tau)``, and
* a hysteretic loss factor ``eta_added = 2 / (omega_r tau)``.

:func:`correct_exponential_window` removes the shift exactly
(``p_r = p_r' - i / tau``), not only to first order.

Metadata
--------
The one form ematk writes (:func:`window_metadata`)::

    metadata["window"] = {"type": "exponential", "exponential_tau_s": tau}   # tau [s]
    metadata["window"] = {"type": "none", "exponential_tau_s": None}         # no window

(further keys of that mapping, such as the force window of
:func:`ematk.acquire.estimate_frf`, describe other windows).
:func:`window_tau_from_metadata` reads this form and every older one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .errors import DataError

__all__ = [
    "WINDOW_KEY",
    "TAU_KEY",
    "check_tau",
    "window_metadata",
    "window_tau_from_metadata",
    "exponential_window_added_eta",
    "correct_exponential_window",
]

#: Metadata key of the window description (a mapping).
WINDOW_KEY = "window"
#: Key of the exponential time constant [s] inside ``metadata["window"]``.
TAU_KEY = "exponential_tau_s"

# older forms still read: keys inside metadata["window"], then top-level keys
_OLD_WINDOW_TAU_KEYS = ("tau_s", "tau")
_OLD_TOP_LEVEL_TAU_KEYS = ("exponential_tau_s", "window_tau_s")


def check_tau(value: Any, where: str = "tau") -> float | None:
    """A window time constant as a positive finite float [s]; None stays None.

    Parameters
    ----------
    value : float, str or None
        Time constant [s].
    where : str
        What the value is, for the message.

    Raises
    ------
    DataError
        Not a number, not finite or not > 0.
    """
    if value is None:
        return None
    try:
        tau = float(value)
    except (TypeError, ValueError):
        raise DataError(f"exponential window time constant {where} is not a number: {value!r}") from None
    if not (math.isfinite(tau) and tau > 0):
        raise DataError(f"exponential window time constant {where} must be > 0 s, got {value!r}")
    return tau


def window_metadata(tau: float | None, **extra: Any) -> dict:
    """The canonical ``metadata["window"]`` mapping of an exponential window (or of none).

    Parameters
    ----------
    tau : float or None
        Exponential window time constant [s]; None: no exponential window.
    **extra
        Further entries (e.g. the force window of an impact test).

    Returns
    -------
    dict
        ``{"type": "exponential", "exponential_tau_s": tau, **extra}`` or
        ``{"type": "none", "exponential_tau_s": None, **extra}``.
    """
    tau = check_tau(tau)
    out = {"type": "none" if tau is None else "exponential", TAU_KEY: tau}
    out.update(extra)
    return out


def window_tau_from_metadata(metadata: Mapping | None) -> float | None:
    """Exponential-window time constant [s] recorded in an FRF's metadata.

    Reads the canonical form ``metadata["window"] = {"type": "exponential",
    "exponential_tau_s": tau}`` (:func:`window_metadata`) and the older ones:
    ``{"response": "exponential", "exponential_tau_s": tau}`` (FRF estimation
    and the UFF 58 reader before), the keys ``tau_s`` / ``tau`` of a
    ``window`` mapping, the string ``"exp:TAU"``, and top-level
    ``exponential_tau_s`` or ``window_tau_s``.

    Parameters
    ----------
    metadata : mapping or None
        FRF metadata (:attr:`ematk.FRF.metadata`).

    Returns
    -------
    float or None
        ``tau`` [s]; None when no exponential window is recorded (an explicit
        None value, as written for unwindowed FRFs, also means none).

    Raises
    ------
    DataError
        A recorded value that is not a positive finite number.
    """
    if not metadata:
        return None
    win = metadata.get(WINDOW_KEY)
    if isinstance(win, Mapping):
        for key in (TAU_KEY, *_OLD_WINDOW_TAU_KEYS):
            if key in win:
                return check_tau(win[key], f"metadata['window'][{key!r}]")
    elif isinstance(win, str) and win.lower().startswith("exp:"):
        return check_tau(win.split(":", 1)[1], "metadata['window']")
    for key in _OLD_TOP_LEVEL_TAU_KEYS:
        if key in metadata:
            return check_tau(metadata[key], f"metadata[{key!r}]")
    return None


def exponential_window_added_eta(f_hz: Any, tau: float) -> np.ndarray:
    """First-order loss factor added by an exponential window, ``2 / (omega tau)``.

    Parameters
    ----------
    f_hz : array_like
        Natural frequency [Hz].
    tau : float
        Window time constant [s].

    Returns
    -------
    ndarray
        Added hysteretic loss factor [-] (the added viscous ratio is half of it).
    """
    return 2.0 / (2.0 * np.pi * np.asarray(f_hz, dtype=float) * tau)


def correct_exponential_window(f_hz: Any, eta: Any, tau: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Remove the decay added by an exponential window from modal parameters.

    The apparent eigenvalue ``lambda'^2 = omega'^2 (1 + i eta')`` identified
    from windowed FRFs has the pole ``p' = sqrt(lambda'^2)`` (Im > 0); the
    true pole is ``p = p' - i / tau`` and ``lambda^2 = p^2``.  To first order
    this is ``eta = eta' - 2 / (omega tau)`` with ``omega`` unchanged.

    Parameters
    ----------
    f_hz : array_like
        Apparent natural frequency ``omega' / 2 pi`` [Hz].
    eta : array_like
        Apparent loss factor ``Im(lambda'^2) / Re(lambda'^2)`` [-].
    tau : float or None
        Exponential window time constant [s]; None returns the input unchanged.

    Returns
    -------
    f_hz, eta : ndarray
        Corrected natural frequency [Hz] and loss factor [-].  A negative
        corrected loss factor means the window was shorter than the decay
        it is meant to correct could resolve; it is returned as computed.
    """
    f_hz = np.asarray(f_hz, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if tau is None:
        return f_hz.copy(), eta.copy()
    if not tau > 0:
        raise DataError(f"exponential window time constant must be > 0 s, got {tau!r}")
    w = 2.0 * np.pi * f_hz
    lam2 = w**2 * (1.0 + 1j * eta)
    p = np.sqrt(lam2)
    p = np.where(p.imag < 0, -p, p)
    p_true = p - 1j / tau
    lam2_true = p_true**2
    w_true = np.sqrt(lam2_true.real)
    return w_true / (2.0 * np.pi), lam2_true.imag / lam2_true.real
