"""Modal parameter estimation from FRFs.

Every estimator is a pure function ``method(frf, band=None, n_modes=None, ...)
-> ModalTable`` on an :class:`ematk.FRF` of any kind (converted exactly to
the form the method assumes), on grids that may start above 0 Hz and be
non-uniform:

* :func:`peak_picking` (half-power bandwidth) and :func:`cmif`;
* :func:`circle_fit` (Kennedy-Pancu / Ewins; hysteretic receptance circle
  or viscous mobility circle);
* :func:`rfp` (single-FRF rational fraction polynomial, Forsythe
  polynomials) and :func:`global_rfp` (common poles of many FRFs), both
  followed by a maximum-likelihood pole update (``refine=True``);
* :func:`polymax` with :func:`stabilization` / :func:`select_poles`, and
  :func:`lsfd` (mode shapes with residuals);
* :func:`cramer_rao`: Cramér-Rao lower bound of f / eta / zeta of known
  modes for FRFs with white complex Gaussian noise (how accurate any
  estimator can be; :func:`noise_std_from_level` for the noise of
  :func:`synthetic_frf`).

Results are :class:`ModalTable` objects (conventions in
:mod:`ematk.modal.poles`: ``lambda^2 = omega_r^2 (1 + i eta_r)``, time
dependence ``e^{+i omega t}``, physical omega-plane poles ``Im > 0``), with
MAC / MPC / MPD (:mod:`ematk.modal.mac`) and FRF synthesis.  Synthetic test
data with known modes: :func:`make_modes`, :func:`synthetic_frf`,
:func:`frf_from_matrices`, :func:`modes_from_matrices`.  Modes of two sets
(test/model, two estimators, sweep steps) are paired by :func:`pair_modes`.  Tables identified
from exponentially windowed FRFs are corrected by :func:`correct_table`
(``tau`` from :func:`window_tau_from_metadata`).
"""

from __future__ import annotations

from .circle import circle_fit, fit_circle
from .mac import auto_mac, mac, mpc, mpd
from .peaks import cmif, detect_modes, find_peaks, noise_level, peak_picking
from .poles import (
    f_eta_from_lambda2,
    fn_from_lambda2,
    fn_zeta_from_omega_pole,
    hysteretic_to_viscous,
    lambda2_from_f_eta,
    lambda2_from_omega_pole,
    omega_pole_from_fn_zeta,
    omega_pole_from_lambda2,
    viscous_to_hysteretic,
    zeta_from_lambda2,
)
from .rational import fit_residues, forsythe, global_rfp, rfp, rfp_poles
from .synth import (
    add_noise,
    frf_from_matrices,
    make_modes,
    modal_frf_array,
    modal_receptance,
    modes_from_matrices,
    synthetic_frf,
)
from .table import ModalTable, shapes_from_residues, synthesis_error

__all__ = [
    "ModalTable",
    "shapes_from_residues",
    "synthesis_error",
    "mac",
    "auto_mac",
    "mpc",
    "mpd",
    "f_eta_from_lambda2",
    "lambda2_from_f_eta",
    "viscous_to_hysteretic",
    "hysteretic_to_viscous",
    "omega_pole_from_fn_zeta",
    "fn_zeta_from_omega_pole",
    "lambda2_from_omega_pole",
    "omega_pole_from_lambda2",
    "zeta_from_lambda2",
    "fn_from_lambda2",
    "modal_receptance",
    "modal_frf_array",
    "make_modes",
    "synthetic_frf",
    "add_noise",
    "frf_from_matrices",
    "modes_from_matrices",
    "cmif",
    "find_peaks",
    "detect_modes",
    "noise_level",
    "peak_picking",
    "circle_fit",
    "fit_circle",
    "rfp",
    "global_rfp",
    "rfp_poles",
    "fit_residues",
    "forsythe",
    # PolyMAX / LSFD (modal-2)
    "polymax",
    "polymax_poles",
    "stabilization",
    "select_poles",
    "StabilizationDiagram",
    "PoleSelection",
    "lsfd",
    "lsfd_arrays",
    # Cramér-Rao bound
    "cramer_rao",
    "CRBResult",
    "noise_std_from_level",
    # exponential-window correction
    "correct_table",
    "window_tau_from_metadata",
    # automatic mode selection and the random test systems it is proven on
    "select_modes",
    "pair_flags",
    "SNR_MIN",
    "random_system",
    "RandomSystem",
    "modal_snr",
    "match_modes",
    "linear_uncertainty",
    # the one mode pairing
    "pair_modes",
    "ModePairs",
]

# PolyMAX, stabilisation and LSFD live in their own modules (imported last:
# they build on the table and synthesis modules above).
from .crb import CRBResult, cramer_rao, noise_std_from_level  # noqa: E402
from .lscf import (  # noqa: E402
    PoleSelection,
    StabilizationDiagram,
    polymax,
    polymax_poles,
    select_poles,
    stabilization,
)
from .lsfd import lsfd, lsfd_arrays  # noqa: E402
from .pairing import ModePairs, pair_modes  # noqa: E402
from .random_systems import RandomSystem, match_modes, modal_snr, random_system  # noqa: E402
from .selection import SNR_MIN, linear_uncertainty, pair_flags, select_modes  # noqa: E402
from .window import correct_table, window_tau_from_metadata  # noqa: E402
