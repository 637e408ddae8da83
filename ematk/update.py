"""Model updating: identify physical model parameters from measured FRFs.

:func:`update` fits the parameters of a model (an :class:`lmfit.Parameters`
set with bounds, ``vary`` flags and expressions) to one or several measured
:class:`ematk.FRF` objects.  The default model, :class:`PaperBeamBuilder`,
is the paper's beam on two opposing inclined viscoelastic supports (Noll,
Dreyer & Singh, Eq. 34 sense) with the exact direct solution of
:mod:`ematk.beam`; its parameters are the support stiffness
``kbar = k_t L^3 / (E I)``, the stiffness ratio ``R = k_l / k_t`` and the
loss factor ``gamma`` (optionally the inclination ``theta``, a separate loss
factor ``gamma2`` of the second support, the support positions ``x1``,
``x2`` and the beam's ``E`` and ``rho``).

Stages (no hand-tuned start values are needed):

1. *Start values* from the test's resonance peaks and the rigid-body
   formulas of the paper's Section 5, generalised to supports at any
   position (:func:`rigid_body_start`).
2. *Global stage* on a cheap objective (log-magnitude residual on a
   decimated, log-spaced set of ``n_lines_global`` lines): ``n_starts``
   scrambled-Sobol candidates plus the data-driven start, then local
   least squares from the ``n_local`` best candidates and from the start
   (``"multistart"``), or
   :func:`scipy.optimize.differential_evolution` (``"de"``).  Both accept a
   :class:`concurrent.futures.Executor` (threads, processes, a
   ``dask.distributed`` client's executor ...); the model builder must then
   be picklable.
3. *Polish* with :func:`lmfit.minimize` (Levenberg-Marquardt) on the full
   objective, which also gives standard errors and correlations.

Objectives (``objective=``): ``"complex"`` (real and imaginary parts of the
relative complex difference stacked explicitly), ``"logmag"`` (log-magnitude
difference), ``"modal"`` (relative frequency and loss-factor errors and
``1 - MAC`` against a modal table), or a sequence of them.  Coherence
weighting, user weights and a frequency band apply to the FRF terms.

Notes
-----
Transverse (``w``-``w``) FRFs of the opposing pair are invariant under
``(kbar, R, theta) -> (kbar R, 1/R, 90 deg - theta)``: the support matrices
are the same up to the sign of the coupling term, i.e. the mirror
``w -> -w``.  At the paper's 45 deg, ``R`` and ``1/R`` therefore cannot be
told apart from ``w``-``w`` data, and the default bounds keep ``R >= 1``.
"""

from __future__ import annotations

import copy
import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from ._update_objectives import (
    CostJob,
    LocalJob,
    ParameterSpace,
    Problem,
    ScalarCost,
    ValuesCostJob,
    band_residuals,
    coherence_weights,
    convert_kind,
    frac,
    pick_peaks,
)
from .errors import DataError, UpdateError
from .frf import FRF
from .modal.window import window_tau_from_metadata

if TYPE_CHECKING:  # pragma: no cover
    import lmfit


def _lmfit():
    """The lmfit module, imported on first use (``import lmfit`` loads matplotlib)."""
    import lmfit

    return lmfit

__all__ = [
    "update",
    "sweep",
    "SweepResult",
    "UpdateResult",
    "UpdateWarning",
    "ModelBuilder",
    "PaperBeamBuilder",
    "rigid_body_matrices",
    "rigid_body_frequencies",
    "rigid_body_start",
    "sensitivity_svd",
    "window_tau_from_metadata",
    "accelerometer_mass_from_metadata",
    "fig4_supports",
    "FIG4_SUPPORT_INSET",
    "FRAC_POOR_FIT",
]

#: Support inset [m] of the paper's Fig. 4 test: the supports sit 0.05 m inside each end of the
#: beam, at ``(FIG4_SUPPORT_INSET, L - FIG4_SUPPORT_INSET)``.  Default of ``ematk update`` and
#: ``ematk report`` (``--model paper``).
FIG4_SUPPORT_INSET = 0.05

#: FRAC [-] below which :func:`update` flags a fit as poor (``UpdateResult.poor_fit``).
FRAC_POOR_FIT = 0.9


def fig4_supports(L: float, inset: float = FIG4_SUPPORT_INSET) -> tuple[float, float]:
    """Support positions ``(inset, L - inset)`` [m] of the paper's Fig. 4 test.

    Parameters
    ----------
    L : float
        Beam length [m].
    inset : float
        Distance of each support from its beam end [m].
    """
    return float(inset), float(L) - float(inset)


class UpdateWarning(UserWarning):
    """An update result is doubtful (unidentifiable parameters, no convergence ...)."""


# --------------------------------------------------------------- protocol
@runtime_checkable
class ModelBuilder(Protocol):
    """What :func:`update` needs from a model.

    A builder maps parameter values and frequency lines to a model FRF array
    at the test's DOFs.  It must be picklable to be used with a process
    executor.

    Attributes
    ----------
    kind : str
        FRF kind the builder returns ("receptance", "mobility" or
        "accelerance"); :func:`update` converts to the test's kind.

    Methods
    -------
    __call__(values, f) -> ndarray, shape (n_f, n_out, n_in)
        ``values``: ``{name: value}`` of every parameter; ``f``: lines [Hz].
    default_params() -> lmfit.Parameters
        Parameters with sensible bounds (optional; used when ``params`` is None).
    start_values(f, data, weight) -> dict (optional)
        Data-driven start values from the measured FRF (``weight``: per-line
        weights from the coherence, or None).
    modes(values, f_max) -> (f_hz, eta, shapes) (optional)
        Model modes for the ``"modal"`` objective; ``shapes`` (n_modes, n_out).
    modal_table(values, f_max) (optional)
        A :class:`ematk.modal.ModalTable` of the model for the result.
    """

    kind: str

    def __call__(self, values: Mapping[str, float], f: np.ndarray) -> np.ndarray: ...  # pragma: no cover


