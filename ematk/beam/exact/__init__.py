"""Exact (analytical) solution of the supported coupled beam (paper Section 3).

The beam is split into segments at the supports (and, for a harmonic
response, at the force points).  On each segment the axial and flexural
motions obey the rod and Euler-Bernoulli equations exactly; the six unknown
coefficients per segment (2 axial + 4 flexural) are tied together by the
continuity and jump conditions at the nodes (see :mod:`ematk.beam.system` for
the sign conventions).  With supports only at the two ends there is one
segment and the global matrix is the paper's 6x6 frequency matrix
``Theta(lambda)`` (Table 1, with its rows 3 and 6 corrected), written in a
better-conditioned basis.

Non-dimensional variables
-------------------------
Lengths are scaled by ``L`` (``xh = x / L``, ``uh = u / L``, ``wh = w / L``),
forces by ``EI / L^2`` and moments by ``EI / L``, so that force and
displacement remain work-conjugate and the scaled support matrices stay
symmetric when the physical ones are.  The eigenvalue variable is
``sh = mu lambda^2 L^4 / (EI) = (beta_w L)^4``; ``(beta_u L)^2 = sh / alpha``
with ``alpha = A L^2 / I``.

Bases
-----
``"exp"`` (default, ``|beta_w L| > 2``): on a segment of scaled length ``l``
with local coordinate ``xi``::

    uh = d1 sin(bu xi) + d2 cos(bu xi)
    wh = c1 sin(b xi) + c2 cos(b xi) + c3 exp(-b xi) + c4 exp(-b (l - xi))

(decaying exponentials instead of the sinh/cosh of Eq. 9, which lose about 8
digits by mode 10).  ``"series"`` (``|beta_w L| <= 2`` and ``lambda = 0``): the
Krylov-type power series ``phi_j = sum_k sh^k xi^(4k+j) / (4k+j)!`` and the
rod series, entire functions of ``sh``; at ``sh = 0`` they are the polynomial
rigid-body / static solutions.

Root finding and completeness
-----------------------------
1. The undamped, symmetric part of the problem (``K0 = Re (K + K^T) / 2`` for
   each support, ideal constraints unchanged) is real and self-adjoint: its
   eigenvalues below any frequency are counted exactly by the
   Wittrick-Williams algorithm (clamped-segment counts plus the number of
   negative eigenvalues of the assembled nodal dynamic stiffness).  Roots are
   isolated by vectorised bisection on this count (to 1 % brackets in
   ``beta L``); multiple roots are kept with their multiplicity.  Rigid-body
   zeros are the null space of the static nodal stiffness (eigenvalues below
   ``20 eps`` times the largest).
2. Fast path: seeds from the sign changes of the real undamped ``det Theta``
   on a grid in ``beta L``, accepted only when the Wittrick-Williams counts at
   the ends of the grid equal the number of sign changes (then each bracket
   holds exactly one root; otherwise the count bisection of 1. gives the
   brackets), then Newton's method on ``det Theta`` of the full (damped)
   problem (``d log det / d sh = tr(Theta^-1 Theta')``, analytic ``Theta'``),
   all roots together, each step deflated by the others (Aberth-Ehrlich).  With
   heavy damping, when Newton at full damping does not converge, the damping
   is switched on in 4 steps instead.  If any track still fails, two tracks
   merge or (undamped) a root leaves its bracket, the careful path is taken: the undamped roots
   are polished by a bracketing (Illinois) iteration on the real determinant
   and continued in ``t`` from ``K(0) = K0`` to ``K(1) = K``, with more steps
   if two tracks merge.
   Clusters of undamped roots closer than 1e-4 (relative) are continued
   together: the linearisation of ``Theta`` projected on its near-null space
   gives the split roots, then Newton polishes them.
3. The damped roots are then counted independently by the argument principle
   on ``det Theta(sh)``: a disk ``|sh| < s_a`` (series basis, contains the
   rigid zeros) plus an annular sector ``s_a < |sh| < s_hi`` (exponential
   basis) in the wedge ``-0.6 < arg sh < atan(eta_bound) + 0.6``.  For
   symmetric supports with positive semi-definite ``Re K`` every eigenvalue
   satisfies ``Im / Re = psi^H Im(K) psi / psi^H Re(K_total) psi <= eta_bound``
   (the largest generalised eigenvalue of ``(Im K_s, Re K_s)`` over the
   supports), so the wedge holds them all; for non-symmetric supports the
   wedge is ``(-pi/2 + 0.25, pi/2 + 0.25)``.
   ``complete`` is True when the Wittrick-Williams count, the argument count
   and the number of roots found all agree, every Newton iteration converged
   and every counted root (returned or not) makes the row-equilibrated
   ``Theta`` singular to ``sigma_min / sigma_max < 1e-9``, a repeated root
   with as many null vectors as copies (``counts["max_residual"]``).
   The argument count is evaluated numerically: the phase of ``det Theta`` is
   sampled along the contours and refined wherever it moves by more than 0.6
   rad (or ``|det|`` by more than e^3) between neighbours.  It is a check, not
   a proof in interval arithmetic: a pair of roots hugging the contour closer
   than the refinement resolves could in principle be missed.  (The
   Wittrick-Williams count is exact, but of the undamped problem.)

Speed: ``Theta`` is linear in the end rows of the segment bases, and every
end-row entry is a constant times one of a few features per segment
(``b^p {1, sin, cos, exp}(b l)`` and the rod terms; in the series basis the
polynomials ``phi_j(l)``, ``psi_j(l)``).  The root finder, the argument count,
the null vectors and the Wittrick-Williams count therefore assemble ``Theta``,
``d Theta / d sh`` and the segment end rows of a whole batch of ``sh`` with one
matrix product of the features and constant maps (built once per layout and
support matrices; the layouts of recently solved systems are reused).  These
equal the reference assembly (:func:`_assemble`, used by the FRF path) to
round-off (``tests/beam/test_exact_perf_regression.py``).  The constant maps
are very sparse (37 nonzeros of 21 x 36 for an end-supported beam), and the
per-point work (features, sparse assembly, row equilibration, a pivoted LU for
``log det`` or ``tr(Theta^-1 dTheta)``, the nodal stiffness) runs in compiled
numba kernels (:mod:`ematk.beam.exact.fast`); the numpy functions remain their
reference (``_USE_KERNELS = False``), and the tests compare the two.

Non-self-adjoint systems (non-symmetric supports) also get the adjoint
(left) eigenfunctions, those of the supports ``K^T``, biorthonormalised so
that the modal expansion stays exact (:func:`modal_expansion_frf_array`).

Limitations: supports closer together than about 1e-3 L make the nodal
stiffness of the short segment ~1e9 times stiffer than the rest, and a mode
whose static stiffness is below ``20 eps`` of that is reported as a rigid zero.

Eigenvalues are ``lambda_r^2 = omega_r^2 (1 + i eta_r)``, ``f_r = omega_r / 2 pi``.
Eigenfunctions are normalised by Eq. 23 with the plain transpose,
``int mu (W_r^2 + U_r^2) dx = 1``; the remaining sign is fixed on 65
equispaced points: scanning from ``x = 0`` (``W`` before ``U`` at each point),
the first sample that reaches half the largest modulus has a positive real
part (independent of how the beam is split into segments).

Modules (one job each)
----------------------
``layout``          nodes, segments, scaled supports; the layout and map caches; ``lambda^2 <-> sh``.
``basis``           exponential and series segment bases, end rows, features and their maps.
``assembly``        ``Theta`` and ``dTheta/dsh`` (reference, dense-map, block and sparse paths),
                    ``log det``, ``tr(Theta^-1 dTheta)``, :func:`frequency_matrix`,
                    :func:`paper_frequency_matrix`.
``counting``        Wittrick-Williams count, static nullity, eta bound, argument principle,
                    comparison of the counts (``complete``).
``roots``           seeds, count bisection, Illinois, Newton-Aberth, continuation in the damping.
``eigenfunctions``  null vectors, evaluation, Eq. 23 normalisation, biorthonormalisation.
``modes``           :class:`BeamModes`, :func:`exact_modes`, :func:`refine_modes`.
``response``        :func:`exact_frf_array`, :func:`exact_frf`, :func:`exact_driving_point_array`,
                    :func:`exact_loaded_frf_array` (accelerometer mass loading),
                    :func:`modal_expansion_frf_array` (old name ``modal_frf_array``), :func:`modal_frf`.
``fast``            the compiled (numba) kernels; ``switch``: ``_USE_KERNELS`` and the lazy import
                    of ``fast``.

Every name of the former single module ``ematk/beam/exact.py`` is re-exported
here.  Assigning a name on this package (``ematk.beam.exact._USE_KERNELS = False``,
or ``monkeypatch.setattr(ematk.beam.exact, "_newton", ...)``) also assigns it in
the submodules that use it, so it takes effect as it did on the single module.
"""

