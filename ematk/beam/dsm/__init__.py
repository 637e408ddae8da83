"""Exact dynamic stiffness method (DSM) for the supported beam: Euler, Timoshenko, shear-only and
rotary-only members, frequency-dependent (law) and general 3x3 support matrices.

:mod:`~ematk.beam.dsm.member` holds the member dynamic stiffness (stable at every ``|beta l|``,
statically exact), :mod:`~ematk.beam.dsm.nodal` the assembled nodal model and its batched line
solves.  :func:`ematk.beam.exact_frf_array` and its siblings route every system that is not Euler
with constant supports here.
"""

from .member import axial_stiffness, bending_stiffness
from .nodal import NodalModel, assemble, frf_lines, nodal_model, receptance

__all__ = ["axial_stiffness", "bending_stiffness", "NodalModel", "assemble", "frf_lines", "nodal_model",
           "receptance"]
