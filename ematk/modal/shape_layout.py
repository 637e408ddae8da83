"""The one mode-shape layout, ``(n_modes, n_points)``, and the way from the old one.

Every public function of ematk that takes a set of mode shapes reads it as an
array ``(n_modes, n_points)``: one row per mode, one column per point (DOF,
position).  A 1-D array is one mode.  This is the layout the beam models
return (``Modes.shapes(x)``: ``(n_modes, n_x)`` per component).

Before issue 12 (ematk 0.1.0) some functions (:func:`ematk.modal.mac`, ``update(modal_test=)``,
the mode-shape plots of :mod:`ematk.report.plots`) took ``(n_points, n_modes)``.
:func:`mode_rows` is the one place that reads a shape argument:

* ``layout="modes_points"`` (the convention) or ``layout="points_modes"``
  (one column per mode, e.g. :attr:`ematk.modal.ModalTable.shapes`) says it
  explicitly; nothing is guessed and nothing is warned;
* ``layout=None`` (default): when the sizes the caller knows (a number of
  points, a number of modes, or the other shape set of a MAC) fit only the
  old layout, the array is transposed with a :class:`DeprecationWarning`;
  when they fit both (e.g. a square array, or two sets of the same shape),
  the array is read as ``(n_modes, n_points)`` and a :class:`FutureWarning`
  says that the old layout would give a different answer: the sizes are
  never used to guess.  Pass ``layout=`` to silence it.
"""

from __future__ import annotations

import os
import sys
import warnings

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError

__all__ = ["LAYOUTS", "mode_rows", "mode_rows_pair"]

#: The accepted values of ``layout=``.
LAYOUTS = ("modes_points", "points_modes")


def _check_layout(layout: str | None) -> None:
    if layout is not None and layout not in LAYOUTS:
        raise DataError(f"layout must be 'modes_points' (n_modes, n_points) or 'points_modes' "
                        f"(n_points, n_modes), got {layout!r}")


def _fits(shape: tuple[int, int], n_modes: int | None, n_points: int | None) -> bool:
    return (n_modes is None or shape[0] == n_modes) and (n_points is None or shape[1] == n_points)


_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # .../ematk