from __future__ import annotations

import sys
import types

from .._harmonic import (  # noqa: F401
    _DIR_LABEL,
    _KIND_POW,
    _apply_kind,
    _as_positions,
    _check_dir,
    _check_kind,
    _harmonic_inputs,
    _node_labels,
    _window_omega,
)
from ..system import DIRECTIONS, Beam, BeamSystem  # noqa: F401
from . import switch as _switch  # noqa: E402
from .assembly import (  # noqa: F401
    _GEOM_MAPS,
    _GEOM_TRIPLETS,
    _TOPO_MAPS,
    _assemble,
    _assemble_auto,
    _assemble_auto_fast,
    _assemble_blocks,
    _assemble_exp_blocks,
    _assemble_exp_fast,
    _assemble_masked,
    _assemble_series_fast,
    _block_maps,
    _equilibrate,
    _expand_columns,
    _fast_maps,
    _feature_matrices,
    _geometry_maps,
    _geometry_triplets,
    _log_derivative,
    _maps_dtype,
    _slogdet_fast,
    _sparse_maps,
    _theta_and_derivative,
    _topology_maps,
    frequency_matrix,
    paper_frequency_matrix,
)
from .basis import (  # noqa: F401
    _AX_BU,
    _AX_BUCU,
    _AX_BUSU,
    _AX_CU,
    _AX_SU,
    _B_SWITCH,
    _END_TERMS,
    _FACT,
    _NF,
    _NFS,
    _S_KPHI,
    _S_KPSI1,
    _S_ONE,
    _S_PHI,
    _S_PSI0,
    _S_PSI1,
    _SERIES_TERMS,
    _basis,
    _basis_exp,
    _basis_series,
    _end_rows,
    _end_rows_exp_deriv,
    _f_rows,
    _fast_dtype,
    _feature_derivatives,
    _feature_map_parts,
    _feature_maps,
    _feature_maps_direct,
    _features,
    _ff,
    _kind_for,
    _kq,
    _q_rows,
    _qp_from,
    _qp_maps,
    _series_coeffs,
    _series_entry,
    _series_features,
    _series_maps,
    _series_qp_maps,
    _static_end_rows,
)
from .counting import (  # noqa: F401
    _ARG_ARC_STEP,
    _ARG_RAY_GEO,
    _ARG_RAY_STEP,
    _DISK_T,
    _GAP_U,
    _JACOBI_MAX,
    _argument_count,
    _constraint_basis,
    _count_region,
    _eta_bound,
    _eta_bound_of,
    _gap_point,
    _j0,
    _nodal_maps,
    _nodal_stiffness,
    _nodal_stiffness_kernel,
    _null_basis,
    _static_nullity,
    _ww_count,
    _ww_count_kernel,
    wittrick_williams_count,
)
from .eigenfunctions import (  # noqa: F401
    _biorthonormalise,
    _eigenvectors,
    _eval_rows,
    _eval_uw,
    _exp_coefficients,
    _gauss,
    _groups,
    _leggauss,
    _normalise,
    _null_vectors,
    _orthonormalise_cluster,
    _sign_convention,
    _sign_samples,
)
from .layout import (  # noqa: F401
    _LAYOUTS,
    _LAYOUTS_MAX,
    _MAPS_PER_LAYOUT,
    _cache_put,
    _lambda2_from_sh,
    _Layout,
    _layout,
    _layout_cached,
    _orth_rows,
    _scale_q,
    _sh_from_lambda2,
    _support_mats,
    _system_key,
)
from .modes import (  # noqa: F401
    BeamModes,
    _modes_at,
    exact_modes,
    refine_modes,
)
from .response import (  # noqa: F401
    _eval_at,
    _force_rhs,
    _solve_lines,
    _to_frf,
    exact_driving_point_array,
    exact_frf,
    exact_frf_array,
    exact_loaded_frf_array,
    modal_expansion_frf_array,
    modal_frf,
    modal_frf_array,
)
from .roots import (  # noqa: F401
    _FAST_CONTINUATION,
    _FAST_ITER,
    _SEED_STEPS,
    _clusters,
    _continue,
    _fast_roots,
    _illinois,
    _min_separation,
    _newton,
    _real_det,
    _refine_cluster,
    _seed_grid,
    _seed_roots,
    _undamped_roots,
)
from .switch import (  # noqa: F401
    _kern,
)

