"""Exact (analytical) solution of the supported coupled beam (paper Section 3).

The beam is split into segments at the supports (and, for a harmonic
response, at the force points).  On each segment the axial and flexural
motions obey the rod and Euler-Bernoulli equations exactly; the six unknown
coefficients per segment (2 axial + 4 flexural) are tied together by the
continuity and jump conditions at the nodes (see :mod:`ematk.beam.system` for
the sign conventions).  With supports only at the two ends there is one
segment and the global matrix is the paper's 6x6 frequency matrix
``Theta(lambda)`` (Table 1, with its rows 3 and 6 corrected), written in a
better-conditioned basis.

Non-dimensional variables
-------------------------
Lengths are scaled by ``L`` (``xh = x / L``, ``uh = u / L``, ``wh = w / L``),
forces by ``EI / L^2`` and moments by ``EI / L``, so that force and
displacement remain work-conjugate and the scaled support matrices stay
symmetric when the physical ones are.  The eigenvalue variable is
``sh = mu lambda^2 L^4 / (EI) = (beta_w L)^4``; ``(beta_u L)^2 = sh / alpha``
with ``alpha = A L^2 / I``.

Bases
-----
``"exp"`` (default, ``|beta_w L| > 2``): on a segment of scaled length ``l``
with local coordinate ``xi``::

    uh = d1 sin(bu xi) + d2 cos(bu xi)
    wh = c1 sin(b xi) + c2 cos(b xi) + c3 exp(-b xi) + c4 exp(-b (l - xi))

(decaying exponentials instead of the sinh/cosh of Eq. 9, which lose about 8
digits by mode 10).  ``"series"`` (``|beta_w L| <= 2`` and ``lambda = 0``): the
Krylov-type power series ``phi_j = sum_k sh^k xi^(4k+j) / (4k+j)!`` and the
rod series, entire functions of ``sh``; at ``sh = 0`` they are the polynomial
rigid-body / static solutions.

Root finding and completeness
-----------------------------
1. The undamped, symmetric part of the problem (``K0 = Re (K + K^T) / 2`` for
   each support, ideal constraints unchanged) is real and self-adjoint: its
   eigenvalues below any frequency are counted exactly by the
   Wittrick-Williams algorithm (clamped-segment counts plus the number of
   negative eigenvalues of the assembled nodal dynamic stiffness).  Roots are
   isolated by vectorised bisection on this count (to 1 % brackets in
   ``beta L``); multiple roots are kept with their multiplicity.  Rigid-body
   zeros are the null space of the static nodal stiffness (eigenvalues below
   ``20 eps`` times the largest).
2. Fast path: seeds from the sign changes of the real undamped ``det Theta``
   on a grid in ``beta L``, accepted only when the Wittrick-Williams counts at
   the ends of the grid equal the number of sign changes (then each bracket
   holds exactly one root; otherwise the count bisection of 1. gives the
   brackets), then Newton's method on ``det Theta`` of the full (damped)
   problem (``d log det / d sh = tr(Theta^-1 Theta')``, analytic ``Theta'``),
   all roots together, each step deflated by the others (Aberth-Ehrlich).  With
   heavy damping, when Newton at full damping does not converge, the damping
   is switched on in 4 steps instead.  If any track still fails, two tracks
   merge or (undamped) a root leaves its bracket, the careful path is taken: the undamped roots
   are polished by a bracketing (Illinois) iteration on the real determinant
   and continued in ``t`` from ``K(0) = K0`` to ``K(1) = K``, with more steps
   if two tracks merge.
   Clusters of undamped roots closer than 1e-4 (relative) are continued
   together: the linearisation of ``Theta`` projected on its near-null space
   gives the split roots, then Newton polishes them.
3. The damped roots are then counted independently by the argument principle
   on ``det Theta(sh)``: a disk ``|sh| < s_a`` (series basis, contains the
   rigid zeros) plus an annular sector ``s_a < |sh| < s_hi`` (exponential
   basis) in the wedge ``-0.6 < arg sh < atan(eta_bound) + 0.6``.  For
   symmetric supports with positive semi-definite ``Re K`` every eigenvalue
   satisfies ``Im / Re = psi^H Im(K) psi / psi^H Re(K_total) psi <= eta_bound``
   (the largest generalised eigenvalue of ``(Im K_s, Re K_s)`` over the
   supports), so the wedge holds them all; for non-symmetric supports the
   wedge is ``(-pi/2 + 0.25, pi/2 + 0.25)``.
   ``complete`` is True when the Wittrick-Williams count, the argument count
   and the number of roots found all agree, every Newton iteration converged
   and every counted root (returned or not) makes the row-equilibrated
   ``Theta`` singular to ``sigma_min / sigma_max < 1e-9``, a repeated root
   with as many null vectors as copies (``counts["max_residual"]``).
   The argument count is evaluated numerically: the phase of ``det Theta`` is
   sampled along the contours and refined wherever it moves by more than 0.6
   rad (or ``|det|`` by more than e^3) between neighbours.  It is a check, not
   a proof in interval arithmetic: a pair of roots hugging the contour closer
   than the refinement resolves could in principle be missed.  (The
   Wittrick-Williams count is exact, but of the undamped problem.)

Speed: ``Theta`` is linear in the end rows of the segment bases, and every
end-row entry is a constant times one of a few features per segment
(``b^p {1, sin, cos, exp}(b l)`` and the rod terms; in the series basis the
polynomials ``phi_j(l)``, ``psi_j(l)``).  The root finder, the argument count,
the null vectors and the Wittrick-Williams count therefore assemble ``Theta``,
``d Theta / d sh`` and the segment end rows of a whole batch of ``sh`` with one
matrix product of the features and constant maps (built once per layout and
support matrices; the layouts of recently solved systems are reused).  These
equal the reference assembly (:func:`_assemble`, used by the FRF path) to
round-off (``tests/beam/test_exact_perf_regression.py``).  The constant maps
are very sparse (37 nonzeros of 21 x 36 for an end-supported beam), and the
per-point work (features, sparse assembly, row equilibration, a pivoted LU for
``log det`` or ``tr(Theta^-1 dTheta)``, the nodal stiffness) runs in compiled
numba kernels (:mod:`ematk.beam._kernels`); the numpy functions remain their
reference (``_USE_KERNELS = False``), and the tests compare the two.

Non-self-adjoint systems (non-symmetric supports) also get the adjoint
(left) eigenfunctions, those of the supports ``K^T``, biorthonormalised so
that the modal expansion stays exact (:func:`modal_frf_array`).

Limitations: supports closer together than about 1e-3 L make the nodal
stiffness of the short segment ~1e9 times stiffer than the rest, and a mode
whose static stiffness is below ``20 eps`` of that is reported as a rigid zero.

Eigenvalues are ``lambda_r^2 = omega_r^2 (1 + i eta_r)``, ``f_r = omega_r / 2 pi``.
Eigenfunctions are normalised by Eq. 23 with the plain transpose,
``int mu (W_r^2 + U_r^2) dx = 1``; the remaining sign is fixed on 65
equispaced points: scanning from ``x = 0`` (``W`` before ``U`` at each point),
the first sample that reaches half the largest modulus has a positive real
part (independent of how the beam is split into segments).
"""

from __future__ import annotations

import collections
import dataclasses
import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import DataError, ModelError, ModelWarning
from .system import DIRECTIONS, Beam, BeamSystem

__all__ = [
    "BeamModes",
    "exact_modes",
    "refine_modes",
    "exact_frf",
    "exact_frf_array",
    "modal_frf",
    "modal_frf_array",
    "frequency_matrix",
    "paper_frequency_matrix",
    "wittrick_williams_count",
]

_SERIES_TERMS = 22
_B_SWITCH = 2.0  # |beta_w L| below which the series basis is used
_ARG_RAY_GEO = 0.12  # argument count: geometric step of the rays in b [-]
_ARG_RAY_STEP = 0.45  # argument count: largest step of the rays in b [-]
_ARG_ARC_STEP = 0.125  # argument count: step along the outer arc in b [-]
_SEED_STEPS = 1  # Illinois steps on the undamped determinant per fast-path seed
_FAST_ITER = 25  # Newton steps per solve on the fast path before it gives up
_FAST_CONTINUATION = 4  # steps in the damping t on the fast path when Newton at t = 1 fails
_FACT = np.array([math.factorial(k) for k in range(4 * _SERIES_TERMS + 8)], dtype=float)


# ---------------------------------------------------------------------------
# Layout: nodes, segments, scaled support data
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Layout:
    beam: Beam
    xh: np.ndarray  # scaled node positions, sorted, 0 ... 1
    ell: np.ndarray  # scaled segment lengths
    K: tuple  # scaled 3x3 complex support matrices per node
    K0: tuple  # scaled undamped symmetric part per node
    C: tuple  # scaled constraint rows per node (m, 3), orthonormal
    alpha: float
    mult_off: np.ndarray  # column offset of each node's multipliers
    n_unknowns: int
    jump_row: np.ndarray  # first row of each node's jump equations
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)  # fast maps

    @property
    def n_nodes(self) -> int:
        return int(self.xh.size)

    @property
    def n_seg(self) -> int:
        return int(self.ell.size)


def _scale_q(beam: Beam) -> np.ndarray:
    return np.array([beam.L, beam.L, 1.0])


def _orth_rows(C: np.ndarray) -> np.ndarray:
    if C.shape[0] == 0:
        return np.zeros((0, 3))
    _, sv, vt = np.linalg.svd(C, full_matrices=False)
    rank = int(np.sum(sv > 1e-12 * sv.max()))
    return vt[:rank].copy()


