"""Counted :class:`~ematk.beam.dsm.modes.DSMModes` of constant non-symmetric supports (argument principle).

:func:`ematk.beam.dsm.general.argument_modes` gives the roots and their count; the left and right
null vectors and their biorthogonal normalisation are :func:`ematk.beam.dsm.modes._finish`'s.
:func:`ematk.beam.dsm.modes.dsm_modes` (``exact_modes``) takes this path for constant non-symmetric
supports with at most :data:`~ematk.beam.dsm.general.MAX_ROOTS` modes in the band, and keeps the
FE-count path beyond (the contour's cost grows with the band) or when the count does not verify.
"""

from __future__ import annotations

from ..system import BeamSystem
from .general import selected_roots
from .modes import DSMModes, _finish


def general_modes(system: BeamSystem, n_modes: int | None, f_max: float | None,
                  max_roots: int | None = None) -> DSMModes | None:
    """:class:`~ematk.beam.dsm.modes.DSMModes` of constant supports of any symmetry, counted by the
    argument principle (:func:`~ematk.beam.dsm.general.argument_modes`); None when the band holds
    more than ``max_roots`` modes.

    ``counts`` as the law path's: ``"argument_count", "winding", "n_evals", "sh_edge_hz", "f_min_hz",
    "eta_max", "n_in_region"`` (``"added_by_search"`` when the deflated search ran), ``"reason"``.
    """
    out = selected_roots(system, n_modes, f_max, max_roots)
    if out is None:
        return None
    return _finish(system, *out)
