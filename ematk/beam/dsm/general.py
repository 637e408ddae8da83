"""Counted roots of non-self-adjoint dynamic stiffness models (non-symmetric 3x3 support matrices).

The Wittrick-Williams count (:mod:`ematk.beam.dsm.count`) needs a real symmetric dynamic stiffness
(an inertia of ``D``); a non-symmetric support matrix has none.  The argument principle does not
need self-adjointness: ``det D(sh)`` is analytic in ``sh = rho A lambda^2 L^4 / EI`` wherever the
members are pole-free and the support matrices analytic, so the number of its zeros inside the sector
contour of :mod:`ematk.beam.dsm.lawroots` is ``(1 / 2 pi) [arg det D]`` around it, whatever the
symmetry.

**Constant non-symmetric supports** (:func:`argument_modes`): seeds are the FE modes of the same system
(:func:`ematk.beam.fe.fe_modes`, non-symmetric eigen-solve), polished by Newton on the exact
``det D``; the roots are then counted over the band's region by the argument principle, and roots the
seeds missed are found by Newton with deflation of the known ones
(:func:`~ematk.beam.dsm.lawroots.count_and_search`).  ``complete`` is True only when the count is
resolved and equals the number of distinct roots found in the region.

**Frequency-dependent non-symmetric supports**: the same frozen-law start and homotopy as the
symmetric laws (:func:`~ematk.beam.dsm.lawroots.law_roots`), with :func:`frozen_counted` as the
frozen problem's solver (the roots of :func:`argument_modes`, their completeness by its count instead
of Wittrick-Williams), then the argument-principle count of the law problem itself.

The region is the sector ``-pi / 4 <= arg lambda^2 <= atan(eta_max)`` above a small inner arc: a
non-symmetric (circulatory) support may make a mode active (``eta < 0``); roots with ``eta < -1``,
``eta > eta_max`` or a negative real ``lambda^2`` (divergence) lie outside it and are not counted.

Left and right null vectors (plain transpose, ``u^T D = 0``) and their biorthogonal normalisation
``u_r^T (-dD/dsh) v_r = 1`` are those of :func:`ematk.beam.dsm.modes._finish`: the residue of
``D^-1`` at ``lambda_r^2`` is ``v_r u_r^T / (lambda_r^2 - omega^2)`` (exact for laws too).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..system import BeamSystem
from .lawroots import _ETA_MAX, _distinct, _min_sep, analytic_supports, count_and_search
from .newton import _pole_free_nodes, newton_roots
from .nodal import NodalModel, nodal_model, static_rigid

#: Largest band (modes) for which dsm_modes counts constant non-symmetric supports this way.
MAX_ROOTS = 24
_POLE_FREE = 1.3  # members pole-free (clamped-clamped) beyond 1.3 x the top seed: det D analytic in the region


@dataclass(frozen=True)
class CountedRoots:
    """Roots of a constant-support problem counted by the argument principle (no shapes).

    Attributes
    ----------
    model : NodalModel
    lambda2 : ndarray, complex
        ``lambda_r^2`` [rad^2/s^2], rigid-body zeros first, then the roots found (sorted by
        ``Re``, those beyond the band included: the band's selection is the caller's).
    sh : ndarray, complex
        The same non-zero roots in ``sh`` [-].
    n_rigid : int
    complete : bool
    counts : dict
        ``{"argument_count", "winding", "n_evals", "sh_edge_hz", "f_min_hz", "eta_max",
        "added_by_search", "n_in_region", "reason"}``.
    """

    model: NodalModel
    lambda2: np.ndarray
    sh: np.ndarray
    n_rigid: int
    complete: bool
    counts: dict


def _seeds(system: BeamSystem, n_elements: int, n_want: int | None, f_lim: float | None) -> np.ndarray:
    """FE eigenvalues [rad^2/s^2] of the same system (laws frozen at ``omega = 0``): Newton's seeds."""
    from ..fe import fe_modes

    if system.is_frequency_dependent:
        system = system.at(0.0)
    if n_want is None and f_lim is None:
        n_want = 10
    kw = {"n_modes": None if n_want is None else n_want + 4}
    if f_lim is not None:
        kw["f_max"] = f_lim
    return np.asarray(fe_modes(system, n_elements=n_elements, **kw).lambda2, complex)


