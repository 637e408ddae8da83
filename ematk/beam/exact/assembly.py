"""Assembly of the global frequency matrix ``Theta(sh)`` and its ``sh``-derivative.

The reference (dense, block by block) assembly :func:`_assemble` used by the
FRF path; the fast paths of the eigen-solver (``Theta`` affine in the segment
features: dense maps, per-segment block maps, sparse triplets for the compiled
kernels); row equilibration, ``log det`` and ``tr(Theta^-1 dTheta/dsh)``; the
public :func:`frequency_matrix` and the paper's 6x6 :func:`paper_frequency_matrix`.
"""

from __future__ import annotations

import collections

import numpy as np

from ...errors import ModelError
from ..system import BeamSystem
from . import switch
from .basis import (
    _NF,
    _NFS,
    _end_rows,
    _fast_dtype,
    _feature_maps,
    _features,
    _kind_for,
    _kq,
    _series_features,
    _series_maps,
)
from .layout import (
    _LAYOUTS_MAX,
    _cache_put,
    _Layout,
    _layout,
    _sh_from_lambda2,
)


def _assemble(lay: _Layout, sh: np.ndarray, Ks: tuple, kind: str, deriv: bool = False) -> np.ndarray:
    """Global matrix Theta(sh) (n, N, N) for the scaled support matrices ``Ks``.

    ``deriv=True``: ``d Theta / d sh`` (Theta is linear in the basis
    functions; the multiplier columns are constant).
    """
    sh = np.atleast_1d(np.asarray(sh))
    ends = [_end_rows(sh, float(ell), lay.alpha, kind, deriv) for ell in lay.ell]
    return _assemble_blocks(lay, ends, Ks, deriv)


def _assemble_blocks(lay: _Layout, ends: list, Ks: tuple, deriv: bool = False, kq=None) -> np.ndarray:
    """Global matrix from the end-row blocks ``ends[k] = (Q0, F0, Q1, F1)`` of each segment.

    ``kq``: the product ``K @ Q`` of a support matrix and a block stack (default :func:`_kq`).
    """
    kq = _kq if kq is None else kq
    n = ends[0][0].shape[0]
    N = lay.n_unknowns
    cplx = any(np.iscomplexobj(e[0]) for e in ends) or any(np.any(K.imag) for K in Ks)
    D = np.zeros((n, N, N), complex if cplx else float)
    n_seg = lay.n_seg
    row = 0
    for j in range(lay.n_nodes):
        K = Ks[j] if cplx else Ks[j].real
        C = lay.C[j]
        m = C.shape[0]
        left = j - 1 if j > 0 else None
        right = j if j < n_seg else None
        if left is not None and right is not None:
            D[:, row : row + 3, 6 * right : 6 * right + 6] = ends[right][0]
            D[:, row : row + 3, 6 * left : 6 * left + 6] = -ends[left][2]
            row += 3
        if right is not None:
            Q0, F0 = ends[right][0], ends[right][1]
            D[:, row : row + 3, 6 * right : 6 * right + 6] += F0 - kq(K, Q0)
            side, cs = Q0, 6 * right
        if left is not None:
            Q1, F1 = ends[left][2], ends[left][3]
            D[:, row : row + 3, 6 * left : 6 * left + 6] -= F1
            if right is None:
                D[:, row : row + 3, 6 * left : 6 * left + 6] -= kq(K, Q1)
                side, cs = Q1, 6 * left
        if m:
            mo = lay.mult_off[j]
            if not deriv:
                D[:, row : row + 3, mo : mo + m] = C.T
            D[:, row + 3 : row + 3 + m, cs : cs + 6] = np.einsum("ij,njk->nik", C, side)
        row += 3 + m
    return D


#: Support-independent parts of the fast maps, by geometry (positions, constraints, alpha).
_GEOM_MAPS: collections.OrderedDict = collections.OrderedDict()


