"""Signals of the virtual hammer test: pulse spectra, anti-aliasing, pole terms, transients.

Pure functions used by :mod:`ematk.simulate` (re-exported there): the hammer's
half-sine force spectrum, the matched anti-aliasing gain, the pole-term
split of the exact engine and the two causal response methods -- the
split-pole transient of the exact model (:func:`transient_response`) and the
numerical Laplace (damped-FFT) transient of any causal FRF
(:func:`damped_response`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import DataError


def half_sine_spectrum(f: Any, duration: float, amplitude: float = 1.0, delay: float = 0.0) -> np.ndarray:
    """Continuous Fourier transform of a delayed half-sine force pulse.

    ``f(t) = amplitude sin(pi (t - delay) / duration)`` for
    ``delay <= t <= delay + duration``, else 0; transform
    ``F(omega) = int f(t) exp(-i omega t) dt``.

    Parameters
    ----------
    f : array_like
        Frequency [Hz] (real, or complex for a damped evaluation).
    duration : float
        Contact duration [s].
    amplitude : float
        Peak force [N].
    delay : float
        Start time of the pulse [s].

    Returns
    -------
    ndarray, complex
        Spectrum [N s].
    """
    if not duration > 0:
        raise DataError(f"pulse duration must be > 0 s, got {duration!r}")
    w = 2.0 * np.pi * np.asarray(f, dtype=complex)
    a = np.pi / duration
    near = np.abs(np.abs(w) - a) < 1e-6 * a
    # at omega = +-a the 0/0 limit is -i amplitude duration / 2 * sign
    w_safe = np.where(near, w + 1e-3 * a, w)
    val = amplitude * a * (1.0 + np.exp(-1j * w_safe * duration)) / (a**2 - w_safe**2)
    lim = -1j * amplitude * duration / 2.0 * np.sign(w.real)
    val = np.where(near, lim, val)
    return val * np.exp(-1j * w * delay)


def anti_alias_gain(f: Any, f_pass: float, f_stop: float) -> np.ndarray:
    """Zero-phase anti-aliasing gain: 1 up to ``f_pass``, raised-cosine to 0 at ``f_stop`` [-].

    Applied identically to force and response (matched channels), so FRFs are
    unaffected.  Reaching exactly 0 before Nyquist keeps the sampled pulse
    free of the slowly decaying ringing a spectral step at Nyquist would give.
    """
    f = np.abs(np.asarray(f, dtype=float))
    if not 0 < f_pass < f_stop:
        raise DataError(f"anti-alias band needs 0 < f_pass < f_stop, got {f_pass}, {f_stop}")
    u = np.clip((f - f_pass) / (f_stop - f_pass), 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * u))


def pole_terms(omega: Any, p: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Sum of causal pole pairs ``b / (p - omega) + conj(b) / (conj(p) + omega)``.

    Parameters
    ----------
    omega : array_like, shape (n_f,)
        Angular frequency [rad/s], real or complex.
    p : ndarray, shape (n_poles, ...)
        Poles (Im > 0) [rad/s].
    b : ndarray, shape (n_poles, ...)
        Residues, broadcastable with ``p``.

    Returns
    -------
    ndarray, shape (n_f, ...)
    """
    w = np.asarray(omega)
    wb = w.reshape(w.shape + (1,) * np.ndim(p))
    return np.sum(b / (p - wb) + np.conj(b) / (np.conj(p) + wb), axis=w.ndim)


def fit_local_pole(f: np.ndarray, a: np.ndarray, f0: float) -> tuple[complex, complex]:
    """Pole and residue of one isolated resonance from exact FRF samples around it.

    Model ``(p - omega) a(omega) = n0 + n1 d + n2 d^2 + n3 d^3`` with
    ``d = (omega - omega0) / Omega`` (a smooth remainder absorbed in the
    cubic), solved as a linear least-squares problem for ``p`` and ``n_k``;
    the residue is ``b = n(d(p))``.

    Parameters
    ----------
    f : ndarray, shape (n,)
        Frequencies around the resonance [Hz] (n >= 8).
    a : ndarray, shape (n,)
        FRF values there.
    f0 : float
        Centre frequency [Hz].

    Returns
    -------
    p, b : complex
        Pole [rad/s] and residue (FRF units x rad/s).
    """
    w = 2.0 * np.pi * np.asarray(f, dtype=float)
    w0 = 2.0 * np.pi * f0
    scale = max(np.max(np.abs(w - w0)), 1e-12)
    d = (w - w0) / scale
    M = np.column_stack([a, -np.ones_like(d), -d, -(d**2), -(d**3)]).astype(complex)
    rhs = a * w
    col = np.linalg.norm(M, axis=0)
    sol, *_ = np.linalg.lstsq(M / col, rhs, rcond=None)
    sol = sol / col
    p = complex(sol[0])
    dp = (p - w0) / scale
    b = complex(sol[1] + sol[2] * dp + sol[3] * dp**2 + sol[4] * dp**3)
    return p, b


