"""Support laws: complex stiffness ``k*(omega)`` of one support direction.

A *support law* is a small frozen object that gives the complex (dynamic)
stiffness of one direction of a point support as a function of the angular
frequency, ``k*(omega) = k'(omega) + i k''(omega)`` [N/m for a translation,
N m/rad for a rotation].  The convention is ematk's: time dependence
``e^{+i omega t}``, the support force is ``-k* q`` and a passive support has
``k'' >= 0`` for ``omega > 0``.  The loss factor is ``eta = k'' / k'``.

Every law

* lists its parameters with unit, physical bounds and a log-scale flag
  (:attr:`SupportLaw.params`, :meth:`SupportLaw.bounds`), validated at
  construction (a :class:`~ematk.errors.ModelError` naming the parameter);
* evaluates ``k(omega)`` vectorised for real **or complex** ``omega`` (the
  direct FRF with an exponential window evaluates at ``omega - i/tau_w``; an
  eigen-solver at the complex eigenvalue ``lambda`` with ``Im lambda > 0``);
  :meth:`SupportLaw.dk_domega` gives the derivative for Newton iterations;
* reports its singularities in the ``omega`` plane (:meth:`SupportLaw.poles`,
  :meth:`SupportLaw.branch_cuts`, :func:`singularity_distance`) so that an
  argument-principle contour can avoid them;
* round-trips through :meth:`SupportLaw.to_dict` / :func:`law_from_dict`
  and flattens to a parameter vector for identification
  (:meth:`SupportLaw.to_vector`, :meth:`SupportLaw.with_vector`).

Causality and analyticity under ``e^{+i omega t}``
-------------------------------------------------
A causal relaxation kernel ``h(t)`` (zero for ``t < 0``) has the transform
``k*(omega) = int_0^inf h(t) e^{-i omega t} dt``, which is analytic in the
*lower* half plane ``Im omega < 0``: the exponential window's
``omega - i/tau_w`` lies there, so a causal law is always regular where the
windowed FRF evaluates it.  Singularities of causal laws lie in the *upper*
half plane, the same half plane as the physical poles ``lambda_r``
(``Im lambda_r > 0``): a Maxwell arm has a pole at ``omega = i / tau_j``, the
fractional law a branch cut on the positive imaginary axis.  A real kernel
also gives ``k*(-conj(omega)) = conj(k*(omega))`` (reflection symmetry in the
imaginary axis).

Laws (registry :data:`LAWS`, :func:`get_law`, :func:`register_law`)
--------------------------------------------------------------------
``hysteretic``  ``k0 (1 + i gamma)``, constant (today's model).  Constant in
                the whole complex plane, hence trivially analytic, but *not*
                causal: a real kernel would need ``k0 (1 - i gamma)`` at
                negative frequencies, and the causal version
                ``k0 (1 + i gamma sgn omega)`` violates Kramers-Kronig (its
                Hilbert transform diverges logarithmically).
``viscous``     ``k0 + i omega c`` (spring + dashpot in parallel), entire.
``fractional``  Pritz's four-parameter fractional-derivative Zener model
                ``k0 (1 + d z) / (1 + z)``, ``z = (i omega tau)^alpha``,
                optionally times ``(1 + i gamma0)``; see :class:`FractionalLaw`.
``maxwell``     generalised Maxwell (Prony series)
                ``k0 + sum_j k_j (i omega tau_j) / (1 + i omega tau_j)``.
``bands``       non-parametric ``k'(f)``, ``eta(f)``: natural cubic splines of
                ``ln k'`` and of ``eta`` in ``log10 f``; not analytic (see
                :class:`BandsLaw`).

User-facing curves: :func:`kbar_curve` (``Re k* L^3 / EI``), :func:`eta_curve`,
:func:`k_magnitude`, the ISO 10846-style :func:`third_octave_centres` and
:func:`stiffness_levels` (``L_k = 20 lg(|k| / 1 N/m)`` dB).

Support matrices: :func:`support_matrices` turns a transverse law, a ratio
``R`` (or a longitudinal law) and an angle into the 3x3 complex matrices on
``[u, w, dw/dx]`` of :mod:`ematk.beam.system` at every ``omega``;
:class:`LawSupport` is a frequency-dependent point support built on it.
References: T. Pritz, J. Sound Vib. 195 (1996) 103-115 and 265 (2003) 935-952.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from ..errors import ModelError
from .system import Beam, Support

__all__ = [
    "ParamSpec",
    "BranchCut",
    "SupportLaw",
    "HystereticLaw",
    "ViscousLaw",
    "FractionalLaw",
    "MaxwellLaw",
    "BandsLaw",
    "LAWS",
    "register_law",
    "get_law",
    "law_from_dict",
    "as_law",
    "singularity_distance",
    "poles_inside",
    "fractional_eta_max",
    "log_knots",
    "natural_spline_basis",
    "second_difference_penalty",
    "kbar_curve",
    "eta_curve",
    "k_magnitude",
    "third_octave_centres",
    "third_octave_edges",
    "stiffness_levels",
    "support_matrices",
    "LawSupport",
    "law_setup",
]


# ---------------------------------------------------------------------------
# Parameter specifications and singularity descriptions
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a support law.

    Parameters
    ----------
    name : str
        Attribute name on the law.
    unit : str
        SI unit (``"N/m"``, ``"N s/m"``, ``"s"``, ``"Hz"``, ``"-"``).
    lower, upper : float
        Physical bounds; validation and the default identification bounds.
    log : bool
        Whether an identification should work with ``log(value)`` (positive
        scale parameters such as stiffnesses and times); a ``lower`` of 0 then
        means "positive".
    lower_open, upper_open : bool
        Whether the bound itself is excluded.
    fixed : bool
        Structural, not identified (e.g. the knot frequencies of ``bands``).
    description : str
        One line of meaning.
    """

    name: str
    unit: str
    lower: float = 0.0
    upper: float = np.inf
    log: bool = False
    lower_open: bool = False
    upper_open: bool = False
    fixed: bool = False
    description: str = ""

    def check(self, value: object, label: str, law: str) -> float:
        """Validated ``float(value)``; :class:`ModelError` naming ``label`` otherwise."""
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError) as exc:
            raise ModelError(f"{law} law: parameter {label} must be a real number, got {value!r}") from exc
        if not np.isfinite(v):
            raise ModelError(f"{law} law: parameter {label} must be finite, got {v!r}")
        lo_bad = v <= self.lower if self.lower_open else v < self.lower
        hi_bad = v >= self.upper if self.upper_open else v > self.upper
        if lo_bad or hi_bad:
            lb = "(" if self.lower_open else "["
            ub = ")" if self.upper_open else "]"
            raise ModelError(
                f"{law} law: parameter {label} = {v!r} [{self.unit}] is outside its physical range "
                f"{lb}{self.lower}, {self.upper}{ub} ({self.description})"
            )
        return v


