"""Parameter sweeps that track each mode continuously (Figs. 6, 9, 10).

A sweep solves the model at every parameter value and links the modes of
consecutive values by the correlation of their sampled eigenfunctions
``v = [U(x_s); W(x_s)]`` (a complex MAC, ``|v_a^H v_b|^2 / (|v_a|^2 |v_b|^2)``),
never by re-sorting in frequency.  A one-to-one assignment (Hungarian
algorithm) maximises the summed MAC; when a link is weak (MAC below
``mac_min``) or ambiguous (second-best candidate within ``mac_margin``), the
step is bisected (continuation with intermediate parameter values, which are
solved but not returned) until every link is clear or ``max_depth`` is
reached.  Modes that truly cross (different symmetry, or uncoupled axial and
flexural families at ``R = 1``) therefore keep their identity, and veering
modes are followed along their continuous eigenvalue branches.

Tracked quantities: ``lambda^2``, ``f = sqrt(Re lambda^2) / 2 pi``, the modal
loss factor ``eta``, ``eta / gamma`` (``gamma`` = the largest support loss
factor of the system unless given) and, optionally, the bending strain-energy
ratio ``Pi_b / (Pi_b + Pi_l)`` of Eqs. 47-48 with ``|.|^2`` of the complex
eigenfunction derivatives (phase-independent).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ModelError
from .system import _is_law_support

__all__ = ["ModeSweep", "SweepResult", "sweep_modes", "mac_matrix"]


def mac_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Complex modal assurance criterion between the rows of ``A`` and ``B``.

    :func:`ematk.modal.mac.mac` (the one MAC of ematk), kept under its old name:
    ``mac_matrix(A, B) == mac(A, B, layout="modes_points")`` (one shape per row, ematk's
    mode-shape layout; no layout warning, the rows are modes by definition here).

    Parameters
    ----------
    A : ndarray, shape (n_a, n_s)
        Sampled shapes (any consistent unit).
    B : ndarray, shape (n_b, n_s)
        Sampled shapes.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        ``|a^H b|^2 / (|a|^2 |b|^2)`` in [0, 1] (0 where a shape is zero).
    """
    # imported here: ematk.modal's package import costs ~0.3 s that `import ematk.beam`
    # need not pay (no cycle: ematk.modal never imports ematk.beam)
    from ..modal.mac import mac

    return mac(A, B, layout="modes_points")


@dataclass(frozen=True)
class ModeSweep:
    """Modes tracked over a parameter sweep (old name ``SweepResult``, kept as an alias).

    Not :class:`ematk.update.SweepResult` (a grid of objective values).

    Attributes
    ----------
    values : ndarray, shape (n_values,)
        Parameter values as given (e.g. ``kbar`` [-]).
    lambda2 : ndarray, complex, shape (n_values, n_modes)
        Tracked eigenvalues ``omega_r^2 (1 + i eta_r)`` [rad^2/s^2].
    f_hz : ndarray, shape (n_values, n_modes)
        ``omega_r / 2 pi`` [Hz].
    eta : ndarray, shape (n_values, n_modes)
        Modal loss factors [-] (0 for a zero eigenvalue).
    eta_norm : ndarray, shape (n_values, n_modes)
        ``eta / gamma`` [-] (NaN where ``gamma`` is 0).
    bending_ratio : ndarray or None, shape (n_values, n_modes)
        ``Pi_b / (Pi_b + Pi_l)`` [-] (NaN for rigid-body modes); None unless
        ``energies=True``.
    mac : ndarray, shape (n_values, n_modes)
        MAC of each tracked mode with its predecessor (the last sub-step
        before this value); 1 at the first value.
    order : ndarray of int, shape (n_values, n_modes)
        Rank of the tracked mode in frequency order at each value (0-based),
        showing where modes cross.
    n_solves : int
        Number of eigen-solutions (values plus continuation sub-steps).
    model : str
        ``"exact"`` or ``"fe"``.
    complete : ndarray of bool, shape (n_values,)
        Completeness flag of each solution: True where the exact model's
        independent root count agreed (full solves; warm-started values are
        continued, not counted, and are False) or the dense FE solver was used.
    n_full : int
        Number of full (counted) solves among ``n_solves``.
    """

    values: np.ndarray
    lambda2: np.ndarray
    f_hz: np.ndarray
    eta: np.ndarray
    eta_norm: np.ndarray
    bending_ratio: np.ndarray | None
    mac: np.ndarray
    order: np.ndarray
    n_solves: int
    model: str
    complete: np.ndarray
    n_full: int = 0

    def to_dict(self) -> dict:
        """Plain dict of arrays (for the HDF5 store)."""
        d = {
            "values": self.values,
            "lambda2": self.lambda2,
            "f_hz": self.f_hz,
            "eta": self.eta,
            "eta_norm": self.eta_norm,
            "mac": self.mac,
            "order": self.order,
            "n_solves": self.n_solves,
            "model": self.model,
            "complete": self.complete,
            "n_full": self.n_full,
        }
        if self.bending_ratio is not None:
            d["bending_ratio"] = self.bending_ratio
        return d

    @classmethod
    def from_dict(cls, d: dict) -> ModeSweep:
        """Inverse of :meth:`to_dict`."""
        return cls(
            np.asarray(d["values"]),
            np.asarray(d["lambda2"]),
            np.asarray(d["f_hz"]),
            np.asarray(d["eta"]),
            np.asarray(d["eta_norm"]),
            None if "bending_ratio" not in d else np.asarray(d["bending_ratio"]),
            np.asarray(d["mac"]),
            np.asarray(d["order"]),
            int(d["n_solves"]),
            str(d["model"]),
            np.asarray(d["complete"]),
            int(d.get("n_full", 0)),
        )


