"""Virtual impact-hammer test of the paper's Fig. 4 set-up.

The coupled beam (:meth:`ematk.beam.Beam.paper`) rests on two inclined
elastomeric supports 0.05 m inside each end (:func:`ematk.beam.paper_setup`).
An impact hammer excites it transversely at ``x = 0``; one accelerometer
roves over several transverse points (including the Fig. 4 point
``x = 0.1 m``) and one axial point.  For every point ten impacts are recorded
(force and acceleration, with pre-trigger, sensor noise and finite input
ranges); in each set of ten one impact is a double hit and one overloads the
inputs, as happens in a real test.

Physics of the records
----------------------
Everything follows from the exact model (:func:`ematk.beam.exact_frf_array`,
no modal truncation) in a consistent discrete-time way:

* Force: a half-sine contact pulse whose duration follows the hammer tip
  (:data:`TIP_DURATION_S`), its exact continuous spectrum times a zero-phase
  Butterworth anti-aliasing gain, sampled on a periodic grid ``pad`` times
  longer than the record.
* Accelerometer mass ``m_a`` at response point j (rigid, acting in its
  measurement direction only): the measured accelerance is
  ``A_j0 / (1 + m_a A_jj)`` from the exact bare-structure accelerances.
* Response = inverse FFT of FRF x force spectrum.  Modes whose decay over the
  simulated period is too small for a periodic (circular) convolution to be a
  transient -- the beam itself is undamped, so modes with little support
  motion keep ``eta ~ 1e-5`` -- are split off: their poles ``p_r`` and
  residues ``b_r`` are fitted locally to the exact (mass-loaded) FRF, the
  smooth remainder ``A - sum_r T_r`` is convolved by FFT, and the pole terms
  ``T_r(omega) = b_r / (p_r - omega) + conj(b_r) / (conj(p_r) + omega)`` by
  the damped-FFT (numerical Laplace) method: force times ``exp(-sigma t)``,
  spectrum times ``T(omega - i sigma)``, inverse FFT, times
  ``exp(sigma t)``.  That is the exact causal transient, not a periodic
  steady state, for any damping.

Determinism: all randomness comes from one :class:`numpy.random.Generator`
seeded by ``seed``; the same seed gives the same records bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .dof import DOF
from .errors import DataError, ModelError
from .simulate_signals import (
    _range_125,
    anti_alias_gain,
    damped_response,
    fit_local_pole,
    half_sine_spectrum,
    pole_terms,
    transient_response,
)
from .simulate_truth import ENGINE_NOTE, bare_modes, support_truth
from .windows import WINDOW_KEY, window_metadata

if TYPE_CHECKING:  # pragma: no cover
    from .acquire import AcquisitionResult, GateSettings
    from .beam import Beam, BeamSystem
    from .frf import FRF
    from .io import UFFRecord

__all__ = [
    "TIP_DURATION_S",
    "MeasurementPoint",
    "HammerTestSetup",
    "MEASUREMENT_LAW",
    "MEASUREMENT_OFFSETS_M",
    "measurement_setup",
    "PointRecords",
    "HammerTestData",
    "half_sine_spectrum",
    "anti_alias_gain",
    "fit_local_pole",
    "pole_terms",
    "transient_response",
    "damped_response",
    "continuous_accelerances",
    "support_truth",
    "bare_modes",
    "simulate_hammer_test",
    "default_points",
    "estimate_point_frfs",
    "model_frf",
    "time_records",
]

#: Half-sine contact duration of the hammer tips on the steel beam [s].
TIP_DURATION_S: dict[str, float] = {"soft": 2.0e-3, "medium": 0.6e-3, "hard": 0.2e-3}


#: Transverse law of the committed measurement set (``measurements/``): a fractional Zener elastomer
#: (Pritz) with kbar = 39.7 / 45.1 / 59.9 / 70.9 and eta = 0.105 / 0.160 / 0.199 / 0.177 at
#: 20 / 100 / 1000 / 3600 Hz (loss peak 0.199 near 800 Hz), causal (gamma0 = 0).
MEASUREMENT_LAW: dict = {"law": "fractional", "k0": 6.4e5, "d": 3.0, "tau": 6.0e-5, "alpha": 0.45, "gamma0": 0.0}

#: True minus declared support positions of the measurement set [m]: the first mount 1.6 mm
#: toward the middle, the second 1.2 mm toward the far end.
MEASUREMENT_OFFSETS_M: tuple[float, float] = (0.0016, 0.0012)


# --------------------------------------------------------------------------- set-up
@dataclass(frozen=True)
class MeasurementPoint:
    """One accelerometer position.

    Parameters
    ----------
    node : int
        Node number of the test geometry [-].
    x : float
        Position along the beam [m].
    direction : {"w", "u"}
        Transverse (UFF +Z) or axial (UFF +X) measurement.
    """

    node: int
    x: float
    direction: str = "w"

    def __post_init__(self) -> None:
        if self.direction not in ("w", "u"):
            raise DataError(f"measurement direction must be 'w' or 'u', got {self.direction!r}")

    @property
    def dof(self) -> DOF:
        """UFF DOF label: ``w`` -> Z+, ``u`` -> X+."""
        return DOF(int(self.node), "Z" if self.direction == "w" else "X", 1)


def default_points(L: float = 0.9144) -> tuple[MeasurementPoint, ...]:
    """Driving point (x = 0), x = 0.1 m (Fig. 4), 0.35 m, 0.6 m (all w) and the far end face (u).

    Node numbers follow the paper's points: 1 at x = 0, 2 and 4 the
    supports, 3 at x = 0.1 m; 5, 6 interior points; 7 the far end (x = L).
    """
    return (
        MeasurementPoint(1, 0.0, "w"),
        MeasurementPoint(3, 0.1, "w"),
        MeasurementPoint(5, 0.35, "w"),
        MeasurementPoint(6, 0.6, "w"),
        MeasurementPoint(7, float(L), "u"),
    )


@dataclass(frozen=True)
class HammerTestSetup:
    """All settings of the virtual hammer test (plain numbers; see :meth:`to_dict`).

    Parameters
    ----------
    kbar : float
        Non-dimensional support stiffness ``k_t L^3 / EI`` [-].
    R : float
        Support stiffness ratio ``k_l / k_t`` [-].
    gamma : float
        Support loss factor [-].
    theta_deg : float
        Support inclination [deg] (opposing pair).
    support_inset : float
        Distance of each support from its beam end [m].
    beam : str
        ``"paper"`` (exact inch constants) or ``"paper_printed"``.
    fs : float
        Sample rate [Hz].
    n_samples : int
        Record length [samples].
    pre_trigger : float
        Time before the pulse starts [s].
    n_impacts : int
        Impacts per point [-].
    tip : {"soft", "medium", "hard"}
        Hammer tip; sets the half-sine duration.
    peak_force : float
        Nominal peak force [N]; each impact varies by ``force_spread``.
    force_spread, duration_spread : float
        Relative uniform spread of peak force and contact duration [-].
    accelerometer_mass : float
        Accelerometer mass [kg].
    force_noise, response_noise : float
        RMS sensor + ADC noise as a fraction of the channel input range [-].
    range_headroom : float
        Input range = next 1-2-5 value above this times the largest clean peak [-].
    adc_bits : int
        ADC resolution: samples are multiples of ``range / 2^(bits - 1)``
        (0: no quantisation).  With 24 bits every sample is exact in the
        4-byte 58b records.
    double_hits, overloads : int
        Planted double hits and overloaded impacts per point [-].
    x_force : float
        Hammer position [m].
    points : tuple of MeasurementPoint
        Roving accelerometer positions.
    aa_pass, aa_stop : float
        Anti-aliasing filter: flat up to ``aa_pass``, zero from ``aa_stop`` [Hz].
    pad : int
        Simulation period / record length [-] (>= 4).
    light_decay : float
        Modes with ``Im(p) * pad * record length`` below this are split off
        as pole terms [-].
    date : str
        Test date written to the files (fixed, for reproducible output).
    theory : {"euler", "timoshenko", "shear", "rotary"}
        Beam theory of the structure (:meth:`ematk.beam.BeamTheory.from_name`;
        Timoshenko with Cowper's ``kappa`` and ``nu = 0.3``).
    support_law : dict, optional
        Transverse law of both supports as :meth:`ematk.beam.laws.SupportLaw.to_dict`
        (``k_l = R k_t(omega)``); ``None``: hysteretic ``kbar (1 + i gamma)``.
        With a law, ``kbar`` and ``gamma`` are unused.
    support_offsets : (float, float)
        True minus nominal support positions [m]; the nominal positions
        ``support_inset`` and ``L - support_inset`` are what the files declare.
    engine : {"auto", "exact", "continuous"}
        Structural model of the records: ``"exact"`` is ematk's exact Euler
        solver with the split-pole transient (Euler theory and hysteretic
        supports only); ``"continuous"`` the independent continuous-beam
        solver :mod:`ematk.virtual_beam` (any theory and law) with the
        numerical Laplace transient :func:`damped_response`; ``"auto"`` picks
        ``"exact"`` when it applies.
    accelerometer_dofs : {"measured", "translational"}
        How the roving accelerometer's mass loads its point: ``"measured"``
        (default) in the measured direction only; ``"translational"`` as the
        rigid body it is, in ``u`` and ``w`` (2x2 driving-point block; the
        continuous engine only).  An accelerometer on the beam's end face
        measuring ``X`` then also loads the tip in bending.
    """

    kbar: float = 45.0
    R: float = 7.0
    gamma: float = 0.12
    theta_deg: float = 45.0
    support_inset: float = 0.05
    beam: str = "paper"
    fs: float = 8000.0
    n_samples: int = 8000
    pre_trigger: float = 0.01
    n_impacts: int = 10
    tip: str = "hard"
    peak_force: float = 250.0
    force_spread: float = 0.25
    duration_spread: float = 0.1
    accelerometer_mass: float = 0.004
    force_noise: float = 1e-4
    response_noise: float = 2e-4
    range_headroom: float = 1.5
    adc_bits: int = 24
    double_hits: int = 1
    overloads: int = 1
    x_force: float = 0.0
    points: tuple[MeasurementPoint, ...] = field(default_factory=default_points)
    aa_pass: float = 3600.0
    aa_stop: float = 3950.0
    pad: int = 4
    light_decay: float = 30.0
    date: str = "14-Dec-26"
    theory: str = "euler"
    support_law: dict | None = None
    support_offsets: tuple[float, float] = (0.0, 0.0)
    engine: str = "auto"
    accelerometer_dofs: str = "measured"

    def __post_init__(self) -> None:
        if self.tip not in TIP_DURATION_S:
            raise DataError(f"hammer tip must be one of {sorted(TIP_DURATION_S)}, got {self.tip!r}")
        if self.beam not in ("paper", "paper_printed"):
            raise DataError(f"beam must be 'paper' or 'paper_printed', got {self.beam!r}")
        if self.pad < 4:
            raise DataError(f"pad must be >= 4, got {self.pad}")
        if self.double_hits + self.overloads > self.n_impacts:
            raise DataError("more planted double hits and overloads than impacts")
        from .beam import BeamTheory
        from .beam.laws import law_from_dict

        try:
            BeamTheory.from_name(str(self.theory))
            if self.support_law is not None:
                law_from_dict(dict(self.support_law))
        except (ModelError, TypeError, ValueError) as exc:
            raise DataError(f"virtual test: support_law / theory: {exc}") from None
        if self.support_law is not None:
            object.__setattr__(self, "support_law", dict(self.support_law))
        off = tuple(float(v) for v in self.support_offsets)
        if len(off) != 2 or not all(np.isfinite(off)) or max(abs(v) for v in off) >= self.support_inset:
            raise DataError(f"support_offsets must be two finite offsets smaller than the inset "
                            f"{self.support_inset} m, got {self.support_offsets!r}")
        object.__setattr__(self, "support_offsets", off)
        if self.engine not in ("auto", "exact", "continuous"):
            raise DataError(f"engine must be 'auto', 'exact' or 'continuous', got {self.engine!r}")
        if self.accelerometer_dofs not in ("measured", "translational"):
            raise DataError(f"accelerometer_dofs must be 'measured' or 'translational', got {self.accelerometer_dofs!r}")
        if self.accelerometer_dofs == "translational" and self.resolved_engine == "exact":
            raise DataError("accelerometer_dofs='translational' needs the continuous engine (engine='continuous')")
        if self.engine == "exact" and (self.theory != "euler" or self.support_law is not None):
            raise DataError("engine 'exact' needs theory='euler' and hysteretic supports (support_law=None); "
                            "use engine='continuous'")

    @property
    def resolved_engine(self) -> str:
        """``"exact"`` or ``"continuous"`` (what ``engine="auto"`` means for these settings)."""
        if self.engine != "auto":
            return self.engine
        return "exact" if self.theory == "euler" and self.support_law is None else "continuous"

    def beam_theory(self):
        """The :class:`ematk.beam.BeamTheory` of the structure."""
        from .beam import BeamTheory

        return BeamTheory.from_name(str(self.theory))

    def transverse_law(self):
        """The transverse support law (:class:`ematk.beam.laws.SupportLaw`), hysteretic without ``support_law``."""
        from .beam.laws import HystereticLaw, law_from_dict

        if self.support_law is None:
            return HystereticLaw.from_kbar(self.kbar, self.gamma, self.make_beam())
        return law_from_dict(dict(self.support_law))

    def x_supports_nominal(self) -> tuple[float, float]:
        """Declared support positions ``(inset, L - inset)`` [m] (written to the files)."""
        L = self.make_beam().L
        return (float(self.support_inset), float(L - self.support_inset))

    def x_supports(self) -> tuple[float, float]:
        """True support positions [m]: nominal plus ``support_offsets``."""
        a, b = self.x_supports_nominal()
        return (a + self.support_offsets[0], b + self.support_offsets[1])

    def make_beam(self) -> "Beam":
        """The :class:`ematk.beam.Beam` preset."""
        from .beam import Beam

        return Beam.paper(printed=self.beam == "paper_printed")

    def make_system(self) -> "BeamSystem":
        """The :class:`ematk.beam.BeamSystem` of the test (true positions, theory, law supports)."""
        from .beam import BeamSystem, law_setup, paper_setup

        beam = self.make_beam()
        xs = self.x_supports()
        if self.support_law is None and self.theory == "euler":
            return paper_setup(self.kbar, self.R, self.gamma, self.theta_deg, x_supports=xs, beam=beam)
        _, sups = law_setup(self.transverse_law(), self.R, self.theta_deg, beam, xs)
        return BeamSystem(beam, list(sups), theory=self.beam_theory())

    def continuous_model(self, masses: Sequence[Any] = ()) -> Any:
        """The :class:`ematk.virtual_beam.ContinuousBeam` of the test (nodes at the hammer and every point)."""
        from .virtual_beam import ContinuousBeam, PointSupport, inclined_support_matrix

        law = self.transverse_law()
        xs = self.x_supports()
        sups = [PointSupport(xs[0], inclined_support_matrix(law, self.theta_deg, self.R)),
                PointSupport(xs[1], inclined_support_matrix(law, -self.theta_deg, self.R))]
        pts = [self.x_force] + [p.x for p in self.points]
        return ContinuousBeam(self.make_beam(), self.beam_theory(), sups, masses, pts)

    def to_dict(self) -> dict:
        """Plain dict (points as lists)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "points"}
        d["points"] = [{"node": p.node, "x": p.x, "direction": p.direction} for p in self.points]
        d["support_offsets"] = list(self.support_offsets)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "HammerTestSetup":
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        pts = tuple(MeasurementPoint(int(p["node"]), float(p["x"]), str(p["direction"])) for p in d.pop("points"))
        if "support_offsets" in d:
            d["support_offsets"] = tuple(d["support_offsets"])
        return cls(points=pts, **d)

    def with_changes(self, **changes: Any) -> "HammerTestSetup":
        """Copy with some settings changed."""
        return replace(self, **changes)


