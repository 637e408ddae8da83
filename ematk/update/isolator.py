"""The isolator model of the identification: beam theory, a support law, fitted positions.

:class:`IsolatorBuilder` is the successor of :class:`~ematk.update.PaperBeamBuilder`
(same DOF handling, window and accelerometer mass) whose model choices are
explicit:

* ``theory``: ``"timoshenko"`` (default; :func:`ematk.beam.timoshenko`, shear and
  rotary inertia) or ``"euler"`` (the paper's);
* ``law``: the transverse support law ``k_t*(omega)`` of both supports
  (:mod:`ematk.beam.laws`): ``"hysteretic"`` ``k0 (1 + i gamma)`` (the paper's),
  ``"viscous"`` ``k0 + i omega c`` or ``"fractional"`` (Pritz's four-parameter
  fractional Zener law, ``gamma0 = 0``: causal) or ``"bands"`` (non-parametric,
  :class:`~ematk.beam.laws.BandsLaw` on the knots ``f_knots``: ``kb_i = ln kbar``
  and ``eb_i = eta`` at the knots, a roughness prior
  :meth:`IsolatorBuilder.penalty_residual` appended to the noise residual),
  with a constant ratio ``R = k_l / k_t``;
* ``x1``, ``x2``: the support positions, fitted within ``position_range``
  (default :data:`POSITION_RANGE_M` = +-5 mm) around the declared ones.

Fit parameters (``values`` names): ``kbar`` (the static / storage stiffness
``k0 L^3 / (EI)`` [-]), ``R`` [-], ``theta`` [deg] (fixed), ``x1``, ``x2`` [m] and
the law's own: ``gamma`` [-] (hysteretic), ``c`` [N s/m] (viscous), ``d`` [-],
``tau`` [s], ``alpha`` [-] (fractional), ``kb_0 ..``, ``eb_0 ..`` [-] (bands: no ``kbar``).  :meth:`IsolatorBuilder.law` turns
values into the :class:`~ematk.beam.laws.SupportLaw`, and
:meth:`IsolatorBuilder.law_jacobian` maps a covariance of the fit
parameters to the law's vector (:meth:`SupportLaw.to_vector`).

The model FRF comes from one internal function, :func:`model_frf`: the exact
solver (:func:`ematk.beam.exact_loaded_frf_array`) whenever it accepts the
system (:meth:`ematk.beam.BeamSystem.check_exact`), else the FE model
(:func:`ematk.beam.fe.fe_frf_array`, Timoshenko and laws at every line,
``n_elements`` elements; slower and with an ``h^2`` discretisation error of
the shear part, see ``docs/beam_physics.md``).  When the exact solver accepts
Timoshenko theory and laws, the switch happens there, without a change here.
"""

from __future__ import annotations

import functools
import importlib
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ModelError, UpdateError
from ._blas import single_blas_thread
from .builder import PaperBeamBuilder
from .objectives import convert_kind
from .parameters import Parameters
from .start import pick_peaks

if TYPE_CHECKING:  # pragma: no cover
    import lmfit

__all__ = ["IsolatorBuilder", "LAW_NAMES", "PARAMETRIC_LAWS", "bands_knots", "BANDS_PER_DECADE",
           "BANDS_CURVATURE_SD", "BANDS_MIN_KNOTS", "THEORY_NAMES", "POSITION_RANGE_M", "LAW_PARAMS", "model_frf",
           "ACCELEROMETER_DOFS",
           "exact_applies", "select_lines", "FE_ELEMENTS_TIMOSHENKO"]

