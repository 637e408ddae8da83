"""One entry point to the modal parameter estimators: :func:`estimate_modes`.

``ematk fit``, ``ematk report`` (test report and the model-updating report)
all choose an estimator by name; this is the one place that maps the name to
the function, so a new estimator is added once.

Estimators (:data:`ESTIMATORS`):

* ``"circle"``: :func:`~ematk.modal.circle_fit` (SDOF circle per resonance);
* ``"rfp"``: :func:`~ematk.modal.rfp` (single-FRF rational fraction polynomial);
* ``"grfp"``: :func:`~ematk.modal.global_rfp` (common poles over every FRF);
* ``"polymax"``: :func:`~ematk.modal.polymax` (pLSCF + stabilisation + LSFD;
  its stabilisation diagram travels with the table as ``table.diagram``);
* ``"peak"``: :func:`~ematk.modal.peak_picking` (half-power, no fit).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..errors import FitError

__all__ = ["ESTIMATORS", "estimate_modes"]

#: Estimator names accepted by :func:`estimate_modes`.
ESTIMATORS = ("circle", "rfp", "grfp", "polymax", "peak")


def estimate_modes(
    frf: Any,
    method: str = "grfp",
    band: Sequence[float] | None = None,
    n_modes: int | None = None,
    *,
    damping: str = "hysteretic",
    n_extra: int = 2,
    refine: bool = True,
):
    """Run one estimator on an FRF and return its :class:`~ematk.modal.ModalTable`.

    Parameters
    ----------
    frf : ematk.FRF
        Measured FRFs ``(n_f, n_out, n_in)``.
    method : str
        One of :data:`ESTIMATORS`.
    band : (float, float), optional
        Fitted band [Hz] (default all lines).
    n_modes : int, optional
        Number of modes (default: the estimator's own detection).
    damping : {"hysteretic", "viscous"}
        Damping model of the table's loss factors.
    n_extra : int
        Extra computational poles of rfp/grfp [-].
    refine : bool
        polymax/rfp/grfp: the maximum-likelihood pole update and mode
        selection; circle: ``n_pass=3`` (``False``: one pass); peak: no effect.

    Returns
    -------
    ematk.modal.ModalTable

    Raises
    ------
    FitError
        An unknown method, or ``rfp`` on more than one FRF.
    """
    if method == "rfp":
        from .rational import rfp

        if frf.n_out * frf.n_in != 1:
            raise FitError("rfp fits one FRF: give --response and --reference, or use --method grfp")
        return rfp(frf, band, n_modes, n_extra=n_extra, damping=damping, refine=refine)
    if method == "grfp":
        from .rational import global_rfp

        return global_rfp(frf, band, n_modes, n_extra=n_extra, damping=damping, refine=refine)
    if method == "circle":
        from .circle import circle_fit

        return circle_fit(frf, band, n_modes, damping=damping, **({} if refine else {"n_pass": 1}))
    if method == "peak":
        from .peaks import peak_picking

        return peak_picking(frf, band, n_modes, damping=damping)
    if method == "polymax":
        from .lscf import polymax

        return polymax(frf, band, n_modes=n_modes, damping=damping, refine=refine)
    raise FitError(f"unknown modal method {method!r}; choose from {', '.join(ESTIMATORS)}")
