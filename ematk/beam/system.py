"""Beam, supports and the supported-beam system (model definition only).

This module defines *what* is modelled; :mod:`ematk.beam.exact` (exact
boundary-value solution) and :mod:`ematk.beam.fe` (finite elements) solve it.

Coordinates and generalised displacements
-----------------------------------------
The beam lies along ``x`` in ``[0, L]``.  At any point the generalised
displacement vector is ``q(x) = [u, w, dw/dx]``: axial displacement ``u``
(positive along +x), transverse displacement ``w`` and the slope ``dw/dx``.
Time dependence is ``e^{+i omega t}``.

Support stiffness sign convention (one global frame)
----------------------------------------------------
Every :class:`Support` stores its 3x3 complex stiffness matrix ``K`` in this
*global* frame: the support applies the generalised force ``-K q(x_s)`` to the
beam, the force components being ``[axial force, transverse force, moment
conjugate to dw/dx]``.  The strain energy of the support is
``q^T K q / 2``, so ``K`` is added unchanged to the global stiffness matrix of
a finite-element model at the DOFs ``[u, w, dw/dx]`` of the node at ``x_s``.

With the section-force vector ``F(x) = [EA u', -EI w''', EI w'']`` the
variational boundary/jump condition at a support at ``x_s`` reads::

    F(x_s+) - F(x_s-) = K q(x_s) - P - C^T lambda        (*)

with ``F(0-) = F(L+) = 0``, ``P`` an external point load ``[f_u, f_w, M]`` at
``x_s`` and ``lambda`` the reactions of ideal constraints ``C q(x_s) = 0``.

* At ``x = 0`` (left end), ``(*)`` is ``[EA u', -EI w''', EI w''] = K q(0)``:
  exactly the paper's Eq. 5, so ``K = k_I``.
* At ``x = L`` (right end), ``(*)`` is ``[-EA u', EI w''', -EI w''] = K q(L)``.
  The paper's Eq. 6 writes ``[-EA u', EI w''', EI w''] = k_II [u, w, -w']``,
  i.e. ``k_II`` acts in a frame whose slope is reversed:
  ``K = D k_II D`` with ``D = diag(1, 1, -1)`` (the entries 13, 31, 23, 32
  change sign).  :meth:`Support.from_paper` converts.  For the paper's
  supports (no slope stiffness) ``K = k_II``.
* At an interior point, ``(*)`` says that the jump of axial force ``EA u'``,
  of ``-EI w'''`` and of the moment ``EI w''`` across the support equals the
  support force; ``q`` is continuous.

Inclined supports (Eqs. 31-34)
------------------------------
:meth:`Support.inclined` builds ``K = k_t (1 + i gamma) [[R c^2 + s^2,
(R - 1) s c, 0], [(R - 1) s c, R s^2 + c^2, 0], [0, 0, 0]]`` with
``c = cos(theta)``, ``s = sin(theta)`` and ``k_t = kbar EI / L^3`` (the scaling
of Eqs. 34-36 and of the definition of ``kbar``; Eq. 30's ``EI / (2 L^3)`` is a
misprint).  ``k_l = R k_t`` acts along ``e_l = [cos theta, sin theta]`` and
``k_t`` along ``e_t = [-sin theta, cos theta]`` in the ``(u, w)`` plane.
:func:`paper_setup` puts ``+theta`` at the first support and ``-theta`` at the
second (coupling ``+(R-1) k_t / 2`` at ``x = 0`` and ``-(R-1) k_t / 2`` at
``x = L`` for 45 deg: the opposing pair of Eq. 34).

Ideal supports
--------------
Ideal constraints are kept as constraints (rows ``C`` with ``C q = 0``), never
as penalty stiffness; an FE model may impose them by elimination or by a
penalty of its own.  :meth:`Support.roller` is the angled roller of Section 7:
at ``x = 0`` the displacement obeys Eq. 43, ``w/u = -cot(theta)``, and the
reaction force obeys the corrected Eq. 44, ``F_w / F_u = tan(theta)`` (the
paper prints ``tan(pi/2 - theta)``, identical at 45 deg); its reaction acts
along ``n = [cos theta, side * sin theta, 0]`` (``side = +1`` at ``x = 0``,
``-1`` at ``x = L``, Eq. 46).  Note that the ``kbar -> inf``, ``R -> 0`` limit
of :meth:`Support.inclined` at angle ``theta`` is a roller with reaction along
``e_t(theta)``, which at 45 deg is the mirror image (``w -> -w``) of Eq. 43,
as noted in NOTES.md; both have the same eigenvalues.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ModelError
from .components import DIRECTIONS, INCH, PSI, Beam, Support, _as_constraints, _as_matrix3, _merge  # noqa: F401

__all__ = [
    "Beam",
    "Support",
    "BeamSystem",
    "paper_setup",
    "ideal_setup",
    "PSI",
    "INCH",
    "DIRECTIONS",
]

_EXACT_ONLY = "exact model supports theory='euler' with constant supports; use model='fe'"


def _euler_theory() -> Any:
    from .theory import euler  # lazy: theory.py imports this module

    return euler()


def _is_law_support(s: object) -> bool:
    """Whether ``s`` is a frequency-dependent support (a :class:`~ematk.beam.laws.LawSupport` or alike)."""
    return not isinstance(s, Support) and callable(getattr(s, "matrix", None)) and hasattr(s, "x")


def needs_dsm(system: BeamSystem) -> bool:
    """Whether ``system`` is beyond the Euler exact solver (non-Euler theory, or a support that is not a
    constant :class:`Support`): the exact model then uses the dynamic stiffness method
    (:mod:`ematk.beam.dsm`)."""
    return (not system.is_euler) or any(not isinstance(s, Support) for s in system.supports)


@dataclass(frozen=True, eq=False)
class BeamSystem:
    """A beam on point supports.

    Parameters
    ----------
    beam : Beam
        The beam.
    supports : sequence of Support or LawSupport
        Supports at positions in ``[0, L]`` [m]; :class:`Support` objects at
        the same position are merged (stiffness added, constraints stacked).
        Sorted by ``x``.  A frequency-dependent
        :class:`~ematk.beam.laws.LawSupport` is kept as it is (the FE model
        evaluates ``matrix(omega)`` per line); one whose laws are all
        hysteretic (``is_constant``) is replaced by its constant
        :class:`Support` (``at(0.0)``), so every existing path is unchanged.
    theory : BeamTheory, optional
        Beam theory (:mod:`ematk.beam.theory`); default Euler-Bernoulli.  The
        FE model and the exact model honour Timoshenko theory (shear and
        rotary-inertia flags); the exact model solves it by the dynamic stiffness
        method (:mod:`ematk.beam.dsm`), the original Euler solver refuses it
        (:meth:`check_exact`).
    """

    beam: Beam
    supports: tuple[Any, ...] = ()
    theory: Any = field(default_factory=_euler_theory)

    def __post_init__(self) -> None:
        if not isinstance(self.beam, Beam):
            raise ModelError(f"beam must be a Beam, got {type(self.beam).__name__}")
        from .theory import BeamTheory

        if self.theory is None:
            object.__setattr__(self, "theory", _euler_theory())
        if not isinstance(self.theory, BeamTheory):
            raise ModelError(f"theory must be a BeamTheory, got {type(self.theory).__name__}")
        L = self.beam.L
        tol = 1e-12 * L
        items = []
        for s in self.supports:
            if _is_law_support(s):
                if bool(getattr(s, "is_constant", False)):
                    s = s.at(0.0)
            elif not isinstance(s, Support):
                raise ModelError(f"supports must be Support, LawSupport or MatrixSupport objects, got "
                                 f"{type(s).__name__}")
            items.append(s)
        sup = sorted(items, key=lambda s: s.x)
        merged: list[Any] = []
        for s in sup:
            name = getattr(s, "name", "")
            if s.x < -tol or s.x > L + tol:
                raise ModelError(f"support {name!r} at x={s.x} m lies outside the beam [0, {L}] m")
            if abs(s.x) <= tol and s.x != 0.0:
                s = s.moved(0.0)
            elif abs(s.x - L) <= tol and s.x != L:
                s = s.moved(L)
            if (merged and isinstance(s, Support) and isinstance(merged[-1], Support)
                    and abs(merged[-1].x - s.x) <= tol):
                merged[-1] = _merge(merged[-1], s)
            else:
                merged.append(s)
        object.__setattr__(self, "supports", tuple(merged))

    # --- theory and frequency dependence -----------------------------------
    @property
    def law_supports(self) -> tuple[Any, ...]:
        """The frequency-dependent supports (``LawSupport``) [-]."""
        return tuple(s for s in self.supports if _is_law_support(s))

    @property
    def is_frequency_dependent(self) -> bool:
        """Whether any support stiffness depends on frequency."""
        return bool(self.law_supports)

    @property
    def is_euler(self) -> bool:
        """Whether the beam theory is Euler-Bernoulli (no shear, no rotary inertia)."""
        return bool(self.theory.is_euler)

    def check_exact(self) -> None:
        """Raise :class:`~ematk.errors.ModelError` unless the exact solver applies.

        The exact solver (:mod:`ematk.beam.exact`) models Euler theory with
        constant support matrices; Timoshenko theory and frequency-dependent
        supports are modelled by the FE model (``model="fe"``).
        """
        if not self.is_euler or self.is_frequency_dependent:
            what = [] if self.is_euler else [f"theory={self.theory.name!r}"]
            what += [f"frequency-dependent support {s.name!r}" for s in self.law_supports]
            raise ModelError(f"{_EXACT_ONLY} (this system has {', '.join(what)})")

    def at(self, omega0: complex) -> BeamSystem:
        """Copy with every frequency-dependent support frozen at ``omega0`` [rad/s] (``LawSupport.at``)."""
        return BeamSystem(self.beam, tuple(s.at(omega0) if _is_law_support(s) else s for s in self.supports),
                          self.theory)

    @property
    def is_self_adjoint(self) -> bool:
        """Section 3.2: self-adjoint iff every support matrix is symmetric (``K = K^T``)."""
        return all(bool(getattr(s, "is_symmetric", True)) for s in self.supports)

    @property
    def positions(self) -> np.ndarray:
        """Support positions [m], sorted."""
        return np.array([s.x for s in self.supports], float)

    @property
    def max_loss_factor(self) -> float:
        """Largest ``|Im K| / |Re K|`` ratio over the support matrices [-] (0 if undamped).

        Constant supports only (raises :class:`~ematk.errors.ModelError` for a
        frequency-dependent support, whose ratio depends on frequency).
        """
        out = 0.0
        for s in self.supports:
            re = np.abs(s.K.real).max()
            im = np.abs(s.K.imag).max()
            if im > 0:
                out = max(out, im / re if re > 0 else np.inf)
        return float(out)

    def with_supports(self, supports: Iterable[Any]) -> BeamSystem:
        """Same beam (and theory) on other supports."""
        return BeamSystem(self.beam, tuple(supports), self.theory)

    def with_theory(self, theory: Any) -> BeamSystem:
        """Same beam and supports with another :class:`~ematk.beam.theory.BeamTheory`."""
        return BeamSystem(self.beam, self.supports, theory)

    def to_dict(self) -> dict:
        """Plain nested dict (``theory`` and law supports included; old dicts without them still load)."""
        sup = []
        for s in self.supports:
            d = s.to_dict()
            if type(s).__name__ == "MatrixSupport":
                d = {"matrix_support": d}
            elif _is_law_support(s):
                d = {"law_support": d}
            sup.append(d)
        return {"beam": self.beam.to_dict(), "supports": sup, "theory": self.theory.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> BeamSystem:
        """Inverse of :meth:`to_dict`."""
        from .theory import BeamTheory

        sup = []
        for s in d["supports"]:
            if "law_support" in s:
                from .laws import LawSupport

                sup.append(LawSupport.from_dict(s["law_support"]))
            elif "matrix_support" in s:
                from .laws.supports import MatrixSupport

                sup.append(MatrixSupport.from_dict(s["matrix_support"]))
            else:
                sup.append(Support.from_dict(s))
        theory = BeamTheory.from_dict(d["theory"]) if d.get("theory") is not None else None
        return cls(Beam.from_dict(d["beam"]), tuple(sup), theory)


def paper_setup(
    kbar: float,
    R: float,
    gamma: float,
    theta_deg: float = 45.0,
    *,
    x_supports: Sequence[float] | None = None,
    gamma2: float | None = None,
    beam: Beam | None = None,
) -> BeamSystem:
    """The paper's beam on an opposing pair of inclined viscoelastic supports.

    The loss factor comes before the angle here (the paper's Table 2 order),
    after it in :meth:`Support.inclined`; pass ``gamma`` and ``theta_deg`` by
    keyword to read the same in both.  ``x_supports``, ``gamma2`` and ``beam``
    are keyword-only.

    Parameters
    ----------
    kbar : float
        Non-dimensional support stiffness ``k_t L^3 / (EI)`` [-].
    R : float
        Aspect ratio ``k_l / k_t`` [-].
    gamma : float
        Loss factor of the first support (and the second unless ``gamma2``) [-].
    theta_deg : float
        Inclination [deg]: ``+theta`` at the first support, ``-theta`` at the
        second (Eq. 34 sense: coupling ``+(R-1) k_t/2`` at ``x1``,
        ``-(R-1) k_t/2`` at ``x2`` for 45 deg).
    x_supports : (float, float), optional
        Support positions ``(x1, x2)`` [m]; default ``(0, L)``.
    gamma2 : float, optional
        Loss factor of the second support [-].
    beam : Beam, optional
        Default :meth:`Beam.paper`.
    """
    beam = Beam.paper() if beam is None else beam
    x1, x2 = (0.0, beam.L) if x_supports is None else (float(x_supports[0]), float(x_supports[1]))
    g2 = gamma if gamma2 is None else gamma2
    s1 = Support.inclined(kbar, R, theta_deg=theta_deg, gamma=gamma, beam=beam, x=x1, name="inclined I")
    s2 = Support.inclined(kbar, R, theta_deg=-float(theta_deg), gamma=g2, beam=beam, x=x2, name="inclined II")
    return BeamSystem(beam, (s1, s2))


def ideal_setup(
    ends: str,
    theta_deg: float = 45.0,
    beam: Beam | None = None,
    x_supports: Sequence[float] | None = None,
) -> BeamSystem:
    """The ideal end conditions of Table 3 (and clamped).

    Parameters
    ----------
    ends : {"free", "pinned", "roller", "clamped", "pinned-roller"}
        ``"pinned"``: ``u = w = 0`` at both supports; ``"pinned-roller"``:
        ``w = 0`` only (flexure identical, axial free); ``"roller"``: the
        opposing angled rollers of Section 7 at ``theta``.
    theta_deg : float
        Roller angle [deg] (``"roller"`` only).
    beam : Beam, optional
        Default :meth:`Beam.paper`.
    x_supports : (float, float), optional
        Support positions [m]; default ``(0, L)``.
    """
    beam = Beam.paper() if beam is None else beam
    x1, x2 = (0.0, beam.L) if x_supports is None else (float(x_supports[0]), float(x_supports[1]))
    if ends == "free":
        sup: tuple[Support, ...] = (Support.free(x1), Support.free(x2))
    elif ends == "pinned":
        sup = (Support.pinned(x1), Support.pinned(x2))
    elif ends == "pinned-roller":
        sup = (Support.pinned(x1, axial=False), Support.pinned(x2, axial=False))
    elif ends == "clamped":
        sup = (Support.clamped(x1), Support.clamped(x2))
    elif ends == "roller":
        sup = (Support.roller(x1, theta_deg, 1), Support.roller(x2, theta_deg, -1))
    else:
        raise ModelError(
            f"ends must be one of 'free', 'pinned', 'pinned-roller', 'clamped', 'roller', got {ends!r}"
        )
    return BeamSystem(beam, sup)
