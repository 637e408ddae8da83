"""Model updating: identify physical model parameters from measured FRFs.

:func:`update` fits the parameters of a model (an :class:`lmfit.Parameters`
set with bounds, ``vary`` flags and expressions) to one or several measured
:class:`ematk.FRF` objects.  The default model, :class:`PaperBeamBuilder`,
is the paper's beam on two opposing inclined viscoelastic supports (Noll,
Dreyer & Singh, Eq. 34 sense) with the exact direct solution of
:mod:`ematk.beam`; its parameters are the support stiffness
``kbar = k_t L^3 / (E I)``, the stiffness ratio ``R = k_l / k_t`` and the
loss factor ``gamma`` (optionally the inclination ``theta``, a separate loss
factor ``gamma2`` of the second support, the support positions ``x1``,
``x2`` and the beam's ``E`` and ``rho``).

Stages (no hand-tuned start values are needed):

1. *Start values* from the test's resonance peaks and the rigid-body
   formulas of the paper's Section 5, generalised to supports at any
   position (:func:`rigid_body_start`).
2. *Global stage* on a cheap objective (log-magnitude residual on a
   decimated, log-spaced set of ``n_lines_global`` lines): ``n_starts``
   scrambled-Sobol candidates plus the data-driven start, then local
   least squares from the ``n_local`` best candidates and from the start
   (``"multistart"``), or
   :func:`scipy.optimize.differential_evolution` (``"de"``).  Both accept a
   :class:`concurrent.futures.Executor` (threads, processes, a
   ``dask.distributed`` client's executor ...); the model builder must then
   be picklable.
3. *Polish* by Levenberg-Marquardt (lmfit's ``leastsq``, reproduced by
   :mod:`ematk.update.leastsq` so that ``ematk update`` does not import
   lmfit) on the full objective, which also gives standard errors and
   correlations.

Objectives (``objective=``): ``"complex"`` (real and imaginary parts of the
relative complex difference stacked explicitly), ``"logmag"`` (log-magnitude
difference), ``"modal"`` (relative frequency and loss-factor errors and
``1 - MAC`` against a modal table), or a sequence of them.  Coherence
weighting, user weights and a frequency band apply to the FRF terms.

Modules (one job each)
----------------------
``builder``      :class:`ModelBuilder` protocol, :class:`PaperBeamBuilder`, window and
                 accelerometer-mass provenance (:func:`window_and_mass`), Fig. 4 geometry.
``objectives``   residuals, weights, kind conversion, :class:`~objectives.ParameterSpace`,
                 the picklable :class:`~objectives.Problem` and its cost jobs.
``start``        peak picking and the rigid-body start values (Section 5).
``stages``       global stage (multi-start / DE) and the polish.
``parameters``   :class:`Parameters`: lmfit.Parameters' interface without lmfit (either kind is accepted).
``leastsq``      lmfit's bounded Levenberg-Marquardt (``leastsq``) step for step, without lmfit.
``sobol``        scipy's scrambled Sobol' points without scipy.stats.
``diagnostics``  FRAC, residual per band, sensitivity SVD, identifiability and poor-fit warnings.
``noise``        the noise floor of a measured FRF (H1 variance from coherence and averages, fallbacks).
``adequacy``     chi-square against the floor per band, band-split consistency, runaway: ``adequate``.
``result``       :class:`UpdateResult` (report text, HDF5 form) and :class:`ParameterSweep`.
``fit``          the entry points :func:`update` and :func:`sweep`.

Notes
-----
Transverse (``w``-``w``) FRFs of the opposing pair are invariant under
``(kbar, R, theta) -> (kbar R, 1/R, 90 deg - theta)``: the support matrices
are the same up to the sign of the coupling term, i.e. the mirror
``w -> -w``.  At the paper's 45 deg, ``R`` and ``1/R`` therefore cannot be
told apart from ``w``-``w`` data, and the default bounds keep ``R >= 1``.
"""

from __future__ import annotations

from .builder import _DIR_OF_DOF as _DIR_OF_DOF
from .builder import (
    FIG4_SUPPORT_INSET,
    ModelBuilder,
    PaperBeamBuilder,
    WindowAndMass,
    accelerometer_mass_from_metadata,
    check_window_tau,
    fig4_supports,
    window_and_mass,
    window_tau_from_metadata,
)
from .builder import _check_tau as _check_tau
from .builder import _dof_dir as _dof_dir
from .builder import _make_modal_table as _make_modal_table
from .diagnostics import (
    FRAC_POOR_FIT,
    UpdateWarning,
    band_residuals,
    frac,
    identifiability_warnings,
    poor_fit_warning,
    sensitivity_svd,
)
from .fit import _as_list as _as_list
from .fit import _band_mask as _band_mask
from .fit import _modal_target as _modal_target
from .fit import _prepare as _prepare
from .fit import sweep, update
from .identification import IsolatorResult, identify_supports
from .isolator import IsolatorBuilder, select_lines
from .noise import REL_VAR_FLOOR, NoiseFloor, averages_from_metadata, noise_floor
from .objectives import (
    COHERENCE_CLIP,
    CostJob,
    LocalJob,
    ParameterSpace,
    Problem,
    ScalarCost,
    ValuesCostJob,
    coherence_weights,
    complex_residual,
    convert_kind,
    logmag_residual,
    pair_modes,
    relative_scale,
)
from .objectives import _lmfit as _lmfit
from .parameters import Parameter, Parameters
from .result import ParameterSweep, SweepResult, UpdateResult
from .stages import _de as _de
from .stages import _map as _map
from .stages import _multistart as _multistart
from .stages import _progress as _progress
from .stages import global_stage, polish
from .start import apply_start, pick_peaks, rigid_body_start

# private names of the single-module ematk.update (above) stay importable from the package
__all__ = [
    "identify_supports",
    "IsolatorResult",
    "IsolatorBuilder",
    "select_lines",
    "update",
    "sweep",
    "Parameters",
    "Parameter",
    "ParameterSweep",
    "SweepResult",
    "UpdateResult",
    "UpdateWarning",
    "ModelBuilder",
    "PaperBeamBuilder",
    "WindowAndMass",
    "window_and_mass",
    "check_window_tau",
    "rigid_body_matrices",
    "rigid_body_frequencies",
    "rigid_body_start",
    "apply_start",
    "pick_peaks",
    "sensitivity_svd",
    "window_tau_from_metadata",
    "accelerometer_mass_from_metadata",
    "fig4_supports",
    "FIG4_SUPPORT_INSET",
    "FRAC_POOR_FIT",
    # objectives and diagnostics (formerly ematk._update_objectives)
    "complex_residual",
    "logmag_residual",
    "coherence_weights",
    "relative_scale",
    "convert_kind",
    "frac",
    "band_residuals",
    "pair_modes",
    "ParameterSpace",
    "Problem",
    "CostJob",
    "ValuesCostJob",
    "ScalarCost",
    "LocalJob",
    "COHERENCE_CLIP",
    "global_stage",
    "polish",
    "identifiability_warnings",
    "poor_fit_warning",
    # noise floor and model adequacy (ematk.update.noise, ematk.update.adequacy)
    "NoiseFloor",
    "noise_floor",
    "averages_from_metadata",
    "REL_VAR_FLOOR",
]


def __getattr__(name: str):
    """The rigid-bar functions now in :mod:`ematk.beam.rigid`, loaded on first use.

    (``import ematk.update`` does not import :mod:`ematk.beam`.)
    """
    if name in ("rigid_body_matrices", "rigid_body_frequencies"):
        from ..beam import rigid

        return getattr(rigid, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