def _geometry_maps(lay: _Layout) -> tuple:
    """``(T0, W0, Ws0, G2T, GsT, e_idx, d_c, k_idx, sign, cols)``: the
    support-independent parts of the fast maps of :func:`_fast_maps`, computed
    once per geometry.

    ``Theta`` is affine in the support matrices (the signed selection of
    :func:`_topology_maps`): ``e_idx`` (unit end row), ``cols[d_c]`` (flat
    ``Theta`` entry; ``cols`` are the entries the supports touch), ``k_idx``
    (which support entry) and ``sign``, so a new support matrix costs one
    small product.
    """
    key = (lay.alpha, lay.xh.tobytes()) + tuple((c.shape, c.tobytes()) for c in lay.C)
    hit = _GEOM_MAPS.get(key)
    if hit is not None:
        _GEOM_MAPS.move_to_end(key)
        return hit
    T0, M0, _, e_idx, d_idx, k_idx, sign = _topology_maps(lay)
    G, Gs = _feature_matrices(lay)
    n_e = M0.shape[0]
    cols, d_c = np.unique(d_idx, return_inverse=True)  # the Theta entries the supports touch
    out = (T0, G @ M0, Gs @ M0, np.ascontiguousarray(G.reshape(-1, n_e).T), np.ascontiguousarray(Gs.T),
           e_idx, d_c, k_idx, sign, cols)
    for a in out:
        a.flags.writeable = False
    _GEOM_MAPS[key] = out
    while len(_GEOM_MAPS) > _LAYOUTS_MAX:
        _GEOM_MAPS.popitem(last=False)
    return out