def _layout(system: BeamSystem, extra_x: Sequence[float] = ()) -> _Layout:
    beam = system.beam
    L = beam.L
    xs = [0.0, 1.0] + [s.x / L for s in system.supports] + [float(x) / L for x in extra_x]
    xs_sorted: list[float] = []
    for x in sorted(xs):
        if x < -1e-12 or x > 1 + 1e-12:
            raise DataError(f"position {x * L} m lies outside the beam [0, {L}] m")
        x = min(max(x, 0.0), 1.0)
        if not xs_sorted or x - xs_sorted[-1] > 1e-12:
            xs_sorted.append(x)
    xh = np.array(xs_sorted)
    Sq = _scale_q(beam)
    fac = L / beam.EI
    Ks, K0s, Cs = [], [], []
    for x in xh:
        K = np.zeros((3, 3), complex)
        rows = []
        for s in system.supports:
            if abs(s.x / L - x) <= 1e-12:
                K = K + s.K
                rows.append(np.asarray(s.C))
        Kh = fac * (Sq[:, None] * K * Sq[None, :])
        Ks.append(Kh)
        K0s.append(0.5 * (Kh + Kh.T).real)
        C = np.vstack(rows) if rows else np.zeros((0, 3))
        Cs.append(_orth_rows(C * Sq[None, :]) if C.shape[0] else np.zeros((0, 3)))
    n_seg = xh.size - 1
    m = np.array([c.shape[0] for c in Cs])
    mult_off = 6 * n_seg + np.concatenate([[0], np.cumsum(m)[:-1]])
    jump_row = np.zeros(xh.size, int)
    row = 0
    for j in range(xh.size):
        if 0 < j < n_seg:
            row += 3
        jump_row[j] = row
        row += 3 + m[j]
    return _Layout(
        beam=beam,
        xh=xh,
        ell=np.diff(xh),
        K=tuple(Ks),
        K0=tuple(K0s),
        C=tuple(Cs),
        alpha=beam.A * L * L / beam.I,
        mult_off=mult_off,
        n_unknowns=int(6 * n_seg + m.sum()),
        jump_row=jump_row,
    )


#: Layouts of recently solved systems, keyed by their content (the layout holds the
#: per-system constants of the eigen-solver: fast assembly maps, static nullity, eta bound).
_LAYOUTS: collections.OrderedDict = collections.OrderedDict()
_LAYOUTS_MAX = 16
_MAPS_PER_LAYOUT = 8  # fast maps kept per layout (continuation visits many support matrices)


def _system_key(system: BeamSystem) -> tuple:
    b = system.beam
    sup = tuple(
        (float(s.x), np.asarray(s.K).dtype.str, np.asarray(s.K).tobytes(), np.asarray(s.C).shape,
         np.asarray(s.C, float).tobytes())
        for s in system.supports
    )
    return (float(b.E), float(b.rho), float(b.L), float(b.A), float(b.I)) + sup


def _layout_cached(system: BeamSystem) -> _Layout:
    """:func:`_layout` of ``system`` (no extra points), reused for a system of equal content."""
    key = _system_key(system)
    lay = _LAYOUTS.get(key)
    if lay is not None and lay.beam == system.beam:
        _LAYOUTS.move_to_end(key)
        return lay
    lay = _layout(system)
    _LAYOUTS[key] = lay
    while len(_LAYOUTS) > _LAYOUTS_MAX:
        _LAYOUTS.popitem(last=False)
    return lay


def _cache_put(lay: _Layout, key: tuple, value) -> None:
    """Store ``value`` in the layout cache, keeping at most ``_MAPS_PER_LAYOUT`` fast maps
    (and as many block maps and sparse maps)."""
    if key[0] in ("maps", "sparse", "blocks"):
        maps = [k for k in lay._cache if k[0] == key[0]]
        for k in maps[: max(0, len(maps) - _MAPS_PER_LAYOUT + 1)]:
            del lay._cache[k]
    lay._cache[key] = value


def _support_mats(lay: _Layout, t: float) -> tuple:
    if t == 1.0:
        return lay.K
    return tuple(k0 + t * (k - k0) for k, k0 in zip(lay.K, lay.K0))


# ---------------------------------------------------------------------------
# Bases: rows [uh, uh', wh, wh', wh'', wh'''] x columns [d1, d2, c1, c2, c3, c4]
# ---------------------------------------------------------------------------
def _basis_exp(sh: np.ndarray, xi: np.ndarray, ell: float, alpha: float) -> np.ndarray:
    """Exponential basis at local positions ``xi`` (m,) for ``sh`` (n,) -> (n, m, 6, 6).

    Real arithmetic when ``sh`` is a real array (real frequencies), complex otherwise.
    """
    sh = np.asarray(sh)
    real = not np.iscomplexobj(sh) or not np.any(sh.imag)
    if real:
        shr = np.asarray(sh.real, float)
        if np.any(shr < 0):
            real = False
    if real:
        b = np.power(shr, 0.25)[:, None]
        bu = np.sqrt(shr / alpha)[:, None]
        dt = float
    else:
        b = np.power(sh.astype(complex), 0.25)[:, None]
        bu = np.sqrt(sh.astype(complex) / alpha)[:, None]
        dt = complex
    xi = np.asarray(xi, float)[None, :]
    out = np.zeros(b.shape[:1] + xi.shape[1:] + (6, 6), dt)
    su, cu = np.sin(bu * xi), np.cos(bu * xi)
    out[..., 0, 0] = su
    out[..., 0, 1] = cu
    out[..., 1, 0] = bu * cu
    out[..., 1, 1] = -bu * su
    bx = b * xi
    s, c = np.sin(bx), np.cos(bx)
    e1 = np.exp(-bx)
    e2 = np.exp(bx - b * ell)
    b2 = b * b
    b3 = b2 * b
    bs, bc, b2s, b2c, b3s, b3c = b * s, b * c, b2 * s, b2 * c, b3 * s, b3 * c
    be1, b2e1, b3e1 = b * e1, b2 * e1, b3 * e1
    be2, b2e2, b3e2 = b * e2, b2 * e2, b3 * e2
    out[..., 2, 2], out[..., 3, 2], out[..., 4, 2], out[..., 5, 2] = s, bc, -b2s, -b3c
    out[..., 2, 3], out[..., 3, 3], out[..., 4, 3], out[..., 5, 3] = c, -bs, -b2c, b3s
    out[..., 2, 4], out[..., 3, 4], out[..., 4, 4], out[..., 5, 4] = e1, -be1, b2e1, -b3e1
    out[..., 2, 5], out[..., 3, 5], out[..., 4, 5], out[..., 5, 5] = e2, be2, b2e2, b3e2
    return out


def _basis_series(sh: np.ndarray, xi: np.ndarray, ell: float, alpha: float, deriv: bool = False) -> np.ndarray:
    """Entire power-series basis (polynomials at ``sh = 0``) -> (n, m, 6, 6).

    ``deriv=True``: the exact derivative of the basis with respect to ``sh``.
    """
    sh = np.asarray(sh)
    dt = complex if (np.iscomplexobj(sh) and np.any(sh.imag)) else float
    kap = sh.real.astype(float)[:, None] if dt is float else sh.astype(complex)[:, None]
    kau = -kap / alpha
    xi = np.asarray(xi, float)[None, :]
    n, m = kap.shape[0], xi.shape[1]
    phi = np.zeros((4, n, m), dt)  # phi_j, j = 0..3
    psi = np.zeros((2, n, m), dt)
    x4 = xi**4
    x2 = xi**2
    powk = np.ones((n, m), dt)
    powu = np.ones((n, m), dt)
    # terms needed: (|kappa| xi^4)^k / (4k)! and (|kappa_u| xi^2)^k / (2k)! below 1e-18
    zmax = float(np.max(np.abs(kap), initial=0.0)) * float(np.max(xi, initial=0.0)) ** 4
    zumax = float(np.max(np.abs(kau), initial=0.0)) * float(np.max(xi, initial=0.0)) ** 2
    n_terms = 2
    while n_terms < _SERIES_TERMS and (
        zmax**n_terms / _FACT[4 * n_terms] > 1e-18 or zumax**n_terms / _FACT[2 * n_terms] > 1e-18
    ):
        n_terms += 1
    dphi = np.zeros((4, n, m), dt)
    dpsi = np.zeros((2, n, m), dt)
    dpowk = np.zeros((n, m), dt)  # d/dkappa of kappa^k xi^4k
    dpowu = np.zeros((n, m), dt)  # d/dkappa_u of kappa_u^k xi^2k
    # xi^j for j = 0..3 (as (4, 1, m), broadcast over n); the sums over k are
    # accumulated term by term, vectorised over j
    xj = np.stack([xi**j for j in range(4)])
    xj2 = xj[:2]
    j4 = np.arange(4)
    j2 = np.arange(2)
    for k in range(n_terms):
        phi += powk * xj / _FACT[4 * k + j4][:, None, None]
        if deriv:
            dphi += dpowk * xj / _FACT[4 * k + j4][:, None, None]
        psi += powu * xj2 / _FACT[2 * k + j2][:, None, None]
        if deriv:
            dpsi += dpowu * xj2 / _FACT[2 * k + j2][:, None, None]
        if deriv:
            dpowk = dpowk * kap * x4 + powk * x4
            dpowu = dpowu * kau * x2 + powu * x2
        powk = powk * kap * x4
        powu = powu * kau * x2
    out = np.zeros((n, m, 6, 6), dt)
    if deriv:
        # chain rule: kappa_u = -kappa / alpha
        dpsi = dpsi * (-1.0 / alpha)
        out[..., 0, 0] = dpsi[1]
        out[..., 1, 0] = dpsi[0]
        out[..., 0, 1] = dpsi[0]
        out[..., 1, 1] = (-1.0 / alpha) * psi[1] + kau * dpsi[1]

        def dph(j: int) -> np.ndarray:
            return dphi[j] if j >= 0 else phi[j + 4] + kap * dphi[j + 4]

        for col, j in zip((2, 3, 4, 5), (1, 0, 3, 2)):
            for p in range(4):
                out[..., 2 + p, col] = dph(j - p)
        return out
    # rod: columns d1 <-> psi_1 (sin-like), d2 <-> psi_0 (cos-like)
    out[..., 0, 0] = psi[1]
    out[..., 1, 0] = psi[0]
    out[..., 0, 1] = psi[0]
    out[..., 1, 1] = kau * psi[1]
    # beam: columns c1..c4 <-> phi_1, phi_0, phi_3, phi_2 (sin, cos, ... like)

    def ph(j: int) -> np.ndarray:
        return phi[j] if j >= 0 else kap * phi[j + 4]

    for col, j in zip((2, 3, 4, 5), (1, 0, 3, 2)):
        for p in range(4):
            out[..., 2 + p, col] = ph(j - p)
    return out


