"""Root finding of the exact solver: seeds, brackets, Illinois, Newton-Aberth, continuation.

Undamped roots bracketed by bisection on the Wittrick-Williams count
(:func:`_undamped_roots`) or seeded from the sign changes of the real
determinant (:func:`_seed_roots`), polished by the Illinois regula falsi; the
damped roots by Newton's method with Aberth deflation (:func:`_newton`), on the
fast path from the seeds (:func:`_fast_roots`) or by continuation in the
damping (:func:`_continue`, clusters by :func:`_refine_cluster`).
"""

from __future__ import annotations

import functools

import numpy as np

from ...errors import ModelError
from . import switch
from .assembly import (
    _assemble,
    _equilibrate,
    _log_derivative,
    _slogdet_fast,
    _sparse_maps,
    _theta_and_derivative,
)
from .basis import (
    _B_SWITCH,
    _kind_for,
    _series_coeffs,
)
from .counting import (
    _static_nullity,
    _ww_count,
)
from .layout import (
    _Layout,
    _support_mats,
)

_SEED_STEPS = 1  # Illinois steps on the undamped determinant per fast-path seed


_FAST_ITER = 25  # Newton steps per solve on the fast path before it gives up


_FAST_CONTINUATION = 4  # steps in the damping t on the fast path when Newton at t = 1 fails


def _real_det(lay: _Layout, sh: np.ndarray, Ks: tuple, kind: str, ref: np.ndarray | None = None):
    """``det Theta`` (real, undamped) divided by ``exp(ref)``; returns (value, log|det|)."""
    D = _assemble(lay, np.asarray(sh, float), Ks, kind).real
    sign, logdet = np.linalg.slogdet(D)
    if ref is None:
        ref = logdet
    return sign * np.exp(np.clip(logdet - ref, -700, 700)), logdet


