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

import numpy as np

from ..errors import ModelError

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

#: One pound-force per square inch [Pa].
PSI = 6894.757293168361
#: One inch [m].
INCH = 0.0254
#: Names of the generalised displacement components, index into ``q = [u, w, dw/dx]``.
DIRECTIONS: dict[str, int] = {"u": 0, "w": 1, "slope": 2}

_SYM_RTOL = 1e-12


@dataclass(frozen=True)
class Beam:
    """Uniform Euler-Bernoulli beam with axial (rod) motion.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    rho : float
        Mass density [kg/m^3].
    L : float
        Length [m].
    A : float
        Cross-section area [m^2].
    I : float
        Second moment of area for bending in the ``(x, w)`` plane [m^4].
    name : str
        Optional label.
    """

    E: float
    rho: float
    L: float
    A: float
    I: float  # noqa: E741 - the physical symbol
    name: str = ""

    def __post_init__(self) -> None:
        for key in ("E", "rho", "L", "A", "I"):
            value = float(getattr(self, key))
            if not np.isfinite(value) or value <= 0.0:
                raise ModelError(f"Beam.{key} must be a positive finite number, got {value!r}")
            object.__setattr__(self, key, value)

    # --- derived properties -------------------------------------------------
    @property
    def EI(self) -> float:
        """Bending stiffness ``E I`` [N m^2]."""
        return self.E * self.I

    @property
    def EA(self) -> float:
        """Axial stiffness ``E A`` [N]."""
        return self.E * self.A

    @property
    def mu(self) -> float:
        """Mass per unit length ``rho A`` [kg/m]."""
        return self.rho * self.A

    @property
    def mass_per_length(self) -> float:
        """Mass per unit length ``rho A`` [kg/m] (alias of :attr:`mu`)."""
        return self.mu

    @property
    def mass(self) -> float:
        """Total mass ``rho A L`` [kg]."""
        return self.mu * self.L

    @property
    def flexural_stiffness_scale(self) -> float:
        """``EI / L^3`` [N/m], the unit of ``kbar``."""
        return self.EI / self.L**3

    @property
    def c_axial(self) -> float:
        """Axial (bar) wave speed ``sqrt(E / rho)`` [m/s]."""
        return float(np.sqrt(self.E / self.rho))

    # --- constructors -------------------------------------------------------
    @classmethod
    def rectangular(
        cls, E: float, rho: float, L: float, width: float, thickness: float, name: str = ""
    ) -> Beam:
        """Beam of rectangular cross-section.

        Parameters
        ----------
        E : float
            Young's modulus [Pa].
        rho : float
            Mass density [kg/m^3].
        L : float
            Length [m].
        width : float
            Side parallel to the neutral axis of bending [m].
        thickness : float
            Side in the bending (``w``) direction [m]; ``I = width thickness^3 / 12``.
        name : str
            Optional label.
        """
        width = float(width)
        thickness = float(thickness)
        if width <= 0 or thickness <= 0:
            raise ModelError(f"width and thickness must be positive, got {width!r}, {thickness!r}")
        return cls(E, rho, L, width * thickness, width * thickness**3 / 12.0, name)

    @classmethod
    def paper(cls, printed: bool = False) -> Beam:
        """The steel bar of Noll, Dreyer & Singh.

        Parameters
        ----------
        printed : bool
            ``False`` (default): the imperial constants behind the printed
            digits, ``E = 30e6 psi = 206.8427 GPa``, ``L = 36 in = 0.9144 m``,
            a 2 in x 1 in bar bending through the 1 in side, ``rho = 7850``.
            They reproduce Table 2 within 0.5 Hz.  ``True``: the rounded
            values as printed, ``E = 207 GPa``, ``L = 0.914 m`` (same bar),
            which put every frequency 0.08-0.15 % high.
        """
        if printed:
            return cls.rectangular(207e9, 7850.0, 0.914, 2 * INCH, INCH, name="paper-printed")
        return cls.rectangular(30e6 * PSI, 7850.0, 36 * INCH, 2 * INCH, INCH, name="paper")

    def to_dict(self) -> dict:
        """Plain dict of the beam constants (SI)."""
        return {"E": self.E, "rho": self.rho, "L": self.L, "A": self.A, "I": self.I, "name": self.name}

    @classmethod
    def from_dict(cls, d: dict) -> Beam:
        """Inverse of :meth:`to_dict`."""
        return cls(d["E"], d["rho"], d["L"], d["A"], d["I"], str(d.get("name", "")))