def measurement_setup(**changes: Any) -> HammerTestSetup:
    """Settings of the committed measurement set: not the identification's model.

    Timoshenko beam (Cowper's ``kappa``, ``nu = 0.3``), fractional-derivative
    mounts :data:`MEASUREMENT_LAW` with ``R = 5`` (``k_l = 5 k_t(omega)``) at
    45 deg, the mounts :data:`MEASUREMENT_OFFSETS_M` off the declared
    positions, the continuous engine (:mod:`ematk.virtual_beam`); the
    acquisition chain of :class:`HammerTestSetup` (hammer, 4 g roving
    accelerometer, noise, ranges, planted double hits and overloads).

    Parameters
    ----------
    **changes
        Settings to change (:class:`HammerTestSetup` fields).
    """
    base = HammerTestSetup(theory="timoshenko", support_law=dict(MEASUREMENT_LAW), R=5.0,
                           support_offsets=MEASUREMENT_OFFSETS_M, date="20-Dec-26")
    return base.with_changes(**changes) if changes else base


@dataclass(frozen=True)
class PointRecords:
    """Records of one accelerometer position.

    Parameters
    ----------
    point : MeasurementPoint
    force : ndarray, shape (n_impacts, n_samples)
        Force [N] as recorded (noise, clipping).
    response : ndarray, shape (n_impacts, n_samples)
        Acceleration [m/s^2] as recorded.
    range_force, range_response : float
        Input ranges [N], [m/s^2].
    double_hit : tuple of int
        Indices of the planted double hits.
    overload : tuple of int
        Indices of the overloaded impacts.
    """

    point: MeasurementPoint
    force: np.ndarray
    response: np.ndarray
    range_force: float
    range_response: float
    double_hit: tuple[int, ...]
    overload: tuple[int, ...]


