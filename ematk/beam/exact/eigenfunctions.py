"""Eigenfunctions of the exact solver: null vectors, evaluation, normalisation, biorthonormalisation.

Null vectors of ``Theta`` at the roots (repeated roots by their null space),
their evaluation along the beam, the Eq. 23 normalisation
``int mu (W^2 + U^2) dx = 1`` (closed form on the kernel path, Gauss-Legendre
otherwise) with the sign convention, Gram-Schmidt within clusters and the
biorthonormalisation of the adjoint (left) eigenfunctions.
"""

from __future__ import annotations

import functools

import numpy as np

from ...errors import DataError
from . import switch
from .assembly import (
    _assemble,
    _assemble_auto_fast,
    _equilibrate,
)
from .basis import (
    _basis,
    _kind_for,
)
from .layout import (
    _cache_put,
    _Layout,
)


def _eval_rows(lay: _Layout, sh: np.ndarray, coef: np.ndarray, x: np.ndarray) -> np.ndarray:
    L = lay.beam.L
    xh = x / L
    if np.any(xh < -1e-12) or np.any(xh > 1 + 1e-12):
        raise DataError(f"positions must lie on the beam [0, {L}] m")
    xh = np.clip(xh, 0.0, 1.0)
    seg = np.clip(np.searchsorted(lay.xh, xh, side="right") - 1, 0, lay.n_seg - 1)
    out = np.zeros((sh.size, xh.size, 6), complex)
    ser = _kind_for(sh) | (sh == 0)
    for k in range(lay.n_seg):
        mk = seg == k
        if not mk.any():
            continue
        xi = xh[mk] - lay.xh[k]
        for kind, mm in (("series", ser), ("exp", ~ser)):
            if not mm.any():
                continue
            B = _basis(sh[mm], xi, float(lay.ell[k]), lay.alpha, kind)  # (n, m, 6, 6)
            vals = np.einsum("nmij,nj->nmi", B, coef[mm, 6 * k : 6 * k + 6])
            tmp = out[mm]
            tmp[:, mk, :] = vals
            out[mm] = tmp
    return out


