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
    "PointRecords",
    "HammerTestData",
    "half_sine_spectrum",
    "anti_alias_gain",
    "fit_local_pole",
    "pole_terms",
    "transient_response",
    "simulate_hammer_test",
    "default_points",
    "estimate_point_frfs",
    "model_frf",
    "time_records",
]

#: Half-sine contact duration of the hammer tips on the steel beam [s].
TIP_DURATION_S: dict[str, float] = {"soft": 2.0e-3, "medium": 0.6e-3, "hard": 0.2e-3}


# --------------------------------------------------------------------------- pure helpers
def half_sine_spectrum(f: Any, duration: float, amplitude: float = 1.0, delay: float = 0.0) -> np.ndarray:
    """Continuous Fourier transform of a delayed half-sine force pulse.

    ``f(t) = amplitude sin(pi (t - delay) / duration)`` for
    ``delay <= t <= delay + duration``, else 0; transform
    ``F(omega) = int f(t) exp(-i omega t) dt``.

    Parameters
    ----------
    f : array_like
        Frequency [Hz] (real, or complex for a damped evaluation).
    duration : float
        Contact duration [s].
    amplitude : float
        Peak force [N].
    delay : float
        Start time of the pulse [s].

    Returns
    -------
    ndarray, complex
        Spectrum [N s].
    """
    if not duration > 0:
        raise DataError(f"pulse duration must be > 0 s, got {duration!r}")
    w = 2.0 * np.pi * np.asarray(f, dtype=complex)
    a = np.pi / duration
    near = np.abs(np.abs(w) - a) < 1e-6 * a
    # at omega = +-a the 0/0 limit is -i amplitude duration / 2 * sign
    w_safe = np.where(near, w + 1e-3 * a, w)
    val = amplitude * a * (1.0 + np.exp(-1j * w_safe * duration)) / (a**2 - w_safe**2)
    lim = -1j * amplitude * duration / 2.0 * np.sign(w.real)
    val = np.where(near, lim, val)
    return val * np.exp(-1j * w * delay)


def anti_alias_gain(f: Any, f_pass: float, f_stop: float) -> np.ndarray:
    """Zero-phase anti-aliasing gain: 1 up to ``f_pass``, raised-cosine to 0 at ``f_stop`` [-].

    Applied identically to force and response (matched channels), so FRFs are
    unaffected.  Reaching exactly 0 before Nyquist keeps the sampled pulse
    free of the slowly decaying ringing a spectral step at Nyquist would give.
    """
    f = np.abs(np.asarray(f, dtype=float))
    if not 0 < f_pass < f_stop:
        raise DataError(f"anti-alias band needs 0 < f_pass < f_stop, got {f_pass}, {f_stop}")
    u = np.clip((f - f_pass) / (f_stop - f_pass), 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * u))


