"""FRF estimators H1, H2 and Hv with the ordinary coherence, from spectra of all impacts at once.

Cross spectra are ``G_fx = mean(conj(F) X)`` over the averaged impacts (any common scaling cancels).
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError

__all__ = ["ESTIMATORS", "cross_spectra", "estimate_h"]

#: Names of the FRF estimators.
ESTIMATORS: tuple[str, ...] = ("H1", "H2", "Hv")

def cross_spectra(
    force_spectra: np.ndarray, response_spectra: np.ndarray, use: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Averaged auto and cross spectra over impacts.

    Parameters
    ----------
    force_spectra : ndarray, shape (n_impacts, n_f)
        Force spectra (rfft of the windowed force records).
    response_spectra : ndarray, shape (n_impacts, n_channels, n_f)
        Response spectra.
    use : ndarray of bool, shape (n_impacts,), optional
        Impacts to average (default all).

    Returns
    -------
    gff : ndarray, shape (n_f,)
        ``mean |F|^2``.
    gxx : ndarray, shape (n_channels, n_f)
        ``mean |X|^2``.
    gfx : ndarray, shape (n_channels, n_f)
        ``mean conj(F) X``.
    """
    F = force_spectra
    X = response_spectra
    if use is not None:
        F = F[use]
        X = X[use]
    if F.shape[0] == 0:
        raise DataError("no impact left to average")
    gff = np.mean(np.abs(F) ** 2, axis=0)
    gxx = np.mean(np.abs(X) ** 2, axis=0)
    gfx = np.mean(np.conj(F)[:, None, :] * X, axis=0)
    return gff, gxx, gfx


def estimate_h(
    gff: np.ndarray, gxx: np.ndarray, gfx: np.ndarray, estimator: str = "H1"
) -> tuple[np.ndarray, np.ndarray]:
    """FRF estimate and ordinary coherence from averaged spectra.

    * ``H1 = G_fx / G_ff`` (unbiased by response noise),
    * ``H2 = G_xx / G_xf`` with ``G_xf = conj(G_fx)`` (unbiased by force noise),
    * ``Hv``: total least squares per line and channel, the eigenvector of
      the smallest eigenvalue ``mu`` of ``[[G_ff, G_fx], [G_xf, G_xx]]``,
      which gives ``Hv = G_fx / (G_ff - mu)``; it assumes equal noise power
      on both channels in the units of the records and lies between H1 and H2.

    Parameters
    ----------
    gff : ndarray, shape (n_f,)
    gxx, gfx : ndarray, shape (n_channels, n_f)
        Outputs of :func:`cross_spectra`.
    estimator : {"H1", "H2", "Hv"}

    Returns
    -------
    h : ndarray, shape (n_channels, n_f), complex
        FRF estimate [response unit / force unit].
    coherence : ndarray, shape (n_channels, n_f)
        ``|G_fx|^2 / (G_ff G_xx)`` [-] (NaN where a spectrum is exactly zero).
    """
    est = _check_estimator(estimator)
    gff = np.asarray(gff, dtype=float)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        coh = np.abs(gfx) ** 2 / (gff * gxx)
        if est == "H1":
            h = gfx / gff
        elif est == "H2":
            h = gxx / np.conj(gfx)
        else:
            half = 0.5 * (gff - gxx)
            mu = 0.5 * (gff + gxx) - np.sqrt(half**2 + np.abs(gfx) ** 2)
            h = gfx / (gff - mu)
    return h, np.clip(coh, 0.0, 1.0)


def _check_estimator(estimator: str) -> str:
    for e in ESTIMATORS:
        if str(estimator).lower() == e.lower():
            return e
    raise DataError(f"estimator must be one of {ESTIMATORS}, got {estimator!r}")