def _basis(sh: np.ndarray, xi, ell: float, alpha: float, kind: str) -> np.ndarray:
    if kind == "exp":
        return _basis_exp(sh, xi, ell, alpha)
    return _basis_series(sh, xi, ell, alpha)


def _q_rows(B: np.ndarray) -> np.ndarray:
    return B[..., [0, 2, 3], :]


def _f_rows(B: np.ndarray, alpha: float) -> np.ndarray:
    out = np.empty(B.shape[:-2] + (3, B.shape[-1]), B.dtype)
    out[..., 0, :] = alpha * B[..., 1, :]
    out[..., 1, :] = -B[..., 5, :]
    out[..., 2, :] = B[..., 4, :]
    return out


def _kq(K: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """``K @ Q`` for one 3x3 ``K`` and a stack ``Q`` (n, 3, 6) (skips zero entries)."""
    if not np.iscomplexobj(Q) and not np.any(K.imag):
        K = K.real
    out = np.zeros(Q.shape, np.result_type(K.dtype, Q.dtype))
    for i in range(3):
        for j in range(3):
            if K[i, j] != 0:
                out[:, i, :] += K[i, j] * Q[:, j, :]
    return out


def _end_rows(sh: np.ndarray, ell: float, alpha: float, kind: str, deriv: bool = False) -> tuple:
    """``(Q(0), F(0), Q(l), F(l))``, each (n, 3, 6): displacement rows ``[u, w, w']``
    and section-force rows ``[alpha u', -w3, w2]`` (w2, w3: 2nd, 3rd derivative) at the ends."""
    if kind == "exp" and deriv:
        return _end_rows_exp_deriv(sh, ell, alpha)
    if kind != "exp":
        B = _basis_series(sh, np.array([0.0, ell]), ell, alpha, deriv=deriv)
        return _q_rows(B[:, 0]), _f_rows(B[:, 0], alpha), _q_rows(B[:, 1]), _f_rows(B[:, 1], alpha)
    sh = _fast_dtype(np.asarray(sh))
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / alpha)
    n = b.shape[0]
    S, C, E = np.sin(b * ell), np.cos(b * ell), np.exp(-b * ell)
    su, cu = np.sin(bu * ell), np.cos(bu * ell)
    b2 = b * b
    b3 = b2 * b
    dt = b.dtype
    Q0 = np.zeros((n, 3, 6), dt)
    F0 = np.zeros((n, 3, 6), dt)
    Q1 = np.empty((n, 3, 6), dt)
    F1 = np.empty((n, 3, 6), dt)
    # x = 0: u = [0, 1], u' = bu [1, 0]; w = [0, 1, 1, E], w' = b [1, 0, -1, E],
    # w2 = b^2 [0, -1, 1, E], w3 = b^3 [-1, 0, -1, E]
    Q0[:, 0, 1] = 1.0
    Q0[:, 1, 3] = 1.0
    Q0[:, 1, 4] = 1.0
    Q0[:, 1, 5] = E
    Q0[:, 2, 2] = b
    Q0[:, 2, 4] = -b
    Q0[:, 2, 5] = b * E
    F0[:, 0, 0] = alpha * bu
    F0[:, 1, 2] = b3
    F0[:, 1, 4] = b3
    F0[:, 1, 5] = -b3 * E
    F0[:, 2, 3] = -b2
    F0[:, 2, 4] = b2
    F0[:, 2, 5] = b2 * E
    # x = l: u = [su, cu], u' = bu [cu, -su]; w = [S, C, E, 1], w' = b [C, -S, -E, 1],
    # w2 = b^2 [-S, -C, E, 1], w3 = b^3 [-C, S, -E, 1]
    Q1[:, 0, 0], Q1[:, 0, 1], Q1[:, 0, 2:] = su, cu, 0.0
    Q1[:, 1, :2] = 0.0
    Q1[:, 1, 2], Q1[:, 1, 3], Q1[:, 1, 4], Q1[:, 1, 5] = S, C, E, 1.0
    Q1[:, 2, :2] = 0.0
    Q1[:, 2, 2], Q1[:, 2, 3], Q1[:, 2, 4], Q1[:, 2, 5] = b * C, -b * S, -b * E, b
    F1[:, 0, 0], F1[:, 0, 1], F1[:, 0, 2:] = alpha * bu * cu, -alpha * bu * su, 0.0
    F1[:, 1, :2] = 0.0
    F1[:, 1, 2], F1[:, 1, 3], F1[:, 1, 4], F1[:, 1, 5] = b3 * C, -b3 * S, b3 * E, -b3
    F1[:, 2, :2] = 0.0
    F1[:, 2, 2], F1[:, 2, 3], F1[:, 2, 4], F1[:, 2, 5] = -b2 * S, -b2 * C, b2 * E, b2
    return Q0, F0, Q1, F1


def _end_rows_exp_deriv(sh: np.ndarray, ell: float, alpha: float) -> tuple:
    """``d/d sh`` of :func:`_end_rows` (exponential basis), analytically."""
    sh = _fast_dtype(np.asarray(sh))
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / alpha)
    gb = (b / (4.0 * sh))[:, None, None]  # d b / d sh
    gu = (bu / (2.0 * sh))[:, None, None]  # d bu / d sh
    n = b.shape[0]
    L = ell
    S, C, E = np.sin(b * L), np.cos(b * L), np.exp(-b * L)
    su, cu = np.sin(bu * L), np.cos(bu * L)
    b2 = b * b
    b3 = b2 * b
    dt = b.dtype
    z = np.zeros((n, 3, 6), dt)
    # derivatives with respect to b (flexural columns 2..5) and bu (axial columns 0, 1)
    Q0b, F0b, Q1b, F1b = z.copy(), z.copy(), z.copy(), z.copy()
    Q0u, F0u, Q1u, F1u = z.copy(), z.copy(), z.copy(), z.copy()
    Q0b[:, 1, 5] = -L * E
    Q0b[:, 2, 2] = 1.0
    Q0b[:, 2, 4] = -1.0
    Q0b[:, 2, 5] = E - b * L * E
    F0u[:, 0, 0] = alpha
    F0b[:, 1, 2] = 3 * b2
    F0b[:, 1, 4] = 3 * b2
    F0b[:, 1, 5] = -(3 * b2 * E - b3 * L * E)
    F0b[:, 2, 3] = -2 * b
    F0b[:, 2, 4] = 2 * b
    F0b[:, 2, 5] = 2 * b * E - b2 * L * E
    Q1u[:, 0, 0], Q1u[:, 0, 1] = L * cu, -L * su
    Q1b[:, 1, 2], Q1b[:, 1, 3], Q1b[:, 1, 4] = L * C, -L * S, -L * E
    Q1b[:, 2, 2], Q1b[:, 2, 3] = C - b * L * S, -S - b * L * C
    Q1b[:, 2, 4], Q1b[:, 2, 5] = -E + b * L * E, 1.0
    F1u[:, 0, 0], F1u[:, 0, 1] = alpha * (cu - bu * L * su), -alpha * (su + bu * L * cu)
    F1b[:, 1, 2], F1b[:, 1, 3] = 3 * b2 * C - b3 * L * S, -3 * b2 * S - b3 * L * C
    F1b[:, 1, 4], F1b[:, 1, 5] = 3 * b2 * E - b3 * L * E, -3 * b2
    F1b[:, 2, 2], F1b[:, 2, 3] = -2 * b * S - b2 * L * C, -2 * b * C + b2 * L * S
    F1b[:, 2, 4], F1b[:, 2, 5] = 2 * b * E - b2 * L * E, 2 * b
    return (Q0b * gb + Q0u * gu, F0b * gb + F0u * gu, Q1b * gb + Q1u * gu, F1b * gb + F1u * gu)