# --------------------------------------------------------- rigid-body model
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
    ``omega_2^2 = kbar EI (R + 1) / (m L^3)``.
    """
    M, K = rigid_body_matrices(mass, L, kt, R, theta_deg, x_supports)
    d = 1.0 / np.sqrt(np.diag(M))
    w2 = np.linalg.eigvalsh(K * d[:, None] * d[None, :])
    return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)


def rigid_body_start(
    f_peaks: Sequence[float],
    mass: float,
    L: float,
    EI: float,
    theta_deg: float = 45.0,
    x_supports: Sequence[float] | None = None,
    R_range: tuple[float, float] = (1.0, 100.0),
) -> tuple[float, float]:
    """Start values of ``kbar`` and ``R`` from the lowest measured resonances.

    The three rigid-body frequencies scale with ``sqrt(k_t)`` and their
    ratios depend on ``R`` only, so ``R`` follows from the ratios of the
    lowest measured peaks and ``k_t`` from their level (least squares on
    ``ln f``).  With fewer than three peaks, the lowest peak is taken as the
    transverse translation mode and ``R`` as the geometric centre of
    ``R_range``.  Valid while the supports are soft compared with the beam
    (``kbar`` up to about 10-100); a stiffer system only gives a rough start
    for the global stage.

    Parameters
    ----------
    f_peaks : sequence of float
        Measured resonance frequencies [Hz], increasing.
    mass : float
        Beam mass [kg].
    L : float
        Beam length [m].
    EI : float
        Bending stiffness [N m^2].
    theta_deg : float
        Support inclination [deg].
    x_supports : (float, float), optional
        Support positions [m]; default ``(0, L)``.
    R_range : (float, float)
        Search range of ``R`` [-].

    Returns
    -------
    kbar, R : float
        Non-dimensional support stiffness ``k_t L^3 / EI`` [-] and stiffness ratio [-].
    """
    fp = np.sort(np.asarray(f_peaks, dtype=float))
    fp = fp[fp > 0][:3]
    if fp.size == 0:
        raise UpdateError("no resonance peak to derive rigid-body start values from")
    kt_unit = EI / L**3  # kbar = 1
    if fp.size < 3:
        R = float(np.sqrt(R_range[0] * R_range[1]))
        f_hat = rigid_body_frequencies(mass, L, kt_unit, R, theta_deg, x_supports)
        # the transverse translation mode: the middle one for the symmetric set-up
        kbar = (fp[0] / f_hat[1]) ** 2
        return float(kbar), R
    Rs = np.geomspace(R_range[0], R_range[1], 200)
    best = (np.inf, 1.0, 1.0)
    lf = np.log(fp)
    for R in Rs:  # 200 tiny 3x3 eigenproblems
        lh = np.log(np.maximum(rigid_body_frequencies(mass, L, kt_unit, R, theta_deg, x_supports), 1e-12))
        c = np.mean(lf - lh)
        err = float(np.sum((lf - lh - c) ** 2))
        if err < best[0]:
            best = (err, float(R), float(np.exp(2 * c)))
    return best[2], best[1]


# -------------------------------------------------------- paper beam builder
#: DOF direction -> (beam model direction, sense).  ``u`` is +X, ``w`` is +Z and the slope
#: ``dw/dx`` is a rotation about -Y (as :func:`ematk.beam.fe.point_labels` labels it); a scalar
#: DOF (no direction) is taken as transverse.
_DIR_OF_DOF = {"Z": ("w", 1), "X": ("u", 1), "RY": ("slope", -1), "": ("w", 1)}


def _beam_fn(name: str):
    """Function ``name`` of :mod:`ematk.beam` (falling back to its submodules)."""
    import importlib

    from . import beam as bm

    fn = getattr(bm, name, None)
    if fn is not None:
        return fn
    for sub in ("exact", "fe", "rigid"):
        try:
            mod = importlib.import_module(f".beam.{sub}", __package__)
        except ImportError:
            continue
        if hasattr(mod, name):
            return getattr(mod, name)
    raise UpdateError(f"ematk.beam provides no {name}()")


def accelerometer_mass_from_metadata(metadata: Mapping | None) -> float | None:
    """Roving-accelerometer mass [kg] recorded in an FRF's metadata, if any.

    Looks for ``metadata["accelerometer_mass_kg"]`` (written by
    :mod:`ematk.simulate` / ``ematk simulate`` and round-tripped through UFF
    58 ID line 4 as ``sensor_mass_kg=...`` by :mod:`ematk.io`), then
    ``sensor_mass_kg``.

    Parameters
    ----------
    metadata : mapping or None
        FRF metadata.

    Returns
    -------
    float or None
        Mass [kg] (0 is a valid record: no loading); None when not recorded.

    Raises
    ------
    DataError
        A recorded value that is not a finite number >= 0.
    """
    if not metadata:
        return None
    for key in ("accelerometer_mass_kg", "sensor_mass_kg"):
        if key in metadata and metadata[key] is not None:
            v = metadata[key]
            try:
                m = float(v)
            except (TypeError, ValueError):
                raise DataError(f"accelerometer mass metadata[{key!r}] is not a number: {v!r}") from None
            if not (math.isfinite(m) and m >= 0):
                raise DataError(f"accelerometer mass metadata[{key!r}] must be >= 0 kg, got {v!r}")
            return m
    return None


def _check_tau(tau: Any) -> float | None:
    if tau is None:
        return None
    try:
        t = float(tau)
    except (TypeError, ValueError):
        raise UpdateError(f"window_tau must be an exponential window time constant > 0 s, got {tau!r}") from None
    if not (math.isfinite(t) and t > 0):
        raise UpdateError(f"window_tau must be an exponential window time constant > 0 s, got {tau!r}")
    return t


def _dof_dir(dof) -> tuple[str, int]:
    from .dof import DOF

    d = DOF.parse(dof)
    if d.direction not in _DIR_OF_DOF:
        raise DataError(
            f"DOF {d}: the beam model has transverse (Z), axial (X) and slope (RY) DOFs only"
        )
    direction, sense = _DIR_OF_DOF[d.direction]
    return direction, sense * d.sign


class PaperBeamBuilder:
    """Model builder for the paper's beam on two opposing inclined supports.

    Parameters
    ----------
    beam : ematk.beam.Beam, optional
        Beam properties; default ``Beam.paper()`` (E = 206.8 GPa, L = 0.9144 m,
        1 in x 2 in steel bar).
    x_force : float or sequence of float
        Excitation positions [m] along the beam (one per FRF input).
    x_response : float or sequence of float
        Response positions [m] (one per FRF output).
    force_dir, response_dir : str or sequence of str
        ``"w"`` (transverse), ``"u"`` (axial) or ``"slope"``, scalar or one per
        input/output.
    force_sign, response_sign : float or sequence of float
        +1/-1 sense of each DOF relative to the model's axes.
    kind : str
        FRF kind returned ("receptance", "mobility", "accelerance").
    model : {"exact", "fe"}
        Exact direct solution (default; no discretisation error) or the FE
        model with ``n_elements`` elements.
    n_elements : int
        Number of elements of the FE model [-].
    theta_deg : float
        Support inclination [deg] used when ``theta`` is not a parameter.
    x_supports : (float, float), optional
        Support positions [m] used when ``x1``/``x2`` are not parameters;
        default ``(0, L)``.
    accelerometer_mass : float
        Mass [kg] of a roving accelerometer at each response point, acting
        in the measurement direction: each output is mass-loaded on its own,
        ``H_j0 / (1 + m_a A_jj)`` with the driving-point accelerance
        ``A_jj`` (one extra model solution per call).  0 (default): no
        loading.
    window_tau : float, optional
        Time constant [s] of the exponential window ``exp(-t / tau)`` the
        test FRFs were estimated with.  The model FRFs are then those the
        same window sees, evaluated exactly at ``omega - i / tau``
        (``exp_window_tau`` of :func:`ematk.beam.exact_frf_array` /
        :func:`ematk.beam.fe.fe_frf_array`; mass loading and kind conversion
        at the same complex frequency).  The modes (:meth:`modes`,
        :meth:`modal_table`) stay those of the structure.  Default None:
        no window.

    Notes
    -----
    Parameter names understood in ``values``: ``kbar``, ``R``, ``gamma``
    (required) and ``theta`` [deg], ``gamma2``, ``x1``, ``x2`` [m], ``E``
    [Pa], ``rho`` [kg/m^3] (optional).
    """

    def __init__(
        self,
        beam: Any = None,
        x_force: float | Sequence[float] = 0.0,
        x_response: float | Sequence[float] = 0.1,
        force_dir: str | Sequence[str] = "w",
        response_dir: str | Sequence[str] = "w",
        force_sign: float | Sequence[float] = 1.0,
        response_sign: float | Sequence[float] = 1.0,
        kind: str = "accelerance",
        model: str = "exact",
        n_elements: int = 18,
        theta_deg: float = 45.0,
        x_supports: Sequence[float] | None = None,
        accelerometer_mass: float = 0.0,
        window_tau: float | None = None,
    ) -> None:
        from .beam import Beam

        if model not in ("exact", "fe"):
            raise UpdateError(f"model must be 'exact' or 'fe', got {model!r}")
        self.beam = Beam.paper() if beam is None else beam
        self.x_force = np.atleast_1d(np.asarray(x_force, dtype=float))
        self.x_response = np.atleast_1d(np.asarray(x_response, dtype=float))
        n_in, n_out = self.x_force.size, self.x_response.size
        self.force_dir = [force_dir] * n_in if isinstance(force_dir, str) else list(force_dir)
        self.response_dir = [response_dir] * n_out if isinstance(response_dir, str) else list(response_dir)
        self.force_sign = np.broadcast_to(np.asarray(force_sign, dtype=float), (n_in,)).copy()
        self.response_sign = np.broadcast_to(np.asarray(response_sign, dtype=float), (n_out,)).copy()
        if len(self.force_dir) != n_in or len(self.response_dir) != n_out:
            raise UpdateError("force_dir/response_dir must match the number of positions")
        self.kind = kind
        self.model = model
        self.n_elements = int(n_elements)
        self.theta_deg = float(theta_deg)
        L = float(self.beam.L)
        self.x_supports = (0.0, L) if x_supports is None else (float(x_supports[0]), float(x_supports[1]))
        self.accelerometer_mass = float(accelerometer_mass)
        if not np.isfinite(self.accelerometer_mass) or self.accelerometer_mass < 0:
            raise UpdateError(f"accelerometer_mass must be >= 0 kg, got {accelerometer_mass!r}")
        self.window_tau = _check_tau(window_tau)

    def __repr__(self) -> str:
        win = "" if self.window_tau is None else f", window_tau={self.window_tau:g}"
        mass = "" if not self.accelerometer_mass else f", accelerometer_mass={self.accelerometer_mass:g}"
        return (
            f"PaperBeamBuilder(model={self.model!r}, x_force={self.x_force.tolist()}, "
            f"x_response={self.x_response.tolist()}, x_supports={self.x_supports}, kind={self.kind!r}{win}{mass})"
        )

    def with_window(self, window_tau: float | None) -> "PaperBeamBuilder":
        """A copy of this builder with the exponential window ``window_tau`` [s] (None: no window)."""
        out = copy.copy(self)
        out.window_tau = _check_tau(window_tau)
        return out

    # ---------------------------------------------------------------- setup
    @classmethod
    def from_frf(
        cls,
        frf: FRF,
        x_response: float | Sequence[float] | None = None,
        x_reference: float | Sequence[float] | None = None,
        window_tau: float | None = None,
        use_file_window: bool = True,
        accelerometer_mass: float | None = None,
        use_file_mass: bool = True,
        **kwargs: Any,
    ) -> "PaperBeamBuilder":
        """Builder at the DOFs of a measured FRF.

        Positions come from ``frf.metadata["nodes"]`` (``{node: [x, y, z]}``
        [m], beam axis along X) unless given; DOF direction Z is transverse
        (``w``), X axial (``u``), RY the slope; a ``-`` DOF flips the sign.
        The exponential window is the FRF's own
        (``frf.metadata["window"]["exponential_tau_s"]``, see
        :func:`window_tau_from_metadata`) unless ``window_tau`` is given;
        likewise the roving accelerometer's mass
        (``frf.metadata["accelerometer_mass_kg"]``, see
        :func:`accelerometer_mass_from_metadata`) unless
        ``accelerometer_mass`` is given.  ``x_supports`` defaults to the
        ends, as for the constructor; the paper's Fig. 4 test has them
        :data:`FIG4_SUPPORT_INSET` inside each end (:func:`fig4_supports`).

        Parameters
        ----------
        frf : ematk.FRF
            Measured FRF.
        x_response, x_reference : float or sequence of float, optional
            Positions [m] overriding the geometry.
        window_tau : float, optional
            Exponential window time constant [s] overriding the file's.
        use_file_window : bool
            Take the window from the metadata when ``window_tau`` is None
            (default True); False: no window unless ``window_tau`` is given.
        accelerometer_mass : float, optional
            Roving accelerometer mass [kg] overriding the file's (0: no mass
            loading).
        use_file_mass : bool
            Take the mass from the metadata when ``accelerometer_mass`` is
            None (default True); False: no mass loading unless
            ``accelerometer_mass`` is given.
        **kwargs
            Further :class:`PaperBeamBuilder` arguments (beam, model, x_supports ...).
        """
        if window_tau is None and use_file_window:
            window_tau = window_tau_from_metadata(frf.metadata)
        if accelerometer_mass is None and use_file_mass:
            accelerometer_mass = accelerometer_mass_from_metadata(frf.metadata)
        if accelerometer_mass is None:
            accelerometer_mass = 0.0
        nodes = frf.metadata.get("nodes") or {}
        nodes = {int(k): v for k, v in nodes.items()}

        def positions(dofs, given, what):
            if given is not None:
                x = np.atleast_1d(np.asarray(given, dtype=float))
                if x.size == 1 and len(dofs) > 1:
                    x = np.repeat(x, len(dofs))
                if x.size != len(dofs):
                    raise DataError(f"{len(dofs)} {what} DOFs but {x.size} {what} positions given")
                return x
            out = []
            for d in dofs:
                if d.node not in nodes:
                    raise DataError(
                        f"{what} DOF {d}: node {d.node} has no coordinates in the file's geometry; "
                        f"give --x-{what} [m]"
                    )
                out.append(float(nodes[d.node][0]))
            return np.array(out)

        xr = positions(frf.response, x_response, "response")
        xf = positions(frf.reference, x_reference, "reference")
        rd = [_dof_dir(d) for d in frf.response]
        fd = [_dof_dir(d) for d in frf.reference]
        return cls(
            x_force=xf,
            x_response=xr,
            force_dir=[d for d, _ in fd],
            response_dir=[d for d, _ in rd],
            force_sign=[s for _, s in fd],
            response_sign=[s for _, s in rd],
            kind=frf.kind,
            window_tau=window_tau,
            accelerometer_mass=accelerometer_mass,
            **kwargs,
        )

    def default_params(self, vary: Sequence[str] = ("kbar", "R", "gamma")) -> lmfit.Parameters:
        """Parameters with bounds suited to elastomer isolators.

        ``kbar`` 30 in [0.1, 1e4], ``R`` 5 in [1, 100] (see the module note
        on ``R`` vs ``1/R``), ``gamma`` 0.1 in [0.001, 1], ``theta`` [deg] in
        [0, 90], ``gamma2`` (tied to ``gamma`` unless varied), ``x1``, ``x2``
        [m] within 0.2 L of their ends, ``E`` and ``rho`` +-20 %.

        Parameters
        ----------
        vary : sequence of str
            Names of the parameters to vary; the others are fixed at their
            nominal value.
        """
        b = self.beam
        L = float(b.L)
        p = _lmfit().Parameters()
        vary = set(vary)
        unknown = vary - {"kbar", "R", "gamma", "theta", "gamma2", "x1", "x2", "E", "rho"}
        if unknown:
            raise UpdateError(f"unknown parameter(s) {sorted(unknown)} for the paper beam")
        p.add("kbar", value=30.0, min=0.1, max=1e4, vary="kbar" in vary)
        p.add("R", value=5.0, min=1.0, max=100.0, vary="R" in vary)
        p.add("gamma", value=0.1, min=1e-3, max=1.0, vary="gamma" in vary)
        p.add("theta", value=self.theta_deg, min=0.0, max=90.0, vary="theta" in vary)
        if "gamma2" in vary:
            p.add("gamma2", value=0.1, min=1e-3, max=1.0, vary=True)
        else:
            p.add("gamma2", expr="gamma")
        x1, x2 = self.x_supports
        p.add("x1", value=x1, min=max(0.0, x1 - 0.2 * L), max=x1 + 0.2 * L, vary="x1" in vary)
        p.add("x2", value=x2, min=x2 - 0.2 * L, max=min(L, x2 + 0.2 * L), vary="x2" in vary)
        p.add("E", value=float(b.E), min=0.8 * float(b.E), max=1.2 * float(b.E), vary="E" in vary)
        p.add("rho", value=float(b.rho), min=0.8 * float(b.rho), max=1.2 * float(b.rho), vary="rho" in vary)
        return p

    # ------------------------------------------------------------ evaluation
    def system(self, values: Mapping[str, float]):
        """The :func:`ematk.beam.paper_setup` system for parameter values."""
        from .beam import paper_setup

        beam = self._beam(values)
        x1 = float(values.get("x1", self.x_supports[0]))
        x2 = float(values.get("x2", self.x_supports[1]))
        gamma = float(values["gamma"])
        return paper_setup(
            float(values["kbar"]),
            float(values["R"]),
            gamma,
            theta_deg=float(values.get("theta", self.theta_deg)),
            x_supports=(x1, x2),
            gamma2=float(values.get("gamma2", gamma)),
            beam=beam,
        )

    def _beam(self, values: Mapping[str, float]):
        b = self.beam
        E = float(values.get("E", b.E))
        rho = float(values.get("rho", b.rho))
        if E == float(b.E) and rho == float(b.rho):
            return b
        import dataclasses

        if dataclasses.is_dataclass(b):
            return dataclasses.replace(b, E=E, rho=rho)
        return type(b)(E=E, rho=rho, L=b.L, A=b.A, I=b.I)

    def __call__(self, values: Mapping[str, float], f: np.ndarray) -> np.ndarray:
        """Model FRF ``(n_f, n_out, n_in)`` of ``self.kind`` at lines ``f`` [Hz]."""
        sysm = self.system(values)
        n_f = np.size(f)
        out = np.empty((n_f, self.x_response.size, self.x_force.size), dtype=complex)
        # group inputs/outputs by direction: one call per direction pair
        for fdir in dict.fromkeys(self.force_dir):
            ii = [i for i, d in enumerate(self.force_dir) if d == fdir]
            for rdir in dict.fromkeys(self.response_dir):
                oo = [o for o, d in enumerate(self.response_dir) if d == rdir]
                h = self._solve(sysm, f, self.x_force[ii], self.x_response[oo], fdir, rdir, self.kind)
                out[:, np.array(oo)[:, None], np.array(ii)[None, :]] = h.reshape(n_f, len(oo), len(ii))
        if self.accelerometer_mass > 0:
            for rdir in dict.fromkeys(self.response_dir):
                if rdir == "slope":
                    raise UpdateError("accelerometer mass loading applies to translational responses only")
                oo = [o for o, d in enumerate(self.response_dir) if d == rdir]
                xo = self.x_response[oo]
                a_dp = self._solve(sysm, f, xo, xo, rdir, rdir, "accelerance")  # (n_f, n_o, n_o)
                a_jj = np.diagonal(a_dp, axis1=1, axis2=2)  # driving points (n_f, n_o)
                out[:, oo, :] = out[:, oo, :] / (1.0 + self.accelerometer_mass * a_jj)[:, :, None]
        return out * self.response_sign[None, :, None] * self.force_sign[None, None, :]

    def _solve(self, sysm, f, x_force, x_response, fdir: str, rdir: str, kind: str) -> np.ndarray:
        if self.model == "exact":
            h = _beam_fn("exact_frf_array")(
                sysm, f, x_force, x_response, force_dir=fdir, response_dir=rdir, kind=kind,
                exp_window_tau=self.window_tau,
            )
        else:
            h = _beam_fn("fe_frf_array")(
                sysm, f, x_force, x_response, n_elements=self.n_elements, force_dir=fdir, response_dir=rdir,
                kind=kind, exp_window_tau=self.window_tau,
            )
        return np.asarray(h)

    def _modes(self, values: Mapping[str, float], f_max: float):
        sysm = self.system(values)
        if self.model == "exact":
            return _beam_fn("exact_modes")(sysm, f_max=f_max)
        return _beam_fn("fe_modes")(sysm, n_elements=self.n_elements, f_max=f_max)

    def modes(self, values: Mapping[str, float], f_max: float):
        """Model modes up to ``f_max`` [Hz]: ``(f_hz, eta, shapes)``.

        ``shapes`` (n_modes, n_out) are the mode shapes at the response
        positions/directions (with DOF signs), for MAC pairing.
        """
        md = self._modes(values, f_max)
        f_hz = np.asarray(md.f_hz, dtype=float)
        keep = (f_hz > 0) & (f_hz <= f_max)
        idx = np.flatnonzero(keep)
        U, W, S = md.shapes(self.x_response)
        comp = {"u": np.asarray(U), "w": np.asarray(W), "slope": np.asarray(S)}
        n_all = np.size(md.lambda2)
        # both ematk.beam mode classes return (n_modes, n_x); accept the transposed layout too
        comp = {k: (v if v.shape[0] == n_all else v.T) for k, v in comp.items()}
        comp = {k: v[idx] for k, v in comp.items()}  # (n_modes, n_x)
        shp = np.stack([comp[d][:, o] for o, d in enumerate(self.response_dir)], axis=0)  # (n_out, n_modes)
        shp = shp * self.response_sign[:, None]
        return f_hz[idx], np.asarray(md.eta, dtype=float)[idx], shp.T

    def modal_table(self, values: Mapping[str, float], f_max: float):
        """Modal table of the model up to ``f_max`` [Hz] (None if ematk.modal lacks ModalTable)."""
        try:
            from .modal import ModalTable
        except ImportError:
            return None
        f_hz, eta, shp = self.modes(values, f_max)
        labels = [f"x={x:.4f} m {d}" for x, d in zip(self.x_response, self.response_dir)]
        return _make_modal_table(ModalTable, f_hz, eta, shp, labels)

    def start_values(self, f: np.ndarray, data: np.ndarray, weight: np.ndarray | None = None) -> dict[str, float]:
        """Start values from the measured FRF: peaks + rigid-body formulas.

        Parameters
        ----------
        f : ndarray, shape (n_f,)
            Frequency lines [Hz].
        data : ndarray, complex, shape (n_f, n_out, n_in)
            Measured FRF (any kind).
        weight : ndarray, optional
            Per-line weights (coherence); low-weight lines are ignored by the
            peak picking.

        Returns
        -------
        dict
            ``kbar``, ``R`` and ``gamma`` (half-power loss factor of the lowest
            peak); empty if no peak is found.
        """
        acc = convert_kind(np.asarray(data), f, self.kind, "accelerance") if f[0] > 0 else data
        fp, eta = pick_peaks(f, acc, weight=weight)
        if fp.size == 0:
            return {}
        b = self.beam
        mass = float(b.rho * b.A * b.L)
        kbar, R = rigid_body_start(fp, mass, float(b.L), float(b.E * b.I), self.theta_deg, self.x_supports)
        out = {"kbar": kbar, "R": R}
        if eta.size and np.isfinite(eta[0]) and eta[0] > 0:
            out["gamma"] = float(eta[0])
        return out


def _make_modal_table(ModalTable, f_hz, eta, shapes, labels):
    """ModalTable of model modes: ``lambda^2 = (2 pi f)^2 (1 + i eta)``, shapes (n_modes, n_dof)."""
    lam2 = (2 * np.pi * np.asarray(f_hz, dtype=float)) ** 2 * (1 + 1j * np.asarray(eta, dtype=float))
    return ModalTable(lambda2=lam2, shapes=np.asarray(shapes).T, dofs=list(labels), method="model (ematk.update)")


# ----------------------------------------------------------------- results
@dataclass
class UpdateResult:
    """Outcome of :func:`update`.

    Attributes
    ----------
    params : lmfit.Parameters
        Best parameters (values, standard errors, correlations).
    values : dict
        ``{name: best value}`` of every parameter (SI units / deg for theta).
    stderr : dict
        ``{name: standard error or None}`` of the varied parameters.
    var_names : list of str
        Names of the varied parameters (order of ``correl``).
    correl : ndarray, shape (n_var, n_var)
        Correlation matrix of the varied parameters (NaN if not estimated).
    success : bool
        Whether the polish converged, the covariance was estimated and the
        fit is not poor (``not poor_fit``).
    poor_fit : bool
        The smallest FRAC of the fitted channels in the band is below
        ``frac_threshold`` of :func:`update` (default 0.9): the model does
        not reproduce the test, whatever the optimiser reports.
    message : str
        Optimiser message.
    objective : tuple of str
        Residual terms used.
    chisqr, redchi : float
        Sum of squared (weighted) residuals and its reduced value [-].
    frac : list of ndarray
        FRAC [-] per test FRF, each (n_out, n_in), in the fitted band.
    band_residuals : list of list of dict
        Normalised residual ``||H_m - H_t|| / ||H_t||`` per octave band per test FRF.
    model_frf : list of ematk.FRF
        Updated model FRFs at the test's lines, DOFs and kind (full frequency
        range; NaN at a 0 Hz line).
    modal_table : object or None
        :class:`ematk.modal.ModalTable` of the updated model (when available).
    nfev : int
        Total number of model evaluations (all stages).
    nfev_stages : dict
        Evaluations per stage (``global``, ``local``, ``polish``, ``diagnostics``,
        ``final`` and, if requested, ``conf_interval``).
    wall_time : float
        Wall-clock time of the whole update [s].
    time_stages : dict
        Wall-clock time per stage [s].
    start_values : dict
        Data-driven start values (rigid-body formulas).
    warnings : list of str
        Identifiability and convergence warnings (also issued with
        :func:`warnings.warn` as :class:`UpdateWarning`).
    sensitivity_condition : float
        Condition number of the relative sensitivity matrix at the solution [-].
    conf_intervals : dict or None
        ``{name: [(probability, value), ...]}`` from :func:`lmfit.conf_interval`.
    minimizer_result : lmfit.minimizer.MinimizerResult or None
        The lmfit result of the polish (None after :meth:`from_dict`).
    """

    params: lmfit.Parameters
    values: dict[str, float]
    stderr: dict[str, float | None]
    var_names: list[str]
    correl: np.ndarray
    success: bool
    message: str
    objective: tuple[str, ...]
    chisqr: float
    redchi: float
    frac: list[np.ndarray]
    band_residuals: list[list[dict[str, float]]]
    model_frf: list[FRF]
    modal_table: Any
    nfev: int
    nfev_stages: dict[str, int]
    wall_time: float
    time_stages: dict[str, float] = field(default_factory=dict)
    start_values: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    sensitivity_condition: float = float("nan")
    conf_intervals: dict[str, list[tuple[float, float]]] | None = None
    minimizer_result: Any = None
    poor_fit: bool = False

    @property
    def frac_mean(self) -> float:
        """Mean FRAC over all channels of all test FRFs [-]."""
        vals = np.concatenate([np.ravel(x) for x in self.frac]) if self.frac else np.zeros(0)
        return float(np.mean(vals)) if vals.size else float("nan")

    def fit_report(self, min_correl: float = 0.1) -> str:
        """Text report in lmfit style (returned, not printed).

        Parameters
        ----------
        min_correl : float
            Smallest |correlation| listed [-].
        """
        lines = ["[[Model update]]"]
        lines.append(f"    objective          = {' + '.join(self.objective)}")
        lines.append(f"    success            = {self.success} ({self.message})")
        if self.poor_fit:
            lines.append("    poor fit           = True (FRAC below the threshold in the fitted band; see warnings)")
        lines.append(
            f"    model evaluations  = {self.nfev} "
            + "(" + ", ".join(f"{k} {v}" for k, v in self.nfev_stages.items()) + ")"
        )
        lines.append(f"    wall time          = {self.wall_time:.3f} s")
        lines.append(f"    chi-square         = {self.chisqr:.6g}")
        lines.append(f"    reduced chi-square = {self.redchi:.6g}")
        lines.append(f"    sensitivity cond.  = {self.sensitivity_condition:.3g}")
        if self.start_values:
            sv = ", ".join(f"{k} = {v:.5g}" for k, v in self.start_values.items())
            lines.append(f"    start values       = {sv}")
        for i, fr in enumerate(self.frac):
            lines.append(f"    FRAC (FRF {i})       = " + " ".join(f"{v:.5f}" for v in np.ravel(fr)))
        if self.minimizer_result is not None:
            body = _lmfit().fit_report(self.minimizer_result, min_correl=min_correl, show_correl=True)
            keep = body.split("[[Variables]]", 1)
            lines.append("[[Variables]]" + keep[1] if len(keep) == 2 else body)
        else:
            lines.append(_lmfit().fit_report(self.params, min_correl=min_correl))
        if self.band_residuals:
            lines.append("[[Normalised residual per band]]")
            for i, bands in enumerate(self.band_residuals):
                for b in bands:
                    lines.append(
                        f"    FRF {i} {b['f_min']:9.1f} - {b['f_max']:9.1f} Hz: {b['residual']:.4f} "
                        f"({b['n_lines']} lines)"
                    )
        if self.conf_intervals:
            lines.append("[[Confidence intervals]]")
            for name, rows in self.conf_intervals.items():
                lines.append(f"    {name}: " + ", ".join(f"{p:.4f}: {v:.6g}" for p, v in rows))
        if self.warnings:
            lines.append("[[Warnings]]")
            lines.extend(f"    {w}" for w in self.warnings)
        return "\n".join(lines)

    # ---------------------------------------------------------- serialise
    def to_dict(self) -> dict[str, Any]:
        """Nested dict of arrays, numbers, strings and lists (HDF5 store)."""
        d: dict[str, Any] = {
            "type": "UpdateResult",
            "params_json": self.params.dumps(),
            "values": {k: float(v) for k, v in self.values.items()},
            "stderr": {k: (float("nan") if v is None else float(v)) for k, v in self.stderr.items()},
            "var_names": list(self.var_names),
            "correl": np.asarray(self.correl, dtype=float),
            "success": bool(self.success),
            "poor_fit": bool(self.poor_fit),
            "message": str(self.message),
            "objective": list(self.objective),
            "chisqr": float(self.chisqr),
            "redchi": float(self.redchi),
            "frac": [np.asarray(x, dtype=float) for x in self.frac],
            "band_residuals": [[dict(b) for b in bands] for bands in self.band_residuals],
            "model_frf": [m.to_dict() for m in self.model_frf],
            "nfev": int(self.nfev),
            "nfev_stages": {k: int(v) for k, v in self.nfev_stages.items()},
            "wall_time": float(self.wall_time),
            "time_stages": {k: float(v) for k, v in self.time_stages.items()},
            "start_values": {k: float(v) for k, v in self.start_values.items()},
            "warnings": list(self.warnings),
            "sensitivity_condition": float(self.sensitivity_condition),
        }
        if self.conf_intervals is not None:
            d["conf_intervals"] = {
                k: np.asarray(v, dtype=float).reshape(-1, 2) for k, v in self.conf_intervals.items()
            }
        if self.modal_table is not None and hasattr(self.modal_table, "to_dict"):
            d["modal_table"] = self.modal_table.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "UpdateResult":
        """Inverse of :meth:`to_dict` (``minimizer_result`` is not restored)."""
        params = _lmfit().Parameters().loads(d["params_json"])
        mt = None
        if "modal_table" in d:
            try:
                from .modal import ModalTable

                mt = ModalTable.from_dict(d["modal_table"])
            except (ImportError, AttributeError):
                mt = dict(d["modal_table"])
        ci = None
        if "conf_intervals" in d:
            ci = {k: [(float(a), float(b)) for a, b in np.asarray(v).reshape(-1, 2)]
                  for k, v in d["conf_intervals"].items()}
        return cls(
            params=params,
            values={k: float(v) for k, v in d["values"].items()},
            stderr={k: (None if not np.isfinite(v) else float(v)) for k, v in d["stderr"].items()},
            var_names=[str(x) for x in d["var_names"]],
            correl=np.asarray(d["correl"], dtype=float),
            success=bool(d["success"]),
            poor_fit=bool(d.get("poor_fit", False)),
            message=str(d["message"]),
            objective=tuple(str(x) for x in d["objective"]),
            chisqr=float(d["chisqr"]),
            redchi=float(d["redchi"]),
            frac=[np.asarray(x, dtype=float) for x in d["frac"]],
            band_residuals=[[dict(b) for b in bands] for bands in d["band_residuals"]],
            model_frf=[FRF.from_dict(m) for m in d["model_frf"]],
            modal_table=mt,
            nfev=int(d["nfev"]),
            nfev_stages={k: int(v) for k, v in d["nfev_stages"].items()},
            wall_time=float(d["wall_time"]),
            time_stages={k: float(v) for k, v in d.get("time_stages", {}).items()},
            start_values={k: float(v) for k, v in d.get("start_values", {}).items()},
            warnings=[str(w) for w in d.get("warnings", [])],
            sensitivity_condition=float(d.get("sensitivity_condition", float("nan"))),
            conf_intervals=ci,
            minimizer_result=None,
        )


# ------------------------------------------------------------- diagnostics
def sensitivity_svd(
    residual: Callable[[Mapping[str, float]], np.ndarray],
    values: Mapping[str, float],
    names: Sequence[str],
    r0: np.ndarray | None = None,
    rel_step: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Singular values of the relative sensitivity matrix ``dr / d ln p``.

    Parameters
    ----------
    residual : callable
        ``values -> residual vector`` (all parameter values).
    values : mapping
        Parameter values at which to linearise.
    names : sequence of str
        Parameters to perturb (forward differences, relative step
        ``rel_step``; absolute step ``rel_step`` for a zero value).
    r0 : ndarray, optional
        Residual at ``values`` (saves one evaluation).
    rel_step : float
        Relative finite-difference step [-].

    Returns
    -------
    s : ndarray, shape (n,)
        Singular values, decreasing.
    Vt : ndarray, shape (n, n)
        Right singular vectors (rows) in the order of ``names``.
    n_evals : int
        Residual evaluations used.
    """
    n_evals = 0
    if r0 is None:
        r0 = residual(values)
        n_evals += 1
    cols = []
    for n in names:
        v = dict(values)
        p = float(values[n])
        h = rel_step * abs(p) if p != 0 else rel_step
        v[n] = p + h
        r1 = residual(v)
        n_evals += 1
        scale = abs(p) if p != 0 else 1.0
        cols.append((r1 - r0) / h * scale)
    J = np.stack(cols, axis=1)
    _, s, Vt = np.linalg.svd(J, full_matrices=False)
    return s, Vt, n_evals