@dataclass(frozen=True)
class BranchCut:
    """A branch cut of a law in the complex ``omega`` plane: the segment or ray ``start -> end``.

    ``end`` may be infinite (``complex(0, inf)``: the ray from ``start`` along
    ``+i``).  Values [rad/s].
    """

    start: complex
    end: complex

    def distance(self, omega: object) -> np.ndarray:
        """Distance [rad/s] of the points ``omega`` from the cut."""
        z = np.asarray(omega, dtype=complex)
        a = complex(self.start)
        if np.isinf(self.end.real) or np.isinf(self.end.imag):
            d = complex(np.sign(self.end.real) if np.isinf(self.end.real) else 0.0,
                        np.sign(self.end.imag) if np.isinf(self.end.imag) else 0.0)
            d /= abs(d)
            t = np.maximum(((z - a) * np.conj(d)).real, 0.0)
        else:
            span = complex(self.end) - a
            length = abs(span)
            d = span / length if length > 0 else 1.0 + 0j
            t = np.clip(((z - a) * np.conj(d)).real, 0.0, length)
        return np.abs(z - a - t * d)


# ---------------------------------------------------------------------------
# Base class and registry
# ---------------------------------------------------------------------------
class SupportLaw:
    """Base class of the support laws (subclasses are frozen dataclasses).

    Class attributes
    ----------------
    name : str
        Registry key.
    params : tuple of ParamSpec
        The parameters, in the order of :meth:`to_vector`.  A parameter whose
        value is a tuple (Maxwell arms, band knots) is validated element-wise.
    analytic : bool
        Whether ``k(omega)`` is an analytic function of complex ``omega`` away
        from :meth:`poles` and :meth:`branch_cuts`.
    causal : bool
        Whether ``k*`` is the transform of a real causal kernel (analytic for
        ``Im omega < 0``, reflection-symmetric, Kramers-Kronig consistent).
    """

    name: ClassVar[str] = ""
    params: ClassVar[tuple[ParamSpec, ...]] = ()
    analytic: ClassVar[bool] = True
    causal: ClassVar[bool] = True

    def __post_init__(self) -> None:
        for spec in self.params:
            value = getattr(self, spec.name)
            if isinstance(value, (tuple, list, np.ndarray)):
                checked: Any = tuple(
                    spec.check(v, f"{spec.name}[{j}]", self.name) for j, v in enumerate(np.ravel(value))
                )
            else:
                checked = spec.check(value, spec.name, self.name)
            object.__setattr__(self, spec.name, checked)

    # --- evaluation -----------------------------------------------------------
    def k(self, omega: object) -> np.ndarray:
        """Complex stiffness ``k*(omega)`` [N/m or N m/rad].

        Parameters
        ----------
        omega : array_like, real or complex
            Angular frequency [rad/s]; any shape.

        Returns
        -------
        ndarray, complex, same shape as ``omega``
        """
        raise NotImplementedError

    def dk_domega(self, omega: object) -> np.ndarray:
        """Derivative ``d k* / d omega`` [N s/m] at real or complex ``omega`` [rad/s]."""
        raise NotImplementedError

    def storage(self, omega: object) -> np.ndarray:
        """Storage stiffness ``Re k*`` [N/m] at ``omega`` [rad/s]."""
        return self.k(omega).real

    def loss_factor(self, omega: object) -> np.ndarray:
        """Loss factor ``Im k* / Re k*`` [-] at ``omega`` [rad/s]."""
        kk = self.k(omega)
        return kk.imag / kk.real

    def static(self) -> float:
        """``Re k*(0)`` [N/m]."""
        return float(self.k(np.array([0.0])).real[0])

    # --- singularities ----------------------------------------------------------
    def poles(self) -> np.ndarray:
        """Poles of ``k*`` in the ``omega`` plane [rad/s] (empty by default)."""
        return np.zeros(0, complex)

    def branch_cuts(self) -> tuple[BranchCut, ...]:
        """Branch cuts of ``k*`` in the ``omega`` plane (empty by default)."""
        return ()

    # --- parameters ---------------------------------------------------------------
    def param_dict(self) -> dict[str, Any]:
        """Parameter values by name (tuples as tuples)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """Plain dict ``{"law": name, <parameter>: value, ...}`` (tuples as lists)."""
        out: dict[str, Any] = {"law": self.name}
        for key, value in self.param_dict().items():
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SupportLaw:
        """Inverse of :meth:`to_dict` (the ``"law"`` key must match, if present)."""
        name = d.get("law", cls.name)
        if name != cls.name:
            raise ModelError(f"dict describes law {name!r}, not {cls.name!r}")
        names = {f.name for f in fields(cls)}  # type: ignore[arg-type]
        unknown = set(d) - names - {"law"}
        if unknown:
            raise ModelError(f"{cls.name} law: unknown parameter(s) {sorted(unknown)}")
        kwargs = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items() if k != "law"}
        return cls(**kwargs)

    def _free_specs(self) -> list[tuple[ParamSpec, int | None]]:
        out: list[tuple[ParamSpec, int | None]] = []
        for spec in self.params:
            if spec.fixed:
                continue
            value = getattr(self, spec.name)
            if isinstance(value, tuple):
                out.extend((spec, j) for j in range(len(value)))
            else:
                out.append((spec, None))
        return out

    def vector_names(self) -> list[str]:
        """Names of the identifiable parameters in :meth:`to_vector` order (``k_arms[0]``, ...)."""
        return [s.name if j is None else f"{s.name}[{j}]" for s, j in self._free_specs()]

    def to_vector(self) -> np.ndarray:
        """Identifiable parameters as a flat float vector (fixed ones, e.g. knot frequencies, left out)."""
        out = []
        for spec, j in self._free_specs():
            value = getattr(self, spec.name)
            out.append(value if j is None else value[j])
        return np.array(out, float)

    def with_vector(self, vector: object) -> SupportLaw:
        """Copy with the identifiable parameters replaced from ``vector`` (validated)."""
        vec = np.asarray(vector, float).ravel()
        specs = self._free_specs()
        if vec.size != len(specs):
            raise ModelError(f"{self.name} law: expected {len(specs)} parameters, got {vec.size}")
        values = self.param_dict()
        lists = {k: list(v) for k, v in values.items() if isinstance(v, tuple)}
        for (spec, j), v in zip(specs, vec):
            if j is None:
                values[spec.name] = float(v)
            else:
                lists[spec.name][j] = float(v)
        for key, lst in lists.items():
            values[key] = tuple(lst)
        return type(self)(**values)

    def bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Physical ``(lower, upper, log)`` arrays aligned with :meth:`to_vector`."""
        specs = self._free_specs()
        lo = np.array([s.lower for s, _ in specs], float)
        hi = np.array([s.upper for s, _ in specs], float)
        lg = np.array([s.log for s, _ in specs], bool)
        return lo, hi, lg


