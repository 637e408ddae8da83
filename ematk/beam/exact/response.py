"""Harmonic response of the exact model: direct FRF and modal expansion.

:func:`exact_frf_array` / :func:`exact_frf` solve the frequency matrix with the
force points as extra nodes at every line (no modal truncation; an exponential
window by complex frequency); the directions may differ per input and per
output, so one layout and one factorisation per line serve every direction
pair.  :func:`exact_driving_point_array` gives only the driving points
(each position excited and observed in one direction), e.g. for accelerometer
mass loading, without the off-diagonal terms; :func:`exact_loaded_frf_array`
the FRF with that mass loading, the force and the response points in one layout
and one solve per line.  :func:`modal_expansion_frf_array`
/ :func:`modal_frf` are the modal expansion of Eq. 29 (``modal_frf_array`` is
the old name of the former; :func:`ematk.modal.modal_frf_array` is a different
thing: the synthesis of an identified modal table).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...errors import DataError, ModelError
from .._harmonic import (
    _apply_kind,
    _as_positions,
    _check_dir,
    _check_kind,
    _direction_list,
    _harmonic_inputs,
    _window_omega,
    frf_units,
    point_labels,
)
from ..system import DIRECTIONS, Beam, BeamSystem, needs_dsm
from .assembly import _assemble_auto, _equilibrate
from .basis import _basis, _kind_for
from .counting import _static_nullity
from .layout import _Layout, _layout, _scale_q, _sh_from_lambda2
from .modes import BeamModes, exact_modes

__all__ = [
    "exact_frf_array",
    "exact_frf",
    "exact_driving_point_array",
    "exact_loaded_frf_array",
    "modal_expansion_frf_array",
    "modal_frf_array",
    "modal_frf",
]


def exact_frf_array(
    system: BeamSystem,
    f,
    x_force,
    x_response,
    force_dir: str | Sequence[str] = "w",
    response_dir: str | Sequence[str] = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
) -> np.ndarray:
    """Exact steady-state FRF matrix (no modal truncation), vectorised over frequency.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    f : array_like, shape (n_f,)
        Frequencies [Hz] (>= 0).
    x_force : float or sequence of float
        Force positions [m] (one input each).
    x_response : float or sequence of float
        Response positions [m] (one output each).
    force_dir : {"w", "u", "slope"} or sequence of them
        Transverse force [N], axial force [N] or moment [N m]; one for all
        inputs or one per input.
    response_dir : {"w", "u", "slope"} or sequence of them
        Transverse [m], axial [m] displacement or slope [rad]; one for all
        outputs or one per output.  Every direction pair comes from the same
        layout and one solve per line (equal to separate calls per pair when
        the force positions are the same).
    kind : {"receptance", "mobility", "accelerance"}
        Response per force as displacement, velocity or acceleration.
    exp_window_tau : float, optional
        Time constant ``tau`` [s] of an exponential window ``exp(-t / tau)``
        applied to the impulse response (hammer testing).  The result is then
        the transform of ``h(t) exp(-t / tau)``, i.e. the FRF evaluated
        exactly at the complex angular frequency ``omega_c = omega - i / tau``
        (time dependence ``e^{+i omega t}``), including the kind conversion:
        ``A_w = -omega_c^2 H(omega_c)``, ``V_w = i omega_c H(omega_c)``.
        Record truncation and a force window are not modelled.  Default
        ``None``: the plain FRF at real ``omega``.

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
        SI units of ``kind`` (e.g. [m/s^2/N]).  At ``f = 0`` a system with
        rigid-body modes has infinite receptance and mobility (NaN returned);
        its accelerance is the rigid-body limit.  With ``exp_window_tau``
        every line (also ``f = 0``) is finite.

    Notes
    -----
    ``H`` is the analytic continuation of the positive-frequency FRF (the
    hysteretic loss factor keeps its sign).  A hysteretic support is not
    causal (a real impulse response needs ``k (1 + i gamma sign(omega))``),
    so windowing ``irfft(H)`` in the time domain differs from this by the
    small negative-time part of ``h``: measured 1.4 % (gamma = 0.1), 0.33 %
    (0.03), 0.12 % (0.01) on an inset-support beam
    (``tests/beam/test_window_exact.py``).
    """
    f = _check_lines(f)
    kind, idf, idr, xf, xr = _inputs(system.beam.L, x_force, x_response, force_dir, response_dir, kind)
    return _frf_lines(system, f, xf, xr, idf, idr, kind, exp_window_tau, diagonal=False)


def exact_driving_point_array(
    system: BeamSystem,
    f,
    x,
    direction: str | Sequence[str] = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
) -> np.ndarray:
    """Exact driving-point FRFs: each position excited and observed in the same direction.

    The diagonal of ``exact_frf_array(system, f, x, x, direction, direction, kind,
    exp_window_tau)`` (the same layout, solve and values) without its
    off-diagonal terms, e.g. the ``a_jj`` of accelerometer mass loading
    ``H / (1 + m a_jj)``.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.
    f : array_like, shape (n_f,)
        Frequencies [Hz] (>= 0).
    x : float or sequence of float
        Positions [m] (one driving point each).
    direction : {"w", "u", "slope"} or sequence of them
        One direction for all points, or one per point.
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    exp_window_tau : float, optional
        Exponential-window time constant [s] (see :func:`exact_frf_array`).

    Returns
    -------
    ndarray, complex, shape (n_f, n_x)
        SI units of ``kind``.
    """
    f = _check_lines(f)
    kind, idf, idr, xf, xr = _inputs(system.beam.L, x, x, direction, direction, kind)
    return _frf_lines(system, f, xf, xr, idf, idr, kind, exp_window_tau, diagonal=True)


def exact_loaded_frf_array(
    system: BeamSystem,
    f,
    x_force,
    x_response,
    force_dir: str | Sequence[str] = "w",
    response_dir: str | Sequence[str] = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
    accelerometer_mass: float = 0.0,
    accelerometer_dofs: str = "measured",
) -> np.ndarray:
    """Exact FRF with a roving accelerometer's mass at each response point, in one solve per line.

    Each output ``j`` is loaded on its own by a rigid mass ``m`` acting in its
    direction: ``H_loaded[:, j, :] = H[:, j, :] / (1 + m a_jj)`` with the
    driving-point accelerance ``a_jj`` (with ``exp_window_tau``: at the complex
    frequency, as ``H``).  The force and the response points share one layout,
    so one factorisation per line gives ``H`` and every ``a_jj``; equal to
    :func:`exact_frf_array` divided by the factor from
    :func:`exact_driving_point_array` to round-off (another segmentation).

    Parameters
    ----------
    system, f, x_force, x_response, force_dir, response_dir, kind, exp_window_tau
        As for :func:`exact_frf_array`.
    accelerometer_mass : float
        Mass ``m`` [kg] (>= 0; 0: :func:`exact_frf_array`).  Translational
        responses (``"w"``, ``"u"``) only.
    accelerometer_dofs : {"measured", "translational"}
        ``"measured"`` (default): the mass loads its measured direction only
        (above).  ``"translational"``: the rigid body it is, in ``u`` and
        ``w`` of its point: ``h_p = (I + m A_pp)^-1 h0_p`` with the 2x2
        driving-point accelerance block ``A_pp`` on ``[u, w]`` and the bare
        FRFs ``h0_p`` of both directions, the measured one kept (an
        accelerometer on the end face measuring ``X`` also loads the tip in
        bending).  No rotary inertia of the sensor.

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
        SI units of ``kind``.
    """
    f = _check_lines(f)
    kind, idf, idr, xf, xr = _inputs(system.beam.L, x_force, x_response, force_dir, response_dir, kind)
    try:
        m = float(accelerometer_mass)
    except (TypeError, ValueError):
        raise DataError(f"accelerometer_mass must be a mass >= 0 kg, got {accelerometer_mass!r}") from None
    if not (np.isfinite(m) and m >= 0):
        raise DataError(f"accelerometer_mass must be a finite mass >= 0 kg, got {accelerometer_mass!r}")
    if m == 0:
        return _frf_lines(system, f, xf, xr, idf, idr, kind, exp_window_tau, diagonal=False)
    if np.any(idr == 2):
        raise DataError("accelerometer mass loading applies to translational responses only (w, u)")
    if accelerometer_dofs not in ("measured", "translational"):
        raise DataError(f"accelerometer_dofs must be 'measured' or 'translational', got {accelerometer_dofs!r}")
    if accelerometer_dofs == "translational":
        if exp_window_tau is not None or not np.any(f == 0):
            return _rigid_mass_frf(system, f, xf, xr, idf, idr, kind, exp_window_tau, m)
        # the static line: a mass adds no force at 0 Hz (the bare rigid-body limit, as exact_frf_array)
        pos = f > 0
        out = np.empty((f.size, xr.size, xf.size), complex)
        out[~pos] = _frf_lines(system, f[~pos], xf, xr, idf, idr, kind, None, diagonal=False)
        if np.any(pos):
            out[pos] = _rigid_mass_frf(system, f[pos], xf, xr, idf, idr, kind, None, m)
        return out
    if exp_window_tau is None and np.any(f == 0):  # the static line: rigid-body limits as exact_frf_array
        h = _frf_lines(system, f, xf, xr, idf, idr, kind, None, diagonal=False)
        a_jj = _frf_lines(system, f, xr, xr, idr, idr, "accelerance", None, diagonal=True)
    else:
        n_in = xf.size
        R = _unique_load_frf(system, f, np.concatenate([xf, xr]), xr, np.concatenate([idf, idr]), idr, exp_window_tau)
        omega = 2 * np.pi * f if exp_window_tau is None else _window_omega(f, exp_window_tau)
        h = _apply_kind(R[:, :, :n_in], omega, kind)
        a_jj = _kind_lines(np.diagonal(R[:, :, n_in:], axis1=1, axis2=2), omega, "accelerance", True)
    return h / (1.0 + m * a_jj)[:, :, None]


def _rigid_mass_frf(system, f, xf, xr, idf, idr, kind, tau, m) -> np.ndarray:
    """FRF (n_f, n_out, n_in) with a rigid point mass ``m`` on ``u`` and ``w`` of each response point."""
    n_in, n = xf.size, xr.size
    U = np.full(n, DIRECTIONS["u"])
    W = np.full(n, DIRECTIONS["w"])
    # one solve per line: forces at the inputs and at both directions of every response point
    R = _unique_load_frf(system, f, np.concatenate([xf, xr, xr]), np.concatenate([xr, xr]),
                         np.concatenate([idf, U, W]), np.concatenate([U, W]), tau)
    omega = 2 * np.pi * f if tau is None else _window_omega(f, tau)
    A = _apply_kind(R[:, :, n_in:], omega, "accelerance")  # (n_f, 2n, 2n)
    j = np.arange(n)
    App = np.empty((f.size, n, 2, 2), complex)
    for a in range(2):
        for b in range(2):
            App[:, :, a, b] = A[:, a * n + j, b * n + j]
    H0 = _apply_kind(R[:, :, :n_in], omega, kind)  # (n_f, 2n, n_in): [u rows, w rows]
    H0p = np.stack([H0[:, :n, :], H0[:, n:, :]], axis=2)  # (n_f, n, 2, n_in)
    Hp = np.linalg.solve(np.eye(2) + m * App, H0p)
    return np.where((np.asarray(idr) == DIRECTIONS["w"])[None, :, None], Hp[:, :, 1, :], Hp[:, :, 0, :])


def _unique_load_frf(system, f, xf, xr, idf, idr, tau) -> np.ndarray:
    """Receptance (n_f, n_out, n_in) of :func:`_frf_lines` with each distinct load solved once.

    The loaded FRF's inputs repeat a load when a response point is also the force point (the
    driving point of the roving sensor at the hammer's point): its column is copied.
    """
    keys = list(zip(xf.tolist(), np.asarray(idf).tolist()))
    first: dict = {}
    cols = [first.setdefault(k, len(first)) for k in keys]
    if len(first) == len(keys):
        return _frf_lines(system, f, xf, xr, idf, idr, "receptance", tau, diagonal=False)
    xu = np.array([k[0] for k in first])
    du = np.array([k[1] for k in first], dtype=int)
    return _frf_lines(system, f, xu, xr, du, idr, "receptance", tau, diagonal=False)[:, :, cols]


def _check_lines(f) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f, float))
    if f.ndim != 1 or np.any(~np.isfinite(f)) or np.any(f < 0):
        raise DataError("f must be a 1-D array of finite frequencies >= 0 [Hz]")
    return f


def _directions(d, n: int, what: str) -> np.ndarray:
    """Direction indices (n,) from one direction or a sequence of ``n``."""
    return np.array([DIRECTIONS[v] for v in _direction_list(d, n, what)], dtype=int)


def _inputs(L: float, x_force, x_response, force_dir, response_dir, kind: str) -> tuple:
    """:func:`ematk.beam._harmonic._harmonic_inputs` with one direction per input / output allowed.

    Returns ``(kind, idf (n_in,), idr (n_out,), xf, xr)``; the checks run in the order kind,
    force_dir, response_dir, x_force, x_response (a sequence of directions: after the positions).
    """
    kind = _check_kind(kind)
    for d, what in ((force_dir, "force_dir"), (response_dir, "response_dir")):
        if isinstance(d, str):
            _check_dir(d, what)
    xf = _as_positions(x_force, "x_force", L)
    xr = _as_positions(x_response, "x_response", L)
    return kind, _directions(force_dir, xf.size, "force_dir"), _directions(response_dir, xr.size, "response_dir"), xf, xr


def _frf_lines(system: BeamSystem, f: np.ndarray, xf, xr, idf: np.ndarray, idr: np.ndarray, kind: str, tau,
               diagonal: bool) -> np.ndarray:
    """FRF (n_f, n_out, n_in), or with ``diagonal`` its driving points (n_f, n_out) (``xr == xf``).

    Systems beyond Euler theory with constant supports (Timoshenko, frequency-dependent or general
    support matrices) go to the dynamic stiffness method (:mod:`ematk.beam.dsm`).
    """
    if needs_dsm(system):
        from ..dsm.nodal import frf_lines

        return frf_lines(system, f, xf, xr, idf, idr, kind, tau, diagonal)
    beam = system.beam
    L = beam.L
    lay = _layout(system, extra_x=xf)
    rhs = _force_rhs(lay, beam, xf, idf)
    scale = np.where(idr < 2, L, 1.0)  # displacements back to [m]
    if tau is not None:
        omega_c = _window_omega(f, tau)
        sh = _sh_from_lambda2(beam, omega_c**2)
        coef = _solve_lines(lay, sh, rhs)
        return _kind_lines(_eval_at(lay, sh, coef, xr / L, idr, diagonal) * _col(scale, diagonal), omega_c, kind,
                           diagonal)
    omega = 2 * np.pi * f
    sh = _sh_from_lambda2(beam, omega**2)
    shape = (f.size, xr.size) if diagonal else (f.size, xr.size, xf.size)
    out = np.empty(shape, complex)
    zero = f == 0
    n0 = None
    if zero.any():
        n0, _ = _static_nullity(lay, lay.K)
    pos = ~zero if (n0 is not None and n0 > 0) else np.ones(f.size, bool)
    if pos.any():
        coef = _solve_lines(lay, sh[pos], rhs)
        vals = _eval_at(lay, sh[pos], coef, xr / L, idr, diagonal)
        out[pos] = vals * _col(scale, diagonal)
        out[pos] = _kind_lines(out[pos], omega[pos], kind, diagonal)
    if n0:
        if kind == "accelerance":
            modes = exact_modes(system, n_modes=n0)
            C = np.stack(modes.shapes(np.concatenate([xr, xf])))  # (3, n_rigid, n_out + n_in): U, W, slope
            pr = C[idr, :, np.arange(xr.size)].T  # (n_rigid, n_out)
            pf = C[idf, :, xr.size + np.arange(xf.size)].T  # (n_rigid, n_in)
            if diagonal:
                out[zero] = np.einsum("ro,ro->o", pr, pf)[None]
            else:
                out[zero] = np.einsum("ro,ri->oi", pr, pf)[None]
        else:
            out[zero] = np.nan
    return out


def _col(scale: np.ndarray, diagonal: bool) -> np.ndarray:
    """Per-output factor shaped for (n_f, n_out[, n_in]) data."""
    return scale if diagonal else scale[:, None]


def _kind_lines(H: np.ndarray, omega: np.ndarray, kind: str, diagonal: bool) -> np.ndarray:
    if diagonal:
        return _apply_kind(H[:, :, None], omega, kind)[:, :, 0]
    return _apply_kind(H, omega, kind)


def _force_rhs(lay: _Layout, beam: Beam, xf: np.ndarray, idf: np.ndarray) -> np.ndarray:
    """Right-hand sides (N, n_in): ``-P_hat`` in the jump rows of the force nodes (direction ``idf[j]``)."""
    L = beam.L
    Sq = _scale_q(beam)
    idf = np.broadcast_to(np.asarray(idf, int), xf.shape)
    rhs = np.zeros((lay.n_unknowns, xf.size), complex)
    for j, x in enumerate(xf):
        node = int(np.argmin(np.abs(lay.xh - x / L)))
        Ph = np.zeros(3)
        Ph[idf[j]] = (L / beam.EI) * Sq[idf[j]]
        rhs[lay.jump_row[node] : lay.jump_row[node] + 3, j] = -Ph
    return rhs


def _solve_lines(lay: _Layout, sh: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    D = _assemble_auto(lay, sh, lay.K)
    r = _equilibrate(D)
    B = np.broadcast_to(rhs, (sh.size,) + rhs.shape) * r
    try:
        return np.linalg.solve(D * r, B)
    except np.linalg.LinAlgError as exc:
        raise ModelError(
            "the frequency matrix is singular at one of the frequency lines "
            "(undamped system excited exactly at a natural frequency?)"
        ) from exc


def _eval_at(lay: _Layout, sh: np.ndarray, coef: np.ndarray, xh: np.ndarray, idr, diagonal: bool = False):
    """Scaled response components at scaled positions for coefficient stacks (n_f, N, n_in).

    ``idr``: direction index of each output (or one for all).  Returns (n_f, n_out, n_in), or with
    ``diagonal`` only output ``o`` of input ``o`` (n_f, n_out).
    """
    rows = np.array([0, 2, 3])[np.broadcast_to(np.asarray(idr, int), xh.shape)]
    seg = np.clip(np.searchsorted(lay.xh, xh, side="right") - 1, 0, lay.n_seg - 1)
    shape = (sh.size, xh.size) if diagonal else (sh.size, xh.size, coef.shape[-1])
    out = np.empty(shape, complex)
    ser = _kind_for(sh)
    for o, (x, k) in enumerate(zip(xh, seg)):
        xi = np.array([x - lay.xh[k]])
        for kind, mm in (("series", ser), ("exp", ~ser)):
            if mm.any():
                B = _basis(sh[mm], xi, float(lay.ell[k]), lay.alpha, kind)[:, 0, rows[o], :]  # (n, 6)
                if diagonal:
                    # the same product as the full matrix, for input o only
                    out[mm, o] = np.einsum("nj,nji->ni", B, coef[mm, 6 * k : 6 * k + 6, o : o + 1])[:, 0]
                else:
                    out[mm, o, :] = np.einsum("nj,nji->ni", B, coef[mm, 6 * k : 6 * k + 6, :])
    return out


def _to_frf(data: np.ndarray, f: np.ndarray, xr, xf, rdir: str, fdir: str, kind: str, meta: dict):
    from ...frf import FRF

    response, reference, nodes = point_labels(xr, xf, rdir, fdir)
    md = dict(meta)
    md["nodes"] = nodes
    return FRF(f, data, response, reference, kind=kind, units=frf_units(rdir, fdir, kind), metadata=md)


def exact_frf(
    system: BeamSystem,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    exp_window_tau: float | None = None,
):
    """Exact FRF as an :class:`ematk.FRF` (see :func:`exact_frf_array`).

    Response DOFs are labelled with node ids 1..n over the distinct positions
    (responses first, then forces), direction ``"Z"`` for ``w``, ``"X"`` for
    ``u`` and ``"RY-"`` for the slope (``dw/dx = -theta_y`` in a right-handed
    X-Y-Z frame with w along Z); ``metadata["nodes"]`` holds the coordinates
    ``[x, 0, 0]`` [m].  With ``exp_window_tau`` [s] the data are the FRF
    seen through the exponential window ``exp(-t / tau)`` and
    ``metadata["window"]`` records ``{"type": "exponential",
    "exponential_tau_s": tau}``.
    """
    f = np.atleast_1d(np.asarray(f, float))
    data = exact_frf_array(system, f, x_force, x_response, force_dir, response_dir, kind, exp_window_tau)
    L = system.beam.L
    xr = _as_positions(x_response, "x_response", L)
    xf = _as_positions(x_force, "x_force", L)
    meta: dict = {"model": "exact"}
    if exp_window_tau is not None:
        meta["window"] = {"type": "exponential", "exponential_tau_s": float(exp_window_tau)}
    return _to_frf(data, f, xr, xf, response_dir, force_dir, kind, meta)


def modal_expansion_frf_array(
    modes: BeamModes,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    n_modes: int | None = None,
) -> np.ndarray:
    """Modal expansion Eq. 29, ``H = sum_r Psi_r(x_r) Psi_r(x_f) / (lambda_r^2 - omega^2)``.

    For a non-self-adjoint system (non-symmetric supports) the force side uses
    the adjoint eigenfunctions ``Psi~_r`` (biorthogonal expansion), which Eq. 29
    reduces to when the supports are symmetric.

    Parameters
    ----------
    modes : BeamModes
        Modes from :func:`exact_modes` (Eq. 23 normalisation, plain transpose).
    f : array_like
        Frequencies [Hz].
    x_force, x_response : float or sequence of float
        Force and response positions [m].
    force_dir, response_dir : {"w", "u", "slope"}
        Directions as in :func:`exact_frf_array`.
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    n_modes : int, optional
        Use the first ``n_modes`` modes (default all held).

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
    """
    L = modes.system.beam.L
    f = np.atleast_1d(np.asarray(f, float))
    kind, idf, idr, xf, xr = _harmonic_inputs(L, x_force, x_response, force_dir, response_dir, kind)
    nm = modes.n_modes if n_modes is None else int(n_modes)
    if nm < 1 or nm > modes.n_modes:
        raise DataError(f"n_modes must be in 1..{modes.n_modes}, got {n_modes!r}")
    U, W, S = modes.shapes(xr)
    pr = {0: U, 1: W, 2: S}[idr][:nm]
    U, W, S = modes.shapes(xf, side="left")
    pf = {0: U, 1: W, 2: S}[idf][:nm]
    omega = 2 * np.pi * f
    lam2 = modes.lambda2[:nm]
    with np.errstate(divide="ignore", invalid="ignore"):
        den = 1.0 / (lam2[None, :] - omega[:, None] ** 2)  # (n_f, nm)
    H = np.einsum("fr,ro,ri->foi", den, pr, pf)
    return _apply_kind(H, omega, kind)


#: Old name of :func:`modal_expansion_frf_array` (kept as an alias; not
#: :func:`ematk.modal.modal_frf_array`, the synthesis of an identified modal table).
modal_frf_array = modal_expansion_frf_array


def modal_frf(
    modes: BeamModes,
    f,
    x_force,
    x_response,
    force_dir: str = "w",
    response_dir: str = "w",
    kind: str = "accelerance",
    n_modes: int | None = None,
):
    """Modal expansion Eq. 29 as an :class:`ematk.FRF` (see :func:`modal_expansion_frf_array`)."""
    f = np.atleast_1d(np.asarray(f, float))
    data = modal_expansion_frf_array(modes, f, x_force, x_response, force_dir, response_dir, kind, n_modes)
    L = modes.system.beam.L
    xr = _as_positions(x_response, "x_response", L)
    xf = _as_positions(x_force, "x_force", L)
    nm = modes.n_modes if n_modes is None else int(n_modes)
    return _to_frf(data, f, xr, xf, response_dir, force_dir, kind, {"model": "exact-modal", "n_modes": nm})
