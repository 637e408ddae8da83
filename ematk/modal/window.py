"""Exponential-window correction of identified modal parameters.

Impact-test FRFs are usually estimated with an exponential window
``w(t) = exp(-t / tau)`` on the response (and often the force).  Every modal
term ``R exp(i p t)`` of the impulse response (time dependence
``e^{+i omega t}``, physical omega-plane pole ``p`` with ``Im p > 0``)
becomes ``R exp(i (p + i / tau) t)``: the window moves each pole by
``+i / tau`` and leaves the viscous residue ``R`` unchanged.  The loss
factor identified from windowed FRFs is therefore too large by about
``2 / (omega_r tau)``.  :func:`correct_table` applies the exact inverse shift
``p = p' - i / tau`` (:func:`ematk.windows.correct_exponential_window`) to a
:class:`~ematk.modal.table.ModalTable`; :func:`window_tau_from_metadata`
(from :mod:`ematk.windows`) reads ``tau`` from an FRF's metadata.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError
from ..windows import check_tau, correct_exponential_window, window_tau_from_metadata
from .poles import omega_pole_from_lambda2
from .table import ModalTable

__all__ = ["window_tau_from_metadata", "correct_table", "overcorrected_modes"]

# window_tau_from_metadata and the tau check live in ematk.windows (shared with acquire, the models and io)


def correct_table(table: ModalTable, tau: float) -> ModalTable:
    """Remove an exponential window's added damping from a modal table.

    Each pole ``p' = sqrt(lambda'^2)`` (Im > 0) becomes ``p = p' - i / tau``
    and ``lambda^2 = p^2`` (exact, as in
    :func:`ematk.windows.correct_exponential_window`; to first order
    ``eta = eta' - 2 / (omega_r tau)``), so ``f_hz``, ``eta``, ``zeta`` and
    ``f_n_hz`` all follow.  Residues are mapped to the unwindowed system:
    viscous residues are unchanged by the window, hysteretic modal constants
    ``A = 2 i p R`` scale by ``p / p'``; mode shapes are kept as fitted.  Standard deviations are propagated
    to first order through the derivatives of the exact map (``d f/d f'``,
    ``d eta/d eta'``; the covariance of ``f`` and ``eta`` is not known and is
    ignored).  The uncorrected values are kept in ``extra["f_hz_windowed"]``
    and ``extra["eta_windowed"]`` and ``extra["window_tau_s"] = tau``.
    ``synthesis_error`` and the residual terms stay those of the fit to the
    windowed FRFs.

    Parameters
    ----------
    table : ModalTable
        Table identified from exponentially windowed FRFs.
    tau : float
        Window time constant [s] (``w(t) = exp(-t / tau)``).

    Returns
    -------
    ModalTable
        Corrected table.  A negative corrected loss factor (window added
        more damping than the fit found) is returned as computed.

    Raises
    ------
    DataError
        ``tau`` not a positive finite number.
    """
    tau = check_tau(tau, "tau")
    if tau is None:
        raise DataError("exponential window time constant tau must be given")
    f_w, eta_w = table.f_hz, table.eta
    p_w = omega_pole_from_lambda2(table.lambda2)
    p = p_w - 1j / tau
    lam2 = p**2
    # first-order error propagation through the exact map (relative steps)
    f_c, eta_c = correct_exponential_window(f_w, eta_w, tau)
    h_f = 1e-6 * np.abs(f_w)
    h_e = 1e-6 * np.maximum(np.abs(eta_w), 1e-9)
    f_df, _ = correct_exponential_window(f_w + h_f, eta_w, tau)
    _, eta_de = correct_exponential_window(f_w, eta_w + h_e, tau)
    with np.errstate(invalid="ignore", divide="ignore"):
        dfdf = (f_df - f_c) / h_f
        dede = (eta_de - eta_c) / h_e
    residues = table.residues
    if residues is not None and table.damping == "hysteretic":
        with np.errstate(invalid="ignore", divide="ignore"):
            residues = residues * (p / p_w)[:, None, None]
    extra = dict(table.extra)
    extra["f_hz_windowed"] = np.asarray(f_w, dtype=float)
    extra["eta_windowed"] = np.asarray(eta_w, dtype=float)
    extra["window_tau_s"] = float(tau)
    return table.replace(
        lambda2=lam2,
        f_std=np.abs(dfdf) * table.f_std,
        eta_std=np.abs(dede) * table.eta_std,
        residues=residues,
        shapes=table.shapes,
        extra=extra,
    )


def overcorrected_modes(table: ModalTable, tau: float) -> str:
    """Which modes of a windowed fit have less damping than the window adds, and why (text).

    For each mode whose corrected loss factor (:func:`correct_table`) is negative or NaN:
    its frequency, the fitted loss factor against the window's ``2 / (omega_r tau)`` (with
    the fitted ``eta_std``), and, when another mode lies within one half-power bandwidth,
    that neighbour: two poles that close with high SNR are most often one mode the fit
    split in two (model error, e.g. per-response pole shifts of a roving sensor), the
    damping shared between them.  Empty when every mode corrects to ``eta >= 0``.

    Parameters
    ----------
    table : ModalTable
        Table identified from exponentially windowed FRFs.
    tau : float
        Window time constant [s].
    """
    tau = check_tau(tau, "tau")
    f_w, eta_w, eta_sd = np.asarray(table.f_hz), np.asarray(table.eta), np.asarray(table.eta_std)
    with np.errstate(invalid="ignore"):
        _, eta_c = correct_exponential_window(f_w, eta_w, tau)
    bad = np.flatnonzero(~(np.isfinite(eta_c) & (eta_c >= 0)))
    parts = []
    for i in bad:  # loop over the few failing modes
        eta_win = 2.0 / (2 * np.pi * f_w[i] * tau)
        txt = f"{f_w[i]:.2f} Hz: fitted eta {eta_w[i]:.3g} (std {eta_sd[i]:.2g}) < the window's {eta_win:.3g}"
        d = np.abs(f_w - f_w[i])
        d[i] = np.inf
        j = int(np.argmin(d)) if f_w.size > 1 else -1
        if j >= 0 and d[j] < max(eta_w[i] * f_w[i], eta_w[j] * f_w[j]):
            txt += (f", {d[j]:.2f} Hz from the mode at {f_w[j]:.2f} Hz (within one half-power bandwidth: "
                    "probably one mode split in two by the fit)")
        parts.append(txt)
    return "; ".join(parts)
