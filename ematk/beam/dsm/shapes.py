"""Mode shapes of many dsm modes at once (one condensation call for all modes).

:meth:`ematk.beam.dsm.modes.DSMModes.shapes` recovers the interior points mode by mode; in a sweep
that loop was 85 % of the time (30 kbar values, 9 modes, 41 points: 8.9 s of 10.6 s).  Here the
modes are the "lines" of one condensation (each mode at its own ``omega_r``), the arithmetic of
:func:`~ematk.beam.dsm.nodal.interior_responses` vectorised over modes and points (one batched
3x3 solve).
"""

from __future__ import annotations

import numpy as np

from ..modes_api import ModeShapes
from .newton import _omega_of_sh
from .nodal import NodalModel, member_blocks, sh_of


def _interior(model: NodalModel, omega: np.ndarray, V: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:func:`~ematk.beam.dsm.nodal.interior_responses` for one vector per line, vectorised over the
    points (one batched 3x3 solve instead of a loop): scaled ``q`` (n_lines, n_points, 3)."""
    L = model.system.beam.L
    xh = x / L
    seg = np.clip(np.searchsorted(model.xh, xh, side="right") - 1, 0, model.ell.size - 1)
    l1 = xh - model.xh[seg]
    l2 = model.xh[seg + 1] - xh
    Me = member_blocks(model, sh_of(model.system, omega), np.concatenate([l1, l2]))  # (6, 6, 2 np, n)
    npt = xh.size
    A, B = Me[:, :, :npt], Me[:, :, npt:]
    S = np.moveaxis(A[3:, 3:] + B[:3, :3], (0, 1), (-2, -1))  # (np, n, 3, 3)
    ja = 3 * seg[:, None] + np.arange(3)[None, :]
    qa = V[:, ja]  # (n, np, 3)
    qb = V[:, ja + 3]
    r = np.einsum("ijpn,npj->pni", A[3:, :3], qa) + np.einsum("ijpn,npj->pni", B[:3, 3:], qb)
    q = -np.linalg.solve(S, r[..., None])[..., 0]  # (np, n, 3)
    return np.moveaxis(q, 0, 1)


def nodal_shapes(model: NodalModel, sh: np.ndarray, V: np.ndarray, x) -> ModeShapes:
    """Shapes ``(u, w, psi)`` (n_modes, n_x) [physical] at ``x`` [m] of scaled nodal vectors ``V``.

    Parameters
    ----------
    model : NodalModel
    sh : ndarray, complex (n_modes,)
        Roots ``sh_r`` (the member matrices of the condensation are evaluated there).
    V : ndarray (n_modes, >= n_dof)
        Scaled nodal vectors (``DSMModes._right`` / ``_left`` rows).
    x : array_like
        Positions [m] inside ``[0, L]``.
    """
    system = model.system
    L = system.beam.L
    x = np.atleast_1d(np.asarray(x, float))
    V = np.asarray(V)[:, : model.n_dof]
    n = V.shape[0]
    out = np.zeros((3, n, x.size), complex)
    dist = np.min(np.abs(model.xh[None, :] - x[:, None] / L), axis=1)
    at = dist <= 1e-12
    if at.any():
        nodes = np.array([model.node(xi) for xi in x[at]])
        out[:, :, at] = np.moveaxis(V[:, 3 * nodes[None, :] + np.arange(3)[:, None]], 0, 1)
    if (~at).any() and n:
        om = _omega_of_sh(system, np.asarray(sh, complex))
        q = _interior(model, om, V, x[~at])  # (n, np, 3)
        out[:, :, ~at] = np.moveaxis(q, 2, 0)
    out *= model.scale_q[:, None, None]
    return ModeShapes(out[0], out[1], out[2])


def batched_shapes(modes, x, side: str = "right") -> ModeShapes:
    """:meth:`DSMModes.shapes <ematk.beam.dsm.modes.DSMModes.shapes>` of every mode, batched (same values)."""
    V = modes._right if side == "right" else modes._left
    return nodal_shapes(modes._model, modes._sh, V, x)
