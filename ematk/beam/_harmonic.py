"""Shared conventions of the beam's harmonic-response functions (exact and FE models).

One place for what :mod:`ematk.beam.exact.response` and :mod:`ematk.beam.fe`
both need: the checks of the common arguments (kind, directions, positions),
the FRF kind as a power of ``i omega`` (:data:`ematk.frf.KIND_POWER`), the
complex angular frequency of an exponential window, and the DOF labels of beam
points (node ids over the distinct positions, responses first; ``u`` is ``X+``,
``w`` is ``Z+``, the slope ``dw/dx`` is ``RY-``) with the units of slope
responses and moment inputs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import DataError
from ..frf import KIND_POWER
from .system import DIRECTIONS

#: Direction -> (DOF direction label, sense): ``w`` along +Z, ``u`` along +X, and the
#: slope ``dw/dx = -theta_y`` (a positive slope is a negative rotation about +Y).
_DIR_LABEL = {"w": ("Z", 1), "u": ("X", 1), "slope": ("RY", -1)}

#: FRF kind -> power of ``i omega`` that turns a receptance into it (the table of :mod:`ematk.frf`).
_KIND_POW = KIND_POWER


def _check_dir(d: str, what: str) -> int:
    """Index (``u`` 0, ``w`` 1, ``slope`` 2) of direction ``d``; DataError naming ``what`` otherwise."""
    if d not in DIRECTIONS:
        raise DataError(f"{what} must be one of {tuple(DIRECTIONS)}, got {d!r}")
    return DIRECTIONS[d]


def _direction_list(d, n: int, what: str) -> list[str]:
    """``n`` checked directions from one direction or a sequence of ``n`` (one per position)."""
    if isinstance(d, str):
        _check_dir(d, what)
        return [d] * n
    seq = [str(v) for v in d]
    if len(seq) != n:
        raise DataError(f"{what} must be one direction or one per position ({n}), got {len(seq)}")
    for v in seq:
        _check_dir(v, what)
    return seq


def _as_positions(x, what: str, L: float) -> np.ndarray:
    """Positions ``x`` [m] as a 1-D array clipped to ``[0, L]``; DataError off the beam."""
    arr = np.atleast_1d(np.asarray(x, float))
    if arr.ndim != 1 or arr.size == 0:
        raise DataError(f"{what} must be a position or a 1-D sequence of positions [m]")
    if np.any(~np.isfinite(arr)) or np.any(arr < -1e-12 * L) or np.any(arr > L * (1 + 1e-12)):
        raise DataError(f"{what} must lie on the beam [0, {L}] m, got {arr.tolist()}")
    return np.clip(arr, 0.0, L)


def _check_kind(kind: str) -> str:
    """``kind`` if it is an FRF kind (receptance, mobility, accelerance); DataError otherwise."""
    if kind not in _KIND_POW:
        raise DataError(f"kind must be one of {tuple(_KIND_POW)}, got {kind!r}")
    return kind


def _kind_factor(omega: np.ndarray, kind: str) -> np.ndarray:
    """``(i omega)^p`` (n_f,) that turns a receptance at ``omega`` [rad/s] into ``kind``."""
    return (1j * np.asarray(omega)) ** _KIND_POW[_check_kind(str(kind))]


def _apply_kind(H: np.ndarray, omega: np.ndarray, kind: str) -> np.ndarray:
    """Receptance ``H`` (n_f, n_out, n_in) converted to ``kind`` at ``omega`` [rad/s] (real or complex)."""
    p = _KIND_POW[kind]
    if p == 0:
        return H
    return H * ((1j * omega) ** p)[:, None, None]


def _harmonic_inputs(
    L: float, x_force, x_response, force_dir: str, response_dir: str, kind: str
) -> tuple[str, int, int, np.ndarray, np.ndarray]:
    """Check the common arguments of the harmonic-response functions.

    Parameters
    ----------
    L : float
        Beam length [m].
    x_force, x_response : float or sequence of float
        Force and response positions [m].
    force_dir, response_dir : {"w", "u", "slope"}
        Force and response directions.
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.

    Returns
    -------
    kind : str
        The checked ``kind``.
    idf, idr : int
        Direction indices of the force and the response.
    xf, xr : ndarray
        Force and response positions [m], clipped to ``[0, L]``.

    Raises
    ------
    DataError
        On an unknown kind or direction or a position off the beam (checked
        in that order: kind, force_dir, response_dir, x_force, x_response).
    """
    kind = _check_kind(kind)
    idf = _check_dir(force_dir, "force_dir")
    idr = _check_dir(response_dir, "response_dir")
    xf = _as_positions(x_force, "x_force", L)
    xr = _as_positions(x_response, "x_response", L)
    return kind, idf, idr, xf, xr


def _window_omega(f: np.ndarray, tau) -> np.ndarray:
    """Complex angular frequency ``omega - i / tau`` [rad/s] of an exponential window ``exp(-t/tau)``.

    Parameters
    ----------
    f : ndarray
        Frequency lines [Hz].
    tau : float
        Window time constant [s] (finite, > 0).
    """
    try:
        tau = float(tau)
    except (TypeError, ValueError):
        raise DataError(f"exp_window_tau must be a time constant > 0 s, got {tau!r}") from None
    if not (np.isfinite(tau) and tau > 0):
        raise DataError(f"exp_window_tau must be a finite time constant > 0 s, got {tau!r}")
    return 2 * np.pi * f - 1j / tau


def _node_labels(xr: np.ndarray, xf: np.ndarray) -> tuple[list[int], list[int], dict]:
    """Node ids (1-based, first appearance, responses first) of the response and force positions [m],
    and the node coordinates ``{id: [x, 0, 0]}`` [m]."""
    uniq: list[float] = []
    for x in list(xr) + list(xf):
        if not any(abs(x - u) <= 1e-12 for u in uniq):
            uniq.append(float(x))
    ids = {i + 1: [u, 0.0, 0.0] for i, u in enumerate(uniq)}

    def nid(x: float) -> int:
        return 1 + next(i for i, u in enumerate(uniq) if abs(x - u) <= 1e-12)

    return [nid(x) for x in xr], [nid(x) for x in xf], ids


def point_labels(x_response: Any, x_force: Any, response_dir: str, force_dir: str) -> tuple[list, list, dict]:
    """DOF labels for beam points, as the exact and the FE FRFs label them.

    Node ids are 1-based in order of first appearance, responses first, then
    forces.  ``u`` is ``X+``, ``w`` is ``Z+`` and the slope ``dw/dx`` is
    ``RY-`` (a positive slope is a negative rotation about +Y in the x-z plane).

    Parameters
    ----------
    x_response, x_force : float or sequence of float
        Response and force positions [m].
    response_dir, force_dir : {"w", "u", "slope"}
        Directions.

    Returns
    -------
    response, reference : list of DOF
        DOF labels.
    nodes : dict
        ``{node: [x, 0, 0]}`` coordinates [m].
    """
    from ..dof import DOF

    xr = np.atleast_1d(np.asarray(x_response, float))
    xf = np.atleast_1d(np.asarray(x_force, float))
    _check_dir(response_dir, "direction")
    _check_dir(force_dir, "direction")
    r_ids, f_ids, nodes = _node_labels(xr, xf)
    rl, rs = _DIR_LABEL[response_dir]
    fl, fs = _DIR_LABEL[force_dir]
    return [DOF(i, rl, rs) for i in r_ids], [DOF(i, fl, fs) for i in f_ids], nodes


def frf_units(response_dir: str, force_dir: str, kind: str) -> dict | None:
    """Units of an FRF with a slope response or a moment input (None: the SI defaults of ``kind``)."""
    if response_dir != "slope" and force_dir != "slope":
        return None
    units = {}
    if response_dir == "slope":
        units["response"] = {"receptance": "rad", "mobility": "rad/s", "accelerance": "rad/s^2"}[kind]
    units["reference"] = "N m" if force_dir == "slope" else "N"
    return units
