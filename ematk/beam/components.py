"""The parts of a beam model: :class:`Beam` (constants) and :class:`Support` (a point support's 3x3
complex stiffness on ``[u, w, dw/dx]`` or exact constraints); conventions in :mod:`ematk.beam.system`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError

__all__ = ["Beam", "Support", "PSI", "INCH", "DIRECTIONS"]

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
    def general(cls, x: float, K: object = None, name: str = "matrix") -> Support:
        """General constant 3x3 support on ``[u, w, rotation]`` (issue 13 item 3).

        Parameters
        ----------
        x : float
            Position [m].
        K : array_like (3, 3), complex, optional
            Constant matrix [SI by entry]: rotational stiffness ``K[2, 2]`` [N m/rad], coupling
            terms, symmetric or not.  The rotation is ``dw/dx`` (Euler) or the section rotation
            ``psi`` (Timoshenko).  Default zeros.
        name : str
            Label.

        Returns
        -------
        Support
            Frequency-dependent matrices: :func:`ematk.beam.general_support` /
            :class:`ematk.beam.MatrixSupport` (kept in ``beam/laws`` so that this module imports
            no law).
        """
        return cls(x, np.zeros((3, 3)) if K is None else K, None, name)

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