def _undamped_roots(
    lay: _Layout, n_want: int | None, sh_max: float | None, polish: bool = True, brackets: list | None = None
) -> tuple[np.ndarray, np.ndarray, int]:
    """Roots of the undamped symmetric problem (nonzero), with multiplicity.

    Returns (sh_roots sorted, ww_total_at_sh_hi, n0) such that every root below
    ``sh_hi`` is listed; extends beyond the request by at least one root.
    ``polish=False``: simple roots are only bisected (on the count) to a
    bracket of relative width 1e-2 in ``beta L`` and the bracket midpoints are
    returned; the brackets ``(lo, hi, mult)`` in ``sh`` are appended to
    ``brackets`` if given.
    """
    Ks = lay.K0
    n0, _ = _static_nullity(lay, Ks)
    # upper bound
    if sh_max is not None:
        b_hi = max(sh_max, 1e-300) ** 0.25 * 1.02 + 0.6
    else:
        b_hi = 8.0
    # one batched count over candidate upper bounds (geometric), then the next
    # root beyond the request: make sure there is at least one more root
    while True:
        cand = b_hi * 1.25 ** np.arange(12)
        cnts = _ww_count(lay, cand**4, Ks)
        ok = cnts >= (0 if n_want is None else n_want + 2)
        if ok.any():
            i = int(np.argmax(ok))
            b_hi, cnt = float(cand[i]), int(cnts[i])
            more = cnts > cnt
            if more.any():
                b_top = float(cand[int(np.argmax(more))])
                break
            b_hi = float(cand[-1])
            b_top = 0.0
        else:
            b_hi = float(cand[-1])
            continue
        # no further root among the candidates: extend
        while True:
            cand = b_hi * 1.25 ** np.arange(1, 13)
            more = _ww_count(lay, cand**4, Ks) > cnt
            if more.any():
                b_top = float(cand[int(np.argmax(more))])
                break
            b_hi = float(cand[-1])
        break
    # grid in b (uniform) plus a logarithmic part down to small values.  Below
    # (beta L) ~ 1e-2 the inertia count of the nodal dynamic stiffness cannot
    # resolve sh ~ 1e-8 against O(1) entries, so the rigid-body zeros (n0, from
    # the static null space) are the baseline count there.
    bl = np.geomspace(1e-2, 0.5, 16)
    bg = np.linspace(0.5, b_top, max(16, int((b_top - 0.5) / 0.35) + 1))
    b = np.unique(np.concatenate([bl, bg]))
    c = _ww_count(lay, b**4, Ks)
    c_low = int(c[0])
    if c_low < n0:
        raise ModelError("inertia count below the number of rigid-body modes: supports ill-conditioned")
    if c_low > n0:
        # elastic roots below beta L = 1e-2 (very soft supports): extend downwards
        bl2 = np.geomspace(1e-3, 1e-2, 12)
        c2 = _ww_count(lay, bl2**4, Ks)
        if c2[0] > n0:
            raise ModelError(
                "the undamped symmetric part of the supports has eigenvalues below (beta L) = 1e-3 "
                "or negative ones (statically unstable / non-positive support stiffness); "
                "such systems are not supported by the exact solver"
            )
        b = np.concatenate([bl2[:-1], b])
        c = np.concatenate([c2[:-1], c])
    lo, hi, clo, chi = b[:-1], b[1:], c[:-1], c[1:]
    sel = chi > clo
    lo, hi, clo, chi = lo[sel], hi[sel], clo[sel], chi[sel]
    # bisect intervals with more than one root
    final_lo, final_hi, final_mult, final_clo = [], [], [], []
    for _ in range(80):
        single = (chi - clo) == 1
        tiny = (hi - lo) <= 1e-13 * hi
        done = single | tiny
        final_lo.append(lo[done])
        final_hi.append(hi[done])
        final_mult.append(chi[done] - clo[done])
        final_clo.append(clo[done])
        lo, hi, clo, chi = lo[~done], hi[~done], clo[~done], chi[~done]
        if lo.size == 0:
            break
        mid = 0.5 * (lo + hi)
        cm = _ww_count(lay, mid**4, Ks)
        # split each interval in two, keep the parts that contain roots
        nlo = np.concatenate([lo, mid])
        nhi = np.concatenate([mid, hi])
        nclo = np.concatenate([clo, cm])
        nchi = np.concatenate([cm, chi])
        keep = nchi > nclo
        lo, hi, clo, chi = nlo[keep], nhi[keep], nclo[keep], nchi[keep]
    lo = np.concatenate(final_lo)
    hi = np.concatenate(final_hi)
    mult = np.concatenate(final_mult)
    clo = np.concatenate(final_clo)
    order = np.argsort(lo)
    lo, hi, mult, clo = lo[order], hi[order], mult[order], clo[order]
    roots = np.empty(lo.size)
    simple = mult == 1
    if simple.any() and polish:
        roots[simple] = _illinois(lay, lo[simple] ** 4, hi[simple] ** 4, Ks)
    elif simple.any():
        slo, shi, sc = lo[simple], hi[simple], clo[simple]
        for _ in range(12):
            wide = (shi - slo) > 1e-2 * shi
            if not wide.any():
                break
            # one batched count: split each wide bracket into k equal parts with
            # k a power of two such that a part is narrower than 1 % of lo (at most 64);
            # dyadic points, so the brackets are those of repeated halving
            wl, wh = slo[wide], shi[wide]
            k = 2 ** np.clip(np.ceil(np.log2((wh - wl) / (1e-2 * wl))), 1, 6).astype(int)
            reps = k - 1
            owner = np.repeat(np.arange(wl.size), reps)
            frac = (np.arange(owner.size) - np.repeat(np.cumsum(reps) - reps, reps) + 1) / np.repeat(k, reps)
            pts = wl[owner] + frac * (wh - wl)[owner]
            above = _ww_count(lay, pts**4, Ks) == np.repeat(sc[wide], reps)  # root not passed yet
            # new bracket: [last point below it with the root not passed, first point past the root]
            nhi = wh.copy()
            np.minimum.at(nhi, owner[~above], pts[~above])
            below = above & (pts < nhi[owner])
            nlo = wl.copy()
            np.maximum.at(nlo, owner[below], pts[below])
            slo[wide], shi[wide] = nlo, nhi
        lo[simple], hi[simple] = slo, shi
        roots[simple] = (0.5 * (slo + shi)) ** 4
    roots[~simple] = (0.5 * (lo[~simple] + hi[~simple])) ** 4
    if brackets is not None:
        brackets.extend([lo**4, hi**4, mult])
    sh_roots = np.repeat(roots, mult)
    total = int(c[-1])
    return sh_roots, np.array([total, b_top**4]), n0


