"""Counted :class:`~ematk.beam.dsm.modes.DSMModes` of constant non-symmetric supports (argument principle).

:func:`ematk.beam.dsm.general.argument_modes` gives the roots and their count; this module adds the
left and right null vectors and their biorthogonal normalisation (:func:`ematk.beam.dsm.modes._finish`).
``exact_modes`` (:func:`ematk.beam.dsm.modes.dsm_modes`) takes this path for constant non-symmetric
supports with at most :data:`MAX_ROOTS` modes in the band, and keeps the FE-count path beyond (the
contour's cost grows with the band) or when this count does not verify the roots.
"""

from __future__ import annotations

import numpy as np

from ..system import BeamSystem
from .general import argument_modes
from .modes import DSMModes, _finish

#: Largest band (modes) for which dsm_modes counts constant non-symmetric supports this way.
MAX_ROOTS = 24


def _select(lam2: np.ndarray, sh: np.ndarray, n0: int, n_modes: int | None, f_max: float | None):
    keep = np.ones(lam2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi) <= f_max
    if n_modes is not None:
        keep &= np.arange(lam2.size) < max(int(n_modes) - n0, 0)
    return lam2[keep], sh[keep]


def general_modes(system: BeamSystem, n_modes: int | None, f_max: float | None,
                  max_roots: int | None = None) -> DSMModes | None:
    """:class:`~ematk.beam.dsm.modes.DSMModes` of constant non-symmetric supports (:func:`argument_modes`).

    ``counts`` as the law path's: ``"argument_count", "winding", "n_evals", "sh_edge_hz", "f_min_hz",
    "eta_max", "n_in_region"`` (``"added_by_search"`` when the deflated search ran), ``"reason"``.
    """
    r = argument_modes(system, n_modes, f_max, max_roots=max_roots)
    if r is None:
        return None
    n0 = r.n_rigid
    lam2, sh = _select(r.lambda2[n0:], r.sh, n0, n_modes, f_max)
    counts = {"found": None, "n_rigid": n0, "fe_counts": None, **r.counts}
    return _finish(system, r.model, n0, lam2, sh, r.complete, counts)