# ---------------------------------------------------------------------------
# Global frequency matrix
# ---------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------
# Fast exponential-basis assembly for the root finder: Theta and d Theta / d sh
# as constant linear maps of a few features per segment
# ---------------------------------------------------------------------------
# Every entry of the exponential-basis end rows is c b^p g or c h with
# g in {1, S, C, E} (S, C = sin, cos(b l), E = exp(-b l)) and h in
# {su, cu, bu su, bu cu, bu} (su, cu = sin, cos(bu l)); Theta is linear in the
# end rows, so Theta = T0 + F W0 and d Theta / d b, d Theta / d bu are F Wb, F Wu
# with the features F = [b^p g (16), h (5)] of each segment.
_NF = 21  # features per segment


def _ff(p: int, g: int) -> int:
    return 4 * p + g


_AX_SU, _AX_CU, _AX_BUSU, _AX_BUCU, _AX_BU = 16, 17, 18, 19, 20
# (block, row, column, coefficient ("a": alpha), feature) of the end rows (Q0, F0, Q1, F1)
_END_TERMS = (
    (0, 0, 1, 1, _ff(0, 0)), (0, 1, 3, 1, _ff(0, 0)), (0, 1, 4, 1, _ff(0, 0)), (0, 1, 5, 1, _ff(0, 3)),
    (0, 2, 2, 1, _ff(1, 0)), (0, 2, 4, -1, _ff(1, 0)), (0, 2, 5, 1, _ff(1, 3)),
    (1, 0, 0, "a", _AX_BU), (1, 1, 2, 1, _ff(3, 0)), (1, 1, 4, 1, _ff(3, 0)), (1, 1, 5, -1, _ff(3, 3)),
    (1, 2, 3, -1, _ff(2, 0)), (1, 2, 4, 1, _ff(2, 0)), (1, 2, 5, 1, _ff(2, 3)),
    (2, 0, 0, 1, _AX_SU), (2, 0, 1, 1, _AX_CU), (2, 1, 2, 1, _ff(0, 1)), (2, 1, 3, 1, _ff(0, 2)),
    (2, 1, 4, 1, _ff(0, 3)), (2, 1, 5, 1, _ff(0, 0)), (2, 2, 2, 1, _ff(1, 2)), (2, 2, 3, -1, _ff(1, 1)),
    (2, 2, 4, -1, _ff(1, 3)), (2, 2, 5, 1, _ff(1, 0)),
    (3, 0, 0, "a", _AX_BUCU), (3, 0, 1, "-a", _AX_BUSU), (3, 1, 2, 1, _ff(3, 2)), (3, 1, 3, -1, _ff(3, 1)),
    (3, 1, 4, 1, _ff(3, 3)), (3, 1, 5, -1, _ff(3, 0)), (3, 2, 2, -1, _ff(2, 1)), (3, 2, 3, -1, _ff(2, 2)),
    (3, 2, 4, 1, _ff(2, 3)), (3, 2, 5, 1, _ff(2, 0)),
)


def _feature_derivatives(f: int, ell: float) -> tuple[list, list]:
    """``d/db`` and ``d/dbu`` of feature ``f`` as lists of (coefficient, feature)."""
    if f < 16:
        p, g = divmod(f, 4)
        db = [(float(p), _ff(p - 1, g))] if p > 0 else []
        if g == 1:  # S' = l C
            db.append((ell, _ff(p, 2)))
        elif g == 2:  # C' = -l S
            db.append((-ell, _ff(p, 1)))
        elif g == 3:  # E' = -l E
            db.append((-ell, _ff(p, 3)))
        return db, []
    du = {
        _AX_SU: [(ell, _AX_CU)],
        _AX_CU: [(-ell, _AX_SU)],
        _AX_BUSU: [(1.0, _AX_SU), (ell, _AX_BUCU)],
        _AX_BUCU: [(1.0, _AX_CU), (-ell, _AX_BUSU)],
        _AX_BU: [(1.0, _ff(0, 0))],
    }[f]
    return [], du


@functools.lru_cache(maxsize=256)
def _feature_maps(ell: float, alpha: float) -> np.ndarray:
    """(3, 21, 72): features -> flattened end rows (4, 3, 6), for the value, d/db and d/dbu.

    Affine in ``ell`` (a derivative of ``sin(b l)`` brings down ``l``), so it is
    ``A + ell B`` with ``A``, ``B`` built once per ``alpha``."""
    A, B = _feature_map_parts(alpha)
    G = A + ell * B
    G.flags.writeable = False
    return G


