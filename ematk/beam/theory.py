"""Beam theory options (Euler-Bernoulli or Timoshenko) and closed-form pinned-pinned frequencies.

:class:`BeamTheory` is a small frozen description of *which* physics the
flexural model includes; the solvers read it:

* ``shear``: shear deformation with shear coefficient ``kappa``; the shear
  stiffness is ``kappa G A`` with ``G = E / (2 (1 + nu))``;
* ``rotary_inertia``: the rotary inertia ``rho I`` of the cross-sections.

Timoshenko equations (free vibration, ``e^{+i omega t}``), with ``w`` the
transverse displacement, ``psi`` the section rotation and the shear strain
``w' - psi``::

    kappa G A (w'' - psi') + rho A omega^2 w = 0
    E I psi'' + kappa G A (w' - psi) + rho I omega^2 psi = 0

For ``kappa G -> inf`` the shear strain vanishes (``psi = w'``) and without
rotary inertia they reduce to Euler's ``E I w'''' = rho A omega^2 w``.

Pinned-pinned (``w = 0``, ``E I psi' = 0`` at both ends) the modes are
``w = sin(k x)``, ``psi = Psi cos(k x)`` with ``k = n pi / L`` exactly, and
``Omega = omega^2`` solves, with ``F = 1/(kappa G A)`` (0 without shear) and
``J = rho I`` (0 without rotary inertia)::

    F J rho A Omega^2 - (rho A + k^2 (J + rho A F E I)) Omega + E I k^4 = 0.

Both roots are physical when shear and rotary inertia are both on: the
*lower* (flexural) branch and the *upper* (shear/thickness) branch, whose
cut-off is ``omega^2 = kappa G A / (rho I)`` at ``k = 0``.  With only one of
the two effects the equation is linear and there is one branch.
References: G. R. Cowper, J. Appl. Mech. 33 (1966) 335-340 (``kappa``);
S. P. Timoshenko, Phil. Mag. 41 (1921) 744-746.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ModelError
from .components import Beam

__all__ = [
    "BeamTheory",
    "cowper_kappa_rectangle",
    "euler",
    "timoshenko",
    "shear_only",
    "rotary_only",
    "pinned_pinned_omega",
    "pinned_pinned_f_hz",
]

_NAMES = ("euler", "timoshenko")


def cowper_kappa_rectangle(nu: float) -> float:
    """Cowper's (1966) shear coefficient of a rectangular section, ``10 (1 + nu) / (12 + 11 nu)`` [-]."""
    return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)


@dataclass(frozen=True)
class BeamTheory:
    """Which flexural physics the beam model includes.

    Parameters
    ----------
    name : {"euler", "timoshenko"}
        ``"euler"``: Euler-Bernoulli (``shear`` and ``rotary_inertia`` must be
        False).  ``"timoshenko"``: any combination of the two flags (both
        False is the Euler limit, kept for studies).
    shear : bool
        Include shear deformation (``kappa G A``).
    rotary_inertia : bool
        Include the rotary inertia ``rho I``.
    kappa : float, optional
        Shear coefficient [-], ``> 0``; default Cowper's for a rectangle at
        ``nu`` (0.8497 at ``nu = 0.3``).
    nu : float
        Poisson's ratio [-], in ``(-1, 0.5)``; sets ``G = E / (2 (1 + nu))``.
    """

    name: str = "euler"
    shear: bool = False
    rotary_inertia: bool = False
    kappa: float | None = None
    nu: float = 0.3

    def __post_init__(self) -> None:
        if self.name not in _NAMES:
            raise ModelError(f"BeamTheory: parameter name must be one of {_NAMES}, got {self.name!r}")
        object.__setattr__(self, "shear", bool(self.shear))
        object.__setattr__(self, "rotary_inertia", bool(self.rotary_inertia))
        if self.name == "euler" and (self.shear or self.rotary_inertia):
            raise ModelError(
                "BeamTheory: name 'euler' excludes shear and rotary_inertia; use name='timoshenko' "
                "(or shear_only() / rotary_only())"
            )
        try:
            nu = float(self.nu)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"BeamTheory: parameter nu must be a number, got {self.nu!r}") from exc
        if not (np.isfinite(nu) and -1.0 < nu < 0.5):
            raise ModelError(f"BeamTheory: parameter nu (Poisson's ratio) must lie in (-1, 0.5), got {nu!r}")
        object.__setattr__(self, "nu", nu)
        if self.kappa is None:
            kappa = cowper_kappa_rectangle(nu)
        else:
            try:
                kappa = float(self.kappa)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"BeamTheory: parameter kappa must be a number, got {self.kappa!r}") from exc
        if not (np.isfinite(kappa) and kappa > 0.0):
            raise ModelError(f"BeamTheory: parameter kappa (shear coefficient) must be > 0, got {kappa!r}")
        object.__setattr__(self, "kappa", kappa)

    # --- derived ----------------------------------------------------------------
    @property
    def is_euler(self) -> bool:
        """Whether the theory has neither shear nor rotary inertia."""
        return not (self.shear or self.rotary_inertia)

    def G(self, E: float) -> float:
        """Shear modulus ``E / (2 (1 + nu))`` [Pa] from Young's modulus ``E`` [Pa]."""
        return float(E) / (2.0 * (1.0 + self.nu))

    def shear_stiffness(self, beam: Beam) -> float:
        """``kappa G A`` [N] (``inf`` without shear deformation)."""
        if not self.shear:
            return np.inf
        return self.kappa * self.G(beam.E) * beam.A  # type: ignore[operator]

    def shear_flexibility(self, beam: Beam) -> float:
        """``1 / (kappa G A)`` [1/N] (0 without shear deformation)."""
        return 0.0 if not self.shear else 1.0 / self.shear_stiffness(beam)

    def rotary_inertia_per_length(self, beam: Beam) -> float:
        """``rho I`` [kg m] (0 without rotary inertia)."""
        return beam.rho * beam.I if self.rotary_inertia else 0.0

    def phi(self, beam: Beam, le: float) -> float:
        """Element shear parameter ``Phi = 12 E I / (kappa G A le^2)`` [-] (0 without shear)."""
        return 12.0 * beam.EI * self.shear_flexibility(beam) / float(le) ** 2

    def to_dict(self) -> dict[str, Any]:
        """Plain dict."""
        return {"name": self.name, "shear": self.shear, "rotary_inertia": self.rotary_inertia,
                "kappa": self.kappa, "nu": self.nu}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> BeamTheory:
        """Inverse of :meth:`to_dict`."""
        return cls(str(d.get("name", "euler")), bool(d.get("shear", False)),
                   bool(d.get("rotary_inertia", False)), d.get("kappa"), d.get("nu", 0.3))

    @classmethod
    def from_name(cls, name: str, kappa: float | None = None, nu: float = 0.3) -> BeamTheory:
        """``"euler"``, ``"timoshenko"``, ``"shear"`` (shear only) or ``"rotary"`` (rotary only)."""
        table = {"euler": euler, "timoshenko": timoshenko, "shear": shear_only, "rotary": rotary_only}
        if name not in table:
            raise ModelError(f"unknown beam theory {name!r}; known: {sorted(table)}")
        return table[name](kappa=kappa, nu=nu)