def transient_response(
    force_long: np.ndarray,
    fs: float,
    frf_grid: np.ndarray,
    poles: np.ndarray,
    residues: np.ndarray,
    n_keep: int,
    sigma: float,
) -> np.ndarray:
    """Causal transient response to force records from an FRF split into remainder + poles.

    Parameters
    ----------
    force_long : ndarray, shape (n_impacts, m)
        Force samples on the periodic simulation grid of ``m`` samples [N]
        (the pulse near the start, zero-ish elsewhere).
    fs : float
        Sample rate [Hz].
    frf_grid : ndarray, shape (m // 2 + 1,)
        FRF on the rfft lines of the grid (e.g. [m/s^2/N]).
    poles, residues : ndarray, shape (n_poles,)
        Pole terms split off (see :func:`pole_terms`); may be empty.
    n_keep : int
        Samples returned (the record length) [-].
    sigma : float
        Damping of the numerical Laplace step [1/s]; ``sigma * n_keep / fs``
        of about 8 keeps round-off (``exp(sigma t)``) and wrap-around
        (``exp(-sigma m / fs)``) negligible for ``m >= 4 n_keep``.

    Returns
    -------
    ndarray, shape (n_impacts, n_keep)
    """
    m = force_long.shape[-1]
    f = np.fft.rfftfreq(m, 1.0 / fs)
    w = 2.0 * np.pi * f
    F = np.fft.rfft(force_long, axis=-1)
    if poles.size:
        T = pole_terms(w, poles, residues)
        rem = frf_grid - T
    else:
        rem = frf_grid
    y = np.fft.irfft(F * rem[None, :], m, axis=-1)[..., :n_keep]
    if poles.size:
        t = np.arange(m) / fs
        Fw = np.fft.rfft(force_long * np.exp(-sigma * t)[None, :], axis=-1)
        Tw = pole_terms(w - 1j * sigma, poles, residues)
        yw = np.fft.irfft(Fw * Tw[None, :], m, axis=-1)[..., :n_keep]
        y = y + yw * np.exp(sigma * t[:n_keep])[None, :]
    return y


def _range_125(x: float) -> float:
    """Smallest value of the 1-2-5 series >= x (an input range)."""
    if not x > 0:
        return 1.0
    e = np.floor(np.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**e >= x * (1 - 1e-12):
            return float(m * 10.0**e)
    return float(10.0 ** (e + 1))  # pragma: no cover



def damped_response(force_long: np.ndarray, fs: float, frf_damped: np.ndarray, n_keep: int,
                    sigma: float) -> np.ndarray:
    """Causal transient response by the numerical Laplace (damped FFT) method.

    For a causal FRF ``H`` (analytic for ``Im omega < 0`` under ``e^{+i omega t}``;
    no pole split, no rational fit needed) and force records that start at
    ``t = 0`` of the simulation period ``T_p = m / fs``::

        y(t) = exp(sigma t) IFFT[ FFT(f(t) exp(-sigma t)) H(omega - i sigma) ](t)

    is the linear (not the circular) convolution ``(h * f)(t)`` up to the
    wrapped-around tail ``~ exp(-sigma (T_p - t))`` of the response.  With
    ``sigma t_keep = 8`` and ``T_p = 4 t_keep`` that is ``exp(-24) = 4e-11``
    of the response, whatever the damping of the structure (undamped modes
    included); the rounding of ``exp(sigma t)`` costs ``exp(8) eps = 7e-13``.
    A force tail before ``t = 0`` (the pre-ringing of a zero-phase
    anti-aliasing filter, wrapped to the end of the period) is weighted by
    ``exp(-sigma T_p)`` and so left out, as if it had not happened.

    Parameters
    ----------
    force_long : ndarray, shape (n_impacts, m)
        Force samples on the simulation period [N].
    fs : float
        Sample rate [Hz].
    frf_damped : ndarray, shape (m // 2 + 1,)
        ``H(2 pi f_k - i sigma)`` on the rfft lines ``f_k`` of the period
        (e.g. [m/s^2/N]); lines without excitation may be 0.
    n_keep : int
        Samples returned (the record length) [-].
    sigma : float
        Damping of the step [1/s].

    Returns
    -------
    ndarray, shape (n_impacts, n_keep)
    """
    m = force_long.shape[-1]
    t = np.arange(m) / fs
    Fw = np.fft.rfft(force_long * np.exp(-sigma * t)[None, :], axis=-1)
    y = np.fft.irfft(Fw * np.asarray(frf_damped)[None, :], m, axis=-1)[..., :n_keep]
    return y * np.exp(sigma * t[:n_keep])[None, :]
