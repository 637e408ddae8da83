"""Independent root counts of the exact solver: Wittrick-Williams and the argument principle.

The Wittrick-Williams count of the undamped symmetric problem (clamped-segment
counts plus the negative eigenvalues of the reduced nodal dynamic stiffness,
:func:`wittrick_williams_count`), the rigid-body zeros (static nullity), the
loss-factor bound that fixes the wedge of the argument count, the argument
principle on ``det Theta`` over a disk and an annular sector, and
:func:`_count_region`, which compares the counts with the roots found.
"""

from __future__ import annotations

import numpy as np

from ...errors import ModelError
from ..system import BeamSystem
from . import switch
from .assembly import (
    _slogdet_fast,
    _sparse_maps,
)
from .basis import (
    _NF,
    _NFS,
    _features,
    _kind_for,
    _qp_maps,
    _series_coeffs,
    _series_features,
    _series_qp_maps,
    _static_end_rows,
)
from .layout import (
    _cache_put,
    _Layout,
    _layout,
    _sh_from_lambda2,
)

_ARG_RAY_GEO = 0.12  # argument count: geometric step of the rays in b [-]


_ARG_RAY_STEP = 0.45  # argument count: largest step of the rays in b [-]


_ARG_ARC_STEP = 0.125  # argument count: step along the outer arc in b [-]


def _null_basis(C: np.ndarray) -> np.ndarray:
    if C.shape[0] == 0:
        return np.eye(3)
    _, _, vt = np.linalg.svd(C)
    return vt[C.shape[0] :].T


