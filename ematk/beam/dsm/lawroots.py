"""Roots of the nonlinear eigenproblem ``det D(lambda) = 0`` with frequency-dependent supports, counted.

The variable is ``sh = rho A lambda^2 L^4 / EI`` (``lambda^2 = omega_r^2 (1 + i eta_r)``); the support
laws are evaluated at ``omega = sqrt(lambda^2)``, principal root.

**Branch choices.**  ``sqrt`` is analytic off the negative real ``lambda^2`` axis; on the principal
sheet the fractional law ``z = exp(alpha Log(i omega tau))`` has its cut on the positive imaginary
``omega`` axis (``i omega tau`` real ``<= 0``), i.e. again on the negative real ``lambda^2`` axis, and
the Maxwell poles ``omega = i / tau_j`` lie there too.  The search region below lies in the sector
``-phi_lo <= arg lambda^2 <= phi_hi < pi / 2`` (``phi_hi = atan(eta_max)``), a finite distance from
all of them.  The member matrices are meromorphic in ``sh`` with real poles only (the members'
clamped-clamped frequencies of the undamped beam); extra nodes keep them above ``1.5 x`` the region
(:func:`~ematk.beam.dsm.modes._pole_free_nodes`), so ``det D`` is analytic inside the region and its
zeros there are exactly the eigenvalues, with multiplicity.

**Roots** (:func:`law_roots`):

1. the laws frozen at a real ``omega_ref`` (the structure's lowest mode with the laws frozen at
   ``omega = 0``) give constant complex symmetric supports, whose roots are complete by the
   Wittrick-Williams count (:func:`ematk.beam.dsm.modes._counted_modes`); non-symmetric support
   matrices (not self-adjoint: no inertia count) give constant non-symmetric supports, whose roots
   (FE seeds, Newton) are complete by the argument principle of step 3 on the frozen model
   (:func:`ematk.beam.dsm.general.frozen_counted`);
2. homotopy ``K(t; omega) = (1 - t) K(omega_ref) + t K(omega)`` from ``t = 0`` to ``1``, all roots at
   once, Newton at each step from a linear predictor; a step is accepted when every root converged,
   the roots stay distinct and none moved more than a third of the way to its nearest neighbour
   (else the step is halved);
3. **verification** by the argument principle: the number of zeros of ``det D`` inside the contour
   ``{r0 <= |sh|, -phi_lo <= arg sh <= phi_hi, Re sh <= sh_edge}`` is
   ``(1 / 2 pi) [arg det D]`` around it, sampled adaptively until the phase changes by less than
   0.3 rad between neighbouring points (a zero close to the contour makes a jump of about pi and
   forces refinement; the rays are sampled geometrically in ``|sh|``), then summed again with every
   interval halved once more (an aliased ``2 pi``, e.g. a close pair passing within one interval,
   would change it).  ``sh_edge`` is placed in the widest gap between roots just above the band.
4. if the count exceeds the roots found inside, Newton with deflation of the known roots from a
   grid of seeds over the region, then the comparison again.

``complete`` is True only when the count equals the number of distinct converged roots found in the
region, however they were found (a frozen problem or a homotopy that did not converge is noted in
``info["notes"]``, the deflated search then supplies the roots), and every law is analytic (a
``bands`` law or a ``MatrixSupport`` with a callable is not, and is never called complete).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..system import BeamSystem
from .newton import _D_and_dD, _D_of_sh, _pole_free_nodes, _trace, newton_roots
from .nodal import NodalModel, _scaled_matrix, nodal_model, static_rigid

_PHASE_STEP = 0.3  # max phase change [rad] between neighbouring contour points
_MAX_LEVELS = 14  # refinement levels of the contour sampling
_PHI_LO = np.pi / 4  # lower edge of the sector, arg sh = -_PHI_LO (no passive root lies below the real axis)
_ETA_MAX = 1.0  # upper edge: arg sh = atan(eta_max)


class _Scaled:
    """``t * s.matrix(omega)``: the law part of a support in the homotopy."""

    def __init__(self, s, t: float):
        self.s, self.t = s, float(t)

    def matrix(self, omega):
        return self.t * np.asarray(self.s.matrix(omega), complex)


def homotopy_model(model: NodalModel, omega_ref: float, t: float) -> NodalModel:
    """The model with supports ``(1 - t) K(omega_ref) + t K(omega)`` (``t = 1``: the model itself)."""
    if t >= 1.0:
        return model
    K = model.K_const.copy()
    var = []
    for j, s in model.varying:
        K[j] += (1.0 - t) * _scaled_matrix(model.system, np.asarray(s.matrix(np.array([omega_ref])), complex)[0])
        var.append((j, _Scaled(s, t)))
    return dataclasses.replace(model, K_const=K, varying=tuple(var))


def analytic_supports(system: BeamSystem) -> bool:
    """Whether every support matrix is an analytic function of ``omega`` (the count applies)."""
    for s in system.law_supports:
        if getattr(s, "func", None) is not None:
            return False
        if not all(getattr(la, "analytic", True) for la in getattr(s, "laws", ())):
            return False
    return True


def _min_sep(r: np.ndarray) -> np.ndarray:
    """Distance of every root to its nearest neighbour (inf for a single root)."""
    if r.size < 2:
        return np.full(r.size, np.inf)
    d = np.abs(r[:, None] - r[None, :])
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def _distinct(sh: np.ndarray) -> np.ndarray:
    """Roots sorted by ``Re``, duplicates (within 1e-8 relative: two seeds on one root) removed."""
    sh = sh[np.argsort(sh.real)]
    keep: list = []
    for z in sh:
        if all(abs(z - y) > 1e-8 * abs(z) for y in keep):
            keep.append(z)
    return np.array(keep, complex)


def continue_roots(model: NodalModel, omega_ref: float, sh0: np.ndarray, max_steps: int = 64):
    """Continue the roots ``sh0`` of the frozen problem (``t = 0``) to the law problem (``t = 1``).

    Returns
    -------
    sh : ndarray, complex
    ok : bool
        Every root converged at every step and the roots stayed distinct.
    n_steps : int
        Accepted homotopy steps.
    """
    sh = np.asarray(sh0, complex).copy()
    if sh.size == 0:
        return sh, True, 0
    t, dt = 0.0, 0.25
    prev = None  # (t, sh) of the step before
    n_ok = 0
    for _ in range(max_steps):
        t1 = min(1.0, t + dt)
        pred = sh if prev is None else sh + (sh - prev[1]) * (t1 - t) / (t - prev[0])
        r, c = newton_roots(homotopy_model(model, omega_ref, t1), pred)
        reach = _min_sep(sh) / 3.0
        good = bool(c.all() and np.all(np.isfinite(r)) and np.all(np.abs(r - sh) < np.maximum(reach, 1e-300))
                    and np.all(_min_sep(r) > 1e-7 * np.abs(r)))
        if good:
            prev, sh, t = (t, sh), r, t1
            n_ok += 1
            if t >= 1.0:
                return sh, True, n_ok
            dt = min(2.0 * dt, 0.5)
        else:
            dt *= 0.5
            if dt < 1.0 / 512:
                break
    return sh, False, n_ok


def _contour(sh_edge: float, r0: float, phi_lo: float, phi_hi: float):
    """The closed contour (counter-clockwise) as edges ``(map u in [0, 1] -> sh, initial n)``.

    Two rays ``arg sh = -phi_lo`` and ``arg sh = phi_hi`` sampled geometrically in ``|sh|`` (roots
    crowd like ``n^2`` at the bottom), the line ``Re sh = sh_edge`` between them and the arc
    ``|sh| = r0``.
    """
    R_lo = sh_edge / np.cos(phi_lo)
    R_hi = sh_edge / np.cos(phi_hi)

    def ray(phi, R):
        return lambda u: r0 * (R / r0) ** u * np.exp(1j * phi)

    def n_ray(R):
        return int(np.ceil(np.log(R / r0) / np.log(1.25))) + 1

    lo_b = R_lo * np.exp(-1j * phi_lo)
    hi_b = R_hi * np.exp(1j * phi_hi)
    up = ray(phi_hi, R_hi)
    return [(ray(-phi_lo, R_lo), n_ray(R_lo)),
            (lambda u: lo_b + (hi_b - lo_b) * u, 17),
            (lambda u: up(1.0 - u), n_ray(R_hi)),
            (lambda u: r0 * np.exp(1j * (phi_hi + (-phi_lo - phi_hi) * u)), 9)]


def _phase(model: NodalModel, sh: np.ndarray) -> np.ndarray:
    sign, _ = np.linalg.slogdet(_D_of_sh(model, sh))
    return sign


def argument_count(model: NodalModel, sh_edge: float, r0: float, phi_lo: float = _PHI_LO,
                   eta_max: float = _ETA_MAX, check: bool = True) -> tuple[int, float, int, bool]:
    """Zeros of ``det D(sh)`` inside the sector contour (argument principle), see the module docstring.

    Returns
    -------
    count : int
    winding : float
        ``(1 / 2 pi)`` times the total phase change (an integer up to rounding when resolved).
    n_evals : int
        Determinant evaluations.
    resolved : bool
        Every phase step below ``_PHASE_STEP``, the winding within 0.05 of an integer and (``check``)
        unchanged when every interval is halved once more.
    """
    phi_hi = float(np.arctan(eta_max))
    contour = _contour(sh_edge, r0, phi_lo, phi_hi)
    edges = [e for e, _ in contour]
    us = [np.linspace(0.0, 1.0, n) for _, n in contour]
    ph = [_phase(model, e(u)) for e, u in zip(edges, us)]
    n_evals = sum(u.size for u in us)
    resolved = True
    for _ in range(_MAX_LEVELS):
        refined = False
        for k, e in enumerate(edges):
            d = np.abs(np.angle(ph[k][1:] / ph[k][:-1]))
            bad = np.flatnonzero(d > _PHASE_STEP)
            if bad.size == 0:
                continue
            refined = True
            um = 0.5 * (us[k][bad] + us[k][bad + 1])
            pm = _phase(model, e(um))
            n_evals += um.size
            u = np.concatenate([us[k], um])
            p = np.concatenate([ph[k], pm])
            o = np.argsort(u)
            us[k], ph[k] = u[o], p[o]
        if not refined:
            break
    total = 0.0
    for k in range(len(edges)):
        d = np.angle(ph[k][1:] / ph[k][:-1])
        resolved &= bool(np.all(np.abs(d) <= _PHASE_STEP))
        total += float(d.sum())
    # edges meet exactly (same points), so the closed sum is the winding
    w = total / (2 * np.pi)
    resolved &= abs(w - round(w)) < 0.05
    if check:  # the same sum with every interval halved once more (an aliased 2 pi would show)
        total2 = 0.0
        for k, e in enumerate(edges):
            um = 0.5 * (us[k][1:] + us[k][:-1])
            pm = _phase(model, e(um))
            n_evals += um.size
            p = np.empty(2 * ph[k].size - 1, complex)
            p[0::2], p[1::2] = ph[k], pm
            total2 += float(np.angle(p[1:] / p[:-1]).sum())
        resolved &= abs(total2 - total) < 0.1
    return int(round(w)), w, n_evals, resolved


def _in_region(sh: np.ndarray, sh_edge: float, r0: float, phi_lo: float, eta_max: float) -> np.ndarray:
    a = np.angle(sh)
    return (np.abs(sh) > r0) & (a > -phi_lo) & (a < np.arctan(eta_max)) & (sh.real < sh_edge)


def deflated_newton(model: NodalModel, seeds: np.ndarray, known: np.ndarray, max_iter: int = 60):
    """Newton on ``det D(sh) / prod (sh - known)`` from every seed (roots not yet found).

    Returns the converged roots (not deduplicated) and their convergence flags.
    """
    sh = np.asarray(seeds, complex).copy()
    conv = np.zeros(sh.size, bool)
    active = np.ones(sh.size, bool)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        D, dD = _D_and_dD(model, sh[idx])
        g = _trace(model, D, dD)
        if g is None:
            break
        if known.size:
            g = g - np.sum(1.0 / (sh[idx, None] - known[None, :]), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = -1.0 / g
        step = np.where(np.isfinite(step), step, 0.0)
        big = np.abs(step) > 0.2 * np.abs(sh[idx])
        step = np.where(big, step * 0.2 * np.abs(sh[idx]) / np.maximum(np.abs(step), 1e-300), step)
        sh[idx] += step
        rel = np.abs(step) / np.maximum(np.abs(sh[idx]), 1e-300)
        done = rel <= 1e-12
        conv[idx[done]] = True
        active[idx[done]] = False
        active[idx[~np.isfinite(sh[idx])]] = False
    return sh, conv


def count_and_search(model: NodalModel, sh: np.ndarray, n0: int, n_modes: int | None, f_max: float | None,
                     eta_max: float = _ETA_MAX) -> tuple[np.ndarray, int, int, bool, dict]:
    """Steps 3 and 4 of the module docstring: the argument-principle count of ``det D`` over the band's
    region, and the deflated search when roots are missing.

    Parameters
    ----------
    model : NodalModel
        Members pole-free beyond the region (``det D`` analytic inside).
    sh : ndarray, complex
        Roots found so far (distinct, sorted by ``Re``), those beyond the band included.
    n0 : int
        Rigid-body zeros (excluded by the inner arc).
    n_modes, f_max : int or None, float or None
        The band: below ``f_max`` [Hz] or the first ``n_modes`` (zeros included).

    Returns
    -------
    sh : ndarray, complex
        The roots, with those the search added.
    count, n_in : int
        The argument-principle count and the roots found inside the region.
    resolved : bool
    info : dict
        ``count``, ``winding``, ``n_evals``, ``sh_edge_hz``, ``f_min_hz``, ``eta_max``, ``added_by_search``.
    """
    beam = model.system.beam
    sh_of = beam.mu * beam.L**4 / beam.EI
    info: dict = {"eta_max": float(eta_max)}
    f_r = np.sqrt(np.maximum(sh.real, 0.0) / sh_of) / (2 * np.pi)
    if f_max is not None:
        f_band = float(f_max)
    else:
        k = max(int(n_modes) - n0, 0)
        f_band = float(f_r[k - 1]) if 0 < k <= f_r.size else float(f_r[-1] if f_r.size else 1.0)
    cand = f_band * np.linspace(1.0, 1.12, 49)
    if f_max is None and k < f_r.size:
        cand = np.linspace(f_r[k - 1], f_r[k], 51)[1:-1] if k > 0 else cand
    gap = np.min(np.abs(np.log(cand[:, None] / np.maximum(f_r[None, :], 1e-300))), axis=1) if f_r.size else cand
    f_edge = float(cand[int(np.argmax(gap))])
    sh_edge = (2 * np.pi * f_edge) ** 2 * sh_of
    f0 = min(1.0, 0.2 * float(f_r[0])) if f_r.size else 1.0
    r0 = (2 * np.pi * f0) ** 2 * sh_of
    info["sh_edge_hz"] = f_edge
    info["f_min_hz"] = f0
    count, wind, n_ev, resolved = argument_count(model, sh_edge, r0, _PHI_LO, eta_max)
    info.update(count=int(count), winding=float(wind), n_evals=int(n_ev))
    inside = _in_region(sh, sh_edge, r0, _PHI_LO, eta_max)
    n_in = int(inside.sum())
    if resolved and count > n_in:
        # 4. look for the missing roots
        fs = np.geomspace(max(f0, 0.5 * f_r[0] if f_r.size else f0), f_edge, 16)
        etas = np.array([0.05, 0.3, 0.7])
        seeds = ((2 * np.pi * fs[:, None]) ** 2 * (1 + 1j * etas[None, :])).ravel() * sh_of
        new, c = deflated_newton(model, seeds, sh)
        new = new[c & np.isfinite(new)]
        new = new[_in_region(new, sh_edge, r0, _PHI_LO, eta_max)]
        add: list = []
        for z in new:
            if np.min(np.abs(np.concatenate([sh, np.array(add, complex)]) - z), initial=np.inf) > 1e-7 * abs(z):
                add.append(z)
        if add:
            r, c = newton_roots(model, np.array(add, complex))
            sh = _distinct(np.concatenate([sh, r[c]]))
            inside = _in_region(sh, sh_edge, r0, _PHI_LO, eta_max)
            n_in = int(inside.sum())
        info["added_by_search"] = len(add)
    return sh, int(count), n_in, bool(resolved), info


def law_roots(system: BeamSystem, n_modes: int | None, f_max: float | None, counted, eta_max: float = _ETA_MAX):
    """Roots ``sh`` of the law problem and their verification (see the module docstring).

    Parameters
    ----------
    system : BeamSystem
        Frequency-dependent supports (symmetric or not), any theory.
    n_modes, f_max : int or None, float or None
        Modes wanted (rigid-body zeros included) or the band [Hz].
    counted : callable
        ``counted(constant_system, n_modes, f_max) -> DSMModes | None``: the Wittrick-Williams
        counted solver of :mod:`ematk.beam.dsm.modes` (passed in: no import cycle), or for
        non-symmetric supports :func:`ematk.beam.dsm.general.frozen_counted`.
    eta_max : float
        Loss-factor limit of the counted region [-].

    Returns
    -------
    None when the frozen problem cannot be counted, else a tuple of
    model : NodalModel
    n0 : int
        Rigid-body zeros (excluded from the region by its inner arc).
    sh : ndarray, complex
        Roots (sorted by ``Re``), those beyond the band included.
    complete : bool
    info : dict
        ``{"count", "winding", "n_evals", "sh_edge_hz", "eta_max", "homotopy_steps", "omega_ref",
        "reason"}``.
    """
    beam = system.beam
    sh_of = beam.mu * beam.L**4 / beam.EI
    info: dict = {"eta_max": float(eta_max)}
    # 1. reference: the lowest mode with the laws frozen at omega = 0 (its law stiffness is the band's
    #    most influential: heavily damped support modes sit at the bottom)
    f_hi = None if f_max is None else 1.3 * float(f_max)
    n_hi = None if n_modes is None else int(n_modes) + 2
    m0 = counted(system.at(0.0), 1 if n_hi is None else 1, None)
    lam0 = np.asarray(m0.lambda2[m0.n_rigid:]) if m0 is not None else np.zeros(0)
    omega_ref = float(np.sqrt(max(lam0[0].real, 0.0))) if lam0.size else 0.0
    frozen = counted(system.at(omega_ref), n_hi, f_hi)
    if frozen is None:
        info["reason"] = "frozen-law problem not counted"
        return None
    lamf = np.asarray(frozen.lambda2[frozen.n_rigid:], complex)
    info["omega_ref"] = omega_ref
    frozen_ok = bool(frozen.complete)
    # 2. homotopy to the law problem
    w_top = float(np.sqrt(max(np.abs(lamf).max(), 1.0))) if lamf.size else 2 * np.pi * (f_max or 1.0)
    model = nodal_model(system, _pole_free_nodes(system, 1.3 * w_top))
    n0, _ = static_rigid(model)
    sh, ok, n_steps = continue_roots(model, omega_ref, lamf * sh_of)
    info["homotopy_steps"] = n_steps
    reasons = []
    notes = []  # how the roots were found (the verification below does not depend on it)
    if not frozen_ok:
        notes.append("frozen problem: " + frozen.counts.get("reason", "not complete"))
    if not ok:
        notes.append("homotopy did not converge to distinct roots (Newton from the frozen roots instead)")
        # keep what converged at t = 1 from the frozen roots directly
        sh, c = newton_roots(model, lamf * sh_of)
        sh = sh[c]
    sh = _distinct(sh[np.isfinite(sh)])
    # 3. region and count, 4. search
    sh, count, n_in, resolved, cinfo = count_and_search(model, sh, int(n0), n_modes, f_max, eta_max)
    info.update(cinfo)
    wind, n_ev, f0, f_edge = info["winding"], info["n_evals"], info["f_min_hz"], info["sh_edge_hz"]
    distinct = bool(np.all(_min_sep(sh) > 1e-8 * np.abs(sh)))
    analytic = analytic_supports(system)
    if not analytic:
        reasons.append("a support matrix is not analytic (bands law or callable): the argument principle "
                       "does not apply")
    if not resolved:
        reasons.append(f"argument-principle count not resolved (winding {wind:.3f})")
    elif count != n_in:
        reasons.append(f"argument-principle count {count} != {n_in} roots found in the region")
    if not distinct:
        reasons.append("two roots coincide")
    complete = not reasons
    frozen_how = "Wittrick-Williams count" if system.is_self_adjoint else "argument-principle count"
    if notes:
        info["notes"] = "; ".join(notes)
    if complete:
        info["reason"] = (f"argument principle: {count} roots of det D with {f0:g} Hz <= |lambda| / 2 pi, "
                          f"Re lambda^2 <= (2 pi {f_edge:g} Hz)^2, eta <= {eta_max:g} (contour of {n_ev} "
                          f"points), all found (laws frozen at {omega_ref / (2 * np.pi):.4g} Hz: "
                          f"{frozen_how}, {n_steps} homotopy step(s))"
                          + (f"; {info['added_by_search']} found by the deflated search" if info.get("added_by_search")
                             else ""))
    else:
        info["reason"] = "; ".join(reasons + notes)
    return model, int(n0), sh, complete, info
