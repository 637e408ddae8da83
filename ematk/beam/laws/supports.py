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

