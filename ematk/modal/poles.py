"""Conversions between the representations of a complex mode (pole).

Conventions (used by every estimator in :mod:`ematk.modal`)
-----------------------------------------------------------
Time dependence is ``e^{+i omega t}``.

* **Hysteretic (structural) damping.**  A mode contributes
  ``A_r / (lambda_r^2 - omega^2)`` to the receptance, with the complex
  eigenvalue ``lambda_r^2 = omega_r^2 (1 + i eta_r)``.  The natural frequency
  is ``f_r = omega_r / 2 pi`` [Hz] with ``omega_r^2 = Re(lambda_r^2)`` and the
  loss factor is ``eta_r = Im(lambda_r^2) / Re(lambda_r^2)`` [-].  A physical
  (stable) mode has ``Im(lambda_r^2) > 0``.

* **Viscous damping.**  An SDOF ``m x'' + c x' + k x = F e^{i omega t}`` has
  the receptance ``1 / (k - omega^2 m + i omega c)``, whose roots in the
  complex *omega*-plane are

      omega_p = omega_n (+-sqrt(1 - zeta^2) + i zeta),

  i.e. physical poles have ``Im(omega_p) > 0``.  The Laplace-plane pole is
  ``s_p = i omega_p = -zeta omega_n + i omega_n sqrt(1 - zeta^2)``
  (``Re(s_p) < 0``).  ``omega_n = |omega_p|`` is the undamped natural
  frequency, reported as ``|p| / 2 pi`` [Hz] in the viscous representation.

* **Mapping viscous -> hysteretic.**  A hysteretic SDOF has its pole where
  ``omega^2 = lambda^2``; the natural identification of a viscous pole is
  therefore ``lambda^2 := omega_p^2`` (the physical root, ``Re omega_p > 0``):

      lambda^2 = omega_n^2 (1 - 2 zeta^2 + 2 i zeta sqrt(1 - zeta^2)),
      omega_r^2 = omega_n^2 (1 - 2 zeta^2),
      eta = 2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2).

  Equivalently, with ``theta = arg(lambda^2)``: ``eta = tan(theta)`` and
  ``zeta = sin(theta / 2)``; ``|lambda^2| = omega_n^2``.  The inverse takes
  the principal square root ``omega_p = sqrt(lambda^2)`` (first quadrant for
  a physical pole).  The mapping requires ``zeta < 1/sqrt(2)`` (``eta``
  finite); for ``zeta >= 1/sqrt(2)``, ``Re(lambda^2) <= 0`` and the
  hysteretic frequency is undefined (returned as NaN).

Every estimator fills ``f_hz``/``eta`` (hysteretic) *and* ``zeta``/``f_n``
(viscous) through these functions, whatever damping model it fits.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "f_eta_from_lambda2",
    "lambda2_from_f_eta",
    "viscous_to_hysteretic",
    "hysteretic_to_viscous",
    "omega_pole_from_fn_zeta",
    "fn_zeta_from_omega_pole",
    "lambda2_from_omega_pole",
    "omega_pole_from_lambda2",
    "laplace_pole_from_omega_pole",
    "omega_pole_from_laplace_pole",
    "zeta_from_lambda2",
    "fn_from_lambda2",
]

_TWO_PI = 2.0 * np.pi


def f_eta_from_lambda2(lambda2: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequency and loss factor of ``lambda^2 = omega_r^2 (1 + i eta)``.

    Parameters
    ----------
    lambda2 : array_like of complex
        Complex eigenvalue(s) ``lambda^2`` [rad^2/s^2].

    Returns
    -------
    f_hz : ndarray
        ``sqrt(Re lambda^2) / 2 pi`` [Hz]; NaN where ``Re lambda^2 <= 0``.
    eta : ndarray
        ``Im lambda^2 / Re lambda^2`` [-]; NaN where ``Re lambda^2 <= 0``.
    """
    lam2 = np.asarray(lambda2, dtype=complex)
    re = lam2.real
    ok = re > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        f_hz = np.where(ok, np.sqrt(np.where(ok, re, 1.0)) / _TWO_PI, np.nan)
        eta = np.where(ok, lam2.imag / np.where(ok, re, 1.0), np.nan)
    return f_hz, eta


def lambda2_from_f_eta(f_hz: ArrayLike, eta: ArrayLike) -> np.ndarray:
    """Complex eigenvalue ``lambda^2 = (2 pi f)^2 (1 + i eta)`` [rad^2/s^2].

    Parameters
    ----------
    f_hz : array_like
        Natural frequency ``omega_r / 2 pi`` [Hz].
    eta : array_like
        Loss factor [-].
    """
    w2 = (_TWO_PI * np.asarray(f_hz, dtype=float)) ** 2
    return w2 * (1.0 + 1j * np.asarray(eta, dtype=float))


def omega_pole_from_fn_zeta(f_n_hz: ArrayLike, zeta: ArrayLike) -> np.ndarray:
    """Physical viscous pole in the omega-plane, ``omega_n (sqrt(1-zeta^2) + i zeta)``.

    Parameters
    ----------
    f_n_hz : array_like
        Undamped natural frequency ``omega_n / 2 pi`` [Hz].
    zeta : array_like
        Viscous damping ratio [-], ``0 <= zeta < 1``.

    Returns
    -------
    ndarray of complex
        ``omega_p`` [rad/s], ``Im > 0``, ``Re > 0`` for ``zeta < 1``.
    """
    wn = _TWO_PI * np.asarray(f_n_hz, dtype=float)
    z = np.asarray(zeta, dtype=float)
    return wn * (np.sqrt(np.clip(1.0 - z**2, 0.0, None)) + 1j * z)


