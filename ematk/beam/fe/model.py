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
from typing import Any

import numpy as np

from ...errors import DataError, ModelError
from .._harmonic import _check_dir, _direction_list, _kind_factor, _window_omega, frf_units, point_labels
from ..modes_api import _count_arguments
from ..system import _is_law_support
from .eigen import (
    complex_modes,
)
from .elements import (
    assemble,
    assemble_theory,
    constraint_basis,
    mesh_nodes,
)
from .law_modes import (  # noqa: F401
    _can_augment,
    augmented_modal_frf,
    law_modes,
    law_residual,
    nonlinear_modal_frf,
)
from .modes import FEModes, _finish_modes, _select, rigid_motions, static_zeros  # noqa: F401


class FEModel:
    """Finite-element discretisation of a :class:`~ematk.beam.system.BeamSystem`.

    Holds the mesh and the (constraint-reduced) matrices; solving is done by
    the pure functions of this module (:func:`complex_modes`, ...).

    With ``system.theory`` not Euler the beam is assembled from the
    interdependent-interpolation Timoshenko element (:func:`assemble_theory`,
    shear and rotary-inertia flags honoured); the third nodal DOF is then the
    section rotation ``psi`` (not the slope): a support's rotational entries,
    a moment input and a ``"slope"`` response act on ``psi``, and
    :meth:`FEModes.shapes` interpolates ``psi`` with the Hermite functions
    (approximate between nodes).  Frequency-dependent supports
    (:class:`~ematk.beam.laws.LawSupport`) are kept out of ``K`` / ``K_supports``
    (``law_supports``; :meth:`reduced_at` evaluates ``K_r(omega)``).

    Parameters
    ----------
    system : BeamSystem
        Beam, supports (stiffness in the global ``[u, w, dw/dx]`` frame,
        ideal constraints ``C q = 0``; or laws) and theory.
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
        self.theory = getattr(system, "theory", None)
        if self.theory is None or self.theory.is_euler:
            Ka, Kb, Ma, Mb = assemble(self.x_nodes, beam.E, beam.rho, beam.A, beam.I, sparse=self.sparse)
        else:
            Ka, Kb, Ma, Mb = assemble_theory(self.x_nodes, beam, self.theory, sparse=self.sparse)
        self.K_axial = Ka
        self.K_bending = Kb
        self.M = Ma + Mb
        Ks = np.zeros((self.n_dof, self.n_dof), complex) if not self.sparse else None
        rows, cols, vals = [], [], []
        constraints = []
        self.symmetric = True
        self.law_supports: list[tuple[np.ndarray, Any]] = []
        for s in system.supports:
            node = self.node_index(s.x)
            d = 3 * node + np.arange(3)
            if _is_law_support(s):
                # frequency-dependent: kept out of K; evaluated per line (support_matrix_lines)
                self.law_supports.append((d, s))
                self.symmetric &= bool(getattr(s, "is_symmetric", True))
                continue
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

    # --- frequency-dependent supports ------------------------------------
    @property
    def is_frequency_dependent(self) -> bool:
        """Whether some support stiffness depends on frequency (``LawSupport``)."""
        return bool(self.law_supports)

    def law_projections(self) -> list[tuple[np.ndarray, Any]]:
        """Per frequency-dependent support: ``(P, support)`` with ``P = T[dofs, :]`` (3, N_r) dense."""
        T = self.T
        out = []
        for d, s in self.law_supports:
            P = T[d, :]
            P = P.toarray() if hasattr(P, "toarray") else np.asarray(P)
            out.append((P, s))
        return out

    def reduced_at(self, omega: Any, derivative: bool = False) -> np.ndarray:
        """Reduced stiffness ``K_r(omega) = T^T K T + sum_s P_s^T K_s(omega) P_s`` at every ``omega``.

        Parameters
        ----------
        omega : array_like, real or complex, shape (n,)
            Angular frequencies [rad/s] (complex: window ``omega - i/tau``, or an eigenvalue).
        derivative : bool
            Return ``d K_r / d omega`` instead (only the support part depends on ``omega``).

        Returns
        -------
        ndarray, complex, shape (n, N_r, N_r)
            Dense, all lines at once (one batched product per support).
        """
        w = np.atleast_1d(np.asarray(omega, dtype=complex))
        Kr, _ = self.reduced()
        Kr = Kr.toarray() if hasattr(Kr, "toarray") else np.asarray(Kr)
        out = (np.zeros((w.size,) + Kr.shape, complex) if derivative
               else np.broadcast_to(Kr, (w.size,) + Kr.shape).astype(complex))
        for P, s in self.law_projections():
            cols, blk = _support_block(P, s.dmatrix(w) if derivative else s.matrix(w))
            out[:, cols[:, None], cols[None, :]] += blk
        return out

    def static_support_stiffness(self) -> Any:
        """Support stiffness at ``omega = 0`` on all DOFs (constant supports plus ``k*(0)`` of the laws)."""
        if not self.law_supports:
            return self.K_supports
        Ks = self.K_supports.toarray() if hasattr(self.K_supports, "toarray") else np.array(self.K_supports)
        for d, s in self.law_supports:
            Ks[np.ix_(d, d)] += s.matrix(np.zeros(1))[0]
        return Ks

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
        self, *legacy, n_modes: int | None = None, f_max: float | None = None, n: int | None = None,
        **law_options: Any,
    ) -> FEModes:
        """Complex modes (see :func:`fe_modes`); ``n`` and the positional ``(n_modes, f_max)`` are old forms.

        ``law_options`` (``method``, ``omega_ref``, ``rtol``, ``max_iter``) go to
        :func:`law_modes` for frequency-dependent supports.
        """
        kw = _count_arguments("FEModel.modes", legacy, ("n_modes", "f_max"), {"n_modes": n_modes, "f_max": f_max}, n)
        return _modes_of_model(self, kw["n_modes"], kw["f_max"], **law_options)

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


def _support_block(P: np.ndarray, Ks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``P^T K_s P`` restricted to the reduced DOFs it touches: ``(cols, (n, k, k) block)``.

    ``P = T[dofs, :]`` (3, N_r) has few non-zero columns (the node's reduced DOFs),
    so the per-line cost is ``n k^2`` instead of ``n N_r^2``.
    """
    cols = np.flatnonzero(np.any(P != 0, axis=0))
    Pc = P[:, cols]
    return cols, np.einsum("ai,fab,bj->fij", Pc, Ks, Pc)




