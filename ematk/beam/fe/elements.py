"""Discretisation of the FE beam model: element matrices, mesh, assembly, constraints, interpolation.

Two-node, six-DOF elements (linear rod plus cubic Hermite Euler-Bernoulli beam,
consistent mass), the mesh with nodes at the required points, the global
assembly of beam and support matrices, the null-space basis of the ideal
constraints and the shape-function interpolation of nodal vectors to points.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...errors import DataError, ModelError


def rod_element(E: float, rho: float, A: float, le: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of a 2-node rod element (Eqs. 38-39).

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    rho : float
        Density [kg/m^3].
    A : float
        Cross-section area [m^2].
    le : float
        Element length [m].

    Returns
    -------
    K, M : ndarray, shape (2, 2)
        Stiffness [N/m] and mass [kg] on ``[u_1, u_2]``.
    """
    K = E * A / le * np.array([[1.0, -1.0], [-1.0, 1.0]])
    M = rho * A * le / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return K, M


def beam_element(E: float, rho: float, A: float, I: float, le: float) -> tuple[np.ndarray, np.ndarray]:  # noqa: E741
    """Stiffness and consistent translational mass of an Euler beam element (Eqs. 40-41).

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    rho : float
        Density [kg/m^3].
    A : float
        Cross-section area [m^2].
    I : float
        Second moment of area of the bending direction [m^4].
    le : float
        Element length [m].

    Returns
    -------
    K, M : ndarray, shape (4, 4)
        Stiffness and mass on ``[w_1, theta_1, w_2, theta_2]`` (SI units:
        N/m, N, N m/rad ... and kg, kg m, kg m^2).
    """
    L = le
    K = E * I / L**3 * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    M = rho * A * L / 420.0 * np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L**2, 13 * L, -3 * L**2],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
        ]
    )
    return K, M


_ROD_IDX = np.array([0, 3])


_BEAM_IDX = np.array([1, 2, 4, 5])