@dataclass(frozen=True)
class HammerTestData:
    """Result of :func:`simulate_hammer_test`.

    Parameters
    ----------
    setup : HammerTestSetup
    seed : int
    runs : tuple of PointRecords
        One per measurement point, in ``setup.points`` order.
    nodes : dict
        ``{node: [x, y, z]}`` test geometry [m] (beam axis along X).
    split_poles_hz : ndarray
        Natural frequencies of the modes handled as pole terms [Hz].
    """

    setup: HammerTestSetup
    seed: int
    runs: tuple[PointRecords, ...]
    nodes: dict
    split_poles_hz: np.ndarray

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return np.arange(self.setup.n_samples) / self.setup.fs

    def truth(self) -> dict:
        """True parameters of the simulated test (for ``truth.json``)."""
        s = self.setup
        beam = s.make_beam()
        L = beam.L
        return {
            "note": "true values of the simulated Fig. 4 test (ematk.simulate); not measured data",
            "seed": int(self.seed),
            "engine": ENGINE_NOTE[s.resolved_engine],
            "supports": support_truth(s),
            "beam": {"preset": s.beam, "E_Pa": beam.E, "rho_kg_m3": beam.rho, "L_m": L, "A_m2": beam.A,
                     "I_m4": beam.I, "theory": s.beam_theory().to_dict()},
            "excitation": {"x_m": s.x_force, "direction": "w", "dof": "1Z+", "tip": s.tip,
                           "contact_duration_s": TIP_DURATION_S[s.tip]},
            "accelerometer_mass_kg": s.accelerometer_mass,
            "points": [
                {"node": r.point.node, "x_m": r.point.x, "direction": r.point.direction,
                 "dof": str(r.point.dof), "double_hit_impacts": list(r.double_hit),
                 "overloaded_impacts": list(r.overload), "range_force_N": r.range_force,
                 "range_response_m_s2": r.range_response}
                for r in self.runs
            ],
            "acquisition": {"fs_hz": s.fs, "n_samples": s.n_samples, "pre_trigger_s": s.pre_trigger,
                            "n_impacts": s.n_impacts, "force_noise_of_range": s.force_noise,
                            "response_noise_of_range": s.response_noise,
                            "anti_alias": {"pass_hz": s.aa_pass, "stop_hz": s.aa_stop}},
            "split_poles_hz": [float(v) for v in self.split_poles_hz],
            "modes_bare_structure": bare_modes(s),
        }