#: The registry of support laws: name -> class.
LAWS: dict[str, type[SupportLaw]] = {}


def register_law(cls: type[SupportLaw]) -> type[SupportLaw]:
    """Class decorator: add a :class:`SupportLaw` subclass to :data:`LAWS` under ``cls.name``.

    A new law subclasses :class:`SupportLaw` as a frozen dataclass, lists its
    :class:`ParamSpec` in ``params``, implements ``k`` and ``dk_domega`` (and
    ``poles`` / ``branch_cuts`` if it has singularities), and is decorated
    with ``@register_law``.
    """
    if not (isinstance(cls, type) and issubclass(cls, SupportLaw)):
        raise ModelError(f"register_law needs a SupportLaw subclass, got {cls!r}")
    if not cls.name:
        raise ModelError(f"support law class {cls.__name__} has no name")
    if cls.name in LAWS and LAWS[cls.name] is not cls:
        raise ModelError(f"a support law named {cls.name!r} is already registered ({LAWS[cls.name].__name__})")
    LAWS[cls.name] = cls
    return cls


def get_law(name: str) -> type[SupportLaw]:
    """The law class registered as ``name``; :class:`ModelError` listing the known ones otherwise."""
    try:
        return LAWS[name]
    except KeyError:
        raise ModelError(f"unknown support law {name!r}; known: {sorted(LAWS)}") from None


