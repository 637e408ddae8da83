"""Nodal dynamic stiffness model of a supported beam (exact dynamic stiffness method).

Nodes at the beam ends, the supports and the requested force / response points; per segment the
exact member dynamic stiffness of :mod:`ematk.beam.dsm.member` (bending of the system's
:class:`~ematk.beam.theory.BeamTheory` plus the axial bar) on ``[u, w, psi]`` per node (``psi`` =
``dw/dx`` for Euler theory, the section rotation for Timoshenko), assembled into ``D(omega)``
``(n_f, N, N)``; supports add their 3x3 matrices (constant ``Support.K``, or ``matrix(omega)`` of a
frequency-dependent support for all lines at once), ideal constraints border the matrix with their
rows (Lagrange multipliers).  Everything is non-dimensional: displacements ``[u/L, w/L, psi]``,
forces ``(L/EI) [L f_u, L f_w, M]``, ``sh = rho A omega^2 L^4 / EI``.

The receptance (:func:`receptance`, through ``_block_receptance``) is solved in the fused compiled
kernel :func:`ematk.beam.dsm.fast.nodal_solve_lines` (member matrices of the members not cached,
assembly, constraint frames and the twisted block solve per line; ``_FUSED``); with
``solve._USE_KERNEL = False`` the numpy path (:func:`block_arrays`,
:func:`ematk.beam.dsm.solve.block_solve_numpy`) is the reference.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field

import numpy as np

from ...errors import DataError, ModelError
from ..system import BeamSystem, _is_law_support
from .member import axial_stiffness, bending_stiffness

_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class NodalModel:
    """Nodes, segments and scaled supports of a system for the dynamic stiffness method."""

    system: BeamSystem
    xh: np.ndarray  # scaled node positions (n_nodes,)
    ell: np.ndarray  # scaled segment lengths (n_seg,)
    K_const: np.ndarray  # scaled constant support matrices per node (n_nodes, 3, 3)
    varying: tuple  # ((node, support), ...) frequency-dependent supports
    C_rows: np.ndarray  # scaled orthonormal constraint rows (m, N) on the nodal unknowns
    Q: tuple  # per node: None, or (Q (3, 3) orthogonal, m): last m columns span the constraint rows
    f_seg: np.ndarray  # shear flexibility EI F / l^2 per segment
    rho_seg: np.ndarray  # rotary ratio I / (A l^2) per segment (0 without rotary inertia)
    alpha: float  # A L^2 / I
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_nodes(self) -> int:
        return int(self.xh.size)

    @property
    def n_dof(self) -> int:
        return 3 * self.n_nodes

    @property
    def n_unknowns(self) -> int:
        return self.n_dof + int(self.C_rows.shape[0])

    def node(self, x: float) -> int:
        """Index of the node at ``x`` [m]."""
        return int(np.argmin(np.abs(self.xh - float(x) / self.system.beam.L)))

    @property
    def scale_q(self) -> np.ndarray:
        L = self.system.beam.L
        return np.array([L, L, 1.0])


def _scaled_matrix(system: BeamSystem, K: np.ndarray) -> np.ndarray:
    beam = system.beam
    Sq = np.array([beam.L, beam.L, 1.0])
    return (beam.L / beam.EI) * (Sq[..., :, None] * K * Sq[..., None, :])


def nodal_model(system: BeamSystem, extra_x=()) -> NodalModel:
    """:class:`NodalModel` of ``system`` with extra nodes at ``extra_x`` [m]."""
    beam = system.beam
    L = beam.L
    xs = [0.0, 1.0] + [s.x / L for s in system.supports] + [float(x) / L for x in np.ravel(extra_x)]
    nodes: list[float] = []
    for x in sorted(xs):
        if x < -_TOL or x > 1 + _TOL:
            raise DataError(f"position {x * L} m lies outside the beam [0, {L}] m")
        x = min(max(x, 0.0), 1.0)
        if not nodes or x - nodes[-1] > _TOL:
            nodes.append(x)
    xh = np.array(nodes)
    n = xh.size
    Kc = np.zeros((n, 3, 3), complex)
    varying = []
    rows: list[list[np.ndarray]] = [[] for _ in range(n)]
    Sq = np.array([L, L, 1.0])
    for s in system.supports:
        j = int(np.argmin(np.abs(xh - s.x / L)))
        if _is_law_support(s):
            varying.append((j, s))
        else:
            Kc[j] += _scaled_matrix(system, np.asarray(s.K))
        for c in np.asarray(s.C, float):
            rows[j].append(c * Sq)
    # per node: orthonormal constraint rows (scaled unknowns) and the frame Q = [T, C^T]
    Qs = []
    C_list = []
    for j in range(n):
        if not rows[j]:
            Qs.append(None)
            continue
        _, sv, vt = np.linalg.svd(np.array(rows[j]))
        mj = int(np.sum(sv > 1e-12 * sv.max()))
        Qs.append((np.vstack([vt[mj:], vt[:mj]]).T.copy(), mj))
        for c in vt[:mj]:
            row = np.zeros(3 * n)
            row[3 * j : 3 * j + 3] = c
            C_list.append(row)
    C_rows = np.array(C_list) if C_list else np.zeros((0, 3 * n))
    ell = np.diff(xh)
    th = system.theory
    lseg = ell * L
    f_seg = beam.EI * th.shear_flexibility(beam) / lseg**2
    rho_seg = (beam.I / (beam.A * lseg**2)) if th.rotary_inertia else np.zeros_like(lseg)
    return NodalModel(system, xh, ell, Kc, tuple(varying), C_rows, tuple(Qs), np.asarray(f_seg, float),
                      np.asarray(rho_seg, float), beam.A * L * L / beam.I)


def sh_of(system: BeamSystem, omega: np.ndarray) -> np.ndarray:
    """``sh = rho A omega^2 L^4 / EI`` [-] for angular frequencies ``omega`` [rad/s] (complex allowed)."""
    beam = system.beam
    return np.asarray(omega, complex) ** 2 * (beam.mu * beam.L**4 / beam.EI)


def member_matrices(model: NodalModel, sh: np.ndarray) -> np.ndarray:
    """Scaled 6x6 member matrices on ``[u1, w1, psi1, u2, w2, psi2]``, shape (n_f, n_seg, 6, 6)."""
    return np.ascontiguousarray(np.transpose(member_blocks(model, sh), (3, 2, 0, 1)))


def assemble(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Bordered scaled nodal matrix ``[[D, C^T], [C, 0]]`` at every ``omega`` [rad/s], (n_f, N + m, N + m).

    Frequency-dependent supports are evaluated at the same (possibly complex) ``omega``.
    """
    omega = np.asarray(omega, complex).ravel()
    nf = omega.size
    N = model.n_dof
    Nt = model.n_unknowns
    D = np.zeros((nf, Nt, Nt), complex)
    Me = member_matrices(model, sh_of(model.system, omega))
    for k in range(model.ell.size):
        D[:, 3 * k : 3 * k + 6, 3 * k : 3 * k + 6] += Me[:, k]
    for j in range(model.n_nodes):
        if np.any(model.K_const[j]):
            D[:, 3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += model.K_const[j]
    for j, s in model.varying:
        Ks = np.asarray(s.matrix(omega), complex).reshape(nf, 3, 3)
        D[:, 3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += _scaled_matrix(model.system, Ks)
    m = model.C_rows.shape[0]
    if m:
        D[:, N:, :N] = model.C_rows
        D[:, :N, N:] = model.C_rows.T
    return D


def _seg_params(system: BeamSystem, ell: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shear flexibility ``EI F / l^2`` and rotary ratio ``I / (A l^2)`` of members of scaled lengths ``ell``."""
    beam, th = system.beam, system.theory
    lseg = np.asarray(ell, float) * beam.L
    f_seg = beam.EI * th.shear_flexibility(beam) / lseg**2
    rho_seg = (beam.I / (beam.A * lseg**2)) if th.rotary_inertia else np.zeros_like(lseg)
    return np.asarray(f_seg, float) * np.ones_like(lseg), np.asarray(rho_seg, float)


#: Member matrices of recent calls: they depend on the beam, the theory, the member lengths and the
#: lines only, not on the supports, so an updating loop that varies support parameters at fixed
#: lines reuses them (read-only arrays; a few entries of a few MB each).
_MEMBER_CACHE: collections.OrderedDict = collections.OrderedDict()
_MEMBER_CACHE_MAX = 6
_CACHE_MIN_LINES = 64
#: The same per member (6, 6, n_f): a fit that moves the supports changes the members next to them
#: only; the others (between fixed force / response points) are reused.
_SEGMENT_CACHE: collections.OrderedDict = collections.OrderedDict()
_SEGMENT_CACHE_MAX = 48


def member_blocks(model: NodalModel, sh: np.ndarray, ell: np.ndarray | None = None) -> np.ndarray:
    """Scaled 6x6 member matrices, lines last: shape (6, 6, n_seg, n_f) (read-only, cached).

    ``ell``: other scaled member lengths (default the model's segments).
    """
    sh = np.asarray(sh, complex).ravel()
    if ell is None:
        ell, f_seg, rho_seg = model.ell, model.f_seg, model.rho_seg
    else:
        ell = np.asarray(ell, float)
        f_seg, rho_seg = _seg_params(model.system, ell)
    if sh.size < _CACHE_MIN_LINES:  # few lines (Newton steps, single lines): cheap, not cached
        return _member_blocks(model, sh, ell, f_seg, rho_seg)
    beam = model.system.beam
    base = (beam.E, beam.rho, beam.L, beam.A, beam.I, tuple(sorted(model.system.theory.to_dict().items())))
    shb = sh.tobytes()
    ell = np.asarray(ell, float)
    key = (base, ell.tobytes(), shb)
    hit = _MEMBER_CACHE.get(key)
    if hit is not None:
        _MEMBER_CACHE.move_to_end(key)
        return hit
    f_seg = np.broadcast_to(np.asarray(f_seg, float), ell.shape)
    rho_seg = np.broadcast_to(np.asarray(rho_seg, float), ell.shape)
    keys = [(base, float(v), float(fs), float(rs), shb) for v, fs, rs in zip(ell, f_seg, rho_seg)]
    parts: list = [_SEGMENT_CACHE.get(k) for k in keys]
    miss = [j for j, p in enumerate(parts) if p is None]
    if miss:
        new = _member_blocks(model, sh, ell[miss], f_seg[miss], rho_seg[miss])
        for i, j in enumerate(miss):
            blk = np.ascontiguousarray(new[:, :, i])
            blk.setflags(write=False)
            parts[j] = blk
            _SEGMENT_CACHE[keys[j]] = blk
        while len(_SEGMENT_CACHE) > _SEGMENT_CACHE_MAX:
            _SEGMENT_CACHE.popitem(last=False)
    for k in keys:
        if k in _SEGMENT_CACHE:
            _SEGMENT_CACHE.move_to_end(k)
    out = np.stack(parts, axis=2) if parts else np.zeros((6, 6, 0, sh.size), complex)
    out.setflags(write=False)
    _MEMBER_CACHE[key] = out
    while len(_MEMBER_CACHE) > _MEMBER_CACHE_MAX:
        _MEMBER_CACHE.popitem(last=False)
    return out


def _member_blocks(model: NodalModel, sh: np.ndarray, ell: np.ndarray, f_seg, rho_seg) -> np.ndarray:
    nf, ns = sh.size, ell.size
    Om = (ell[:, None] ** 4 * sh[None, :]).ravel()
    Db = bending_stiffness(Om, np.repeat(f_seg, nf), np.repeat(rho_seg, nf)).reshape(4, 4, ns, nf)
    c = 1.0 / ell
    one = np.ones_like(c)
    rowf = np.stack([c * c, c, c * c, c])  # (4, ns)
    colf = np.stack([c, one, c, one])
    Db = Db * (rowf[:, None, :] * colf[None, :, :])[..., None]
    x = np.sqrt(sh[None, :] / model.alpha) * ell[:, None]
    a, b = axial_stiffness(x)
    ka = (model.alpha / ell)[:, None]
    out = np.zeros((6, 6, ns, nf), complex)
    bi = (1, 2, 4, 5)
    for r_, i in enumerate(bi):
        for c_, k in enumerate(bi):
            out[i, k] = Db[r_, c_]
    out[0, 0] = out[3, 3] = ka * a
    out[0, 3] = out[3, 0] = ka * b
    return out


def interior_responses(model: NodalModel, omega: np.ndarray, X: np.ndarray, xr: np.ndarray) -> np.ndarray:
    """Scaled ``[u, w, psi]`` at interior points ``xr`` [m] from the nodal solution, by condensation.

    A point inside segment ``(a, b)`` splits it into members of lengths ``x - a`` and ``b - x``;
    its displacement is ``q = -S^-1 (D_xa q_a + D_xb q_b)`` with ``S`` their joint stiffness
    (no load there).  Local, so a point close to a node is as accurate as the node itself.

    Parameters
    ----------
    X : ndarray (n_f, N, k)
        Scaled nodal solution (``k`` load cases).

    Returns
    -------
    ndarray (n_f, n_points, 3, k)
    """
    from .solve import _inv3, _mm

    L = model.system.beam.L
    xh = np.asarray(xr, float) / L
    seg = np.clip(np.searchsorted(model.xh, xh, side="right") - 1, 0, model.ell.size - 1)
    l1 = xh - model.xh[seg]
    l2 = model.xh[seg + 1] - xh
    sh = sh_of(model.system, omega)
    Me = member_blocks(model, sh, np.concatenate([l1, l2]))
    npt = xh.size
    out = np.empty((omega.size, npt, 3, X.shape[-1]), complex)
    Xl = np.moveaxis(X, 0, -1)  # (N, k, n_f)
    for p in range(npt):
        A, B = Me[:, :, p], Me[:, :, npt + p]
        S = A[3:, 3:] + B[:3, :3]
        Si, _ = _inv3(S)
        ka, kb = 3 * seg[p], 3 * seg[p] + 3
        r = _mm(A[3:, :3], Xl[ka : ka + 3]) + _mm(B[:3, 3:], Xl[kb : kb + 3])
        out[:, p] = np.moveaxis(-_mm(Si, r), -1, 0)
    return out


def blocks(model: NodalModel, omega: np.ndarray) -> tuple[list, list]:
    """Diagonal and upper blocks (3, 3, n_f) of the scaled nodal matrix in the constraint frames ``Q``.

    Constrained coordinates (the last ``m`` of a node's ``Q`` frame) carry an identity row and
    column (their unknowns are zero).
    """
    D, U = block_arrays(model, omega)
    return list(D), list(U)


def block_arrays(model: NodalModel, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`blocks` as two stacked arrays: diagonal (n_nodes, 3, 3, n_f), upper (n_nodes - 1, 3, 3, n_f)."""
    omega = np.asarray(omega, complex).ravel()
    nf = omega.size
    Me = member_blocks(model, sh_of(model.system, omega))
    nn, ns = model.n_nodes, model.ell.size
    D = np.zeros((nn, 3, 3, nf), complex)
    D[1:] += np.moveaxis(Me[3:, 3:], 2, 0)  # member j - 1 ends at node j
    D[:ns] += np.moveaxis(Me[:3, :3], 2, 0)  # member j starts at node j
    kc = model._cache.get("k_nodes")
    if kc is None:
        kc = model._cache["k_nodes"] = np.flatnonzero(np.any(model.K_const != 0, axis=(1, 2)))
    if kc.size:
        D[kc] += model.K_const[kc][..., None]
    for j, s in model.varying:
        Ks = np.asarray(s.matrix(omega), complex).reshape(nf, 3, 3)
        D[j] += np.moveaxis(_scaled_matrix(model.system, Ks), 0, -1)
    U = np.ascontiguousarray(np.moveaxis(Me[:3, 3:], 2, 0))
    for j, Qm in enumerate(model.Q):
        if Qm is None:
            continue
        Q, mj = Qm
        D[j] = np.einsum("ai,abn,bk->ikn", Q, D[j], Q)
        D[j, 3 - mj:, :] = 0.0
        D[j, :, 3 - mj:] = 0.0
        for c in range(3 - mj, 3):
            D[j, c, c] = 1.0
        if j < ns:
            U[j] = np.einsum("ai,abn->ibn", Q, U[j])
            U[j, 3 - mj:] = 0.0
        if j > 0:
            U[j - 1] = np.einsum("abn,bk->akn", U[j - 1], Q)
            U[j - 1][:, 3 - mj:] = 0.0
    return D, U


#: Solve the nodal equations in the fused compiled kernel :func:`ematk.beam.dsm.fast.nodal_solve_lines`
#: (member matrices, assembly and block solve per line, lines first) when the kernel is on
#: (``solve._USE_KERNEL``); False: :func:`block_arrays` and :func:`.solve.block_solve_arrays` (the
#: path before it, kept for comparison).  Read at call time.
_FUSED = True


def _block_receptance(model: NodalModel, omega: np.ndarray, rhs: np.ndarray, ro: np.ndarray) -> np.ndarray:
    """Scaled nodal responses at rows ``ro`` (n_f, n_out, n_in) by the block solve (dense fallback)."""
    from . import solve

    if solve._USE_KERNEL and _FUSED:
        return _fused_receptance(model, omega, rhs, ro)
    nn = model.n_nodes
    D, U = block_arrays(model, omega)
    B = _frame_rhs(model, rhs)
    k = _meeting_node(model)
    if solve._USE_KERNEL:
        Xn, bad = solve.block_solve_arrays(D, U, B[..., None], k=k)  # (nn, 3, n_in, n_f)
    else:
        x, bad = solve.block_solve_numpy(list(D), list(U), list(B[..., None]), k=k)
        Xn = np.stack(x)
    for j in range(nn):
        if model.Q[j] is not None:
            Xn[j] = np.einsum("ia,akn->ikn", model.Q[j][0], Xn[j])
    X = Xn.reshape(3 * nn, Xn.shape[2], Xn.shape[3])  # (N, n_in, n_f)
    out = np.moveaxis(X[ro], -1, 0)  # (n_f, n_out, n_in)
    if bad.any():
        Xd = _solve(assemble(model, omega[bad]), rhs)
        out[bad] = Xd[:, ro, :]
    return out


def _frame_rhs(model: NodalModel, rhs: np.ndarray) -> np.ndarray:
    """Right-hand sides per node in the constraint frames (n_nodes, 3, n_in) (constrained rows zero)."""
    nn = model.n_nodes
    B = rhs[: 3 * nn].reshape(nn, 3, rhs.shape[1]).copy()
    for j in range(nn):
        if model.Q[j] is not None:
            Q, mj = model.Q[j]
            B[j] = Q.T @ B[j]
            B[j, 3 - mj:] = 0.0
    return B


def _meeting_node(model: NodalModel) -> int:
    """Where the two elimination sweeps meet: where the adjacent members are longest (see block_solve)."""
    ell = model.ell
    adj = np.minimum(np.concatenate([[np.inf], ell]), np.concatenate([ell, [np.inf]]))
    return int(np.argmax(adj))


def _fused_setup(model: NodalModel) -> tuple:
    """Per-model inputs of :func:`ematk.beam.dsm.fast.nodal_solve_lines` (cached on the model)."""
    hit = model._cache.get("fused")
    if hit is not None:
        return hit
    nn = model.n_nodes
    Q = np.zeros((nn, 3, 3))
    mq = np.zeros(nn, np.int64)
    for j, Qm in enumerate(model.Q):
        if Qm is not None:
            Q[j], mq[j] = Qm[0], Qm[1]
    vnode = np.array([j for j, _ in model.varying], np.int64)
    out = (np.ascontiguousarray(model.K_const, complex), vnode, Q, mq, _meeting_node(model),
           np.ascontiguousarray(model.f_seg * np.ones_like(model.ell), float),
           np.ascontiguousarray(model.rho_seg * np.ones_like(model.ell), float))
    model._cache["fused"] = out
    return out


def _members_lines_first(model: NodalModel, sh: np.ndarray, f_seg: np.ndarray, rho_seg: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, list | None, list | None]:
    """Member matrices (n_seg, n_f, 6, 6) for the fused kernel and the members it must compute.

    Returns ``(Me, todo, keys, slots)``: ``todo`` marks the members the kernel fills in; ``keys``
    their per-member cache keys and ``slots`` the list recording which member each row of ``Me``
    holds (``None`` below ``_CACHE_MIN_LINES`` lines: nothing cached).  ``Me`` is a workspace per
    beam, theory, member count and lines (in ``_MEMBER_CACHE``, tagged ``"lf"``): rows whose
    member is unchanged are reused in place, others come from ``_SEGMENT_CACHE`` (copies) or
    are computed; so a fit moving one support computes its two members and copies nothing else.
    """
    nf, ns = sh.size, model.ell.size
    if nf < _CACHE_MIN_LINES:
        return np.empty((ns, nf, 6, 6), complex), np.ones(ns, bool), None, None
    beam = model.system.beam
    base = ("lf", beam.E, beam.rho, beam.L, beam.A, beam.I, tuple(sorted(model.system.theory.to_dict().items())))
    shb = sh.tobytes()
    wkey = (base, ns, shb)
    ws = _MEMBER_CACHE.get(wkey)
    if ws is None:
        ws = _MEMBER_CACHE[wkey] = (np.empty((ns, nf, 6, 6), complex), [None] * ns)
        while len(_MEMBER_CACHE) > _MEMBER_CACHE_MAX:
            _MEMBER_CACHE.popitem(last=False)
    else:
        _MEMBER_CACHE.move_to_end(wkey)
    Me, slots = ws
    todo = np.zeros(ns, bool)
    keys = [(base, float(v), float(fs), float(rs), shb) for v, fs, rs in zip(model.ell, f_seg, rho_seg)]
    for j, kj in enumerate(keys):
        if slots[j] == kj:
            continue
        part = _SEGMENT_CACHE.get(kj)
        if part is None:
            todo[j] = True
            slots[j] = None  # filled by the kernel
        else:
            _SEGMENT_CACHE.move_to_end(kj)
            Me[j] = part
            slots[j] = kj
    return Me, todo, keys, slots


def _support_lines(model: NodalModel, omega: np.ndarray) -> np.ndarray:
    """Scaled matrices (n_var, n_f, 3, 3) of the frequency-dependent supports at ``omega`` [rad/s].

    A :class:`~ematk.beam.laws.LawSupport` with one transverse law and constant ``R`` is
    ``k_t(omega)`` times a constant matrix (:func:`ematk.beam.laws.support_matrices`); supports
    sharing a law (the opposing pair of :func:`ematk.beam.laws.law_setup`) evaluate it once.
    """
    from ..laws.supports import LawSupport

    nf = omega.size
    out = np.empty((len(model.varying), nf, 3, 3), complex)
    kt_of: dict = {}
    for v, (_, s) in enumerate(model.varying):
        if type(s) is LawSupport and s.longitudinal is None and s.rotational is None:
            kt = kt_of.get(id(s.transverse))
            if kt is None:
                kt = kt_of[id(s.transverse)] = np.asarray(s.transverse.k(omega), complex).reshape(nf)
            unit = _scaled_matrix(model.system, _law_unit(s.theta_deg, s.R))
            np.multiply(unit[None], kt[:, None, None], out=out[v])
        else:
            out[v] = _scaled_matrix(model.system, np.asarray(s.matrix(omega), complex).reshape(nf, 3, 3))
    return out


def _law_unit(theta_deg: float, R: float) -> np.ndarray:
    """``support_matrices(omega, law, theta_deg, R) / k_t(omega)`` (3, 3) (the same arithmetic)."""
    th = np.deg2rad(float(theta_deg))
    c, s = np.cos(th), np.sin(th)
    R = float(R)
    unit = np.zeros((3, 3), complex)
    unit[0, 0] = R * c * c + s * s
    unit[1, 1] = R * s * s + c * c
    unit[0, 1] = unit[1, 0] = (R - 1.0) * s * c
    return unit


def _fused_receptance(model: NodalModel, omega: np.ndarray, rhs: np.ndarray, ro: np.ndarray) -> np.ndarray:
    """:func:`_block_receptance` in the fused kernel (members, assembly, solve per line)."""
    from . import solve

    omega = np.asarray(omega, complex).ravel()
    nf = omega.size
    Kc, vnode, Q, mq, k, f_seg, rho_seg = _fused_setup(model)
    sh = sh_of(model.system, omega)
    Me, todo, keys, slots = _members_lines_first(model, sh, f_seg, rho_seg)
    Kv = _support_lines(model, omega)
    B = _frame_rhs(model, rhs)
    X, qmin = solve._kern().nodal_solve_lines(Me, todo, sh, model.ell, f_seg, rho_seg, float(model.alpha), Kc, Kv,
                                              vnode, Q, mq, B, k, 1, solve._REFINE_TOL)
    if keys is not None and todo.any():
        for j in np.flatnonzero(todo):
            slots[j] = keys[j]
            if _SEGMENT_CACHE_MAX > 0:
                part = Me[j].copy()
                part.setflags(write=False)
                _SEGMENT_CACHE[keys[j]] = part
        while len(_SEGMENT_CACHE) > _SEGMENT_CACHE_MAX:
            _SEGMENT_CACHE.popitem(last=False)
    out = X.reshape(nf, 3 * model.n_nodes, X.shape[-1])
    ro = np.asarray(ro)
    if not (ro.size == out.shape[1] and np.array_equal(ro, np.arange(ro.size))):
        out = out[:, ro, :]
    bad = ~(qmin > solve._PIVOT_TOL)
    if bad.any():
        Xd = _solve(assemble(model, omega[bad]), rhs)
        out[bad] = Xd[:, ro, :]
    return out


def _solve(D: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    # row equilibration (pivoting is not invariant to row scaling)
    r = 1.0 / np.maximum(np.abs(D).max(axis=2), 1e-300)
    try:
        return np.linalg.solve(D * r[:, :, None], rhs[None] * r[:, :, None])
    except np.linalg.LinAlgError as exc:
        raise ModelError(
            "the dynamic stiffness matrix is singular at one of the frequency lines "
            "(undamped system excited exactly at a natural frequency?)"
        ) from exc


def force_rhs(model: NodalModel, xf: np.ndarray, idf: np.ndarray) -> np.ndarray:
    """Scaled unit loads (N + m, n_in): force / moment ``idf[j]`` at node of ``xf[j]``."""
    beam = model.system.beam
    Sq = model.scale_q
    rhs = np.zeros((model.n_unknowns, xf.size), complex)
    idf = np.asarray(idf, int)
    rhs[3 * _nodes_of(model, xf) + idf, np.arange(xf.size)] = (beam.L / beam.EI) * Sq[idf]
    return rhs


def _nodes_of(model: NodalModel, x: np.ndarray) -> np.ndarray:
    """:meth:`NodalModel.node` of every position of ``x`` [m] (n,)."""
    x = np.asarray(x, float).ravel()
    return np.argmin(np.abs(model.xh[None, :] - x[:, None] / model.system.beam.L), axis=1)


def _rows_out(model: NodalModel, xr: np.ndarray, idr: np.ndarray) -> np.ndarray:
    return (3 * _nodes_of(model, xr) + np.asarray(idr, int)).astype(int)


def static_rigid(model: NodalModel) -> tuple[int, np.ndarray | None]:
    """Static nullity and the rigid-body accelerance limit ``A0`` (N, N) on the scaled nodal DOFs.

    The nullity counts eigenvalues of the symmetric real part of the constraint-reduced static
    stiffness below ``20 eps`` of the largest (as :mod:`ematk.beam.exact`).  ``A0`` is
    ``N_r (N_l^T M N_l)^-1 N_l^T`` with the consistent mass ``M`` (exact on rigid motions), such
    that the physical accelerance at ``f = 0`` is ``Sq_o Sq_i A0[o, i] / (rho A L^3)``.
    """
    hit = model._cache.get("rigid")
    if hit is not None:
        return hit
    N = model.n_dof
    D0 = assemble(model, np.zeros(1))[0]
    K = D0[:N, :N]
    C = model.C_rows
    if C.shape[0]:
        _, sv, vt = np.linalg.svd(C)
        T = vt[C.shape[0]:].T.conj()
    else:
        T = np.eye(N)
    Kr = T.T @ K @ T
    ev = np.linalg.eigvalsh(0.5 * (Kr + Kr.T).real)
    tol = 20 * np.finfo(float).eps * max(np.abs(ev).max(initial=0.0), 1e-300)
    n0 = int(np.sum(np.abs(ev) <= tol))
    if n0 == 0:
        out = (0, None)
    else:
        u, sv, vh = np.linalg.svd(Kr)
        Nr = T @ vh[-n0:].conj().T  # right null vectors (N, n0)
        Nl = T @ u[:, -n0:]  # left null vectors
        M = mass_matrix(model)
        G = np.linalg.inv(Nl.T @ M @ Nr)
        out = (n0, Nr @ G @ Nl.T)
    model._cache["rigid"] = out
    return out


def mass_matrix(model: NodalModel) -> np.ndarray:
    """Scaled consistent nodal mass (N, N) (IIE / Hermite element; exact on rigid motions)."""
    from ..timoshenko_fe import timoshenko_element

    system = model.system
    beam, th = system.beam, system.theory
    L = beam.L
    S = np.array([L, L, 1.0, L, L, 1.0])
    N = model.n_dof
    M = np.zeros((N, N))
    for k, le in enumerate(model.ell * L):
        _, Me = timoshenko_element(beam.E, th.G(beam.E), beam.rho, beam.A, beam.I, th.kappa, le,
                                   th.shear, th.rotary_inertia)
        M[3 * k : 3 * k + 6, 3 * k : 3 * k + 6] += S[:, None] * Me * S[None, :] / (beam.mu * L**3)
    return M


def receptance(system: BeamSystem, omega, xf, idf, xr, idr, diagonal: bool = False,
               static_lines: bool = True, kind_at_zero: str = "receptance") -> np.ndarray:
    """Receptance (n_f, n_out, n_in) [SI] by the dynamic stiffness method (or its diagonal (n_f, n_out)).

    Nodes at the ends, the supports and the force points; response points between nodes are
    recovered by local condensation (:func:`interior_responses`).

    Parameters
    ----------
    system : BeamSystem
        Any theory; constant, frequency-dependent or general supports.
    omega : array_like, shape (n_f,)
        Angular frequencies [rad/s], real or complex (window ``omega - i / tau``).
    xf, idf : ndarray
        Force positions [m] and directions (0 axial force, 1 transverse force, 2 moment).
    xr, idr : ndarray
        Response positions [m] and directions (0 ``u``, 1 ``w``, 2 ``psi``).
    diagonal : bool
        Only output ``o`` of input ``o`` (``xr == xf``).
    static_lines : bool
        Treat ``omega == 0`` lines of a system with rigid-body freedom: ``NaN`` receptance, or with
        ``kind_at_zero="accelerance"`` the rigid-body accelerance limit (then the returned value on
        those lines already is the accelerance).
    """
    omega = np.asarray(omega, complex).ravel()
    xf = np.asarray(xf, float).ravel()
    xr = np.asarray(xr, float).ravel()
    idf = np.broadcast_to(np.asarray(idf, int), xf.shape)
    idr = np.broadcast_to(np.asarray(idr, int), xr.shape)
    model = nodal_model(system, xf)
    L = system.beam.L
    Sq = model.scale_q
    rhs = force_rhs(model, xf, idf)
    at_node = np.min(np.abs(model.xh[None, :] - xr[:, None] / L), axis=1) <= _TOL
    sc = Sq[idr]
    shape = (omega.size, xr.size) if diagonal else (omega.size, xr.size, xf.size)
    out = np.empty(shape, complex)
    zero = omega == 0
    n0, A0 = (0, None)
    if static_lines and zero.any():
        n0, A0 = static_rigid(model)
    pos = ~zero if n0 else np.ones(omega.size, bool)

    def responses(om: np.ndarray, X: np.ndarray) -> np.ndarray:
        Y = np.empty((om.size, xr.size, xf.size), complex)
        if at_node.any():
            Y[:, at_node] = X[:, _rows_out(model, xr[at_node], idr[at_node]), :]
        if (~at_node).any():
            q = interior_responses(model, om, X[:, : model.n_dof], xr[~at_node])
            Y[:, ~at_node] = q[:, np.arange(q.shape[1]), idr[~at_node], :]
        Y *= sc[None, :, None]
        return np.diagonal(Y, axis1=1, axis2=2) if diagonal else Y

    if pos.all() and at_node.all():  # every line, every response at a node: its rows only, no masked copies
        Y = _block_receptance(model, omega, rhs, _rows_out(model, xr, idr))
        Y *= sc[None, :, None]
        return np.diagonal(Y, axis1=1, axis2=2).copy() if diagonal else Y
    if pos.any():
        if at_node.all():  # every response at a node: only its rows (no condensation pass)
            Y = _block_receptance(model, omega[pos], rhs, _rows_out(model, xr, idr))
            Y = Y * sc[None, :, None]
            out[pos] = np.diagonal(Y, axis1=1, axis2=2) if diagonal else Y
        else:
            out[pos] = responses(omega[pos], _block_receptance(model, omega[pos], rhs, np.arange(model.n_dof)))
    if n0:
        if kind_at_zero == "accelerance":
            beam = system.beam
            ci = _rows_out(model, xf, idf)
            X0 = (A0[:, ci] * Sq[idf][None, :] / (beam.mu * beam.L**3))[None]
            out[zero] = responses(np.zeros(1, complex), X0)[0]
        else:
            out[zero] = np.nan
    return out


def frf_lines(system: BeamSystem, f: np.ndarray, xf, xr, idf, idr, kind: str, tau, diagonal: bool) -> np.ndarray:
    """FRF of ``kind`` at lines ``f`` [Hz] (window ``tau`` [s] or None), as ``exact_frf_array`` returns it.

    Shape (n_f, n_out, n_in), or (n_f, n_out) with ``diagonal``.  Without a window, ``f = 0`` lines
    of a system with rigid-body freedom give ``NaN`` receptance / mobility and the rigid-body
    accelerance limit.
    """
    from .._harmonic import _apply_kind, _window_omega

    f = np.asarray(f, float)
    if tau is not None:
        omega = _window_omega(f, tau)
        R = receptance(system, omega, xf, idf, xr, idr, diagonal, static_lines=False)
        return _kind(R, omega, kind, diagonal, _apply_kind)
    omega = 2 * np.pi * f
    R = receptance(system, omega, xf, idf, xr, idr, diagonal, static_lines=True, kind_at_zero=kind)
    H = _kind(R, omega, kind, diagonal, _apply_kind)
    zero = f == 0
    if zero.any() and kind == "accelerance":
        model = nodal_model(system, np.ravel(xf))
        if static_rigid(model)[0]:
            H[zero] = R[zero]
    return H


def _kind(R, omega, kind, diagonal, apply_kind):
    if diagonal:
        return apply_kind(R[:, :, None], omega, kind)[:, :, 0]
    return apply_kind(R, omega, kind)