@functools.lru_cache(maxsize=64)
def _seed_grid(b_top: float) -> tuple[np.ndarray, int]:
    """Seed grid in ``b`` up to ``b_top`` and the size of its series part (``b = 2`` included)."""
    parts = [
        np.geomspace(1e-2, 0.5, int(np.log(50.0) / 0.08) + 2),
        np.geomspace(0.5, _B_SWITCH, int(np.log(_B_SWITCH / 0.5) / 0.04) + 2),
        np.geomspace(_B_SWITCH, b_top, int(np.log(b_top / _B_SWITCH) / 0.025) + 2),
        np.arange(_B_SWITCH, b_top, 0.3),
        [b_top],
    ]
    bg = np.unique(np.concatenate(parts))
    bg.flags.writeable = False
    return bg, int(np.searchsorted(bg, _B_SWITCH)) + 1


def _seed_roots(lay: _Layout, n_want: int | None, sh_max: float | None, brackets: list):
    """Fast-path seeds: sign changes of the undamped ``det Theta`` on a grid, checked by a count.

    One batched Wittrick-Williams count at ``beta L = 1e-2`` and at candidate
    tops of the grid (as in :func:`_undamped_roots`): there must be only the
    rigid-body zeros below ``beta L = 1e-2`` and, between there and the top,
    exactly as many roots as the real determinant changes sign on the grid
    (series basis below ``beta L = 2``, exponential above, the sign carried
    across the switch).  Otherwise (a double root, two roots in one grid cell)
    ``None`` is returned and the caller uses the count-bisected brackets of
    :func:`_undamped_roots`.  ``_SEED_STEPS`` vectorised Illinois steps on the
    real determinant then move each seed closer to its root; the brackets
    ``(lo, hi, 1)`` in ``sh`` are appended to ``brackets``.  Returns
    ``(seeds in sh, n0)`` or ``None``.
    """
    Ks = lay.K0
    n0, _ = _static_nullity(lay, Ks)
    b_hi = max(sh_max, 1e-300) ** 0.25 * 1.02 + 0.6 if sh_max is not None else 8.0
    need = 0 if n_want is None else n_want + 2
    cand = b_hi * 1.08 ** np.arange(24)
    cnts = _ww_count(lay, np.concatenate([[1e-2], cand]) ** 4, Ks)
    c_low, cnts = int(cnts[0]), cnts[1:]
    # top: the first candidate with enough roots below it (with f_max: one root beyond b_hi)
    ok = np.nonzero((cnts >= need) & (cnts > (cnts[0] if sh_max is not None else -1)))[0]
    if c_low != n0 or ok.size == 0 or b_hi <= _B_SWITCH:
        return None
    b_top, c_top = float(cand[ok[0]]), int(cnts[ok[0]])

    def det(b: np.ndarray, series: bool) -> tuple[np.ndarray, np.ndarray]:
        return _slogdet_fast(lay, b**4, Ks, series, equilibrate=False)

    # grid in b: steps of 8 % below b = 0.5, 4 % up to the switch point b = 2
    # (support modes), 2.5 % above (close low modes) and at most 0.3 (det
    # oscillates like sin(b l) at large b); b = 2 in both bases
    bg, n_s = _seed_grid(b_top)
    sg_s, lg_s = det(bg[:n_s], True)
    sg_e, lg_e = det(bg[n_s - 1 :], False)
    if not (np.all(np.isfinite(lg_s)) and np.all(np.isfinite(lg_e))) or np.any(sg_s == 0) or np.any(sg_e == 0):
        return None
    sgn = np.concatenate([sg_s, sg_e[1:] * (sg_s[-1] * sg_e[0])])
    ch = np.nonzero(sgn[1:] != sgn[:-1])[0]
    if ch.size == 0 or n0 + ch.size != c_top:
        return None
    # sign and log|det| at both ends of each bracket, in the basis of the bracket
    ser = ch < n_s - 1
    sg = np.concatenate([sg_s[:-1], sg_e])
    lg = np.concatenate([lg_s[:-1], lg_e])
    lo, hi = bg[ch], bg[ch + 1]
    ref = np.maximum(lg[ch], lg[ch + 1])
    f0 = sg[ch] * np.exp(lg[ch] - ref)
    f1 = sg[ch + 1] * np.exp(lg[ch + 1] - ref)
    # the bracket across the switch has its ends in two bases: use its midpoint
    mixed = ch == n_s - 2
    x0, x1 = lo.copy(), hi.copy()
    side = np.zeros(x0.size, int)
    x = 0.5 * (x0 + x1)
    for _ in range(_SEED_STEPS):
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (x0 * f1 - x1 * f0) / (f1 - f0)
        bad = ~np.isfinite(x) | (x <= x0) | (x >= x1) | mixed
        x[bad] = 0.5 * (x0[bad] + x1[bad])
        if mixed.all():
            break
        fx = np.zeros(x.size)
        for part in (ser & ~mixed, ~ser & ~mixed):
            if part.any():
                sgx, lgx = det(x[part], bool(ser[part][0]))
                fx[part] = sgx * np.exp(np.clip(lgx - ref[part], -700, 700))
        left = (np.sign(fx) == np.sign(f0)) & ~mixed
        x0, f0 = np.where(left, x, x0), np.where(left, fx, f0)
        x1, f1 = np.where(left | mixed, x1, x), np.where(left | mixed, f1, fx)
        f1 = np.where(left & (side == 1), 0.5 * f1, f1)
        f0 = np.where(~left & (side == -1), 0.5 * f0, f0)
        side = np.where(left, 1, -1)
    brackets.extend([lo**4, hi**4, np.ones(lo.size, int)])
    return x**4, n0