def argument_modes(system: BeamSystem, n_modes: int | None, f_max: float | None, n_elements: int = 24,
                   eta_max: float = _ETA_MAX, max_roots: int | None = None) -> CountedRoots | None:
    """Roots of ``det D = 0`` for constant supports of any symmetry, verified by the argument principle.

    Parameters
    ----------
    system : BeamSystem
        Constant supports (frozen laws), symmetric or not; any theory.
    n_modes, f_max : int or None, float or None
        Modes wanted (rigid-body zeros included) or the band [Hz].
    n_elements : int
        FE mesh of the seeds.
    eta_max : float
        Loss-factor limit of the counted region [-].
    max_roots : int, optional
        Return None when the band holds more FE seeds than this (the contour's cost grows with the
        band: 5.8 s for 20 modes, unresolved after 91 s for 40).

    Returns
    -------
    CountedRoots, or None (``max_roots`` exceeded)
    """
    beam = system.beam
    sh_of = beam.mu * beam.L**4 / beam.EI
    f_lim = None if f_max is None else 1.1 * float(f_max)
    n_want = None if n_modes is None else int(n_modes) + 2
    if n_want is not None:  # the FE seeds resolve about n_elements / 2 modes well
        n_elements = max(int(n_elements), 2 * n_want)
    seeds = _seeds(system, n_elements, n_want, f_lim)
    if max_roots is not None:
        n_band = int(n_modes) if n_modes is not None else int(
            np.sum(np.sqrt(np.maximum(seeds.real, 0)) / (2 * np.pi) <= float(f_max)))
        if n_band > int(max_roots):
            return None
    w_top = float(np.sqrt(max(np.abs(seeds).max(), 1.0))) if seeds.size else 2 * np.pi * float(f_max or 1.0)
    model = nodal_model(system, _pole_free_nodes(system, _POLE_FREE * w_top))
    n0, _ = static_rigid(model)
    seeds = seeds[np.abs(seeds) > 1e-9 * max(np.abs(seeds).max(), 1.0)] if (n0 and seeds.size) else seeds
    seeds = seeds[seeds.real > 0]
    sh, conv = newton_roots(model, seeds * sh_of)
    n_lost = int(np.sum(~conv))
    sh = _distinct(sh[conv & np.isfinite(sh)])
    sh, count, n_in, resolved, info = count_and_search(model, sh, int(n0), n_modes, f_max, eta_max)
    reasons = []
    if not analytic_supports(system):
        reasons.append("a support matrix is not analytic (callable): the argument principle does not apply")
    if not resolved:
        reasons.append(f"argument-principle count not resolved (winding {info['winding']:.3f})")
    elif count != n_in:
        reasons.append(f"argument-principle count {count} != {n_in} roots found in the region")
    if not np.all(_min_sep(sh) > 1e-8 * np.abs(sh)):
        reasons.append("two roots coincide")
    complete = not reasons
    if complete:
        reason = (f"argument principle: {count} roots of det D with {info['f_min_hz']:g} Hz <= |lambda| / 2 pi, "
                  f"Re lambda^2 <= (2 pi {info['sh_edge_hz']:g} Hz)^2, eta in [-1, {eta_max:g}] (contour of "
                  f"{info['n_evals']} points), all found (FE seeds, {n_elements} elements"
                  + (f"; {info['added_by_search']} found by the deflated search" if info.get("added_by_search")
                     else "") + ")")
    else:
        reason = "; ".join(reasons)
    if n_lost:
        info["notes"] = f"{n_lost} FE seed(s) did not converge"
    counts = {"argument_count": int(count), "n_in_region": n_in, "reason": reason,
              **{k: v for k, v in info.items() if k != "count"}}
    lam2 = np.concatenate([np.zeros(int(n0), complex), sh / sh_of])
    return CountedRoots(model, lam2, sh, int(n0), bool(complete), counts)


def frozen_counted(system: BeamSystem, n_modes: int | None, f_max: float | None) -> CountedRoots:
    """The frozen-law problem's solver for :func:`~ematk.beam.dsm.lawroots.law_roots` (non-symmetric).

    ``lambda2``, ``n_rigid``, ``complete`` and ``counts["reason"]`` as the Wittrick-Williams counted
    solver gives them for symmetric supports; the frozen roots are complete by the argument
    principle (:func:`argument_modes`).
    """
    return argument_modes(system, n_modes, f_max)



def selected_roots(system: BeamSystem, n_modes: int | None, f_max: float | None, max_roots: int | None = None):
    """:func:`argument_modes` and the band's selection: ``(model, n_rigid, lambda2, sh, complete, counts)``
    (the arguments of :func:`ematk.beam.dsm.modes._finish`), or None (``max_roots`` exceeded)."""
    r = argument_modes(system, n_modes, f_max, max_roots=max_roots)
    if r is None:
        return None
    n0 = r.n_rigid
    lam2 = r.lambda2[n0:]
    keep = np.ones(lam2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi) <= f_max
    if n_modes is not None:
        keep &= np.arange(lam2.size) < max(int(n_modes) - n0, 0)
    counts = {"found": None, "n_rigid": n0, "fe_counts": None, **r.counts}
    return r.model, n0, lam2[keep], r.sh[keep], r.complete, counts