def pole_terms(omega: Any, p: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Sum of causal pole pairs ``b / (p - omega) + conj(b) / (conj(p) + omega)``.

    Parameters
    ----------
    omega : array_like, shape (n_f,)
        Angular frequency [rad/s], real or complex.
    p : ndarray, shape (n_poles, ...)
        Poles (Im > 0) [rad/s].
    b : ndarray, shape (n_poles, ...)
        Residues, broadcastable with ``p``.

    Returns
    -------
    ndarray, shape (n_f, ...)
    """
    w = np.asarray(omega)
    wb = w.reshape(w.shape + (1,) * np.ndim(p))
    return np.sum(b / (p - wb) + np.conj(b) / (np.conj(p) + wb), axis=w.ndim)


def fit_local_pole(f: np.ndarray, a: np.ndarray, f0: float) -> tuple[complex, complex]:
    """Pole and residue of one isolated resonance from exact FRF samples around it.

    Model ``(p - omega) a(omega) = n0 + n1 d + n2 d^2 + n3 d^3`` with
    ``d = (omega - omega0) / Omega`` (a smooth remainder absorbed in the
    cubic), solved as a linear least-squares problem for ``p`` and ``n_k``;
    the residue is ``b = n(d(p))``.

    Parameters
    ----------
    f : ndarray, shape (n,)
        Frequencies around the resonance [Hz] (n >= 8).
    a : ndarray, shape (n,)
        FRF values there.
    f0 : float
        Centre frequency [Hz].

    Returns
    -------
    p, b : complex
        Pole [rad/s] and residue (FRF units x rad/s).
    """
    w = 2.0 * np.pi * np.asarray(f, dtype=float)
    w0 = 2.0 * np.pi * f0
    scale = max(np.max(np.abs(w - w0)), 1e-12)
    d = (w - w0) / scale
    M = np.column_stack([a, -np.ones_like(d), -d, -(d**2), -(d**3)]).astype(complex)
    rhs = a * w
    col = np.linalg.norm(M, axis=0)
    sol, *_ = np.linalg.lstsq(M / col, rhs, rcond=None)
    sol = sol / col
    p = complex(sol[0])
    dp = (p - w0) / scale
    b = complex(sol[1] + sol[2] * dp + sol[3] * dp**2 + sol[4] * dp**3)
    return p, b


def transient_response(
    force_long: np.ndarray,
    fs: float,
    frf_grid: np.ndarray,
    poles: np.ndarray,
    residues: np.ndarray,
    n_keep: int,
    sigma: float,
) -> np.ndarray:
    """Causal transient response to force records from an FRF split into remainder + poles.

    Parameters
    ----------
    force_long : ndarray, shape (n_impacts, m)
        Force samples on the periodic simulation grid of ``m`` samples [N]
        (the pulse near the start, zero-ish elsewhere).
    fs : float
        Sample rate [Hz].
    frf_grid : ndarray, shape (m // 2 + 1,)
        FRF on the rfft lines of the grid (e.g. [m/s^2/N]).
    poles, residues : ndarray, shape (n_poles,)
        Pole terms split off (see :func:`pole_terms`); may be empty.
    n_keep : int
        Samples returned (the record length) [-].
    sigma : float
        Damping of the numerical Laplace step [1/s]; ``sigma * n_keep / fs``
        of about 8 keeps round-off (``exp(sigma t)``) and wrap-around
        (``exp(-sigma m / fs)``) negligible for ``m >= 4 n_keep``.

    Returns
    -------
    ndarray, shape (n_impacts, n_keep)
    """
    m = force_long.shape[-1]
    f = np.fft.rfftfreq(m, 1.0 / fs)
    w = 2.0 * np.pi * f
    F = np.fft.rfft(force_long, axis=-1)
    if poles.size:
        T = pole_terms(w, poles, residues)
        rem = frf_grid - T
    else:
        rem = frf_grid
    y = np.fft.irfft(F * rem[None, :], m, axis=-1)[..., :n_keep]
    if poles.size:
        t = np.arange(m) / fs
        Fw = np.fft.rfft(force_long * np.exp(-sigma * t)[None, :], axis=-1)
        Tw = pole_terms(w - 1j * sigma, poles, residues)
        yw = np.fft.irfft(Fw * Tw[None, :], m, axis=-1)[..., :n_keep]
        y = y + yw * np.exp(sigma * t[:n_keep])[None, :]
    return y


def _range_125(x: float) -> float:
    """Smallest value of the 1-2-5 series >= x (an input range)."""
    if not x > 0:
        return 1.0
    e = np.floor(np.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**e >= x * (1 - 1e-12):
            return float(m * 10.0**e)
    return float(10.0 ** (e + 1))  # pragma: no cover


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

    def __post_init__(self) -> None:
        if self.tip not in TIP_DURATION_S:
            raise DataError(f"hammer tip must be one of {sorted(TIP_DURATION_S)}, got {self.tip!r}")
        if self.beam not in ("paper", "paper_printed"):
            raise DataError(f"beam must be 'paper' or 'paper_printed', got {self.beam!r}")
        if self.pad < 4:
            raise DataError(f"pad must be >= 4, got {self.pad}")
        if self.double_hits + self.overloads > self.n_impacts:
            raise DataError("more planted double hits and overloads than impacts")

    def make_beam(self) -> "Beam":
        """The :class:`ematk.beam.Beam` preset."""
        from .beam import Beam

        return Beam.paper(printed=self.beam == "paper_printed")

    def make_system(self) -> "BeamSystem":
        """The :class:`ematk.beam.BeamSystem` of the test."""
        from .beam import paper_setup

        beam = self.make_beam()
        xs = (self.support_inset, beam.L - self.support_inset)
        return paper_setup(self.kbar, self.R, self.gamma, self.theta_deg, x_supports=xs, beam=beam)

    def to_dict(self) -> dict:
        """Plain dict (points as lists)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "points"}
        d["points"] = [{"node": p.node, "x": p.x, "direction": p.direction} for p in self.points]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "HammerTestSetup":
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        pts = tuple(MeasurementPoint(int(p["node"]), float(p["x"]), str(p["direction"])) for p in d.pop("points"))
        return cls(points=pts, **d)

    def with_changes(self, **changes: Any) -> "HammerTestSetup":
        """Copy with some settings changed."""
        return replace(self, **changes)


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
            "supports": {
                "kbar": s.kbar,
                "R": s.R,
                "gamma": s.gamma,
                "theta_deg": s.theta_deg,
                "x_supports_m": [s.support_inset, L - s.support_inset],
                "k_t_N_per_m": s.kbar * beam.EI / L**3,
                "k_l_N_per_m": s.R * s.kbar * beam.EI / L**3,
                "model": "ematk.beam.paper_setup(kbar, R, gamma, theta_deg, x_supports)",
            },
            "beam": {"preset": s.beam, "E_Pa": beam.E, "rho_kg_m3": beam.rho, "L_m": L, "A_m2": beam.A,
                     "I_m4": beam.I},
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
            "modes_bare_structure": self._modes(),
        }

    def _modes(self) -> dict:
        """Exact complex modes of the bare structure (no accelerometer) up to 4 kHz."""
        from .beam import exact_modes

        modes = exact_modes(self.setup.make_system(), f_max=4000.0)
        keep = np.asarray(modes.f_hz) > 0
        return {
            "f_hz": [float(v) for v in np.asarray(modes.f_hz)[keep]],
            "eta": [float(v) for v in np.asarray(modes.eta)[keep]],
            "note": "lambda_r^2 = omega_r^2 (1 + i eta_r), f_r = omega_r / 2 pi; FRFs in beam_fig4_frf.* "
                    "also carry the accelerometer mass and the exponential window's 2/(omega tau)",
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
    p_bare = _bare_poles(system, setup)
    f_light = _light_modes(system, setup, p_bare)
    T0 = TIP_DURATION_S[setup.tip]

    runs = []
    for point in setup.points:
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
        resp = transient_response(force_long, fs, a_grid, poles, residues, n, sigma)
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
    from .frf import FRF

    f = np.asarray(f, dtype=float).reshape(-1)
    system = setup.make_system()
    m_a = setup.accelerometer_mass if mass_loaded else 0.0
    setup_m = setup.with_changes(accelerometer_mass=m_a)
    data = np.empty((f.size, len(setup.points), 1), complex)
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
    nodes = {1: [0.0, 0.0, 0.0]}
    for p in setup.points:
        nodes[int(p.node)] = [float(p.x), 0.0, 0.0]
    return FRF(f, data, [str(p.dof) for p in setup.points], ["1Z+"], kind="accelerance",
               metadata={"name": "exact model", WINDOW_KEY: window_metadata(tau), "mass_loaded": bool(mass_loaded),
                         "nodes": nodes})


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