def _j0(sh: np.ndarray, lay: _Layout) -> np.ndarray:
    """Clamped-clamped segment eigenvalues below ``sh`` (real >= 0), summed over segments."""
    b = np.power(np.maximum(sh, 0.0), 0.25)
    bu = np.sqrt(np.maximum(sh, 0.0) / lay.alpha)
    total = np.zeros(sh.shape, int)
    for ell in lay.ell:
        total += np.floor(bu * ell / np.pi).astype(int)
        x = b * ell
        i = np.floor(x / np.pi).astype(int)
        # sign(1 - cos x cosh x), scaled by 2 exp(-x) > 0 against overflow; for
        # x < pi (i = 0) there is no clamped-clamped root (the first is 4.730)
        # and the sign test would only see rounding (1 - cos cosh ~ x^4 / 6).
        sg = np.sign(2.0 * np.exp(-x) - np.cos(x) * (1.0 + np.exp(-2.0 * x)))
        j = i - ((1 - (-1.0) ** i * sg) // 2).astype(int)
        total += np.where(i == 0, 0, j)
    return total


def _nodal_stiffness(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """Reduced (constraints eliminated) real symmetric nodal dynamic stiffness (n, nr, nr)."""
    sh = np.asarray(sh, float)
    n = sh.size
    nn = lay.n_nodes
    ser = _kind_for(sh)
    if switch._USE_KERNELS and n:
        return _nodal_stiffness_kernel(lay, sh, Ks, ser)
    Kg = np.zeros((n, 3 * nn, 3 * nn))
    ex = ~ser
    Fx = _features(lay, sh[ex])[0] if ex.any() else None
    static = n == 1 and sh[0] == 0.0
    Fs = _series_features(lay, sh[ser]) if (ser.any() and not static) else None
    for k, ell in enumerate(lay.ell):
        Q6 = np.empty((n, 6, 6))
        P6 = np.empty((n, 6, 6))
        if static:
            q0, f0, q1, f1 = _static_end_rows(float(ell), lay.alpha)  # static stiffness (cached)
            Q6[ser, :3], Q6[ser, 3:] = q0, q1
            P6[ser, :3], P6[ser, 3:] = -f0, f1
        elif Fs is not None:
            # series basis: end rows from the series features (see _assemble_series_fast)
            GQ, GP = _series_qp_maps(lay.alpha)
            Fk = Fs[:, _NFS * k : _NFS * (k + 1)]
            Q6[ser] = (Fk @ GQ).reshape(-1, 6, 6)
            P6[ser] = (Fk @ GP).reshape(-1, 6, 6)
        if Fx is not None:
            # exponential basis: [Q(0); Q(l)] and [-F(0); F(l)] from the features (see _assemble_exp_fast)
            GQ, GP = _qp_maps(float(ell), lay.alpha)
            Fk = Fx[:, _NF * k : _NF * (k + 1)]
            if ex.all():
                Q6 = (Fk @ GQ).reshape(n, 6, 6)
                P6 = (Fk @ GP).reshape(n, 6, 6)
            else:
                Q6[ex] = (Fk @ GQ).reshape(-1, 6, 6)
                P6[ex] = (Fk @ GP).reshape(-1, 6, 6)
        Kseg = np.swapaxes(np.linalg.solve(np.swapaxes(Q6, -1, -2), np.swapaxes(P6, -1, -2)), -1, -2)
        Kg[:, 3 * k : 3 * k + 6, 3 * k : 3 * k + 6] += 0.5 * (Kseg + np.swapaxes(Kseg, -1, -2))
    for j in range(nn):
        Kj = np.asarray(Ks[j]).real
        if np.any(Kj):
            Kg[:, 3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += Kj
    T = _constraint_basis(lay)
    if T is None:
        return Kg
    return T.T @ Kg @ T


def _nodal_maps(lay: _Layout) -> tuple:
    """Stacked end-row maps per segment for the nodal-stiffness kernel, and the constraint basis."""
    key = ("nodal",)
    hit = lay._cache.get(key)
    if hit is None:
        ell = [float(e) for e in lay.ell]
        ge = [_qp_maps(e, lay.alpha) for e in ell]
        gs = _series_qp_maps(lay.alpha)
        T = _constraint_basis(lay)
        hit = (
            np.ascontiguousarray([g[0] for g in ge]),
            np.ascontiguousarray([g[1] for g in ge]),
            np.ascontiguousarray([gs[0]] * len(ell)),
            np.ascontiguousarray([gs[1]] * len(ell)),
            np.eye(3 * lay.n_nodes) if T is None else np.ascontiguousarray(T),
        )
        _cache_put(lay, key, hit)
    return hit


_JACOBI_MAX = 8  # reduced nodal stiffness up to this size: Jacobi eigenvalues in the kernel (else LAPACK)


def _ww_count_kernel(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """:func:`_ww_count` by the compiled kernel (real ``sh > 0``; Jacobi eigenvalues, so for
    small reduced stiffness matrices: per point it costs ``O(nr^3)`` per sweep)."""
    k = switch._kern()
    GQe, GPe, GQs, GPs, T = _nodal_maps(lay)
    Ksup = np.ascontiguousarray([np.asarray(kk).real for kk in Ks], dtype=float)
    ser = _kind_for(sh)
    if not ser.any():
        return k.ww_count(k.exp_features(sh, lay.ell, lay.alpha)[0], GQe, GPe, Ksup, T, sh, lay.ell, lay.alpha)
    out = np.empty(sh.size, np.int64)
    out[ser] = k.ww_count(_series_features(lay, sh[ser]), GQs, GPs, Ksup, T, sh[ser], lay.ell, lay.alpha)
    if not ser.all():
        e = ~ser
        out[e] = k.ww_count(k.exp_features(sh[e], lay.ell, lay.alpha)[0], GQe, GPe, Ksup, T, sh[e], lay.ell, lay.alpha)
    return out


def _nodal_stiffness_kernel(lay: _Layout, sh: np.ndarray, Ks: tuple, ser: np.ndarray) -> np.ndarray:
    """:func:`_nodal_stiffness` by the compiled kernel (real ``sh > 0``)."""
    k = switch._kern()
    GQe, GPe, GQs, GPs, T = _nodal_maps(lay)
    Ksup = np.ascontiguousarray([np.asarray(kk).real for kk in Ks], dtype=float)
    if not ser.any():
        return k.nodal_stiffness(k.exp_features(sh, lay.ell, lay.alpha)[0], GQe, GPe, Ksup, T)
    if ser.all():
        return k.nodal_stiffness(_series_features(lay, sh), GQs, GPs, Ksup, T)
    out = np.empty((sh.size, T.shape[1], T.shape[1]))
    out[ser] = k.nodal_stiffness(_series_features(lay, sh[ser]), GQs, GPs, Ksup, T)
    out[~ser] = k.nodal_stiffness(k.exp_features(sh[~ser], lay.ell, lay.alpha)[0], GQe, GPe, Ksup, T)
    return out


def _constraint_basis(lay: _Layout) -> np.ndarray | None:
    """Null-space basis of all nodal constraints (None when there are none)."""
    if all(c.shape[0] == 0 for c in lay.C):
        return None
    blocks = [_null_basis(c) for c in lay.C]
    ncols = sum(bl.shape[1] for bl in blocks)
    T = np.zeros((3 * lay.n_nodes, ncols))
    c = 0
    for j, bl in enumerate(blocks):
        T[3 * j : 3 * j + 3, c : c + bl.shape[1]] = bl
        c += bl.shape[1]
    return T


def _ww_count(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """Number of undamped eigenvalues strictly below each real ``sh`` (n,)."""
    sh = np.asarray(sh, float)
    if switch._USE_KERNELS and sh.size and np.all(sh > 0) and _nodal_maps(lay)[4].shape[1] <= _JACOBI_MAX:
        return _ww_count_kernel(lay, sh, Ks)
    Kr = _nodal_stiffness(lay, sh, Ks)
    ev = np.linalg.eigvalsh(Kr) if Kr.shape[-1] else np.zeros((sh.size, 0))
    # eigenvalues at the rounding level count as negative: consistent with the
    # rigid-body zeros of _static_nullity (a static eigenvalue that small is a zero)
    tol = 20 * np.finfo(float).eps * np.abs(ev).max(axis=-1, initial=0.0)
    return _j0(sh, lay) + np.sum(ev <= tol[:, None], axis=-1)


def wittrick_williams_count(system: BeamSystem, f_hz) -> np.ndarray:
    """Number of eigenvalues below ``f_hz`` of the undamped symmetric part of ``system``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports; the count applies to ``Re (K + K^T) / 2``.
    f_hz : float or array_like
        Frequencies [Hz] (> 0).

    Returns
    -------
    ndarray of int
        Count of eigenvalues ``omega_r / 2 pi < f_hz``, rigid-body zeros included.
    """
    lay = _layout(system)
    f_hz = np.atleast_1d(np.asarray(f_hz, float))
    sh = _sh_from_lambda2(system.beam, (2 * np.pi * f_hz) ** 2)
    return _ww_count(lay, sh, lay.K0)


def _static_nullity(lay: _Layout, Ks: tuple) -> tuple[int, None]:
    """Number of rigid-body zeros: null space of the static nodal stiffness.

    Eigenvalues of the (symmetric, real part) reduced static stiffness below
    ``20 eps`` times the largest one count as zero.
    """
    key = ("static",) + tuple(np.asarray(k).tobytes() for k in Ks)
    hit = lay._cache.get(key)
    if hit is not None:
        return hit
    Kr = _nodal_stiffness(lay, np.zeros(1), tuple(0.5 * (k + k.T).real for k in Ks))[0]
    if Kr.shape[0] == 0:
        out = (0, None)
    else:
        ev = np.linalg.eigvalsh(Kr)
        tol = 20 * np.finfo(float).eps * max(np.abs(ev).max(), 1e-300)
        out = (int(np.sum(np.abs(ev) <= tol)), None)
    _cache_put(lay, key, out)
    return out


def _argument_count(lay: _Layout, Ks: tuple, s_a: float, s_hi: float, ang_lo: float, ang_hi: float) -> tuple[float, float]:
    """Winding numbers of det Theta: disk |sh| < s_a (series) and the sector (exp).

    Both closed contours are sampled, and refined where the phase of det
    Theta moves by more than 0.6 rad (or |det| by more than e^3) between
    neighbouring samples, in the same batched evaluations: the contour
    parameter ``t`` runs over [0, 1] on the disk and over [2, 6] on the sector.
    """
    # annular sector, counter-clockwise: ray at ang_lo outwards, arc, ray inwards,
    # arc back.  Along the rays the radius follows a grid in b = |sh|^(1/4) that is
    # geometric at small b and uniform (step 0.45) at large b, where det Theta
    # oscillates like sin(b l).
    ba, bh = s_a**0.25, s_hi**0.25
    n_geo = max(8, int(np.log(bh / ba) / _ARG_RAY_GEO))
    bgrid = np.unique(np.concatenate([np.geomspace(ba, bh, n_geo), np.arange(ba, bh, _ARG_RAY_STEP), [bh]]))
    tg = np.linspace(0.0, 1.0, bgrid.size)

    def radius(u: np.ndarray) -> np.ndarray:
        return np.interp(u, tg, bgrid) ** 4

    def sector(t: np.ndarray) -> np.ndarray:
        # t in [0, 4]: piecewise
        z = np.empty(t.shape, complex)
        p = np.floor(t).astype(int).clip(0, 3)
        u = t - p
        u[t >= 4] = 1.0
        z[p == 0] = (radius(u) * np.exp(1j * ang_lo))[p == 0]
        z[p == 1] = (s_hi * np.exp(1j * (ang_lo + (ang_hi - ang_lo) * u)))[p == 1]
        z[p == 2] = (radius(1.0 - u) * np.exp(1j * ang_hi))[p == 2]
        z[p == 3] = (s_a * np.exp(1j * (ang_hi + (ang_lo - ang_hi) * u)))[p == 3]
        return z

    def phase(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # rows equilibrated (positive scaling: arg det unchanged)
        dk = t < 1.5
        if dk.all():
            return _slogdet_fast(lay, s_a * np.exp(2j * np.pi * t), Ks, True)
        if not dk.any():
            return _slogdet_fast(lay, sector(t - 2.0), Ks, False)
        sign, logabs = np.empty(t.size, complex), np.empty(t.size)
        sign[dk], logabs[dk] = _slogdet_fast(lay, s_a * np.exp(2j * np.pi * t[dk]), Ks, True)
        sign[~dk], logabs[~dk] = _slogdet_fast(lay, sector(t[~dk] - 2.0), Ks, False)
        return sign, logabs

    n_ray = bgrid.size
    # arc |b| = bh over (ang_hi - ang_lo) / 4 in the b-plane, steps of _ARG_ARC_STEP in b
    n_arc = max(16, int(bh * (ang_hi - ang_lo) / 4 / _ARG_ARC_STEP))
    if switch._USE_KERNELS:
        # the same contours, samples and refinement, compiled (depth-first bisection)
        t_sect = np.concatenate(
            [
                np.linspace(0, 1, n_ray, endpoint=False),
                np.linspace(1, 2, n_arc, endpoint=False),
                np.linspace(2, 3, n_ray, endpoint=False),
                np.linspace(3, 4, 16),
            ]
        )
        cp, cq = _series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
        T0, m0, _, ms = _sparse_maps(lay, Ks, complex)
        disk, sect, _n = switch._kern().argument_count(
            float(s_a), float(s_hi), float(ang_lo), float(ang_hi), tg, bgrid, _DISK_T, t_sect,
            lay.ell, lay.alpha, cp.astype(complex), cq.astype(complex), T0, *m0, *ms, lay.n_unknowns,
            0.6, 3.0, 14,
        )
        return float(disk), float(sect)
    t = np.concatenate(
        [
            _DISK_T,  # disk, counter-clockwise
            2.0 + np.linspace(0, 1, n_ray, endpoint=False),
            2.0 + np.linspace(1, 2, n_arc, endpoint=False),
            2.0 + np.linspace(2, 3, n_ray, endpoint=False),
            2.0 + np.linspace(3, 4, 16),
        ]
    )
    sign, logabs = phase(t)
    for _ in range(14):
        dphi = np.angle(sign[1:] / sign[:-1])
        dlog = np.abs(np.diff(logabs))
        on_disk = t[1:] < 1.5
        same = on_disk == (t[:-1] < 1.5)  # the step from the disk to the sector is no step
        bad = same & ((np.abs(dphi) > 0.6) | (dlog > 3.0))
        if not bad.any():
            two_pi = 2 * np.pi
            return float(dphi[same & on_disk].sum() / two_pi), float(dphi[same & ~on_disk].sum() / two_pi)
        # evaluate only the new midpoints of the offending intervals
        tm = 0.5 * (t[:-1] + t[1:])[bad]
        sm, lm = phase(tm)
        t = np.concatenate([t, tm])
        sign = np.concatenate([sign, sm])
        logabs = np.concatenate([logabs, lm])
        order = np.argsort(t, kind="stable")
        t, sign, logabs = t[order], sign[order], logabs[order]
    return float("nan"), float("nan")


_DISK_T = np.linspace(0.0, 1.0, 65)  # argument count: initial samples on the disk


def _gap_point(values: np.ndarray, lo: float, hi: float, default: float) -> float:
    """A point in [lo, hi] (log scale) as far as possible from the given values."""
    a = np.abs(values)
    v = a[(a > lo / 50) & (a < hi * 50)]
    if v.size == 0:
        return default
    lc = np.log(lo) + _GAP_U * np.log(hi / lo)  # 200 candidates, equispaced in log
    d = np.min(np.abs(lc[:, None] - np.log(v)[None, :]), axis=1)
    return float(np.exp(lc[int(np.argmax(d))]))


_GAP_U = np.linspace(0.0, 1.0, 200)


def _eta_bound(lay: _Layout) -> float:
    """Upper bound of the modal loss factors (passive symmetric supports)."""
    hit = lay._cache.get(("eta_bound",))
    if hit is None:
        hit = _eta_bound_of(lay)
        _cache_put(lay, ("eta_bound",), hit)
    return hit


def _eta_bound_of(lay: _Layout) -> float:
    bound = 0.0
    Ks = [K for K in lay.K if np.any(K.imag)]
    if not Ks:
        return bound
    Kr_all = np.stack([K.real for K in Ks])
    W_all, V_all = np.linalg.eigh(0.5 * (Kr_all + np.swapaxes(Kr_all, -1, -2)))  # one batched call
    for K, w, V in zip(Ks, W_all, V_all):
        Ki = K.imag
        pos = w > 1e-14 * max(abs(w).max(), 1e-300)
        if not pos.any():
            return np.inf
        # Ki must vanish on the null space of Kr for a finite bound
        Vp, Vn = V[:, pos], V[:, ~pos]
        if Vn.size and np.abs(Vn.T @ Ki @ Vn).max() > 1e-12 * np.abs(Ki).max():
            return np.inf
        A = Vp.T @ (0.5 * (Ki + Ki.T)) @ Vp / np.sqrt(w[pos])[:, None] / np.sqrt(w[pos])[None, :]
        bound = max(bound, float(np.abs(np.linalg.eigvalsh(A)).max()))
    return bound


def _count_region(lay, roots, conv, roots0, br, n0, n, f_max, sh_fmax, eta_b, sym) -> dict:
    """Choose the counted region |sh| < s_hi and compare the independent counts."""
    order = np.argsort(roots.real)
    roots, conv = roots[order], conv[order]
    if f_max is not None:
        want = int(np.sum(roots.real <= sh_fmax))
    else:
        want = max(int(n) - n0, 0)
    if want >= roots.size:
        raise ModelError("internal: not enough roots were isolated beyond the request")
    absr = np.sort(np.abs(roots))
    lower = absr[want - 1] if want > 0 else 0.0
    if f_max is not None:
        lower = max(lower, sh_fmax * np.sqrt(1.0 + min(eta_b, 10.0) ** 2))
    upper = absr[np.searchsorted(absr, lower, side="right")] if np.any(absr > lower) else lower * 2
    s_hi = float(np.sqrt(lower * upper)) if lower > 0 else float(upper / 2)
    s_a = _gap_point(roots, 0.5, 40.0, 5.0)
    if s_a >= 0.7 * s_hi:
        s_a = _gap_point(roots, s_hi / 1e4, s_hi / 2, s_hi / 10)
    ang_hi = np.arctan(eta_b) + 0.6 if (np.isfinite(eta_b) and sym) else np.pi / 2 + 0.25
    ang_lo = -0.6 if sym else -np.pi / 2 + 0.25
    disk, sect = _argument_count(lay, lay.K, s_a, s_hi, ang_lo, ang_hi)
    arg_total = disk + sect
    found = n0 + int(np.sum(np.abs(roots) < s_hi))
    arg_ok = bool(
        np.isfinite(arg_total) and abs(arg_total - round(arg_total)) < 0.05 and int(round(arg_total)) == found
    )
    # Wittrick-Williams count of the undamped symmetric problem below s_hi; the
    # undamped roots lie in count brackets [lo, hi], so J(s_hi) must lie between
    # the number of brackets surely below s_hi and the number that may be
    ww_at = int(_ww_count(lay, np.array([s_hi]), lay.K0)[0])
    b_lo, b_hi, b_m = br
    n_sure = n0 + int(np.sum(b_m[b_hi <= s_hi]))
    n_may = n0 + int(np.sum(b_m[b_lo < s_hi]))
    ww_ok = n_sure <= ww_at <= n_may
    return {
        "roots": roots,
        "conv": conv,
        "complete": bool(arg_ok and conv.all() and ww_ok),
        "s_hi": s_hi,
        "disk": disk,
        "sect": sect,
        "found": found,
        "ww_at": ww_at,
        "n_undamped_below": n0 + int(np.sum(roots0 < s_hi)),
        "wedge": (ang_lo, ang_hi),
    }