def law_from_dict(d: dict[str, Any]) -> SupportLaw:
    """Law from :meth:`SupportLaw.to_dict` output (dispatch on ``d["law"]``)."""
    if "law" not in d:
        raise ModelError("a support-law dict needs a 'law' key naming the law")
    return get_law(d["law"]).from_dict(d)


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


def singularity_distance(law: SupportLaw, omega: object) -> np.ndarray:
    """Distance [rad/s] from each ``omega`` to the nearest pole or branch cut of ``law``.

    ``inf`` for a law without singularities.  An argument-principle contour
    for ``det Theta(lambda)`` must keep this positive (by a margin) along its
    whole path, and count enclosed poles of the laws separately.
    """
    z = np.asarray(omega, dtype=complex)
    dist = np.full(z.shape, np.inf)
    for p in law.poles():
        dist = np.minimum(dist, np.abs(z - p))
    for cut in law.branch_cuts():
        dist = np.minimum(dist, cut.distance(z))
    return dist


def poles_inside(law: SupportLaw, contour: object) -> np.ndarray:
    """Poles of ``law`` enclosed by a closed polygonal contour in the ``omega`` plane.

    The argument principle applied to ``det Theta(lambda)`` counts zeros minus
    poles; every enclosed pole of a support law is a pole of ``det Theta``
    (of the order of its multiplicity in the support matrix), to be added back.

    Parameters
    ----------
    contour : array_like, complex, shape (n,)
        Vertices [rad/s] in order (closed implicitly).

    Returns
    -------
    ndarray, complex
        The enclosed poles (winding number non-zero).
    """
    z = np.asarray(contour, complex).ravel()
    poles = law.poles()
    if poles.size == 0 or z.size < 3:
        return np.zeros(0, complex)
    zz = np.append(z, z[0])
    d = zz[None, :] - poles[:, None]
    wind = np.angle(d[:, 1:] / d[:, :-1]).sum(axis=1) / (2 * np.pi)
    return poles[np.abs(np.rint(wind)) > 0]


def _float_tuple(value: object, law: str, key: str) -> tuple[float, ...]:
    try:
        arr = np.atleast_1d(np.asarray(value, float))
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{law} law: parameter {key} must be a sequence of numbers, got {value!r}") from exc
    if arr.ndim != 1:
        raise ModelError(f"{law} law: parameter {key} must be one-dimensional, got shape {arr.shape}")
    return tuple(arr.tolist())


def _omega(omega: object) -> np.ndarray:
    z = np.asarray(omega)
    if not (np.issubdtype(z.dtype, np.number) or z.dtype == bool):
        raise ModelError(f"omega must be numeric, got dtype {z.dtype}")
    return z.astype(complex)


_STIFF = dict(unit="N/m", lower=0.0, log=True, description="storage stiffness must be >= 0")
_LOSS = dict(unit="-", lower=0.0, description="loss factor must be >= 0")
_TIME = dict(unit="s", lower=0.0, lower_open=True, log=True, description="time constant must be > 0")


