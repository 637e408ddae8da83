"""One interface for the modes of the beam models, and one vocabulary for asking for them.

:class:`Modes` is what :class:`~ematk.beam.exact.BeamModes` (exact model),
:class:`~ematk.beam.fe.FEModes` (finite elements) and
:class:`~ematk.beam.rigid.RigidModes` (rigid bar) all provide:

* ``lambda2`` (n_modes,) complex eigenvalues ``omega_r^2 (1 + i eta_r)`` [rad^2/s^2],
  sorted by ``Re``, rigid-body zeros first;
* ``f_hz`` (n_modes,) ``sqrt(Re lambda_r^2) / 2 pi`` [Hz] and ``eta`` (n_modes,) ``Im / Re``
  [-] (0 for a zero eigenvalue);
* ``n_modes`` [-] (also ``len(modes)``; ``n`` is its old name, kept as an alias);
* ``shapes(x)`` -> :class:`ModeShapes` ``(u, w, slope)``, each of shape ``(n_modes, n_x)``:
  axial and transverse displacement and slope at the positions ``x`` [m], one row per mode
  (ematk's one mode-shape layout ``(n_modes, n_points)``).  It is a named tuple, so
  ``U, W, S = modes.shapes(x)`` and ``modes.shapes(x).w`` both work.

The solvers take the counts by keyword: ``exact_modes(system, n_modes=..., f_max=...)``,
``fe_modes(system, n_elements=18, n_modes=..., f_max=...)``,
``rigid_body_modes(system, n_modes=..., f_max=...)``.  The old spellings
(``n=``, and the old positional forms ``fe_modes(system, 18, 10)`` with the
number of *elements* first) remain as aliases: :func:`_count_arguments` maps them.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from ..errors import ModelError

__all__ = ["Modes", "ModeShapes"]


class ModeShapes(NamedTuple):
    """Mode shapes of a beam model at positions ``x``: one ``(n_modes, n_x)`` array per component.

    A tuple ``(u, w, slope)``: unpack it (``U, W, S = modes.shapes(x)``) or take a component
    by name (``modes.shapes(x).w``).  Row ``r`` is mode ``r``, column ``j`` the position ``x[j]``.

    Attributes
    ----------
    u : ndarray, shape (n_modes, n_x)
        Axial displacement ``U_r(x)`` per unit modal amplitude (mass-normalised) [kg^-1/2].
    w : ndarray, shape (n_modes, n_x)
        Transverse displacement ``W_r(x)`` [kg^-1/2].
    slope : ndarray, shape (n_modes, n_x)
        Slope ``dW_r/dx`` (Euler) or section rotation ``psi_r`` (Timoshenko) [kg^-1/2 m^-1].
    """

    u: np.ndarray
    w: np.ndarray
    slope: np.ndarray


@runtime_checkable
class Modes(Protocol):
    """Modes of a beam model (exact, FE or rigid bar); see the module docstring."""

    lambda2: np.ndarray

    @property
    def f_hz(self) -> np.ndarray: ...  # pragma: no cover - protocol

    @property
    def eta(self) -> np.ndarray: ...  # pragma: no cover - protocol

    @property
    def n_modes(self) -> int: ...  # pragma: no cover - protocol

    def shapes(self, x: Any) -> ModeShapes: ...  # pragma: no cover - protocol


def _count_arguments(
    fname: str, legacy: tuple, names: tuple[str, ...], given: dict[str, Any], n: Any
) -> dict[str, Any]:
    """Resolve the old positional arguments and the old ``n=`` into the keyword vocabulary.

    Parameters
    ----------
    fname : str
        Function name (for the error message).
    legacy : tuple
        Positional arguments after ``system``, in the old order ``names``.
    names : tuple of str
        Old positional order, e.g. ``("n_elements", "n_modes", "f_max")``.
    given : dict
        The keyword values (``None``: not given).
    n : int or None
        The old keyword ``n`` (alias of ``n_modes``).

    Returns
    -------
    dict
        ``given`` with the legacy values filled in.
    """
    out = dict(given)
    if len(legacy) > len(names):
        raise TypeError(f"{fname}() takes at most {len(names)} positional arguments after the system")
    for name, value in zip(names, legacy):
        if out.get(name) is not None:
            raise TypeError(f"{fname}() got {name} both positionally and by keyword")
        out[name] = value
    if n is not None:
        if out.get("n_modes") is not None:
            raise TypeError(f"{fname}() got both n_modes and its old name n")
        out["n_modes"] = n
    return out


def _select_modes(lambda2: np.ndarray, n_modes: int | None, f_max: float | None) -> np.ndarray:
    """Indices of the modes kept: ``omega_r / 2 pi <= f_max`` [Hz], then the first ``n_modes``."""
    keep = np.ones(lambda2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lambda2.real, 0.0)) / (2 * np.pi) <= float(f_max)
    idx = np.flatnonzero(keep)
    if n_modes is not None:
        if int(n_modes) != n_modes or n_modes < 0:
            raise ModelError(f"n_modes must be an integer >= 0, got {n_modes!r}")
        idx = idx[: int(n_modes)]
    return idx