# --------------------------------------------------------------------------- simulation
def _light_modes(system, setup: HammerTestSetup, p: np.ndarray | None = None) -> np.ndarray:
    """Bare-structure modes that do not decay within the simulation period: f_r [Hz].

    Returns a (n_light,) array; the local fit windows use :func:`_fit_half_width`.
    """
    p = _bare_poles(system, setup) if p is None else p
    period = setup.pad * setup.n_samples / setup.fs
    light = p.imag * period < setup.light_decay
    return np.sort(p.real[light] / (2 * np.pi))


def _bare_poles(system, setup: HammerTestSetup) -> np.ndarray:
    """Poles p_r (Im > 0) [rad/s] of the bare structure up to 1.4 x Nyquist."""
    from .beam import exact_modes

    modes = exact_modes(system, f_max=1.4 * setup.fs / 2.0)
    lam2 = np.asarray(modes.lambda2)
    p = np.sqrt(lam2[np.abs(lam2) > 0])
    return np.where(p.imag < 0, -p, p)


def _fit_half_width(f_r: float, f_all: np.ndarray) -> float:
    """Half-width [Hz] of the local pole fit: 8 Hz, less near another mode (>= 0.5 Hz)."""
    others = f_all[np.abs(f_all - f_r) > 1e-6 * max(f_r, 1.0)]
    gap = np.min(np.abs(others - f_r)) if others.size else np.inf
    return float(np.clip(0.4 * gap, 0.5, 8.0))


