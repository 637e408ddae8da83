"""Coupled flexural-longitudinal beam on (inclined) viscoelastic point supports.

The model of Noll, Dreyer & Singh, "Complex eigensolutions of coupled flexural
and longitudinal modes in a beam with inclined elastic supports with
non-proportional damping" (``../shared/paper/seed-paper.txt``).

Modules
-------
``system``  model definition: :class:`Beam`, :class:`Support`, :class:`BeamSystem`,
            :func:`paper_setup`, :func:`ideal_setup` (sign conventions of Eqs. 5-6).
``exact``   exact solution (a package, one job per file): :func:`exact_modes`,
            :func:`exact_frf`, :func:`exact_driving_point_array`, :func:`modal_frf`,
            :func:`modal_expansion_frf_array` (old name ``modal_frf_array``).
``energy``  strain energies (Eqs. 47-48), ``eta / gamma``, ``delta_r`` (Eqs. 49-51),
            self-adjointness (Section 3.2), bilinear orthogonality.
``fe``      finite-element model (Eqs. 38-41); ``rigid`` Section 5; ``sweep`` mode tracking
            (:class:`ModeSweep`, old name ``SweepResult``).
``modes_api`` the :class:`Modes` interface of exact, FE and rigid-bar results (``lambda2``,
            ``f_hz``, ``eta``, ``n_modes``, ``shapes(x)`` -> :class:`ModeShapes` ``(u, w, slope)``,
            ``(n_modes, n_x)`` each) and the count vocabulary ``n_modes=`` / ``n_elements=``
            (``n=`` kept as an alias).
``theory``  :class:`BeamTheory` (Euler / Timoshenko / shear-only / rotary-only), closed-form
            pinned-pinned frequencies; ``timoshenko_fe`` the IIE Timoshenko element.
``laws``    support laws ``k*(omega)`` (hysteretic, viscous, fractional, Maxwell, bands),
            :class:`LawSupport` (frequency-dependent supports), :class:`MatrixSupport` (general 3x3).
``dsm``     the exact dynamic stiffness method: the exact model for Timoshenko theory, law and
            general supports (``exact_*`` route there; Euler with constant supports keeps ``exact``).
``_harmonic`` input checks, window, directions and labels shared by the exact and FE FRFs.

Conventions
-----------
* SI units; time dependence ``e^{+i omega t}``; support damping ``K (1 + i gamma)``.
* ``q = [u, w, dw/dx]``; every support matrix is stored in one global frame
  in which the support applies ``-K q`` to the beam (FE convention).  At
  ``x = 0`` this is the paper's ``k_I`` (Eq. 5); at ``x = L`` the paper's
  ``k_II`` acts on ``[u, w, -dw/dx]`` (Eq. 6), so ``K = D k_II D`` with
  ``D = diag(1, 1, -1)`` (:meth:`Support.from_paper`).
* ``k_t = kbar EI / L^3``, ``k_l = R k_t``; :func:`paper_setup` is the opposing
  pair of Eq. 34 (coupling ``+(R-1) k_t/2`` at the first support, ``-(R-1) k_t/2``
  at the second, general angle by Eqs. 31-33).
* Eigenvalues ``lambda_r^2 = omega_r^2 (1 + i eta_r)``; ``f_hz = omega_r / 2 pi``.
* Eigenfunctions normalised by Eq. 23 with the plain transpose
  (``int mu (W^2 + U^2) dx = 1``), sign fixed by the largest sample having a
  positive real part.
* FRF labels: node ids 1..n over the distinct positions (responses first),
  ``"Z"`` for ``w``, ``"X"`` for ``u``, ``"RY-"`` for the slope ``dw/dx``
  (``= -theta_y`` with w along Z in a right-handed frame); ``metadata["nodes"]``.

Misprints confirmed by this implementation
------------------------------------------
* Table 1 rows 3 and 6: ``EI beta_w^3`` must be ``EI beta_w^2`` (moment
  conditions).  The corrected 6x6 (:func:`paper_frequency_matrix`) has
  ``sigma_min / sigma_max ~ 1e-17`` at the computed eigenvalues; as printed it
  is not singular there (tests/beam/test_exact.py).
* Eq. 30's ``EI / (2 L^3)``: Table 2 needs ``k_t = kbar EI / L^3``.
* Eq. 44 / Table A1: the force ratio of the angled roller must be
  ``tan(theta)``; with it the roller eigenvalues depend on theta (30 deg:
  0, 70.6, 338.0, 624.9 Hz...; 90 deg tends to pinned-pinned flexure plus a free axial rod).
* The imperial constants (E = 30e6 psi, L = 36 in) reproduce the printed
  digits; the printed E = 207 GPa, L = 0.914 m are 0.08-0.15 % high.

Numbers measured (``Beam.paper()``; deviation from the printed value)
--------------------------------------------------------------------
Table 2 (R = 7.2, gamma = 0.1, 45 deg, kbar = 34), exact model:
62.09 (+0.09), 70.70 (-0.30), 194.03 (+0.03), 294.07 (+0.07), 512.48 (-0.52),
900.84 (-0.16), 1452.53 (-0.47), 2152.51 (-0.49), 2812.01 (+0.01), 2997.16
(+0.16) Hz; eta = 0.0237, 0.0991, 0.0679, 0.0658, 0.0286, 0.0080, 0.0029,
0.0013, 0.0004, 0.0007 (all within 0.0042 of the printed two digits).  With
``Beam.paper(printed=True)`` the frequencies are up to 3.9 Hz high (mode 10).
Table 3: free-free flexure 160.29, 441.84, 866.19 (867 printed), 1431.86,
2138.95, 2987.46 (2988); free-free rod 2806.85, 5613.70; pinned-pinned 70.71,
282.84, 636.38, 1131.35, 1767.73, 2545.53, 3464.75; angled roller 0, 70.66,
306.84, 632.57, 1154.21, 1723.78, 2551.35, 2644.42, 3568.35 Hz (all within
0.81 Hz).  Table 4 (``|.|^2`` energies): 0.999, 0.999, 0.987, 0.994, 0.921,
0.980 (0.97 printed), 0.175, 0.907 (0.90 printed), max deviation 0.010.
Non-proportionality over kbar = 1e-3..1e5 (R = 7.2, gamma = 0.1, modes sorted
by frequency, not tracked): peaks 0.02-0.16 with the Eq. 23 phase, 0.09-0.87
with ``W_r(0)`` real -- the paper's 0.18-0.45 lies between; its convention is
unknown.

Speed (2-core machine, one BLAS thread, quiet): first 10 modes of Table 2 with
both independent counts 6.4 ms (the 18-element FE eigen-solve: 3.0 ms, without
any count); direct accelerance at 3500 lines 10.5 ms (one batched
``np.linalg.solve``); a warm-started :func:`refine_modes` 2.2 ms.
"""