def euler(kappa: float | None = None, nu: float = 0.3) -> BeamTheory:
    """Euler-Bernoulli theory (``kappa``, ``nu`` kept for a later switch)."""
    return BeamTheory("euler", False, False, kappa, nu)


def timoshenko(kappa: float | None = None, nu: float = 0.3) -> BeamTheory:
    """Full Timoshenko theory: shear deformation and rotary inertia."""
    return BeamTheory("timoshenko", True, True, kappa, nu)


def shear_only(kappa: float | None = None, nu: float = 0.3) -> BeamTheory:
    """Shear deformation without rotary inertia (a study variant)."""
    return BeamTheory("timoshenko", True, False, kappa, nu)


def rotary_only(kappa: float | None = None, nu: float = 0.3) -> BeamTheory:
    """Rotary inertia without shear deformation (Rayleigh beam, a study variant)."""
    return BeamTheory("timoshenko", False, True, kappa, nu)


def pinned_pinned_omega(beam: Beam, theory: BeamTheory, n_modes: int, branch: str = "lower") -> np.ndarray:
    """Closed-form pinned-pinned flexural natural frequencies ``omega_n`` [rad/s], ``n = 1..n_modes``.

    Parameters
    ----------
    beam : Beam
        Beam constants (``E``, ``rho``, ``A``, ``I``, ``L``).
    theory : BeamTheory
        Theory; ``G`` from its ``nu``.
    n_modes : int
        Number of wavenumbers ``k_n = n pi / L``.
    branch : {"lower", "upper", "both"}
        ``"lower"``: flexural branch; ``"upper"``: shear branch (``nan`` unless
        both shear and rotary inertia are on); ``"both"``: shape (n_modes, 2).

    Returns
    -------
    ndarray, shape (n_modes,) or (n_modes, 2)

    Notes
    -----
    The quadratic of the module docstring; the lower root is taken as
    ``2 c / (b + sqrt(b^2 - 4 a c))`` (no cancellation), so ``a = 0`` gives
    ``c / b`` exactly (Euler: ``E I k^4 / (rho A)``).
    """
    if int(n_modes) < 1:
        raise ModelError(f"n_modes must be >= 1, got {n_modes!r}")
    k = np.arange(1, int(n_modes) + 1) * np.pi / beam.L
    F = theory.shear_flexibility(beam)
    J = theory.rotary_inertia_per_length(beam)
    mu = beam.mu
    a = F * J * mu
    b = mu + k**2 * (J + mu * F * beam.EI)
    c = beam.EI * k**4
    disc = np.sqrt(b * b - 4.0 * a * c)
    lower = np.sqrt(2.0 * c / (b + disc))
    upper = np.sqrt((b + disc) / (2.0 * a)) if a > 0 else np.full_like(lower, np.nan)
    if branch == "lower":
        return lower
    if branch == "upper":
        return upper
    if branch == "both":
        return np.stack([lower, upper], axis=1)
    raise ModelError(f"branch must be 'lower', 'upper' or 'both', got {branch!r}")


def pinned_pinned_f_hz(beam: Beam, theory: BeamTheory, n_modes: int, branch: str = "lower") -> np.ndarray:
    """:func:`pinned_pinned_omega` in Hz."""
    return pinned_pinned_omega(beam, theory, n_modes, branch) / (2.0 * np.pi)