def _modes_of_model(model: FEModel, n: int | None, f_max: float | None, **law_options: Any) -> FEModes:
    if model.law_supports:
        return law_modes(model, n, f_max, **law_options)
    if law_options:
        raise ModelError(f"{sorted(law_options)} apply to frequency-dependent supports only")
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
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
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
        laws = model.law_projections() if model.law_supports else []
        # frequency-dependent supports: K_s(omega) at every line at once, (n_f, 3, 3) per support
        Ks_lines = [_support_block(P, s.matrix(omega)) for P, s in laws]
        K0 = Kr + sum((P.T @ s.matrix(np.zeros(1))[0] @ P for P, s in laws), np.zeros_like(Kr))
        if exp_window_tau is None and np.any(omega == 0.0) and np.linalg.cond(K0) > 1e-3 / np.finfo(float).eps:
            raise DataError(
                "the stiffness matrix is singular (rigid-body freedom), so the response at f = 0 Hz "
                "is unbounded; start the frequency axis above 0 Hz"
            )
        out = np.empty((f.size, xr.size, xf.size), complex)
        chunk = max(1, int(2_000_000 // (Nr * Nr)))
        for a in range(0, f.size, chunk):  # chunks of frequency lines bound the memory
            w2 = omega[a : a + chunk] ** 2
            Z = Kr[None, :, :] - w2[:, None, None] * Mr[None, :, :]
            for cols, blk in Ks_lines:  # the few reduced DOFs a support touches
                Z[:, cols[:, None], cols[None, :]] += blk[a : a + chunk]
            try:
                X = np.linalg.solve(Z, np.broadcast_to(Fr, (w2.size,) + Fr.shape))
            except np.linalg.LinAlgError:
                raise DataError(
                    "dynamic stiffness is singular at a frequency line (f = 0 Hz on a free beam?)"
                ) from None
            out[a : a + chunk] = np.einsum("oi,fij->foj", Sr, X)
        return out * fac[:, None, None]
    if method == "modal":
        if model.law_supports:
            # exact for augmentable laws (every state mode); an approximation otherwise
            fn = augmented_modal_frf if _can_augment(model) else nonlinear_modal_frf
            H = fn(model, omega, np.asarray(Fr, float), np.asarray(Sr, float), n_modes)
            return H * fac[:, None, None]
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
    **law_options: Any,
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
    **law_options
        For frequency-dependent supports: ``method`` ("auto", "augment",
        "iterate"), ``omega_ref`` [rad/s], ``rtol``, ``max_iter`` of :func:`law_modes`.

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
    return FEModel(system, n_el).modes(n_modes=kw["n_modes"], f_max=kw["f_max"], **law_options)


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
        over frequency); frequency-dependent supports enter as
        ``K(omega) = K_beam + sum_s P_s^T K_s(omega) P_s`` with ``K_s`` evaluated
        at every line at once (at ``omega - i/tau`` with the window).
        ``"modal"``: superposition of ``n_modes`` complex
        modes with the plain-transpose normalisation (all modes: equal to
        direct to rounding).  With support laws: Maxwell / viscous /
        hysteretic laws expand over every state mode of the augmentation
        (:func:`augmented_modal_frf`, exact); other laws use the nonlinear
        eigenproblem's residues (:func:`nonlinear_modal_frf`, an approximation).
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
