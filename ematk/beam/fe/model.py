"""The FE model of a :class:`~ematk.beam.system.BeamSystem`: :class:`FEModel`, its modes and FRFs.

:class:`FEModel` (mesh with nodes at the supports and the given points,
assembled and constrained), :class:`FEModes` (the
:class:`~ematk.beam.modes_api.Modes` interface plus the mesh eigenvectors and
strain energies), the modal solution (dense, sparse shift-invert, refined
rigid-body modes) and the harmonic response (direct or modal), with the
kind, direction and labelling conventions of :mod:`ematk.beam._harmonic`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla

from ...errors import DataError, ModelError
from .._harmonic import _check_dir, _direction_list, _kind_factor, _window_omega, frf_units, point_labels
from ..modes_api import _count_arguments
from .eigen import (
    complex_modes,
)
from .elements import (
    assemble,
    constraint_basis,
    interpolation_matrix,
    mesh_nodes,
)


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

    def shapes(self, x: Any, modes: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mode shapes interpolated with the element shape functions.

        Parameters
        ----------
        x : array_like
            Positions along the beam [m].
        modes : array_like of int, optional
            Mode indices (default all).

        Returns
        -------
        U, W, slope : ndarray, complex, shape (n_modes, len(x))
            Axial and transverse displacement and slope per unit modal
            amplitude (mass-normalised, ``phi^T M phi = 1``), same layout as
            :meth:`ematk.beam.exact.BeamModes.shapes`.
        """
        sel = slice(None) if modes is None else np.asarray(modes)
        N = interpolation_matrix(self.x_nodes, x)
        ph = self.phi[:, sel]
        return (N[0] @ ph).T, (N[1] @ ph).T, (N[2] @ ph).T