@functools.lru_cache(maxsize=64)
def _feature_map_parts(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    A, B = _feature_maps_direct(0.0, alpha), _feature_maps_direct(1.0, alpha)
    return A, B - A


def _feature_maps_direct(ell: float, alpha: float) -> np.ndarray:
    """:func:`_feature_maps` term by term (the reference)."""
    G = np.zeros((3, _NF, 72))
    for blk, i, j, c, f in _END_TERMS:
        c = {"a": alpha, "-a": -alpha}.get(c, c) if isinstance(c, str) else float(c)
        e = 18 * blk + 6 * i + j
        G[0, f, e] += c
        db, du = _feature_derivatives(f, ell)
        for cc, ff in db:
            G[1, ff, e] += c * cc
        for cc, ff in du:
            G[2, ff, e] += c * cc
    return G


def _qp_from(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Maps (nf, 72) to end rows -> maps to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]`` (nf, 36)."""
    G = G.reshape(G.shape[0], 4, 3, 6)
    GQ = np.concatenate([G[:, 0], G[:, 2]], axis=1).reshape(G.shape[0], 36)
    GP = np.concatenate([-G[:, 1], G[:, 3]], axis=1).reshape(G.shape[0], 36)
    return GQ, GP


@functools.lru_cache(maxsize=256)
def _qp_maps(ell: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(21, 36) maps of the exponential features to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]``."""
    return _qp_from(_feature_maps(ell, alpha)[0])


@functools.lru_cache(maxsize=256)
def _series_qp_maps(alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(12, 36) maps of the series features to ``[Q(0); Q(l)]`` and ``[-F(0); F(l)]``."""
    return _qp_from(_series_maps(alpha))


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


def _features(lay: _Layout, sh: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Features (n, 21 n_seg) and ``d b / d sh``, ``d bu / d sh`` (n,) (exponential basis)."""
    n, ns = sh.size, lay.n_seg
    b = np.power(sh, 0.25)
    bu = np.sqrt(sh / lay.alpha)
    F = np.empty((n, ns, _NF), b.dtype)
    P = np.empty((n, 1, 4, 1), b.dtype)  # b^p
    P[:, 0, 0, 0] = 1.0
    P[:, 0, 1, 0] = b
    np.multiply(b, b, out=P[:, 0, 2, 0])
    np.multiply(P[:, 0, 2, 0], b, out=P[:, 0, 3, 0])
    g = np.empty((n, ns, 1, 4), b.dtype)  # 1, S, C, E
    bl = np.multiply.outer(b, lay.ell)
    g[..., 0, 0] = 1.0
    np.sin(bl, out=g[..., 0, 1])
    np.cos(bl, out=g[..., 0, 2])
    np.exp(-bl, out=g[..., 0, 3])
    np.multiply(P, g, out=F[..., :16].reshape(n, ns, 4, 4))
    ul = np.multiply.outer(bu, lay.ell)
    np.sin(ul, out=F[..., _AX_SU])
    np.cos(ul, out=F[..., _AX_CU])
    np.multiply(F[..., _AX_SU : _AX_CU + 1], bu[:, None, None], out=F[..., _AX_BUSU : _AX_BUCU + 1])
    F[..., _AX_BU] = bu[:, None]
    return F.reshape(n, ns * _NF), b / (4.0 * sh), bu / (2.0 * sh)


# Series basis (|sh| small, also sh = 0): every end-row entry is c phi_j(l), c kap phi_j(l),
# c psi_j(l), c kau psi_1(l) or a constant (at xi = 0), so Theta = T0 + Fs Ws likewise, with
# the features Fs = [phi_0..3, kap phi_0..3, psi_0, psi_1, kau psi_1, 1] at xi = l of each
# segment (kap = sh, kau = -sh / alpha) and phi_j, psi_j polynomials in kap, kau.
_NFS = 12  # series features per segment
_S_PHI, _S_KPHI, _S_PSI0, _S_PSI1, _S_KPSI1, _S_ONE = 0, 4, 8, 9, 10, 11


def _series_entry(row: int, col: int, at_end: bool) -> tuple[float, int] | None:
    """Basis entry (row of [u, u', w, w', w'', w'''], column) as (coefficient, feature) or None (zero)."""
    if col < 2:
        if row >= 2:
            return None
        # rod: columns d1 <-> psi_1, d2 <-> psi_0; rows u, u'
        f = {(0, 0): _S_PSI1, (1, 0): _S_PSI0, (0, 1): _S_PSI0, (1, 1): _S_KPSI1}[(row, col)]
    else:
        if row < 2:
            return None
        j = {2: 1, 3: 0, 4: 3, 5: 2}[col] - (row - 2)
        f = _S_PHI + j if j >= 0 else _S_KPHI + j + 4
    if at_end:
        return 1.0, f
    # xi = 0: phi_j(0) = delta_j0, psi_j(0) = delta_j0, kap phi_j(0) = kau psi_1(0) = 0
    return (1.0, _S_ONE) if f in (_S_PHI, _S_PSI0) else None


@functools.lru_cache(maxsize=256)
def _series_maps(alpha: float) -> np.ndarray:
    """(12, 72): series features -> flattened end rows (Q0, F0, Q1, F1) of a segment."""
    G = np.zeros((_NFS, 72))
    frows = ((1, alpha), (5, -1.0), (4, 1.0))  # F rows: [alpha u', -w''', w'']
    for blk in range(4):
        at_end = blk >= 2
        for i in range(3):
            for j in range(6):
                row, c = ((0, 1.0), (2, 1.0), (3, 1.0))[i] if blk % 2 == 0 else frows[i]
                ent = _series_entry(row, j, at_end)
                if ent is not None:
                    G[ent[1], 18 * blk + 6 * i + j] += c * ent[0]
    return G


@functools.lru_cache(maxsize=256)
def _series_coeffs(ells: tuple, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Power-series coefficients of phi_j(l) (22, 4 n_seg) and psi_j(l) (22, 2 n_seg)."""
    k = np.arange(_SERIES_TERMS)[:, None]
    cp = np.concatenate([ell ** (4 * k + j) / _FACT[4 * k + j] for ell in ells for j in range(4)], axis=1)
    cq = np.concatenate([ell ** (2 * k + j) / _FACT[2 * k + j] for ell in ells for j in range(2)], axis=1)
    return cp, cq


def _series_features(lay: _Layout, sh: np.ndarray, deriv: bool = False):
    """Series features (n, 12 n_seg) (see :data:`_NFS`); with ``deriv`` also ``d/d sh`` of them."""
    n, ns = sh.size, lay.n_seg
    kap = sh
    kau = -sh / lay.alpha
    cp, cq = _series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
    if _USE_KERNELS and n:
        F, dF = _kern().series_features(sh, cp.astype(sh.dtype, copy=False), cq.astype(sh.dtype, copy=False), lay.alpha, deriv)
        return (F, dF) if deriv else F
    pk = np.empty((n, _SERIES_TERMS), sh.dtype)
    pk[:, 0] = 1.0
    pk[:, 1:] = kap[:, None]
    np.cumprod(pk, axis=1, out=pk)
    pu = np.empty((n, _SERIES_TERMS), sh.dtype)
    pu[:, 0] = 1.0
    pu[:, 1:] = kau[:, None]
    np.cumprod(pu, axis=1, out=pu)
    if pk.dtype != cp.dtype:
        cp, cq = cp.astype(pk.dtype), cq.astype(pk.dtype)
    phi = (pk @ cp).reshape(n, ns, 4)
    psi = (pu @ cq).reshape(n, ns, 2)
    F = np.empty((n, ns, _NFS), sh.dtype)
    F[..., _S_PHI : _S_PHI + 4] = phi
    np.multiply(phi, kap[:, None, None], out=F[..., _S_KPHI : _S_KPHI + 4])
    F[..., _S_PSI0 : _S_PSI1 + 1] = psi
    np.multiply(psi[..., 1], kau[:, None], out=F[..., _S_KPSI1])
    F[..., _S_ONE] = 1.0
    if not deriv:
        return F.reshape(n, ns * _NFS)
    # d/d kap of sum_k c_k kap^k = sum_k k c_k kap^(k-1); d kau / d sh = -1 / alpha
    k = np.arange(1, _SERIES_TERMS)
    dphi = ((pk[:, :-1] * k) @ cp[1:]).reshape(n, ns, 4)
    dpsi = ((pu[:, :-1] * k) @ cq[1:]).reshape(n, ns, 2) * (-1.0 / lay.alpha)
    dF = np.zeros((n, ns, _NFS), sh.dtype)
    dF[..., _S_PHI : _S_PHI + 4] = dphi
    dF[..., _S_KPHI : _S_KPHI + 4] = phi + dphi * kap[:, None, None]
    dF[..., _S_PSI0 : _S_PSI1 + 1] = dpsi
    dF[..., _S_KPSI1] = psi[..., 1] * (-1.0 / lay.alpha) + kau[:, None] * dpsi[..., 1]
    return F.reshape(n, ns * _NFS), dF.reshape(n, ns * _NFS)


def _fast_dtype(sh: np.ndarray) -> np.ndarray:
    sh = np.asarray(sh)
    if np.iscomplexobj(sh) and np.any(sh.imag) or np.any(sh.real < 0):
        return sh.astype(complex)
    return np.asarray(sh.real, float)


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


def _kind_for(sh: np.ndarray) -> np.ndarray:
    return np.abs(sh) <= _B_SWITCH**4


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
    if _USE_KERNELS and not ser.any() and sh.size:
        k = _kern()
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


# Compiled kernels (ematk.beam._kernels, numba) for the batched determinant and Newton
# evaluations of the fast path; the numpy functions above are their reference
# (``_USE_KERNELS = False`` runs the solver on those alone, as the tests do).
_USE_KERNELS = True


@functools.cache
def _kern():
    from . import _kernels

    return _kernels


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
    if not _USE_KERNELS:
        D = (_assemble_series_fast if series else _assemble_exp_fast)(lay, sh, Ks)
        if equilibrate:
            D = D * _equilibrate(D)
        return np.linalg.slogdet(D)
    k = _kern()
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
    if not _USE_KERNELS:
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
    k = _kern()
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


def _sh_from_lambda2(beam: Beam, lam2) -> np.ndarray:
    return np.asarray(lam2) * beam.mu * beam.L**4 / beam.EI


def _lambda2_from_sh(beam: Beam, sh) -> np.ndarray:
    return np.asarray(sh) * beam.EI / (beam.mu * beam.L**4)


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


# ---------------------------------------------------------------------------
# Wittrick-Williams count on the undamped symmetric problem
# ---------------------------------------------------------------------------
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


@functools.lru_cache(maxsize=256)
def _static_end_rows(ell: float, alpha: float) -> tuple:
    """:func:`_end_rows` (series basis) at ``sh = 0`` (read-only, cached)."""
    out = tuple(np.array(a) for a in _end_rows(np.zeros(1), ell, alpha, "series"))
    for a in out:
        a.flags.writeable = False
    return out


def _nodal_stiffness(lay: _Layout, sh: np.ndarray, Ks: tuple) -> np.ndarray:
    """Reduced (constraints eliminated) real symmetric nodal dynamic stiffness (n, nr, nr)."""
    sh = np.asarray(sh, float)
    n = sh.size
    nn = lay.n_nodes
    ser = _kind_for(sh)
    if _USE_KERNELS and n:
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
    k = _kern()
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
    k = _kern()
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
    if _USE_KERNELS and sh.size and np.all(sh > 0) and _nodal_maps(lay)[4].shape[1] <= _JACOBI_MAX:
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


# ---------------------------------------------------------------------------
# Root finding
# ---------------------------------------------------------------------------
def _real_det(lay: _Layout, sh: np.ndarray, Ks: tuple, kind: str, ref: np.ndarray | None = None):
    """``det Theta`` (real, undamped) divided by ``exp(ref)``; returns (value, log|det|)."""
    D = _assemble(lay, np.asarray(sh, float), Ks, kind).real
    sign, logdet = np.linalg.slogdet(D)
    if ref is None:
        ref = logdet
    return sign * np.exp(np.clip(logdet - ref, -700, 700)), logdet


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
    if _USE_KERNELS and sh.size:
        cp, cq = _series_coeffs(tuple(float(e) for e in lay.ell), lay.alpha)
        T0, m0, m1, ms = _sparse_maps(lay, Ks, complex)
        return _kern().newton_aberth(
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
    if _USE_KERNELS:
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
        disk, sect, _n = _kern().argument_count(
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


# ---------------------------------------------------------------------------
# Modes
# ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class BeamModes:
    """Complex modes of a supported beam from the exact model.

    Attributes
    ----------
    system : BeamSystem
        The solved system.
    lambda2 : ndarray, complex, shape (n,)
        ``lambda_r^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2]; rigid-body zeros first.
    f_hz : ndarray, shape (n,)
        ``omega_r / 2 pi`` [Hz] (0 for rigid-body zeros).
    eta : ndarray, shape (n,)
        Modal loss factor ``Im / Re`` of ``lambda_r^2`` [-] (0 for zeros).
    n_rigid : int
        Number of rigid-body zeros (multiplicity of ``lambda = 0``).
    complete : bool
        Whether the independent counts agree with the roots found.
    counts : dict
        ``{"found", "wittrick_williams", "argument", "n_rigid", "f_count_hz", ...}``.
    """

    system: BeamSystem
    lambda2: np.ndarray
    n_rigid: int
    complete: bool
    counts: dict
    _lay: _Layout = field(repr=False)
    _coef: np.ndarray = field(repr=False)  # (n, N) scaled coefficients (normalised)
    _sh: np.ndarray = field(repr=False)
    _coef_left: np.ndarray | None = field(default=None, repr=False)  # adjoint (non-self-adjoint only)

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
        """Modal loss factor ``eta_r = Im(lambda_r^2) / Re(lambda_r^2)`` [-] (0 for zeros)."""
        re = self.lambda2.real
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.where(np.abs(self.lambda2) > 0, self.lambda2.imag / re, 0.0)
        return e

    @property
    def n_modes(self) -> int:
        """Number of modes held [-]."""
        return int(self.lambda2.size)

    def __len__(self) -> int:
        return self.n_modes

    def _rows(self, x, side: str = "right") -> np.ndarray:
        """All six scaled quantities at x (SI positions) -> (n_modes, n_x, 6)."""
        if side == "right":
            coef = self._coef
        elif side == "left":
            coef = self._coef if self._coef_left is None else self._coef_left
        else:
            raise DataError(f"side must be 'right' or 'left', got {side!r}")
        return _eval_rows(self._lay, self._sh, coef, np.atleast_1d(np.asarray(x, float)))

    @property
    def self_adjoint(self) -> bool:
        """Whether left and right eigenfunctions coincide (symmetric supports)."""
        return self._coef_left is None

    def shapes(self, x, side: str = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eigenfunctions at positions ``x``.

        Parameters
        ----------
        x : float or array_like
            Positions along the beam [m].
        side : {"right", "left"}
            ``"left"``: the adjoint eigenfunctions (supports ``K^T``), scaled so
            that ``int mu Psi~_r^T Psi_s dx = delta_rs``; identical to the right
            ones for a self-adjoint system.

        Returns
        -------
        U, W, slope : ndarray, complex, shape (n_modes, n_x)
            ``U_r(x)`` [m], ``W_r(x)`` [m] and ``dW_r/dx`` [rad], scaled so that
            ``int mu (W_r^2 + U_r^2) dx = 1`` (plain transpose, Eq. 23), i.e. in
            units of m per sqrt(kg)... times sqrt(kg): ``U, W`` [kg^-1/2].
        """
        R = self._rows(x, side)
        L = self.system.beam.L
        return L * R[..., 0], L * R[..., 2], R[..., 3]

    def derivatives(self, x, side: str = "right") -> dict:
        """``U, U', W, W', W'', W'''`` at ``x`` [m] as a dict of (n_modes, n_x) arrays (SI)."""
        R = self._rows(x, side)
        L = self.system.beam.L
        return {
            "U": L * R[..., 0],
            "dU": R[..., 1],
            "W": L * R[..., 2],
            "dW": R[..., 3],
            "d2W": R[..., 4] / L,
            "d3W": R[..., 5] / L**2,
        }

    def paper_coefficients(self) -> np.ndarray:
        """Coefficients ``a_1r .. a_6r`` of Eqs. 8-9 (one-segment systems only).

        ``U = a1 sin(beta_u x) + a2 cos(beta_u x)``,
        ``W = a3 sin(beta_w x) + a4 cos(beta_w x) + a5 sinh(beta_w x) + a6 cosh(beta_w x)``
        with ``x`` [m] and the normalised eigenfunctions [m]-scaled as in
        :meth:`shapes`.  Rigid-body zeros get NaN (the basis degenerates).

        Returns
        -------
        ndarray, complex, shape (n_modes, 6)
        """
        if self._lay.n_seg != 1:
            raise ModelError("paper coefficients exist only for supports at the two ends (one segment)")
        L = self.system.beam.L
        out = np.full((self.n_modes, 6), np.nan + 0j)
        # evaluate in SI from the scaled basis: x = L xi, U = L uh
        for r in range(self.n_modes):
            if self._sh[r] == 0:
                continue
            c = self._coef[r, :6] * L
            if _kind_for(np.array([self._sh[r]]))[0]:
                # re-express the series solution in the exp basis by sampling
                xs = np.linspace(0, 1, 9)
                Bs = _basis(np.array([self._sh[r]]), xs, 1.0, self._lay.alpha, "series")[0]
                Be = _basis(np.array([self._sh[r]]), xs, 1.0, self._lay.alpha, "exp")[0]
                vals = Bs[:, [0, 2], :] @ self._coef[r, :6]
                A = np.concatenate([Be[:, 0, :], Be[:, 2, :]])
                c = np.linalg.lstsq(A, np.concatenate([vals[:, 0], vals[:, 1]]), rcond=None)[0] * L
            b = np.power(complex(self._sh[r]), 0.25)
            e = np.exp(-b)
            # c3 exp(-b xi) + c4 exp(-b (1 - xi)) = a5 sinh + a6 cosh with
            # exp(-b xi) = cosh - sinh, exp(-b(1 - xi)) = e (cosh + sinh)
            out[r] = [c[0], c[1], c[2], c[3], -c[4] + c[5] * e, c[4] + c[5] * e]
        return out

    def to_dict(self) -> dict:
        """Eigenvalues, counts and the system as a plain dict.

        Eigenfunctions are not stored: :meth:`from_dict` recomputes them from the
        eigenvalues (null vectors of the frequency matrix, same normalisation).
        """
        counts = {k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in self.counts.items()}
        return {
            "lambda2": np.array(self.lambda2),
            "f_hz": self.f_hz,
            "eta": self.eta,
            "n_rigid": int(self.n_rigid),
            "complete": bool(self.complete),
            "counts": counts,
            "system": self.system.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> BeamModes:
        """Inverse of :meth:`to_dict` (eigenfunctions recomputed)."""
        system = BeamSystem.from_dict(d["system"])
        lam2 = np.asarray(d["lambda2"], complex)
        return _modes_at(system, lam2, int(d["n_rigid"]), bool(d["complete"]), dict(d["counts"]))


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

    The integral is exact (closed form, :func:`ematk.beam._kernels.norm_uw`) for
    exponential-basis modes on the kernel path, by Gauss-Legendre quadrature
    otherwise (the two agree to 1e-12, ``tests/beam/test_exact_perf_regression.py``).
    """
    beam = lay.beam
    if _USE_KERNELS and sh.size and not np.any(_kind_for(sh) | (sh == 0)):
        k = _kern()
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
    if _USE_KERNELS:
        return _kern().eval_uw(b, bu, ab, seg, xi, ell)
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


def exact_modes(system: BeamSystem, n: int | None = None, f_max: float | None = None) -> BeamModes:
    """All complex modes of the exact model below ``f_max`` or the first ``n``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports (any positions; symmetric or not).
    n : int, optional
        Number of modes wanted, rigid-body zeros included (paper counting).
    f_max : float, optional
        Upper frequency [Hz]: every mode with ``omega_r / 2 pi <= f_max``.
        Default (neither given): ``n = 10``.

    Returns
    -------
    BeamModes
        Sorted by ``omega_r`` (zeros first), with the completeness counts.
    """
    if n is None and f_max is None:
        n = 10
    if n is not None and (int(n) != n or n < 1):
        raise ModelError(f"n must be a positive integer, got {n!r}")
    if f_max is not None and not (np.isfinite(f_max) and f_max > 0):
        raise ModelError(f"f_max must be a positive frequency [Hz], got {f_max!r}")
    beam = system.beam
    lay = _layout_cached(system)
    eta_b = _eta_bound(lay)
    sym = system.is_self_adjoint
    sh_fmax = None if f_max is None else float(_sh_from_lambda2(beam, (2 * np.pi * f_max) ** 2))
    sh_req = None if sh_fmax is None else sh_fmax * np.sqrt(1.0 + min(eta_b, 10.0) ** 2) * 1.05 + 1.0
    n_req = None if n is None else int(n)
    same = all(np.array_equal(k, k0) for k, k0 in zip(lay.K, lay.K0))
    for careful in (False, True):
        br: list = []
        if not careful:
            # fast path: sign-change (or count-bisected) seeds, then Newton on the full problem at once
            seeded = _seed_roots(lay, n_req, sh_req, br)
            if seeded is None:
                br = []
                roots0, _ww_info, n0 = _undamped_roots(lay, n_req, sh_req, polish=False, brackets=br)
            else:
                roots0, n0 = seeded
            roots, conv, n_steps_used = _fast_roots(lay, roots0, br, same)
            if roots is None:
                continue
        else:
            # careful path: polished undamped roots, continuation in the damping
            roots0, _ww_info, n0 = _undamped_roots(lay, n_req, sh_req, brackets=br)
            roots, conv, n_steps_used = _continue(lay, roots0, same)
        res = _count_region(lay, roots, conv, roots0, br, n0, n, f_max, sh_fmax, eta_b, sym)
        if res["complete"] or careful:
            break
    roots, conv = res["roots"], res["conv"]
    complete, s_hi = res["complete"], res["s_hi"]
    disk, sect, arg_total = res["disk"], res["sect"], res["disk"] + res["sect"]
    found, ww_at, n_undamped_below = res["found"], res["ww_at"], res["n_undamped_below"]
    ang_lo, ang_hi = res["wedge"]

    # --- selection
    idx = np.arange(roots.size)
    if f_max is not None:
        idx = idx[roots.real <= sh_fmax]
        if n is not None:
            idx = idx[: max(int(n) - n0, 0)]
    else:
        idx = idx[: max(int(n) - n0, 0)]
    sel = roots[idx]
    n_rig = n0 if n is None else min(n0, int(n))

    # --- eigenfunctions (right; and left = adjoint system K^T if not self-adjoint)
    sh_arr = np.concatenate([np.zeros(n_rig, complex), sel.astype(complex)])
    resid = np.zeros(sh_arr.size)
    coef = _eigenvectors(lay, sh_arr, lay.K, n0, residual=resid)
    max_resid = float(resid.max(initial=0.0))
    # roots counted by the argument principle but not returned (above f_max, or beyond
    # the n-th): the same residual test, so that a root found twice there cannot stand
    # in for one missing below (found == argument count would still hold)
    # (checked together with the returned ones: a copy of a returned root is caught too)
    extra = np.abs(roots) < s_hi
    extra[idx] = False
    if extra.any():
        extra[idx] = True
        both = np.flatnonzero(extra)
        r_all = np.zeros(both.size)
        _eigenvectors(lay, np.sort_complex(roots[both].astype(complex)), lay.K, 0, normalise=False, residual=r_all)
        max_resid = max(max_resid, float(r_all.max()))
    complete = complete and max_resid < 1e-9
    coef_left = None
    if not sym:
        lay_adj = dataclasses.replace(lay, K=tuple(k.T for k in lay.K))
        raw = _eigenvectors(lay_adj, sh_arr, lay_adj.K, n0, normalise=False)
        coef_left = _biorthonormalise(lay, sh_arr, raw, coef)
    counts = {
        "found": found,
        "argument": float(arg_total),
        "argument_disk": float(disk),
        "argument_sector": float(sect),
        "wittrick_williams": ww_at,
        "undamped_found": n_undamped_below,
        "n_rigid": n0,
        "f_count_hz": float(np.sqrt(_lambda2_from_sh(beam, s_hi)) / (2 * np.pi)),
        "newton_converged": bool(conv.all()),
        "max_residual": max_resid,
        "continuation_steps": n_steps_used,
        "path": "careful" if careful else "fast",
        "self_adjoint": bool(sym),
        "wedge_rad": [float(ang_lo), float(ang_hi)],
    }
    if not complete:
        warnings.warn(
            "exact_modes: completeness NOT verified "
            f"(argument count {arg_total:.3f}, roots found {found}, Wittrick-Williams {ww_at}, "
            f"Newton converged {bool(conv.all())}, max residual {max_resid:.1e}); "
            "roots may be missing or duplicated: check modes.counts",
            ModelWarning,
            stacklevel=2,
        )
    return BeamModes(
        system=system,
        lambda2=_lambda2_from_sh(beam, sh_arr),
        n_rigid=n_rig,
        complete=complete,
        counts=counts,
        _lay=lay,
        _coef=coef,
        _sh=sh_arr,
        _coef_left=coef_left,
    )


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


def _modes_at(system: BeamSystem, lambda2: np.ndarray, n_rigid: int, complete: bool, counts: dict) -> BeamModes:
    """BeamModes with eigenfunctions computed at given (converged) eigenvalues."""
    lay = _layout(system)
    sh = _sh_from_lambda2(system.beam, np.asarray(lambda2, complex))
    sh[:n_rigid] = 0.0
    n0 = n_rigid if n_rigid else 0
    coef = _eigenvectors(lay, sh, lay.K, n0)
    left = None
    if not system.is_self_adjoint:
        lay_adj = dataclasses.replace(lay, K=tuple(k.T for k in lay.K))
        left = _biorthonormalise(lay, sh, _eigenvectors(lay_adj, sh, lay_adj.K, n0, normalise=False), coef)
    return BeamModes(system, _lambda2_from_sh(system.beam, sh), n_rigid, complete, counts, lay, coef, sh, left)


def refine_modes(system: BeamSystem, lambda2_guess) -> BeamModes:
    """Newton-refine eigenvalue guesses (e.g. from a neighbouring sweep point).

    A warm start for parameter sweeps: no counting is done, so the result has
    ``complete=False``; zeros in ``lambda2_guess`` are kept as rigid-body zeros.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    lambda2_guess : array_like, complex
        Starting values of ``lambda^2`` [rad^2/s^2], sorted rigid zeros first.

    Returns
    -------
    BeamModes
        With ``counts["newton_converged"]`` telling whether every root converged.
    """
    lay = _layout(system)
    lam = np.asarray(lambda2_guess, complex)
    n_rigid = int(np.sum(lam == 0))
    sh0 = _sh_from_lambda2(system.beam, lam[n_rigid:])
    sh, conv = _newton(lay, sh0, lay.K)
    lam_all = np.concatenate([np.zeros(n_rigid, complex), _lambda2_from_sh(system.beam, sh)])
    counts = {"newton_converged": bool(conv.all()), "min_separation": _min_separation(sh)}
    return _modes_at(system, lam_all, n_rigid, False, counts)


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


# ---------------------------------------------------------------------------
# Harmonic response
# ---------------------------------------------------------------------------
_DIR_LABEL = {"w": ("Z", 1), "u": ("X", 1), "slope": ("RY", -1)}


def _check_dir(d: str, what: str) -> int:
    if d not in DIRECTIONS:
        raise DataError(f"{what} must be one of {tuple(DIRECTIONS)}, got {d!r}")
    return DIRECTIONS[d]


def _as_positions(x, what: str, L: float) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(x, float))
    if arr.ndim != 1 or arr.size == 0:
        raise DataError(f"{what} must be a position or a 1-D sequence of positions [m]")
    if np.any(~np.isfinite(arr)) or np.any(arr < -1e-12 * L) or np.any(arr > L * (1 + 1e-12)):
        raise DataError(f"{what} must lie on the beam [0, {L}] m, got {arr.tolist()}")
    return np.clip(arr, 0.0, L)


_KIND_POW = {"receptance": 0, "mobility": 1, "accelerance": 2}


def _check_kind(kind: str) -> str:
    if kind not in _KIND_POW:
        raise DataError(f"kind must be one of {tuple(_KIND_POW)}, got {kind!r}")
    return kind


def _harmonic_inputs(
    L: float, x_force, x_response, force_dir: str, response_dir: str, kind: str
) -> tuple[str, int, int, np.ndarray, np.ndarray]:
    """Check the common arguments of the harmonic-response functions.

    Parameters
    ----------
    L : float
        Beam length [m].
    x_force, x_response : float or sequence of float
        Force and response positions [m].
    force_dir, response_dir : {"w", "u", "slope"}
        Force and response directions.
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.

    Returns
    -------
    kind : str
        The checked ``kind``.
    idf, idr : int
        Direction indices of the force and the response.
    xf, xr : ndarray
        Force and response positions [m], clipped to ``[0, L]``.

    Raises
    ------
    DataError
        On an unknown kind or direction or a position off the beam (checked
        in that order: kind, force_dir, response_dir, x_force, x_response).
    """
    kind = _check_kind(kind)
    idf = _check_dir(force_dir, "force_dir")
    idr = _check_dir(response_dir, "response_dir")
    xf = _as_positions(x_force, "x_force", L)
    xr = _as_positions(x_response, "x_response", L)
    return kind, idf, idr, xf, xr


def _apply_kind(H: np.ndarray, omega: np.ndarray, kind: str) -> np.ndarray:
    p = _KIND_POW[kind]
    if p == 0:
        return H
    return H * ((1j * omega) ** p)[:, None, None]


def exact_frf_array(
    system: BeamSystem,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
) -> np.ndarray:
    """Exact steady-state FRF matrix (no modal truncation), vectorised over frequency.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    f : array_like, shape (n_f,)
        Frequencies [Hz] (>= 0).
    x_force : float or sequence of float
        Force positions [m] (one input each).
    x_response : float or sequence of float
        Response positions [m] (one output each).
    force_dir : {"w", "u", "slope"}
        Transverse force [N], axial force [N] or moment [N m].
    response_dir : {"w", "u", "slope"}
        Transverse [m], axial [m] displacement or slope [rad].
    kind : {"receptance", "mobility", "accelerance"}
        Response per force as displacement, velocity or acceleration.
    exp_window_tau : float, optional
        Time constant ``tau`` [s] of an exponential window ``exp(-t / tau)``
        applied to the impulse response (hammer testing).  The result is then
        the transform of ``h(t) exp(-t / tau)``, i.e. the FRF evaluated
        exactly at the complex angular frequency ``omega_c = omega - i / tau``
        (time dependence ``e^{+i omega t}``), including the kind conversion:
        ``A_w = -omega_c^2 H(omega_c)``, ``V_w = i omega_c H(omega_c)``.
        Record truncation and a force window are not modelled.  Default
        ``None``: the plain FRF at real ``omega``.

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
        SI units of ``kind`` (e.g. [m/s^2/N]).  At ``f = 0`` a system with
        rigid-body modes has infinite receptance and mobility (NaN returned);
        its accelerance is the rigid-body limit.  With ``exp_window_tau``
        every line (also ``f = 0``) is finite.

    Notes
    -----
    ``H`` is the analytic continuation of the positive-frequency FRF (the
    hysteretic loss factor keeps its sign).  A hysteretic support is not
    causal (a real impulse response needs ``k (1 + i gamma sign(omega))``),
    so windowing ``irfft(H)`` in the time domain differs from this by the
    small negative-time part of ``h``: measured 1.4 % (gamma = 0.1), 0.33 %
    (0.03), 0.12 % (0.01) on an inset-support beam
    (``tests/beam/test_window_exact.py``).
    """
    beam = system.beam
    L = beam.L
    f = np.atleast_1d(np.asarray(f, float))
    if f.ndim != 1 or np.any(~np.isfinite(f)) or np.any(f < 0):
        raise DataError("f must be a 1-D array of finite frequencies >= 0 [Hz]")
    kind, idf, idr, xf, xr = _harmonic_inputs(L, x_force, x_response, force_dir, response_dir, kind)
    lay = _layout(system, extra_x=xf)
    if exp_window_tau is not None:
        return _windowed_lines(lay, beam, f, _window_omega(f, exp_window_tau), xf, xr, idf, idr, kind)
    omega = 2 * np.pi * f
    sh = _sh_from_lambda2(beam, omega**2)
    rhs = _force_rhs(lay, beam, xf, idf)
    out = np.empty((f.size, xr.size, xf.size), complex)
    zero = f == 0
    n0 = None
    if zero.any():
        n0, _ = _static_nullity(lay, lay.K)
    pos = ~zero if (n0 is not None and n0 > 0) else np.ones(f.size, bool)
    if pos.any():
        coef = _solve_lines(lay, sh[pos], rhs)
        vals = _eval_at(lay, sh[pos], coef, xr / L, idr)
        out[pos] = vals * (L if idr < 2 else 1.0)
        out[pos] = _apply_kind(out[pos], omega[pos], kind)
    if n0:
        if kind == "accelerance":
            modes = exact_modes(system, n=n0)
            U, W, S = modes.shapes(np.concatenate([xr, xf]))
            comp = {0: U, 1: W, 2: S}
            out[zero] = np.einsum("ro,ri->oi", comp[idr][:, : xr.size], comp[idf][:, xr.size :])[None]
        else:
            out[zero] = np.nan
    return out


def _force_rhs(lay: _Layout, beam: Beam, xf: np.ndarray, idf: int) -> np.ndarray:
    """Right-hand sides (N, n_in): ``-P_hat`` in the jump rows of the force nodes."""
    L = beam.L
    Sq = _scale_q(beam)
    rhs = np.zeros((lay.n_unknowns, xf.size), complex)
    for j, x in enumerate(xf):
        node = int(np.argmin(np.abs(lay.xh - x / L)))
        Ph = np.zeros(3)
        Ph[idf] = (L / beam.EI) * Sq[idf]
        rhs[lay.jump_row[node] : lay.jump_row[node] + 3, j] = -Ph
    return rhs


def _window_omega(f: np.ndarray, tau) -> np.ndarray:
    """Complex angular frequency ``omega - i / tau`` [rad/s] of an exponential window ``exp(-t/tau)``."""
    try:
        tau = float(tau)
    except (TypeError, ValueError):
        raise DataError(f"exp_window_tau must be a time constant > 0 s, got {tau!r}") from None
    if not (np.isfinite(tau) and tau > 0):
        raise DataError(f"exp_window_tau must be a finite time constant > 0 s, got {tau!r}")
    return 2 * np.pi * f - 1j / tau


def _windowed_lines(
    lay: _Layout, beam: Beam, f: np.ndarray, omega_c: np.ndarray, xf: np.ndarray, xr: np.ndarray,
    idf: int, idr: int, kind: str,
) -> np.ndarray:
    """FRF (n_f, n_out, n_in) at the complex frequencies ``omega_c`` [rad/s] (kind at ``omega_c``)."""
    sh = _sh_from_lambda2(beam, omega_c**2)
    rhs = _force_rhs(lay, beam, xf, idf)
    coef = _solve_lines(lay, sh, rhs)
    out = _eval_at(lay, sh, coef, xr / beam.L, idr) * (beam.L if idr < 2 else 1.0)
    return _apply_kind(out, omega_c, kind)


def _solve_lines(lay: _Layout, sh: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    D = _assemble_auto(lay, sh, lay.K)
    r = _equilibrate(D)
    B = np.broadcast_to(rhs, (sh.size,) + rhs.shape) * r
    try:
        return np.linalg.solve(D * r, B)
    except np.linalg.LinAlgError as exc:
        raise ModelError(
            "the frequency matrix is singular at one of the frequency lines "
            "(undamped system excited exactly at a natural frequency?)"
        ) from exc


def _eval_at(lay: _Layout, sh: np.ndarray, coef: np.ndarray, xh: np.ndarray, idr: int) -> np.ndarray:
    """Scaled response component at scaled positions for coefficient stacks (n_f, N, n_in)."""
    row = {0: 0, 1: 2, 2: 3}[idr]
    seg = np.clip(np.searchsorted(lay.xh, xh, side="right") - 1, 0, lay.n_seg - 1)
    out = np.empty((sh.size, xh.size, coef.shape[-1]), complex)
    ser = _kind_for(sh)
    for o, (x, k) in enumerate(zip(xh, seg)):
        xi = np.array([x - lay.xh[k]])
        for kind, mm in (("series", ser), ("exp", ~ser)):
            if mm.any():
                B = _basis(sh[mm], xi, float(lay.ell[k]), lay.alpha, kind)[:, 0, row, :]  # (n, 6)
                out[mm, o, :] = np.einsum("nj,nji->ni", B, coef[mm, 6 * k : 6 * k + 6, :])
    return out


def _node_labels(xr: np.ndarray, xf: np.ndarray) -> tuple[list[int], list[int], dict]:
    uniq: list[float] = []
    for x in list(xr) + list(xf):
        if not any(abs(x - u) <= 1e-12 for u in uniq):
            uniq.append(float(x))
    ids = {i + 1: [u, 0.0, 0.0] for i, u in enumerate(uniq)}

    def nid(x: float) -> int:
        return 1 + next(i for i, u in enumerate(uniq) if abs(x - u) <= 1e-12)

    return [nid(x) for x in xr], [nid(x) for x in xf], ids


def _to_frf(data: np.ndarray, f: np.ndarray, xr, xf, rdir: str, fdir: str, kind: str, meta: dict):
    from ..dof import DOF
    from ..frf import FRF

    r_ids, f_ids, nodes = _node_labels(xr, xf)
    rl, rs = _DIR_LABEL[rdir]
    fl, fs = _DIR_LABEL[fdir]
    response = [DOF(i, rl, rs) for i in r_ids]
    reference = [DOF(i, fl, fs) for i in f_ids]
    md = dict(meta)
    md["nodes"] = nodes
    units = None
    if rdir == "slope" or fdir == "slope":
        resp_u = {"receptance": "rad", "mobility": "rad/s", "accelerance": "rad/s^2"}[kind]
        units = {"response": resp_u if rdir == "slope" else None, "reference": "N m" if fdir == "slope" else "N"}
        units = {k: v for k, v in units.items() if v is not None}
    return FRF(f, data, response, reference, kind=kind, units=units, metadata=md)


def exact_frf(
    system: BeamSystem,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
):
    """Exact FRF as an :class:`ematk.FRF` (see :func:`exact_frf_array`).

    Response DOFs are labelled with node ids 1..n over the distinct positions
    (responses first, then forces), direction ``"Z"`` for ``w``, ``"X"`` for
    ``u`` and ``"RY-"`` for the slope (``dw/dx = -theta_y`` in a right-handed
    X-Y-Z frame with w along Z); ``metadata["nodes"]`` holds the coordinates
    ``[x, 0, 0]`` [m].  With ``exp_window_tau`` [s] the data are the FRF
    seen through the exponential window ``exp(-t / tau)`` and
    ``metadata["window"]`` records ``{"type": "exponential",
    "exponential_tau_s": tau}``.
    """
    f = np.atleast_1d(np.asarray(f, float))
    data = exact_frf_array(system, f, x_force, x_response, force_dir, response_dir, kind, exp_window_tau)
    L = system.beam.L
    xr = _as_positions(x_response, "x_response", L)
    xf = _as_positions(x_force, "x_force", L)
    meta: dict = {"model": "exact"}
    if exp_window_tau is not None:
        meta["window"] = {"type": "exponential", "exponential_tau_s": float(exp_window_tau)}
    return _to_frf(data, f, xr, xf, response_dir, force_dir, kind, meta)


def modal_frf_array(
    modes: BeamModes,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    n_modes: int | None = None,
) -> np.ndarray:
    """Modal expansion Eq. 29, ``H = sum_r Psi_r(x_r) Psi_r(x_f) / (lambda_r^2 - omega^2)``.

    For a non-self-adjoint system (non-symmetric supports) the force side uses
    the adjoint eigenfunctions ``Psi~_r`` (biorthogonal expansion), which Eq. 29
    reduces to when the supports are symmetric.

    Parameters
    ----------
    modes : BeamModes
        Modes from :func:`exact_modes` (Eq. 23 normalisation, plain transpose).
    f : array_like
        Frequencies [Hz].
    x_force, x_response : float or sequence of float
        Force and response positions [m].
    force_dir, response_dir : {"w", "u", "slope"}
        Directions as in :func:`exact_frf_array`.
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    n_modes : int, optional
        Use the first ``n_modes`` modes (default all held).

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
    """
    L = modes.system.beam.L
    f = np.atleast_1d(np.asarray(f, float))
    kind, idf, idr, xf, xr = _harmonic_inputs(L, x_force, x_response, force_dir, response_dir, kind)
    nm = modes.n_modes if n_modes is None else int(n_modes)
    if nm < 1 or nm > modes.n_modes:
        raise DataError(f"n_modes must be in 1..{modes.n_modes}, got {n_modes!r}")
    U, W, S = modes.shapes(xr)
    pr = {0: U, 1: W, 2: S}[idr][:nm]
    U, W, S = modes.shapes(xf, side="left")
    pf = {0: U, 1: W, 2: S}[idf][:nm]
    omega = 2 * np.pi * f
    lam2 = modes.lambda2[:nm]
    with np.errstate(divide="ignore", invalid="ignore"):
        den = 1.0 / (lam2[None, :] - omega[:, None] ** 2)  # (n_f, nm)
    H = np.einsum("fr,ro,ri->foi", den, pr, pf)
    return _apply_kind(H, omega, kind)


def modal_frf(
    modes: BeamModes,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    n_modes: int | None = None,
):
    """Modal expansion Eq. 29 as an :class:`ematk.FRF` (see :func:`modal_frf_array`)."""
    f = np.atleast_1d(np.asarray(f, float))
    data = modal_frf_array(modes, f, x_force, x_response, force_dir, response_dir, kind, n_modes)
    L = modes.system.beam.L
    xr = _as_positions(x_response, "x_response", L)
    xf = _as_positions(x_force, "x_force", L)
    nm = modes.n_modes if n_modes is None else int(n_modes)
    return _to_frf(data, f, xr, xf, response_dir, force_dir, kind, {"model": "exact-modal", "n_modes": nm})