def _illinois(lay: _Layout, a: np.ndarray, b: np.ndarray, Ks: tuple, rtol: float = 1e-11) -> np.ndarray:
    """Vectorised Illinois regula falsi for the simple roots bracketed by [a, b].

    The determinant is divided by a fixed positive factor per bracket (its value
    at the left end), which keeps it smooth and avoids overflow.
    """
    out = np.empty(a.size)
    kinds = np.where(_kind_for(b), "series", "exp")
    for kind in ("series", "exp"):
        m = kinds == kind
        if not m.any():
            continue
        x0, x1 = a[m].copy(), b[m].copy()
        f0, ref = _real_det(lay, x0, Ks, kind)
        f1, _ = _real_det(lay, x1, Ks, kind, ref)
        side = np.zeros(x0.size, int)
        x_old = x0.copy()
        active = np.ones(x0.size, bool)
        for _ in range(100):
            with np.errstate(divide="ignore", invalid="ignore"):
                x = (x0 * f1 - x1 * f0) / (f1 - f0)
            bad = ~np.isfinite(x) | (x <= np.minimum(x0, x1)) | (x >= np.maximum(x0, x1))
            x[bad] = 0.5 * (x0[bad] + x1[bad])
            idx = np.nonzero(active)[0]
            fx = np.zeros(x.size)
            fx[idx], _ = _real_det(lay, x[idx], Ks, kind, ref[idx])
            fx[~active] = 0.0
            left = np.sign(fx) == np.sign(f0)
            x0n = np.where(left, x, x0)
            f0n = np.where(left, fx, f0)
            x1n = np.where(left, x1, x)
            f1n = np.where(left, f1, fx)
            # Illinois: halve the value of an end that is retained twice in a row
            f1n = np.where(left & (side == 1), 0.5 * f1n, f1n)
            f0n = np.where(~left & (side == -1), 0.5 * f0n, f0n)
            side = np.where(left, 1, -1)
            conv = (np.abs(x - x_old) <= rtol * np.abs(x)) | (fx == 0) | (np.abs(x1n - x0n) <= rtol * np.abs(x1n))
            x0 = np.where(active, x0n, x0)
            x1 = np.where(active, x1n, x1)
            f0 = np.where(active, f0n, f0)
            f1 = np.where(active, f1n, f1)
            x_old = np.where(active, x, x_old)
            active &= ~conv
            if not active.any():
                break
        out[m] = x_old
    return out