def _as_matrix3(K: object, what: str) -> np.ndarray:
    arr = np.array(K, dtype=complex)
    if arr.shape != (3, 3):
        raise ModelError(f"{what} must be a 3x3 matrix acting on [u, w, dw/dx], got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{what} has non-finite entries")
    return arr


def _as_constraints(C: object) -> np.ndarray:
    if C is None:
        return np.zeros((0, 3))
    arr = np.array(C, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ModelError(f"constraint rows must have 3 columns [u, w, dw/dx], got shape {arr.shape}")
    if arr.shape[0] == 0:
        return np.zeros((0, 3))
    if not np.all(np.isfinite(arr)):
        raise ModelError("constraint rows have non-finite entries")
    # orthonormalise the rows (same constraint space, well-scaled multipliers)
    u, sv, vt = np.linalg.svd(arr, full_matrices=False)
    rank = int(np.sum(sv > 1e-12 * max(sv.max(), 1e-300)))
    if rank == 0:
        return np.zeros((0, 3))
    return vt[:rank].copy()


@dataclass(frozen=True, eq=False)
class Support:
    """A point support (spring and/or ideal constraint) at position ``x``.

    Parameters
    ----------
    x : float
        Position along the beam [m], ``0 <= x <= L``.
    K : array_like, shape (3, 3), complex
        Stiffness matrix acting on ``q = [u, w, dw/dx]`` in the global frame
        (see the module docstring) [N/m, N, N m/rad by entry].  May be
        non-symmetric (then the system is not self-adjoint).
    C : array_like, shape (m, 3), optional
        Ideal constraint rows: ``C q(x) = 0`` [-] (m = 0..3).  Stored
        orthonormalised.
    name : str
        Label, e.g. ``"inclined"``, ``"pinned"``.
    """

    x: float
    K: np.ndarray = field(default_factory=lambda: np.zeros((3, 3), complex))
    C: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    name: str = ""

    def __post_init__(self) -> None:
        x = float(self.x)
        if not np.isfinite(x):
            raise ModelError(f"support position must be finite, got {self.x!r}")
        object.__setattr__(self, "x", x)
        K = _as_matrix3(self.K, f"stiffness matrix of support {self.name!r} at x={x}")
        C = _as_constraints(self.C)
        K.setflags(write=False)
        C.setflags(write=False)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "C", C)

    # --- queries ------------------------------------------------------------
    @property
    def n_constraints(self) -> int:
        """Number of independent ideal constraints [-]."""
        return int(self.C.shape[0])

    @property
    def is_symmetric(self) -> bool:
        """Whether ``K == K^T`` (plain transpose) to rounding."""
        scale = max(float(np.abs(self.K).max()), 1e-300)
        return bool(np.abs(self.K - self.K.T).max() <= _SYM_RTOL * scale)

    def __repr__(self) -> str:
        return f"Support(x={self.x!r}, name={self.name!r}, n_constraints={self.n_constraints})"

    def moved(self, x: float) -> Support:
        """Copy of this support at position ``x`` [m]."""
        return Support(x, self.K, self.C, self.name)

    def to_dict(self) -> dict:
        """Plain dict (``K`` complex array, ``C`` float array)."""
        return {"x": self.x, "K": np.array(self.K), "C": np.array(self.C), "name": self.name}

    @classmethod
    def from_dict(cls, d: dict) -> Support:
        """Inverse of :meth:`to_dict`."""
        return cls(d["x"], d["K"], d["C"], str(d.get("name", "")))

    # --- builders -----------------------------------------------------------
    @classmethod
    def spring(cls, x: float, K: object, name: str = "spring") -> Support:
        """Elastic support with a 3x3 stiffness matrix in the global frame.

        Parameters
        ----------
        x : float
            Position [m].
        K : array_like, shape (3, 3)
            Complex stiffness on ``[u, w, dw/dx]`` (global frame) [SI].
        name : str
            Label.
        """
        return cls(x, K, None, name)

    @classmethod
    def from_paper(cls, x: float, k: object, end: str, name: str = "paper-frame") -> Support:
        """Support from a matrix written in the paper's end frame.

        Parameters
        ----------
        x : float
            Position [m].
        k : array_like, shape (3, 3)
            ``k_I`` of Eq. 5 (``end="I"``) or ``k_II`` of Eq. 6 (``end="II"``),
            acting on ``[u, w, dw/dx]`` resp. ``[u, w, -dw/dx]`` [SI].
        end : {"I", "II"}
            Which of the paper's frames ``k`` is written in.
        name : str
            Label.
        """
        k = _as_matrix3(k, "paper support matrix")
        if end == "I":
            return cls(x, k, None, name)
        if end == "II":
            D = np.diag([1.0, 1.0, -1.0])
            return cls(x, D @ k @ D, None, name)
        raise ModelError(f"end must be 'I' (Eq. 5) or 'II' (Eq. 6), got {end!r}")

    @classmethod
    def inclined(
        cls,
        kbar: float,
        R: float,
        theta_deg: float,
        gamma: float,
        beam: Beam,
        x: float,
        *,
        name: str = "inclined",
    ) -> Support:
        """Inclined viscoelastic support of Eqs. 31-33.

        The angle comes before the loss factor here, after it in
        :func:`paper_setup` (``paper_setup(kbar, R, gamma, theta_deg)``): both
        orders are kept for the existing positional callers, so pass these two
        by keyword, ``Support.inclined(kbar, R, theta_deg=..., gamma=...,
        beam=..., x=...)``, which reads the same in either function.

        Parameters
        ----------
        kbar : float
            Non-dimensional support stiffness ``k_t L^3 / (EI)`` [-].
        R : float
            Aspect ratio ``k_l / k_t`` [-].
        theta_deg : float
            Inclination angle of the ``k_l`` axis from the beam axis [deg];
            the opposing pair of Eq. 34 uses ``+theta`` and ``-theta``.
        gamma : float
            Loss factor of the support [-]: ``K (1 + i gamma)``.
        beam : Beam
            Beam supplying ``EI / L^3`` [N/m].
        x : float
            Position [m].
        name : str
            Label.
        """
        kbar = float(kbar)
        R = float(R)
        if not (np.isfinite(kbar) and np.isfinite(R)) or kbar < 0 or R < 0:
            raise ModelError(f"kbar and R must be finite and >= 0, got kbar={kbar!r}, R={R!r}")
        th = np.deg2rad(float(theta_deg))
        c, s = np.cos(th), np.sin(th)
        k_t = kbar * beam.flexural_stiffness_scale
        K = np.zeros((3, 3), complex)
        K[0, 0] = R * c * c + s * s
        K[1, 1] = R * s * s + c * c
        K[0, 1] = K[1, 0] = (R - 1.0) * s * c
        K *= k_t * (1.0 + 1j * float(gamma))
        return cls(x, K, None, name)

    @classmethod
    def free(cls, x: float) -> Support:
        """No support (a node only), at ``x`` [m]."""
        return cls(x, np.zeros((3, 3)), None, "free")

    @classmethod
    def pinned(cls, x: float, axial: bool = True) -> Support:
        """Pin at ``x`` [m]: ``w = 0`` and, if ``axial``, ``u = 0`` too."""
        rows = [[0.0, 1.0, 0.0]] + ([[1.0, 0.0, 0.0]] if axial else [])
        return cls(x, np.zeros((3, 3)), rows, "pinned" if axial else "pinned-roller")

    @classmethod
    def clamped(cls, x: float) -> Support:
        """Clamp at ``x`` [m]: ``u = w = dw/dx = 0``."""
        return cls(x, np.zeros((3, 3)), np.eye(3), "clamped")

    @classmethod
    def roller(cls, x: float, theta_deg: float = 45.0, side: int = 1) -> Support:
        """Ideal angled roller of Section 7 (Eqs. 43-46, tan theta corrected).

        Parameters
        ----------
        x : float
            Position [m].
        theta_deg : float
            Angle of the reaction (roller-surface normal) from the beam axis
            [deg].  ``90`` is an ordinary roller (``w = 0``), ``0`` an axial stop.
        side : {+1, -1}
            ``+1``: Eq. 43 (``w/u = -cot theta``, force ratio ``tan theta``),
            used at ``x = 0``; ``-1``: Eq. 46 (mirror), used at ``x = L``.
        """
        if side not in (1, -1):
            raise ModelError(f"roller side must be +1 or -1, got {side!r}")
        th = np.deg2rad(float(theta_deg))
        return cls(x, np.zeros((3, 3)), [[np.cos(th), side * np.sin(th), 0.0]], "roller")

    @classmethod
    def constraint(cls, x: float, rows: object, name: str = "constraint") -> Support:
        """General ideal constraint ``rows @ [u, w, dw/dx] = 0`` at ``x`` [m]."""
        return cls(x, np.zeros((3, 3)), rows, name)