# ---------------------------------------------------------------------------
# Laws
# ---------------------------------------------------------------------------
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
    out = np.zeros(s.shape, complex)
    nz = s != 0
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


# ---------------------------------------------------------------------------
# User-facing curves
# ---------------------------------------------------------------------------
def _omega_of(f_hz: object) -> np.ndarray:
    return 2.0 * np.pi * np.asarray(f_hz, float)


def kbar_curve(law: SupportLaw, f_hz: object, beam: Beam) -> np.ndarray:
    """Non-dimensional storage stiffness ``kbar(f) = Re k*(2 pi f) L^3 / (EI)`` [-].

    Parameters
    ----------
    law : SupportLaw
        Transverse support law.
    f_hz : array_like
        Frequencies [Hz].
    beam : Beam
        Supplies ``EI / L^3`` [N/m].
    """
    return law.k(_omega_of(f_hz)).real / beam.flexural_stiffness_scale


def eta_curve(law: SupportLaw, f_hz: object) -> np.ndarray:
    """Loss factor ``eta(f) = Im k* / Re k*`` [-] at frequencies ``f_hz`` [Hz]."""
    kk = law.k(_omega_of(f_hz))
    return kk.imag / kk.real


def k_magnitude(law: SupportLaw, f_hz: object) -> np.ndarray:
    """``|k*(2 pi f)|`` [N/m] at frequencies ``f_hz`` [Hz]."""
    return np.abs(law.k(_omega_of(f_hz)))


def third_octave_centres(f_min: float, f_max: float) -> np.ndarray:
    """Exact base-10 one-third-octave mid-band frequencies in ``[f_min, f_max]`` [Hz].

    IEC 61260-1: ``f_m = 1000 * 10^(x/10)`` Hz for integer ``x`` (the nominal
    labels 100, 125, 160, ... Hz are rounded versions of these).
    """
    if not (0 < f_min <= f_max and np.isfinite(f_max)):
        raise ModelError(f"need 0 < f_min <= f_max, got {f_min!r}, {f_max!r}")
    x0 = int(np.ceil(10 * np.log10(f_min / 1000.0) - 1e-9))
    x1 = int(np.floor(10 * np.log10(f_max / 1000.0) + 1e-9))
    return 1000.0 * 10.0 ** (np.arange(x0, x1 + 1) / 10.0)


def third_octave_edges(centres: object) -> tuple[np.ndarray, np.ndarray]:
    """Band edges ``f_m 10^(-1/20)``, ``f_m 10^(+1/20)`` [Hz] (base-10, IEC 61260-1)."""
    c = np.asarray(centres, float)
    g = 10.0 ** (1.0 / 20.0)
    return c / g, c * g


def stiffness_levels(
    law: SupportLaw, f_min: float, f_max: float, average: str = "power", n_per_band: int = 32
) -> tuple[np.ndarray, np.ndarray]:
    """ISO 10846-style dynamic stiffness level per one-third-octave band.

    ``L_k = 10 lg(<|k|^2> / (1 N/m)^2) = 20 lg(|k| / 1 N/m)`` dB.

    Parameters
    ----------
    law : SupportLaw
        The law.
    f_min, f_max : float
        Range of band centres [Hz].
    average : {"power", "centre"}
        ``"power"``: mean of ``|k|^2`` over ``n_per_band`` lines evenly spaced
        in linear frequency across the band (midpoint rule, as a band level
        from narrow-band data); ``"centre"``: ``|k|`` at the mid-band frequency.
    n_per_band : int
        Lines per band for ``"power"``.

    Returns
    -------
    centres : ndarray
        Exact mid-band frequencies [Hz].
    levels : ndarray
        ``L_k`` [dB re 1 N/m].
    """
    centres = third_octave_centres(f_min, f_max)
    if average == "centre":
        return centres, 20.0 * np.log10(k_magnitude(law, centres))
    if average != "power":
        raise ModelError(f"average must be 'power' or 'centre', got {average!r}")
    lo, hi = third_octave_edges(centres)
    t = (np.arange(n_per_band) + 0.5) / n_per_band
    f = lo[:, None] + (hi - lo)[:, None] * t[None, :]
    k2 = np.abs(law.k(2 * np.pi * f)) ** 2
    return centres, 10.0 * np.log10(k2.mean(axis=1))


# ---------------------------------------------------------------------------
# Support matrices
# ---------------------------------------------------------------------------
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
