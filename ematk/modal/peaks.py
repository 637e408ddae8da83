"""Peak picking with half-power bandwidth, and the complex mode indicator function.

Also holds the small data-preparation helpers shared by the estimators of
this package (conversion of any FRF kind to the form a method assumes, band
selection and line weights).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from ..errors import DataError, FitError
from ..frf import FRF, KIND_POWER
from .poles import (
    f_eta_from_lambda2,
    lambda2_from_f_eta,
    lambda2_from_omega_pole,
    omega_pole_from_fn_zeta,
    zeta_from_lambda2,
)
from .synth import modal_receptance
from .table import ModalTable, synthesis_error

__all__ = ["cmif", "find_peaks", "detect_modes", "noise_level", "peak_picking", "prepare", "Prepared",
           "MIN_LINES_PER_BANDWIDTH", "snr_and_pairs"]

#: fewer measured lines than this in a half-power bandwidth: peak_picking warns (eta overestimated)
MIN_LINES_PER_BANDWIDTH = 3.0


class Prepared:
    """FRF data of a band converted to receptance or mobility (internal helper).

    Attributes
    ----------
    f : ndarray (n_f,)
        Lines [Hz] (f = 0 dropped when a division by ``i omega`` is needed).
    omega : ndarray (n_f,)
        [rad/s].
    data : ndarray (n_f, n_out, n_in)
        FRF in the target kind.
    weight : ndarray (n_f,)
        ``|i omega|^{2 p}`` with p the power from the target kind to the
        original kind, so that a least-squares residual weighted by it equals
        the residual in the original kind (noise of the original FRF is
        uniform over lines).
    """

    __slots__ = ("f", "omega", "data", "weight", "response", "reference", "kind", "original_kind")

    def __init__(self, f, omega, data, weight, response, reference, kind, original_kind):
        self.f, self.omega, self.data, self.weight = f, omega, data, weight
        self.response, self.reference = response, reference
        self.kind, self.original_kind = kind, original_kind


def prepare(
    frf: FRF,
    band: Sequence[float] | None = None,
    kind: str = "receptance",
    response: Sequence[str] | str | None = None,
    reference: Sequence[str] | str | None = None,
    min_lines: int = 3,
) -> Prepared:
    """Band-limit an FRF and convert it exactly to ``kind`` (internal helper).

    Parameters
    ----------
    frf : FRF
        Input of any kind.
    band : (float, float), optional
        ``(f_min, f_max)`` [Hz]; default the whole FRF.
    kind : {"receptance", "mobility", "accelerance"}
        Form required by the method.
    response, reference : label(s), optional
        Sub-selection of DOFs.
    min_lines : int
        Minimum number of lines required in the band.
    """
    if not isinstance(frf, FRF):
        raise DataError(f"expected an ematk.FRF, got {type(frf).__name__}")
    if response is not None or reference is not None:
        resp = [response] if isinstance(response, str) else response
        ref = [reference] if isinstance(reference, str) else reference
        frf = frf.select(resp, ref)
    if band is not None:
        if len(band) != 2:
            raise FitError(f"band must be (f_min, f_max) in Hz, got {band!r}")
        frf = frf.band(float(band[0]), float(band[1]))
    p = KIND_POWER[kind] - KIND_POWER[frf.kind]
    f = np.array(frf.f)
    data = np.array(frf.data)
    if p < 0:
        keep = f > 0
        f, data = f[keep], data[keep]
    finite = np.all(np.isfinite(data), axis=(1, 2))
    f, data = f[finite], data[finite]
    if f.size < min_lines:
        where = (f"in band {float(band[0]):g}..{float(band[1]):g} Hz" if band is not None
                 else f"in the whole FRF ({float(frf.f[0]):g}..{float(frf.f[-1]):g} Hz)"
                 if frf.n_f else "in the FRF")
        raise FitError(f"only {f.size} usable lines {where} (need at least {min_lines})")
    omega = 2 * np.pi * f
    iw = 1j * omega
    if p:
        data = data * (iw**p)[:, None, None]
    weight = np.abs(omega) ** (-2 * p) if p > 0 else omega ** (2 * (-p))
    weight = np.where(np.isfinite(weight), weight, 0.0)
    weight = weight / np.max(weight)
    return Prepared(
        f, omega, data, weight, [str(d) for d in frf.response], [str(d) for d in frf.reference],
        kind, frf.kind,
    )


def snr_and_pairs(prep: Prepared, lambda2: np.ndarray, damping: str = "hysteretic") -> dict[str, np.ndarray]:
    """Modal SNR and pair flags of given poles, as rfp, grfp and polymax report them.

    ``snr`` is the modal SNR of :mod:`ematk.modal.selection` (the peak over
    the lines of the noise-whitened norm of each mode's own term, all FRFs
    together) [-]: the FRFs of ``prep`` in their *original* kind (where the
    noise is white), residues, lower and upper residual fitted by linear
    LSFD at the given poles.  The noise std of each FRF is the smallest of
    the residual level, its median estimate (as for rfp/grfp/polymax) and the
    model-free estimate from the second differences of adjacent lines
    (``median |H_{l-1} - 2 H_l + H_{l+1}| = sigma sqrt(6 ln 2)`` for white
    circular noise): peak picking and circle fit do not model every mode
    (a missed mode or an inexact pole would otherwise inflate the residual
    and hide the SNR of the modes they did find).  ``pair`` is
    :func:`ematk.modal.selection.pair_flags` (closer than
    ``PAIR_BANDWIDTHS`` half-power bandwidths to a neighbour).  Poles the
    linear fit cannot use (non-finite, ``Re lambda^2 <= 0``) get ``snr`` NaN.

    Parameters
    ----------
    prep : Prepared
        Band data (converted form; converted back here).
    lambda2 : ndarray of complex (n_modes,)
        Poles [rad^2/s^2].
    damping : {"hysteretic", "viscous"}
        Modal model of the residues.

    Returns
    -------
    dict
        ``snr`` [-] and ``pair`` (bool), each (n_modes,).
    """
    from .selection import _Problem, pair_flags

    lam2 = np.asarray(lambda2, complex).reshape(-1)
    f_r, eta_r = f_eta_from_lambda2(lam2)
    snr = np.full(lam2.size, np.nan)
    good = np.isfinite(lam2) & (lam2.real > 0)
    p = KIND_POWER[prep.kind] - KIND_POWER[prep.original_kind]
    keep = prep.f > 0
    data = prep.data[keep] / ((1j * prep.omega[keep]) ** p)[:, None, None]
    if np.any(good) and keep.sum() > 2 * (int(good.sum()) + 2):
        try:
            with np.errstate(all="ignore"):
                pb = _Problem(prep.f[keep], data, prep.original_kind, damping, True, True)
                C, r = pb.resid(lam2[good])
                d2 = np.abs(pb.Yc[2:] - 2 * pb.Yc[1:-1] + pb.Yc[:-2])
                sig_d = np.median(d2, axis=0) / np.sqrt(6 * np.log(2.0))
                sig = np.minimum(np.minimum(pb.sigma(r, int(good.sum())), pb.sigma_robust(r)),
                                 np.where(sig_d > 0, sig_d, np.inf))
                snr[good] = pb.snr(lam2[good], C, sig)
        except (FitError, np.linalg.LinAlgError, ValueError):
            pass
    return {"snr": snr, "pair": pair_flags(f_r, eta_r)}


def cmif(frf: FRF | np.ndarray) -> np.ndarray:
    """Complex mode indicator function: singular values of H(omega) per line.

    Parameters
    ----------
    frf : FRF or ndarray (n_f, n_out, n_in)
        FRFs (any kind; the CMIF is of the data as given).

    Returns
    -------
    ndarray, shape (n_f, min(n_out, n_in))
        Singular values in descending order per line [unit of the FRF].
    """
    data = frf.data if isinstance(frf, FRF) else np.asarray(frf)
    if data.ndim != 3:
        raise DataError(f"CMIF needs (n_f, n_out, n_in) data, got shape {data.shape}")
    return np.linalg.svd(data, compute_uv=False)


def find_peaks(
    indicator: np.ndarray,
    n_peaks: int | None = None,
    prominence: float = 0.2,
    min_width: float = 1.5,
) -> np.ndarray:
    """Indices of local maxima of a positive indicator, most prominent first.

    Parameters
    ----------
    indicator : ndarray (n_f,)
        E.g. the first CMIF curve or |H| [any unit].
    n_peaks : int, optional
        Keep at most this many (the most prominent).
    prominence : float
        Minimum prominence of a peak in log10 units of the indicator
        relative to its surroundings [decades] (0.2 = factor 1.6).
    min_width : float
        Minimum width of a peak at half its prominence [lines]; rejects
        single-line noise spikes.

    Returns
    -------
    ndarray of int
        Line indices, sorted by frequency.
    """
    from scipy.signal import find_peaks as _fp

    y = np.log10(np.maximum(np.asarray(indicator, dtype=float), np.finfo(float).tiny))
    idx, props = _fp(y, prominence=prominence, width=min_width)
    if idx.size and n_peaks is not None:
        order = np.argsort(props["prominences"])[::-1][: int(n_peaks)]
        idx = idx[order]
    return np.sort(idx)


def noise_level(data: np.ndarray) -> np.ndarray:
    """Robust estimate of the noise standard deviation of each FRF.

    From the median magnitude of the difference of adjacent lines: for
    white circular complex noise of standard deviation ``sigma``,
    ``median |H_{j+1} - H_j| = sigma sqrt(2 ln 2)``; smooth FRF content
    (resolved resonances) barely moves the median.

    Parameters
    ----------
    data : ndarray (n_f, n_out, n_in)
        FRFs on a grid fine enough to resolve the resonances.

    Returns
    -------
    ndarray (n_out, n_in)
        Noise standard deviation [unit of the FRF].
    """
    d = np.abs(np.diff(np.asarray(data), axis=0))
    return np.median(d, axis=0) / np.sqrt(2 * np.log(2))


def detect_modes(
    prep: Prepared,
    n_modes: int | None = None,
    prominence: float = 0.2,
    snr: float = 5.0,
) -> np.ndarray:
    """Resonance lines of prepared data, judged in the input kind.

    Peaks of the first CMIF of the FRFs in their original kind (where the
    noise is taken as uniform over lines) that are ``prominence`` decades
    above their surroundings and ``snr`` times above the noise floor
    (:func:`noise_level`).

    Returns
    -------
    ndarray of int
        Line indices into ``prep.f``, sorted by frequency.
    """
    ho = prep.data * np.sqrt(prep.weight)[:, None, None]
    ind = cmif(ho)[:, 0]
    floor = float(np.sqrt(np.sum(noise_level(ho) ** 2)))
    idx = find_peaks(ind, None, prominence)
    idx = idx[ind[idx] > snr * floor]
    if n_modes is not None and idx.size > n_modes:
        keep = np.argsort(ind[idx])[::-1][: int(n_modes)]
        idx = np.sort(idx[keep])
    return idx


def _half_power(x: np.ndarray, y: np.ndarray, k: int) -> tuple[float, float]:
    """Crossings of y = y[k]/sqrt(2) left and right of peak k, linear in x."""
    level = y[k] / np.sqrt(2.0)
    below = np.flatnonzero(y[:k] < level)
    above = np.flatnonzero(y[k + 1:] < level)
    if below.size == 0 or above.size == 0:
        return np.nan, np.nan
    i = below[-1]  # y[i] < level <= y[i+1]
    j = k + 1 + above[0]  # y[j-1] >= level > y[j]
    xa = x[i] + (level - y[i]) * (x[i + 1] - x[i]) / (y[i + 1] - y[i])
    xb = x[j - 1] + (level - y[j - 1]) * (x[j] - x[j - 1]) / (y[j] - y[j - 1])
    return xa, xb


def peak_picking(
    frf: FRF,
    band: Sequence[float] | None = None,
    n_modes: int | None = None,
    *,
    damping: str = "hysteretic",
    prominence: float = 0.2,
    response: Sequence[str] | str | None = None,
    reference: Sequence[str] | str | None = None,
) -> ModalTable:
    """Peak picking with half-power bandwidth.

    The indicator is the first CMIF curve (|H| for one FRF) of the
    receptance (``damping="hysteretic"``) or the mobility (``"viscous"``),
    whatever the input kind: for a hysteretic SDOF receptance the peak is at
    ``omega_r`` and the half-power points satisfy
    ``eta = (omega_b^2 - omega_a^2) / (2 omega_r^2)``; for a viscous SDOF
    mobility the peak is at ``omega_n = sqrt(omega_a omega_b)`` and
    ``zeta = (omega_b - omega_a) / (2 omega_n)``.  Peak position refined by a
    parabola through the three highest lines in ``(omega^2, 1/|H|^2)``
    (exact for a hysteretic SDOF receptance); half-power points by linear
    interpolation between lines.  Modal constants from the FRF value at the
    peak line, ``A = H(omega_k) (lambda^2 - omega_k^2)``.

    Accuracy (measured, tests/modal/test_peaks.py): SDOF with 50 lines per
    half-power band: f 1e-6, eta 0.1 % relative; the separated 3-mode system
    of tests/modal/conftest.py (2-36 lines per band), no noise: f 0.05 %,
    eta 4.5 %; with 1 % noise (accelerance): f 0.15 %, eta 4.4 %.  Degrades
    for overlapping modes (each peak is taken as one mode), coarse
    resolution and weak modes.

    Resolution: the half-power points are interpolated between lines, so an
    under-resolved peak gives too large a loss factor.  Measured on a
    hysteretic SDOF (1 Hz lines, peak anywhere between two lines), with
    ``n`` the true lines per half-power bandwidth ``eta f_r / df``: n = 6:
    eta up to 3.4 % high; n = 4: 7.5 %; n = 3: 12.5 %; n = 2: 27 %; n = 1:
    2.1x; n = 0.5: 3.8x; n = 0.3: 6.3x (the measured 1 Hz meas_point data,
    eta ~ 0.001, are 3-36x too large).  Each mode's measured bandwidth in
    lines is returned in ``extra["lines_per_bandwidth"]`` and a
    ``UserWarning`` names every mode with fewer than
    :data:`MIN_LINES_PER_BANDWIDTH` (= 3) measured lines: its eta (zeta) is
    then an upper bound, not an estimate (measured 3 lines correspond to
    about 2.7 true lines, eta up to ~15 % high).

    Parameters
    ----------
    frf : FRF
        Any kind, any grid.
    band : (float, float), optional
        Frequency band [Hz].
    n_modes : int, optional
        Number of peaks to keep (most prominent); default all peaks with
        ``prominence``.
    damping : {"hysteretic", "viscous"}
        Damping model assumed.
    prominence : float
        Minimum peak prominence [decades of the indicator].
    response, reference : label(s), optional
        DOF sub-selection.

    Returns
    -------
    ModalTable
        ``method="peak"``; ``f_std``/``eta_std`` NaN (no uncertainty model);
        ``extra["lines_per_bandwidth"]`` (half-power bandwidth / line
        spacing at the peak [-]) and ``extra["under_resolved"]`` (bool).

    Warns
    -----
    UserWarning
        A mode with fewer than ``MIN_LINES_PER_BANDWIDTH`` lines in its
        half-power bandwidth (loss factor overestimated).
    """
    if damping not in ("hysteretic", "viscous"):
        raise FitError(f"damping must be 'hysteretic' or 'viscous', got {damping!r}")
    target = "receptance" if damping == "hysteretic" else "mobility"
    prep = prepare(frf, band, target, response, reference, min_lines=5)
    ind = cmif(prep.data)[:, 0]
    idx = detect_modes(prep, n_modes, prominence)
    # move to the local maximum of this form's indicator (within 2 lines)
    idx = np.array(
        [max(range(max(i - 2, 0), min(i + 3, ind.size)), key=lambda j: ind[j]) for i in idx],
        dtype=int,
    )
    if idx.size == 0:
        raise FitError("no resonance peak found in the band")
    w = prep.omega
    nu = w**2
    lam2 = []
    res = []
    n_lines = []
    for k in idx:
        k = int(np.clip(k, 1, w.size - 2))
        # parabola in nu through 1/|H|^2 at k-1, k, k+1
        xs = nu[k - 1:k + 2]
        ys = 1.0 / ind[k - 1:k + 2] ** 2
        c2, c1, c0 = np.polyfit(xs - nu[k], ys, 2)
        nu_r = nu[k] - c1 / (2 * c2) if c2 > 0 else nu[k]
        if not (xs[0] <= nu_r <= xs[-1]):
            nu_r = nu[k]
        if damping == "hysteretic":
            nu_a, nu_b = _half_power(nu, ind, k)
            eta = (nu_b - nu_a) / (2 * nu_r)
            l2 = lambda2_from_f_eta(np.sqrt(nu_r) / (2 * np.pi), eta)
            bw = (np.sqrt(nu_b) - np.sqrt(nu_a)) / (2 * np.pi)
        else:
            wa, wb = _half_power(w, ind, k)
            wn = np.sqrt(wa * wb) if np.isfinite(wa * wb) else np.sqrt(nu_r)
            zeta = (wb - wa) / (2 * wn)
            l2 = lambda2_from_omega_pole(omega_pole_from_fn_zeta(wn / (2 * np.pi), zeta))
            bw = (wb - wa) / (2 * np.pi)
        n_lines.append(bw / (0.5 * (prep.f[k + 1] - prep.f[k - 1])))
        lam2.append(complex(l2))
        # modal constant from the receptance at the peak line
        h_rec = prep.data[k] if damping == "hysteretic" else prep.data[k] / (1j * w[k])
        res.append(h_rec * (l2 - nu[k]))
    lam2 = np.array(lam2)
    a = np.array(res)
    if damping == "viscous":
        wp = np.sqrt(lam2)
        a = a / (2j * wp)[:, None, None]
    ok = np.isfinite(lam2)
    n_lines = np.array(n_lines, dtype=float)[ok]
    under = n_lines < MIN_LINES_PER_BANDWIDTH
    name = "eta" if damping == "hysteretic" else "zeta"
    for f_r, d_r, n_r in zip(f_eta_from_lambda2(lam2[ok])[0][under],
                             (f_eta_from_lambda2(lam2[ok])[1] if damping == "hysteretic"
                              else zeta_from_lambda2(lam2[ok]))[under], n_lines[under]):
        warnings.warn(
            f"peak_picking: mode at {f_r:.4g} Hz has only {n_r:.2g} lines per half-power bandwidth "
            f"(< {MIN_LINES_PER_BANDWIDTH:g}): its {name} = {d_r:.3g} is an upper bound: the half-power "
            "points are interpolated between lines (SDOF: 27 % too large at 2 true lines, 2x at 1, 6x at "
            "0.3); use a finer frequency resolution or a parametric method (rfp, polymax)",
            UserWarning,
            stacklevel=2,
        )
    syn = modal_receptance(w, lam2[ok], a[ok], damping)
    if damping == "viscous":
        syn = syn * (1j * w)[:, None, None]
    sw = np.sqrt(prep.weight)[:, None, None]
    return ModalTable(
        lambda2=lam2[ok],
        synthesis_error=synthesis_error(prep.data * sw, syn * sw),
        residues=a[ok],
        response=prep.response,
        reference=prep.reference,
        damping=damping,
        method="peak",
        band=(float(prep.f[0]), float(prep.f[-1])),
        extra={"lines_per_bandwidth": n_lines, "under_resolved": under, **snr_and_pairs(prep, lam2[ok], damping)},
    )
