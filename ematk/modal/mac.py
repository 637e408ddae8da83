"""Mode-shape correlation and complexity metrics: MAC, auto-MAC, MPC, MPD.

All functions take shape sets as arrays ``(n_dof, n_modes)`` (one column
per mode; a 1-D array is one mode) and are vectorised over modes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError

__all__ = ["mac", "auto_mac", "mpc", "mpd"]


def _as_shapes(phi: ArrayLike, name: str) -> np.ndarray:
    a = np.asarray(phi)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise DataError(f"{name} must be (n_dof, n_modes), got shape {a.shape}")
    return a.astype(complex)


def mac(phi_a: ArrayLike, phi_b: ArrayLike) -> np.ndarray:
    """Modal assurance criterion between two shape sets.

    ``MAC_ij = |phi_a_i^H phi_b_j|^2 / ((phi_a_i^H phi_a_i)(phi_b_j^H phi_b_j))``.

    Parameters
    ----------
    phi_a : array_like, shape (n_dof, n_a)
        First set of (complex) shapes [any consistent unit].
    phi_b : array_like, shape (n_dof, n_b)
        Second set, same DOFs in the same order.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        MAC values in [0, 1] [-].
    """
    a = _as_shapes(phi_a, "phi_a")
    b = _as_shapes(phi_b, "phi_b")
    if a.shape[0] != b.shape[0]:
        raise DataError(f"MAC needs shapes on the same DOFs: {a.shape[0]} vs {b.shape[0]} rows")
    num = np.abs(a.conj().T @ b) ** 2
    na = np.sum(np.abs(a) ** 2, axis=0)
    nb = np.sum(np.abs(b) ** 2, axis=0)
    den = np.outer(na, nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def auto_mac(phi: ArrayLike) -> np.ndarray:
    """MAC of a shape set with itself.

    Parameters
    ----------
    phi : array_like, shape (n_dof, n_modes)
        Mode shapes, one per column (real or complex; any consistent unit,
        e.g. [1/sqrt(kg)] or normalised [-]).

    Returns
    -------
    ndarray of float, shape (n_modes, n_modes)
        ``MAC[i, j] = |phi_i^H phi_j|^2 / ((phi_i^H phi_i)(phi_j^H phi_j))``
        [-], 1 on the diagonal.
    """
    return mac(phi, phi)


def _re_im_moments(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    re, im = phi.real, phi.imag
    return np.sum(re * re, 0), np.sum(im * im, 0), np.sum(re * im, 0)


def mpc(phi: ArrayLike) -> np.ndarray:
    """Modal phase collinearity (Pappa et al.) of each shape.

    ``MPC = ((s1 - s2) / (s1 + s2))^2`` with ``s1 >= s2`` the eigenvalues of
    the 2x2 matrix of moments of ``[Re phi, Im phi]``; 1 for a real
    (mono-phase) mode, 0 for a fully complex (circular) one.  Invariant to
    multiplying the shape by a complex scalar.

    Parameters
    ----------
    phi : array_like, shape (n_dof, n_modes)
        Complex mode shapes.

    Returns
    -------
    ndarray, shape (n_modes,)
        MPC in [0, 1] [-].
    """
    a = _as_shapes(phi, "phi")
    sxx, syy, sxy = _re_im_moments(a)
    tr = sxx + syy
    disc = np.sqrt((sxx - syy) ** 2 + 4 * sxy**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tr > 0, (disc / np.where(tr > 0, tr, 1.0)) ** 2, np.nan)


def mpd(phi: ArrayLike) -> np.ndarray:
    """Mean phase deviation of each shape [deg].

    Magnitude-weighted mean of the angle between each component and the
    best-fit straight line through the origin of the complex plane (the
    mean phase, from the principal direction of ``[Re phi, Im phi]``).  0 deg
    for a real mode; at most 90 deg.

    Parameters
    ----------
    phi : array_like, shape (n_dof, n_modes)
        Complex mode shapes.

    Returns
    -------
    ndarray, shape (n_modes,)
        MPD [deg].
    """
    a = _as_shapes(phi, "phi")
    sxx, syy, sxy = _re_im_moments(a)
    # principal direction angle of the (Re, Im) point cloud (line through origin)
    theta = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    u = np.exp(1j * theta)
    mag = np.abs(a)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = np.abs((a * np.conj(u)).real) / np.where(mag > 0, mag, 1.0)
    ang = np.degrees(np.arccos(np.clip(cosang, 0.0, 1.0)))
    w = np.sum(mag, 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(w > 0, np.sum(mag * ang, 0) / np.where(w > 0, w, 1.0), np.nan)