def _newton(lay: _Layout, sh: np.ndarray, Ks: tuple, max_iter: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised Newton on det Theta in ``sh`` with Aberth deflation; returns (roots, converged).

    All roots are iterated together, and the Newton step of each is deflated by
    the others (Aberth-Ehrlich: ``d ln det / d sh - sum_j 1 / (sh_i - sh_j)``),
    so a close neighbour neither slows a root down nor attracts its seed (4
    evaluations from 1 % seeds on the Table 2 case instead of 6 for plain
    Newton).  Convergence is quadratic here: Aberth's cubic rate holds for
    polynomials, and ``det Theta`` has further roots outside the set.
    """
    sh = np.asarray(sh, complex).copy()
    if switch._USE_KERNELS and sh.size:
        cp, cq = _series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
        T0, m0, m1, ms = _sparse_maps(lay, Ks, complex)
        return switch._kern().newton_aberth(
            sh, max_iter, _B_SWITCH**4, lay.ell, lay.alpha, cp.astype(complex), cq.astype(complex),
            T0, *m0, *m1, *ms, lay.n_unknowns,
        )
    conv = np.zeros(sh.size, bool)
    active = np.ones(sh.size, bool)
    last = np.full(sh.size, np.inf)
    for _ in range(max_iter):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        s = sh[idx]
        tr = _log_derivative(lay, s, Ks)  # inf where exactly singular: that root is converged (step 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / (s[:, None] - sh[None, :])
            inv[~np.isfinite(inv)] = 0.0  # itself (and an exact copy)
            step = -1.0 / (tr - inv.sum(axis=1))
        step[~np.isfinite(step)] = 0.0
        lim = 0.2 * np.abs(s)
        big = np.abs(step) > lim
        step[big] = step[big] / np.abs(step[big]) * lim[big]
        sh[idx] = s + step
        a = np.abs(step)
        # converged: step at rounding level, or stagnating at the noise floor of det
        # (det Theta is singular to working precision at the root, so a further
        # step would be noise: stop at 1e-11 relative; convergence is quadratic)
        rel = a / np.abs(s)
        rel_last = last[idx] / np.abs(s)
        # also converged when the iteration is visibly quadratic and the next
        # correction (~ rel^2) is below 1e-12
        quad = (rel <= 1e-6) & (rel <= 10.0 * rel_last**2)
        small = (rel <= 1e-11) | ((rel <= 1e-9) & (a >= 0.5 * last[idx])) | quad
        last[idx] = a
        conv[idx[small]] = True
        active[idx[small]] = False
    return sh, conv


def _clusters(r: np.ndarray, rtol: float = 1e-6) -> list[np.ndarray]:
    """Index groups of roots closer than ``rtol`` (relative) to a neighbour (sorted input)."""
    groups: list[list[int]] = []
    for i in range(r.size):
        if groups and abs(r[i] - r[groups[-1][-1]]) <= rtol * max(abs(r[i]), 1e-300):
            groups[-1].append(i)
        else:
            groups.append([i])
    return [np.array(g) for g in groups]


def _refine_cluster(lay: _Layout, s0: complex, Ks: tuple, k: int, iters: int = 12) -> np.ndarray:
    """Roots of a cluster of ``k`` close eigenvalues near ``s0``.

    Projects the linearisation ``Theta(s0) + (s - s0) Theta'(s0)`` onto the
    ``k``-dimensional near-null space (SVD) and solves the small generalised
    eigenproblem; repeated about the cluster mean until it settles.
    """
    s = complex(s0)
    est = np.full(k, s)
    for _ in range(iters):
        Dv, dDv = _theta_and_derivative(lay, np.array([s]), Ks)
        D0, dD = Dv[0], dDv[0]
        r = _equilibrate(D0[None])[0]
        U, _, Vh = np.linalg.svd(D0 * r)
        Uk = U[:, -k:]
        Vk = Vh[-k:].conj().T
        A = Uk.conj().T @ (D0 * r) @ Vk
        B = Uk.conj().T @ (dD * r) @ Vk
        delta = np.linalg.eigvals(np.linalg.solve(-B, A))
        est = s + delta
        step = abs(np.mean(delta))
        s = complex(np.mean(est))
        if step <= 1e-13 * abs(s):
            break
    return np.sort_complex(est)


def _fast_roots(lay: _Layout, roots0: np.ndarray, br: list, same: bool):
    """Newton at t = 1 from the seeds; None if anything looks doubtful.

    With heavy damping the damped roots can lie far from the undamped seeds
    (support modes at gamma >~ 0.2): when Newton at t = 1 does not converge
    within ``_FAST_ITER`` steps, the damping is switched on in
    ``_FAST_CONTINUATION`` equal steps of ``t`` instead (Newton at each), before
    the careful path is tried.  Returns ``(roots, converged, steps in t)``.
    """
    lo, hi, mult = br
    if roots0.size == 0 or np.any(mult != 1) or any(g.size > 1 for g in _clusters(np.sort(roots0), 1e-3)):
        return None, None, None
    r, conv = _newton(lay, roots0.astype(complex), lay.K, max_iter=_FAST_ITER)
    n_steps = 1
    if not conv.all() and not same:
        n_steps = _FAST_CONTINUATION
        r, conv = roots0.astype(complex), np.ones(roots0.size, bool)
        for step in range(1, n_steps + 1):
            r, c = _newton(lay, r, _support_mats(lay, step / n_steps), max_iter=_FAST_ITER)
            conv &= c
    if not conv.all() or not np.all(np.isfinite(r)) or (r.size > 1 and _min_separation(r) <= 1e-7):
        return None, None, None
    if same and (np.any(r.real < lo * (1 - 1e-12)) or np.any(r.real > hi * (1 + 1e-12)) or np.any(r.imag != 0)):
        return None, None, None
    return r, conv, n_steps


def _continue(lay: _Layout, roots0: np.ndarray, same: bool) -> tuple[np.ndarray, np.ndarray, int]:
    """Continue the undamped roots in t from K0 to K (Newton at each step).

    Clusters of (nearly) repeated undamped roots are treated together by
    :func:`_refine_cluster` (the damping may split them), then polished by
    Newton when they have separated.
    """
    roots0 = np.sort(np.asarray(roots0, float))
    groups = _clusters(roots0, rtol=1e-4)
    single = np.concatenate([g for g in groups if g.size == 1]) if groups else np.zeros(0, int)
    multi = [g for g in groups if g.size > 1]
    out = roots0.astype(complex)
    ok = np.ones(roots0.size, bool)
    n_used = 0
    if single.size:
        if same:
            r, _ = _newton(lay, roots0[single].astype(complex), lay.K, max_iter=3)
            out[single] = r
        else:
            for n_steps in (1, 4, 16, 64):
                r = roots0[single].astype(complex)
                okk = np.ones(r.size, bool)
                for step in range(1, n_steps + 1):
                    r, c = _newton(lay, r, _support_mats(lay, step / n_steps))
                    okk &= c
                n_used = n_steps
                if okk.all() and (r.size < 2 or _min_separation(r) > 1e-7):
                    break
            out[single] = r
            ok[single] = okk
    for g in multi:
        est = _refine_cluster(lay, complex(np.mean(roots0[g])), lay.K, g.size)
        if _min_separation(est) > 1e-6:
            pol, c = _newton(lay, est, lay.K)
            if _min_separation(pol) > 1e-7:
                est = pol
                ok[g] = c
        out[g] = est
    return out, ok, n_used


def _min_separation(r: np.ndarray) -> float:
    r = np.sort_complex(r)
    if r.size < 2:
        return np.inf
    d = np.abs(r[:, None] - r[None, :]) / np.maximum(np.abs(r[:, None]), 1e-300)
    np.fill_diagonal(d, np.inf)
    return float(d.min())