#: Old name of :class:`ModeSweep` (HDF5 stores tag it ``ematk.beam.sweep:SweepResult``).
SweepResult = ModeSweep


@dataclass
class _Sol:
    lambda2: np.ndarray  # (n_cand,)
    shapes: np.ndarray  # (n_cand, 2 n_s)
    ratio: np.ndarray | None  # (n_cand,)
    complete: bool
    gamma: float


def _gamma_of(system: Any) -> float:
    """Largest support loss factor of a constant-support system; NaN with support laws (the loss
    factor of a law depends on frequency: pass ``gamma=`` to :func:`sweep_modes` to normalise)."""
    if any(_is_law_support(s) for s in system.supports):
        return float("nan")
    return float(system.max_loss_factor)


def _beyond_euler(system: Any) -> bool:
    """Timoshenko theory or frequency-dependent / general supports (exact model = the dsm)."""
    from .system import needs_dsm

    return bool(needs_dsm(system))


def _energy_ratio_exact(modes: Any, beam: Any, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    d = modes.derivatives(x)
    pb = 0.5 * beam.EI * (np.abs(d["d2W"]) ** 2 @ w)
    pl = 0.5 * beam.EA * (np.abs(d["dU"]) ** 2 @ w)
    tot = pb + pl
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(tot > 0, pb / np.where(tot > 0, tot, 1.0), np.nan)
    r[np.asarray(modes.lambda2) == 0] = np.nan
    return r


def _dsm_ratio(m: Any) -> np.ndarray:
    """``(bending + shear) / (bending + shear + axial)`` of dsm modes (the FE's ``bending_ratio``:
    beam energies only, shear counted with bending), from :func:`ematk.beam.energy.dsm_energies`."""
    from .energy import dsm_energies

    e = dsm_energies(m)
    pb = e["bending"] + e["shear"]
    tot = pb + e["axial"]
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(tot > 0, pb / np.where(tot > 0, tot, 1.0), np.nan)
    r[np.asarray(m.lambda2) == 0] = np.nan
    return r


def _dsm_sol(m: Any, system: Any, n_samples: int, energies: bool, complete: bool) -> _Sol:
    """A sweep solution from :class:`~ematk.beam.dsm.modes.DSMModes` (shapes batched over the modes)."""
    from .dsm.shapes import batched_shapes

    U, W, _ = batched_shapes(m, np.linspace(0.0, system.beam.L, n_samples))
    ratio = _dsm_ratio(m) if energies else None
    return _Sol(np.asarray(m.lambda2), np.hstack([U, W]), ratio, bool(complete), _gamma_of(system))


def _exact_full(energies: bool, n_samples: int) -> Callable[[Any, int], _Sol]:
    from .exact import exact_modes

    def solve(system: Any, n: int) -> _Sol:
        L = system.beam.L
        xs = np.linspace(0.0, L, n_samples)
        m = exact_modes(system, n_modes=n)
        if _beyond_euler(system):  # DSMModes
            return _dsm_sol(m, system, n_samples, energies, m.complete)
        U, W, _ = m.shapes(xs)
        ratio = None
        if energies:
            g, wg = np.polynomial.legendre.leggauss(96)
            xq = 0.5 * L * (g + 1)
            ratio = _energy_ratio_exact(m, system.beam, xq, 0.5 * L * wg)
        return _Sol(np.asarray(m.lambda2), np.hstack([U, W]), ratio, bool(m.complete), _gamma_of(system))

    return solve


def _exact_raw_refine(system: Any, lam_prev: np.ndarray, n_samples: int, energies: bool):
    """Newton refinement with un-normalised eigenfunctions (private helpers of :mod:`.exact`).

    The MAC and the energy ratio do not depend on the normalisation, which is
    the costliest part of :func:`ematk.beam.exact.refine_modes` in a sweep.
    Returns ``(lambda2, shapes, ratio)`` or None when Newton failed.
    """
    from . import exact as ex

    beam = system.beam
    lay = ex._layout(system)
    sh, conv = ex._newton(lay, np.asarray(ex._sh_from_lambda2(beam, lam_prev), complex), lay.K)
    if not np.all(conv) or not np.all(np.isfinite(sh)):
        return None
    if sh.size > 1:
        d = np.abs(sh[:, None] - sh[None, :]) / np.abs(sh)[:, None]
        np.fill_diagonal(d, np.inf)
        if d.min() < 1e-7:
            return None  # two branches converged to one root
    D = ex._assemble_auto(lay, sh, lay.K)
    D = D * ex._equilibrate(D)
    coef = np.linalg.svd(D)[2][:, -1, :].conj()
    L = beam.L
    R = ex._eval_rows(lay, sh, coef, np.linspace(0.0, L, n_samples))
    ratio = None
    if energies:
        g, wg = np.polynomial.legendre.leggauss(96)
        Rq = ex._eval_rows(lay, sh, coef, 0.5 * L * (g + 1))
        pb = beam.EI / L**2 * (np.abs(Rq[..., 4]) ** 2 @ wg)
        pl = beam.EA * (np.abs(Rq[..., 1]) ** 2 @ wg)
        ratio = pb / (pb + pl)
    return np.asarray(ex._lambda2_from_sh(beam, sh)), np.hstack([R[..., 0], R[..., 2]]), ratio


def _dsm_continue(system: Any, lam_prev: np.ndarray, n_samples: int, energies: bool) -> _Sol | None:
    """Warm start on the dsm: Newton from the previous roots (:func:`ematk.beam.dsm.modes.dsm_refine`).

    None (a full counted solve follows) when a root did not converge, two roots merged or a rigid-body
    zero is present; ``complete=False`` (continued, not counted).
    """
    from .dsm.modes import dsm_refine

    if np.any(lam_prev == 0):
        return None
    m = dsm_refine(system, lam_prev)
    if not m.counts.get("newton_converged", False) or m.counts.get("min_separation", 0.0) < 1e-7:
        return None
    if not np.all(np.isfinite(m.lambda2)) or np.any(m.lambda2.real <= 0):
        return None
    return _dsm_sol(m, system, n_samples, energies, False)


def _exact_continuation(energies: bool, n_samples: int,
                        dsm_warm: bool = True) -> Callable[[Any, np.ndarray], _Sol | None] | None:
    """Warm-started exact solve: Newton on det Theta from the previous roots.

    Fast path: :func:`_exact_raw_refine` (private frequency-matrix helpers of
    :mod:`ematk.beam.exact`, no normalisation); if those helpers are missing
    or changed, the public :func:`ematk.beam.exact.refine_modes`.  Returns
    None when Newton did not converge or two branches merged (the caller then
    does a full solve).  The result has ``complete=False``: the roots are
    continued, not counted.
    """
    try:
        from .exact import refine_modes
    except ImportError:  # pragma: no cover - older exact module
        return None
    use_raw = [True]

    def solve(system: Any, lam_prev: np.ndarray) -> _Sol | None:
        lam_prev = np.asarray(lam_prev, complex)
        if not np.all(np.isfinite(lam_prev)):
            return None
        nz = int(np.sum(lam_prev == 0))
        if nz and np.any(lam_prev[:nz] != 0):
            return None  # rigid zeros must come first
        if _beyond_euler(system):
            if not dsm_warm:
                return None
            return _dsm_continue(system, lam_prev, n_samples, energies)
        if use_raw[0] and nz == 0:
            try:
                raw = _exact_raw_refine(system, lam_prev, n_samples, energies)
            except (AttributeError, TypeError, ValueError, IndexError):
                use_raw[0] = False  # the private helpers changed: use the public path
            else:
                if raw is None:
                    return None
                return _Sol(raw[0], raw[1], raw[2], False, _gamma_of(system))
        m = refine_modes(system, lam_prev)
        if not m.counts.get("newton_converged", False) or m.counts.get("min_separation", 0.0) < 1e-7:
            return None
        lam = np.asarray(m.lambda2)
        if not np.all(np.isfinite(lam)):
            return None
        L = system.beam.L
        U, W, _ = m.shapes(np.linspace(0.0, L, n_samples))
        ratio = None
        if energies:
            g, wg = np.polynomial.legendre.leggauss(96)
            ratio = _energy_ratio_exact(m, system.beam, 0.5 * L * (g + 1), 0.5 * L * wg)
        return _Sol(lam, np.hstack([U, W]), ratio, False, _gamma_of(system))

    return solve


def _fe_full(n_elements: int, energies: bool, n_samples: int) -> Callable[[Any, int], _Sol]:
    from .fe import FEModel

    def solve(system: Any, n: int) -> _Sol:
        xs = np.linspace(0.0, system.beam.L, n_samples)
        m = FEModel(system, n_elements).modes(n_modes=n)
        U, W, _ = m.shapes(xs)
        ratio = m.bending_ratio if energies else None
        return _Sol(np.asarray(m.lambda2), np.hstack([U, W]), ratio, bool(m.complete), _gamma_of(system))

    return solve


def _link(prev: np.ndarray, cand: np.ndarray, lam_pred: np.ndarray, lam_cand: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Assign tracked modes to candidates; returns (index, mac, second-best mac)."""
    from ..modal.pairing import pair_modes

    M = mac_matrix(prev, cand)
    # the one pairing of ematk: MAC first, exact shape degeneracies tie-broken by a small
    # eigenvalue-continuity term (relative distance of the complex eigenvalues, capped at 10)
    idx = pair_modes(lam_pred, lam_cand, mac=M, f_weight=1e-3, f_cap=10.0).index_a
    if np.any(idx < 0):  # cannot happen without rel_tol/mac_min; keep the old guarantee explicit
        raise ModelError("sweep: a tracked mode found no candidate (internal pairing error)")
    mac = M[np.arange(prev.shape[0]), idx]
    M2 = M.copy()
    M2[np.arange(prev.shape[0]), idx] = -1.0
    if M2.shape[1] > 1:
        j2 = np.argmax(M2, axis=1)
        second = M2[np.arange(prev.shape[0]), j2]
        lam_second = lam_cand[j2]
    else:
        second = np.zeros(prev.shape[0])
        lam_second = np.full(prev.shape[0], np.inf)
    return idx, mac, second, lam_second


def sweep_modes(
    builder: Callable[[float], Any],
    values: Sequence[float],
    n_modes: int,
    model: str = "exact",
    n_elements: int = 18,
    margin: int = 3,
    gamma: float | None = None,
    energies: bool = False,
    n_samples: int = 41,
    mac_min: float = 0.8,
    mac_margin: float = 0.2,
    max_depth: int = 6,
    degenerate_rtol: float = 1e-2,
    log: bool | None = None,
    warm_start: bool = True,
    verify_every: int = 50,
) -> ModeSweep:
    """Track ``n_modes`` modes continuously over a parameter sweep.

    Parameters
    ----------
    builder : callable
        ``builder(value) -> BeamSystem``, e.g.
        ``lambda k: paper_setup(k, 10.0, 0.1)`` for a ``kbar`` sweep.
    values : sequence of float
        Parameter values in sweep order (monotonic) [unit of the parameter].
    n_modes : int
        Number of modes tracked [-]: the lowest ``n_modes`` (paper counting,
        rigid-body zeros included) at the first value.
    model : {"exact", "fe"}
        Exact model (:func:`ematk.beam.exact.exact_modes`) or FE model.  Timoshenko
        theory, support laws and general supports: ``"exact"`` goes to the dynamic
        stiffness method (warm starts by :func:`ematk.beam.dsm.modes.dsm_refine`, shapes
        batched over the modes, energies by :func:`ematk.beam.energy.dsm_energies`);
        ``"fe"`` uses the Timoshenko element and :func:`ematk.beam.fe.law_modes`.  On
        both, ``bending_ratio`` counts the shear energy with the bending.
    n_elements : int
        FE elements (``model="fe"``) [-].
    margin : int
        Extra candidate modes solved beyond the highest tracked one [-].
    gamma : float, optional
        Loss factor that normalises ``eta`` [-]; default the largest support
        loss factor of each system (NaN, i.e. ``eta_norm`` NaN, with support laws).
    energies : bool
        Also track the bending strain-energy ratio (Eqs. 47-48).
    n_samples : int
        Points along the beam for the shape correlation [-].
    mac_min : float
        Smallest acceptable MAC between consecutive solutions [-].
    mac_margin : float
        Smallest acceptable gap between the chosen and the second-best MAC [-].
    max_depth : int
        Maximum number of step bisections per interval [-].
    degenerate_rtol : float
        Candidates whose eigenvalues differ by less than this (relative) are
        treated as degenerate: an ambiguous link between them is accepted
        without bisection [-].
    log : bool, optional
        Bisect in ``log(value)`` (default when all values are positive and
        span more than a factor 100).
    warm_start : bool
        Exact model: continue the previous roots by Newton's method on the
        frequency-matrix determinant (Euler) or on ``det D`` (dsm) from a secant
        prediction in ``log lambda^2``, instead of a full counted solve at every
        value (the full solve is the fallback whenever Newton fails, two
        branches merge, or a rigid-body zero is present).
    verify_every : int
        Exact model with warm starts: every ``verify_every``-th value (and the
        last) is solved in full with the independent root count, which also
        re-seeds the candidate set (modes entering from above) [-].

    Returns
    -------
    ModeSweep
        Arrays ``(n_values, n_modes)``.
    """
    vals = np.asarray(values, dtype=float).reshape(-1)
    if vals.size == 0:
        raise ModelError("sweep needs at least one parameter value")
    n_modes = int(n_modes)
    if n_modes < 1:
        raise ModelError(f"n_modes must be >= 1, got {n_modes}")
    if log is None:
        log = bool(np.all(vals > 0) and vals.max() / vals.min() > 100)
    if log and np.any(vals <= 0):
        raise ModelError("log-spaced bisection needs positive parameter values")
    if model == "exact":
        full = _exact_full(energies, n_samples)
        cont = _exact_continuation(energies, n_samples) if warm_start else None
    elif model == "fe":
        full = _fe_full(n_elements, energies, n_samples)
        cont = None
    else:
        raise ModelError(f"model must be 'exact' or 'fe', got {model!r}")
    n_solves = 0
    n_full = 0

    def solve_full(v: float, n_cand: int) -> _Sol:
        nonlocal n_solves, n_full
        n_solves += 1
        n_full += 1
        return full(builder(float(v)), n_cand)

    def mid(a: float, b: float) -> float:
        return float(np.sqrt(a * b)) if log else 0.5 * (a + b)

    n_cand = n_modes + int(margin)
    nv = vals.size
    lam = np.zeros((nv, n_modes), complex)
    mac = np.ones((nv, n_modes))
    rank = np.zeros((nv, n_modes), int)
    ratio = np.full((nv, n_modes), np.nan) if energies else None
    gam = np.zeros(nv)
    complete = np.zeros(nv, bool)

    sol = solve_full(vals[0], n_cand)
    if sol.lambda2.size < n_modes:
        raise ModelError(f"only {sol.lambda2.size} modes found at the first value, {n_modes} wanted")
    cur = np.arange(n_modes)
    # state: tracked shapes, tracked eigenvalues, all candidate eigenvalues (for warm starts)
    # state: tracked shapes, tracked eigenvalues, candidate eigenvalues, and the candidate
    # eigenvalues one step earlier on the same branches (None after a full solve) with its value
    state = (sol.shapes[cur], sol.lambda2[cur], sol.lambda2.copy(), None, float(vals[0]))

    def record(i: int, s_: _Sol, idx: np.ndarray, m: np.ndarray) -> None:
        lam[i] = s_.lambda2[idx]
        mac[i] = m
        order = np.argsort(np.argsort(s_.lambda2.real, kind="stable"), kind="stable")
        rank[i] = order[idx]
        gam[i] = s_.gamma if gamma is None else float(gamma)
        complete[i] = s_.complete
        if ratio is not None and s_.ratio is not None:
            ratio[i] = s_.ratio[idx]

    record(0, sol, cur, np.ones(n_modes))

    def tr(v: float) -> float:
        return float(np.log(v)) if log else float(v)

    def predict(st: tuple, v_a: float, v_b: float) -> np.ndarray | None:
        _, _, cand_a, cand_p, v_p = st
        if cand_p is None or v_p == v_a or np.any(cand_a == 0) or np.any(cand_p == 0):
            return None
        t = (tr(v_b) - tr(v_a)) / (tr(v_a) - tr(v_p))
        # secant step in log(lambda^2): exact for power laws such as lambda^2 ~ kbar
        return np.exp(np.log(cand_a) + t * (np.log(cand_a) - np.log(cand_p)))

    def solve_next(v_a: float, v_b: float, st: tuple, force_full: bool) -> tuple[_Sol, bool]:
        nonlocal n_solves, n_cand
        lam_a, cand_a = st[1], st[2]
        if cont is not None and not force_full:
            system = builder(float(v_b))
            guess = predict(st, v_a, v_b)
            for g in ([guess] if guess is not None else []) + [cand_a]:
                n_solves += 1
                s_ = cont(system, g)
                if s_ is not None:
                    return s_, True
        s_ = solve_full(v_b, n_cand)
        # make sure the candidate window reaches above every tracked mode
        while s_.lambda2.size and np.max(lam_a.real) > 0.8 * np.max(s_.lambda2.real) and n_cand < 400:
            n_cand = int(n_cand * 1.5) + 1
            s_ = solve_full(v_b, n_cand)
        return s_, False

    def advance(v_a: float, v_b: float, st: tuple, depth: int, force_full: bool):
        shapes_a, lam_a = st[0], st[1]
        s_, continued = solve_next(v_a, v_b, st, force_full)
        idx, m, second, lam_second = _link(shapes_a, s_.shapes, lam_a, s_.lambda2)
        chosen = s_.lambda2[idx]
        # an ambiguity between (near-)degenerate candidates cannot be resolved by smaller steps
        degenerate = np.abs(lam_second - chosen) <= degenerate_rtol * np.maximum(np.abs(chosen), 1e-300)
        ok = bool(np.all(m >= mac_min) and np.all((m - second >= mac_margin) | degenerate))
        if ok or depth >= max_depth:
            # the secant predictor's previous candidates: those of a continued step (same branches), or
            # of a full solve of the same size (branches matched by their order in Re lambda^2)
            prev = st[2] if (continued or st[2].size == s_.lambda2.size) else None
            return (s_.shapes[idx], s_.lambda2[idx], s_.lambda2.copy(), prev, v_a), s_, idx, m
        vm = mid(v_a, v_b)
        st_m, _, _, _ = advance(v_a, vm, st, depth + 1, False)
        return advance(vm, v_b, st_m, depth + 1, force_full)

    for i in range(1, nv):
        verify = cont is not None and (i % int(verify_every) == 0 or i == nv - 1)
        state, sol, idx, m = advance(vals[i - 1], vals[i], state, 0, verify)
        record(i, sol, idx, m)

    f_hz = np.sqrt(np.maximum(lam.real, 0.0)) / (2 * np.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = np.where(lam == 0, 0.0, lam.imag / np.where(lam == 0, 1.0, lam.real))
        eta_norm = np.where(gam[:, None] > 0, eta / np.where(gam[:, None] > 0, gam[:, None], 1.0), np.nan)
    return ModeSweep(vals, lam, f_hz, eta, eta_norm, ratio, mac, rank, n_solves, model, complete, n_full)
