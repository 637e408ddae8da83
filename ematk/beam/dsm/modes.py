"""Complex modes of the dynamic stiffness model: roots of ``det D(lambda) = 0`` (Timoshenko, laws, general supports).

Constant symmetric supports (any theory): roots isolated by the Wittrick-Williams count
(:mod:`ematk.beam.dsm.count`, no FE), ``complete`` by the count (:func:`_counted_modes`); where the
damping continuation fails, verified by the argument-principle count (:func:`_argument_fallback`).
Frequency-dependent symmetric supports (laws): homotopy from the counted frozen-law problem to the
law problem, verified by an argument-principle count of ``det D`` (:mod:`ematk.beam.dsm.lawroots`,
:func:`_law_modes`); non-symmetric laws the same, the frozen problem counted by the argument principle
too (:mod:`ematk.beam.dsm.general`).  Constant non-symmetric supports: FE seeds, Newton and the
argument-principle count (:func:`ematk.beam.dsm.general.selected_roots`, up to 24 modes in the band); beyond,
or if that count does not verify the roots, seeds are the FE modes of the same system
(:func:`ematk.beam.fe.fe_modes`), each polished by Newton's method on ``det D`` of the exact
nodal matrix in ``sh = rho A lambda^2 L^4 / EI``, ``d sh = -1 / tr(D^-1 dD/dsh)``
(:mod:`ematk.beam.dsm.newton`; the residual is exact, so the root is too).

Branch choices: support laws are evaluated at ``omega = sqrt(lambda^2)`` (principal root:
``Re omega >= 0``, and ``Im omega >= 0`` for damped modes), the branch the FE law modes use; the
fractional law's cut (positive imaginary ``omega`` axis) and the Maxwell poles ``i / tau_j`` lie on
the negative real ``lambda^2`` axis, away from every mode with ``Re lambda > 0``.  Bands laws are
evaluated at ``Re omega`` (not analytic; the root is the fixed point of the frozen problem).

Completeness on the FE-seeded path: ``complete=True`` only when the FE count of two meshes (``n`` and ``2 n`` elements)
agrees below the requested limit and every FE seed polished to a distinct exact root (a count
by a converged discretisation, not an argument-principle count); otherwise ``False`` with the
reason in ``counts["reason"]``.  Known limit of the nodal method: a mode whose shape has a node
(all of ``u, w, psi``) exactly at an interior node of the model also zeroes the member stiffness
denominators there (``det D`` need not vanish); supports are the only interior nodes here.

Speed (the counted path): by default each stage is one compiled call of
:mod:`ematk.beam.dsm.rootkernels` (adaptive count isolation, Newton per root, null vectors and
normalisation), the nodal models are reused for a system of equal content, and every root must
pass a check independent of the block elimination Newton used (the Newton correction from the
pivoted dense null vectors, ``counts["root_check"]``, below ``_ROOT_CHECK`` or within 10x its
rounding floor: ``counts["root_check_ok"]``; else the numpy reference path reruns).
``_FAST = False``: the numpy reference path throughout (the same roots to ~1e-10, and to the
rounding-limited ~1e-8 of near-rigid modes on very soft supports, ``tests/beam/test_dsm_speed.py``).

Mode shapes: right null vectors ``v_r`` and left null vectors ``u_r`` (``u^T D = 0``, plain
transpose; for symmetric supports ``u_r = v_r``, which leaves the normalised vector unique up to
its sign) of ``D(lambda_r)``, normalised by ``u_r^T (-dD/dsh) v_r = 1`` (for constant supports
``-dD/dsh`` is the mass operator: Eq. 23; for laws it includes ``-dK_s/d(lambda^2)``); then
``H(omega) ~ sum_r Psi_r(x_o) Psi~_r(x_i) / (lambda_r^2 - omega^2)`` (exact residues at the
``lambda_r^2``; for laws an approximation away from them, which converges where the law varies
slowly).  Shapes between nodes by local condensation (:func:`~ematk.beam.dsm.nodal.interior_responses`).
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field

import numpy as np

from ...errors import DataError, ModelError
from ..modes_api import ModeShapes
from ..system import BeamSystem
from .newton import _D_of_sh, _omega_of_sh, _pole_free_nodes, newton_roots, newton_roots_fast
from .nodal import NodalModel, assemble, interior_responses, mass_matrix, nodal_model, static_rigid

#: The counted path's compiled stages (:mod:`ematk.beam.dsm.rootkernels`: adaptive count, Newton per
#: root; the normalisation's assembly by the kernel) and the nodal models reused for a system of
#: equal content.  False: the numpy reference path (the same roots, tested).
_FAST = True
#: A root is accepted when the Newton correction from its pivoted dense null vectors,
#: ``|u^T D v / u^T dD v|``, is below this fraction of ``|sh|`` (else the reference path reruns).
_ROOT_CHECK = 1e-9
#: ... or within this multiple of its rounding floor ``eps |D|_F / |u^T dD v| / |sh|``.
_ROOT_CHECK_FLOOR = 10.0

_POLE_FREE = 1.3  # extra nodes of the counted path: members below their pinned-pinned fundamental up to the band
# (then the members' J0 is 0 without sub-division; 0.5 kept them clamped-clamped pole-free only: 10x the Euler time)
_POLE_FREE_NEWTON = 0.5  # Newton's model: members clamped-clamped pole-free up to the band


def _null_vectors(D: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right and left (plain transpose) null vectors and the relative residual ``|D v| / (|D| |v|)``.

    Inverse iteration (two batched LU solves per side from a fixed start; the root makes ``D``
    singular to rounding, so one step already lands on the null vector); the SVD where a solve fails.
    """
    n = D.shape[-1]
    b = np.cos(np.arange(1, n + 1) * 0.7)[None, :, None] * np.ones((D.shape[0], 1, 1))
    try:
        v, w = b, b
        for _ in range(2):
            v = np.linalg.solve(D, v)
            v /= np.linalg.norm(v, axis=1, keepdims=True)
            w = np.linalg.solve(np.swapaxes(D, 1, 2), w)
            w /= np.linalg.norm(w, axis=1, keepdims=True)
        v, w = v[..., 0], w[..., 0]
        ok = np.all(np.isfinite(v)) and np.all(np.isfinite(w))
    except np.linalg.LinAlgError:
        ok = False
    if not ok:
        u, s, vh = np.linalg.svd(D)
        return vh[:, -1, :].conj(), u[:, :, -1].conj(), s[:, -1] / s[:, 0]
    nrm = np.linalg.norm(D, axis=(1, 2), ord=2) if n <= 0 else np.sqrt(np.sum(np.abs(D) ** 2, axis=(1, 2)))
    res = np.linalg.norm(np.einsum("nij,nj->ni", D, v), axis=1) / nrm
    return v, w, res


