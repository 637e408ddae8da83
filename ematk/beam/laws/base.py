"""Support-law base: parameter specifications, branch cuts, the ``SupportLaw`` interface, the registry
and the singularity helpers (see :mod:`ematk.beam.laws`)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from ...errors import ModelError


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
