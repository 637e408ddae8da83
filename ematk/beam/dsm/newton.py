"""Newton's method on ``det D(sh)`` of the nodal dynamic stiffness model, and pole-free extra nodes.

Shared by :mod:`ematk.beam.dsm.modes` (counted and FE-seeded roots) and :mod:`ematk.beam.dsm.lawroots`
(law roots).  ``sh = rho A lambda^2 L^4 / EI``; the supports are evaluated at ``omega = sqrt(lambda^2)``
(principal root).
"""

from __future__ import annotations

import numpy as np

from ..system import BeamSystem
from .nodal import NodalModel

_NEWTON_MAX = 40
_NEWTON_TOL = 1e-13
_FD_STEP = 1e-6


def _omega_of_sh(system: BeamSystem, sh: np.ndarray) -> np.ndarray:
    beam = system.beam
    lam2 = np.asarray(sh, complex) * beam.EI / (beam.mu * beam.L**4)
    return np.sqrt(lam2)  # principal: Re >= 0


def _D_of_sh(model: NodalModel, sh: np.ndarray) -> np.ndarray:
    """Bordered scaled nodal matrix at ``sh`` (as :func:`~ematk.beam.dsm.nodal.assemble`).

    Members and constant supports by the compiled kernel
    (:func:`ematk.beam.dsm.eigkernels.assemble_lines`), frequency-dependent supports added here at
    ``omega = sqrt(lambda^2)``.
    """
    from .eigkernels import assemble_lines
    from .nodal import _scaled_matrix

    sh = np.asarray(sh, complex).ravel()
    D = assemble_lines(sh, model.ell, model.f_seg, model.rho_seg, float(model.alpha),
                       np.ascontiguousarray(model.K_const), np.ascontiguousarray(model.C_rows, float))
    if model.varying:
        omega = _omega_of_sh(model.system, sh)
        for j, s in model.varying:
            Ks = np.asarray(s.matrix(omega), complex).reshape(sh.size, 3, 3)
            D[:, 3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += _scaled_matrix(model.system, Ks)
    return D


def _dD_dsh(model: NodalModel, sh: np.ndarray) -> np.ndarray:
    h = _FD_STEP * np.maximum(np.abs(sh), 1e-3)
    D2 = _D_of_sh(model, np.concatenate([sh + h, sh - h]))
    n = sh.size
    return (D2[:n] - D2[n:]) / (2 * h)[:, None, None]


def _dD_dsh_forward(model: NodalModel, sh: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Forward difference from ``D(sh)`` (one assembly; Newton's rate only, the residual stays exact)."""
    h = _FD_STEP * np.maximum(np.abs(sh), 1e-3)
    return (_D_of_sh(model, sh + h) - D) / h[:, None, None]


def _D_and_dD(model: NodalModel, sh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``D(sh)`` and its forward difference in one assembly call (the per-call cost dominates for few roots)."""
    h = _FD_STEP * np.maximum(np.abs(sh), 1e-3)
    n = sh.size
    D2 = _D_of_sh(model, np.concatenate([sh, sh + h]))
    return D2[:n], (D2[n:] - D2[:n]) / h[:, None, None]


def _trace(model: NodalModel, D: np.ndarray, dD: np.ndarray, far: np.ndarray | None = None) -> np.ndarray | None:
    """``tr(D^-1 dD)`` per line.

    Lines ``far`` from a root: block elimination in compiled code
    (:func:`ematk.beam.dsm.eigkernels.trace_lines`, no pivoting between nodes); the others, and
    lines where an intermediate pivot was poor, by the pivoted dense solve.  Near a root the
    unpivoted elimination loses the small last pivot to cancellation (measured: the trace 1e4
    instead of 1e10 at a converged root), so Newton's last steps use the dense solve.  None when
    ``D`` itself is exactly singular.
    """
    from .eigkernels import trace_lines

    t = np.full(D.shape[0], np.nan, complex)
    if far is not None and far.any():
        fr = model._cache.get("trace_frames")
        if fr is None:
            T = np.stack([np.eye(3) if q is None else np.asarray(q[0], float) for q in model.Q]).astype(complex)
            rd = np.array([3 if q is None else 3 - q[1] for q in model.Q], np.int64)
            fr = model._cache["trace_frames"] = (np.ascontiguousarray(T), rd)
        t[far] = trace_lines(np.ascontiguousarray(D[far]), np.ascontiguousarray(dD[far]), fr[0], fr[1])
    bad = ~np.isfinite(t)
    if bad.any():
        try:
            t[bad] = np.trace(np.linalg.solve(D[bad], dD[bad]), axis1=1, axis2=2)
        except np.linalg.LinAlgError:
            return None
    return t


def newton_roots(model: NodalModel, sh0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polish ``sh`` roots of ``det D`` by Newton's method, all roots at once.

    Returns
    -------
    sh : ndarray, complex
    converged : ndarray of bool
    """
    sh = np.asarray(sh0, complex).copy()
    conv = np.zeros(sh.size, bool)
    active = np.ones(sh.size, bool)
    last = np.full(sh.size, np.inf)
    for _ in range(_NEWTON_MAX):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        D, dD = _D_and_dD(model, sh[idx])
        t = _trace(model, D, dD, far=last[idx] > 1e-4)
        if t is None:
            conv[idx] = True  # exactly singular: a root
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            step = -1.0 / t
        step = np.where(np.isfinite(step), step, 0.0)
        # damp huge steps (a seed far off): at most 10 % of |sh|
        big = np.abs(step) > 0.1 * np.abs(sh[idx])
        step = np.where(big, step * 0.1 * np.abs(sh[idx]) / np.maximum(np.abs(step), 1e-300), step)
        sh[idx] += step
        rel = np.abs(step) / np.abs(sh[idx])
        # done: below the tolerance, or at the rounding floor (tiny and no longer decreasing quadratically)
        # or converging quadratically (the step shrank 1000x) with a step so small that the next one,
        # ~ rel^2, and the forward difference's error, ~ 1e-6 rel, are both below the tolerance
        done = ((rel <= _NEWTON_TOL) | ((rel <= 1e-10) & (rel >= 0.25 * last[idx]))
                | ((rel <= 3e-8) & (rel <= 1e-3 * last[idx])))
        last[idx] = rel
        conv[idx[done]] = True
        active[idx[done]] = False
    # stagnation at the rounding level of the finite-difference Newton step
    conv |= last <= 1e-10
    return sh, conv


def newton_roots_fast(model: NodalModel, sh0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`newton_roots` in one compiled call (:func:`ematk.beam.dsm.rootkernels.newton_block_roots`).

    The same iteration and stopping rules per root, the trace by block elimination throughout;
    roots that meet a poor intermediate pivot or do not converge, and models with
    frequency-dependent supports, go to :func:`newton_roots` from their start (the pivoted dense
    solve near the root).
    """
    from .rootkernels import newton_block_roots

    sh0 = np.asarray(sh0, complex).ravel()
    if model.varying or sh0.size == 0:
        return newton_roots(model, sh0)
    fr = model._cache.get("ldl_frames")
    if fr is None:
        T = np.stack([np.eye(3) if q is None else np.asarray(q[0], float) for q in model.Q])
        rd = np.array([3 if q is None else 3 - q[1] for q in model.Q], np.int64)
        fr = model._cache["ldl_frames"] = (np.ascontiguousarray(T), rd)
    sh, conv, poor = newton_block_roots(sh0, model.ell, model.f_seg, model.rho_seg, float(model.alpha),
                                        np.ascontiguousarray(model.K_const), fr[0], fr[1], _NEWTON_TOL)
    redo = poor | ~conv  # also the unconverged: the unpivoted trace can stall an ill-conditioned root
    if redo.any():  # (a near-rigid mode on soft supports) above the tolerance, the dense solve does not
        sh[redo], conv[redo] = newton_roots(model, sh0[redo])
    return sh, conv


def _pole_free_nodes(system: BeamSystem, omega_lim: float) -> np.ndarray:
    """Extra nodes [m] so that no member has a clamped-clamped natural frequency below ``2 omega_lim``.

    The member dynamic stiffness has poles there; without them ``det D`` is analytic in the
    search range (Newton is well behaved, and a mode cannot hide behind a member pole).  Bending:
    ``(4.73 / l)^2 sqrt(EI / rho A)`` (the Euler value; shear and rotary inertia lower it, hence
    the factor 2), axial ``pi c / l``.
    """
    beam = system.beam
    w = 2.0 * max(omega_lim, 1.0)
    l_b = 4.73 * (beam.EI / beam.mu) ** 0.25 / np.sqrt(w)
    l_a = np.pi * np.sqrt(beam.E / beam.rho) / w
    l_max = 0.9 * min(l_b, l_a)
    xs = np.unique(np.concatenate([[0.0, beam.L], [s.x for s in system.supports]]))
    extra = []
    for a, c in zip(xs[:-1], xs[1:]):
        k = int(np.ceil((c - a) / l_max))
        if k > 1:
            # slightly uneven (no symmetric sub-structure resonances at common frequencies)
            t = np.linspace(0.0, 1.0, k + 1)[1:-1]
            t = t + 0.013 * np.sin(7.0 * t) / k
            extra.extend(a + (c - a) * t)
    return np.array(extra)