# ------------------------------------------------------------------- update
def _as_list(x) -> list:
    if isinstance(x, (list, tuple)):
        return list(x)
    return [x]


def _band_mask(f: np.ndarray, band) -> np.ndarray:
    if band is None:
        return np.ones(f.size, dtype=bool)
    bands = [band] if np.ndim(band) == 1 else list(band)
    mask = np.zeros(f.size, dtype=bool)
    for b in bands:
        lo, hi = float(b[0]), float(b[1])
        if lo >= hi:
            raise UpdateError(f"band {lo:g}..{hi:g} Hz is empty (lower bound not below upper bound)")
        mask |= (f >= lo) & (f <= hi)
    return mask


def _map(executor: Executor | None, fn, items):
    if executor is None:
        return map(fn, items)
    return executor.map(fn, items)


def _progress(iterable, total: int, desc: str, enabled: bool):
    if not enabled:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, total=total, desc=desc, delay=1.0, leave=False)


def update(
    test: FRF | Sequence[FRF],
    model_builder: Any,
    params: lmfit.Parameters | None = None,
    *,
    objective: str | Sequence[str] = "complex",
    band: Sequence[float] | Sequence[Sequence[float]] | None = None,
    weights: np.ndarray | Sequence[np.ndarray] | None = None,
    coherence_weighting: bool = True,
    modal_test: Any = None,
    modal_weights: tuple[float, float, float] = (1.0, 1.0, 1.0),
    start: str | Mapping[str, float] | None = "auto",
    global_stage: str | None = "multistart",
    n_starts: int = 32,
    n_local: int = 1,
    n_lines_global: int = 128,
    de_options: Mapping[str, Any] | None = None,
    executor: Executor | None = None,
    seed: int | None = 0,
    max_nfev: int | None = None,
    progress: bool = True,
    conf_interval: bool = False,
    conf_sigmas: Sequence[float] = (1.0, 2.0),
    corr_threshold: float = 0.95,
    cond_threshold: float = 1e3,
    modal_f_max: float | None = None,
    modal_table: bool = True,
    frac_threshold: float = FRAC_POOR_FIT,
) -> UpdateResult:
    """Fit model parameters to measured FRFs.

    Parameters
    ----------
    test : ematk.FRF or sequence of ematk.FRF
        Measured FRF(s); several are fitted at once (their residuals are
        stacked, each normalised by its number of values).
    model_builder : ModelBuilder or sequence of ModelBuilder
        Model at the test's DOFs (one for all tests, or one per test FRF),
        e.g. :class:`PaperBeamBuilder` or ``PaperBeamBuilder.from_frf(frf)``.
    params : lmfit.Parameters, optional
        Parameters with bounds/vary/expressions; default
        ``model_builder.default_params()``.  Not modified.
    objective : str or sequence of str
        ``"complex"`` (default), ``"logmag"``, ``"modal"`` or several.
        The FRF terms are relative: the complex difference is divided by the
        measured magnitude at each line.
    band : (f_min, f_max) or sequence of them, optional
        Frequency band(s) [Hz] fitted (union); default all lines above 0 Hz
        (a 0 Hz line is never fitted).
    weights : ndarray or sequence of ndarray, optional
        Extra real weights [-] broadcastable to each test's data shape.
    coherence_weighting : bool
        Weight lines by ``sqrt(gamma^2 / (1 - gamma^2))`` when the test has
        coherence.
    modal_test : ModalTable or mapping, optional
        Modal target for ``"modal"``: attributes/keys ``f_hz`` [Hz], ``eta``
        [-] and optionally ``shapes`` (n_dof, n_modes) at the first test's
        response DOFs.
    modal_weights : (float, float, float)
        Weights of the frequency, loss-factor and 1-MAC residuals [-].
    start : "auto", mapping or None
        ``"auto"``: data-driven start values from ``model_builder.start_values``
        (peaks + rigid-body formulas) when available; a mapping gives start
        values explicitly; None keeps ``params``' values.
    global_stage : {"multistart", "de", None}
        Global search before the polish (see module docstring).
    n_starts : int
        Quasi-random (Sobol) candidates of the multi-start [-].
    n_local : int
        Best candidates refined by local least squares [-].
    n_lines_global : int
        Lines per FRF of the cheap global-stage objective [-].
    de_options : mapping, optional
        Extra arguments of :func:`scipy.optimize.differential_evolution`.
    executor : concurrent.futures.Executor, optional
        Runs multi-start candidates / local refinements / DE populations in
        parallel (the builder must then be picklable for process executors).
    seed : int or None
        Seed of the quasi-random candidates and DE.
    max_nfev : int, optional
        Evaluation limit of the polish (default ``200 (n_var + 1)``).
    progress : bool
        Show tqdm progress bars (only for stages lasting more than 1 s).
    conf_interval : bool
        Also compute :func:`lmfit.conf_interval` (profile likelihood; costly).
    conf_sigmas : sequence of float
        Sigma levels of the confidence intervals.
    corr_threshold : float
        Warn when a |correlation| exceeds this [-].
    cond_threshold : float
        Warn when the relative sensitivity's condition number exceeds this [-].
    modal_f_max : float, optional
        Upper frequency [Hz] of the result's modal table (default top of the band).
    modal_table : bool
        Compute the updated model's modal table (one eigen-solution).
    frac_threshold : float
        FRAC [-] below which the fit is poor (default :data:`FRAC_POOR_FIT`
        = 0.9): when the smallest FRAC of any fitted channel in the band is
        lower, the result has ``poor_fit = True`` and ``success = False``
        and a warning is added (also issued as :class:`UpdateWarning`).

    Returns
    -------
    UpdateResult

    Raises
    ------
    UpdateError
        Inconsistent input (no varying parameter, empty band, missing modal
        target, non-finite model output ...).
    """
    t0 = time.perf_counter()
    tests, builders, params, objective, f_l, d_l, w_l, k_l, modal = _prepare(
        test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
    )

    # ---------------------------------------------------------- start values
    t_stage = time.perf_counter()
    start_vals: dict[str, float] = {}
    if start == "auto":
        if hasattr(builders[0], "start_values"):
            start_vals = dict(builders[0].start_values(f_l[0], d_l[0], w_l[0]))
    elif isinstance(start, Mapping):
        start_vals = {k: float(v) for k, v in start.items()}
    elif start is not None:
        raise UpdateError(f"start must be 'auto', a mapping or None, got {start!r}")
    for n, v in start_vals.items():
        if n in params and params[n].vary and not params[n].expr:
            params[n].value = float(np.clip(v, params[n].min, params[n].max))

    problem = Problem(builders, f_l, d_l, w_l, k_l, objective, params, modal)
    var_names = [n for n, p in params.items() if p.vary and not p.expr]
    if not var_names:
        raise UpdateError("no parameter varies: set vary=True on at least one parameter")
    nfev_stages = {"global": 0, "local": 0, "polish": 0, "diagnostics": 0, "final": 0}
    time_stages: dict[str, float] = {}
    wmsgs: list[str] = []

    # ---------------------------------------------------------- global stage
    if global_stage is not None:
        if global_stage not in ("multistart", "de"):
            raise UpdateError(f"global_stage must be 'multistart', 'de' or None, got {global_stage!r}")
        space = ParameterSpace(params)
        cheap_terms = tuple(t for t in objective if t != "complex") or ("logmag",)
        if "complex" in objective and "logmag" not in cheap_terms:
            cheap_terms = ("logmag",) + tuple(t for t in cheap_terms if t != "logmag")
        cheap = problem.decimated(n_lines_global).with_objective(cheap_terms)
        x_start = space.from_values({n: params[n].value for n in space.names})
        if global_stage == "multistart":
            x_best, n_g, n_l = _multistart(cheap, space, x_start, n_starts, n_local, executor, seed, progress)
            nfev_stages["global"] += n_g
            nfev_stages["local"] += n_l
        else:
            x_best, n_g = _de(cheap, space, x_start, de_options, executor, seed)
            nfev_stages["global"] += n_g
        for n, v in space.to_values(x_best).items():
            params[n].value = float(np.clip(v, params[n].min, params[n].max))

    time_stages["start+global"] = time.perf_counter() - t_stage
    t_stage = time.perf_counter()

    # ---------------------------------------------------------------- polish
    counter = {"n": 0}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(desc="update polish", unit="eval", delay=1.0, leave=False)

    def fcn(p: lmfit.Parameters) -> np.ndarray:
        counter["n"] += 1
        if bar is not None:
            bar.update(1)
        return problem.residual(p.valuesdict())

    lmfit = _lmfit()
    mini = lmfit.Minimizer(fcn, params, nan_policy="raise")
    ci = None
    try:
        res = mini.minimize(method="leastsq", max_nfev=max_nfev or 200 * (len(var_names) + 1))
        nfev_stages["polish"] = counter["n"]
        if conf_interval:
            if bar is not None:
                bar.set_description("update confidence intervals")
            try:
                raw = lmfit.conf_interval(mini, res, sigmas=list(conf_sigmas))
                ci = {k: [(float(a), float(b)) for a, b in v] for k, v in raw.items()}
            except (lmfit.minimizer.MinimizerException, ValueError, RuntimeError) as exc:
                wmsgs.append(f"confidence intervals could not be computed: {exc}")
            nfev_stages["conf_interval"] = counter["n"] - nfev_stages["polish"]
    finally:
        if bar is not None:
            bar.close()
    best = res.params
    values = {n: float(p.value) for n, p in best.items()}

    time_stages["polish"] = time.perf_counter() - t_stage
    t_stage = time.perf_counter()

    # ----------------------------------------------------------- diagnostics
    # explicit linearisation: lmfit's covariance is not a reliable singularity test (MINPACK
    # drops dependent columns and still reports finite errors for an exactly singular Jacobian)
    s, Vt, n_d = sensitivity_svd(problem.residual, values, var_names)
    nfev_stages["diagnostics"] = n_d
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    combo_vec = Vt[-1]
    if not np.isfinite(cond) or cond > cond_threshold:
        combo = " ".join(f"{c:+.3f}*ln({n})" for c, n in zip(combo_vec, var_names) if abs(c) > 0.05)
        wmsgs.append(
            f"parameters are not identifiable from these data: the relative sensitivity matrix is "
            f"near-singular (condition number {cond:.3g} > {cond_threshold:.3g}); poorly determined "
            f"combination: {combo}"
        )
    n_var = len(var_names)
    correl = np.full((n_var, n_var), np.nan)
    stderr: dict[str, float | None] = {}
    for i, n in enumerate(var_names):
        stderr[n] = None if best[n].stderr is None else float(best[n].stderr)
        correl[i, i] = 1.0
        for j, m in enumerate(var_names):
            if i != j and best[n].correl and m in best[n].correl:
                correl[i, j] = float(best[n].correl[m])
    if res.covar is None or not res.errorbars:
        wmsgs.append(
            "standard errors could not be estimated (singular or ill-conditioned covariance): "
            "parameters may be unidentifiable from these data"
        )
    for i in range(n_var):
        for j in range(i + 1, n_var):
            if np.isfinite(correl[i, j]) and abs(correl[i, j]) > corr_threshold:
                wmsgs.append(
                    f"parameters {var_names[i]!r} and {var_names[j]!r} are correlated "
                    f"({correl[i, j]:+.3f}, |r| > {corr_threshold}): the data constrain mainly a combination "
                    "of the two; their individual standard errors hold only if the model is right"
                )
    for n in var_names:
        p = best[n]
        span = p.max - p.min
        if np.isfinite(span) and span > 0 and min(p.value - p.min, p.max - p.value) < 1e-6 * span:
            wmsgs.append(f"parameter {n!r} = {p.value:.6g} is at its bound [{p.min:.6g}, {p.max:.6g}]")
    if not res.success:
        wmsgs.append(f"least-squares polish did not converge: {res.message}")

    # ----------------------------------------------------- goodness of fit
    model_frfs = []
    model_bands = []
    for t, b in zip(tests, builders):
        pos = t.f > 0
        h = np.full(t.shape, np.nan + 0j)
        h[pos] = convert_kind(np.asarray(b(values, t.f[pos]), dtype=complex), t.f[pos],
                              getattr(b, "kind", t.kind), t.kind)
        nfev_stages["final"] += 1
        model_bands.append(h[_band_mask(t.f, band) & pos])
        meta = {"source": "ematk.update", "model": repr(b), "params": {k: float(v) for k, v in values.items()}}
        nodes = t.metadata.get("nodes")
        if nodes is not None:
            meta["nodes"] = nodes
        model_frfs.append(FRF(t.f, h, t.response, t.reference, kind=t.kind, metadata=meta))
    fracs = [frac(m, d) for m, d in zip(model_bands, d_l)]
    bres = [band_residuals(f, m, d) for f, m, d in zip(f_l, model_bands, d_l)]
    mt = None
    if modal_table and hasattr(builders[0], "modal_table"):
        try:
            mt = builders[0].modal_table(values, modal_f_max or float(max(f[-1] for f in f_l)))
        except (ImportError, AttributeError, TypeError) as exc:
            wmsgs.append(f"modal table of the updated model not available: {exc}")
    frac_all = np.concatenate([np.ravel(x) for x in fracs]) if fracs else np.zeros(0)
    frac_min = float(np.min(frac_all)) if frac_all.size else float("nan")
    poor_fit = not (np.isfinite(frac_min) and frac_min >= frac_threshold)
    if poor_fit:
        wmsgs.append(
            f"poor fit: FRAC {frac_min:.6g} < {frac_threshold:.6g} in the fitted band (the model does not "
            "reproduce the test; check the support positions, the window, the accelerometer mass and the "
            "band); the identified values and standard errors are not meaningful"
        )
    nfev_total = sum(nfev_stages.values())
    time_stages["diagnostics+final"] = time.perf_counter() - t_stage

    for w in wmsgs:
        warnings.warn(w, UpdateWarning, stacklevel=2)

    return UpdateResult(
        params=best,
        values=values,
        stderr=stderr,
        var_names=var_names,
        correl=correl,
        success=bool(res.success and res.errorbars and not poor_fit),
        poor_fit=bool(poor_fit),
        message=str(res.message),
        objective=objective,
        chisqr=float(res.chisqr),
        redchi=float(res.redchi),
        frac=fracs,
        band_residuals=bres,
        model_frf=model_frfs,
        modal_table=mt,
        nfev=int(nfev_total),
        nfev_stages=nfev_stages,
        wall_time=time.perf_counter() - t0,
        time_stages=time_stages,
        start_values=start_vals,
        warnings=wmsgs,
        sensitivity_condition=cond,
        conf_intervals=ci,
        minimizer_result=res,
    )