def element_matrices(
    E: float, rho: float, A: float, I: float, le: float  # noqa: E741
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Six-DOF rod + beam element on ``[u1, w1, theta1, u2, w2, theta2]``.

    Parameters
    ----------
    E, rho, A, I, le : float
        Young's modulus [Pa], density [kg/m^3], area [m^2], second moment of
        area [m^4], element length [m].

    Returns
    -------
    K_axial, K_bending, M_axial, M_bending : ndarray, shape (6, 6)
        Axial and bending parts of stiffness and mass (the element matrices
        are ``K_axial + K_bending`` and ``M_axial + M_bending``).
    """
    kr, mr = rod_element(E, rho, A, le)
    kb, mb = beam_element(E, rho, A, I, le)
    Ka = np.zeros((6, 6))
    Ma = np.zeros((6, 6))
    Kb = np.zeros((6, 6))
    Mb = np.zeros((6, 6))
    Ka[np.ix_(_ROD_IDX, _ROD_IDX)] = kr
    Ma[np.ix_(_ROD_IDX, _ROD_IDX)] = mr
    Kb[np.ix_(_BEAM_IDX, _BEAM_IDX)] = kb
    Mb[np.ix_(_BEAM_IDX, _BEAM_IDX)] = mb
    return Ka, Kb, Ma, Mb


def mesh_nodes(L: float, n_elements: int, required: Sequence[float] = (), tol: float = 1e-9) -> np.ndarray:
    """Node coordinates of a mesh with nodes at 0, L and every required point.

    The beam is cut at the required points into segments; elements are
    allotted to segments in proportion to their length (at least one each,
    largest-remainder rounding), so the mesh is as uniform as the required
    points allow.  With no interior points the mesh is uniform.

    Parameters
    ----------
    L : float
        Beam length [m].
    n_elements : int
        Wanted number of elements [-]; raised to the number of segments if
        smaller.
    required : sequence of float
        Positions [m] in ``[0, L]`` that must be nodes (supports, force and
        response points).
    tol : float
        Points closer than ``tol * L`` are merged [-].

    Returns
    -------
    ndarray, shape (n_nodes,)
        Increasing node coordinates [m].
    """
    if n_elements < 1:
        raise ModelError(f"n_elements must be >= 1, got {n_elements}")
    pts = np.asarray(list(required), dtype=float).reshape(-1)
    if np.any(pts < -tol * L) or np.any(pts > L * (1 + tol)):
        raise ModelError(f"mesh points must lie on the beam [0, {L}] m, got {pts.tolist()}")
    cuts = np.unique(np.concatenate([[0.0, L], np.clip(pts, 0.0, L)]))
    keep = np.concatenate([[True], np.diff(cuts) > tol * L])
    cuts = cuts[keep]
    cuts[-1] = L
    seg = np.diff(cuts)
    n_seg = seg.size
    n_el = max(int(n_elements), n_seg)
    ideal = seg / L * n_el
    counts = np.maximum(1, np.floor(ideal).astype(int))
    while counts.sum() < n_el:
        # give the next element to the segment with the longest elements
        counts[np.argmax(seg / counts)] += 1
    while counts.sum() > n_el:
        cand = np.where(counts > 1)[0]
        counts[cand[np.argmin((seg / counts)[cand])]] -= 1
    nodes = [np.linspace(cuts[i], cuts[i + 1], counts[i] + 1)[:-1] for i in range(n_seg)]
    return np.concatenate(nodes + [[L]])


def assemble(
    x_nodes: np.ndarray, E: float, rho: float, A: float, I: float, sparse: bool = False  # noqa: E741
) -> tuple[Any, Any, Any, Any]:
    """Assemble the free beam's global matrices.

    Parameters
    ----------
    x_nodes : ndarray, shape (n_nodes,)
        Increasing node coordinates [m].
    E, rho, A, I : float
        Young's modulus [Pa], density [kg/m^3], area [m^2], second moment of
        area [m^4].
    sparse : bool
        Return ``scipy.sparse`` CSR matrices instead of dense arrays.

    Returns
    -------
    K_axial, K_bending, M_axial, M_bending : ndarray or sparse, shape (N, N)
        Real global matrices, ``N = 3 n_nodes``.
    """
    import scipy.sparse as sp

    x = np.asarray(x_nodes, dtype=float)
    le = np.diff(x)
    if le.size == 0 or np.any(le <= 0):
        raise ModelError("mesh node coordinates must be strictly increasing")
    n_el = le.size
    N = 3 * x.size
    Ka1, Kb1, Ma1, Mb1 = element_matrices(1.0, 1.0, 1.0, 1.0, 1.0)
    # rotational DOFs carry one power of the element length in each index
    rot = np.array([0, 0, 1, 0, 0, 1])
    pw = (rot[:, None] + rot[None, :]).astype(float)
    L3 = le[:, None, None]
    mats = (
        (E * A) * Ka1[None] / L3,
        (E * I) * Kb1[None] * L3 ** (pw[None] - 3.0),
        (rho * A) * Ma1[None] * L3,
        (rho * A) * Mb1[None] * L3 ** (pw[None] + 1.0),
    )
    idx = 3 * np.arange(n_el)[:, None] + np.arange(6)[None, :]
    rows = np.repeat(idx[:, :, None], 6, axis=2).ravel()
    cols = np.repeat(idx[:, None, :], 6, axis=1).ravel()
    out = []
    for Me in mats:
        G = sp.coo_matrix((Me.ravel(), (rows, cols)), shape=(N, N)).tocsr()
        out.append(G if sparse else G.toarray())
    return out[0], out[1], out[2], out[3]


def constraint_basis(n_dof: int, constraints: Sequence[tuple[int, np.ndarray]], sparse: bool = False) -> Any:
    """Null-space basis ``T`` of linear homogeneous DOF constraints.

    Parameters
    ----------
    n_dof : int
        Number of global DOFs [-].
    constraints : sequence of (node_index, C)
        ``C`` (m, 3) real: the constraint ``C @ [u, w, theta]_node = 0``.
    sparse : bool
        Return a ``scipy.sparse`` CSR matrix instead of a dense array.

    Returns
    -------
    ndarray or sparse, shape (n_dof, n_dof - n_constraints)
        Real matrix with orthonormal columns; ``q = T q_r`` satisfies every
        constraint exactly.  Columns follow the DOF order (banded structure
        is kept).
    """
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    import scipy.sparse as sp

    rows = []
    for node, C in constraints:
        C = np.atleast_2d(np.asarray(C, dtype=float))
        if C.shape[1] != 3:
            raise ModelError(f"constraint matrix must have 3 columns, got shape {C.shape}")
        if C.shape[0]:
            rows.append((int(node), C))
    if not rows:
        T = sp.identity(n_dof, format="csr")
        return T if sparse else T.toarray()
    touched = np.unique(np.concatenate([3 * node + np.arange(3) for node, _ in rows]))
    G = np.zeros((sum(C.shape[0] for _, C in rows), touched.size))
    r = 0
    for node, C in rows:
        cols = np.searchsorted(touched, 3 * node + np.arange(3))
        G[r : r + C.shape[0], cols] = C
        r += C.shape[0]
    free = np.setdiff1d(np.arange(n_dof), touched)
    Ns = sla.null_space(G)
    Ns[np.abs(Ns) < 1e-15] = 0.0
    # order the columns by their first DOF so that T^T K T stays banded
    first = np.concatenate([free, touched[np.argmax(np.abs(Ns) > 0, axis=0)] if Ns.size else np.zeros(0, int)])
    order = np.argsort(first, kind="stable")
    colpos = np.empty(order.size, int)
    colpos[order] = np.arange(order.size)
    nz_r, nz_c = np.nonzero(Ns)
    ri = np.concatenate([free, touched[nz_r]])
    ci = np.concatenate([colpos[: free.size], colpos[free.size + nz_c]])
    vi = np.concatenate([np.ones(free.size), Ns[nz_r, nz_c]])
    T = sp.coo_matrix((vi, (ri, ci)), shape=(n_dof, order.size)).tocsr()
    return T if sparse else T.toarray()


def interpolation_matrix(x_nodes: np.ndarray, x: Any) -> np.ndarray:
    """Shape-function matrices mapping nodal DOFs to ``u, w, dw/dx`` at points.

    Parameters
    ----------
    x_nodes : ndarray, shape (n_nodes,)
        Node coordinates [m].
    x : array_like, shape (n_x,)
        Evaluation points [m] in ``[x_nodes[0], x_nodes[-1]]``.

    Returns
    -------
    ndarray, shape (3, n_x, 3 n_nodes)
        Rows for ``u`` (linear), ``w`` (cubic Hermite) and ``dw/dx``.
    """
    xn = np.asarray(x_nodes, dtype=float)
    x = np.atleast_1d(np.asarray(x, dtype=float))
    L = xn[-1]
    if np.any(x < xn[0] - 1e-9 * L) or np.any(x > L * (1 + 1e-9)):
        raise DataError(f"points must lie on the beam [0, {L}] m")
    e = np.clip(np.searchsorted(xn, x, side="right") - 1, 0, xn.size - 2)
    le = xn[e + 1] - xn[e]
    s = np.clip((x - xn[e]) / le, 0.0, 1.0)
    n_x = x.size
    out = np.zeros((3, n_x, 3 * xn.size))
    r = np.arange(n_x)
    d1 = 3 * e
    d2 = 3 * (e + 1)
    out[0, r, d1] = 1 - s
    out[0, r, d2] = s
    h1 = 1 - 3 * s**2 + 2 * s**3
    h2 = le * (s - 2 * s**2 + s**3)
    h3 = 3 * s**2 - 2 * s**3
    h4 = le * (-(s**2) + s**3)
    out[1, r, d1 + 1] = h1
    out[1, r, d1 + 2] = h2
    out[1, r, d2 + 1] = h3
    out[1, r, d2 + 2] = h4
    out[2, r, d1 + 1] = (-6 * s + 6 * s**2) / le
    out[2, r, d1 + 2] = 1 - 4 * s + 3 * s**2
    out[2, r, d2 + 1] = (6 * s - 6 * s**2) / le
    out[2, r, d2 + 2] = -2 * s + 3 * s**2
    return out


def assemble_theory(
    x_nodes: np.ndarray, beam: Any, theory: Any, sparse: bool = False
) -> tuple[Any, Any, Any, Any]:
    """Assemble the free beam's global matrices for a :class:`~ematk.beam.theory.BeamTheory`.

    Euler theory is :func:`assemble` (unchanged arithmetic); otherwise the
    interdependent-interpolation Timoshenko element
    (:func:`ematk.beam.timoshenko_fe.timoshenko_element_matrices`) with
    ``G = theory.G(E)``, ``theory.kappa`` and the shear / rotary-inertia
    flags.  The third nodal DOF is then the section rotation ``psi``.

    Parameters
    ----------
    x_nodes : ndarray, shape (n_nodes,)
        Increasing node coordinates [m].
    beam : Beam
        ``E`` [Pa], ``rho`` [kg/m^3], ``A`` [m^2], ``I`` [m^4].
    theory : BeamTheory
        Beam theory.
    sparse : bool
        Return ``scipy.sparse`` CSR matrices.

    Returns
    -------
    K_axial, K_bending, M_axial, M_bending : ndarray or sparse, shape (N, N)
        ``K_bending`` includes the shear strain energy, ``M_bending`` the rotary inertia.
    """
    if theory is None or theory.is_euler:
        return assemble(x_nodes, beam.E, beam.rho, beam.A, beam.I, sparse=sparse)
    import scipy.sparse as sp

    from ..timoshenko_fe import timoshenko_element_matrices

    x = np.asarray(x_nodes, dtype=float)
    le = np.diff(x)
    if le.size == 0 or np.any(le <= 0):
        raise ModelError("mesh node coordinates must be strictly increasing")
    n_el = le.size
    N = 3 * x.size
    G = theory.G(beam.E)
    # the element matrices depend on le through Phi: evaluate once per distinct length (few in a mesh)
    uniq, inv = np.unique(np.round(le / le.max(), 13), return_inverse=True)
    per = [timoshenko_element_matrices(beam.E, G, beam.rho, beam.A, beam.I, theory.kappa,
                                       float(le[np.argmax(inv == j)]), theory.shear, theory.rotary_inertia)
           for j in range(uniq.size)]
    idx = 3 * np.arange(n_el)[:, None] + np.arange(6)[None, :]
    rows = np.repeat(idx[:, :, None], 6, axis=2).ravel()
    cols = np.repeat(idx[:, None, :], 6, axis=1).ravel()
    out = []
    for part in range(4):
        stack = np.stack([p[part] for p in per])[inv]  # (n_el, 6, 6)
        Gm = sp.coo_matrix((stack.ravel(), (rows, cols)), shape=(N, N)).tocsr()
        out.append(Gm if sparse else Gm.toarray())
    return out[0], out[1], out[2], out[3]