#: Parametric support laws the builder fits (the ``auto`` candidates of :func:`ematk.update.identify_supports`).
PARAMETRIC_LAWS = ("hysteretic", "viscous", "fractional")
#: Every law the builder fits: the parametric ones and the non-parametric ``"bands"``.
LAW_NAMES = PARAMETRIC_LAWS + ("bands",)
#: Knots per decade of the ``bands`` law (:func:`bands_knots`).
BANDS_PER_DECADE = 5.0
#: Least number of knots of the ``bands`` law.
BANDS_MIN_KNOTS = 3
#: Prior standard deviations of the second derivatives of ``ln kbar`` and of ``eta`` in ``log10 f``
#: [1/decade^2] of the ``bands`` law's roughness penalty (:meth:`IsolatorBuilder.penalty_residual`).
BANDS_CURVATURE_SD = {"kb": 1.0, "eb": 0.5}
#: Beam theories.
THEORY_NAMES = ("timoshenko", "euler")
#: How the roving accelerometer's mass loads its point (:func:`ematk.beam.exact_loaded_frf_array`):
#: the measured direction only, or ``u`` and ``w`` (the rigid body it is).
ACCELEROMETER_DOFS = ("measured", "translational")
#: Default half-width [m] of the fitted range of each support position around the declared one.
POSITION_RANGE_M = 0.005
#: FE elements of the FE fallback with Timoshenko theory (the IIE element converges as h^2 in shear).
FE_ELEMENTS_TIMOSHENKO = 40
#: Law parameters among the fit values (besides ``kbar``), per law.
LAW_PARAMS = {"hysteretic": ("gamma",), "viscous": ("c",), "fractional": ("d", "tau", "alpha"), "bands": ()}


def bands_knots(f_lo: float, f_hi: float, per_decade: float = BANDS_PER_DECADE) -> np.ndarray:
    """Knot frequencies [Hz] of the ``bands`` law: log-spaced, ``per_decade`` a decade, from ``f_lo`` to ``f_hi``.

    At least :data:`BANDS_MIN_KNOTS` knots (:func:`ematk.beam.laws.log_knots`).

    Raises
    ------
    UpdateError
        ``f_lo``, ``f_hi`` not ``0 < f_lo < f_hi`` or ``per_decade <= 0``.
    """
    from ..beam.laws.library import log_knots

    if not (math.isfinite(f_lo) and math.isfinite(f_hi) and 0 < f_lo < f_hi):
        raise UpdateError(f"bands knots: need 0 < f_lo < f_hi [Hz], got {f_lo!r}, {f_hi!r}")
    if not (per_decade > 0):
        raise UpdateError(f"bands knots: per_decade must be > 0, got {per_decade!r}")
    fk = log_knots(float(f_lo), float(f_hi), float(per_decade))
    if fk.size < BANDS_MIN_KNOTS:
        fk = np.geomspace(float(f_lo), float(f_hi), BANDS_MIN_KNOTS)
    return fk


def _theory(name: str):
    from ..beam import euler, timoshenko

    if name == "euler":
        return euler()
    if name == "timoshenko":
        return timoshenko()
    raise UpdateError(f"beam theory must be one of {', '.join(THEORY_NAMES)}, got {name!r}")


@functools.cache
def _exact_is_general() -> bool:
    """Whether the exact solver routes Timoshenko theory and laws to the dynamic stiffness method (``ematk.beam.dsm``)."""
    try:
        importlib.import_module("ematk.beam.dsm")
    except ImportError:
        return False
    return True


def exact_applies(system) -> bool:
    """Whether the exact solver takes ``system``: always with :mod:`ematk.beam.dsm`, else when
    :meth:`~ematk.beam.BeamSystem.check_exact` passes (Euler, constant supports)."""
    if _exact_is_general():
        return True
    try:
        system.check_exact()
    except ModelError:
        return False
    return True


