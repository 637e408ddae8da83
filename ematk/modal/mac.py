"""Mode-shape correlation and complexity metrics: MAC, auto-MAC, MPC, MPD.

All functions take shape sets in ematk's one layout, ``(n_modes, n_points)``
(one row per mode; a 1-D array is one mode), and are vectorised over modes.
``layout="points_modes"`` reads one column per mode instead (e.g.
:attr:`ematk.modal.ModalTable.shapes`).  Before issue 12 (ematk 0.1.0) they took
``(n_points, n_modes)``: see :mod:`ematk.modal.shape_layout` for how a call
in the old layout is recognised (a :class:`DeprecationWarning`) and when it
cannot be (a :class:`FutureWarning`; nothing is guessed from the sizes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .shape_layout import mode_rows, mode_rows_pair

__all__ = ["mac", "auto_mac", "mpc", "mpd"]


def _mac_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC of row sets ``a`` (n_a, n_points) and ``b`` (n_b, n_points) [-]."""
    num = np.abs(a.conj() @ b.T) ** 2
    na = np.sum(np.abs(a) ** 2, axis=1)
    nb = np.sum(np.abs(b) ** 2, axis=1)
    den = np.outer(na, nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def mac(phi_a: ArrayLike, phi_b: ArrayLike, *, layout: str | None = None) -> np.ndarray:
    """Modal assurance criterion between two shape sets.

    ``MAC_ij = |phi_a_i^H phi_b_j|^2 / ((phi_a_i^H phi_a_i)(phi_b_j^H phi_b_j))``.

    Parameters
    ----------
    phi_a : array_like, shape (n_a, n_points)
        First set of (complex) shapes, one row per mode (1-D: one mode) [any consistent unit].
    phi_b : array_like, shape (n_b, n_points)
        Second set, on the same points in the same order.
    layout : {None, "modes_points", "points_modes"}
        ``"modes_points"``: both arrays are (n_modes, n_points), as documented above;
        ``"points_modes"``: both are (n_points, n_modes) (one column per mode, the layout
        before issue 12).  None: (n_modes, n_points); a call that only the old layout
        fits (the first sizes agree, the second do not) is read in the old layout with a
        :class:`DeprecationWarning`, and two arrays of the same 2-D shape (either layout
        fits) are read as (n_modes, n_points) with a :class:`FutureWarning`.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        MAC values in [0, 1] [-] (0 where a shape is zero).

    Raises
    ------
    DataError
        The sets are not on the same number of points, or ``layout`` is unknown.
    """
    a, b = mode_rows_pair(phi_a, phi_b, ("phi_a", "phi_b"), layout=layout, func="mac")
    return _mac_rows(a, b)


def auto_mac(phi: ArrayLike, *, layout: str | None = None) -> np.ndarray:
    """MAC of a shape set with itself.

    Parameters
    ----------
    phi : array_like, shape (n_modes, n_points)
        Mode shapes, one per row (real or complex; any consistent unit,
        e.g. [1/sqrt(kg)] or normalised [-]).
    layout : {None, "modes_points", "points_modes"}
        As for :func:`mac`; a 2-D ``phi`` fits both layouts, so without ``layout``
        it is read as (n_modes, n_points) with a :class:`FutureWarning`.

    Returns
    -------
    ndarray of float, shape (n_modes, n_modes)
        ``MAC[i, j] = |phi_i^H phi_j|^2 / ((phi_i^H phi_i)(phi_j^H phi_j))``
        [-], 1 on the diagonal.
    """
    a = mode_rows(phi, "phi", layout=layout, func="auto_mac")
    return _mac_rows(a, a)


def _re_im_moments(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    re, im = phi.real, phi.imag
    return np.sum(re * re, 1), np.sum(im * im, 1), np.sum(re * im, 1)


def mpc(phi: ArrayLike, *, layout: str | None = None) -> np.ndarray:
    """Modal phase collinearity (Pappa et al.) of each shape.

    ``MPC = ((s1 - s2) / (s1 + s2))^2`` with ``s1 >= s2`` the eigenvalues of
    the 2x2 matrix of moments of ``[Re phi, Im phi]``; 1 for a real
    (mono-phase) mode, 0 for a fully complex (circular) one.  Invariant to
    multiplying the shape by a complex scalar.

    Parameters
    ----------
    phi : array_like, shape (n_modes, n_points)
        Complex mode shapes, one per row (1-D: one mode) [any unit].
    layout : {None, "modes_points", "points_modes"}
        As for :func:`auto_mac`.

    Returns
    -------
    ndarray, shape (n_modes,)
        MPC in [0, 1] [-].
    """
    a = mode_rows(phi, "phi", layout=layout, func="mpc")
    sxx, syy, sxy = _re_im_moments(a)
    tr = sxx + syy
    disc = np.sqrt((sxx - syy) ** 2 + 4 * sxy**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tr > 0, (disc / np.where(tr > 0, tr, 1.0)) ** 2, np.nan)


def mpd(phi: ArrayLike, *, layout: str | None = None) -> np.ndarray:
    """Mean phase deviation of each shape [deg].

    Magnitude-weighted mean of the angle between each component and the
    best-fit straight line through the origin of the complex plane (the
    mean phase, from the principal direction of ``[Re phi, Im phi]``).  0 deg
    for a real mode; at most 90 deg.

    Parameters
    ----------
    phi : array_like, shape (n_modes, n_points)
        Complex mode shapes, one per row (1-D: one mode) [any unit].
    layout : {None, "modes_points", "points_modes"}
        As for :func:`auto_mac`.

    Returns
    -------
    ndarray, shape (n_modes,)
        MPD [deg].
    """
    a = mode_rows(phi, "phi", layout=layout, func="mpd")
    sxx, syy, sxy = _re_im_moments(a)
    # principal direction angle of the (Re, Im) point cloud (line through origin)
    theta = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    u = np.exp(1j * theta)[:, None]
    mag = np.abs(a)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = np.abs((a * np.conj(u)).real) / np.where(mag > 0, mag, 1.0)
    ang = np.degrees(np.arccos(np.clip(cosang, 0.0, 1.0)))
    w = np.sum(mag, 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(w > 0, np.sum(mag * ang, 1) / np.where(w > 0, w, 1.0), np.nan)