def _loaded_frf(system, f, x_force, point: MeasurementPoint, m_a: float) -> np.ndarray:
    """Accelerance with the accelerometer mass at the response point, shape (n_f,)."""
    from .beam import exact_frf_array

    f = np.asarray(f, dtype=float)
    a = np.zeros(f.size, complex)
    pos = f > 0
    a_j0 = exact_frf_array(system, f[pos], x_force, [point.x], "w", point.direction)[:, 0, 0]
    if m_a > 0:
        a_jj = exact_frf_array(system, f[pos], point.x, [point.x], point.direction, point.direction)[:, 0, 0]
        a_j0 = a_j0 / (1.0 + m_a * a_jj)
    a[pos] = a_j0
    return a


def _split_poles(system, setup: HammerTestSetup, point: MeasurementPoint, f_light: np.ndarray,
                 p_bare: np.ndarray | None = None):
    """Poles and residues of the loaded FRF near the light bare modes."""
    ps, bs = [], []
    p_bare = _bare_poles(system, setup) if p_bare is None else p_bare
    f_all = np.sort(p_bare.real / (2 * np.pi))
    for fr in f_light:
        half = _fit_half_width(fr, f_all)
        fr = float(fr)
        # the window covers the loaded peak too: a 4 g accelerometer shifts it by < 0.1 %
        fl = fr + np.linspace(-half, half, 41)
        fl = fl[fl > 0]
        a = _loaded_frf(system, fl, setup.x_force, point, setup.accelerometer_mass)
        p, b = fit_local_pole(fl, a, fr)
        if p.imag < 0:
            raise ModelError(f"fitted pole near {fr:.1f} Hz has Im < 0 ({p}); the split failed")
        ps.append(p)
        bs.append(b)
    return np.array(ps, complex), np.array(bs, complex)


def continuous_accelerances(setup: HammerTestSetup, omega: Any, m_a: float, mask: Any = None) -> np.ndarray:
    """Accelerances of every test point for the hammer force, on the continuous beam (n_w, n_points).

    One factorisation per line serves all points: the bare accelerances
    ``A_j0`` (point j from the hammer) and ``A_jj`` (driving point j in the
    measurement direction), and the accelerometer's rigid mass ``m_a`` loads
    point j as ``A_j0 / (1 + m_a A_jj)`` (exact for a point mass on one DOF;
    tests/test_virtual_test.py checks it against the mass in the matrix).

    Parameters
    ----------
    setup : HammerTestSetup
    omega : array_like, shape (n_w,)
        Angular frequencies [rad/s], real or complex (``Im <= 0``).
    m_a : float
        Accelerometer mass [kg] (0: bare structure).
    mask : array_like of bool, optional
        Lines to evaluate (others are 0).

    Returns
    -------
    ndarray, complex, shape (n_w, n_points) [m/s^2/N]
    """
    omega = np.atleast_1d(np.asarray(omega, complex))
    sel = np.ones(omega.size, bool) if mask is None else np.asarray(mask, bool)
    w = omega[sel]
    cb = setup.continuous_model()
    xs = [p.x for p in setup.points]
    dirs = [p.direction for p in setup.points]
    if m_a > 0 and setup.accelerometer_dofs == "translational":
        # the rigid mass loads u and w of its point: a_p = (I + m A_pp)^-1 A_p0 per point (2x2 per line)
        n = len(xs)
        X = cb.receptance(w, [setup.x_force] + xs + xs, ["w"] + ["u"] * n + ["w"] * n, xs + xs, ["u"] * n + ["w"] * n)
        acc = -(w**2)[:, None, None] * X
        j = np.arange(n)
        A0 = np.stack([acc[:, j, 0], acc[:, n + j, 0]], axis=-1)  # (n_w, n, 2) [u, w]
        App = np.empty((w.size, n, 2, 2), complex)
        for a in range(2):
            for b in range(2):
                App[:, :, a, b] = acc[:, a * n + j, 1 + b * n + j]
        ap = np.linalg.solve(np.eye(2) + m_a * App, A0[..., None])[..., 0]
        a_j0 = np.where(np.array(dirs) == "u", ap[..., 0], ap[..., 1])
    else:
        X = cb.receptance(w, [setup.x_force] + xs, ["w"] + dirs, xs, dirs)
        acc = -(w**2)[:, None, None] * X
        a_j0 = acc[:, :, 0]
        if m_a > 0:
            a_jj = np.stack([acc[:, j, 1 + j] for j in range(len(xs))], axis=1)
            a_j0 = a_j0 / (1.0 + m_a * a_jj)
    out = np.zeros((omega.size, len(xs)), complex)
    out[sel] = a_j0
    return out