def model_frf(system, f: np.ndarray, x_force: np.ndarray, x_response: np.ndarray, force_dir: Sequence[str],
              response_dir: Sequence[str], kind: str, window_tau: float | None, accelerometer_mass: float,
              n_elements: int, accelerometer_dofs: str = "measured") -> np.ndarray:
    """Model FRF ``(n_f, n_out, n_in)`` with the roving-accelerometer mass at each response point.

    The one place that chooses the solver: exact when it accepts ``system``,
    else FE with ``n_elements`` elements (one solve for the FRF and the
    driving points of the mass loading: the response points are added as
    inputs, and only the diagonal of that block is used).  ``accelerometer_dofs``
    (:data:`ACCELEROMETER_DOFS`): the mass in the measured direction only, or in
    ``u`` and ``w`` of its point (exact solver only).
    """
    from ..beam import exact_loaded_frf_array
    from ..beam.fe import fe_frf_array

    m = float(accelerometer_mass)
    if exact_applies(system):
        with single_blas_thread():
            return np.asarray(exact_loaded_frf_array(
                system, f, x_force, x_response, force_dir=list(force_dir), response_dir=list(response_dir),
                kind=kind, exp_window_tau=window_tau, accelerometer_mass=m, accelerometer_dofs=accelerometer_dofs,
            ))
    if m > 0 and accelerometer_dofs != "measured":
        raise UpdateError("the FE fallback loads the accelerometer mass in its measured direction only")
    n_in = len(x_force)
    if m > 0:
        xf = np.concatenate([np.asarray(x_force, float), np.asarray(x_response, float)])
        fd = list(force_dir) + list(response_dir)
    else:
        xf, fd = np.asarray(x_force, float), list(force_dir)
    with single_blas_thread():  # batched tiny solves: BLAS threads only thrash (see ematk.update._blas)
        h = np.asarray(fe_frf_array(system, f, xf, x_response, n_elements=n_elements, force_dir=fd,
                                    response_dir=list(response_dir), kind="accelerance",
                                    exp_window_tau=window_tau))
    out = h[:, :, :n_in]
    if m > 0:
        a_dp = np.diagonal(h[:, :, n_in:], axis1=1, axis2=2)  # (n_f, n_out)
        out = out / (1.0 + m * a_dp)[:, :, None]
    return convert_kind(out, f, "accelerance", kind)


def select_lines(f: np.ndarray, data: np.ndarray, n_max: int = 600, half_width_lines: int = 8) -> np.ndarray:
    """Mask of at most about ``n_max`` lines to fit: every resonance's neighbourhood, then log-spaced lines.

    Peaks of the summed accelerance magnitude (:func:`ematk.update.pick_peaks`)
    keep ``+-max(half_width_lines, 2 eta f / df)`` lines around them (the
    half-power band several times over), so lightly damped high modes are not
    stepped over; the remaining budget is spread log-uniformly over the band.
    Fewer lines cost proportionally less; the chi-square and the errors are
    those of the lines fitted.

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Lines [Hz], increasing, > 0.
    data : ndarray, complex, shape (n_f, n_out, n_in)
        Measured FRF (any kind).
    n_max : int
        Line budget (0 or >= n_f: all lines).
    half_width_lines : int
        Least half-width [lines] kept around each peak.

    Returns
    -------
    ndarray of bool, shape (n_f,)
    """
    f = np.asarray(f, dtype=float)
    n_f = f.size
    if n_max <= 0 or n_f <= n_max:
        return np.ones(n_f, dtype=bool)
    fp, eta = pick_peaks(f, np.asarray(data), n_max=40)
    keep = np.zeros(n_f, dtype=bool)
    df = float(np.median(np.diff(f))) if n_f > 1 else 1.0
    for fk, ek in zip(fp, eta):
        hw = half_width_lines
        if np.isfinite(ek) and ek > 0:
            hw = max(hw, int(math.ceil(2.0 * ek * fk / df)))
        i = int(np.searchsorted(f, fk))
        keep[max(0, i - hw): min(n_f, i + hw + 1)] = True
    n_rest = max(n_max - int(keep.sum()), 16)
    target = np.geomspace(max(f[0], 1e-6), f[-1], n_rest)
    keep[np.unique(np.clip(np.searchsorted(f, target), 0, n_f - 1))] = True
    return keep


