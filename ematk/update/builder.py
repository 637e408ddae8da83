"""The model side of the update: what a model builder is, and the paper's beam.

:class:`ModelBuilder` is the protocol :func:`ematk.update.update` needs (parameter
values and lines in, model FRF array out).  :class:`PaperBeamBuilder` is the
paper's beam on two opposing inclined supports (exact or FE model of
:mod:`ematk.beam`) at a test's DOFs, with the test's exponential window and
roving-accelerometer mass; :func:`window_and_mass` decides which window and
mass apply and records where they came from.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from ..errors import DataError, UpdateError
from ..frf import FRF
from ..windows import window_tau_from_metadata
from .objectives import _lmfit, convert_kind
from .start import pick_peaks, rigid_body_start

if TYPE_CHECKING:  # pragma: no cover
    import lmfit

__all__ = [
    "FIG4_SUPPORT_INSET",
    "fig4_supports",
    "ModelBuilder",
    "PaperBeamBuilder",
    "WindowAndMass",
    "window_and_mass",
    "check_window_tau",
    "accelerometer_mass_from_metadata",
    "window_tau_from_metadata",
]

#: Support inset [m] of the paper's Fig. 4 test: the supports sit 0.05 m inside each end of the
#: beam, at ``(FIG4_SUPPORT_INSET, L - FIG4_SUPPORT_INSET)``.  Default of ``ematk update`` and
#: ``ematk report`` (``--model paper``).
FIG4_SUPPORT_INSET = 0.05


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


# --------------------------------------------------------------- protocol
@runtime_checkable
class ModelBuilder(Protocol):
    """What :func:`ematk.update.update` needs from a model.

    A builder maps parameter values and frequency lines to a model FRF array
    at the test's DOFs.  It must be picklable to be used with a process
    executor.

    Attributes
    ----------
    kind : str
        FRF kind the builder returns ("receptance", "mobility" or
        "accelerance"); :func:`ematk.update.update` converts to the test's kind.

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


# -------------------------------------------------------- paper beam builder
#: DOF direction -> (beam model direction, sense).  ``u`` is +X, ``w`` is +Z and the slope
#: ``dw/dx`` is a rotation about -Y (as :func:`ematk.beam.fe.point_labels` labels it); a scalar
#: DOF (no direction) is taken as transverse.
_DIR_OF_DOF = {"Z": ("w", 1), "X": ("u", 1), "RY": ("slope", -1), "": ("w", 1)}


@functools.cache
def _beam_solvers() -> dict[str, tuple[Callable, ...]]:
    """``{model: (frf_array, modes[, loaded_frf_array])}`` of :mod:`ematk.beam`, imported once on first use."""
    from ..beam import exact_frf_array, exact_loaded_frf_array, exact_modes, fe_modes
    from ..beam.fe import fe_frf_array

    return {"exact": (exact_frf_array, exact_modes, exact_loaded_frf_array), "fe": (fe_frf_array, fe_modes)}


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


def check_window_tau(tau: Any) -> float | None:
    """Validated exponential-window time constant [s] (None: no window).

    Parameters
    ----------
    tau : float or None
        Time constant ``tau`` [s] of ``exp(-t / tau)``.

    Returns
    -------
    float or None

    Raises
    ------
    UpdateError
        ``tau`` is not a finite number > 0.
    """
    if tau is None:
        return None
    try:
        t = float(tau)
    except (TypeError, ValueError):
        raise UpdateError(f"window_tau must be an exponential window time constant > 0 s, got {tau!r}") from None
    if not (math.isfinite(t) and t > 0):
        raise UpdateError(f"window_tau must be an exponential window time constant > 0 s, got {tau!r}")
    return t


_check_tau = check_window_tau  # the name used before ematk.update became a package


def _check_mass(accelerometer_mass: Any) -> float:
    m = float(accelerometer_mass)
    if not np.isfinite(m) or m < 0:
        raise UpdateError(f"accelerometer_mass must be >= 0 kg, got {accelerometer_mass!r}")
    return m


@dataclass(frozen=True)
class WindowAndMass:
    """Exponential window and roving-accelerometer mass of a test, with where each came from.

    Attributes
    ----------
    window_tau : float or None
        Time constant [s] of the exponential window (None: no window).
    window_source : str
        ``"option"`` (given explicitly), ``"file"`` (the FRF's metadata),
        ``"none"`` (not recorded) or ``"off"`` (the file's value ignored on
        request).
    accelerometer_mass : float
        Mass [kg] at each response point (0: no mass loading).
    accelerometer_mass_source : str
        As ``window_source``.
    """

    window_tau: float | None
    window_source: str
    accelerometer_mass: float
    accelerometer_mass_source: str