from __future__ import annotations

from .energy import (
    nonproportionality,
    normalized_loss_factor,
    orthogonality,
    self_adjointness,
    strain_energies,
    strain_energy_ratios,
)
from .exact import (
    BeamModes,
    exact_driving_point_array,
    exact_frf,
    exact_frf_array,
    exact_loaded_frf_array,
    exact_modes,
    frequency_matrix,
    modal_expansion_frf_array,
    modal_frf,
    modal_frf_array,
    paper_frequency_matrix,
    refine_modes,
    wittrick_williams_count,
)
from .fe import FEModel, FEModes, fe_frf, fe_frf_array, fe_modes
from .laws import (
    BandsLaw,
    FractionalLaw,
    HystereticLaw,
    LawSupport,
    MaxwellLaw,
    SupportLaw,
    ViscousLaw,
    get_law,
    law_from_dict,
    law_setup,
    register_law,
    support_matrices,
)
from .laws.supports import MatrixSupport, general_support
from .modes_api import Modes, ModeShapes
from .rigid import RigidModes, rigid_body_modes, rigid_transition_kbar
from .sweep import ModeSweep, SweepResult, sweep_modes
from .system import Beam, BeamSystem, Support, ideal_setup, paper_setup
from .theory import (
    BeamTheory,
    euler,
    pinned_pinned_f_hz,
    pinned_pinned_omega,
    rotary_only,
    shear_only,
    timoshenko,
)
from .timoshenko_fe import timoshenko_element, timoshenko_element_matrices

__all__ = [
    "Beam",
    "BeamSystem",
    "Support",
    "ideal_setup",
    "paper_setup",
    "BeamModes",
    "exact_modes",
    "exact_frf",
    "exact_frf_array",
    "exact_driving_point_array",
    "exact_loaded_frf_array",
    "modal_frf",
    "modal_expansion_frf_array",
    "modal_frf_array",
    "frequency_matrix",
    "paper_frequency_matrix",
    "wittrick_williams_count",
    "refine_modes",
    "strain_energies",
    "strain_energy_ratios",
    "normalized_loss_factor",
    "nonproportionality",
    "self_adjointness",
    "orthogonality",
    "Modes",
    "ModeShapes",
    "FEModel",
    "FEModes",
    "fe_frf",
    "fe_frf_array",
    "fe_modes",
    "RigidModes",
    "rigid_body_modes",
    "rigid_transition_kbar",
    "ModeSweep",
    "SweepResult",
    "sweep_modes",
    "BeamTheory",
    "euler",
    "timoshenko",
    "shear_only",
    "rotary_only",
    "pinned_pinned_f_hz",
    "pinned_pinned_omega",
    "SupportLaw",
    "HystereticLaw",
    "ViscousLaw",
    "FractionalLaw",
    "MaxwellLaw",
    "BandsLaw",
    "LawSupport",
    "MatrixSupport",
    "general_support",
    "law_setup",
    "support_matrices",
    "get_law",
    "register_law",
    "law_from_dict",
    "timoshenko_element",
    "timoshenko_element_matrices",
]
