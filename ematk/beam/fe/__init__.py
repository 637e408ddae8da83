"""Finite-element model of the beam on viscoelastic supports (paper Eqs. 38-41).

Two-node, six-DOF elements superpose a linear rod element (axial ``u``) and a
cubic Hermite Euler-Bernoulli beam element (transverse ``w`` and slope
``theta = dw/dx``), both with consistent mass.  Nodal DOF order is
``[u, w, theta]``; the global vector is ``[u_0, w_0, theta_0, u_1, ...]``.

Supports (3x3 complex stiffness on ``[u, w, dw/dx]`` at a position x) are
added at nodes that the mesh places at the support positions; ideal
constraints (pinned, clamped, angled roller) are imposed exactly by a
null-space transformation ``q = T q_r`` (no penalty stiffness).

Time dependence is ``e^{+i omega t}``: the dynamic stiffness is
``Z(omega) = K - omega^2 M`` with complex ``K = K_beam + K_supports`` (hysteretic
support damping ``k (1 + i gamma)``), receptance ``H = Z^{-1}``.  Eigenvalues are
reported as ``lambda^2 = omega_r^2 (1 + i eta_r)``; physical ones have
``Im(lambda^2) >= 0`` for passive supports.

Eigenvectors are normalised with the plain transpose, ``phi^T M phi = 1``
(NOTES.md, Eq. 23), which is what the modal sum needs for a complex-symmetric
stiffness.  For a non-symmetric support matrix the left eigenvectors ``psi``
are normalised so that ``psi^T M phi = 1``.

Modules
-------
``elements``  element matrices, mesh, assembly, constraint basis, interpolation.
``eigen``     complex eigen-solution with the plain-transpose normalisation (also used by
              :mod:`ematk.beam.rigid`).
``model``     :class:`FEModel`, :class:`FEModes`, :func:`fe_modes`, :func:`fe_frf`,
              :func:`fe_frf_array` (directions, kinds and labels from :mod:`ematk.beam._harmonic`).
"""

from __future__ import annotations

from .._harmonic import _DIR_LABEL, _kind_factor, point_labels  # noqa: F401
from .._harmonic import _KIND_POW as _KIND_POWER  # noqa: F401
from .._harmonic import frf_units as _units  # noqa: F401
from ..system import DIRECTIONS as _DIRS  # noqa: F401
from .eigen import _orthonormalise_complex_symmetric, complex_modes  # noqa: F401
from .elements import (  # noqa: F401
    _BEAM_IDX,
    _ROD_IDX,
    assemble,
    beam_element,
    constraint_basis,
    element_matrices,
    interpolation_matrix,
    mesh_nodes,
    rod_element,
)
from .model import (  # noqa: F401
    FEModel,
    FEModes,
    _finish_modes,
    _frf_of_model,
    _modes_of_model,
    _refine_rigid,
    _select,
    _sparse_modes,
    fe_frf,
    fe_frf_array,
    fe_modes,
    rigid_motions,
    static_zeros,
)
from .model import _check_dir_of as _direction_index  # noqa: F401

__all__ = [
    "rod_element",
    "beam_element",
    "element_matrices",
    "mesh_nodes",
    "assemble",
    "constraint_basis",
    "complex_modes",
    "FEModes",
    "FEModel",
    "fe_modes",
    "fe_frf",
    "fe_frf_array",
    "rigid_motions",
    "static_zeros",
    "interpolation_matrix",
    "point_labels",
]