def fn_zeta_from_omega_pole(omega_p: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Undamped natural frequency [Hz] and damping ratio [-] of an omega-plane pole.

    Parameters
    ----------
    omega_p : array_like of complex
        Pole(s) in the omega-plane [rad/s] (physical: ``Im > 0``).

    Returns
    -------
    f_n_hz : ndarray
        ``|omega_p| / 2 pi`` [Hz].
    zeta : ndarray
        ``Im(omega_p) / |omega_p|`` [-].
    """
    wp = np.asarray(omega_p, dtype=complex)
    wn = np.abs(wp)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(wn > 0, wp.imag / np.where(wn > 0, wn, 1.0), np.nan)
    return wn / _TWO_PI, zeta


def lambda2_from_omega_pole(omega_p: ArrayLike) -> np.ndarray:
    """``lambda^2 = omega_p^2`` [rad^2/s^2] (the viscous -> hysteretic identification).

    Parameters
    ----------
    omega_p : array_like of complex
        Omega-plane poles [rad/s] (``Im > 0`` for a physical, decaying mode).

    Returns
    -------
    ndarray of complex
        ``lambda^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2].
    """
    wp = np.asarray(omega_p, dtype=complex)
    return wp * wp


def omega_pole_from_lambda2(lambda2: ArrayLike) -> np.ndarray:
    """Principal square root of ``lambda^2``: the physical omega-plane pole.

    Parameters
    ----------
    lambda2 : array_like of complex
        ``lambda^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2].

    Returns
    -------
    ndarray of complex
        ``omega_p = sqrt(lambda^2)`` [rad/s]; ``Im > 0`` when ``eta_r > 0``.
    """
    return np.sqrt(np.asarray(lambda2, dtype=complex))


def laplace_pole_from_omega_pole(omega_p: ArrayLike) -> np.ndarray:
    """Laplace-plane pole ``s = i omega_p`` (``Re s < 0`` if physical).

    Parameters
    ----------
    omega_p : array_like of complex
        Omega-plane poles [rad/s].

    Returns
    -------
    ndarray of complex
        ``s = i omega_p`` [rad/s].
    """
    return 1j * np.asarray(omega_p, dtype=complex)


def omega_pole_from_laplace_pole(s: ArrayLike) -> np.ndarray:
    """Omega-plane pole ``omega_p = -i s``.

    Parameters
    ----------
    s : array_like of complex
        Laplace-plane poles [rad/s].

    Returns
    -------
    ndarray of complex
        ``omega_p = -i s`` [rad/s].
    """
    return -1j * np.asarray(s, dtype=complex)


def zeta_from_lambda2(lambda2: ArrayLike) -> np.ndarray:
    """Equivalent viscous damping ratio ``Im(sqrt(lambda^2)) / |sqrt(lambda^2)|`` [-].

    Equals ``sin(arg(lambda^2) / 2)``; for a hysteretic mode
    ``zeta = sin(arctan(eta) / 2) ~ eta / 2``.

    Parameters
    ----------
    lambda2 : array_like of complex
        ``lambda^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2].

    Returns
    -------
    ndarray of float
        ``zeta`` [-] (NaN where ``lambda^2 = 0``).
    """
    _, z = fn_zeta_from_omega_pole(omega_pole_from_lambda2(lambda2))
    return z


def fn_from_lambda2(lambda2: ArrayLike) -> np.ndarray:
    """Undamped (viscous) natural frequency ``sqrt(|lambda^2|) / 2 pi``.

    Parameters
    ----------
    lambda2 : array_like of complex
        ``lambda^2`` [rad^2/s^2].

    Returns
    -------
    ndarray of float
        ``f_n = |omega_p| / 2 pi`` [Hz].
    """
    return np.sqrt(np.abs(np.asarray(lambda2, dtype=complex))) / _TWO_PI


def viscous_to_hysteretic(f_n_hz: ArrayLike, zeta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Hysteretic ``(f_r, eta)`` of a viscous mode through ``lambda^2 = omega_p^2``.

    ``f_r = f_n sqrt(1 - 2 zeta^2)``, ``eta = 2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2)``.

    Parameters
    ----------
    f_n_hz : array_like
        Undamped natural frequency ``omega_n / 2 pi`` [Hz].
    zeta : array_like
        Viscous damping ratio [-] (``< 1/sqrt(2)`` for a finite result).

    Returns
    -------
    f_hz : ndarray
        ``omega_r / 2 pi`` [Hz] (NaN if ``zeta >= 1/sqrt(2)``).
    eta : ndarray
        Loss factor [-] (NaN if ``zeta >= 1/sqrt(2)``).
    """
    return f_eta_from_lambda2(lambda2_from_omega_pole(omega_pole_from_fn_zeta(f_n_hz, zeta)))


def hysteretic_to_viscous(f_hz: ArrayLike, eta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Viscous ``(f_n, zeta)`` of a hysteretic mode (inverse of :func:`viscous_to_hysteretic`).

    ``f_n = f_r (1 + eta^2)^{1/4}``, ``zeta = sin(arctan(eta) / 2)``.

    Parameters
    ----------
    f_hz : array_like
        ``omega_r / 2 pi`` [Hz].
    eta : array_like
        Loss factor [-].

    Returns
    -------
    f_n_hz : ndarray
        Undamped natural frequency ``|omega_p| / 2 pi`` [Hz].
    zeta : ndarray
        Damping ratio [-].
    """
    return fn_zeta_from_omega_pole(omega_pole_from_lambda2(lambda2_from_f_eta(f_hz, eta)))