def simulate_hammer_test(setup: HammerTestSetup | None = None, seed: int = 2026) -> HammerTestData:
    """Simulate the roving-accelerometer impact test.

    Parameters
    ----------
    setup : HammerTestSetup, optional
        Settings (default: the committed measurement set's settings).
    seed : int
        Seed of the :class:`numpy.random.Generator` (PCG64) [-].

    Returns
    -------
    HammerTestData
    """
    setup = setup or HammerTestSetup()
    rng = np.random.default_rng(seed)
    system = setup.make_system()
    beam = system.beam
    fs, n = float(setup.fs), int(setup.n_samples)
    m = setup.pad * n
    f_grid = np.fft.rfftfreq(m, 1.0 / fs)
    aa = anti_alias_gain(f_grid, setup.aa_pass, setup.aa_stop)
    sigma = 8.0 / (n / fs)
    exact = setup.resolved_engine == "exact"
    if exact:
        p_bare = _bare_poles(system, setup)
        f_light = _light_modes(system, setup, p_bare)
    else:
        # the accelerances at omega - i sigma on every line, all points from one solve (also above
        # the anti-aliasing stop: the weighted force f(t) exp(-sigma t) has a little content there)
        f_light = np.zeros(0)
        a_damped = continuous_accelerances(setup, 2 * np.pi * f_grid - 1j * sigma, setup.accelerometer_mass)
    T0 = TIP_DURATION_S[setup.tip]

    runs = []
    for j, point in enumerate(setup.points):
        if exact:
            a_grid = _loaded_frf(system, f_grid, setup.x_force, point, setup.accelerometer_mass)
            poles, residues = _split_poles(system, setup, point, f_light, p_bare)
        k = setup.n_impacts
        order = rng.permutation(k)
        dh = tuple(sorted(int(i) for i in order[: setup.double_hits]))
        ov = tuple(sorted(int(i) for i in order[setup.double_hits : setup.double_hits + setup.overloads]))
        amp = setup.peak_force * (1.0 + setup.force_spread * rng.uniform(-1, 1, k))
        dur = T0 * (1.0 + setup.duration_spread * rng.uniform(-1, 1, k))
        delay = setup.pre_trigger + rng.uniform(0.0, 1.0, k) / fs
        over_factor = rng.uniform(2.0, 3.0, k)
        dh_gap = rng.uniform(1.5e-3, 5e-3, k)
        dh_rel = rng.uniform(0.25, 0.6, k)
        spec = np.empty((k, f_grid.size), complex)
        for i in range(k):
            F = half_sine_spectrum(f_grid, dur[i], amp[i], delay[i])
            if i in dh:
                F = F + half_sine_spectrum(f_grid, dur[i], amp[i] * dh_rel[i], delay[i] + dur[i] + dh_gap[i])
            spec[i] = F
        force_long = np.fft.irfft(spec * (aa * fs)[None, :], m, axis=-1)
        if exact:
            resp = transient_response(force_long, fs, a_grid, poles, residues, n, sigma)
        else:
            resp = damped_response(force_long, fs, a_damped[:, j], n, sigma)
        force = force_long[:, :n]
        # input ranges set on the clean impacts (as an operator's trial hits), then the
        # overloaded impacts hit 2-3 times harder than the force range
        clean = np.array([i not in ov for i in range(k)])
        rf = _range_125(setup.range_headroom * np.max(np.abs(force[clean])))
        rx = _range_125(setup.range_headroom * np.max(np.abs(resp[clean])))
        for i in ov:
            scale = over_factor[i] * rf / np.max(np.abs(force[i]))
            force[i] = force[i] * scale
            resp[i] = resp[i] * scale
        force = force + setup.force_noise * rf * rng.standard_normal(force.shape)
        resp = resp + setup.response_noise * rx * rng.standard_normal(resp.shape)
        force = np.clip(force, -rf, rf)
        resp = np.clip(resp, -rx, rx)
        if setup.adc_bits:
            # ADC quantisation: integer multiples of range / 2^(bits-1), exact in float32
            qf, qx = rf / 2.0 ** (setup.adc_bits - 1), rx / 2.0 ** (setup.adc_bits - 1)
            force = np.round(force / qf) * qf
            resp = np.round(resp / qx) * qx
        runs.append(PointRecords(point, force, resp, rf, rx, dh, ov))

    L = beam.L
    nodes = {1: [0.0, 0.0, 0.0], 2: [setup.support_inset, 0.0, 0.0], 3: [0.1, 0.0, 0.0],
             4: [L - setup.support_inset, 0.0, 0.0]}
    for p in setup.points:
        nodes.setdefault(int(p.node), [float(p.x), 0.0, 0.0])
    nodes = {k_: nodes[k_] for k_ in sorted(nodes)}
    return HammerTestData(setup, int(seed), tuple(runs), nodes, f_light)


def estimate_point_frfs(data: HammerTestData, *, tau: float | None = None, estimator: str = "H1",
                        f_max: float = 3600.0, gates: "GateSettings | None" = None,
                        points: Sequence[int] | None = None) -> "list[AcquisitionResult]":
    """Averaged FRFs of every point run with :func:`ematk.acquire.estimate_frf`.

    Parameters
    ----------
    data : HammerTestData
        Simulated records.
    tau : float, optional
        Exponential window time constant [s].
    estimator : {"H1", "H2", "Hv"}
    f_max : float
        Highest FRF line [Hz].
    gates : GateSettings, optional
        Quality-gate thresholds.
    points : sequence of int, optional
        Indices of the runs to process (default all).

    Returns
    -------
    list of ematk.acquire.AcquisitionResult
        One per run (each FRF has one response, reference ``1Z+``).
    """
    from .acquire import estimate_frf

    out = []
    for j, run in enumerate(data.runs):
        if points is not None and j not in points:
            continue
        out.append(
            estimate_frf(run.force, run.response, data.setup.fs, pre_trigger=data.setup.pre_trigger,
                         estimator=estimator, tau=tau, f_max=f_max, gates=gates,
                         response_dofs=[str(run.point.dof)], reference_dof="1Z+")
        )
    return out