@functools.lru_cache(maxsize=64)
def _leggauss(nq: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(nq)


def _gauss(lay: _Layout, sh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes (scaled x) and weights fine enough for the modes."""
    bmax = float(np.max(np.abs(np.power(np.asarray(sh, complex), 0.25)), initial=0.0))
    bumax = float(np.max(np.abs(np.sqrt(np.asarray(sh, complex) / lay.alpha)), initial=0.0))
    xs, ws = [], []
    for k, ell in enumerate(lay.ell):
        nq = int(20 + 1.5 * (bmax + bumax) * ell)
        nq = 8 * ((nq + 7) // 8)
        g, w = _leggauss(nq)
        xs.append(lay.xh[k] + 0.5 * ell * (g + 1))
        ws.append(0.5 * ell * w)
    return np.concatenate(xs), np.concatenate(ws)


def _sign_samples(lay: _Layout) -> tuple:
    """Segment, local position and segment length of the 65 sign-convention samples (cached)."""
    hit = lay._cache.get(("sign_samples",))
    if hit is None:
        xh = np.linspace(0.0, 1.0, 65)
        seg = np.clip(np.searchsorted(lay.xh, xh, side="right") - 1, 0, lay.n_seg - 1)
        hit = (seg, xh - lay.xh[seg], lay.ell[seg])
        _cache_put(lay, ("sign_samples",), hit)
    return hit


def _normalise(lay: _Layout, sh: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Scale coefficient vectors so that int mu (W^2 + U^2) dx = 1 (plain square); fix the sign.

    The integral is exact (closed form, :func:`ematk.beam.exact.fast.norm_uw`) for
    exponential-basis modes on the kernel path, by Gauss-Legendre quadrature
    otherwise (the two agree to 1e-12, ``tests/beam/test_exact_perf_regression.py``).
    """
    beam = lay.beam
    if switch._USE_KERNELS and sh.size and not np.any(_kind_for(sh) | (sh == 0)):
        k = switch._kern()
        b, bu, ab = _exp_coefficients(lay, sh, coef)
        nrm = beam.mu * beam.L**3 * k.norm_uw(b, bu, ab, lay.ell)
        seg, xi, ell = _sign_samples(lay)
        Rs = k.eval_uw(b, bu, ab, seg, xi, ell)
        scale = 1.0 / np.sqrt(nrm)
        return coef * (scale * _sign_convention(Rs * scale[:, None, None]))[:, None]
    xq, wq = _gauss(lay, sh)
    xs = np.linspace(0.0, beam.L, 65)  # sign-convention samples (one evaluation for both)
    R = _eval_uw(lay, sh, coef, np.concatenate([xq, xs / beam.L]))
    Rq, Rs = R[:, : xq.size], R[:, xq.size :]
    nrm = beam.mu * beam.L**3 * np.einsum("nx,x->n", Rq[..., 0] ** 2 + Rq[..., 2] ** 2, wq)
    scale = 1.0 / np.sqrt(nrm)
    return coef * (scale * _sign_convention(Rs * scale[:, None, None]))[:, None]


def _exp_coefficients(lay: _Layout, sh: np.ndarray, coef: np.ndarray) -> tuple:
    """``b``, ``bu`` (n,) and the coefficients ``ab`` (n, n_seg, 6) of ``e^{i bu x}``, ``e^{-i bu x}``,
    ``e^{i b x}``, ``e^{-i b x}``, ``e^{-b x}``, ``e^{b (x - l)}`` of exponential-basis modes."""
    sh = np.asarray(sh, complex)
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / lay.alpha)
    cs = coef[:, : 6 * lay.n_seg].reshape(sh.size, lay.n_seg, 6)
    # sin, cos from exp(i z) (|Im z| is small): c_s sin z + c_c cos z = a e^{iz} + a' e^{-iz}
    # with a = (c_c - i c_s) / 2, a' = (c_c + i c_s) / 2, per segment then per point
    ab = np.empty((sh.size, lay.n_seg, 6), complex)
    ab[..., 0] = 0.5 * (cs[..., 1] - 1j * cs[..., 0])
    ab[..., 1] = 0.5 * (cs[..., 1] + 1j * cs[..., 0])
    ab[..., 2] = 0.5 * (cs[..., 3] - 1j * cs[..., 2])
    ab[..., 3] = 0.5 * (cs[..., 3] + 1j * cs[..., 2])
    ab[..., 4:] = cs[..., 4:]
    return b, bu, ab


def _eval_uw(lay: _Layout, sh: np.ndarray, coef: np.ndarray, xh: np.ndarray) -> np.ndarray:
    """Rows ``uh`` (0) and ``wh`` (2) at scaled positions ``xh`` (others zero) -> (n, m, 3).

    Equal to :func:`_eval_rows` to round-off; the exponential basis is evaluated
    directly (the normalisation needs only displacements).
    """
    xh = np.clip(xh, 0.0, 1.0)
    ser = _kind_for(sh) | (sh == 0)
    if ser.all():
        return _eval_rows(lay, sh, coef, xh * lay.beam.L)[..., :3]
    if ser.any():  # series-basis modes by the reference rows, the others directly
        out = np.empty((sh.size, xh.size, 3), complex)
        out[ser] = _eval_rows(lay, sh[ser], coef[ser], xh * lay.beam.L)[..., :3]
        out[~ser] = _eval_uw(lay, sh[~ser], coef[~ser], xh)
        return out
    seg = np.clip(np.searchsorted(lay.xh, xh, side="right") - 1, 0, lay.n_seg - 1)
    xi = xh - lay.xh[seg]  # (m,)
    ell = lay.ell[seg]
    b, bu, ab = _exp_coefficients(lay, sh, coef)
    if switch._USE_KERNELS:
        return switch._kern().eval_uw(b, bu, ab, seg, xi, ell)
    b, bu = b[:, None], bu[:, None]
    c = ab[:, seg, :]  # (n, m, 6)
    out = np.zeros((sh.size, xh.size, 3), complex)
    eu = np.exp(1j * (bu * xi))
    out[..., 0] = c[..., 0] * eu + c[..., 1] / eu
    bx = b * xi
    ew = np.exp(1j * bx)
    out[..., 2] = c[..., 2] * ew + c[..., 3] / ew + c[..., 4] * np.exp(-bx) + c[..., 5] * np.exp(bx - b * ell)
    return out


def _sign_convention(R: np.ndarray) -> np.ndarray:
    """+-1 per mode from rows ``R`` at 65 equispaced points: scanning x from 0 with W
    before U at each point, the first sample reaching half the largest modulus has a
    positive real part."""
    V = np.stack([R[..., 2], R[..., 0]], axis=2).reshape(R.shape[0], -1)
    a = np.abs(V)
    first = np.argmax(a >= 0.5 * a.max(axis=1, keepdims=True), axis=1)
    ref = V[np.arange(V.shape[0]), first]
    return np.where(ref.real < 0, -1.0, 1.0)


def _orthonormalise_cluster(lay: _Layout, sh: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Gram-Schmidt w.r.t. the (plain, bilinear) mass form for a repeated root."""
    beam = lay.beam
    xq, wq = _gauss(lay, sh)
    out = []
    for v in coef:
        w = v.copy()
        for u in out:
            Ru = _eval_rows(lay, sh[:1], u[None], xq * beam.L)[0]
            Rw = _eval_rows(lay, sh[:1], w[None], xq * beam.L)[0]
            g = beam.mu * beam.L**3 * np.sum((Ru[:, 0] * Rw[:, 0] + Ru[:, 2] * Rw[:, 2]) * wq)
            w = w - g * u
        w = _normalise(lay, sh[:1], w[None])[0]
        out.append(w)
    return np.array(out)


def _null_vectors(lay: _Layout, sh: float | complex, Ks: tuple, k: int, with_sigma: bool = False):
    """``k`` null vectors of Theta at ``sh``; with ``with_sigma`` also ``sigma_{N-k+1} / sigma_max``
    (the largest of the ``k`` smallest singular values, relative: ~eps for a true k-fold root)."""
    shv = np.array([sh], complex)
    kind = "series" if (_kind_for(shv)[0] or sh == 0) else "exp"
    D = _assemble(lay, shv, Ks, kind)[0]
    D = D * _equilibrate(D[None])[0]
    _, sv, vh = np.linalg.svd(D)
    V = vh[D.shape[0] - k :].conj()
    if with_sigma:
        return V, float(sv[D.shape[0] - k] / sv[0])
    return V


def _groups(sh: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges of (numerically) repeated roots in a sorted root array."""
    out = []
    i = 0
    while i < sh.size:
        j = i + 1
        while j < sh.size and abs(sh[j] - sh[i]) <= 1e-8 * max(abs(sh[i]), 1e-300):
            j += 1
        if sh[i] == 0:
            j = i + int(np.sum(sh[i:] == 0))
        out.append((i, j))
        i = j
    return out


def _eigenvectors(
    lay: _Layout, sh: np.ndarray, Ks: tuple, n0: int, normalise: bool = True, residual: np.ndarray | None = None
) -> np.ndarray:
    """Null vectors of Theta at the roots ``sh`` (sorted, zeros first); Eq. 23-normalised.

    ``residual`` (optional, filled in place): ``sigma_min / sigma_max`` of the
    row-equilibrated ``Theta`` at each simple root (0 elsewhere).
    """
    vec = np.zeros((sh.size, lay.n_unknowns), complex)
    groups = _groups(sh)
    single = [g[0] for g in groups if g[1] - g[0] == 1 and sh[g[0]] != 0]
    if single:
        s1 = sh[single]
        D = _assemble_auto_fast(lay, s1, Ks)
        D = D * _equilibrate(D)
        _, sv, vh = np.linalg.svd(D)
        v = vh[:, -1, :].conj()
        vec[single] = _normalise(lay, s1, v) if normalise else v
        if residual is not None:
            residual[single] = sv[:, -1] / sv[:, 0]
    for i, j in groups:
        if j - i > 1 or sh[i] == 0:
            k = n0 if sh[i] == 0 else j - i
            s0 = complex(np.mean(sh[i:j]))
            V, rel = _null_vectors(lay, s0, Ks, k, with_sigma=True)
            if residual is not None and sh[i] != 0:
                # a repeated root must have as many null vectors as copies: one simple root
                # found twice (two tracks on the same root) leaves sigma_{N-k+1} large
                residual[i:j] = rel
            if normalise:
                V = _orthonormalise_cluster(lay, np.full(k, s0), V)
            vec[i:j] = V[: j - i]
    return vec


def _biorthonormalise(lay: _Layout, sh: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Scale/mix the adjoint vectors so that int mu Psi~_r^T Psi_s dx = delta_rs within clusters."""
    beam = lay.beam
    xq, wq = _gauss(lay, sh)
    out = left.copy()
    for i, j in _groups(sh):
        sl = slice(i, j)
        Rl = _eval_rows(lay, sh[sl], left[sl], xq * beam.L)
        Rr = _eval_rows(lay, sh[sl], right[sl], xq * beam.L)
        G = beam.mu * beam.L**3 * (
            np.einsum("ax,bx,x->ab", Rl[..., 0], Rr[..., 0], wq) + np.einsum("ax,bx,x->ab", Rl[..., 2], Rr[..., 2], wq)
        )
        out[sl] = np.linalg.solve(G, left[sl])
    return out