@dataclass(frozen=True, eq=False)
class DSMModes:
    """Complex modes of the dynamic stiffness model (the :class:`~ematk.beam.Modes` interface).

    Attributes
    ----------
    system : BeamSystem
    lambda2 : ndarray, complex (n,)
        ``lambda_r^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2], rigid-body zeros first.
    n_rigid : int
    complete : bool
        Whether the roots are verified complete (Wittrick-Williams count, argument-principle count
        for laws and non-symmetric supports, FE count of two meshes for constant non-symmetric
        supports beyond 24 modes; see the module docstring).
    counts : dict
        ``{"found", "fe_counts", "n_rigid", "reason", "residual"}``; counted path ``"ww_count"``;
        law path ``"argument_count", "winding", "n_evals", "sh_edge_hz", "f_min_hz", "eta_max",
        "homotopy_steps", "omega_ref"`` (and ``"added_by_search"`` when the deflated search ran).
    """

    system: BeamSystem
    lambda2: np.ndarray
    n_rigid: int
    complete: bool
    counts: dict
    _model: NodalModel = field(repr=False)
    _right: np.ndarray = field(repr=False)  # (n, N) scaled nodal vectors, normalised
    _left: np.ndarray = field(repr=False)

    @property
    def omega(self) -> np.ndarray:
        """``omega_r = sqrt(Re lambda_r^2)`` [rad/s]."""
        return np.sqrt(np.maximum(self.lambda2.real, 0.0))

    @property
    def f_hz(self) -> np.ndarray:
        """``omega_r / 2 pi`` [Hz]."""
        return self.omega / (2 * np.pi)

    @property
    def eta(self) -> np.ndarray:
        """``Im lambda_r^2 / Re lambda_r^2`` [-] (0 for zeros)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.where(self.lambda2.real > 0, self.lambda2.imag / self.lambda2.real, 0.0)
        return e

    @property
    def n_modes(self) -> int:
        """Number of modes held."""
        return int(self.lambda2.size)

    def __len__(self) -> int:
        return self.n_modes

    @property
    def self_adjoint(self) -> bool:
        """Whether every support matrix is symmetric."""
        return bool(self.system.is_self_adjoint)

    def shapes(self, x, side: str = "right", *, modes=None) -> ModeShapes:
        """Mode shapes at ``x`` [m]: :class:`~ematk.beam.modes_api.ModeShapes` ``(u, w, slope)``.

        Each component is (n_modes, n_x), one row per mode, mass-normalised [kg^-1/2].

        ``S`` is the slope ``dw/dx`` for Euler theory and the section rotation ``psi`` for
        Timoshenko.  ``side="left"``: the adjoint shapes (biorthogonal partners; equal to the
        right ones for symmetric supports).
        """
        if side not in ("right", "left"):
            raise DataError(f"side must be 'right' or 'left', got {side!r}")
        x = np.atleast_1d(np.asarray(x, float))
        L = self.system.beam.L
        if np.any(x < -1e-12 * L) or np.any(x > L * (1 + 1e-12)):
            raise DataError(f"positions must lie in [0, {L}] m")
        V = self._right if side == "right" else self._left
        idx = np.arange(self.n_modes) if modes is None else np.atleast_1d(np.asarray(modes, int))
        model = self._model
        Sq = model.scale_q
        out = np.zeros((3, idx.size, x.size), complex)
        at = np.array([np.min(np.abs(model.xh - xi / L)) <= 1e-12 for xi in x])
        for k, r in enumerate(idx):
            vr = V[r, : model.n_dof]
            if at.any():
                nodes = np.array([model.node(xi) for xi in x[at]])
                out[:, k, at] = vr[3 * nodes[None, :] + np.arange(3)[:, None]]
            if (~at).any():
                om = _omega_of_sh(self.system, np.array([self._sh[r]]))
                q = interior_responses(model, om, vr[None, :, None], x[~at])[0, :, :, 0]  # (np, 3)
                out[:, k, ~at] = q.T
        out *= Sq[:, None, None]
        return ModeShapes(out[0], out[1], out[2])

    @property
    def _sh(self) -> np.ndarray:
        beam = self.system.beam
        return self.lambda2 * beam.mu * beam.L**4 / beam.EI


def _seeds(system: BeamSystem, n_elements: int, n_want: int | None, f_lim: float | None):
    from ..fe import fe_modes

    if system.is_frequency_dependent:
        system = system.at(0.0)  # linear FE seeds: the laws frozen at their static stiffness
    kw = {"n_modes": None if n_want is None else n_want + 4}
    if f_lim is not None:
        kw["f_max"] = f_lim
    if n_want is None and f_lim is None:
        kw["n_modes"] = 14
    m = fe_modes(system, n_elements=n_elements, **kw)
    return np.asarray(m.lambda2, complex)


def dsm_modes(system: BeamSystem, *, n_modes: int | None = None, f_max: float | None = None,
              n_elements: int = 24) -> DSMModes:
    """Modes of the exact dynamic stiffness model below ``f_max`` [Hz] or the first ``n_modes``.

    Parameters
    ----------
    system : BeamSystem
        Any theory; constant, law or general supports.
    n_modes : int, optional
        Modes wanted (rigid-body zeros included).  Default 10 if neither is given.
    f_max : float, optional
        Upper frequency [Hz].
    n_elements : int
        FE mesh of the seeds (and ``2 n_elements`` for the count check).

    Returns
    -------
    DSMModes
    """
    if n_modes is None and f_max is None:
        n_modes = 10
    if n_modes is not None and (int(n_modes) != n_modes or n_modes < 1):
        raise ModelError(f"n_modes must be a positive integer, got {n_modes!r}")
    if f_max is not None and not (np.isfinite(f_max) and f_max > 0):
        raise ModelError(f"f_max must be a positive frequency [Hz], got {f_max!r}")
    beam = system.beam
    if not system.is_frequency_dependent and system.is_self_adjoint:
        hit = _counted_modes(system, n_modes, f_max)
        if hit is not None and _FAST and not hit.counts.get("root_check_ok", True):
            hit = _counted_modes(system, n_modes, f_max, fast=False)  # a root not verified: the reference path
        if hit is not None:
            return hit
    if system.is_frequency_dependent:
        hit = _law_modes(system, n_modes, f_max)
        if hit is not None:
            return hit
    elif not system.is_self_adjoint:  # constant non-symmetric: argument principle (dsm/general.py)
        from .general import MAX_ROOTS, selected_roots

        hit = selected_roots(system, n_modes, f_max, MAX_ROOTS)
        if hit is not None and hit[4]:
            return _finish(system, *hit)
    f_lim = None if f_max is None else 1.1 * float(f_max)
    seeds = _seeds(system, n_elements, n_modes, f_lim)
    seeds_all = seeds
    model = nodal_model(system, _pole_free_nodes(system, float(np.sqrt(np.abs(seeds).max())) * 1.3))
    n0, _ = static_rigid(model)
    seeds = seeds[np.abs(seeds) > 1e-9 * max(np.abs(seeds).max(), 1.0)] if n0 else seeds
    seeds = seeds[seeds.real > 0]
    sh0 = seeds * beam.mu * beam.L**4 / beam.EI
    sh, conv = newton_roots(model, sh0)
    lam2 = sh * beam.EI / (beam.mu * beam.L**4)
    # distinct roots
    order = np.argsort(lam2.real)
    lam2, sh, conv, sh0 = lam2[order], sh[order], conv[order], sh0[order]
    distinct = np.ones(lam2.size, bool)
    for i in range(1, lam2.size):
        if np.min(np.abs(lam2[:i][distinct[:i]] - lam2[i]), initial=np.inf) <= 1e-8 * abs(lam2[i]):
            distinct[i] = False
    laws = system.is_frequency_dependent
    moved = np.abs(sh - sh0) > 0.2 * np.abs(sh0)  # jumped to another root
    if laws:
        moved[:] = False  # the law moves the roots from the static-stiffness seeds
    ok = conv & distinct & ~moved
    reason = ""
    if not np.all(ok):
        reason = (f"{int(np.sum(~conv))} seed(s) not converged, {int(np.sum(~distinct))} duplicate(s), "
                  f"{int(np.sum(moved))} jumped")
    lam2, sh = lam2[ok], sh[ok]
    # selection
    keep = np.ones(lam2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi) <= f_max
    if n_modes is not None:
        keep &= np.arange(lam2.size) < max(int(n_modes) - n0, 0)
    nxt = lam2[~keep]
    lam2, sh = lam2[keep], sh[keep]
    # completeness by the FE count of two meshes, below a limit between the last root and the next
    complete = not reason and not laws
    fe_counts = None
    if laws:
        reason = (reason + "; " if reason else "") + (
            "frequency-dependent supports: roots not counted (seeds from the laws frozen at omega = 0)")
    if complete:
        fr = np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi)
        f_top = float(fr[-1]) if fr.size else 0.0
        if f_max is not None:
            limit = float(f_max)
        elif nxt.size:
            limit = float(np.sqrt(f_top * np.sqrt(max(nxt[0].real, 0)) / (2 * np.pi)))
        else:
            limit = 1.02 * f_top
        c = []
        for ne, lam_fe in ((n_elements, seeds_all), (2 * n_elements, None)):
            if lam_fe is None or (f_max is None and nxt.size == 0):
                lam_fe = _seeds(system, ne, None, 1.1 * limit + 1.0)
            c.append(int(np.sum(np.sqrt(np.maximum(lam_fe.real, 0)) / (2 * np.pi) <= limit)))
        fe_counts = c
        n_found = int(lam2.size)
        if c[0] != c[1]:
            complete, reason = False, f"FE counts of {n_elements} and {2 * n_elements} elements differ ({c})"
        elif c[0] != n_found + n0:
            complete, reason = False, f"FE count {c[0]} below {limit:g} Hz != {n_found + n0} roots found"
        else:
            reason = f"FE count of {n_elements} and {2 * n_elements} elements = {c[0]} modes below {limit:g} Hz"
    counts = {"found": None, "n_rigid": int(n0), "fe_counts": fe_counts, "reason": reason}
    return _finish(system, model, n0, lam2, sh, complete, counts)


def dsm_refine(system: BeamSystem, lambda2_guess) -> DSMModes:
    """Newton-refine eigenvalue guesses [rad^2/s^2] on the exact dsm model (a sweep's warm start).

    As :func:`ematk.beam.exact.refine_modes` for the Euler solver: no counting (``complete=False``),
    zeros in ``lambda2_guess`` kept as rigid-body zeros; ``counts["newton_converged"]`` tells whether
    every root converged and ``counts["min_separation"]`` the smallest relative distance between two
    roots (two guesses on one root show as ~0).  Laws at ``omega = sqrt(lambda^2)``.
    """
    lam = np.asarray(lambda2_guess, complex).ravel()
    if lam.size == 0 or not np.all(np.isfinite(lam)):
        raise ModelError("lambda2_guess must be a non-empty array of finite values [rad^2/s^2]")
    beam = system.beam
    n_rigid = int(np.sum(lam == 0))
    lam = lam[lam != 0]
    sh_of = beam.mu * beam.L**4 / beam.EI
    w_top = float(np.sqrt(np.abs(lam).max())) if lam.size else 1.0
    model = nodal_model(system, _pole_free_nodes(system, 1.3 * w_top))
    sh, conv = newton_roots(model, lam * sh_of)
    order = np.argsort(sh.real)
    sh, conv = sh[order], conv[order]
    counts = {"found": None, "n_rigid": n_rigid, "fe_counts": None, "newton_converged": bool(conv.all()),
              "min_separation": _min_sep(sh), "reason": "refined from guesses: not counted"}
    return _finish(system, model, n_rigid, sh / sh_of, sh, False, counts)


#: Relative step of the five-point derivative of the normalisation (:func:`_finish`).
_NORM_STEP = 2e-3


def _finish(system, model, n0, lam2, sh, complete, counts, fast: bool = False) -> DSMModes:
    """Null vectors, normalisation and rigid-body zeros of the roots ``sh``.

    ``fast``: the compiled assembly.  ``counts["root_check"]``: the largest Newton correction
    ``|u^T D v / u^T dD v| / |sh|`` from the pivoted dense null vectors (a root's distance from
    ``det D = 0``, independent of the block elimination the roots came from);
    ``counts["root_check_ok"]``: every root's correction below ``_ROOT_CHECK`` or within 10x its
    rounding floor ``eps |D|_F / |u^T dD v| / |sh|``.
    """
    beam = system.beam
    N = model.n_dof
    if sh.size:
        # dD/dsh for the normalisation: five-point stencil with a step of _NORM_STEP |sh|, on the
        # numpy assembly (nodal.assemble).  The compiled D (newton._D_of_sh) gives the roots, but
        # its derivative, projected on the null vectors, cancels badly on the short members of the
        # pole-free model: on soft damped supports int mu (W^2 + U^2) dx came out 0.99998 - 0.0055i
        # (now 1 - 8e-5i); a step of 1e-6 |sh| also lost mode 1 to rounding (2.5e-4, now 1e-8).  The
        # members stay below their clamped-clamped poles (>= 1.3 x the top root): the stencil's
        # truncation error is ~(2e-3 / 0.7)^4.
        hd = _NORM_STEP * np.abs(sh)
        n = sh.size
        got = _finish_kernel(model, sh, hd) if fast and not model.varying else None
        if got is not None:
            v, w, res, nrm, chk, flo = got
        else:
            sh5 = np.concatenate([sh, sh + hd, sh - hd, sh + 2 * hd, sh - 2 * hd])
            D5 = assemble(model, _omega_of_sh(system, sh5))  # one call
            D = D5[:n]
            v, w, res = _null_vectors(D)
            if system.is_self_adjoint:
                w = v  # D^T = D: the left null vector is the right one (no rounding phase between them)
            dD = (8.0 * (D5[n:2 * n] - D5[2 * n:3 * n]) - (D5[3 * n:4 * n] - D5[4 * n:])) / (12.0 * hd)[:, None, None]
            nrm = np.einsum("ni,nij,nj->n", w, -dD, v)
            # Newton correction from the pivoted null vectors: how far each root is from det D = 0
            chk = np.abs(np.einsum("ni,nij,nj->n", w, D, v) / nrm) / np.abs(sh)
            flo = np.finfo(float).eps * np.sqrt(np.sum(np.abs(D) ** 2, axis=(1, 2))) / np.abs(nrm) / np.abs(sh)
        check = float(np.max(chk))
        # accepted: the correction below _ROOT_CHECK or within 10x its own rounding floor (stiff
        # supports make |D|_F large: measured check / floor <= 0.4 on both paths)
        check_ok = bool(np.all(chk <= np.maximum(_ROOT_CHECK, _ROOT_CHECK_FLOOR * flo)))
        sq = np.sqrt(nrm)
        v = v / sq[:, None]
        w = w / sq[:, None]
    else:
        v = w = np.zeros((0, model.n_unknowns), complex)
        res = np.zeros(0)
        check, check_ok = 0.0, True
    # rigid-body zeros: null vectors of the static matrix, M-biorthonormal
    if n0:
        Vr, Wl = _rigid_vectors(model, n0)
        v = np.vstack([Vr, v])
        w = np.vstack([Wl, w])
        lam2 = np.concatenate([np.zeros(n0, complex), lam2])
    scale = 1.0 / np.sqrt(beam.mu * beam.L**3)
    counts = dict(counts, found=int(lam2.size), residual=[float(r) for r in res], root_check=check,
                  root_check_ok=check_ok)
    return DSMModes(system, lam2, int(n0), bool(complete), counts, model, v[:, :N] * scale, w[:, :N] * scale)


def _finish_kernel(model: NodalModel, sh: np.ndarray, hd: np.ndarray):
    """Null vectors, residuals, normalisation and root check by the compiled
    :func:`ematk.beam.dsm.rootkernels.null_vectors_norm` (member-wise stencil); None if any root
    needs the numpy path (exactly singular pivot, non-finite vector)."""
    from .rootkernels import null_vectors_norm

    v, w, res, nrm, chk, flo, ok = null_vectors_norm(
        np.ascontiguousarray(sh, complex), np.ascontiguousarray(hd, float), model.ell, model.f_seg, model.rho_seg,
        float(model.alpha), np.ascontiguousarray(model.K_const), np.ascontiguousarray(model.C_rows, float),
        bool(model.system.is_self_adjoint))
    if not ok.all():
        return None
    return v, w, res, nrm, chk, flo


def _counted_modes(system: BeamSystem, n_modes: int | None, f_max: float | None,
                   fast: bool | None = None) -> DSMModes | None:
    """Roots isolated by the Wittrick-Williams count (:mod:`ematk.beam.dsm.count`), no FE.

    Undamped roots (real part of the supports) bracketed by the count and polished by Newton,
    then continued in the damping ``Re K + i t Im K``.  ``complete`` is True when every counted
    root was isolated, converged inside its bracket and stayed distinct along the continuation.
    Returns None (FE path) when the count cannot be set up.
    """
    from .count import bracket_roots, bracket_roots_fast, damped_model, refine_brackets, undamped_model

    fast = _FAST if fast is None else bool(fast)
    newton = newton_roots_fast if fast else newton_roots
    model_of = _model_cached if fast else (lambda system, w: nodal_model(system, _pole_free_nodes(system, w)))
    beam = system.beam
    c0 = np.sqrt(beam.EI / beam.mu) / beam.L**2
    if f_max is not None:
        omega_hi = 2 * np.pi * float(f_max) * 1.1
        n_want = None
    else:
        n_want = int(n_modes)
        omega_hi = ((n_want + 0.5) * np.pi) ** 2 * c0
    n0 = _static_nullity_cached(system) if fast else _static_nullity(nodal_model(system))
    for _ in range(12):
        model_c = model_of(system, _POLE_FREE * omega_hi)
        m_c = _undamped_cached(model_c) if fast else undamped_model(model_c)
        got = None
        if fast:
            got = bracket_roots_fast(m_c, omega_hi, n0, None if n_want is None else max(n_want - n0, 0))
        lo, hi, iso, n_total = got if got is not None else bracket_roots(m_c, omega_hi, n0)
        if n_want is None or n_total >= n_want + 1:
            break
        omega_hi *= 1.5
    else:
        return None
    # Newton on fewer nodes (members clamped-clamped pole-free up to the band): the dense solves of
    # Newton cost N^3, the count's nodes are only needed by the count
    model = model_of(system, _POLE_FREE_NEWTON * omega_hi)
    m_u = _undamped_cached(model) if fast else undamped_model(model)
    if n_want is not None:  # the wanted roots and the next one (the count's limit)
        keep = np.arange(lo.size) < max(n_want - n0, 0)
        lo, hi, iso = lo[keep], hi[keep], iso[keep]
    sh_of = beam.mu * beam.L**4 / beam.EI

    def polish(lo, hi):
        sh, conv = newton(m_u, ((0.5 * (lo + hi))**2 * sh_of).astype(complex))
        w = np.sqrt(np.abs(sh) / sh_of)
        inside = (w >= lo * (1 - 1e-9)) & (w <= hi * (1 + 1e-9)) & (np.abs(sh.imag) <= 1e-8 * np.abs(sh))
        return sh, conv, inside

    damped = bool(np.any(model.K_const.imag)) and lo.size > 0
    if damped and iso.all():
        direct = _fast_damped(model, lo, hi, sh_of, newton)
        if direct is not None:
            return _finish_counted(system, model, n0, direct / sh_of, direct, f_max, n_total, hi,
                                   "Newton on the damped system from the counted brackets", fast=fast)
    sh, conv, inside = polish(lo, hi)
    bad = np.flatnonzero(~(conv & inside) & iso)
    if bad.size:  # Newton left a wide bracket: bisect it further and polish again
        lo2, hi2 = refine_brackets(m_c, lo[bad], hi[bad], n0 + 1 + bad, 1e-5)
        sh[bad], conv[bad], inside[bad] = polish(lo2, hi2)
    sh = sh.real.astype(complex)
    ok = iso & conv & inside
    reason = ""
    if not ok.all():
        reason = (f"{int(np.sum(~iso))} root(s) not isolated by the count, {int(np.sum(~conv))} not converged, "
                  f"{int(np.sum(~inside))} outside their bracket")
    n_steps = 0
    if np.any(model.K_const.imag) and sh.size:
        for n_steps in (1, 4, 16):
            r = sh.copy()
            okk = np.ones(r.size, bool)
            for step in range(1, n_steps + 1):
                r, c = newton(damped_model(model, step / n_steps), r)
                okk &= c
            sep = _min_sep(r)
            if okk.all() and sep > 1e-7:
                break
        if not (okk.all() and sep > 1e-7):
            reason = (reason + "; " if reason else "") + "damping continuation did not converge to distinct roots"
            ok &= okk
        sh = r
    how = f"continued in the damping ({n_steps} step(s))" if n_steps else ""
    if reason and np.any(model.K_const.imag) and system.is_self_adjoint:
        hit = _argument_fallback(model_c, sh, n0, n_want, f_max)
        if hit is not None:
            sh, how = hit
            reason = ""
            n_total = n0 + int(sh.size)
    return _finish_counted(system, model, n0, sh / sh_of, sh, f_max, n_total, hi, how, reason, fast=fast)


def _argument_fallback(model_c: NodalModel, sh: np.ndarray, n0: int, n_want: int | None, f_max: float | None):
    """Damped constant supports whose damping continuation failed: the roots verified (and completed by
    the deflated search) by the argument-principle count of :mod:`ematk.beam.dsm.lawroots` on the
    count's model (members pole-free beyond the region).  ``(sh, how)`` or None if it does not verify.
    """
    from .lawroots import _distinct, count_and_search

    sh = _distinct(sh[np.isfinite(sh)])
    sh, cnt, n_in, resolved, info = count_and_search(model_c, sh, n0, n_want, f_max)
    if not (resolved and cnt == n_in) or _min_sep(sh) <= 1e-8:
        return None
    if n_want is not None:
        sh = sh[: max(n_want - n0, 0)]
    how = (f"damping continuation did not converge; argument principle: {cnt} roots of det D below "
           f"{info['sh_edge_hz']:g} Hz with eta <= {info['eta_max']:g}, all found"
           + (f" ({info['added_by_search']} by the deflated search)" if info.get("added_by_search") else ""))
    return sh, how


def _law_modes(system: BeamSystem, n_modes: int | None, f_max: float | None) -> DSMModes | None:
    """Frequency-dependent symmetric supports: homotopy from the counted frozen-law problem, verified by
    the argument principle (:mod:`ematk.beam.dsm.lawroots`).  None when the frozen problem is not counted."""
    from .lawroots import law_roots

    counted = _counted_modes
    if not system.is_self_adjoint:  # non-symmetric laws: frozen roots counted by the argument principle
        from .general import frozen_counted as counted
    out = law_roots(system, n_modes, f_max, counted)
    if out is None:
        return None
    model, n0, sh, complete, info = out
    beam = system.beam
    lam2 = sh * beam.EI / (beam.mu * beam.L**4)
    keep = np.ones(lam2.size, bool)
    if f_max is not None:
        keep &= np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi) <= f_max
    if n_modes is not None:
        keep &= np.arange(lam2.size) < max(int(n_modes) - n0, 0)
    counts = {"found": None, "n_rigid": int(n0), "fe_counts": None, "argument_count": info.get("count"),
              **{k: v for k, v in info.items() if k != "count"}}
    return _finish(system, model, n0, lam2[keep], sh[keep], complete, counts)


def _fast_damped(model: NodalModel, lo: np.ndarray, hi: np.ndarray, sh_of: float,
                 newton=newton_roots) -> np.ndarray | None:
    """Newton on the damped system straight from the bracket midpoints; None if anything looks doubtful.

    Accepted when every root converged, the roots are distinct, keep the order of their brackets and
    none lies in another root's bracket (the continuation path ``t: 0 -> 1`` did not cross).
    """
    r, c = newton(model, ((0.5 * (lo + hi)) ** 2 * sh_of).astype(complex))
    if not c.all() or not np.all(np.isfinite(r)) or _min_sep(r) <= 1e-7:
        return None
    w = np.sqrt(np.maximum(r.real, 0.0) / sh_of)
    if np.any(np.diff(w) <= 0):
        return None
    if w.size > 1 and (np.any(w[1:] <= hi[:-1]) or np.any(w[:-1] >= lo[1:])):
        return None
    return r


def _finish_counted(system, model, n0, lam2, sh, f_max, n_total, hi, how, reason="", fast=False) -> DSMModes:
    order = np.argsort(lam2.real)
    lam2, sh = lam2[order], sh[order]
    if f_max is not None:
        sel = np.sqrt(np.maximum(lam2.real, 0)) / (2 * np.pi) <= f_max
        lam2, sh = lam2[sel], sh[sel]
    complete = not reason
    if complete:
        lim = f"{f_max:g} Hz" if f_max is not None else f"{hi[-1] / (2 * np.pi) if hi.size else 0:g} Hz"
        reason = f"Wittrick-Williams count: {int(lam2.size) + n0} undamped roots below {lim}" + (
            f", {how}" if how else "")
    counts = {"found": None, "n_rigid": int(n0), "fe_counts": None, "ww_count": int(n_total), "reason": reason}
    return _finish(system, model, n0, lam2, sh, complete, counts, fast=fast)


def _min_sep(r: np.ndarray) -> float:
    if r.size < 2:
        return np.inf
    d = np.abs(r[:, None] - r[None, :]) / np.maximum(np.abs(r[:, None]), 1e-300)
    np.fill_diagonal(d, np.inf)
    return float(d.min())


#: Nodal models of recently solved systems, keyed by content and band (as the Euler solver's
#: layouts, :func:`ematk.beam.exact.layout._layout_cached`): nodes, frames and scaled supports
#: depend on the system and the pole-free band only.
_MODELS: collections.OrderedDict = collections.OrderedDict()
_MODELS_MAX = 24


def _system_key(system: BeamSystem) -> tuple | None:
    """Content key of a system with constant supports (None: not cached)."""
    from ..system import _is_law_support

    if any(_is_law_support(s) for s in system.supports):
        return None
    b = system.beam
    sup = tuple((type(s).__name__, float(s.x), np.asarray(s.K).dtype.str, np.asarray(s.K).tobytes(),
                 np.asarray(s.C).shape, np.asarray(s.C, float).tobytes()) for s in system.supports)
    th = tuple(sorted(system.theory.to_dict().items()))
    return (float(b.E), float(b.rho), float(b.L), float(b.A), float(b.I), th) + sup


def _cache_get(key, make):
    hit = _MODELS.get(key)
    if hit is not None and hit[0] == key:
        _MODELS.move_to_end(key)
        return hit[1]
    val = make()
    _MODELS[key] = (key, val)
    while len(_MODELS) > _MODELS_MAX:
        _MODELS.popitem(last=False)
    return val


def _model_cached(system: BeamSystem, omega_lim: float) -> NodalModel:
    """``nodal_model(system, _pole_free_nodes(system, omega_lim))``, reused for a system of equal content."""
    key = _system_key(system)
    make = lambda: nodal_model(system, _pole_free_nodes(system, omega_lim))  # noqa: E731
    if key is None:
        return make()
    model = _cache_get(("model", float(omega_lim)) + key, make)
    return model if model.system.beam == system.beam else make()


def _undamped_cached(model: NodalModel) -> NodalModel:
    """:func:`~ematk.beam.dsm.count.undamped_model`, kept in the model's cache (with its frames)."""
    from .count import undamped_model

    hit = model._cache.get("undamped")
    if hit is None:
        hit = model._cache["undamped"] = undamped_model(model)
    return hit


def _static_nullity_cached(system: BeamSystem) -> int:
    """:func:`_static_nullity` of the system's nodal model, reused for a system of equal content."""
    key = _system_key(system)
    make = lambda: _static_nullity(nodal_model(system))  # noqa: E731
    return make() if key is None else _cache_get(("n0",) + key, make)


def _static_nullity(model: NodalModel) -> int:
    """Static nullity (as :func:`~ematk.beam.dsm.nodal.static_rigid`, the static matrix from the kernel)."""
    N = model.n_dof
    K = _D_of_sh(model, np.zeros(1, complex))[0][:N, :N]
    C = model.C_rows
    if C.shape[0]:
        _, _, vt = np.linalg.svd(C)
        T = vt[C.shape[0]:].T.conj()
        K = T.T @ K @ T
    ev = np.linalg.eigvalsh(0.5 * (K + K.T).real)
    tol = 20 * np.finfo(float).eps * max(np.abs(ev).max(initial=0.0), 1e-300)
    return int(np.sum(np.abs(ev) <= tol))


def _rigid_vectors(model: NodalModel, n0: int) -> tuple[np.ndarray, np.ndarray]:
    N = model.n_dof
    D0 = assemble(model, np.zeros(1))[0]
    u, s, vh = np.linalg.svd(D0)
    Vr = vh[-n0:].conj()  # (n0, Nt)
    Wl = u[:, -n0:].T.conj()
    M = np.zeros((model.n_unknowns, model.n_unknowns))
    M[:N, :N] = mass_matrix(model)
    G = Wl @ M @ Vr.T  # (n0, n0)
    return Vr, np.linalg.solve(G, Wl)  # biorthonormal: Wl M Vr^T = I
