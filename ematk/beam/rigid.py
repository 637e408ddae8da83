"""Rigid-body model of the supported beam (paper Section 5, Eqs. 35-37).

The beam is a rigid bar of mass ``m = rho A L`` with planar rigid DOFs
``psi = [delta_u, delta_w, delta_theta]`` at the centre of gravity
``x_c = L / 2``: axial translation [m], transverse translation [m] and
rotation [rad].  The generalised displacement of the bar at ``x`` is
``q(x) = G(x) psi`` with ``G(x) = [[1, 0, 0], [0, 1, x - x_c], [0, 0, 1]]``,
so any support matrix ``K_s`` (global ``[u, w, dw/dx]`` frame, see
:mod:`ematk.beam.system`) contributes ``G^T K_s G`` and an ideal constraint
``C q = 0`` becomes ``C G psi = 0`` (eliminated exactly).  The mass matrix
is ``diag(m, m, m L^2 / 12)`` (slender bar, Eq. 35).

For the paper's opposing pair of inclined supports at the ends this reduces
to Eq. 35, with the closed form Eq. 36 (:func:`eq36_lambda2`; NOTES.md: the
``±`` order is reversed relative to the mode index, mode 1 takes the minus
root) and the eigenvectors of Eq. 37 (:func:`eq37_vectors`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ModelError
from .fe import complex_modes
from .modes_api import ModeShapes, _select_modes

__all__ = [
    "RigidModes",
    "rigid_matrices",
    "rigid_body_modes",
    "eq36_lambda2",
    "eq37_vectors",
    "eigenvalue_difference",
    "rigid_transition_kbar",
]


def _G(x: float, L: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, x - 0.5 * L], [0.0, 0.0, 1.0]])


def rigid_matrices(system: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stiffness, mass and constraint basis of the rigid bar (Eq. 35 generalised).

    Parameters
    ----------
    system : BeamSystem
        Beam and supports (any 3x3 support matrices and ideal constraints at
        any positions).

    Returns
    -------
    K : ndarray, shape (3, 3), complex
        ``sum_s G(x_s)^T K_s G(x_s)`` on ``[delta_u, delta_w, delta_theta]``
        [N/m, N, N m/rad by entry].
    M : ndarray, shape (3, 3)
        ``diag(m, m, m L^2 / 12)`` [kg, kg, kg m^2].
    T : ndarray, shape (3, n_free)
        Orthonormal basis of the rigid motions allowed by the ideal
        constraints (``np.eye(3)`` if there are none).
    """
    import scipy.linalg as sla  # lazy: importing scipy.linalg takes 0.25 s
    beam = system.beam
    L = beam.L
    m = beam.mass
    K = np.zeros((3, 3), complex)
    rows = []
    for s in system.supports:
        G = _G(s.x, L)
        K += G.T @ np.asarray(s.K) @ G
        if s.n_constraints:
            rows.append(np.asarray(s.C) @ G)
    M = np.diag([m, m, m * L * L / 12.0])
    T = np.eye(3) if not rows else sla.null_space(np.vstack(rows))
    return K, M, T


@dataclass(frozen=True)
class RigidModes:
    """Modes of the rigid-bar model.

    Attributes
    ----------
    lambda2 : ndarray, shape (n,)
        ``lambda_r^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2], sorted by real part.
    f_hz : ndarray, shape (n,)
        ``sqrt(Re lambda_r^2) / 2 pi`` [Hz] (0 for zero eigenvalues).
    eta : ndarray, shape (n,)
        ``Im / Re`` of ``lambda_r^2`` [-] (0 for a zero eigenvalue).
    psi : ndarray, shape (3, n)
        Rigid mode vectors ``[delta_u, delta_w, delta_theta]`` at the centre of
        gravity, ``psi^T M psi = 1`` (plain transpose).
    L : float
        Beam length [m] (to evaluate shapes).
    complete : bool
        Always True (a 3x3 problem is solved completely).
    """

    lambda2: np.ndarray
    f_hz: np.ndarray
    eta: np.ndarray
    psi: np.ndarray
    L: float
    complete: bool = True

    @property
    def n(self) -> int:
        """Old name of :attr:`n_modes` (alias) [-]."""
        return self.n_modes

    @property
    def n_modes(self) -> int:
        """Number of modes [-] (the :class:`~ematk.beam.modes_api.Modes` interface)."""
        return int(self.lambda2.size)

    def __len__(self) -> int:
        return self.n_modes

    @property
    def n_rigid(self) -> int:
        """Number of zero eigenvalues [-]."""
        return int(np.sum(self.lambda2 == 0))

    def to_dict(self) -> dict:
        """Plain dict of arrays for the HDF5 store."""
        return {
            "lambda2": np.array(self.lambda2),
            "f_hz": np.array(self.f_hz),
            "eta": np.array(self.eta),
            "psi": np.array(self.psi),
            "L": float(self.L),
            "complete": bool(self.complete),
        }

    @classmethod
    def from_dict(cls, d: dict) -> RigidModes:
        """Inverse of :meth:`to_dict`."""
        return cls(
            np.asarray(d["lambda2"], complex),
            np.asarray(d["f_hz"], float),
            np.asarray(d["eta"], float),
            np.asarray(d["psi"]),
            float(d["L"]),
            bool(d["complete"]),
        )

    def shapes(self, x: Any, modes: Any = None) -> ModeShapes:
        """Rigid mode shapes ``U(x)``, ``W(x)``, ``dW/dx`` at points ``x`` [m].

        Returns
        -------
        ModeShapes
            Named tuple ``(u, w, slope)`` (unpacks as ``U, W, slope``), each
            ``(n_modes, len(x))``, one row per mode:
            Axial and transverse displacement and slope per unit modal
            amplitude (layout of :meth:`ematk.beam.exact.BeamModes.shapes`).
        """
        x = np.atleast_1d(np.asarray(x, float))
        P = self.psi if modes is None else self.psi[:, np.asarray(modes)]
        U = np.broadcast_to(P[0][:, None], (P.shape[1], x.size)).copy()
        W = P[1][:, None] + P[2][:, None] * (x - 0.5 * self.L)[None, :]
        S = np.broadcast_to(P[2][:, None], (P.shape[1], x.size)).copy()
        return ModeShapes(U, W, S)


