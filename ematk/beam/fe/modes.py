"""FE complex modes: the :class:`FEModes` container and the selection/finishing of solved modes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ModelError
from ..modes_api import ModeShapes
from .elements import (
    interpolation_matrix,
)

if TYPE_CHECKING:
    from .model import FEModel


@dataclass(frozen=True)
class FEModes:
    """Complex modes of the FE beam model.

    Attributes
    ----------
    lambda2 : ndarray, shape (n,)
        Eigenvalues ``lambda_r^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2].
    f_hz : ndarray, shape (n,)
        ``omega_r / 2 pi = sqrt(Re lambda_r^2) / 2 pi`` [Hz] (0 for rigid-body zeros).
    eta : ndarray, shape (n,)
        Modal loss factor ``Im / Re`` of ``lambda_r^2`` [-] (0 for a zero
        eigenvalue, as :class:`ematk.beam.exact.BeamModes`).
    phi : ndarray, shape (N, n)
        Right eigenvectors on all mesh DOFs ``[u, w, theta]`` per node,
        ``phi^T M phi = 1`` (plain transpose).
    psi : ndarray, shape (N, n)
        Left eigenvectors, ``psi^T M phi = I`` (``psi is phi`` for symmetric supports).
    x_nodes : ndarray, shape (n_nodes,)
        Mesh node coordinates [m].
    complete : bool
        True: every eigenvalue of the discrete model in the requested range is
        returned (a dense eigensolver finds them all).
    strain_energy_bending, strain_energy_axial : ndarray, shape (n,)
        Modal strain energies ``0.5 |phi|^H K_b |phi|`` and ``0.5 phi^H K_l phi``
        of the beam (not the supports) [J per unit modal amplitude].
    """

    lambda2: np.ndarray
    f_hz: np.ndarray
    eta: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    x_nodes: np.ndarray
    complete: bool = True
    strain_energy_bending: np.ndarray = field(default_factory=lambda: np.zeros(0))
    strain_energy_axial: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n(self) -> int:
        """Old name of :attr:`n_modes` (alias) [-]."""
        return self.n_modes

    @property
    def n_modes(self) -> int:
        """Number of modes [-] (the :class:`~ematk.beam.modes_api.Modes` interface)."""
        return int(self.lambda2.size)

    @property
    def n_rigid(self) -> int:
        """Number of zero eigenvalues (rigid-body modes) held [-]."""
        return int(np.sum(self.lambda2 == 0))

    def __len__(self) -> int:
        return self.n_modes

    @property
    def omega(self) -> np.ndarray:
        """``omega_r = sqrt(Re lambda_r^2)`` [rad/s]."""
        return 2 * np.pi * self.f_hz

    @property
    def bending_ratio(self) -> np.ndarray:
        """``Pi_b / (Pi_b + Pi_l)`` [-] (Table 4); NaN for rigid-body modes."""
        tot = self.strain_energy_bending + self.strain_energy_axial
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(tot > 0, self.strain_energy_bending / np.where(tot > 0, tot, 1), np.nan)

    def to_dict(self) -> dict:
        """Plain dict of arrays (eigenvalues, vectors, mesh) for the HDF5 store."""
        return {
            "lambda2": np.array(self.lambda2),
            "f_hz": np.array(self.f_hz),
            "eta": np.array(self.eta),
            "phi": np.array(self.phi),
            "psi": np.array(self.psi),
            "x_nodes": np.array(self.x_nodes),
            "complete": bool(self.complete),
            "strain_energy_bending": np.array(self.strain_energy_bending),
            "strain_energy_axial": np.array(self.strain_energy_axial),
        }

    @classmethod
    def from_dict(cls, d: dict) -> FEModes:
        """Inverse of :meth:`to_dict`."""
        return cls(
            np.asarray(d["lambda2"], complex),
            np.asarray(d["f_hz"], float),
            np.asarray(d["eta"], float),
            np.asarray(d["phi"], complex),
            np.asarray(d["psi"], complex),
            np.asarray(d["x_nodes"], float),
            bool(d["complete"]),
            np.asarray(d["strain_energy_bending"], float),
            np.asarray(d["strain_energy_axial"], float),
        )

    def shapes(self, x: Any, modes: Any = None) -> ModeShapes:
        """Mode shapes interpolated with the element shape functions.

        Parameters
        ----------
        x : array_like
            Positions along the beam [m].
        modes : array_like of int, optional
            Mode indices (default all).

        Returns
        -------
        ModeShapes
            Named tuple ``(u, w, slope)`` (unpacks as ``U, W, slope``), each complex
            ``(n_modes, len(x))``, one row per mode:
            Axial and transverse displacement and slope per unit modal
            amplitude (mass-normalised, ``phi^T M phi = 1``), same layout as
            :meth:`ematk.beam.exact.BeamModes.shapes`.
        """
        sel = slice(None) if modes is None else np.asarray(modes)
        N = interpolation_matrix(self.x_nodes, x)
        ph = self.phi[:, sel]
        return ModeShapes((N[0] @ ph).T, (N[1] @ ph).T, (N[2] @ ph).T)



def _finish_modes(
    model: FEModel,
    lam2: np.ndarray,
    phi_r: np.ndarray,
    psi_r: np.ndarray,
    scale: float,
    complete: bool,
    exact: np.ndarray | None = None,
) -> FEModes:
    lam2 = np.array(lam2, dtype=complex)
    # the zero eigenvalues are known structurally: rigid motions that no support restrains
    zero = np.zeros(lam2.size, bool)
    nz = min(static_zeros(model), lam2.size)
    if nz:
        zero[np.argsort(np.abs(lam2), kind="stable")[:nz]] = True
    lam2[zero] = 0.0
    re = lam2.real
    f_hz = np.sqrt(np.maximum(re, 0.0)) / (2 * np.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = np.where(zero, 0.0, lam2.imag / np.where(zero, 1.0, re))
    T = model.T
    phi = T @ phi_r
    psi = phi if psi_r is phi_r else T @ psi_r
    Kb, Ka = model.K_bending, model.K_axial
    eb = 0.5 * np.real(np.sum(phi.conj() * (Kb @ phi), axis=0))
    ea = 0.5 * np.real(np.sum(phi.conj() * (Ka @ phi), axis=0))
    eb[zero] = 0.0
    ea[zero] = 0.0
    return FEModes(lam2, f_hz, eta, phi, psi, model.x_nodes.copy(), complete, eb, ea)


def _select(lam2: np.ndarray, n: int | None, f_max: float | None) -> np.ndarray:
    keep = np.ones(lam2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lam2.real, 0.0)) / (2 * np.pi) <= float(f_max)
    idx = np.where(keep)[0]
    if n is not None:
        if n < 0:
            raise ModelError(f"n must be >= 0, got {n}")
        idx = idx[: int(n)]
    return idx


def static_zeros(model: FEModel) -> int:
    """Number of zero eigenvalues of the model (multiplicity of ``lambda = 0``).

    The beam stiffness is positive semi-definite with the rigid motions as its
    null space, so (for supports whose real part is positive semi-definite)
    ``K q = 0`` exactly when ``q`` is a rigid motion allowed by the ideal
    constraints that the support stiffness does not resist:
    ``n_rb - rank(K_s R)``.
    """
    R = rigid_motions(model)
    if R.shape[1] == 0:
        return 0
    K0 = model.static_support_stiffness() if hasattr(model, "static_support_stiffness") else model.K_supports
    Ks = model.T.T @ (K0 @ (model.T @ R))
    Ks = np.asarray(Ks)
    scale = float(np.abs(K0).max()) if K0.shape[0] else 0.0
    if scale == 0.0:
        return int(R.shape[1])
    sv = np.linalg.svd(Ks, compute_uv=False)
    return int(R.shape[1] - np.sum(sv > 1e-10 * scale * max(1.0, float(np.abs(R).max()))))


def rigid_motions(model: FEModel) -> np.ndarray:
    """Rigid-body motions of the bar that the ideal constraints allow (reduced coordinates).

    Free-bar motions (axial translation, transverse translation, rotation
    about x = L/2) restricted by the constraints; the beam stiffness
    annihilates them exactly.

    Returns
    -------
    ndarray, shape (N_r, n_rb)
        Columns in the constraint-reduced coordinates ``q_r`` (``n_rb`` = 0..3).
    """
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    x = model.x_nodes
    N = model.n_dof
    Rf = np.zeros((N, 3))
    Rf[0::3, 0] = 1.0
    Rf[1::3, 1] = 1.0
    Rf[1::3, 2] = x - 0.5 * model.system.beam.L
    Rf[2::3, 2] = 1.0
    if model.constraints:
        G = np.vstack([np.asarray(C) @ Rf[3 * node : 3 * node + 3] for node, C in model.constraints])
        B = sla.null_space(G)
        if B.shape[1] == 0:
            return np.zeros((model.T.shape[1], 0))
        Rf = Rf @ B
    return model.T.T @ Rf