class FEModel:
    """Finite-element discretisation of a :class:`~ematk.beam.system.BeamSystem`.

    Holds the mesh and the (constraint-reduced) matrices; solving is done by
    the pure functions of this module (:func:`complex_modes`, ...).

    Parameters
    ----------
    system : BeamSystem
        Beam and supports (stiffness in the global ``[u, w, dw/dx]`` frame,
        ideal constraints ``C q = 0``).
    n_elements : int
        Wanted number of elements [-] (default 18, the paper's model); the
        mesh puts nodes at 0, L, every support and every point in ``points``.
    points : sequence of float
        Extra positions that must be nodes [m] (force and response points).
    sparse : bool, optional
        Store sparse matrices and solve eigenproblems by shift-invert Arnoldi
        (default: when the model has more than 300 DOFs).  Dense solves return
        every eigenvalue (``complete=True``); sparse ones the lowest requested
        (``complete=False``, not count-verified).

    Attributes
    ----------
    x_nodes : ndarray
        Node coordinates [m].
    K_axial, K_bending, M : ndarray or sparse, (N, N)
        Real beam matrices on all DOFs.
    K : ndarray or sparse, (N, N)
        Complex stiffness of beam plus supports on all DOFs [SI].
    T : ndarray, (N, N_r)
        Constraint null-space basis, ``q = T q_r``.
    """

    def __init__(self, system: Any, n_elements: int = 18, points: Sequence[float] = (), sparse: bool | None = None) -> None:
        beam = system.beam
        self.system = system
        n_elements = int(n_elements)
        required = [s.x for s in system.supports] + [float(p) for p in np.atleast_1d(points)]
        self.x_nodes = mesh_nodes(beam.L, n_elements, required)
        n_nodes = self.x_nodes.size
        self.n_dof = 3 * n_nodes
        self.sparse = bool(self.n_dof > 300) if sparse is None else bool(sparse)
        Ka, Kb, Ma, Mb = assemble(self.x_nodes, beam.E, beam.rho, beam.A, beam.I, sparse=self.sparse)
        self.K_axial = Ka
        self.K_bending = Kb
        self.M = Ma + Mb
        Ks = np.zeros((self.n_dof, self.n_dof), complex) if not self.sparse else None
        rows, cols, vals = [], [], []
        constraints = []
        self.symmetric = True
        for s in system.supports:
            node = self.node_index(s.x)
            d = 3 * node + np.arange(3)
            if np.any(s.K != 0):
                if Ks is not None:
                    Ks[np.ix_(d, d)] += s.K
                rows.append(np.repeat(d, 3))
                cols.append(np.tile(d, 3))
                vals.append(np.asarray(s.K).ravel())
                self.symmetric &= bool(s.is_symmetric)
            if s.n_constraints:
                constraints.append((node, s.C))
        if self.sparse:
            import scipy.sparse as sp

            if rows:
                Ks = sp.coo_matrix(
                    (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                    shape=(self.n_dof, self.n_dof),
                ).tocsr()
            else:
                Ks = sp.csr_matrix((self.n_dof, self.n_dof), dtype=complex)
        self.K_supports = Ks
        self.K = (Ka + Kb) + Ks
        self.constraints = constraints
        self.T = constraint_basis(self.n_dof, constraints, sparse=self.sparse)

    # --- small helpers --------------------------------------------------
    def node_index(self, x: float) -> int:
        """Index of the node at ``x`` [m] (raises if ``x`` is not a node)."""
        i = int(np.argmin(np.abs(self.x_nodes - float(x))))
        if abs(self.x_nodes[i] - float(x)) > 1e-9 * self.system.beam.L:
            raise DataError(f"x = {x} m is not a node of the FE mesh; pass it in points=")
        return i

    def dof_index(self, x: float, direction: str = "w") -> int:
        """Global DOF index of ``direction`` ("u", "w", "slope") at node ``x`` [m]."""
        return 3 * self.node_index(x) + _check_dir_of(direction)

    def reduced(self) -> tuple[Any, Any]:
        """Constraint-reduced ``K_r = T^T K T`` (complex) and ``M_r = T^T M T`` (real)."""
        T = self.T
        if self.sparse:
            return (T.T @ self.K @ T).tocsc(), (T.T @ self.M @ T).tocsc()
        return T.T @ self.K @ T, T.T @ self.M @ T

    # --- solutions --------------------------------------------------------
    def modes(
        self, *legacy, n_modes: int | None = None, f_max: float | None = None, n: int | None = None
    ) -> FEModes:
        """Complex modes (see :func:`fe_modes`); ``n`` and the positional ``(n_modes, f_max)`` are old forms."""
        kw = _count_arguments("FEModel.modes", legacy, ("n_modes", "f_max"), {"n_modes": n_modes, "f_max": f_max}, n)
        return _modes_of_model(self, kw["n_modes"], kw["f_max"])

    def frf_array(
        self,
        f: Any,
        x_force: Any,
        x_response: Any,
        force_dir: str = "w",
        response_dir: str = "w",
        kind: str = "accelerance",
        method: str = "direct",
        n_modes: int | None = None,
    ) -> np.ndarray:
        """FRF matrix ``(n_f, n_out, n_in)`` (see :func:`fe_frf`)."""
        return _frf_of_model(self, f, x_force, x_response, force_dir, response_dir, kind, method, n_modes)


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
    Ks = model.T.T @ (model.K_supports @ (model.T @ R))
    Ks = np.asarray(Ks)
    scale = float(np.abs(model.K_supports).max()) if model.K_supports.shape[0] else 0.0
    if scale == 0.0:
        return int(R.shape[1])
    sv = np.linalg.svd(Ks, compute_uv=False)
    return int(R.shape[1] - np.sum(sv > 1e-10 * scale * max(1.0, float(np.abs(R).max()))))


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


def _modes_of_model(model: FEModel, n: int | None, f_max: float | None) -> FEModes:
    Kr, Mr = model.reduced()
    Nr = Kr.shape[0]
    if n is None and f_max is None:
        n = Nr
    if model.sparse and n is not None and n + 8 < Nr // 2:
        return _sparse_modes(model, Kr, Mr, int(n), f_max)
    if model.sparse:
        Kr, Mr = Kr.toarray(), Mr.toarray()
    lam2, phi, psi = complex_modes(Kr, Mr, symmetric=model.symmetric)
    scale = float(np.abs(lam2).max())
    refined = np.zeros(lam2.size, bool)
    if model.symmetric:
        lam2, phi, refined = _refine_rigid(model, Kr, Mr, lam2, phi)
        psi = phi
    idx = _select(lam2, n, f_max)
    psi_sel = phi[:, idx] if psi is phi else psi[:, idx]
    phi_sel = phi[:, idx]
    if psi is phi:
        psi_sel = phi_sel
    return _finish_modes(model, lam2[idx], phi_sel, psi_sel, scale, True, refined[idx])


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


def _refine_rigid(model: FEModel, Kr: np.ndarray, Mr: np.ndarray, lam2: np.ndarray, phi: np.ndarray):
    """Full-precision eigenpairs of soft rigid-body modes (support stiffness << beam stiffness).

    A dense eigensolver leaves an absolute error of about ``eps ||M^-1 K||`` on
    every eigenvalue, which swamps rigid-body eigenvalues when the supports are
    soft (``kbar -> 0``) or the mesh is fine.  Here the reduced space is split
    into the exact rigid motions ``R`` (which the beam stiffness annihilates
    analytically, so only support stiffness acts on them) and their
    M-orthogonal complement ``Z``; each rigid eigenvalue solves the small
    nonlinear problem
    ``[R^T K_s R - K_re (K_ee - lambda^2 M_ee)^-1 K_er - lambda^2 I] a = 0``
    by fixed-point iteration, every term being formed without cancellation.
    Applied only when the rigid eigenvalues lie far (factor 100) below the
    elastic ones; otherwise the dense result is kept.
    """
    R = rigid_motions(model)
    n_rb = R.shape[1]
    none = np.zeros(lam2.size, bool)
    if n_rb == 0 or lam2.size <= n_rb:
        return lam2, phi, none
    if abs(lam2[n_rb - 1]) > 1e-2 * abs(lam2[n_rb]):
        return lam2, phi, none
    Ks = model.T.T @ model.K_supports @ model.T
    Rm = R @ np.linalg.inv(sla.sqrtm(R.T @ Mr @ R)).real
    Z = sla.null_space((Mr @ Rm).T)
    Krr = Rm.T @ Ks @ Rm
    Kre = Rm.T @ Ks @ Z
    Kee = Z.T @ Kr @ Z
    Mee = Z.T @ Mr @ Z
    new_l = lam2.copy()
    new_p = phi.copy()
    ev0 = np.linalg.eigvals(Krr)
    ev0 = ev0[np.argsort(ev0.real, kind="stable")]
    for j in range(n_rb):
        # start from the rigid-only (Eq. 35-like) estimate of the same rank
        lj = ev0[j]
        a = None
        for _ in range(30):
            X = np.linalg.solve(Kee - lj * Mee, Kre.T)
            S = Krr - Kre @ X
            w, V = np.linalg.eig(S)
            k = int(np.argmin(np.abs(w - lj)))
            step = abs(w[k] - lj)
            lj, a = w[k], V[:, k]
            if step <= 1e-15 * max(abs(lj), 1e-300):
                break
        if a is None or abs(lj - lam2[j]) > 1e-6 * abs(lam2[n_rb]):
            return lam2, phi, none  # not the same eigenpair: keep the dense solution
        b = -np.linalg.solve(Kee - lj * Mee, Kre.T @ a)
        v = Rm @ a + Z @ b
        new_l[j] = lj
        new_p[:, j] = v / np.sqrt(v @ (Mr @ v)) if np.any(v) else v
    done = none.copy()
    done[:n_rb] = True
    return new_l, new_p, done


def _sparse_modes(model: FEModel, Kr: Any, Mr: Any, n: int, f_max: float | None) -> FEModes:
    """Lowest ``n`` modes of a large mesh by shift-invert Arnoldi (not count-verified)."""
    import scipy.sparse.linalg as spla

    if not model.symmetric:
        raise ModelError("the sparse FE eigensolver supports symmetric support matrices only")
    # shift below zero so that rigid-body zeros do not make K - sigma M singular
    dK = np.abs(Kr.diagonal()).max()
    dM = np.abs(Mr.diagonal()).max()
    sigma = -1e-10 * dK / dM
    k = min(n + 6, Kr.shape[0] - 2)
    lam2, V = spla.eigs(Kr.astype(complex), k=k, M=Mr.astype(complex), sigma=sigma, which="LM")
    order = np.argsort(lam2.real, kind="stable")
    lam2, V = lam2[order], V[:, order]
    d = np.sum(V * (Mr @ V), axis=0)
    V = V / np.sqrt(d)
    idx = _select(lam2, n, f_max)
    scale = dK / dM
    return _finish_modes(model, lam2[idx], V[:, idx], V[:, idx], scale, False)


def _frf_of_model(
    model: FEModel,
    f: Any,
    x_force: Any,
    x_response: Any,
    force_dir: str,
    response_dir: str,
    kind: str,
    method: str,
    n_modes: int | None,
    exp_window_tau: float | None = None,
) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f, dtype=float))
    omega = 2 * np.pi * f if exp_window_tau is None else _window_omega(f, exp_window_tau)
    fac = _kind_factor(omega, kind)
    xf = np.atleast_1d(np.asarray(x_force, dtype=float))
    xr = np.atleast_1d(np.asarray(x_response, dtype=float))
    N = model.n_dof
    F = np.zeros((N, xf.size))
    fdirs = _direction_list(force_dir, xf.size, "force_dir")
    rdirs = _direction_list(response_dir, xr.size, "response_dir")
    F[[model.dof_index(x, d) for x, d in zip(xf, fdirs)], np.arange(xf.size)] = 1.0
    S = np.zeros((xr.size, N))
    S[np.arange(xr.size), [model.dof_index(x, d) for x, d in zip(xr, rdirs)]] = 1.0
    T = model.T
    Fr = T.T @ F
    Sr = S @ T
    if method == "direct":
        Kr, Mr = model.reduced()
        if model.sparse:
            Kr, Mr = Kr.toarray(), Mr.toarray()
        Nr = Kr.shape[0]
        if exp_window_tau is None and np.any(omega == 0.0) and np.linalg.cond(Kr) > 1e-3 / np.finfo(float).eps:
            raise DataError(
                "the stiffness matrix is singular (rigid-body freedom), so the response at f = 0 Hz "
                "is unbounded; start the frequency axis above 0 Hz"
            )
        out = np.empty((f.size, xr.size, xf.size), complex)
        chunk = max(1, int(2_000_000 // (Nr * Nr)))
        for a in range(0, f.size, chunk):  # chunks of frequency lines bound the memory
            w2 = omega[a : a + chunk] ** 2
            Z = Kr[None, :, :] - w2[:, None, None] * Mr[None, :, :]
            try:
                X = np.linalg.solve(Z, np.broadcast_to(Fr, (w2.size,) + Fr.shape))
            except np.linalg.LinAlgError:
                raise DataError(
                    "dynamic stiffness is singular at a frequency line (f = 0 Hz on a free beam?)"
                ) from None
            out[a : a + chunk] = np.einsum("oi,fij->foj", Sr, X)
        return out * fac[:, None, None]
    if method == "modal":
        modes = model.modes(n_modes=n_modes)
        lam2 = modes.lambda2
        A_out = S @ modes.phi  # (n_out, n)
        B_in = modes.psi.T @ F  # (n, n_in)
        with np.errstate(divide="ignore", invalid="ignore"):
            den = 1.0 / (lam2[None, :] - omega[:, None] ** 2)  # (n_f, n)
        if not np.all(np.isfinite(den)):
            raise DataError("a frequency line coincides with an eigenvalue (f = 0 Hz with a rigid-body mode?)")
        H = np.einsum("om,fm,mi->foi", A_out, den, B_in)
        return H * fac[:, None, None]
    raise DataError(f"method must be 'direct' or 'modal', got {method!r}")


def fe_modes(
    system: Any,
    *legacy,
    n_elements: int | None = None,
    n_modes: int | None = None,
    f_max: float | None = None,
    n: int | None = None,
) -> FEModes:
    """Complex modes of the FE model of ``system``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    n_elements : int, optional
        Number of elements [-] (default 18, the paper's computational model).
    n_modes : int, optional
        Number of lowest modes (by ``Re lambda^2``) to return [-].
    f_max : float, optional
        Return only modes with ``omega_r / 2 pi <= f_max`` [Hz].
    n : int, optional
        Old name of ``n_modes`` (alias).  The old positional form
        ``fe_modes(system, n_elements, n_modes, f_max)`` is accepted too
        (note: the first number is the number of *elements*).

    Returns
    -------
    FEModes
        ``lambda2`` [rad^2/s^2], ``f_hz`` [Hz], ``eta`` [-], shapes.  Rigid-body
        zeros (rigid motions that no support resists, counted structurally by
        :func:`static_zeros`) are reported as exactly 0 with ``eta`` 0; soft
        rigid-body modes (``kbar -> 0``) are computed to full relative
        precision (see :func:`complex_modes` and the rigid refinement).
    """
    kw = _count_arguments(
        "fe_modes", legacy, ("n_elements", "n_modes", "f_max"),
        {"n_elements": n_elements, "n_modes": n_modes, "f_max": f_max}, n,
    )
    n_el = 18 if kw["n_elements"] is None else kw["n_elements"]
    return FEModel(system, n_el).modes(n_modes=kw["n_modes"], f_max=kw["f_max"])


def fe_frf_array(
    system: Any,
    f: Any,
    x_force: Any,
    x_response: Any,
    n_elements: int = 18,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    method: str = "direct",
    n_modes: int | None = None,
    exp_window_tau: float | None = None,
) -> np.ndarray:
    """FE frequency response as a plain array ``(n_f, n_out, n_in)``; see :func:`fe_frf`.

    ``force_dir`` / ``response_dir`` may also be sequences with one direction per
    input / output (one mesh and one solve for every direction pair), as for
    :func:`ematk.beam.exact.exact_frf_array`.
    """
    pts = np.concatenate([np.atleast_1d(np.asarray(x_force, float)), np.atleast_1d(np.asarray(x_response, float))])
    model = FEModel(system, n_elements, points=pts)
    if exp_window_tau is None:
        return model.frf_array(f, x_force, x_response, force_dir, response_dir, kind, method, n_modes)
    return _frf_of_model(model, f, x_force, x_response, force_dir, response_dir, kind, method, n_modes,
                         exp_window_tau=exp_window_tau)


def fe_frf(
    system: Any,
    f: Any,
    x_force: Any,
    x_response: Any,
    n_elements: int = 18,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    method: str = "direct",
    n_modes: int | None = None,
    exp_window_tau: float | None = None,
):
    """FE frequency response functions of ``system``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    f : array_like, shape (n_f,)
        Frequency lines [Hz] (> 0 for a beam with rigid-body freedom).
    x_force : float or sequence of float
        Excitation positions [m] (-> ``n_in``); the mesh puts nodes there.
    x_response : float or sequence of float
        Response positions [m] (-> ``n_out``).
    n_elements : int
        Number of elements [-] (default 18).
    force_dir : {"w", "u", "slope"}
        Transverse force [N], axial force [N] or moment [N m].
    response_dir : {"w", "u", "slope"}
        Transverse [m], axial [m] or slope [rad] response.
    kind : {"receptance", "mobility", "accelerance"}
        Displacement, velocity or acceleration per force.
    method : {"direct", "modal"}
        ``"direct"``: solve ``(K - omega^2 M) q = F`` at every line (batched
        over frequency); ``"modal"``: superposition of ``n_modes`` complex
        modes with the plain-transpose normalisation (all modes: equal to
        direct to rounding).
    n_modes : int, optional
        Modes kept by ``method="modal"`` (default all of the mesh).
    exp_window_tau : float, optional
        Time constant [s] of an exponential window ``exp(-t / tau)`` on the
        impulse response: the FRF (and its kind conversion) is evaluated at
        the complex angular frequency ``omega - i / tau`` (time dependence
        ``e^{+i omega t}``), which is the transform of ``h(t) exp(-t/tau)``
        (record truncation not modelled); any ``f >= 0`` is then allowed.
        Default ``None``: real ``omega``.

    Returns
    -------
    ematk.FRF
        Data ``(n_f, n_out, n_in)``; labels from :func:`point_labels`;
        ``metadata["window"]`` records the exponential window when given.
    """
    from ...frf import FRF

    data = fe_frf_array(system, f, x_force, x_response, n_elements, force_dir, response_dir, kind, method, n_modes,
                        exp_window_tau)
    response, reference, nodes = point_labels(x_response, x_force, response_dir, force_dir)
    meta = {
        "model": "fe",
        "n_elements": int(n_elements),
        "method": method,
        "nodes": nodes,
        "x_response": np.atleast_1d(np.asarray(x_response, float)).tolist(),
        "x_force": np.atleast_1d(np.asarray(x_force, float)).tolist(),
    }
    if exp_window_tau is not None:
        meta["window"] = {"type": "exponential", "exponential_tau_s": float(exp_window_tau)}
    return FRF(f, data, response, reference, kind=kind, units=frf_units(response_dir, force_dir, kind), metadata=meta)


def _check_dir_of(direction: str) -> int:
    """Index of a direction (``u`` 0, ``w`` 1, ``slope`` 2): the mesh DOF order ``[u, w, theta]``."""
    return _check_dir(str(direction), "direction")