def _user_stacklevel() -> int:
    """``stacklevel`` of the first frame outside ematk: the warning points at the caller's line."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE + os.sep):
        frame = frame.f_back
        level += 1
    return level


def _old_layout_warning(names: tuple[str, ...], func: str, shapes: tuple[tuple[int, ...], ...]) -> None:
    given = ", ".join(f"{n} {sh}" for n, sh in zip(names, shapes))
    fix = ", ".join(f"{n}.T" for n in names)
    warnings.warn(
        f"mode-shape layout ({func}): {given}: only the old layout (n_points, n_modes) fits; read that "
        f"way now, but ematk takes mode shapes as (n_modes, n_points): pass {fix} (or layout='points_modes')",
        DeprecationWarning,
        stacklevel=_user_stacklevel(),
    )


def _ambiguous_warning(names: tuple[str, ...], func: str, shapes: tuple[tuple[int, ...], ...]) -> None:
    given = ", ".join(f"{n} {sh}" for n, sh in zip(names, shapes))
    warnings.warn(
        f"mode-shape layout ({func}): {given}: read as (n_modes, n_points), one row per mode; the old "
        f"layout (n_points, n_modes) fits as well and would give a different result. Pass "
        f"layout='modes_points' to confirm (or layout='points_modes')",
        FutureWarning,
        stacklevel=_user_stacklevel(),
    )


def mode_rows(
    phi: ArrayLike,
    name: str = "shapes",
    *,
    layout: str | None = None,
    n_modes: int | None = None,
    n_points: int | None = None,
    func: str = "ematk",
    dtype: type = complex,
) -> np.ndarray:
    """Read a mode-shape set as ``(n_modes, n_points)``.

    Parameters
    ----------
    phi : array_like, shape (n_modes, n_points) or (n_points,)
        Mode shapes (one row per mode; a 1-D array is one mode) [any unit].
    name : str
        Name of the argument, for the messages.
    layout : {None, "modes_points", "points_modes"}
        Layout of ``phi``; None: ``(n_modes, n_points)``, with the migration rules of
        the module docstring when ``n_modes`` / ``n_points`` are known.
    n_modes, n_points : int, optional
        Sizes the caller knows [-]; checked, and used (with ``layout=None``) to recognise
        the old layout without ambiguity.
    func : str
        Public function name, for the messages.
    dtype : type
        Result dtype.

    Returns
    -------
    ndarray, shape (n_modes, n_points)

    Raises
    ------
    DataError
        Not 1-D or 2-D, an unknown ``layout``, or sizes that fit neither layout.
    """
    _check_layout(layout)
    a = np.asarray(phi)
    if a.ndim == 1:
        a = a[None, :]
        layout = "modes_points"
    if a.ndim != 2:
        raise DataError(f"{func}: {name} must be (n_modes, n_points), got shape {a.shape}")
    if layout == "points_modes":
        a = a.T
    elif layout is None:
        new, old = _fits(a.shape, n_modes, n_points), _fits(a.shape[::-1], n_modes, n_points)
        if old and not new:
            _old_layout_warning((name,), func, (a.shape,))
            a = a.T
        elif new and old:
            _ambiguous_warning((name,), func, (a.shape,))
    if not _fits(a.shape, n_modes, n_points):
        want = f"(n_modes={'n_modes' if n_modes is None else n_modes}, " \
               f"n_points={'n_points' if n_points is None else n_points})"
        raise DataError(f"{func}: {name} must be {want}, got shape {a.shape}")
    return a.astype(dtype)


def mode_rows_pair(
    phi_a: ArrayLike, phi_b: ArrayLike, names: tuple[str, str] = ("phi_a", "phi_b"), *,
    layout: str | None = None, func: str = "ematk",
) -> tuple[np.ndarray, np.ndarray]:
    """Read two shape sets on the same points as ``(n_a, n_points)``, ``(n_b, n_points)``.

    With ``layout=None`` the two sets decide together: when they share their first size but
    not their second, only the old layout ``(n_points, n_modes)`` fits (both transposed, with
    a :class:`DeprecationWarning`); when both have the same 2-D shape, either layout fits
    (read as ``(n_modes, n_points)``, with a :class:`FutureWarning`).

    Parameters
    ----------
    phi_a, phi_b : array_like, shape (n_a, n_points), (n_b, n_points)
        Mode shapes (1-D: one mode) [any consistent unit].
    names : (str, str)
        Argument names, for the messages.
    layout : {None, "modes_points", "points_modes"}
        Layout of both arrays.
    func : str
        Public function name, for the messages.

    Returns
    -------
    (ndarray, ndarray)
        Complex arrays ``(n_a, n_points)`` and ``(n_b, n_points)``.

    Raises
    ------
    DataError
        The sets are not on the same number of points in the given (or any) layout.
    """
    _check_layout(layout)
    a, b = np.asarray(phi_a), np.asarray(phi_b)
    for arr, nm in ((a, names[0]), (b, names[1])):
        if arr.ndim not in (1, 2):
            raise DataError(f"{func}: {nm} must be (n_modes, n_points), got shape {arr.shape}")
    if layout is None and a.ndim == 2 and b.ndim == 2:
        new, old = a.shape[1] == b.shape[1], a.shape[0] == b.shape[0]
        if old and not new:
            _old_layout_warning(names, func, (a.shape, b.shape))
            layout = "points_modes"
        elif new and old:
            _ambiguous_warning(names, func, (a.shape, b.shape))
            layout = "modes_points"
        elif new:
            layout = "modes_points"
        else:
            raise DataError(f"{func}: {names[0]} {a.shape} and {names[1]} {b.shape} are not on the same "
                            f"points (mode shapes are (n_modes, n_points))")
    elif layout is None:
        # one 1-D set (one mode) fixes the number of points: the other set is read against it
        n = a.size if a.ndim == 1 else b.size
        two = b if a.ndim == 1 else a
        nm = names[1] if a.ndim == 1 else names[0]
        rows = mode_rows(two, nm, n_points=n, func=func) if two.ndim == 2 else two[None, :]
        ra = a[None, :] if a.ndim == 1 else rows
        rb = b[None, :] if b.ndim == 1 else rows
        if ra.shape[1] != rb.shape[1]:
            raise DataError(f"{func}: shapes on different numbers of points: {ra.shape[1]} vs {rb.shape[1]}")
        return ra.astype(complex), rb.astype(complex)
    ra = mode_rows(a, names[0], layout=layout, func=func)
    rb = mode_rows(b, names[1], layout=layout, func=func)
    if ra.shape[1] != rb.shape[1]:
        raise DataError(f"{func}: {names[0]} and {names[1]} must be on the same points: "
                        f"{ra.shape[1]} vs {rb.shape[1]} points (shapes are (n_modes, n_points))")
    return ra, rb
