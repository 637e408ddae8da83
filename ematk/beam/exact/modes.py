"""Modes of the exact model: :class:`BeamModes`, :func:`exact_modes`, :func:`refine_modes`.

:func:`exact_modes` runs the root finder (fast path, else the careful path),
the independent counts and the residual test that set ``complete``, and the
eigenfunctions; :func:`refine_modes` is the uncounted warm start of a sweep.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np

from ...errors import DataError, ModelError, ModelWarning
from ..modes_api import ModeShapes, _count_arguments
from ..system import BeamSystem, needs_dsm
from .basis import (
    _basis,
    _kind_for,
)
from .counting import (
    _count_region,
    _eta_bound,
)
from .eigenfunctions import (
    _biorthonormalise,
    _eigenvectors,
    _eval_rows,
)
from .layout import (
    _lambda2_from_sh,
    _Layout,
    _layout,
    _layout_cached,
    _sh_from_lambda2,
)
from .roots import (
    _continue,
    _fast_roots,
    _min_separation,
    _newton,
    _seed_roots,
    _undamped_roots,
)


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

    @property
    def n(self) -> int:
        """Old name of :attr:`n_modes` (alias, as on :class:`~ematk.beam.fe.FEModes`) [-]."""
        return self.n_modes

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

    def shapes(self, x, side: str = "right", *, modes=None) -> ModeShapes:
        """Eigenfunctions at positions ``x`` (the :class:`~ematk.beam.modes_api.Modes` interface).

        Parameters
        ----------
        x : float or array_like
            Positions along the beam [m].
        side : {"right", "left"}
            ``"left"``: the adjoint eigenfunctions (supports ``K^T``), scaled so
            that ``int mu Psi~_r^T Psi_s dx = delta_rs``; identical to the right
            ones for a self-adjoint system.
        modes : array_like of int, optional
            Mode indices (default all), as for the FE and rigid-bar modes.

        Returns
        -------
        ModeShapes
            Named tuple ``(u, w, slope)`` (unpacks as ``U, W, slope``), each complex
            ``(n_modes, n_x)``, one row per mode:
            ``U_r(x)`` [m], ``W_r(x)`` [m] and ``dW_r/dx`` [rad], scaled so that
            ``int mu (W_r^2 + U_r^2) dx = 1`` (plain transpose, Eq. 23), i.e. in
            units of m per sqrt(kg)... times sqrt(kg): ``U, W`` [kg^-1/2].
        """
        R = self._rows(x, side)
        if modes is not None:
            R = R[np.asarray(modes)]
        L = self.system.beam.L
        return ModeShapes(L * R[..., 0], L * R[..., 2], R[..., 3])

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


def exact_modes(
    system: BeamSystem,
    *legacy,
    n_modes: int | None = None,
    f_max: float | None = None,
    n: int | None = None,
) -> BeamModes:
    """All complex modes of the exact model below ``f_max`` or the first ``n_modes``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports (any positions; symmetric or not).
    n_modes : int, optional
        Number of modes wanted, rigid-body zeros included (paper counting).
    f_max : float, optional
        Upper frequency [Hz]: every mode with ``omega_r / 2 pi <= f_max``.
        Default (neither given): ``n_modes = 10``.  With both, the first
        ``n_modes`` of those below ``f_max``.
    n : int, optional
        Old name of ``n_modes`` (alias).  The old positional form
        ``exact_modes(system, n_modes, f_max)`` is accepted too.

    Returns
    -------
    BeamModes or ematk.beam.dsm.modes.DSMModes
        Sorted by ``omega_r`` (zeros first), with the completeness counts.  A system with
        Timoshenko (or shear-only / rotary-only) theory, law supports or general
        (``MatrixSupport``) supports is solved by :func:`ematk.beam.dsm.modes.dsm_modes` (roots of
        ``det D(lambda)`` seeded from the FE modes and polished by Newton; ``complete`` from the
        FE count of two meshes; the same ``f_hz``, ``eta``, ``lambda2``, ``shapes`` interface).
    """
    kw = _count_arguments("exact_modes", legacy, ("n_modes", "f_max"), {"n_modes": n_modes, "f_max": f_max}, n)
    n, f_max = kw["n_modes"], kw["f_max"]
    if needs_dsm(system):
        # Timoshenko theory, frequency-dependent or general supports: the dynamic stiffness method
        from ..dsm.modes import dsm_modes

        return dsm_modes(system, n_modes=n, f_max=f_max)
    if n is None and f_max is None:
        n = 10
    if n is not None and (int(n) != n or n < 1):
        raise ModelError(f"n_modes must be a positive integer, got {n!r}")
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