class IsolatorBuilder(PaperBeamBuilder):
    """The beam on two opposing inclined supports with a chosen theory, support law and fitted positions.

    Parameters
    ----------
    theory : {"timoshenko", "euler"}
        Beam theory.
    law : {"hysteretic", "viscous", "fractional"}
        Transverse support law of both supports (``R`` constant).
    position_range : float
        Half-width [m] of the fitted range of ``x1``, ``x2`` around
        ``x_supports`` (:data:`POSITION_RANGE_M`).
    f_ref : float
        Reference frequency [Hz] of start values of frequency-dependent laws
        (default: set from the data by :meth:`start_values`, else 300 Hz).
    **kwargs
        :class:`~ematk.update.PaperBeamBuilder` arguments (``x_force``,
        ``x_response``, directions, ``kind``, ``n_elements`` of the FE
        fallback, ``theta_deg``, ``x_supports``, ``accelerometer_mass``,
        ``window_tau``); ``model`` is ignored (:func:`model_frf` chooses).
    """

    def __init__(self, *args: Any, theory: str = "timoshenko", law: str = "hysteretic",
                 position_range: float = POSITION_RANGE_M, f_ref: float | None = None,
                 f_knots: Sequence[float] | None = None,
                 accelerometer_dofs: str = "measured", **kwargs: Any) -> None:
        kwargs.pop("model", None)
        if "n_elements" not in kwargs and theory != "euler":
            kwargs["n_elements"] = FE_ELEMENTS_TIMOSHENKO
        super().__init__(*args, model="exact", **kwargs)
        if law not in LAW_NAMES:
            raise UpdateError(f"support law must be one of {', '.join(LAW_NAMES)}, got {law!r}")
        self.theory_name = str(theory)
        self.theory = _theory(theory)
        self.law_name = law
        pr = float(position_range)
        if not (math.isfinite(pr) and 0.0 <= pr <= 0.1):
            raise UpdateError(f"position_range must be 0 .. 0.1 m, got {position_range!r}")
        self.position_range = pr
        self.f_ref = 300.0 if f_ref is None else float(f_ref)
        if accelerometer_dofs not in ACCELEROMETER_DOFS:
            raise UpdateError(f"accelerometer_dofs must be one of {', '.join(ACCELEROMETER_DOFS)}, "
                              f"got {accelerometer_dofs!r}")
        self.accelerometer_dofs = accelerometer_dofs
        self.f_knots: tuple[float, ...] | None = None if f_knots is None else _check_knots(f_knots)

    def __repr__(self) -> str:
        return (f"IsolatorBuilder(theory={self.theory_name!r}, law={self.law_name!r}, "
                f"x_force={self.x_force.tolist()}, x_response={self.x_response.tolist()}, "
                f"x_supports={self.x_supports}, kind={self.kind!r}, window_tau={self.window_tau}, "
                f"accelerometer_mass={self.accelerometer_mass:g}, accelerometer_dofs={self.accelerometer_dofs!r})")

    @classmethod
    def from_frf(cls, frf, **kwargs: Any) -> "IsolatorBuilder":  # type: ignore[override]
        """Builder at the DOFs of a measured FRF (as :meth:`PaperBeamBuilder.from_frf`)."""
        return super().from_frf(frf, **kwargs)  # type: ignore[return-value]

    def with_accelerometer_dofs(self, dofs: str) -> "IsolatorBuilder":
        """A copy whose accelerometer mass loads ``dofs`` (:data:`ACCELEROMETER_DOFS`)."""
        import copy

        if dofs not in ACCELEROMETER_DOFS:
            raise UpdateError(f"accelerometer_dofs must be one of {', '.join(ACCELEROMETER_DOFS)}, got {dofs!r}")
        out = copy.copy(self)
        out.accelerometer_dofs = dofs
        return out

    def with_law(self, law: str, f_knots: Sequence[float] | None = None) -> "IsolatorBuilder":
        """A copy with another support law (``f_knots`` [Hz]: the knots of ``"bands"``)."""
        import copy

        out = copy.copy(self)
        if law not in LAW_NAMES:
            raise UpdateError(f"support law must be one of {', '.join(LAW_NAMES)}, got {law!r}")
        out.law_name = law
        if f_knots is not None:
            out.f_knots = _check_knots(f_knots)
        return out

    def _knots(self) -> tuple[float, ...]:
        if self.f_knots is None:
            raise UpdateError("the bands law needs its knots: IsolatorBuilder(f_knots=...) or "
                              "with_law('bands', f_knots=...) (see bands_knots)")
        return self.f_knots

    @property
    def bands_names(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """Fit names of the ``bands`` law: ``(kb_0 .., eb_0 ..)`` (``ln kbar`` and ``eta`` at the knots)."""
        n = len(self._knots())
        return tuple(f"kb_{i}" for i in range(n)), tuple(f"eb_{i}" for i in range(n))

    def penalty_matrix(self, names: Sequence[str]) -> np.ndarray:
        """Rows of the roughness penalty of the ``bands`` law in the fit parameters ``names``.

        ``D ln kbar / s_kb`` and ``D eta / s_eb`` with ``D`` the second divided
        differences in ``log10 f`` (:func:`ematk.beam.laws.library.second_difference_penalty`)
        and ``s`` of :data:`BANDS_CURVATURE_SD`: each row is one unit-variance
        Gaussian prior on a curvature, so a curvature of ``s`` costs one
        chi-square unit per interior knot.  Shape ``(2 (n_knots - 2), len(names))``;
        zero rows for knots not among ``names``; empty for the other laws.
        """
        names = list(names)
        if self.law_name != "bands":
            return np.zeros((0, len(names)))
        from ..beam.laws.library import second_difference_penalty

        D = second_difference_penalty(np.log10(np.asarray(self._knots(), float)))
        out = np.zeros((2 * D.shape[0], len(names)))
        for block, (key, nm) in enumerate(zip(("kb", "eb"), self.bands_names)):
            rows = slice(block * D.shape[0], (block + 1) * D.shape[0])
            for j, n in enumerate(nm):
                if n in names:
                    out[rows, names.index(n)] = D[:, j] / BANDS_CURVATURE_SD[key]
        return out

    def penalty_residual(self, values: Mapping[str, float]) -> np.ndarray:
        """The penalty rows at ``values`` (:meth:`penalty_matrix` times the knot values; empty for other laws).

        :class:`ematk.update.objectives.Problem` appends them to the residual (regularised least squares).
        """
        if self.law_name != "bands":
            return np.zeros(0)
        kb, eb = self.bands_names
        names = list(kb) + list(eb)
        P = self.penalty_matrix(names)
        return P @ np.array([float(values[n]) for n in names])

    # ----------------------------------------------------------- parameters
    @property
    def law_param_names(self) -> tuple[str, ...]:
        """Fit names of the law: ``("kbar", ...)``; ``kb_i``, ``eb_i`` for ``"bands"``."""
        if self.law_name == "bands":
            kb, eb = self.bands_names
            return kb + eb
        return ("kbar",) + LAW_PARAMS[self.law_name]

    def default_params(self, vary: Sequence[str] | None = None, fixed_positions: bool = False) -> lmfit.Parameters:
        """Parameters of the law, ``R`` and the positions, with bounds.

        ``kbar`` 30 in [0.1, 1e4], ``R`` 5 in [1, 100], ``gamma`` 0.1 in
        [1e-3, 1], ``c`` [N s/m] in [1e-3, 1e5] (start from ``gamma`` at
        ``f_ref``), ``d`` 1.5 in [1.001, 100], ``tau`` 1e-3 s in [1e-7, 10] s,
        ``alpha`` 0.5 in [0.05, 0.95], ``theta`` fixed; ``x1``, ``x2`` within
        ``+-position_range`` of the declared positions (fixed with
        ``fixed_positions`` or ``position_range = 0``).

        Parameters
        ----------
        vary : sequence of str, optional
            Parameters to vary (default: the law's, ``R``, and ``x1``, ``x2``
            unless fixed); the others are fixed at their nominal value.
        fixed_positions : bool
            Keep ``x1``, ``x2`` at the declared positions.
        """
        L = float(self.beam.L)
        law_names = self.law_param_names
        if vary is None:
            vary = list(law_names) + ["R"]
            if not fixed_positions and self.position_range > 0:
                vary += ["x1", "x2"]
        vary = set(vary)
        known = set(law_names) | {"R", "theta", "x1", "x2"}
        unknown = vary - known
        if unknown:
            raise UpdateError(f"unknown parameter(s) {sorted(unknown)} for the {self.law_name} law "
                              f"(known: {', '.join(sorted(known))})")
        p = Parameters()  # ematk's light set (lmfit.Parameters' interface; importing lmfit costs ~2 s)
        if self.law_name == "bands":
            for n in self.bands_names[0]:
                p.add(n, value=math.log(30.0), min=math.log(0.1), max=math.log(1e4), vary=n in vary)
            for n in self.bands_names[1]:
                p.add(n, value=0.1, min=0.0, max=2.0, vary=n in vary)
        else:
            p.add("kbar", value=30.0, min=0.1, max=1e4, vary="kbar" in vary)
        if self.law_name == "hysteretic":
            p.add("gamma", value=0.1, min=1e-3, max=1.0, vary="gamma" in vary)
        elif self.law_name == "viscous":
            c0 = 0.1 * 30.0 * float(self.beam.flexural_stiffness_scale) / (2 * np.pi * self.f_ref)
            p.add("c", value=c0, min=1e-3, max=1e5, vary="c" in vary)
        elif self.law_name == "fractional":
            p.add("d", value=1.5, min=1.001, max=100.0, vary="d" in vary)
            p.add("tau", value=1e-3, min=1e-7, max=10.0, vary="tau" in vary)
            p.add("alpha", value=0.5, min=0.05, max=0.95, vary="alpha" in vary)
        p.add("R", value=5.0, min=1.0, max=100.0, vary="R" in vary)
        p.add("theta", value=self.theta_deg, min=0.0, max=90.0, vary="theta" in vary)
        x1, x2 = self.x_supports
        r = self.position_range
        p.add("x1", value=x1, min=max(0.0, x1 - r), max=min(L, x1 + r) if r > 0 else x1 + 1e-9,
              vary="x1" in vary and r > 0)
        p.add("x2", value=x2, min=max(0.0, x2 - r) if r > 0 else x2 - 1e-9, max=min(L, x2 + r),
              vary="x2" in vary and r > 0)
        return p

    # ------------------------------------------------------------------ law
    def law(self, values: Mapping[str, float]):
        """The :class:`~ematk.beam.laws.SupportLaw` of ``values`` (``k0 = kbar EI / L^3``)."""
        from ..beam.laws import FractionalLaw, HystereticLaw, ViscousLaw

        scale = float(self.beam.flexural_stiffness_scale)
        if self.law_name == "bands":
            from ..beam.laws.library import ContinuedBandsLaw

            kb, eb = self.bands_names
            return ContinuedBandsLaw(self._knots(), tuple(math.exp(float(values[n])) * scale for n in kb),
                            tuple(max(float(values[n]), 0.0) for n in eb))
        k0 = float(values["kbar"]) * scale
        if self.law_name == "hysteretic":
            return HystereticLaw(k0, float(values["gamma"]))
        if self.law_name == "viscous":
            return ViscousLaw(k0, float(values["c"]))
        return FractionalLaw(k0, float(values["d"]), float(values["tau"]), float(values["alpha"]), 0.0)

    def law_jacobian(self, names: Sequence[str], values: Mapping[str, float] | None = None
                     ) -> tuple[np.ndarray, list[str]]:
        """``d law.to_vector() / d (fit parameters names)``: ``(J (n_vec, n_names), vector names)``.

        Linear: ``k0 = kbar EI / L^3``, the other law parameters are themselves
        (``gamma0`` of the fractional law is fixed at 0: a zero row).  ``bands``:
        ``k_knots[i] = exp(kb_i) EI / L^3`` (``d k_i / d kb_i = k_i``, exact at ``values``),
        ``eta_knots[i] = eb_i``.

        Parameters
        ----------
        names : sequence of str
            Fit parameters (columns).
        values : mapping, optional
            Fit values (needed by ``bands``: the log map is not linear).
        """
        if self.law_name == "bands":
            if values is None:
                raise UpdateError("law_jacobian of the bands law needs the fit values (the log map is not linear)")
            law = self.law(values)
            vec_names = law.vector_names()
            kb, eb = self.bands_names
            n = len(kb)
            J = np.zeros((2 * n, len(names)))
            k = np.asarray(law.k_knots, float)
            for i in range(n):
                if kb[i] in names:
                    J[i, list(names).index(kb[i])] = k[i]
                if eb[i] in names:
                    J[n + i, list(names).index(eb[i])] = 1.0
            return J, vec_names
        law = self.law({"kbar": 1.0, "gamma": 0.1, "c": 1.0, "d": 2.0, "tau": 1e-3, "alpha": 0.5})
        vec_names = law.vector_names()
        J = np.zeros((len(vec_names), len(names)))
        for i, vn in enumerate(vec_names):
            src = "kbar" if vn == "k0" else vn
            if src in names:
                J[i, list(names).index(src)] = float(self.beam.flexural_stiffness_scale) if vn == "k0" else 1.0
        return J, vec_names

    # ----------------------------------------------------------- evaluation
    def system(self, values: Mapping[str, float]):
        """The :class:`~ematk.beam.BeamSystem` of ``values`` (law supports, theory)."""
        from ..beam import BeamSystem, law_setup

        x1 = float(values.get("x1", self.x_supports[0]))
        x2 = float(values.get("x2", self.x_supports[1]))
        beam, sup = law_setup(self.law(values), float(values["R"]), float(values.get("theta", self.theta_deg)),
                              self.beam, (x1, x2))
        return BeamSystem(beam, sup, theory=self.theory)

    def __call__(self, values: Mapping[str, float], f: np.ndarray) -> np.ndarray:
        """Model FRF ``(n_f, n_out, n_in)`` of ``self.kind`` at lines ``f`` [Hz] (:func:`model_frf`)."""
        m = self.accelerometer_mass
        if m > 0 and "slope" in self.response_dir:
            raise UpdateError("accelerometer mass loading applies to translational responses only")
        out = model_frf(self.system(values), np.asarray(f, float), self.x_force, self.x_response, self.force_dir,
                        self.response_dir, self.kind, self.window_tau, m, self.n_elements,
                        getattr(self, "accelerometer_dofs", "measured"))
        return out * self._sign

    def _modes(self, values: Mapping[str, float], f_max: float):
        """Modes of the system with the laws frozen at ``f_ref`` (exact if it applies, else FE)."""
        from ..beam import exact_modes, fe_modes

        sysm = self.system(values).at(2 * np.pi * self.f_ref)
        if exact_applies(sysm):
            return exact_modes(sysm, f_max=f_max)
        return fe_modes(sysm, n_elements=self.n_elements, f_max=f_max)

    #: FE elements of :meth:`structure_modes` with frequency-dependent laws (Timoshenko IIE on the
    #: Fig. 4 beam with the mounts of measurements/: 1.3 s for the modes to 4.3 kHz, frequency error
    #: against 60 elements 1e-4 at 470 Hz, 0.09 % at 1.4 kHz, 0.19 % at 2.1 kHz; 60 elements take 35 s).
    STRUCTURE_MODES_N_ELEMENTS = 20

    def structure_modes(self, values: Mapping[str, float], f_max: float):
        """Modes of the structure itself: the roots of the nonlinear problem with ``k*(lambda)`` below ``f_max`` [Hz].

        Unlike :meth:`_modes` (laws frozen at ``f_ref``, for the modal residual term), the laws are
        evaluated at the complex eigenvalue, so the table is comparable with the test's modal fit
        (heavily damped modes of a fractional mount move by several per cent between the two).
        Solved exactly (no mesh) by :func:`ematk.beam.exact_modes`: constant supports by the
        Wittrick-Williams count; frequency-dependent laws by the dynamic stiffness method
        (:mod:`ematk.beam.dsm.lawroots`: homotopy from the counted frozen-law problem, completeness by
        an argument-principle count of ``det D``, ``complete`` / ``counts["reason"]`` say whether it
        verified).  On the Fig. 4 beam with the mounts of measurements/ this equals the independent
        continuous-beam roots of ``truth.json`` to 1e-8 and takes 0.24 s (11 modes to 4 kHz, load 10.5;
        the former 20-element FE law modes: 2.2 s in the same run, 0.67 % off).  The FE law modes
        (:attr:`STRUCTURE_MODES_N_ELEMENTS` elements) remain the fallback where the exact solver does not apply.
        """
        from ..beam import exact_modes, fe_modes

        sysm = self.system(values)
        if exact_applies(sysm):
            return exact_modes(sysm, f_max=f_max)
        return fe_modes(sysm, n_elements=max(int(self.n_elements or 0), self.STRUCTURE_MODES_N_ELEMENTS),
                        f_max=f_max)

    def start_values(self, f: np.ndarray, data: np.ndarray, weight: np.ndarray | None = None) -> dict[str, float]:
        """Rigid-body start of ``kbar``, ``R`` and a loss factor; the law's parameters from them.

        The fractional law starts with ``d = 1.5``, ``alpha = 0.5`` and its loss
        peak at the lowest resonance, ``kbar`` its static value giving the
        rigid-body storage there; viscous ``c = gamma k0 / (2 pi f_1)``.
        """
        out = super().start_values(f, data, weight)
        if not out:
            return out
        acc = convert_kind(np.asarray(data), f, self.kind, "accelerance") if f[0] > 0 else data
        fp, _ = pick_peaks(f, acc, weight=weight)
        f1 = float(fp[0]) if fp.size else self.f_ref
        self.f_ref = f1
        gamma = float(out.get("gamma", 0.1))
        if self.window_tau is not None:  # the window's added loss factor 2 / (omega tau) is not the mount's
            gamma = max(gamma - 2.0 / (2 * np.pi * f1 * self.window_tau), 0.02)
        gamma = float(np.clip(gamma, 0.01, 0.5))
        out["gamma"] = gamma
        k0 = out["kbar"] * float(self.beam.flexural_stiffness_scale)
        if self.law_name == "viscous":
            out["c"] = gamma * k0 / (2 * np.pi * f1)
            del out["gamma"]
        elif self.law_name == "fractional":
            d, alpha = 1.5, 0.5
            tau = d ** (-1.0 / (2 * alpha)) / (2 * np.pi * f1)
            from ..beam.laws import FractionalLaw

            law = FractionalLaw(1.0, d, tau, alpha)
            kr = float(law.k(2 * np.pi * f1).real)
            out.update({"kbar": out["kbar"] / kr, "d": d, "tau": tau, "alpha": alpha})
            del out["gamma"]
        elif self.law_name == "bands":
            from ..beam.laws import HystereticLaw

            out.update(self.bands_start(HystereticLaw(k0, gamma)))
            del out["gamma"], out["kbar"]
        return out

    def bands_start(self, law, values: Mapping[str, float] | None = None) -> dict[str, float]:
        """Start values of the ``bands`` law: another law's curve sampled at the knots.

        ``kb_i = ln(Re k*(2 pi f_i) L^3 / (EI))``, ``eb_i = Im k* / Re k*`` (at
        least 1e-3); ``R``, ``x1``, ``x2`` (and ``theta``) copied from ``values``.

        Parameters
        ----------
        law : ematk.beam.laws.SupportLaw
            The law to sample (e.g. the best parametric fit's).
        values : mapping, optional
            That fit's values.
        """
        fk = np.asarray(self._knots(), float)
        kk = np.asarray(law.k(2 * np.pi * fk), dtype=complex)
        kbar = np.clip(kk.real / float(self.beam.flexural_stiffness_scale), 0.11, 0.9e4)
        eta = np.clip(kk.imag / kk.real, 1e-3, 1.9)
        kb, eb = self.bands_names
        out = {n: float(math.log(v)) for n, v in zip(kb, kbar)}
        out.update({n: float(v) for n, v in zip(eb, eta)})
        for n in ("R", "x1", "x2", "theta"):
            if values is not None and n in values:
                out[n] = float(values[n])
        return out


def _check_knots(f_knots: Sequence[float]) -> tuple[float, ...]:
    """Validated knot frequencies [Hz] of the ``bands`` law (finite, > 0, increasing, at least 3)."""
    fk = np.asarray(f_knots, dtype=float).ravel()
    if fk.size < BANDS_MIN_KNOTS:
        raise UpdateError(f"bands law: f_knots needs at least {BANDS_MIN_KNOTS} knots, got {fk.size}")
    if not np.all(np.isfinite(fk)) or np.any(fk <= 0):
        raise UpdateError(f"bands law: f_knots must be finite and > 0 Hz, got {fk.tolist()}")
    if np.any(np.diff(fk) <= 0):
        raise UpdateError(f"bands law: f_knots must be strictly increasing, got {fk.tolist()}")
    return tuple(float(v) for v in fk)