def _prepare(test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights):
    """Validate the inputs of :func:`update` / :func:`sweep`; band-limit data and build weights."""
    tests = _as_list(test)
    if not tests or not all(isinstance(t, FRF) for t in tests):
        raise UpdateError("test must be an ematk.FRF or a list of them")
    builders = _as_list(model_builder)
    if len(builders) == 1 and len(tests) > 1:
        builders = builders * len(tests)
    if len(builders) != len(tests):
        raise UpdateError(f"{len(builders)} model builders for {len(tests)} test FRFs")
    for b in builders:
        if not callable(b):
            raise UpdateError(f"model builder {b!r} is not callable")
    if params is None:
        if not hasattr(builders[0], "default_params"):
            raise UpdateError("params not given and the model builder has no default_params()")
        params = builders[0].default_params()
    params = copy.deepcopy(params)
    objective = (objective,) if isinstance(objective, str) else tuple(objective)
    bad = set(objective) - {"complex", "logmag", "modal"}
    if bad or not objective:
        raise UpdateError(f"objective terms must be 'complex', 'logmag' or 'modal', got {objective}")
    user_w = _as_list(weights) if weights is not None else [None] * len(tests)
    if len(user_w) == 1 and len(tests) > 1:
        user_w = user_w * len(tests)

    f_l, d_l, w_l, k_l = [], [], [], []
    for i, (t, uw) in enumerate(zip(tests, user_w)):
        mask = _band_mask(t.f, band) & (t.f > 0)  # a 0 Hz line carries no dynamic information
        if not np.any(mask):
            raise UpdateError(f"band {band} holds no line of test FRF {i} ({t.f[0]:g}..{t.f[-1]:g} Hz)")
        d = np.asarray(t.data)[mask]
        w = coherence_weights(t.coherence[mask] if (coherence_weighting and t.coherence is not None) else None,
                              d.shape)
        if uw is not None:
            uw = np.asarray(uw, dtype=float)
            try:
                w = w * np.broadcast_to(uw[mask] if uw.ndim and uw.shape[0] == t.n_f else uw, d.shape)
            except ValueError as exc:
                raise UpdateError(f"weights for test FRF {i} do not broadcast to {d.shape}") from exc
        if not np.all(np.isfinite(d)):
            w = np.where(np.isfinite(d), w, 0.0)
            d = np.where(np.isfinite(d), d, 0.0)
        f_l.append(t.f[mask])
        d_l.append(d)
        w_l.append(w)
        k_l.append(t.kind)

    modal = None
    if "modal" in objective:
        if modal_test is None:
            raise UpdateError("objective 'modal' needs modal_test (a ModalTable with f_hz and eta)")
        modal = _modal_target(modal_test, modal_weights)

    return tests, builders, params, objective, f_l, d_l, w_l, k_l, modal