def rigid_body_modes(system: Any, *, n_modes: int | None = None, f_max: float | None = None) -> RigidModes:
    """Complex modes of the rigid-bar model of ``system`` (Section 5).

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    n_modes : int, optional
        Keep the first ``n_modes`` modes [-] (default all, at most three).
    f_max : float, optional
        Keep the modes with ``omega_r / 2 pi <= f_max`` [Hz].

    Returns
    -------
    RigidModes
        Up to three modes (fewer when ideal constraints remove rigid DOFs).
    """
    modes = _rigid_body_modes(system)
    if n_modes is None and f_max is None:
        return modes
    idx = _select_modes(modes.lambda2, n_modes, f_max)
    return RigidModes(modes.lambda2[idx], modes.f_hz[idx], modes.eta[idx], modes.psi[:, idx], modes.L)


def _rigid_body_modes(system: Any) -> RigidModes:
    """All modes of the rigid-bar model (:func:`rigid_body_modes` without a selection)."""
    K, M, T = rigid_matrices(system)
    if T.shape[1] == 0:
        z = np.zeros(0)
        return RigidModes(z.astype(complex), z, z, np.zeros((3, 0)), system.beam.L)
    Kr = T.T @ K @ T
    Mr = T.T @ M @ T
    sym = bool(np.allclose(Kr, Kr.T, rtol=1e-12, atol=1e-300))
    lam2, phi, _ = complex_modes(Kr, Mr, symmetric=sym)
    lam2 = np.array(lam2, complex)
    scale = max(float(np.abs(np.diag(Kr)).max() / np.diag(Mr).min()), 1e-300)
    zero = np.abs(lam2) <= 1e3 * np.finfo(float).eps * scale
    if not np.any(np.abs(Kr) > 0):
        zero[:] = True
    lam2[zero] = 0.0
    f_hz = np.sqrt(np.maximum(lam2.real, 0.0)) / (2 * np.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = np.where(zero, 0.0, lam2.imag / np.where(zero, 1.0, lam2.real))
    return RigidModes(lam2, f_hz, eta, T @ phi, system.beam.L)


def eq36_lambda2(kbar: float, R: float, gamma: float, beam: Any) -> np.ndarray:
    """Closed-form rigid eigenvalues of the paper's supports (Eq. 36).

    ``lambda_{1,3}^2 = 2 kbar EI (1 + i gamma) / (m L^3) (R + 1 -/+ sqrt(R^2 - R + 1))``
    and ``lambda_2^2 = kbar EI (1 + i gamma) (R + 1) / (m L^3)``; mode 1
    takes the minus root (the paper prints ``±`` in the reverse order).
    Valid for the opposing 45-degree pair at the beam ends (Eq. 34).

    Parameters
    ----------
    kbar : float
        Non-dimensional support stiffness ``k_t L^3 / (EI)`` [-].
    R : float
        Aspect ratio ``k_l / k_t`` [-].
    gamma : float
        Support loss factor [-].
    beam : Beam
        The beam (``EI``, ``m = rho A L``, ``L``).

    Returns
    -------
    ndarray, shape (3,)
        ``[lambda_1^2, lambda_2^2, lambda_3^2]`` [rad^2/s^2].
    """
    c = kbar * beam.EI * (1 + 1j * gamma) / (beam.mass * beam.L**3)
    s = np.sqrt(R * R - R + 1)
    return np.array([2 * c * (R + 1 - s), c * (R + 1), 2 * c * (R + 1 + s)])


def eq37_vectors(R: float, L: float) -> np.ndarray:
    """Rigid mode vectors of Eq. 37 (columns, mode 1 with the minus root).

    Parameters
    ----------
    R : float
        Aspect ratio ``k_l / k_t`` [-].
    L : float
        Beam length [m].

    Returns
    -------
    ndarray, shape (3, 3)
        Columns ``[delta_u, delta_w, delta_theta]`` of modes 1, 2, 3 (not
        mass-normalised; ``delta_theta = 1`` for modes 1 and 3).
    """
    s = np.sqrt(R * R - R + 1)
    v1 = [L * (1 - R) / (2 * (R + 1 - 2 * s)), 0.0, 1.0]
    v3 = [L * (1 - R) / (2 * (R + 1 + 2 * s)), 0.0, 1.0]
    return np.array([v1, [0.0, 1.0, 0.0], v3]).T


def _elastic_lambda2(system: Any, n: int, model: str, n_elements: int) -> np.ndarray:
    if model == "exact":
        from .exact import exact_modes

        return np.asarray(exact_modes(system, n_modes=n).lambda2)
    if model == "fe":
        from .fe import fe_modes

        return np.asarray(fe_modes(system, n_elements=n_elements, n_modes=n).lambda2)
    raise ModelError(f"model must be 'exact' or 'fe', got {model!r}")


def eigenvalue_difference(system: Any, mode: int, model: str = "exact", n_elements: int = 60) -> float:
    """Relative eigenvalue difference of the rigid and elastic models for one mode.

    ``|lambda_rigid - lambda_elastic| / |lambda_elastic|`` with
    ``lambda = sqrt(lambda^2)`` (the paper's eigenvalue ``omega_r (1 + i eta_r)^{1/2}``),
    for the ``mode``-th (1-based) mode of each model in frequency order.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    mode : int
        Mode index r (1-based) among the rigid modes [-].
    model : {"exact", "fe"}
        Elastic model.
    n_elements : int
        Elements of the FE model (``model="fe"``) [-].

    Returns
    -------
    float
        Relative difference [-].
    """
    rig = rigid_body_modes(system)
    if not 1 <= mode <= rig.n:
        raise ModelError(f"mode must be between 1 and {rig.n} (rigid modes of this system), got {mode}")
    el = _elastic_lambda2(system, mode, model, n_elements)
    lr = np.sqrt(rig.lambda2[mode - 1])
    le = np.sqrt(el[mode - 1])
    return float(abs(lr - le) / abs(le))


def rigid_transition_kbar(
    mode: int,
    R: float = 10.0,
    theta_deg: float = 45.0,
    gamma: float = 0.0,
    beam: Any = None,
    builder: Callable[[float], Any] | None = None,
    threshold: float = 0.10,
    kbar_range: tuple[float, float] = (1e-3, 1e5),
    model: str = "exact",
    n_elements: int = 60,
    n_grid: int = 33,
) -> float:
    """Support stiffness at which the rigid-body model departs from the elastic one (Fig. 6).

    The transition point is the smallest ``kbar`` at which the eigenvalue of
    mode ``r`` differs by ``threshold`` (10 %) between the rigid formulation
    and the elastic (exact or FE) model, found by a logarithmic scan and
    Brent's method on ``log10(kbar)``.

    Parameters
    ----------
    mode : int
        Mode index r = 1, 2 or 3 [-].
    R : float
        Aspect ratio ``k_l / k_t`` [-] (default 10, Fig. 6).
    theta_deg : float
        Inclination [deg] (default 45).
    gamma : float
        Support loss factor [-] (default 0, Fig. 6).
    beam : Beam, optional
        Default :meth:`Beam.paper`.
    builder : callable, optional
        ``builder(kbar) -> BeamSystem`` replacing the paper set-up.
    threshold : float
        Relative eigenvalue difference defining the transition [-].
    kbar_range : (float, float)
        Search interval of ``kbar`` [-].
    model : {"exact", "fe"}
        Elastic model.
    n_elements : int
        FE elements when ``model="fe"`` [-].
    n_grid : int
        Points of the logarithmic scan [-].

    Returns
    -------
    float
        ``kbar`` at the transition [-].
    """
    from scipy.optimize import brentq

    from .system import paper_setup

    if builder is None:

        def builder(k: float) -> Any:
            return paper_setup(k, R, gamma, theta_deg=theta_deg, beam=beam)

    def g(logk: float) -> float:
        return eigenvalue_difference(builder(10.0**logk), mode, model, n_elements) - threshold

    lo, hi = np.log10(kbar_range[0]), np.log10(kbar_range[1])
    grid = np.linspace(lo, hi, int(n_grid))
    prev = g(grid[0])
    if prev >= 0:
        raise ModelError(
            f"mode {mode} already differs by more than {threshold:.0%} at kbar = {kbar_range[0]}"
        )
    for a, b in zip(grid[:-1], grid[1:]):
        gb = g(b)
        if gb >= 0:
            return float(10.0 ** brentq(g, a, b, xtol=1e-10, rtol=1e-10))
        prev = gb
    raise ModelError(f"no transition of mode {mode} within kbar in {kbar_range}")


# ------------------------------------------- paper supports from scalar parameters
# The opposing pair of inclined supports (Eqs. 31-34) written directly on the translations
# (u, w), for the fast start-value search of ematk.update (200 tiny eigenproblems, no
# BeamSystem): the same matrices as rigid_matrices(paper_setup(kbar, R, 0, ...)) with
# k_t = kbar EI / L^3 (tests/update/test_rigid_start.py checks both and Eq. 36).
import math  # noqa: E402
from collections.abc import Sequence  # noqa: E402

__all__ += ["rigid_body_matrices", "rigid_body_frequencies"]


def rigid_body_matrices(
    mass: float,
    L: float,
    kt: float,
    R: float,
    theta_deg: float = 45.0,
    x_supports: Sequence[float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mass and (real) stiffness matrices of the rigid beam on two inclined supports.

    Generalises the paper's Eq. 35 to supports at any position: DOFs
    ``[delta_u, delta_w, delta_theta]`` about the centre of gravity, support
    ``j`` at ``x_j`` with the stiffness ``k_t [[k11, +-k12], [+-k12, k22]]``
    of Eqs. 31-33 on ``(u, w)`` (coupling ``+`` at the first, ``-`` at the
    second support, Eq. 34 sense), transverse displacement
    ``w = delta_w + (x_j - L/2) delta_theta``.  With ``x_supports = (0, L)``
    this is exactly Eq. 35 (loss factor omitted: the eigenvectors are real
    and ``lambda^2 = omega^2 (1 + i gamma)``).

    Parameters
    ----------
    mass : float
        Beam mass ``rho A L`` [kg].
    L : float
        Beam length [m].
    kt : float
        Support stiffness ``k_t`` [N/m].
    R : float
        Stiffness ratio ``k_l / k_t`` [-].
    theta_deg : float
        Inclination of the supports [deg].
    x_supports : (float, float), optional
        Support positions [m]; default ``(0, L)``.

    Returns
    -------
    M, K : ndarray, shape (3, 3)
        Mass [kg, kg m^2] and stiffness [N/m, N, N m] matrices.
    """
    x1, x2 = (0.0, L) if x_supports is None else (float(x_supports[0]), float(x_supports[1]))
    th = math.radians(theta_deg)
    c, s = math.cos(th), math.sin(th)
    k11 = R * c * c + s * s
    k22 = R * s * s + c * c
    k12 = (R - 1.0) * s * c
    K = np.zeros((3, 3))
    for xj, sign in ((x1, 1.0), (x2, -1.0)):
        a = xj - 0.5 * L
        T = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, a]])
        Kj = kt * np.array([[k11, sign * k12], [sign * k12, k22]])
        K += T.T @ Kj @ T
    M = np.diag([mass, mass, mass * L * L / 12.0])
    return M, K


def rigid_body_frequencies(
    mass: float,
    L: float,
    kt: float,
    R: float,
    theta_deg: float = 45.0,
    x_supports: Sequence[float] | None = None,
) -> np.ndarray:
    """Undamped rigid-body natural frequencies [Hz], increasing (Eq. 36 generalised).

    Parameters are those of :func:`rigid_body_matrices`.  For supports at the
    ends and 45 deg this reproduces Eq. 36:
    ``omega_{1,3}^2 = 2 kbar EI (R + 1 -+ sqrt(R^2 - R + 1)) / (m L^3)`` and
    ``omega_2^2 = kbar EI (R + 1) / (m L^3)``; the same frequencies as
    :func:`rigid_body_modes` of ``paper_setup(kbar, R, 0, theta_deg=theta_deg,
    x_supports=x_supports)``.

    Returns
    -------
    ndarray, shape (3,)
        ``f_r = omega_r / (2 pi)`` [Hz], increasing.
    """
    M, K = rigid_body_matrices(mass, L, kt, R, theta_deg, x_supports)
    d = 1.0 / np.sqrt(np.diag(M))
    w2 = np.linalg.eigvalsh(K * d[:, None] * d[None, :])
    return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