def _merge(a: Support, b: Support) -> Support:
    C = np.vstack([a.C, b.C]) if (a.n_constraints or b.n_constraints) else None
    name = "+".join(n for n in (a.name, b.name) if n)
    return Support(a.x, a.K + b.K, C, name)


@dataclass(frozen=True, eq=False)
class BeamSystem:
    """A beam on point supports.

    Parameters
    ----------
    beam : Beam
        The beam.
    supports : sequence of Support
        Supports at positions in ``[0, L]`` [m]; supports at the same position
        are merged (stiffness added, constraints stacked).  Sorted by ``x``.
    """

    beam: Beam
    supports: tuple[Support, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.beam, Beam):
            raise ModelError(f"beam must be a Beam, got {type(self.beam).__name__}")
        sup = sorted((s for s in self.supports), key=lambda s: s.x)
        L = self.beam.L
        tol = 1e-12 * L
        merged: list[Support] = []
        for s in sup:
            if not isinstance(s, Support):
                raise ModelError(f"supports must be Support objects, got {type(s).__name__}")
            if s.x < -tol or s.x > L + tol:
                raise ModelError(f"support {s.name!r} at x={s.x} m lies outside the beam [0, {L}] m")
            if abs(s.x) <= tol:
                s = s.moved(0.0)
            elif abs(s.x - L) <= tol:
                s = s.moved(L)
            if merged and abs(merged[-1].x - s.x) <= tol:
                merged[-1] = _merge(merged[-1], s)
            else:
                merged.append(s)
        object.__setattr__(self, "supports", tuple(merged))

    @property
    def is_self_adjoint(self) -> bool:
        """Section 3.2: self-adjoint iff every support matrix is symmetric (``K = K^T``)."""
        return all(s.is_symmetric for s in self.supports)

    @property
    def positions(self) -> np.ndarray:
        """Support positions [m], sorted."""
        return np.array([s.x for s in self.supports], float)

    @property
    def max_loss_factor(self) -> float:
        """Largest ``|Im K| / |Re K|`` ratio over the support matrices [-] (0 if undamped)."""
        out = 0.0
        for s in self.supports:
            re = np.abs(s.K.real).max()
            im = np.abs(s.K.imag).max()
            if im > 0:
                out = max(out, im / re if re > 0 else np.inf)
        return float(out)

    def with_supports(self, supports: Iterable[Support]) -> BeamSystem:
        """Same beam on other supports."""
        return BeamSystem(self.beam, tuple(supports))

    def to_dict(self) -> dict:
        """Plain nested dict."""
        return {"beam": self.beam.to_dict(), "supports": [s.to_dict() for s in self.supports]}

    @classmethod
    def from_dict(cls, d: dict) -> BeamSystem:
        """Inverse of :meth:`to_dict`."""
        return cls(Beam.from_dict(d["beam"]), tuple(Support.from_dict(s) for s in d["supports"]))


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