def model_frf(setup: HammerTestSetup, f: Any, tau: float | None = None, *, mass_loaded: bool = True) -> "FRF":
    """Exact model FRFs of the test points, optionally as an exponential window sees them.

    Parameters
    ----------
    setup : HammerTestSetup
        Test settings (support parameters, points, accelerometer mass).
    f : array_like, shape (n_f,)
        Frequency lines [Hz]; with ``tau`` they must lie on the simulation
        grid ``k fs / (pad n_samples)`` (e.g. the record lines ``k fs / n``).
    tau : float, optional
        Exponential window time constant [s].  The result is then the
        Fourier transform of the windowed impulse response
        ``h(t) exp(-t / tau)`` over one record (``-pre_trigger <= t <
        n_samples / fs - pre_trigger``): what noise-free records windowed with
        the same ``tau`` on force and response converge to.  Pole terms are
        shifted exactly (``T(omega - i / tau)``) and truncated at the record
        end analytically, the smooth remainder is windowed in the time domain.
    mass_loaded : bool
        Include the roving accelerometer's mass (as the records do).

    Returns
    -------
    ematk.FRF
        Accelerance (n_f, n_points, 1), reference ``1Z+``.
    """

    f = np.asarray(f, dtype=float).reshape(-1)
    m_a = setup.accelerometer_mass if mass_loaded else 0.0
    data = np.empty((f.size, len(setup.points), 1), complex)
    if setup.resolved_engine == "continuous":
        if tau is None:
            data[:, :, 0] = continuous_accelerances(setup, 2 * np.pi * f, m_a)
        else:
            data[:, :, 0] = _continuous_windowed(setup, f, float(tau), m_a)
        return _model_frf_container(setup, f, data, tau, mass_loaded)
    system = setup.make_system()
    setup_m = setup.with_changes(accelerometer_mass=m_a)
    if tau is None:
        for j, point in enumerate(setup.points):
            data[:, j, 0] = _loaded_frf(system, f, setup.x_force, point, m_a)
    else:
        fs, n = float(setup.fs), int(setup.n_samples)
        m = setup.pad * n
        f_grid = np.fft.rfftfreq(m, 1.0 / fs)
        idx = np.rint(f * m / fs).astype(int)
        if np.any(np.abs(idx * fs / m - f) > 1e-9 * fs) or np.any(idx >= f_grid.size):
            raise DataError("with tau, f must lie on the simulation grid k fs / (pad n_samples)")
        aa = anti_alias_gain(f_grid, setup.aa_pass, setup.aa_stop)
        # the record window: exp(-t / tau) from the start of the record (pre-trigger before
        # the impulse at t = 0) to its end, zero outside (what a record of n samples holds)
        t = np.arange(m) / fs
        t = np.where(np.arange(m) > m // 2, t - m / fs, t)
        inside = (t >= -setup.pre_trigger - 0.5 / fs) & (t < n / fs - setup.pre_trigger - 0.5 / fs)
        w_exp = np.where(inside, np.exp(-np.clip(t, -setup.pre_trigger - 1.0 / fs, None) / float(tau)), 0.0)
        p_bare = _bare_poles(system, setup)
        f_light = _light_modes(system, setup, p_bare)
        w = 2 * np.pi * f_grid
        for j, point in enumerate(setup.points):
            a_grid = _loaded_frf(system, f_grid, setup.x_force, point, m_a)
            poles, residues = _split_poles(system, setup_m, point, f_light, p_bare)
            T = pole_terms(w, poles, residues) if poles.size else 0.0
            # the remainder's impulse response, band limited like the records (aa gain), windowed
            h_rem = np.fft.irfft((a_grid - T) * aa, m)
            rem_w = np.fft.rfft(h_rem * w_exp)
            if poles.size:
                # pole pairs windowed and truncated at the record end t_e:
                # b/(p' - w) (1 - exp(i (p' - w) t_e)), p' = p + i/tau, and the same for q = -conj(p)
                t_e = n / fs - setup.pre_trigger
                ww = w[:, None]
                ps = poles[None, :] + 1j / float(tau)
                qs = -np.conj(poles)[None, :] + 1j / float(tau)
                term = residues[None, :] * (1 - np.exp(1j * (ps - ww) * t_e)) / (ps - ww)
                term -= np.conj(residues)[None, :] * (1 - np.exp(1j * (qs - ww) * t_e)) / (qs - ww)
                Tw = term.sum(axis=1) * aa
            else:
                Tw = 0.0
            with np.errstate(divide="ignore", invalid="ignore"):
                full = np.where(aa > 0, (rem_w + Tw) / np.where(aa > 0, aa, 1.0), np.nan)
            data[:, j, 0] = full[idx]
    return _model_frf_container(setup, f, data, tau, mass_loaded)


def _model_frf_container(setup: HammerTestSetup, f: np.ndarray, data: np.ndarray, tau: float | None,
                         mass_loaded: bool) -> "FRF":
    from .frf import FRF

    nodes = {1: [0.0, 0.0, 0.0]}
    for p in setup.points:
        nodes[int(p.node)] = [float(p.x), 0.0, 0.0]
    name = "exact model" if setup.resolved_engine == "exact" else "continuous model"
    return FRF(f, data, [str(p.dof) for p in setup.points], ["1Z+"], kind="accelerance",
               metadata={"name": name, WINDOW_KEY: window_metadata(tau), "mass_loaded": bool(mass_loaded),
                         "nodes": nodes})


def _grid_index(setup: HammerTestSetup, f: np.ndarray) -> np.ndarray:
    fs, m = float(setup.fs), setup.pad * int(setup.n_samples)
    idx = np.rint(f * m / fs).astype(int)
    if np.any(np.abs(idx * fs / m - f) > 1e-9 * fs) or np.any(idx >= m // 2 + 1) or np.any(idx < 0):
        raise DataError("with tau, f must lie on the simulation grid k fs / (pad n_samples)")
    return idx


def _continuous_windowed(setup: HammerTestSetup, f: np.ndarray, tau: float, m_a: float) -> np.ndarray:
    """What noise-free windowed records of the continuous engine converge to, (n_f, n_points).

    An anti-alias-filtered unit impulse at the trigger ``t0 = pre_trigger``
    drives the structure (:func:`damped_response`, as the records); force and
    response are windowed by ``exp(-(t - t0) / tau)`` over one record and
    transformed on the zero-padded simulation grid: ``Y_w / F_w``.
    """
    idx = _grid_index(setup, f)
    fs, n = float(setup.fs), int(setup.n_samples)
    m = setup.pad * n
    f_grid = np.fft.rfftfreq(m, 1.0 / fs)
    aa = anti_alias_gain(f_grid, setup.aa_pass, setup.aa_stop)
    sigma = 8.0 / (n / fs)
    t0 = float(setup.pre_trigger)
    imp = np.fft.irfft(aa * np.exp(-2j * np.pi * f_grid * t0), m)[None, :]
    acc = continuous_accelerances(setup, 2 * np.pi * f_grid - 1j * sigma, m_a)
    win = np.exp(-(np.arange(n) / fs - t0) / tau)
    F = np.fft.rfft(imp[0, :n] * win, m)
    out = np.empty((f.size, acc.shape[1]), complex)
    for j in range(acc.shape[1]):
        y = damped_response(imp, fs, acc[:, j], n, sigma)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            out[:, j] = (np.fft.rfft(y * win, m) / F)[idx]
    return out


def time_records(data: HammerTestData, *, name: str = "beam_fig4",
                 note: str = "simulated by ematk simulate (not measured data)") -> "list[UFFRecord]":
    """UFF records of the raw test as a lab system exports them.

    Header (151), units (164, SI), geometry (15) and one 58 time record per
    channel and impact (function type 1, 4-byte reals, marked binary):
    force records at ``1Z+`` (ordinate specific data type 13, "N"),
    acceleration records at the accelerometer DOF (type 12, "m/s^2");
    ``load_case_id`` = run (point) number, ``ver_num`` = impact number
    (1-based); the abscissa is time [s] from ``-pre_trigger``.

    Parameters
    ----------
    data : HammerTestData
    name : str
        Test name (dataset 151 model name, ID line 1).
    note : str
        ID line 5 of every record.

    Returns
    -------
    list of ematk.io.UFFRecord
    """
    from .io import UFFRecord

    s = data.setup
    recs = [
        UFFRecord(151, {
            "model_name": name, "description": "virtual hammer test of the Fig. 4 set-up (simulated)",
            "db_app": "ematk", "date_db_created": s.date, "time_db_created": "00:00:00",
            "version_db1": "0", "version_db2": "0", "file_type": "0", "date_db_saved": s.date,
            "time_db_saved": "00:00:00", "program": "ematk simulate", "date_file_written": s.date,
            "time_file_written": "00:00:00"}),
        UFFRecord(164, {"units_code": 1, "units_description": "SI", "temp_mode": 2, "length": 1.0,
                        "force": 1.0, "temp": 1.0, "temp_offset": 273.15}),
        UFFRecord(15, {}, data={"node": np.array(list(data.nodes), dtype=np.int64),
                                "xyz": np.array(list(data.nodes.values()), dtype=float)}),
    ]
    inc = 1.0 / s.fs
    base = {
        "id1": name, "id3": f"{s.date} 00:00:00", "id5": note, "func_type": 1, "ref_node": 1, "ref_dir": 3,
        "ord_data_type": 2, "abscissa_spacing": 1, "abscissa_min": -s.pre_trigger, "abscissa_inc": inc,
        "abscissa_spec_data_type": 17, "abscissa_axis_lab": "Time", "abscissa_axis_units_lab": "s",
        "binary": True, "byte_ordering": 1,
    }
    fid = 0
    for j, run in enumerate(data.runs, start=1):
        dof = run.point.dof
        for i in range(s.n_impacts):
            for what in ("force", "response"):
                fid += 1
                h = dict(base)
                h.update(func_id=fid, ver_num=i + 1, load_case_id=j)
                if what == "force":
                    h.update(id2=f"run {j} ({dof}) impact {i + 1}: force 1Z+",
                             id4=f"fs {s.fs:g} Hz, pre-trigger {s.pre_trigger:g} s, range {run.range_force:g} N",
                             rsp_node=1, rsp_dir=3, ordinate_spec_data_type=13, ordinate_axis_lab="Force",
                             ordinate_axis_units_lab="N")
                    y = run.force[i]
                else:
                    h.update(id2=f"run {j} ({dof}) impact {i + 1}: acceleration {dof}",
                             id4=f"fs {s.fs:g} Hz, pre-trigger {s.pre_trigger:g} s, "
                                 f"range {run.range_response:g} m/s^2 sensor_mass_kg={s.accelerometer_mass:.6g}",
                             rsp_node=dof.node, rsp_dir=dof.uff_code, ordinate_spec_data_type=12,
                             ordinate_axis_lab="Acceleration", ordinate_axis_units_lab="m/s^2")
                    y = run.response[i]
                recs.append(UFFRecord(58, h, x=None, y=np.asarray(y, dtype=np.float32).astype(float)))
    return recs