__all__ = [
    "BeamModes",
    "exact_modes",
    "refine_modes",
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
]

_SUBMODULES = ("layout", "switch", "basis", "assembly", "counting", "roots", "eigenfunctions", "modes", "response")
_MISSING = object()


class _Package(types.ModuleType):
    """The package module: an assignment also reaches the submodules that use the name.

    ``_USE_KERNELS`` lives in :mod:`.switch` only (read there at call time; here a
    property that reads and sets it there); any other re-exported name is replaced
    in every submodule that holds the same object, so a monkeypatched helper is
    used wherever the single module used it.
    """

    @property
    def _USE_KERNELS(self) -> bool:
        """The kernel switch, held by :mod:`.switch` (read there at call time)."""
        return _switch._USE_KERNELS

    @_USE_KERNELS.setter
    def _USE_KERNELS(self, value: bool) -> None:
        _switch._USE_KERNELS = value

    def __setattr__(self, name: str, value) -> None:
        old = self.__dict__.get(name, _MISSING)
        super().__setattr__(name, value)
        if old is _MISSING or name.startswith("__"):
            return
        for sub in _SUBMODULES:
            mod = sys.modules.get(f"{self.__name__}.{sub}")
            if mod is not None and mod.__dict__.get(name, _MISSING) is old:
                setattr(mod, name, value)


sys.modules[__name__].__class__ = _Package
