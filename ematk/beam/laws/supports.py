"""Support matrices from laws: ``support_matrices``, ``LawSupport``, ``law_setup``
(see :mod:`ematk.beam.laws`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ModelError
from ..components import Beam, Support
from .base import (
    BranchCut,
    SupportLaw,
    _omega,
    law_from_dict,
)
from .library import (
    HystereticLaw,
    as_law,
)


def support_matrices(
    omega: object,
    transverse: SupportLaw,
    theta_deg: float = 0.0,
    R: float = 1.0,
    longitudinal: SupportLaw | None = None,
    rotational: SupportLaw | None = None,
    derivative: bool = False,
) -> np.ndarray:
    """3x3 complex support matrices on ``[u, w, dw/dx]`` at every ``omega``.

    ``K = k_l e_l e_l^T + k_t e_t e_t^T`` with ``e_l = [cos theta, sin theta]``,
    ``e_t = [-sin theta, cos theta]`` in the ``(u, w)`` block (the
    :meth:`ematk.beam.system.Support.inclined` geometry), and ``K[2, 2]`` the
    rotational law (0 if none).  With ``longitudinal=None``, ``k_l = R k_t``
    and the matrix is ``k_t(omega) [[R c^2 + s^2, (R-1) s c], [(R-1) s c, R s^2 + c^2]]``,
    the same arithmetic as ``Support.inclined``.

    Parameters
    ----------
    omega : array_like, real or complex
        Angular frequencies [rad/s], any shape.
    transverse : SupportLaw
        Law ``k_t*(omega)`` [N/m] of the direction ``e_t``.
    theta_deg : float
        Angle of the longitudinal axis ``e_l`` from the beam axis [deg].
    R : float
        Constant ratio ``k_l / k_t`` [-] (ignored when ``longitudinal`` is given).
    longitudinal : SupportLaw, optional
        Law ``k_l*(omega)`` [N/m] of the direction ``e_l`` (R as a second law).
    rotational : SupportLaw, optional
        Law [N m/rad] on the rotation DOF (``dw/dx`` for Euler; the section
        rotation ``psi`` for Timoshenko, see :mod:`ematk.beam.timoshenko_fe`).
    derivative : bool
        Return ``d K / d omega`` [N s/m ...] instead (from the laws'
        ``dk_domega``; for ``lambda^2`` use ``dK/d(lambda^2) = dK/domega / (2 lambda)``).

    Returns
    -------
    ndarray, complex, shape ``omega.shape + (3, 3)``
    """
    w = _omega(omega)
    th = np.deg2rad(float(theta_deg))
    c, s = np.cos(th), np.sin(th)

    def ev(law: SupportLaw) -> np.ndarray:
        return law.dk_domega(w) if derivative else law.k(w)

    kt = ev(transverse)
    out = np.zeros(w.shape + (3, 3), complex)
    if longitudinal is None:
        R = float(R)
        if not np.isfinite(R) or R < 0:
            raise ModelError(f"support matrix: parameter R must be finite and >= 0, got {R!r}")
        unit = np.zeros((3, 3), complex)
        unit[0, 0] = R * c * c + s * s
        unit[1, 1] = R * s * s + c * c
        unit[0, 1] = unit[1, 0] = (R - 1.0) * s * c
        out[...] = unit * kt[..., None, None]
    else:
        kl = ev(longitudinal)
        el = np.array([c, s])
        et = np.array([-s, c])
        out[..., :2, :2] = (kl[..., None, None] * np.outer(el, el)
                            + kt[..., None, None] * np.outer(et, et))
    if rotational is not None:
        out[..., 2, 2] = out[..., 2, 2] + ev(rotational)
    return out


@dataclass(frozen=True)
class LawSupport:
    """A point support whose 3x3 matrix follows support laws (frequency-dependent).

    Parameters
    ----------
    x : float
        Position [m].
    transverse : SupportLaw
        ``k_t*(omega)`` [N/m].
    theta_deg : float
        Inclination of ``e_l`` from the beam axis [deg].
    R : float
        ``k_l / k_t`` [-] when ``longitudinal`` is None.
    longitudinal, rotational : SupportLaw, optional
        Second law for ``k_l`` [N/m]; rotational law [N m/rad].
    name : str
        Label.

    Notes
    -----
    ``matrix(omega)`` is what a frequency-dependent solver inserts where it
    uses ``Support.K`` today; ``at(omega0)`` freezes it into an ordinary
    :class:`~ematk.beam.system.Support` (equal to ``Support.inclined`` for a
    hysteretic transverse law and constant ``R``).
    """

    x: float
    transverse: SupportLaw
    theta_deg: float = 0.0
    R: float = 1.0
    longitudinal: SupportLaw | None = None
    rotational: SupportLaw | None = None
    name: str = "law"

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", float(self.x))
        object.__setattr__(self, "theta_deg", float(self.theta_deg))
        object.__setattr__(self, "R", float(self.R))
        for key in ("transverse", "longitudinal", "rotational"):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, as_law(value))
        if not np.isfinite(self.x):
            raise ModelError(f"LawSupport: parameter x must be finite, got {self.x!r}")
        if not np.isfinite(self.R) or self.R < 0:
            raise ModelError(f"LawSupport: parameter R must be finite and >= 0, got {self.R!r}")

    @property
    def laws(self) -> tuple[SupportLaw, ...]:
        """The laws in use (transverse, then longitudinal and rotational if set)."""
        return tuple(la for la in (self.transverse, self.longitudinal, self.rotational) if la is not None)

    @property
    def is_constant(self) -> bool:
        """Whether every law is hysteretic (frequency-independent: today's solvers apply)."""
        return all(isinstance(la, HystereticLaw) for la in self.laws)

    def matrix(self, omega: object) -> np.ndarray:
        """Support matrices ``omega.shape + (3, 3)`` on ``[u, w, dw/dx]`` (:func:`support_matrices`)."""
        return support_matrices(omega, self.transverse, self.theta_deg, self.R, self.longitudinal,
                                self.rotational)

    def dmatrix(self, omega: object) -> np.ndarray:
        """``d matrix / d omega`` [N s/m ...], shape ``omega.shape + (3, 3)``."""
        return support_matrices(omega, self.transverse, self.theta_deg, self.R, self.longitudinal,
                                self.rotational, derivative=True)

    @property
    def K(self) -> np.ndarray:
        """Not defined: the matrix depends on frequency (use :meth:`matrix` or :meth:`at`).

        Raises :class:`~ematk.errors.ModelError`: a solver that reads a constant
        ``Support.K`` (the exact model, the rigid bar, the energies) does not
        model frequency-dependent supports.
        """
        raise ModelError(
            f"support {self.name!r} at x={self.x} m is frequency-dependent: exact model supports "
            "theory='euler' with constant supports; use model='fe' (or freeze it with LawSupport.at(omega0))"
        )

    @property
    def C(self) -> np.ndarray:
        """Ideal constraint rows: none (shape (0, 3))."""
        return np.zeros((0, 3))

    @property
    def n_constraints(self) -> int:
        """Number of ideal constraints: 0."""
        return 0

    @property
    def is_symmetric(self) -> bool:
        """Whether ``matrix(omega)`` is symmetric: always (``k_l e_l e_l^T + k_t e_t e_t^T + k_r e_r e_r^T``)."""
        return True

    def terms(self) -> tuple[tuple[SupportLaw, np.ndarray], ...]:
        """Rank-one decomposition ``matrix(omega) = sum_j law_j.k(omega) g_j g_j^T``.

        Returns
        -------
        tuple of (SupportLaw, ndarray shape (3,))
            ``(law, g)`` pairs on ``[u, w, rotation]``: the transverse law along
            ``e_t``, the longitudinal law along ``e_l`` (for constant ``R`` the
            transverse law scaled by ``sqrt(R)`` in ``g``), the rotational law
            along ``e_r = [0, 0, 1]``.  What an FE state augmentation of
            Maxwell laws needs.
        """
        th = np.deg2rad(self.theta_deg)
        c, s = np.cos(th), np.sin(th)
        el = np.array([c, s, 0.0])
        et = np.array([-s, c, 0.0])
        out = [(self.transverse, et)]
        if self.longitudinal is not None:
            out.append((self.longitudinal, el))
        elif self.R != 0.0:
            out.append((self.transverse, np.sqrt(self.R) * el))
        if self.rotational is not None:
            out.append((self.rotational, np.array([0.0, 0.0, 1.0])))
        return tuple(out)

    def at(self, omega0: complex) -> Support:
        """Frozen :class:`~ematk.beam.system.Support` with ``K = matrix(omega0)``."""
        return Support(self.x, self.matrix(np.array([omega0]))[0], None, self.name)

    def poles(self) -> np.ndarray:
        """Poles of all laws [rad/s]."""
        ps = [la.poles() for la in self.laws]
        return np.concatenate(ps) if ps else np.zeros(0, complex)

    def branch_cuts(self) -> tuple[BranchCut, ...]:
        """Branch cuts of all laws."""
        return tuple(c for la in self.laws for c in la.branch_cuts())

    def moved(self, x: float) -> LawSupport:
        """Copy at position ``x`` [m]."""
        return LawSupport(x, self.transverse, self.theta_deg, self.R, self.longitudinal, self.rotational,
                          self.name)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (laws as their dicts)."""
        return {
            "x": self.x,
            "theta_deg": self.theta_deg,
            "R": self.R,
            "transverse": self.transverse.to_dict(),
            "longitudinal": None if self.longitudinal is None else self.longitudinal.to_dict(),
            "rotational": None if self.rotational is None else self.rotational.to_dict(),
            "name": self.name,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LawSupport:
        """Inverse of :meth:`to_dict`."""
        def opt(v: Any) -> SupportLaw | None:
            return None if v is None else law_from_dict(v)

        return cls(d["x"], law_from_dict(d["transverse"]), d.get("theta_deg", 0.0), d.get("R", 1.0),
                   opt(d.get("longitudinal")), opt(d.get("rotational")), str(d.get("name", "law")))


def law_setup(
    transverse: SupportLaw,
    R: float = 1.0,
    theta_deg: float = 45.0,
    beam: Beam | None = None,
    x_supports: Sequence[float] | None = None,
    longitudinal: SupportLaw | None = None,
    transverse2: SupportLaw | None = None,
) -> tuple[Beam, tuple[LawSupport, LawSupport]]:
    """The opposing pair of :func:`ematk.beam.system.paper_setup` with support laws.

    ``+theta`` at the first support, ``-theta`` at the second (Eq. 34 sense).

    Parameters
    ----------
    transverse : SupportLaw
        Transverse law of both supports (of the first if ``transverse2``).
    R : float
        ``k_l / k_t`` [-] (unless ``longitudinal``).
    theta_deg : float
        Inclination [deg].
    beam : Beam, optional
        Default :meth:`Beam.paper`.
    x_supports : (float, float), optional
        Positions [m]; default ``(0, L)``.
    longitudinal : SupportLaw, optional
        Longitudinal law of both supports.
    transverse2 : SupportLaw, optional
        Transverse law of the second support.

    Returns
    -------
    beam : Beam
    supports : (LawSupport, LawSupport)
    """
    beam = Beam.paper() if beam is None else beam
    x1, x2 = (0.0, beam.L) if x_supports is None else (float(x_supports[0]), float(x_supports[1]))
    t2 = transverse if transverse2 is None else transverse2
    s1 = LawSupport(x1, transverse, float(theta_deg), R, longitudinal, None, "inclined I")
    s2 = LawSupport(x2, t2, -float(theta_deg), R, longitudinal, None, "inclined II")
    return beam, (s1, s2)



def _as_K3(K: object, what: str) -> np.ndarray:
    arr = np.array(K, dtype=complex)
    if arr.shape != (3, 3):
        raise ModelError(f"{what} must be a 3x3 matrix on [u, w, rotation], got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{what} has non-finite entries")
    return arr


@dataclass(frozen=True, eq=False)
class MatrixSupport:
    """A general point support: a complex 3x3 matrix on ``[u, w, rotation]``, constant or frequency-dependent.

    ``K(omega) = K0 + sum_j law_j.k(omega) G_j + func(omega)``: any entries (rotational stiffness,
    elastic coupling ``K[0, 2]``, ``K[1, 2]``, ...), symmetric or not (a non-symmetric matrix makes
    the system non-self-adjoint: ``H(K^T) = H(K)^T``).  The rotation is ``dw/dx`` for Euler theory
    and the section rotation ``psi`` for Timoshenko (as every support matrix, see
    :mod:`ematk.beam.timoshenko_fe`).  Support force ``-K q``, as :class:`~ematk.beam.system.Support`.

    Parameters
    ----------
    x : float
        Position [m].
    K0 : array_like (3, 3), complex, optional
        Constant part [N/m, N/rad, N m/rad by entry].
    terms : sequence of (SupportLaw, array_like (3, 3))
        Law-based parts: ``law.k(omega)`` [N/m] times a constant complex pattern ``G`` [-]
        (serialisable; analytic wherever the laws are).
    func : callable, optional
        ``func(omega) -> omega.shape + (3, 3)`` [SI], evaluated at real or complex ``omega``
        [rad/s] (not serialisable).
    dfunc : callable, optional
        Its derivative ``d func / d omega`` (default: central difference, relative step 1e-6).
    name : str
        Label.
    """

    x: float
    K0: Any = None
    terms: tuple = ()
    func: Any = None
    dfunc: Any = None
    name: str = "matrix"

    def __post_init__(self) -> None:
        x = float(self.x)
        if not np.isfinite(x):
            raise ModelError(f"MatrixSupport: parameter x must be finite, got {self.x!r}")
        object.__setattr__(self, "x", x)
        K0 = np.zeros((3, 3), complex) if self.K0 is None else _as_K3(self.K0, f"MatrixSupport {self.name!r}: K0")
        K0.setflags(write=False)
        object.__setattr__(self, "K0", K0)
        terms = []
        for item in self.terms:
            try:
                law, G = item
            except (TypeError, ValueError) as exc:
                raise ModelError(f"MatrixSupport {self.name!r}: terms must be (law, 3x3 matrix) pairs") from exc
            G = _as_K3(G, f"MatrixSupport {self.name!r}: term pattern")
            G.setflags(write=False)
            terms.append((as_law(law), G))
        object.__setattr__(self, "terms", tuple(terms))
        if self.func is not None and not callable(self.func):
            raise ModelError(f"MatrixSupport {self.name!r}: func must be callable omega -> (..., 3, 3)")

    # --- queries ------------------------------------------------------------
    @property
    def laws(self) -> tuple[SupportLaw, ...]:
        """The laws of the terms."""
        return tuple(law for law, _ in self.terms)

    @property
    def is_constant(self) -> bool:
        """No callable and only hysteretic (frequency-independent) terms."""
        return self.func is None and all(isinstance(la, HystereticLaw) for la in self.laws)

    @property
    def is_symmetric(self) -> bool:
        """Whether ``K(omega) = K(omega)^T`` (a callable is sampled at three frequencies)."""
        mats = [self.K0] + [G for _, G in self.terms]
        if self.func is not None:
            mats += list(np.asarray(self.func(np.array([1.0, 100.0 - 1.0j, 1e4])), complex))
        for M in mats:
            scale = max(float(np.abs(M).max()), 1e-300)
            if np.abs(M - M.T).max() > 1e-12 * scale:
                return False
        return True

    def matrix(self, omega: object) -> np.ndarray:
        """``K(omega)``, shape ``omega.shape + (3, 3)`` (real or complex ``omega`` [rad/s])."""
        w = _omega(omega)
        out = np.broadcast_to(self.K0, w.shape + (3, 3)).astype(complex)
        for law, G in self.terms:
            out = out + np.asarray(law.k(w))[..., None, None] * G
        if self.func is not None:
            out = out + self._func(w)
        return out

    def _func(self, w: np.ndarray) -> np.ndarray:
        val = np.asarray(self.func(w), complex)
        if val.shape != w.shape + (3, 3):
            raise ModelError(f"MatrixSupport {self.name!r}: func(omega) must have shape omega.shape + (3, 3), "
                             f"got {val.shape}")
        return val

    def dmatrix(self, omega: object) -> np.ndarray:
        """``d K / d omega`` [SI s], shape ``omega.shape + (3, 3)``."""
        w = _omega(omega)
        out = np.zeros(w.shape + (3, 3), complex)
        for law, G in self.terms:
            out = out + np.asarray(law.dk_domega(w))[..., None, None] * G
        if self.func is not None:
            if self.dfunc is not None:
                out = out + np.asarray(self.dfunc(w), complex)
            else:
                h = 1e-6 * np.maximum(np.abs(w), 1.0)
                out = out + (self._func(w + h) - self._func(w - h)) / (2 * h)[..., None, None]
        return out

    @property
    def K(self) -> np.ndarray:
        """The constant matrix when :attr:`is_constant`; otherwise :class:`ModelError` (use :meth:`matrix`)."""
        if self.is_constant:
            return self.matrix(np.zeros(1))[0]
        raise ModelError(f"support {self.name!r} at x={self.x} m is frequency-dependent: use matrix(omega) "
                         "or at(omega0)")

    @property
    def C(self) -> np.ndarray:
        """Ideal constraint rows: none (shape (0, 3))."""
        return np.zeros((0, 3))

    @property
    def n_constraints(self) -> int:
        """0."""
        return 0

    def at(self, omega0: complex) -> Support:
        """Frozen :class:`~ematk.beam.system.Support` with ``K = matrix(omega0)``."""
        return Support(self.x, self.matrix(np.array([omega0]))[0], None, self.name)

    def transposed(self) -> MatrixSupport:
        """The support with ``K(omega)^T`` (the adjoint problem's support)."""
        func = self.func
        dfunc = self.dfunc
        ft = None if func is None else (lambda w: np.swapaxes(np.asarray(func(w)), -1, -2))
        dft = None if dfunc is None else (lambda w: np.swapaxes(np.asarray(dfunc(w)), -1, -2))
        return MatrixSupport(self.x, self.K0.T, tuple((la, G.T) for la, G in self.terms), ft, dft,
                             self.name)

    def poles(self) -> np.ndarray:
        """Poles of the laws [rad/s] (a callable's are unknown)."""
        ps = [la.poles() for la in self.laws]
        return np.concatenate(ps) if ps else np.zeros(0, complex)

    def branch_cuts(self) -> tuple[BranchCut, ...]:
        """Branch cuts of the laws."""
        return tuple(c for la in self.laws for c in la.branch_cuts())

    def moved(self, x: float) -> MatrixSupport:
        """Copy at position ``x`` [m]."""
        return MatrixSupport(x, self.K0, self.terms, self.func, self.dfunc, self.name)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (complex arrays, laws as their dicts); a callable raises :class:`ModelError`."""
        if self.func is not None:
            raise ModelError(f"MatrixSupport {self.name!r}: a callable func cannot be serialised "
                             "(use K0 and law terms)")
        return {"x": self.x, "K0": np.array(self.K0),
                "terms": [{"law": la.to_dict(), "G": np.array(G)} for la, G in self.terms],
                "name": self.name}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MatrixSupport:
        """Inverse of :meth:`to_dict`."""
        terms = tuple((law_from_dict(t["law"]), np.asarray(t["G"], complex)) for t in d.get("terms", ()))
        return cls(d["x"], np.asarray(d.get("K0", np.zeros((3, 3))), complex), terms, None, None,
                   str(d.get("name", "matrix")))


def general_support(x: float, K: object = None, terms: object = (), func: object = None, name: str = "matrix"):
    """General 3x3 support on ``[u, w, rotation]`` (issue 13 item 3), constant or frequency-dependent.

    Parameters
    ----------
    x : float
        Position [m].
    K : array_like (3, 3), complex, optional
        Constant part [SI by entry]: rotational stiffness ``K[2, 2]`` [N m/rad], coupling terms,
        symmetric or not.  The rotation is ``dw/dx`` (Euler) or the section rotation ``psi``
        (Timoshenko).
    terms : sequence of (SupportLaw, array_like (3, 3))
        Frequency-dependent parts ``law.k(omega) G`` (see :class:`MatrixSupport`).
    func : callable, optional
        ``func(omega) -> omega.shape + (3, 3)`` [SI] added (not serialisable).
    name : str
        Label.

    Returns
    -------
    Support or MatrixSupport
        A plain :class:`~ematk.beam.Support` when constant (``terms`` and ``func`` empty),
        otherwise a :class:`MatrixSupport`.
    """
    if not terms and func is None:
        return Support.general(x, K, name)
    return MatrixSupport(x, K, tuple(terms), func, None, name)