def _fast_maps(lay: _Layout, Ks: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(T0 (N*N,), W (3, 21 n_seg, N*N), Ws (12 n_seg, N*N))`` for the supports ``Ks``: exponential
    (value, d/db, d/dbu) and series feature maps (cached on the layout)."""
    key = ("maps",) + tuple(np.asarray(k).tobytes() for k in Ks)
    hit = lay._cache.get(key)
    if hit is not None:
        return hit
    import scipy.sparse as sps

    T0, W0, Ws0, G2T, GsT, e_idx, d_c, k_idx, sign, cols = _geometry_maps(lay)
    kf = np.concatenate([np.asarray(k).reshape(9) for k in Ks])
    if not np.any(kf.imag):
        kf = kf.real
    # the support part of the unit-end assembly on the touched Theta entries only,
    # transposed: (n_cols, n_e), sparse
    vals = sign * kf[k_idx]
    if cols.size * G2T.shape[0] <= 5000:  # small (one segment): dense is cheaper
        MKt = np.zeros((cols.size, G2T.shape[0]), vals.dtype)
        MKt[d_c, e_idx] = vals  # each (entry, unit end row) pair occurs once
    else:
        MKt = sps.csr_matrix((vals, (d_c, e_idx)), shape=(cols.size, G2T.shape[0]))
    dt = np.result_type(W0, kf)
    W = W0.astype(dt)
    W.reshape(-1, W0.shape[-1])[:, cols] += (MKt @ G2T).T
    Ws = Ws0.astype(dt)
    Ws[:, cols] += (MKt @ GsT).T
    _cache_put(lay, key, (T0, W, Ws))
    return T0, W, Ws


def _block_maps(lay: _Layout, Ks: tuple) -> tuple | None:
    """Per-segment blocks of the exponential fast maps: ``(T0, [(k, cols, Wk)])``.

    Segment ``k``'s features only enter the ``Theta`` entries of its own six
    coefficient columns, so ``F @ W`` splits into one small product per segment
    on those entries (``cols``, disjoint between segments): n_seg times fewer
    operations.  ``None`` when the split does not hold (then the dense product).
    """
    key = ("blocks",) + tuple(np.asarray(k).tobytes() for k in Ks)
    hit = lay._cache.get(key)
    if hit is not None:
        return hit
    T0, W, _ = _fast_maps(lay, Ks)
    blocks = []
    for k in range(lay.n_seg):
        Wk = W[:, _NF * k : _NF * (k + 1), :]
        cols = np.flatnonzero(np.any(Wk != 0, axis=(0, 1)))
        blocks.append((k, cols, np.ascontiguousarray(Wk[:, :, cols])))
    allc = np.concatenate([b[1] for b in blocks])
    out = (T0, blocks) if np.unique(allc).size == allc.size else None
    _cache_put(lay, key, out)
    return out


def _assemble_exp_blocks(lay: _Layout, sh: np.ndarray, Ks: tuple, deriv: bool, bm: tuple):
    """:func:`_assemble_exp_fast` from the per-segment blocks of :func:`_block_maps`."""
    T0, blocks = bm
    n, N = sh.size, lay.n_unknowns
    F, gb, gu = _features(lay, sh)
    dt = np.result_type(F, T0, blocks[0][2])
    D0 = np.empty((n, N * N), dt)
    D0[:] = T0
    dD = np.zeros((n, N * N), dt) if deriv else None
    for k, cols, Wk in blocks:
        Fk = F[:, _NF * k : _NF * (k + 1)].astype(dt, copy=False)
        Wk = Wk.astype(dt, copy=False)
        if not deriv:
            D0[:, cols] += Fk @ Wk[0]
            continue
        R = np.matmul(Fk[None], Wk)  # (3, n, n_cols): value, d/db, d/dbu
        D0[:, cols] += R[0]
        dD[:, cols] = gb[:, None] * R[1] + gu[:, None] * R[2]
    if not deriv:
        return D0.reshape(n, N, N)
    return D0.reshape(n, N, N), dD.reshape(n, N, N)


def _assemble_exp_fast(lay: _Layout, sh: np.ndarray, Ks: tuple, deriv: bool = False):
    """Exponential-basis ``Theta`` (n, N, N) (and ``d Theta / d sh`` if ``deriv``), round-off equal to
    :func:`_assemble` (the eigen-solver's batched path)."""
    sh = _fast_dtype(np.atleast_1d(sh))
    n, N = sh.size, lay.n_unknowns
    if lay.n_seg > 1:
        bm = _block_maps(lay, Ks)
        if bm is not None:
            return _assemble_exp_blocks(lay, sh, Ks, deriv, bm)
    T0, W, _ = _fast_maps(lay, Ks)
    F, gb, gu = _features(lay, sh)
    if F.dtype != W.dtype:  # same dtypes for matmul (BLAS, not the mixed-type loop)
        dt = np.result_type(F, W)
        F, W, T0 = F.astype(dt), W.astype(dt), T0.astype(dt)
    if not deriv:
        return (F @ W[0] + T0).reshape(n, N, N)
    R = np.matmul(F[None], W)  # (3, n, N*N): value, d/db, d/dbu
    D0 = (R[0] + T0).reshape(n, N, N)
    dD = (gb[:, None] * R[1] + gu[:, None] * R[2]).reshape(n, N, N)
    return D0, dD


def _equilibrate(D: np.ndarray) -> np.ndarray:
    """Positive row scaling factors (n, N, 1) (they leave arg det unchanged).

    One over the largest modulus in each row, the same rule for every stack
    (the argument count compares ``log |det|`` of neighbouring samples from
    different batches).  The maximum is taken column by column: numpy's
    reduction over a short last axis costs several times more for large stacks.
    """
    a = np.abs(D)
    if D.shape[0] < 64:
        m = a.max(axis=-1)  # the same values as the loop below
    else:
        m = a[..., 0].copy()
        for j in range(1, a.shape[-1]):
            np.maximum(m, a[..., j], out=m)
    m[m == 0] = 1.0
    return (1.0 / m)[..., None]


def _assemble_auto(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    sh = np.atleast_1d(np.asarray(sh))
    return _assemble_masked(lay, sh, Ks, _kind_for(sh))


def _assemble_masked(lay: _Layout, sh: np.ndarray, Ks: tuple, ser: np.ndarray) -> np.ndarray:
    if ser.all():
        return _assemble(lay, sh, Ks, "series")
    if not ser.any():
        return _assemble(lay, sh, Ks, "exp")
    D1 = _assemble(lay, sh[ser], Ks, "series")
    D2 = _assemble(lay, sh[~ser], Ks, "exp")
    D = np.empty((sh.size, lay.n_unknowns, lay.n_unknowns), np.result_type(D1, D2))
    D[ser] = D1
    D[~ser] = D2
    return D


def _assemble_series_fast(lay: _Layout, sh: np.ndarray, Ks: tuple, deriv: bool = False):
    """Series-basis ``Theta`` (n, N, N) (and ``d Theta / d sh`` if ``deriv``), equal to
    :func:`_assemble` (``"series"``) to round-off."""
    sh = np.atleast_1d(np.asarray(sh))
    sh = sh.astype(complex) if (np.iscomplexobj(sh) and np.any(sh.imag)) else np.asarray(sh.real, float)
    T0, _, Ws = _fast_maps(lay, Ks)
    n, N = sh.size, lay.n_unknowns
    if not deriv:
        F = _series_features(lay, sh)
        if F.dtype != Ws.dtype:
            dt = np.result_type(F, Ws)
            F, Ws, T0 = F.astype(dt), Ws.astype(dt), T0.astype(dt)
        return (F @ Ws + T0).reshape(n, N, N)
    F, dF = _series_features(lay, sh, deriv=True)
    if F.dtype != Ws.dtype:
        dt = np.result_type(F, Ws)
        F, dF, Ws, T0 = F.astype(dt), dF.astype(dt), Ws.astype(dt), T0.astype(dt)
    return (F @ Ws + T0).reshape(n, N, N), (dF @ Ws).reshape(n, N, N)


def _assemble_auto_fast(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """:func:`_assemble_auto` with the fast exponential-basis path (equal to round-off)."""
    sh = np.atleast_1d(np.asarray(sh))
    ser = _kind_for(sh)
    if switch._USE_KERNELS and not ser.any() and sh.size:
        k = switch._kern()
        F = k.exp_features(_fast_dtype(sh), lay.ell, lay.alpha)[0]
        dt = np.result_type(F, _maps_dtype(Ks))
        T0, m0, _, _ = _sparse_maps(lay, Ks, dt)
        return k.assemble_affine(F.astype(dt, copy=False), T0, *m0, lay.n_unknowns)
    if not ser.any():
        return _assemble_exp_fast(lay, sh, Ks)
    if ser.all():
        return _assemble_series_fast(lay, sh, Ks)
    D1 = _assemble_series_fast(lay, sh[ser], Ks)
    D2 = _assemble_exp_fast(lay, sh[~ser], Ks)
    D = np.empty((sh.size, lay.n_unknowns, lay.n_unknowns), np.result_type(D1, D2))
    D[ser] = D1
    D[~ser] = D2
    return D


#: Position-independent parts of the sparse maps, by topology (nodes, constraints).
_TOPO_MAPS: collections.OrderedDict = collections.OrderedDict()


def _topology_maps(lay: _Layout) -> tuple:
    """``(T0, M0, M0 triplets, e_idx, d_idx, k_idx, sign)``: the assembly of ``Theta`` from
    unit end rows.

    It depends on the nodes and their constraints only (the segment bases are
    local, positions enter through the end rows): ``M0`` (end rows -> flat
    ``Theta`` entries, dense and as triplets) without supports, and the signed
    selection of the support entries: in the assembly from unit end rows,
    ``M(K) = M0 + sum_jab K_j[a, b] P_jab`` where every entry of ``P_jab`` is 0 or
    +-1 and each entry of ``M`` gets at most one support entry (a node's force
    rows are its own).  One assembly with the integer tags ``1 .. 9 n_nodes`` in
    place of the support entries gives that pattern exactly: ``e_idx`` (unit end
    row), ``d_idx`` (flat ``Theta`` entry), ``k_idx`` (which support entry) and
    ``sign``.
    """
    key = (lay.n_nodes,) + tuple((c.shape, c.tobytes()) for c in lay.C)
    hit = _TOPO_MAPS.get(key)
    if hit is not None:
        _TOPO_MAPS.move_to_end(key)
        return hit
    n_seg, N, nn = lay.n_seg, lay.n_unknowns, lay.n_nodes
    n_e = 72 * n_seg
    unit = np.eye(n_e).reshape(n_e, n_seg, 4, 3, 6)
    ends = [tuple(unit[:, k, b] for b in range(4)) for k in range(n_seg)]
    zero_k = tuple(np.zeros((3, 3)) for _ in range(nn))
    M0 = _assemble_blocks(lay, ends, zero_k, deriv=True, kq=np.matmul).reshape(n_e, N * N)
    tags = tuple(np.arange(9 * j + 1, 9 * j + 10, dtype=float).reshape(3, 3) for j in range(nn))
    Mt = _assemble_blocks(lay, ends, tags, deriv=True, kq=np.matmul).reshape(n_e, N * N) - M0
    e_idx, d_idx = np.nonzero(np.abs(Mt) > 0.5)
    v = Mt[e_idx, d_idx]
    k_idx = np.rint(np.abs(v)).astype(int) - 1
    if np.any(np.abs(np.abs(v) - (k_idx + 1)) > 1e-6) or np.any(k_idx < 0) or np.any(k_idx >= 9 * nn):
        raise ModelError("internal: the support entries of Theta are not a signed selection")
    zero = np.zeros((1, 3, 6))
    T0 = _assemble_blocks(lay, [(zero,) * 4] * n_seg, zero_k, deriv=False).reshape(N * N)
    m_e, m_d = np.nonzero(M0)
    out = (T0, M0, (m_e, m_d, M0[m_e, m_d]), e_idx, d_idx, k_idx, np.sign(v))
    for a in out[:2] + out[2] + out[3:]:
        a.flags.writeable = False
    _TOPO_MAPS[key] = out
    while len(_TOPO_MAPS) > _LAYOUTS_MAX:
        _TOPO_MAPS.popitem(last=False)
    return out


def _feature_matrices(lay: _Layout) -> tuple[np.ndarray, np.ndarray]:
    """Block-diagonal maps of all segments' features to their end rows: exponential
    (3, 21 n_seg, 72 n_seg) (value, d/db, d/dbu) and series (12 n_seg, 72 n_seg)."""
    ns = lay.n_seg
    G = np.zeros((3, _NF * ns, 72 * ns))
    Gs = np.zeros((_NFS * ns, 72 * ns))
    for k, ell in enumerate(lay.ell):
        G[:, _NF * k : _NF * (k + 1), 72 * k : 72 * (k + 1)] = _feature_maps(float(ell), lay.alpha)
        Gs[_NFS * k : _NFS * (k + 1), 72 * k : 72 * (k + 1)] = _series_maps(lay.alpha)
    return G, Gs


#: Support-independent triplets of the kernels' sparse maps, by geometry.
_GEOM_TRIPLETS: collections.OrderedDict = collections.OrderedDict()


def _expand_columns(G: np.ndarray, e: np.ndarray, d: np.ndarray, v: np.ndarray) -> tuple:
    """Triplets of ``G S`` for the sparse ``S`` with entries ``(e, d, v)``: each entry
    contributes column ``e`` of ``G`` (rows, values) to column ``d``; also the index of
    the entry behind each triplet."""
    Gr, Gc = np.nonzero(G.T)  # column-major: rows of G.T are the columns of G
    Gv = G.T[Gr, Gc]
    ip = np.searchsorted(Gr, np.arange(G.shape[1] + 1))
    cnt = ip[e + 1] - ip[e]
    total = int(cnt.sum())
    k = np.repeat(ip[e] - (np.cumsum(cnt) - cnt), cnt) + np.arange(total)
    j = np.repeat(np.arange(e.size), cnt)
    return Gc[k].astype(np.int64), d[j].astype(np.int64), Gv[k] * v[j], j


def _geometry_triplets(lay: _Layout) -> tuple:
    """Per geometry: ``T0`` and, for the exponential value, derivative and series maps,
    the triplets without supports plus a template for the support entries.

    ``W = G M0 + G S(K)``: ``G`` maps the features to the end rows (block diagonal by
    segment), ``M0`` the end rows to ``Theta`` without supports, and ``S(K)`` is the
    signed selection of the support entries (:func:`_topology_maps`).  Support entry
    ``j`` (end row ``e_idx[j]`` -> entry ``d_idx[j]``) contributes column ``e_idx[j]``
    of ``G`` times its value: the template holds those rows, ``d_idx[j]``, the ``G``
    values and ``j``, so new supports cost one multiply (duplicate triplets add up
    in the kernels).
    """
    key = (lay.alpha, lay.xh.tobytes()) + tuple((c.shape, c.tobytes()) for c in lay.C)
    hit = _GEOM_TRIPLETS.get(key)
    if hit is not None:
        _GEOM_TRIPLETS.move_to_end(key)
        return hit
    T0, _, (m_e, m_d, m_v), e_idx, d_idx, k_idx, sign = _topology_maps(lay)
    nf = _NF * lay.n_seg
    Gx, Gs = _feature_matrices(lay)
    out = [T0]
    ones = np.ones(e_idx.size)
    for G in (Gx[0], Gx[1:].reshape(2 * nf, -1), Gs):  # value, [d/db; d/dbu], series
        r0, c0, v0, _ = _expand_columns(G, m_e, m_d, m_v)
        r1, c1, g1, j1 = _expand_columns(G, e_idx, d_idx, ones)
        out.append((np.concatenate([r0, r1]), np.concatenate([c0, c1]), v0, g1, j1))
    for part in out[1:]:
        for a in part:
            a.flags.writeable = False
    hit = (tuple(out), k_idx, sign)
    _GEOM_TRIPLETS[key] = hit
    while len(_GEOM_TRIPLETS) > _LAYOUTS_MAX:
        _GEOM_TRIPLETS.popitem(last=False)
    return hit


def _maps_dtype(Ks: tuple):
    """dtype of the fast maps for the supports ``Ks``: real when every support entry is real."""
    return complex if any(np.any(np.asarray(k).imag) for k in Ks) else float


def _sparse_maps(lay: _Layout, Ks: tuple, dt) -> tuple:
    """``(T0, exp value, exp derivative [d/db; d/dbu], series)`` maps as triplets of dtype ``dt``.

    The same maps as the dense :func:`_fast_maps`, from the triplets of
    :func:`_geometry_triplets`: new supports cost one multiply, a new geometry
    a few small sparse products (no dense assembly of the maps).
    """
    key = ("sparse", np.dtype(dt).char) + tuple(np.asarray(k).tobytes() for k in Ks)
    hit = lay._cache.get(key)
    if hit is not None:
        return hit
    (T0, *parts), k_idx, sign = _geometry_triplets(lay)
    kf = np.concatenate([np.asarray(k).reshape(9) for k in Ks])
    if _maps_dtype(Ks) is float:
        kf = kf.real
    kv = sign * kf[k_idx]  # value of each support entry
    out = [np.ascontiguousarray(T0, dtype=dt)]
    for rows, cols, base, gval, j in parts:
        out.append((rows, cols, np.concatenate([base.astype(dt), (gval * kv[j]).astype(dt)])))
    out = tuple(out)
    _cache_put(lay, key, out)
    return out


def _slogdet_fast(lay: _Layout, sh: np.ndarray, Ks: tuple, series: bool, equilibrate: bool = True):
    """``(sign, log|det|)`` of ``Theta(sh)`` in one basis, rows equilibrated (:func:`_equilibrate`)
    if asked; real ``sign`` for a real (undamped) problem at real ``sh >= 0``."""
    sh = np.atleast_1d(sh)
    if not switch._USE_KERNELS:
        D = (_assemble_series_fast if series else _assemble_exp_fast)(lay, sh, Ks)
        if equilibrate:
            D = D * _equilibrate(D)
        return np.linalg.slogdet(D)
    k = switch._kern()
    if series:  # real arithmetic for any real sh (as _assemble_series_fast)
        sh = sh.astype(complex) if (np.iscomplexobj(sh) and np.any(sh.imag)) else np.asarray(sh.real, float)
        F = _series_features(lay, sh)
    else:
        F = k.exp_features(_fast_dtype(sh), lay.ell, lay.alpha)[0]
    dt = np.result_type(F, _maps_dtype(Ks))  # real maps for real supports
    if dt != F.dtype:
        F = F.astype(dt)
    T0, m0, _, ms = _sparse_maps(lay, Ks, dt)
    fi, ei, cv = ms if series else m0
    return k.slogdet_affine(F, T0, fi, ei, cv, lay.n_unknowns, equilibrate)


def _log_derivative(lay: _Layout, s: np.ndarray, Ks: tuple) -> np.ndarray:
    """``tr(Theta^-1 d Theta / d sh)`` at complex ``s`` (n,), with equilibrated rows; ``inf`` where
    ``Theta`` is exactly singular."""
    s = np.asarray(s, complex)
    if not switch._USE_KERNELS:
        D0, dD = _theta_and_derivative(lay, s, Ks)
        r = _equilibrate(D0)
        try:
            return np.trace(np.linalg.solve(D0 * r, dD * r), axis1=-2, axis2=-1)
        except np.linalg.LinAlgError:
            tr = np.empty(s.size, complex)
            for i in range(s.size):
                try:
                    tr[i] = np.trace(np.linalg.solve(D0[i] * r[i], dD[i] * r[i]))
                except np.linalg.LinAlgError:
                    tr[i] = np.inf
            return tr
    k = switch._kern()
    T0, m0, m1, ms = _sparse_maps(lay, Ks, complex)
    N = lay.n_unknowns
    ser = _kind_for(s)
    tr = np.empty(s.size, complex)
    if ser.any():
        F, dF = _series_features(lay, s[ser], deriv=True)
        tr[ser] = k.trace_affine(F, T0, *ms, dF, *ms, N)
    if not ser.all():
        F, gb, gu = k.exp_features(s[~ser], lay.ell, lay.alpha)
        G = np.concatenate([F * gb[:, None], F * gu[:, None]], axis=1)
        tr[~ser] = k.trace_affine(F, T0, *m0, G, *m1, N)
    return tr


def frequency_matrix(system: BeamSystem, lambda2, basis: str = "exp") -> np.ndarray:
    """Global frequency matrix ``Theta(lambda)`` in the scaled segment basis.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    lambda2 : complex or array_like
        Eigenvalue variable ``lambda^2`` [rad^2/s^2].
    basis : {"exp", "series"}
        Segment basis (see the module docstring).

    Returns
    -------
    ndarray, shape (n, N, N)
        ``N = 6 n_segments + n_constraints``; ``det = 0`` at the eigenvalues.
    """
    lay = _layout(system)
    sh = _sh_from_lambda2(system.beam, np.atleast_1d(np.asarray(lambda2, complex)))
    return _assemble(lay, sh, lay.K, basis)


def paper_frequency_matrix(system: BeamSystem, lambda2: complex) -> np.ndarray:
    """The paper's 6x6 ``Theta`` of Table 1 (corrected rows 3 and 6), SI, sinh/cosh basis.

    Only for systems with supports at the two ends (one segment) and without
    ideal constraints.  Unknowns ``[a1 .. a6]`` of Eqs. 8-9; rows: the three
    conditions of Eq. 5 then of Eq. 6, written as ``lhs - k q = 0``.

    Parameters
    ----------
    system : BeamSystem
        Beam with elastic supports at ``x = 0`` and ``x = L`` only.
    lambda2 : complex
        ``lambda^2`` [rad^2/s^2].
    """
    beam = system.beam
    for s in system.supports:
        if s.n_constraints or (0.0 < s.x < beam.L):
            raise ModelError("paper_frequency_matrix needs elastic supports at the two ends only")
    kI = np.zeros((3, 3), complex)
    kII = np.zeros((3, 3), complex)
    for s in system.supports:
        if s.x == 0.0:
            kI = kI + s.K
        else:
            kII = kII + s.K
    Dm = np.diag([1.0, 1.0, -1.0])
    kII = Dm @ kII @ Dm  # back to the paper's Eq. 6 frame
    L, EI, EA = beam.L, beam.EI, beam.EA
    lam = np.sqrt(complex(lambda2))
    bu = lam * np.sqrt(beam.mu / EA)
    bw = np.power(beam.mu * complex(lambda2) / EI, 0.25)

    def fun(x: float) -> np.ndarray:
        # rows u, u', w, w', w'', w''' ; cols a1..a6
        su, cu = np.sin(bu * x), np.cos(bu * x)
        s, c, sh_, ch = np.sin(bw * x), np.cos(bw * x), np.sinh(bw * x), np.cosh(bw * x)
        b, b2, b3 = bw, bw**2, bw**3
        return np.array(
            [
                [su, cu, 0, 0, 0, 0],
                [bu * cu, -bu * su, 0, 0, 0, 0],
                [0, 0, s, c, sh_, ch],
                [0, 0, b * c, -b * s, b * ch, b * sh_],
                [0, 0, -b2 * s, -b2 * c, b2 * sh_, b2 * ch],
                [0, 0, -b3 * c, b3 * s, b3 * ch, b3 * sh_],
            ],
            complex,
        )

    F0, F1 = fun(0.0), fun(L)
    q0 = F0[[0, 2, 3]]
    lhs0 = np.array([EA * F0[1], -EI * F0[5], EI * F0[4]])
    q1 = np.array([F1[0], F1[2], -F1[3]])
    lhs1 = np.array([-EA * F1[1], EI * F1[5], EI * F1[4]])
    return np.vstack([lhs0 - kI @ q0, lhs1 - kII @ q1])


def _theta_and_derivative(lay: _Layout, s: np.ndarray, Ks: tuple) -> tuple[np.ndarray, np.ndarray]:
    """``Theta(s)`` and the exact ``d Theta / d s`` in the same basis."""
    s = np.asarray(s, complex)
    ser = _kind_for(s)
    if not ser.any():
        D0, dD = _assemble_exp_fast(lay, s, Ks, deriv=True)
        return D0.astype(complex, copy=False), dD.astype(complex, copy=False)
    N = lay.n_unknowns
    D0 = np.empty((s.size, N, N), complex)
    dD = np.empty_like(D0)
    D0[ser], dD[ser] = _assemble_series_fast(lay, s[ser], Ks, deriv=True)
    if (~ser).any():
        D0[~ser], dD[~ser] = _assemble_exp_fast(lay, s[~ser], Ks, deriv=True)
    return D0, dD