@dataclass
class SweepResult:
    """Objective on a grid of parameter values (see :func:`sweep`).

    Attributes
    ----------
    names : list of str
        Swept parameters (grid axes, in order).
    axes : list of ndarray
        Grid values of each swept parameter (units of the parameter).
    cost : ndarray, shape ``[len(a) for a in axes]``
        Sum of squared residuals at each grid point [-] (inf where the model
        could not be evaluated).
    nfev : int
        Model evaluations.
    wall_time : float
        Wall-clock time [s].
    """

    names: list[str]
    axes: list[np.ndarray]
    cost: np.ndarray
    nfev: int
    wall_time: float

    @property
    def best(self) -> dict[str, float]:
        """Grid point with the smallest cost ``{name: value}``."""
        idx = np.unravel_index(int(np.argmin(self.cost)), self.cost.shape)
        return {n: float(a[i]) for n, a, i in zip(self.names, self.axes, idx)}

    def to_dict(self) -> dict[str, Any]:
        """Nested dict for the HDF5 store."""
        return {
            "names": list(self.names),
            "axes": [np.asarray(a, dtype=float) for a in self.axes],
            "cost": np.asarray(self.cost, dtype=float),
            "nfev": int(self.nfev),
            "wall_time": float(self.wall_time),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SweepResult":
        """Inverse of :meth:`to_dict`."""
        return cls([str(n) for n in d["names"]], [np.asarray(a, dtype=float) for a in d["axes"]],
                   np.asarray(d["cost"], dtype=float), int(d["nfev"]), float(d["wall_time"]))


def sweep(
    test: FRF | Sequence[FRF],
    model_builder: Any,
    grid: Mapping[str, Sequence[float]],
    params: lmfit.Parameters | None = None,
    *,
    objective: str | Sequence[str] = "complex",
    band: Sequence[float] | Sequence[Sequence[float]] | None = None,
    weights: np.ndarray | Sequence[np.ndarray] | None = None,
    coherence_weighting: bool = True,
    modal_test: Any = None,
    modal_weights: tuple[float, float, float] = (1.0, 1.0, 1.0),
    executor: Executor | None = None,
    progress: bool = True,
) -> SweepResult:
    """Evaluate the update objective on a full grid of parameter values.

    Useful to look at the cost landscape (identifiability, local minima)
    before or after :func:`update`.  Grid points are independent, so an
    :class:`concurrent.futures.Executor` spreads them over threads,
    processes or a cluster (builder must be picklable for processes).

    Parameters
    ----------
    test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
        As for :func:`update`.
    grid : mapping
        ``{name: values}``; the other parameters keep their values in
        ``params`` (expressions are re-evaluated at every point).
    executor : concurrent.futures.Executor, optional
        Parallel map over grid points.
    progress : bool
        tqdm progress bar (shown after 1 s).

    Returns
    -------
    SweepResult
    """
    t0 = time.perf_counter()
    tests, builders, params, objective, f_l, d_l, w_l, k_l, modal = _prepare(
        test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
    )
    names = list(grid)
    for n in names:
        if n not in params:
            raise UpdateError(f"sweep parameter {n!r} is not in params ({list(params)})")
        if params[n].expr:
            raise UpdateError(f"sweep parameter {n!r} is an expression ({params[n].expr!r})")
    axes = [np.atleast_1d(np.asarray(grid[n], dtype=float)) for n in names]
    if any(a.size == 0 for a in axes):
        raise UpdateError("every sweep axis needs at least one value")
    problem = Problem(builders, f_l, d_l, w_l, k_l, objective, params, modal)
    mesh = np.meshgrid(*axes, indexing="ij")
    points = [{n: float(m.flat[i]) for n, m in zip(names, mesh)} for i in range(mesh[0].size)]
    job = ValuesCostJob(problem)
    costs = [c for c, _ in _progress(_map(executor, job, points), len(points), "update sweep", progress)]
    return SweepResult(names, axes, np.array(costs).reshape(mesh[0].shape), len(points), time.perf_counter() - t0)


def _modal_target(modal_test: Any, modal_weights) -> dict[str, Any]:
    def get(name):
        if isinstance(modal_test, Mapping):
            return modal_test.get(name)
        return getattr(modal_test, name, None)

    f_hz = get("f_hz")
    eta = get("eta")
    if f_hz is None or eta is None:
        raise UpdateError("modal_test needs f_hz [Hz] and eta [-]")
    shapes = get("shapes")
    if shapes is not None:
        shapes = np.asarray(shapes)
        if shapes.ndim != 2 or shapes.shape[1] != np.size(f_hz):
            raise UpdateError(f"modal_test shapes must be (n_dof, n_modes={np.size(f_hz)}), got {shapes.shape}")
        shapes = shapes.T  # (n_dof, n_modes) -> (n_modes, n_dof)
    return {
        "f_hz": np.asarray(f_hz, dtype=float),
        "eta": np.asarray(eta, dtype=float),
        "shapes": shapes,
        "weights": tuple(float(w) for w in modal_weights),
        "builder": 0,
    }


def _multistart(cheap, space, x_start, n_starts, n_local, executor, seed, progress):
    """Quasi-random candidates -> best ``n_local`` -> local least squares; returns (x, n_global, n_local)."""
    from scipy.stats import qmc

    n_sobol = max(int(n_starts), 0)
    cand = [np.asarray(x_start, dtype=float)]
    if n_sobol:
        m = int(np.ceil(np.log2(max(n_sobol, 2))))
        sob = qmc.Sobol(d=space.n, scramble=True, seed=seed).random_base2(m)[:n_sobol]
        cand.extend(list(sob))
    job = CostJob(cheap, space)
    costs = []
    for c, n in _progress(_map(executor, job, cand), len(cand), "update global", progress):
        costs.append((c, n))
    n_g = sum(n for _, n in costs)
    c_arr = np.array([c for c, _ in costs])
    order = np.argsort(c_arr)
    picks = [cand[i] for i in order[: max(1, int(n_local))] if np.isfinite(c_arr[i])]
    if not picks:
        raise UpdateError("the model could not be evaluated at any global-stage candidate")
    if 0 not in order[: max(1, int(n_local))]:
        picks.append(cand[0])  # always refine the data-driven start as well
    local = LocalJob(cheap, space)
    outs = list(_progress(_map(executor, local, picks), len(picks), "update local", progress))
    n_l = sum(o[2] for o in outs)
    best = min(outs, key=lambda o: o[1])
    return best[0], n_g, n_l


def _de(cheap, space, x_start, de_options, executor, seed):
    """Differential evolution on the cheap objective; returns (x, n_evals)."""
    from scipy.optimize import differential_evolution

    opts = {"maxiter": 25, "popsize": 10, "tol": 1e-4, "polish": False, "init": "sobol"}
    opts.update(dict(de_options or {}))
    if executor is not None:
        opts["workers"] = executor.map
        opts["updating"] = "deferred"
    sol = differential_evolution(
        ScalarCost(cheap, space), bounds=[(0.0, 1.0)] * space.n, seed=seed, x0=np.clip(x_start, 0, 1), **opts
    )
    return sol.x, int(sol.nfev)