def window_and_mass(
    metadata: Mapping | None,
    window_tau: float | None = None,
    use_file_window: bool = True,
    accelerometer_mass: float | None = None,
    use_file_mass: bool = True,
) -> WindowAndMass:
    """The window and accelerometer mass the model must apply, and their provenance.

    An explicit ``window_tau`` / ``accelerometer_mass`` wins; otherwise the
    value recorded in ``metadata`` (:func:`window_tau_from_metadata`,
    :func:`accelerometer_mass_from_metadata`) unless ``use_file_window`` /
    ``use_file_mass`` is False; otherwise none.

    Parameters
    ----------
    metadata : mapping or None
        FRF metadata (:attr:`ematk.FRF.metadata`).
    window_tau : float, optional
        Exponential window time constant [s] overriding the file's.
    use_file_window : bool
        Take the window from the metadata when ``window_tau`` is None.
    accelerometer_mass : float, optional
        Accelerometer mass [kg] overriding the file's (0: no mass loading).
    use_file_mass : bool
        Take the mass from the metadata when ``accelerometer_mass`` is None.

    Returns
    -------
    WindowAndMass

    Raises
    ------
    UpdateError
        An explicit value out of range.
    DataError
        A recorded value out of range.
    """
    if window_tau is not None:
        tau, tau_src = check_window_tau(window_tau), "option"
    elif not use_file_window:
        tau, tau_src = None, "off"
    else:
        tau = window_tau_from_metadata(metadata)
        tau_src = "none" if tau is None else "file"
    if accelerometer_mass is not None:
        m, m_src = _check_mass(accelerometer_mass), "option"
    elif not use_file_mass:
        m, m_src = 0.0, "off"
    else:
        m_file = accelerometer_mass_from_metadata(metadata)
        m, m_src = (0.0, "none") if m_file is None else (m_file, "file")
    return WindowAndMass(tau, tau_src, m, m_src)


def _dof_dir(dof) -> tuple[str, int]:
    from ..dof import DOF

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
        from ..beam import Beam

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
        self.accelerometer_mass = _check_mass(accelerometer_mass)
        self.window_tau = check_window_tau(window_tau)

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
        out.window_tau = check_window_tau(window_tau)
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
        ``accelerometer_mass`` is given (both through :func:`window_and_mass`).  ``x_supports`` defaults to the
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
        setup = window_and_mass(frf.metadata, window_tau, use_file_window, accelerometer_mass, use_file_mass)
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
            window_tau=setup.window_tau,
            accelerometer_mass=setup.accelerometer_mass,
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
        from ..beam import paper_setup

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
        """Model FRF ``(n_f, n_out, n_in)`` of ``self.kind`` at lines ``f`` [Hz].

        One model solution for all inputs, outputs and directions (the beam
        functions take one direction per input/output); with an accelerometer
        mass the exact model gives the loaded FRF in the same solve
        (:func:`ematk.beam.exact_loaded_frf_array`), the FE model adds one
        driving-point solution.
        """
        sysm = self.system(values)
        m = self.accelerometer_mass
        if m > 0 and "slope" in self.response_dir:
            raise UpdateError("accelerometer mass loading applies to translational responses only")
        fns = _beam_solvers()[self.model]
        if self.model == "exact":
            out = fns[2](
                sysm, f, self.x_force, self.x_response, force_dir=self.force_dir,
                response_dir=self.response_dir, kind=self.kind, exp_window_tau=self.window_tau,
                accelerometer_mass=m,
            )
        else:
            out = self._solve(sysm, f, self.x_force, self.x_response, self.force_dir, self.response_dir, self.kind)
            if m > 0:
                a_dp = self._solve(sysm, f, self.x_response, self.x_response, self.response_dir,
                                   self.response_dir, "accelerance")
                out = out / (1.0 + m * np.diagonal(a_dp, axis1=1, axis2=2))[:, :, None]
        return np.asarray(out) * self._sign

    @property
    def _sign(self) -> np.ndarray:
        """DOF signs ``(1, n_out, n_in)``."""
        return self.response_sign[None, :, None] * self.force_sign[None, None, :]

    def _solve(self, sysm, f, x_force, x_response, fdir, rdir, kind: str) -> np.ndarray:
        """Unloaded model FRF (directions: one for all, or one per input / output)."""
        frf_array = _beam_solvers()[self.model][0]
        if self.model == "exact":
            h = frf_array(
                sysm, f, x_force, x_response, force_dir=fdir, response_dir=rdir, kind=kind,
                exp_window_tau=self.window_tau,
            )
        else:
            h = frf_array(
                sysm, f, x_force, x_response, n_elements=self.n_elements, force_dir=fdir, response_dir=rdir,
                kind=kind, exp_window_tau=self.window_tau,
            )
        return np.asarray(h)

    def _modes(self, values: Mapping[str, float], f_max: float):
        sysm = self.system(values)
        modes_fn = _beam_solvers()[self.model][1]
        if self.model == "exact":
            return modes_fn(sysm, f_max=f_max)
        return modes_fn(sysm, n_elements=self.n_elements, f_max=f_max)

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
        # every ematk.beam mode class returns shapes (n_modes, n_x)
        comp = {k: v[idx] for k, v in comp.items()}
        shp = np.stack([comp[d][:, o] for o, d in enumerate(self.response_dir)], axis=0)  # (n_out, n_modes)
        shp = shp * self.response_sign[:, None]
        return f_hz[idx], np.asarray(md.eta, dtype=float)[idx], shp.T

    def modal_table(self, values: Mapping[str, float], f_max: float):
        """Modal table of the model up to ``f_max`` [Hz] (None if ematk.modal lacks ModalTable)."""
        try:
            from ..modal import ModalTable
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
