"""The support laws: hysteretic, viscous, fractional Zener, generalised Maxwell and non-parametric bands
(see :mod:`ematk.beam.laws`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ...errors import ModelError
from ..components import Beam
from .base import (
    _LOSS,
    _STIFF,
    _TIME,
    BranchCut,
    ParamSpec,
    SupportLaw,
    _float_tuple,
    _omega,
    law_from_dict,
    register_law,
)


@register_law
@dataclass(frozen=True)
class HystereticLaw(SupportLaw):
    """Structural (hysteretic) damping ``k* = k0 (1 + i gamma)``, frequency-independent.

    Parameters
    ----------
    k0 : float
        Storage stiffness [N/m] (``kbar EI / L^3`` for the paper's ``k_t``).
    gamma : float
        Loss factor [-].

    Notes
    -----
    Today's model.  It is constant for every complex ``omega`` (so an
    eigen-solver sees no frequency dependence), but it is not the transform of
    a real causal kernel: reflection symmetry would need ``k0 (1 - i gamma)``
    at negative frequencies, and ``k0 (1 + i gamma sgn omega)`` is not
    Kramers-Kronig consistent.  Use it for narrow bands; use ``fractional`` or
    ``maxwell`` for a causal frequency-dependent loss.
    """

    k0: float
    gamma: float = 0.0

    name: ClassVar[str] = "hysteretic"
    params: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("k0", **_STIFF),
        ParamSpec("gamma", **_LOSS),
    )
    causal: ClassVar[bool] = False

    @classmethod
    def from_kbar(cls, kbar: float, gamma: float, beam: Beam) -> HystereticLaw:
        """``k0 = kbar EI / L^3`` [N/m] from the non-dimensional ``kbar`` [-] of the paper."""
        return cls(float(kbar) * beam.flexural_stiffness_scale, gamma)

    def k(self, omega: object) -> np.ndarray:
        z = _omega(omega)
        return np.full(z.shape, self.k0 * (1.0 + 1j * self.gamma), dtype=complex)

    def dk_domega(self, omega: object) -> np.ndarray:
        return np.zeros(_omega(omega).shape, complex)


@register_law
@dataclass(frozen=True)
class ViscousLaw(SupportLaw):
    """Spring and dashpot in parallel: ``k* = k0 + i omega c``.

    Parameters
    ----------
    k0 : float
        Stiffness [N/m].
    c : float
        Viscous damping coefficient [N s/m]; ``eta(omega) = omega c / k0``.

    Notes
    -----
    Entire in ``omega`` (no singularities), causal (kernel
    ``k0 delta(t) + c delta'(t)``).  The dashpot makes ``k*`` grow without
    bound, so an FE eigenproblem with it is quadratic, not nonlinear.
    """

    k0: float
    c: float = 0.0

    name: ClassVar[str] = "viscous"
    params: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("k0", **_STIFF),
        ParamSpec("c", unit="N s/m", lower=0.0, log=True, description="damping coefficient must be >= 0"),
    )

    def k(self, omega: object) -> np.ndarray:
        return self.k0 + 1j * self.c * _omega(omega)

    def dk_domega(self, omega: object) -> np.ndarray:
        return np.full(_omega(omega).shape, 1j * self.c, dtype=complex)


def _frac_power(omega: np.ndarray, tau: float, alpha: float) -> np.ndarray:
    """``(i omega tau)^alpha`` on the principal branch (0 at omega = 0)."""
    s = 1j * omega * tau
    nz = s != 0
    if nz.all():  # the usual case (no static line): no masked copies
        return np.exp(alpha * np.log(s))
    out = np.zeros(s.shape, complex)
    out[nz] = np.exp(alpha * np.log(s[nz]))
    return out


def fractional_eta_max(d: float, alpha: float, tau: float, gamma0: float = 0.0) -> tuple[float, float]:
    """Peak loss factor of the fractional Zener law and where it sits (closed form).

    Parameters
    ----------
    d : float
        ``k_inf / k0`` [-], ``>= 1``.
    alpha : float
        Fractional order [-], in ``(0, 1)``.
    tau : float
        Relaxation time [s].
    gamma0 : float
        Constant loss factor multiplying the law, ``(1 + i gamma0)`` [-].

    Returns
    -------
    eta_max : float
        ``eta_f = (d - 1) sin(alpha pi/2) / (2 sqrt(d) + (d + 1) cos(alpha pi/2))``,
        combined with ``gamma0`` as ``(eta_f + gamma0) / (1 - gamma0 eta_f)``
        (``inf`` if ``gamma0 eta_f >= 1``).
    omega_max : float
        ``d^{-1/(2 alpha)} / tau`` [rad/s] (unchanged by ``gamma0``, since the
        combination is increasing in ``eta_f``).

    Notes
    -----
    With ``x = (omega tau)^alpha``, ``eta_f = (d-1) x sin(a) / (1 + (d+1) x cos(a) + d x^2)``,
    ``a = alpha pi / 2``; ``d eta_f / dx = 0`` gives ``d x^2 = 1`` (Pritz 1996).
    """
    a = 0.5 * np.pi * alpha
    eta_f = (d - 1.0) * np.sin(a) / (2.0 * np.sqrt(d) + (d + 1.0) * np.cos(a))
    den = 1.0 - gamma0 * eta_f
    eta = (eta_f + gamma0) / den if den > 0 else np.inf
    return float(eta), float(d ** (-0.5 / alpha) / tau)


@register_law
@dataclass(frozen=True)
class FractionalLaw(SupportLaw):
    """Fractional-derivative Zener model (Pritz's four-parameter model).

    ``k*(omega) = k0 (1 + d z) / (1 + z) (1 + i gamma0)``, ``z = (i omega tau)^alpha``.

    Parameters
    ----------
    k0 : float
        Static (relaxed) stiffness ``k*(0)`` [N/m] (times ``1 + i gamma0``).
    d : float
        ``k_inf / k0`` [-], ``>= 1``: the high-frequency (unrelaxed) stiffness
        is ``k0 d``; ``d = 1`` is a constant (hysteretic ``gamma0``) law,
        ``d < 1`` would be a stiffness falling with frequency (non-physical).
    tau : float
        Relaxation time [s]; the loss peak is at ``omega = d^{-1/(2 alpha)} / tau``.
    alpha : float
        Fractional order [-], in ``(0, 1)``: the slope of the transition
        (``alpha -> 1``: the standard linear solid, a one-arm Maxwell law
        with ``k_1 = k0 (d - 1)``; ``alpha -> 0``: a frequency-independent law).
    gamma0 : float
        Optional constant loss factor [-] (Pritz 2003's combination with a
        hysteretic part); 0 gives the causal four-parameter model.

    Notes
    -----
    *Limits*: ``k* -> k0`` for ``omega -> 0`` and ``k* -> k0 d`` for
    ``omega -> inf`` (times ``1 + i gamma0``).  *Loss peak*:
    :func:`fractional_eta_max`, at ``(omega tau)^alpha = 1 / sqrt(d)``.

    *Branch*: ``z = exp(alpha Log(i omega tau))`` with the principal ``Log``,
    cut where ``i omega tau`` is real and ``<= 0``, i.e. on the **positive
    imaginary axis** of ``omega`` (``omega = i y``, ``y >= 0``; a branch point
    at ``omega = 0``).  On the principal sheet ``1 + z`` has no zeros
    (``z = -1`` needs ``|arg z| = pi``, but ``|arg z| < alpha pi``), so the law
    has no poles there.  Consequences under ``e^{+i omega t}``:

    * ``Im omega < 0`` (the window's ``omega - i/tau_w``): ``Re(i omega tau) > 0``,
      far from the cut, analytic (the law is causal).
    * ``Im omega > 0`` (eigenvalues ``lambda_r``): analytic except on the
      positive imaginary axis; the modes (``Re lambda > 0``) are away from it
      except near ``lambda = 0`` (rigid-body modes on soft mounts), where an
      argument-principle contour must stay at ``Re lambda >= eps > 0``.
    * Reflection ``k*(-conj(omega)) = conj(k*(omega))`` holds on this branch
      for ``gamma0 = 0``.  A ``gamma0 > 0`` factor keeps the analyticity but,
      like the hysteretic law, breaks reflection symmetry and causality
      (:attr:`causal` is then False).
    """

    k0: float
    d: float
    tau: float
    alpha: float
    gamma0: float = 0.0

    name: ClassVar[str] = "fractional"
    params: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("k0", **_STIFF),
        ParamSpec("d", unit="-", lower=1.0, log=True,
                  description="d = k_inf / k0 must be >= 1 for a physical relaxation"),
        ParamSpec("tau", **_TIME),
        ParamSpec("alpha", unit="-", lower=0.0, upper=1.0, lower_open=True, upper_open=True,
                  description="fractional order must lie in (0, 1)"),
        ParamSpec("gamma0", **_LOSS),
    )

    @property
    def causal(self) -> bool:  # type: ignore[override]
        """True for ``gamma0 = 0``; the ``(1 + i gamma0)`` factor has the hysteretic law's defect."""
        return self.gamma0 == 0.0

    @property
    def k_inf(self) -> float:
        """High-frequency storage limit ``k0 d`` [N/m] (``gamma0 = 0``)."""
        return self.k0 * self.d

    def eta_max(self) -> tuple[float, float]:
        """``(eta_max [-], omega_max [rad/s])``, closed form (:func:`fractional_eta_max`)."""
        return fractional_eta_max(self.d, self.alpha, self.tau, self.gamma0)

    def k(self, omega: object) -> np.ndarray:
        z = _frac_power(_omega(omega), self.tau, self.alpha)
        return self.k0 * (1.0 + self.d * z) / (1.0 + z) * (1.0 + 1j * self.gamma0)

    def dk_domega(self, omega: object) -> np.ndarray:
        w = _omega(omega)
        z = _frac_power(w, self.tau, self.alpha)
        out = np.zeros(w.shape, complex)
        nz = w != 0
        out[nz] = (self.k0 * (1.0 + 1j * self.gamma0) * (self.d - 1.0) * self.alpha * z[nz]
                   / (w[nz] * (1.0 + z[nz]) ** 2))
        if np.any(~nz) and self.alpha < 1.0 and self.d > 1.0:
            out[~nz] = np.inf  # d z / d omega ~ omega^(alpha-1) is unbounded at the branch point
        return out

    def branch_cuts(self) -> tuple[BranchCut, ...]:
        """The cut of ``(i omega tau)^alpha``: the ray ``omega = i y``, ``y >= 0``."""
        if self.d == 1.0:
            return ()
        return (BranchCut(0j, complex(0.0, np.inf)),)


@register_law
@dataclass(frozen=True)
class MaxwellLaw(SupportLaw):
    """Generalised Maxwell model (Prony series).

    ``k*(omega) = k0 + sum_j k_j (i omega tau_j) / (1 + i omega tau_j)``.

    Parameters
    ----------
    k0 : float
        Static (equilibrium) stiffness ``k*(0)`` [N/m].
    k_arms : tuple of float
        Arm stiffnesses ``k_j`` [N/m], ``>= 0``; ``k*(inf) = k0 + sum k_j``.
    tau_arms : tuple of float
        Arm relaxation times ``tau_j`` [s], ``> 0``, same length.

    Notes
    -----
    Each arm is a spring ``k_j`` in series with a dashpot ``c_j = k_j tau_j``;
    its loss peaks at ``omega = 1 / tau_j``.  The law is rational, causal,
    and analytic except for simple poles at ``omega = i / tau_j`` (upper half
    plane, on the positive imaginary axis, :meth:`poles`), which an
    argument-principle count of ``det Theta(lambda)`` must not enclose (or
    must subtract).  In an FE model each arm is one internal DOF per support
    direction (state augmentation): the eigenproblem stays linear in state space.
    """

    k0: float
    k_arms: tuple[float, ...] = ()
    tau_arms: tuple[float, ...] = ()

    name: ClassVar[str] = "maxwell"
    params: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("k0", **_STIFF),
        ParamSpec("k_arms", unit="N/m", lower=0.0, log=True, description="arm stiffness must be >= 0"),
        ParamSpec("tau_arms", **_TIME),
    )

    def __post_init__(self) -> None:
        for key in ("k_arms", "tau_arms"):
            object.__setattr__(self, key, _float_tuple(getattr(self, key), self.name, key))
        super().__post_init__()
        if len(self.k_arms) != len(self.tau_arms):
            raise ModelError(
                f"maxwell law: k_arms ({len(self.k_arms)}) and tau_arms ({len(self.tau_arms)}) "
                "must have the same length"
            )

    @property
    def k_inf(self) -> float:
        """High-frequency stiffness ``k0 + sum k_j`` [N/m]."""
        return self.k0 + float(sum(self.k_arms))

    def k(self, omega: object) -> np.ndarray:
        w = _omega(omega)
        out = np.full(w.shape, self.k0, dtype=complex)
        for kj, tj in zip(self.k_arms, self.tau_arms):
            s = 1j * w * tj
            out = out + kj * s / (1.0 + s)
        return out

    def dk_domega(self, omega: object) -> np.ndarray:
        w = _omega(omega)
        out = np.zeros(w.shape, complex)
        for kj, tj in zip(self.k_arms, self.tau_arms):
            out = out + kj * 1j * tj / (1.0 + 1j * w * tj) ** 2
        return out

    def poles(self) -> np.ndarray:
        """Poles ``omega = i / tau_j`` [rad/s] of the arms with ``k_j > 0``."""
        return np.array([1j / t for k, t in zip(self.k_arms, self.tau_arms) if k > 0], complex)

    def augmented(self) -> tuple[np.ndarray, np.ndarray]:
        """State augmentation: stiffness and damping on ``[q, z_1, ..., z_n]`` (one internal DOF per arm).

        Arm ``j`` is a spring ``k_j`` from ``q`` to the internal DOF ``z_j`` and
        a dashpot ``c_j = k_j tau_j`` from ``z_j`` to ground.  Eliminating the
        massless ``z`` from ``(K + i omega C) [q, z] = [f, 0]`` gives exactly
        ``k*(omega) q = f``.  In an FE model, add ``K``, ``C`` at the support
        DOF (projected on the support direction) plus ``n`` new DOFs; the
        eigenproblem ``(K - lambda^2 M + i lambda C) x = 0`` is then a linear
        (quadratic, or first-order state-space) one.

        Returns
        -------
        K : ndarray, shape (n + 1, n + 1)
            [N/m].
        C : ndarray, shape (n + 1, n + 1)
            [N s/m].
        """
        n = len(self.k_arms)
        K = np.zeros((n + 1, n + 1))
        C = np.zeros((n + 1, n + 1))
        K[0, 0] = self.k0
        for j, (kj, tj) in enumerate(zip(self.k_arms, self.tau_arms), start=1):
            K[0, 0] += kj
            K[0, j] = K[j, 0] = -kj
            K[j, j] = kj
            C[j, j] = kj * tj
        return K, C

    @classmethod
    def fit(
        cls, law: SupportLaw, f_min: float, f_max: float, arms_per_decade: float = 2.0, n_lines: int = 400
    ) -> MaxwellLaw:
        """Prony series approximating another law on ``[f_min, f_max]`` [Hz].

        Relaxation times fixed at ``1 / (2 pi f)`` for ``f`` log-spaced with
        ``arms_per_decade`` over the range (one more decade at each end);
        ``k0`` and the ``k_j`` by non-negative least squares on the relative
        error of ``k*`` at ``n_lines`` log-spaced lines.  Use it to give a
        fractional or band law a rational (state-augmentable, pole-only) form.

        Returns
        -------
        MaxwellLaw
            Arms with ``k_j = 0`` are dropped.
        """
        from scipy.optimize import nnls

        f = np.logspace(np.log10(f_min), np.log10(f_max), int(n_lines))
        w = 2 * np.pi * f
        target = law.k(w)
        fa = log_knots(f_min / 10.0, f_max * 10.0, arms_per_decade)
        tau = 1.0 / (2 * np.pi * fa)
        s = 1j * w[:, None] * tau[None, :]
        basis = np.concatenate([np.ones((w.size, 1)), s / (1.0 + s)], axis=1) / np.abs(target)[:, None]
        rhs = target / np.abs(target)
        coef, _ = nnls(np.concatenate([basis.real, basis.imag]), np.concatenate([rhs.real, rhs.imag]))
        keep = coef[1:] > 0
        return cls(float(coef[0]), tuple(coef[1:][keep]), tuple(tau[keep]))


def log_knots(f_min: float, f_max: float, per_decade: float = 3.0) -> np.ndarray:
    """Knot frequencies [Hz] evenly spaced in ``log10 f`` from ``f_min`` to ``f_max``, ``per_decade`` a decade."""
    if not (0 < f_min < f_max and np.isfinite(f_max)):
        raise ModelError(f"need 0 < f_min < f_max, got {f_min!r}, {f_max!r}")
    if per_decade <= 0:
        raise ModelError(f"per_decade must be > 0, got {per_decade!r}")
    n = max(int(np.ceil(np.log10(f_max / f_min) * per_decade)) + 1, 2)
    return np.logspace(np.log10(f_min), np.log10(f_max), n)


def natural_spline_basis(x_knots: object, x: object) -> np.ndarray:
    """Cardinal basis of the natural cubic spline through ``x_knots``, evaluated at ``x``.

    ``s(x) = B @ y`` is the natural cubic spline interpolating values ``y`` at
    the knots (interpolation is linear in ``y``).  Outside the knot range the
    basis is held at its end values (constant extrapolation).

    Parameters
    ----------
    x_knots : array_like, shape (n,)
        Increasing knot abscissae (``log10 f`` for :class:`BandsLaw`), ``n >= 2``.
    x : array_like, shape (m,)
        Evaluation abscissae.

    Returns
    -------
    ndarray, shape (m, n)
    """
    from scipy.interpolate import CubicSpline

    xk = np.asarray(x_knots, float)
    xx = np.clip(np.asarray(x, float).ravel(), xk[0], xk[-1])
    if xk.size == 2:
        t = (xx - xk[0]) / (xk[1] - xk[0])
        return np.stack([1.0 - t, t], axis=1)
    return CubicSpline(xk, np.eye(xk.size), bc_type="natural")(xx)


def second_difference_penalty(x_knots: object) -> np.ndarray:
    """Second divided-difference matrix ``D`` (n-2, n) on the knots (roughness penalty ``||D y||^2``).

    Row ``i``: ``2 / (h_i + h_{i+1}) [1/h_i, -(1/h_i + 1/h_{i+1}), 1/h_{i+1}]``
    with ``h`` the knot spacings (``[1, -2, 1] / h^2`` for even spacing).  For
    a :class:`BandsLaw` use ``x_knots = log10(f_knots)`` on ``ln k_knots`` and
    on ``eta_knots``; the regularised objective adds ``mu ||D p||^2``.
    """
    xk = np.asarray(x_knots, float).ravel()
    n = xk.size
    if n < 3:
        return np.zeros((0, n))
    h = np.diff(xk)
    D = np.zeros((n - 2, n))
    rows = np.arange(n - 2)
    scale = 2.0 / (h[:-1] + h[1:])
    D[rows, rows] = scale / h[:-1]
    D[rows, rows + 1] = -scale * (1.0 / h[:-1] + 1.0 / h[1:])
    D[rows, rows + 2] = scale / h[1:]
    return D


@register_law
@dataclass(frozen=True)
class BandsLaw(SupportLaw):
    """Non-parametric law: storage stiffness and loss factor smooth in ``log f``.

    ``k*(omega) = k'(f) (1 + i sgn(Re omega) eta(f))`` with ``f = |Re omega| / 2 pi``,
    ``ln k'(f)`` and ``eta(f)`` natural cubic splines in ``log10 f`` through
    the knots, held constant outside ``[f_knots[0], f_knots[-1]]``;
    ``eta`` is clipped at 0 where the spline undershoots.

    Parameters
    ----------
    f_knots : tuple of float
        Knot frequencies [Hz], strictly increasing (a few per decade,
        :func:`log_knots`); fixed in an identification.
    k_knots : tuple of float
        Storage stiffness at the knots [N/m], ``> 0``.
    eta_knots : tuple of float
        Loss factor at the knots [-], ``>= 0``.

    Notes
    -----
    Defined on the real axis only; at complex ``omega`` it is evaluated at
    ``Re omega`` (frozen-frequency continuation).  This is **not analytic**
    (it does not satisfy Cauchy-Riemann; :attr:`analytic` is False) and not
    causal.  Consequences: (i) the exponential-window FRF at ``omega - i/tau_w``
    uses the stiffness of line ``omega``, which is what the windowed
    *measurement* of a mount that follows no law sees to first order in
    ``1/(omega tau_w)``; (ii) an eigenvalue ``lambda`` is a fixed point of
    ``det Theta(lambda; k*(Re lambda)) = 0`` and the argument principle does
    not apply to it (count with a frozen-frequency law instead, e.g. a
    hysteretic one at each mode's frequency, then iterate).  Reflection
    symmetry ``k*(-conj omega) = conj k*(omega)`` is kept by the ``sgn``.
    Identification: :meth:`to_vector` is ``[k_knots..., eta_knots...]``
    (log scale for ``k``); :meth:`penalty` gives the roughness matrix.
    """

    f_knots: tuple[float, ...]
    k_knots: tuple[float, ...]
    eta_knots: tuple[float, ...]

    name: ClassVar[str] = "bands"
    params: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("f_knots", unit="Hz", lower=0.0, lower_open=True, log=True, fixed=True,
                  description="knot frequency must be > 0"),
        ParamSpec("k_knots", unit="N/m", lower=0.0, lower_open=True, log=True,
                  description="storage stiffness must be > 0 (its log is splined)"),
        ParamSpec("eta_knots", **_LOSS),
    )
    analytic: ClassVar[bool] = False
    causal: ClassVar[bool] = False

    def __post_init__(self) -> None:
        for key in ("f_knots", "k_knots", "eta_knots"):
            object.__setattr__(self, key, _float_tuple(getattr(self, key), self.name, key))
        super().__post_init__()
        n = len(self.f_knots)
        if n < 2:
            raise ModelError(f"bands law: parameter f_knots needs at least 2 knots, got {n}")
        if len(self.k_knots) != n or len(self.eta_knots) != n:
            raise ModelError(
                f"bands law: k_knots ({len(self.k_knots)}) and eta_knots ({len(self.eta_knots)}) "
                f"must have one value per knot ({n})"
            )
        if np.any(np.diff(self.f_knots) <= 0):
            raise ModelError("bands law: parameter f_knots must be strictly increasing")

    @classmethod
    def from_curves(
        cls,
        f_knots: object,
        storage: Callable[[np.ndarray], np.ndarray],
        eta: Callable[[np.ndarray], np.ndarray],
    ) -> BandsLaw:
        """Sample callables ``storage(f_hz) -> k' [N/m]`` and ``eta(f_hz) -> [-]`` at the knots [Hz]."""
        f = np.asarray(f_knots, float)
        return cls(tuple(f), tuple(np.asarray(storage(f), float)), tuple(np.asarray(eta(f), float)))

    @classmethod
    def from_law(cls, law: SupportLaw, f_knots: object) -> BandsLaw:
        """Sample another law's ``k'`` and ``eta`` at the knots [Hz]."""
        f = np.asarray(f_knots, float)
        kk = law.k(2 * np.pi * f)
        return cls(tuple(f), tuple(kk.real), tuple(np.maximum(kk.imag / kk.real, 0.0)))

    def penalty(self) -> np.ndarray:
        """Second divided-difference matrix on ``log10 f_knots`` (:func:`second_difference_penalty`)."""
        return second_difference_penalty(np.log10(self.f_knots))

    def _curves(self, omega: object) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        w = _omega(omega)
        re = w.real.ravel()
        f = np.abs(re) / (2 * np.pi)
        x = np.log10(np.maximum(f, np.finfo(float).tiny))
        B = natural_spline_basis(np.log10(self.f_knots), x)
        ks = np.exp(B @ np.log(self.k_knots))
        eta = np.maximum(B @ np.asarray(self.eta_knots), 0.0)
        return w, re, ks, eta

    def k(self, omega: object) -> np.ndarray:
        w, re, ks, eta = self._curves(omega)
        return (ks * (1.0 + 1j * np.sign(re) * eta)).reshape(w.shape)

    def dk_domega(self, omega: object) -> np.ndarray:
        """Derivative along the real axis, ``d k* / d (Re omega)`` (the law is not analytic)."""
        w = _omega(omega)
        h = 1e-6 * np.maximum(np.abs(w.real), 1.0)
        return (self.k(w + h) - self.k(w - h)) / (2 * h)


@dataclass(frozen=True)
class ContinuedBandsLaw(BandsLaw):
    """A :class:`BandsLaw` continued off the real axis to first order: ``k(omega) = k_b(Re omega) + i Im(omega) k_b'(Re omega)``.

    ``k_b`` is the bands curve on the real axis and ``k_b'`` its derivative
    there (central difference).  For ``omega = omega_r - i/tau_w`` (an
    exponential window's complex frequency) this is the Taylor expansion of an
    analytic (causal) mount's ``k(omega_r - i/tau_w)`` to first order in
    ``1/(omega_r tau_w)``: the frozen continuation ``k_b(Re omega)`` of
    :class:`BandsLaw` misses ``-(i/tau_w) k_b'``, whose imaginary part shifts
    the loss factor the windowed data show by ``-(1/(omega tau_w)) d ln k'/d ln omega``
    (measured: about -1 % of eta at 100 Hz for a Maxwell mount with tau_w = 0.2 s, which
    took the 95 % intervals of eta at 100 Hz to 9 of 14 draws).  Same name, parameters,
    knots and real-axis values as :class:`BandsLaw` (it serialises as ``"bands"``; the
    identification model, :class:`ematk.update.IsolatorBuilder`, uses it); still not
    analytic beyond first order.
    """

    def k(self, omega: object) -> np.ndarray:
        w = _omega(omega)
        re = np.ascontiguousarray(w.real)
        k0 = BandsLaw.k(self, re)
        im = w.imag
        if not np.any(im):
            return k0.reshape(w.shape)
        h = 1e-6 * np.maximum(np.abs(re), 1.0)
        dk = (BandsLaw.k(self, re + h) - BandsLaw.k(self, re - h)) / (2 * h)
        return (k0 + 1j * im * dk).reshape(w.shape)


# ---------------------------------------------------------------------------
# User-facing curves
# ---------------------------------------------------------------------------

def as_law(law: SupportLaw | dict | float | complex) -> SupportLaw:
    """Coerce: a law as is, a dict by :func:`law_from_dict`, a number ``k`` as hysteretic.

    A complex number ``k' + i k''`` becomes ``HystereticLaw(k', k''/k')``.
    """
    if isinstance(law, SupportLaw):
        return law
    if isinstance(law, dict):
        return law_from_dict(law)
    if isinstance(law, (int, float, complex, np.number)):
        c = complex(law)
        if c.real == 0.0 and c.imag != 0.0:
            raise ModelError(f"a purely imaginary stiffness {c!r} has no hysteretic form")
        return HystereticLaw(c.real, c.imag / c.real if c.real else 0.0)
    raise ModelError(f"cannot make a support law from {type(law).__name__}")
