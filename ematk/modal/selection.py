"""Automatic, deterministic mode selection shared by rfp, grfp and PolyMAX.

Every estimator proposes starting poles (RFP: the poles of the rational
model at the number of peaks; PolyMAX: the medoids of the clusters of
stable poles over model orders).  :func:`select_modes` then decides which
modes the data support, with one rule for all methods:

1. **Maximum-likelihood fit.**  All poles are updated together with the
   residues and residual terms (variable projection,
   :func:`ematk.modal.lsfd.lsfd_arrays` with ``refine=True``) on the FRFs in
   their input kind, where the noise is white.
2. **Noise level.**  The complex noise standard deviation ``sigma_j`` of each
   FRF is estimated from the residual with its degrees of freedom,
   ``sigma_j^2 = sum_l |r_lj|^2 / (n_f - n_lin - n_pole / n_frf)`` (``n_lin``
   complex residues and residual terms per FRF, ``n_pole = 2 n_modes`` real pole
   parameters shared by the ``n_frf`` FRFs), never below ``1e-7`` of the
   FRF's RMS (noise-free data).
3. **Add a mode where the residual peaks.**  The whitened residual power
   ``p_l = sum_j |r_lj|^2 / sigma_j^2`` has ``2 p_l ~ chi2(2 n_frf)`` on
   noise (``sigma_j`` here the smaller of the estimate above and the median
   estimate of step 4, which a missing broad mode does not inflate); where
   its largest value exceeds the false-alarm level
   ``chi2.isf(alpha / n_f, 2 n_frf)`` a mode is tried there (loss factor from
   the best of a small grid, then all poles re-fitted by ML) and kept when
   it passes the test of step 4 (a cheap screen first: the test with all
   poles fixed).  Places that failed are not tried again until a mode has
   been added: the run of lines around the candidate within a decade of its
   residual power, and, when the candidate lies within ``NEAR_BANDWIDTHS =
   10`` half-power bandwidths of a mode of the model, that mode's whole
   neighbourhood (there the residual is most often the mode's own model
   error: on measured data with a roving sensor each response is a slightly
   different system, and a sharp high-SNR mode leaves several lobes of
   residual that would otherwise be tried one after the other).  Detected
   resonance peaks (``peak_hz``, e.g. the CMIF peaks of rfp/grfp) that no
   pole explains (none within its half-power bandwidth or two lines) are
   tried before the largest residual.  A candidate whose fit leaves two
   modes closer than half a half-power bandwidth (of the wider) failed: a
   split of one mode by model error (measured: PolyMAX on beam_fig4 1-1000 Hz
   added 465.6 Hz next to 468.1 Hz, eta 0.034), the rule of
   :func:`fixed_pole_selection`.  Repeated until no line stands out
   and no peak is left, ``max_add`` modes were added or ``MAX_FAILED_ADDS =
   2`` candidates in a row failed (model error of measured data also peaks
   in the residual).  This finds modes masked by stronger ones.

   Measured on ``measurements/beam_fig4_frf.uff`` (5 accelerances, 4 g roving
   sensor): the residual level ``sigma_j`` of the driving point is 4.4 (300-3600
   Hz fit) against a median estimate of 0.65 and an H1 coherence floor of
   0.03 (rms, complex std): the model error of the common-pole model, not the
   noise.  The true modes the search had not reached still passed the test of
   step 4 with that level by far (468 / 860 Hz: ``delta_chi2`` 175 / 819 times
   the threshold, SNR 77 / 206): what lost them were the start poles and the
   stop rule, not the test.
4. **Drop what the data do not support.**  For each mode the likelihood
   ratio of the model with and without it (other poles fixed, residues
   re-fitted), ``delta_chi2 = (RSS_without - RSS_with)`` of the data
   whitened to unit variance per real component, must exceed
   ``chi2.isf(alpha / n_f, 2 + 2 n_frf)`` (a chi-square test on the mode's
   ``2 + 2 n_frf`` parameters with a Bonferroni correction for the ``n_f``
   places a spurious pole could sit), and its estimated modal SNR must be at
   least ``snr_floor = 3`` (noise std for this SNR: the smaller of the above
   and the median estimate ``sqrt(median_l |r_lj|^2 / ln 2)``, which a mode
   still missing from the model does not inflate).  Poles outside the band,
   with ``eta`` outside
   ``(0, 0.5)``, or two modes closer than one line are also removed.  The
   least significant failing mode is dropped and the rest re-fitted until
   every mode passes.

Modal SNR (the rule the tests assert): the peak over the lines of the
noise-whitened norm of the mode's own term, ``SNR_r = max_l sqrt(sum_j
|term_rj(omega_l)|^2 / sigma_j^2)`` (the modal peak
``|A_rj| omega^k / (omega_r^2 eta_r)`` where a line hits the peak, all
responses together).  Every mode with ``SNR_r >= SNR_MIN = 6`` is to be
found; at ``alpha = 1e-3`` a noise-only band gives a spurious mode with
probability about ``alpha``.

5. **Split test.**  Each mode is replaced by two poles half a bandwidth
   either side (linear fit); if that lowers the whitened RSS by more than
   the threshold of step 4, the split is fitted by ML and kept when both
   survive step 4 (a close pair merged by the starting poles is resolved);
   a gain above the 1 % level of ``chi2(2 + 2 n_frf)`` only flags the mode as a
   possible unresolved pair.

Pairs: modes closer than ``PAIR_BANDWIDTHS = 3`` half-power bandwidths
(``|f_a - f_b| < 3 max(eta_a f_a, eta_b f_b)``) and modes flagged by the
split test carry ``extra["pair"] = True``.

Uncertainty: ``f_std``/``eta_std`` are ``s^2 (J^T J)^{-1}`` of the final ML
fit (projected Jacobian: residues and residual terms are nuisance
parameters; ``s^2`` the residual variance with the degrees of freedom of the
fit), first-order propagated.  This is the Cramér-Rao bound
(:func:`ematk.modal.crb.cramer_rao`) evaluated at the estimate.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.special import chdtri

from ..errors import FitError
from ..frf import KIND_POWER
from ._blas import one_thread

__all__ = ["select_modes", "linear_uncertainty", "fixed_pole_selection", "SNR_MIN", "PAIR_BANDWIDTHS", "ALPHA", "pair_flags",
           "modal_snr_of_fit"]

#: modes whose modal SNR is at least this are to be found by every method [-]
SNR_MIN = 6.0
#: false-alarm probability of the add/drop tests per band [-]
ALPHA = 1e-3
#: modes closer than this many half-power bandwidths are flagged as a pair [-]
PAIR_BANDWIDTHS = 3.0
#: estimated modal SNR below which a mode is never reported [-]
SNR_FLOOR = 3.0
#: the search of the residual stops after this many candidates in a row failed the test
MAX_FAILED_ADDS = 2
#: a residual peak within this many half-power bandwidths of a mode of the model is taken as
#: that mode's model error when its candidate fails (the failure does not stop the search) [-]
NEAR_BANDWIDTHS = 10.0
#: noise std never taken below this fraction of an FRF's RMS (noise-free data) [-]
REL_NOISE_FLOOR = 1e-7
#: half-power bandwidths either side of a mode over which the local lack of fit of
#: :func:`linear_uncertainty` is measured [-]
LOCAL_BANDWIDTHS = 2.0
_ETA_GRID = np.array([0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2])


def _f_eta(lam2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    re = lam2.real
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sqrt(np.maximum(re, 0.0)) / (2 * np.pi), lam2.imag / re


def pair_flags(f_hz: np.ndarray, eta: np.ndarray, bandwidths: float = PAIR_BANDWIDTHS) -> np.ndarray:
    """Modes closer to a neighbour than ``bandwidths`` half-power bandwidths (bool per mode)."""
    f_hz = np.asarray(f_hz, float)
    bw = np.abs(np.asarray(eta, float)) * f_hz
    d = np.abs(f_hz[:, None] - f_hz[None, :])
    lim = bandwidths * np.maximum(bw[:, None], bw[None, :])
    np.fill_diagonal(d, np.inf)
    return np.any(d < lim, axis=1)


class _Problem:
    """Whitened data and basis of one band (the fixed parts of the selection)."""

    def __init__(self, f, H, kind, damping, lower, upper, fixed=None):
        from .lsfd import _Basis

        self.f = np.asarray(f, float)
        self.H = np.asarray(H, complex)
        self.kind = kind
        self.damping = damping
        self.lower = lower
        self.upper = upper
        n_f = self.f.size
        self.Yc = self.H.reshape(n_f, -1)
        self.n_c = self.Yc.shape[1]
        self.rms = np.sqrt(np.mean(np.abs(self.Yc) ** 2, axis=0))
        self.basis = _Basis(2 * np.pi * self.f, KIND_POWER[kind], damping, lower, upper, fixed)
        self.n_extra = int(lower) + int(upper) + self.basis.fixed.size

    def fit(self, lam2, sig=None, reweight: bool = True, max_nfev: int = 200):
        """ML fit of all poles with the data whitened by ``sig`` (one pass; the
        covariance ``s^2 (J^T J)^{-1}`` does not depend on the overall scale)."""
        from .lsfd import _lam2, _refine, _solve

        if sig is None:
            sig = self.sigma(self.resid(lam2)[1], lam2.size)
        x, cov, _ = _refine(self.basis, self.whitened(sig), lam2, max_nfev)
        # iterated re-weighting from the new residual while the relative weights of
        # the FRFs move by more than 2 % (at most 3 more passes)
        for _ in range(3 if reweight else 0):
            sig_new = self.sigma(self.resid(_lam2(x))[1], lam2.size)
            ratio = sig_new / sig
            if ratio.size < 2 or ratio.max() / ratio.min() <= 1.02:
                break
            sig = sig_new
            x, cov, _ = _refine(self.basis, self.whitened(sig), _lam2(x))
        lam2 = _lam2(x)
        m = lam2.size
        sd = np.sqrt(np.clip(np.diag(cov), 0, None))
        f_hz, eta = _f_eta(lam2)
        Y = np.vstack([self.Yc.real, self.Yc.imag])
        C, _, _ = _solve(self.basis.build(lam2), Y)
        return self.pack(lam2, C, 0.5 * f_hz * sd[:m], eta * sd[m:], cov)

    def pack(self, lam2, C, f_std, eta_std, cov):
        from .lsfd import _complex_coeffs

        n_out, n_in = self.H.shape[1:]
        res, low, up = _complex_coeffs(C, lam2.size, self.basis, n_out, n_in)
        return {"lambda2": lam2, "residues": res, "lower_residual": low, "upper_residual": up,
                "f_std": f_std, "eta_std": eta_std, "cov": cov, "nfev": 0}

    def resid(self, lam2) -> tuple[np.ndarray, np.ndarray]:
        """Coefficients (real, unscaled) and complex residual (n_f, n_c) of the linear fit."""
        from .lsfd import _solve

        Y = np.vstack([self.Yc.real, self.Yc.imag])
        C, r, _ = _solve(self.basis.build(lam2), Y)
        n_f = self.f.size
        return C, r[:n_f] + 1j * r[n_f:]

    def sigma(self, resid: np.ndarray, n_modes: int) -> np.ndarray:
        dof = self.f.size - (n_modes + self.n_extra) - 2.0 * n_modes / self.n_c
        s = np.sqrt(np.sum(np.abs(resid) ** 2, axis=0) / max(dof, 1.0))
        # numerical floor (noise-free data): REL_NOISE_FLOOR of each FRF's RMS
        s = np.maximum(s, REL_NOISE_FLOOR * self.rms)
        s[~(s > 0)] = 1.0
        return s

    def sigma_robust(self, resid: np.ndarray) -> np.ndarray:
        """Noise std from the median of ``|r|^2`` (``E|n|^2 ln 2`` for circular Gaussian
        noise): not inflated by the lines of a mode that is not (yet) in the model."""
        s = np.sqrt(np.median(np.abs(resid) ** 2, axis=0) / np.log(2.0))
        s = np.maximum(s, REL_NOISE_FLOOR * self.rms)
        s[~(s > 0)] = 1.0
        return s

    def whitened(self, sig: np.ndarray) -> np.ndarray:
        w = np.sqrt(2.0) / sig  # unit variance per real component
        return np.vstack([self.Yc.real, self.Yc.imag]) * w

    def delta_chi2(self, lam2: np.ndarray, sig: np.ndarray) -> np.ndarray:
        """Increase of the whitened RSS when each mode is left out (poles fixed)."""
        from .lsfd import _solve

        Y = self.whitened(sig)
        full = float(np.sum(_solve(self.basis.build(lam2), Y)[1] ** 2))
        out = np.empty(lam2.size)
        for r in range(lam2.size):  # loop over modes, not lines
            keep = np.arange(lam2.size) != r
            if keep.any():
                out[r] = float(np.sum(_solve(self.basis.build(lam2[keep]), Y)[1] ** 2)) - full
            elif self.n_extra:
                from .lsfd import _solve as _s

                B = self.basis.build(lam2)[:, 2:]
                out[r] = float(np.sum(_s(B, Y)[1] ** 2)) - full
            else:
                out[r] = float(np.sum(Y**2)) - full
        return out

    def snr(self, lam2: np.ndarray, C: np.ndarray, sig: np.ndarray) -> np.ndarray:
        """Estimated modal SNR of each mode (module docstring)."""
        B = self.basis.build(lam2)
        out = np.empty(lam2.size)
        for r in range(lam2.size):  # loop over modes
            t = B[:, 2 * r, None] * C[2 * r][None] + B[:, 2 * r + 1, None] * C[2 * r + 1][None]
            out[r] = float(np.sqrt(np.max(np.sum(np.abs(t / sig[None]) ** 2, axis=1))))
        return out


def modal_snr_of_fit(f, H, kind, lam2, damping="hysteretic", lower=True, upper=True) -> np.ndarray:
    """Estimated modal SNR of given poles on FRFs (noise from the residual), [-]."""
    pb = _Problem(f, H, kind, damping, lower, upper)
    lam2 = np.asarray(lam2, complex)
    C, r = pb.resid(lam2)
    return pb.snr(lam2, C, np.minimum(pb.sigma(r, lam2.size), pb.sigma_robust(r)))


@one_thread
def select_modes(
    f: np.ndarray,
    H: np.ndarray,
    kind: str,
    lambda2: np.ndarray,
    *,
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    alpha: float = ALPHA,
    snr_floor: float = SNR_FLOOR,
    max_add: int = 8,
    n_modes: int | None = None,
    info: dict | None = None,
    fixed_lambda2: np.ndarray | None = None,
    peak_hz: np.ndarray | None = None,
) -> tuple[dict[str, Any], dict[str, list]]:
    """Mode selection with ML poles and calibrated standard deviations (module docstring).

    Parameters
    ----------
    f : ndarray (n_f,)
        Lines [Hz] (> 0 with a lower residual).
    H : ndarray (n_f, n_out, n_in)
        FRFs in ``kind`` [SI unit].
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    lambda2 : ndarray of complex
        Starting poles ``omega_r^2 (1 + i eta_r)`` [rad^2/s^2].
    damping : {"hysteretic", "viscous"}
        Modal model.
    lower_residual, upper_residual : bool
        Residual terms (nuisance parameters).
    alpha : float
        False-alarm probability of the add/drop tests [-].
    snr_floor : float
        Modes with an estimated modal SNR below this are dropped [-].
    max_add : int
        Largest number of modes added from the residual [-].
    n_modes : int, optional
        Keep at most this many modes (the most significant); no modes are
        added once this many are present.
    info : dict of lists, optional
        Per-start-pole diagnostics carried along (entries of added modes get
        NaN / -1).
    fixed_lambda2 : ndarray of complex, optional
        Poles kept fixed in every fit, with free residues, never tested nor
        reported (e.g. the roots of a rational model outside the band, which
        model the modes there) [rad^2/s^2].
    peak_hz : ndarray, optional
        Lines of detected resonance peaks [Hz] (e.g. of the CMIF): a peak that no
        pole of the model explains (none within its half-power bandwidth or two
        lines) is tried as a candidate before the largest residual.

    Returns
    -------
    out : dict
        As :func:`ematk.modal.lsfd.lsfd_arrays` (``lambda2``, ``residues``, ...,
        ``f_std``, ``eta_std``).
    info : dict of lists
        The carried diagnostics plus ``found_by`` ("start"/"residual"),
        ``delta_chi2``, ``snr`` and ``pair`` per mode.

    Raises
    ------
    FitError
        If no mode passes.
    """
    from .lsfd import _solve

    pb = _Problem(f, H, kind, damping, lower_residual, upper_residual, fixed_lambda2)
    n_f = pb.f.size
    f_lo, f_hi = float(pb.f.min()), float(pb.f.max())
    spacing = float(np.median(np.diff(pb.f))) if n_f > 1 else 1.0
    thr_drop = float(chdtri(2 + 2 * pb.n_c, alpha / n_f))
    thr_add = float(chdtri(2 * pb.n_c, alpha / n_f))
    info = {k: list(v) for k, v in (info or {}).items()}
    lam2 = np.asarray(lambda2, complex).reshape(-1)
    # start poles: loss factor at least 1e-5 (a pole on the real axis has no finite model)
    lam2 = lam2.real * (1 + 1j * np.maximum(lam2.imag / np.where(lam2.real > 0, lam2.real, 1.0), 1e-5))
    info["found_by"] = ["start"] * lam2.size
    for k in info:
        if len(info[k]) != lam2.size:
            info[k] = (list(info[k]) + [np.nan] * lam2.size)[: lam2.size]

    def sane(l2):
        fe, ee = _f_eta(l2)
        return np.isfinite(fe) & (fe >= f_lo) & (fe <= f_hi) & (ee > 0) & (ee < 0.5)

    def subset(d, keep):
        return {k: [v for v, o in zip(vals, keep) if o] for k, vals in d.items()}

    def fit_clean(l2, inf, sig0=None, trial: bool = False):
        """ML fit; drop poles that leave the band or lose their damping; refit."""
        ok = sane(l2)
        l2, inf = l2[ok], subset(inf, ok)
        for _ in range(l2.size + 1):
            if l2.size == 0:
                raise FitError("no mode left in the band after the pole update")
            # a trial (candidate mode) keeps the weights and has a short budget: a real
            # mode converges in a few steps from its candidate pole
            out = pb.fit(l2, sig0, reweight=not trial, max_nfev=15 if trial else 200)
            out["reweighted"] = not trial
            ok = sane(out["lambda2"])
            if np.all(ok):
                return out, inf
            l2, inf = out["lambda2"][ok], subset(inf, ok)
        raise FitError("pole update did not settle")  # pragma: no cover

    def linear(l2):
        """Fixed-pole fit in the format of the ML fit (standard deviations unknown)."""
        C, _ = pb.resid(l2)
        nan = np.full(l2.size, np.nan)
        return pb.pack(l2, C, nan, nan, None)

    def drop_loop(out, inf, guard: int = -1, sig0=None):
        """Drop the least significant failing mode (poles fixed) until all pass, then
        re-fit the survivors by ML and test again; returns (out, inf, drop, snr, sig).
        With ``guard > 0`` (a trial: the last ``guard`` modes were just added, data
        weights ``sig0``) return None as soon as one of the new modes is the one to drop;
        an old mode may be dropped (the new one replaces it)."""
        for _ in range(4):
            changed = False
            while True:
                l2 = out["lambda2"]
                C, r = pb.resid(l2)
                sig = pb.sigma(r, l2.size)
                drop = pb.delta_chi2(l2, sig)
                snr = pb.snr(l2, C, np.minimum(sig, pb.sigma_robust(r)))
                fe, _ = _f_eta(l2)
                srt = np.argsort(fe)
                close = np.flatnonzero(np.diff(fe[srt]) < spacing)
                score = np.minimum(drop / thr_drop, snr / snr_floor)
                if close.size:
                    pair = srt[[close[0], close[0] + 1]]
                    worst = int(pair[np.argmin(score[pair])])
                else:
                    worst = int(np.argmin(score))
                    if score[worst] >= 1.0:
                        break
                if guard > 0 and worst >= l2.size - guard:  # the trial's own mode fails
                    return None
                if l2.size == 1:
                    raise FitError("no mode passed the significance test (delta chi2 "
                                   f"{drop[0]:.1f} < {thr_drop:.1f} or SNR {snr[0]:.1f} < {snr_floor:g})")
                keep = np.arange(l2.size) != worst
                out, inf = linear(l2[keep]), subset(inf, keep)
                changed = True
            if not changed:
                return out, inf, drop, snr, sig
            out, inf = fit_clean(out["lambda2"], inf, sig0, trial=guard > 0)
        return out, inf, drop, snr, sig

    def rss(l2, sig_ref):
        return float(np.sum(_solve(pb.basis.build(l2), pb.whitened(sig_ref))[1] ** 2))

    def distinct(l2) -> bool:
        """Every two modes at least half a half-power bandwidth apart (of the wider one)."""
        fm, em = _f_eta(l2)
        d = np.abs(fm[:, None] - fm[None, :])
        np.fill_diagonal(d, np.inf)
        return not np.any(d < 0.5 * np.maximum((em * fm)[:, None], (em * fm)[None, :]))

    def better(out_new, out_old, sig_ref) -> bool:
        """A trial is kept when it has more modes, or as many and a significantly better fit."""
        n_new, n_old = out_new["lambda2"].size, out_old["lambda2"].size
        if n_new != n_old:
            return n_new > n_old
        return rss(out_old["lambda2"], sig_ref) - rss(out_new["lambda2"], sig_ref) > thr_drop

    out, info = fit_clean(lam2, info)
    out, info, drop, snr, sig = drop_loop(out, info)
    peaks = np.sort(np.asarray([] if peak_hz is None else peak_hz, float).reshape(-1))
    excluded = np.zeros(n_f, bool)  # places whose candidate failed (not tried again until a mode is added)
    failed = added = 0
    n_trials = 2 * int(max_add) + MAX_FAILED_ADDS + peaks.size
    for _ in range(n_trials):
        if failed >= MAX_FAILED_ADDS or added >= int(max_add):
            break
        if n_modes is not None and out["lambda2"].size >= n_modes:
            break
        l2 = out["lambda2"]
        _, r = pb.resid(l2)
        # the search whitens with the smaller of the residual level and its median estimate: a
        # broad mode still missing from the model inflates the mean residual power over many
        # lines (measured: 16x the noise for a mode with eta = 0.084 and driving-point SNR 60,
        # which then never stood out), not its median; keeping the mode is still decided by the
        # tests of the drop loop with the residual level of the model that holds it
        sig_s = np.minimum(sig, pb.sigma_robust(r))
        p = 2.0 * np.sum(np.abs(r / sig_s[None]) ** 2, axis=1)
        p[excluded] = 0.0  # do not retry a place that failed
        j = int(np.argmax(p))
        # a detected resonance peak that no pole explains (e.g. its start pole moved to a
        # neighbour in the ML fit) is tried first: it is evidence of a mode wherever the
        # residual level (model error elsewhere) leaves it
        fm, em = _f_eta(l2)
        for fk in peaks:
            k = int(np.argmin(np.abs(pb.f - fk)))
            if excluded[k] or np.any(np.abs(fm - fk) <= np.maximum(2 * spacing, em * fm)):
                continue
            j = k
            break
        else:
            if p[j] <= thr_add:
                break
        fc = float(pb.f[j])
        # the residual feature the candidate stands for: the run of lines around it within a
        # decade of its peak power (and above the search level), at least two lines either side
        hi = (p > max(thr_add, 0.1 * p[j])).astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], hi, [0]])))
        run_lo, run_hi = edges[::2], edges[1::2]
        k = int(np.searchsorted(run_hi, j, side="right"))
        place = np.abs(pb.f - fc) <= 2 * spacing
        if k < run_lo.size and run_lo[k] <= j < run_hi[k]:
            place[run_lo[k]:run_hi[k]] = True
        excluded |= place
        fm, em = _f_eta(l2)
        # within NEAR_BANDWIDTHS half-power bandwidths of a mode of the model, a residual peak is
        # most often that mode's own model error (measured data: per-response pole shifts of a
        # roving sensor leave several lobes of high-SNR residual around a sharp mode); a failure
        # there gives up that mode's neighbourhood (one trial per mode) and is no evidence that
        # the residual elsewhere holds no further mode (it does not count towards MAX_FAILED_ADDS)
        zone = np.maximum(NEAR_BANDWIDTHS * em * fm, 2 * spacing)
        near_m = np.flatnonzero(np.abs(fm - fc) <= zone)
        wc2 = (2 * np.pi * fc) ** 2
        # loss factor of the candidate: best linear fit over a small grid
        costs = [float(np.sum(np.abs(pb.resid(np.append(l2, wc2 * (1 + 1j * e)))[1] / sig_s[None]) ** 2))
                 for e in _ETA_GRID]
        cand = wc2 * (1 + 1j * _ETA_GRID[int(np.argmin(costs))])
        # cheap screen: the candidate must pass the test with all poles fixed
        if pb.delta_chi2(np.append(l2, cand), sig_s)[-1] < thr_drop:
            continue
        inf_new = {k: list(v) + [np.nan] for k, v in info.items()}
        inf_new["found_by"][-1] = "residual"
        try:
            out_n, inf_n = fit_clean(np.append(l2, cand), inf_new, sig, trial=True)
            res_n = drop_loop(out_n, inf_n, guard=1, sig0=sig)
        except (FitError, np.linalg.LinAlgError, ValueError):
            res_n = None
        if res_n is not None and not distinct(res_n[0]["lambda2"]):
            res_n = None  # the new mode split an old one (model error), as in fixed_pole_selection
        if res_n is None or not better(res_n[0], out, sig):
            if near_m.size:
                m_n = int(near_m[np.argmin(np.abs(fm[near_m] - fc))])
                excluded |= np.abs(pb.f - fm[m_n]) <= zone[m_n]
            failed += 1
            continue  # the new mode did not survive or did not help: keep the previous model
        out_n, inf_n, drop_n, snr_n, sig_n = res_n
        failed = 0
        if out_n["lambda2"].size > l2.size:
            added += 1
            excluded[:] = False  # the model changed: places that failed before may now succeed
        out, info, drop, snr, sig = out_n, inf_n, drop_n, snr_n, sig_n
    # split test: could a mode be an unresolved pair?  Replace it by two poles half
    # a bandwidth either side (linear fit); a significant gain -> ML fit of the split,
    # kept when both survive; a gain at the lenient level -> flag as a possible pair
    thr_flag = float(chdtri(2 + 2 * pb.n_c, 0.01))
    suspect = np.zeros(out["lambda2"].size, bool)
    for r in range(out["lambda2"].size):
        if n_modes is not None and out["lambda2"].size >= n_modes:
            break
        l2 = out["lambda2"]
        if r >= l2.size:
            break
        Y = pb.whitened(sig)
        base = float(np.sum(_solve(pb.basis.build(l2), Y)[1] ** 2))
        fr, er = _f_eta(l2[r : r + 1])
        wr2 = (2 * np.pi * fr[0]) ** 2
        two = wr2 * (1 + np.array([-0.5, 0.5]) * er[0]) ** 2 * (1 + 0.5j * er[0])
        l2s = np.concatenate([np.delete(l2, r), two])
        gain = base - float(np.sum(_solve(pb.basis.build(l2s), Y)[1] ** 2))
        if gain < thr_flag:
            continue
        suspect[r] = True
        if gain < thr_drop:
            continue
        inf_s = {k: [v for i, v in enumerate(vals) if i != r] + [vals[r], np.nan] for k, vals in info.items()}
        inf_s["found_by"][-1] = "split"
        try:
            out_s, inf_s = fit_clean(l2s, inf_s, sig, trial=True)
            res_s = drop_loop(out_s, inf_s, guard=2, sig0=sig)
        except (FitError, np.linalg.LinAlgError, ValueError):
            res_s = None
        if res_s is not None and res_s[0]["lambda2"].size > l2.size:
            out, info, drop, snr, sig = res_s
            suspect = np.zeros(out["lambda2"].size, bool)
    if n_modes is not None and out["lambda2"].size > n_modes:
        suspect = np.zeros(int(n_modes), bool)
        keep = np.sort(np.argsort(-drop, kind="stable")[: int(n_modes)])
        out, info = fit_clean(out["lambda2"][keep], subset(info, keep))
        C, r = pb.resid(out["lambda2"])
        sig = pb.sigma(r, out["lambda2"].size)
        drop = pb.delta_chi2(out["lambda2"], sig)
        snr = pb.snr(out["lambda2"], C, np.minimum(sig, pb.sigma_robust(r)))
    if not out.get("reweighted", True):  # final fit with the FRF weights iterated
        out, info = fit_clean(out["lambda2"], info)
        C, r = pb.resid(out["lambda2"])
        sig = pb.sigma(r, out["lambda2"].size)
        drop = pb.delta_chi2(out["lambda2"], sig)
        snr = pb.snr(out["lambda2"], C, np.minimum(sig, pb.sigma_robust(r)))
    fe, ee = _f_eta(out["lambda2"])
    info["delta_chi2"] = list(drop)
    info["snr"] = list(snr)
    info["pair"] = list(pair_flags(fe, ee) | suspect[: fe.size])
    return out, info


def _cov_with_null_directions(pb: "_Problem", x: np.ndarray, lam2: np.ndarray, sig: np.ndarray) -> np.ndarray:
    """``s^2 (J^T J)^+`` with infinite variance along directions the data do not determine
    (e.g. a spurious pole without residue, whose loss factor ran to the clip)."""
    from .lsfd import _normal_equations, _solve

    Y = pb.whitened(sig)
    B, dcols = pb.basis.build(lam2, deriv=True)
    C, resid, Q = _solve(B, Y)
    JtJ, _ = _normal_equations(pb.basis, x, (lam2, dcols, C, resid, Q), Y.shape)
    dof = max(Y.size - 2 * lam2.size - pb.basis.n_cols(lam2.size) * Y.shape[1], 1)
    s2 = float(np.sum(resid**2)) / dof
    d = np.sqrt(np.abs(np.diag(JtJ)))
    d[~(d > 0)] = 1.0
    w, V = np.linalg.eigh(JtJ / np.outer(d, d))
    null = w <= 1e-10 * max(float(w.max()), np.finfo(float).tiny)
    cov = s2 * (V[:, ~null] / w[~null]) @ V[:, ~null].T / np.outer(d, d)
    bad = np.any(np.abs(V[:, null]) > 1e-3, axis=1)
    cov[bad, :] = np.inf
    cov[:, bad] = np.inf
    return cov


@one_thread
def linear_uncertainty(
    f: np.ndarray,
    H: np.ndarray,
    kind: str,
    lambda2: np.ndarray,
    *,
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    max_nfev: int = 30,
    fixed_lambda2: np.ndarray | None = None,
) -> dict[str, Any]:
    """Standard deviations, modal SNR and pair flags of poles kept as a linear estimator gave them.

    For ``refine=False`` paths (PolyMAX medoids, linear RFP poles): the
    estimate ``x_lin = (ln omega_r^2, ln eta_r)`` is not the maximum-likelihood
    one, so its error is ``(x_lin - x_ml) + (x_ml - x_true)``.  The first part
    is known on each data set: the ML poles are computed here from ``x_lin``
    (variable-projection Levenberg-Marquardt, at most ``max_nfev``
    evaluations, data whitened by the residual level of each FRF); the second
    has the ML covariance ``s^2 (J^T J)^{-1}`` (the Cramér-Rao bound at the
    estimate).  The reported variance is their sum,
    ``var(x) = diag(cov_ml) + (x_lin - x_ml)^2``, propagated to
    ``f_std = f / 2 std(u)`` [Hz] and ``eta_std = eta std(v)`` [-].  For a
    normal ML error independent of the (known) offset ``d`` the interval
    ``x_lin +- 1.96 sqrt(s^2 + d^2)`` covers the truth with probability
    >= 95 % for every ``d`` (the minimum, 95 %, at ``d = 0``).

    Parameters
    ----------
    f : ndarray (n_f,)
        Lines [Hz] (> 0 with a lower residual).
    H : ndarray (n_f, n_out, n_in)
        FRFs in ``kind`` [SI unit].
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind (the noise is taken white in this kind).
    lambda2 : ndarray of complex (n_modes,)
        The estimator's poles [rad^2/s^2] (kept unchanged).
    damping : {"hysteretic", "viscous"}
        Modal model.
    lower_residual, upper_residual : bool
        Residual terms (nuisance parameters).
    max_nfev : int
        Evaluation budget of the ML fit [-].
    fixed_lambda2 : ndarray of complex, optional
        Fixed poles with free residues (as in :func:`select_modes`) [rad^2/s^2].

    Returns
    -------
    dict
        ``f_std`` [Hz], ``eta_std`` [-], ``snr`` [-], ``pair`` (bool),
        ``delta_chi2`` [-] per mode (NaN standard deviations where the ML fit
        failed or a pole has no damping), ``ml_lambda2`` (the ML poles or None).
    """
    from .lsfd import _params, _refine

    pb = _Problem(f, H, kind, damping, lower_residual, upper_residual, fixed_lambda2)
    lam2 = np.asarray(lambda2, complex).reshape(-1)
    m = lam2.size
    f_hz, eta = _f_eta(lam2)
    C, r = pb.resid(lam2)
    sig = pb.sigma(r, m)
    nan = np.full(m, np.nan)
    out = {"f_std": nan.copy(), "eta_std": nan.copy(), "ml_lambda2": None,
           "snr": pb.snr(lam2, C, np.minimum(sig, pb.sigma_robust(r))),
           "delta_chi2": pb.delta_chi2(lam2, sig), "pair": pair_flags(f_hz, eta)}
    if m == 0 or not np.all((lam2.real > 0) & (eta > 0)):
        return out
    try:
        x_ml, cov, _ = _refine(pb.basis, pb.whitened(sig), lam2, int(max_nfev))
    except (FitError, np.linalg.LinAlgError, ValueError):
        return out
    from .lsfd import _lam2

    lam_ml = _lam2(x_ml)
    if not np.all(np.isfinite(np.diag(cov))):
        cov = _cov_with_null_directions(pb, x_ml, lam_ml, sig)
    # local lack of fit: the whitened residual power of the ML model within
    # LOCAL_BANDWIDTHS half-power bandwidths of each mode over its expectation
    # (a merged pair or a missing neighbour leaves a residual there)
    _, r_ml = pb.resid(lam_ml)
    p = np.sum(np.abs(r_ml / sig[None]) ** 2, axis=1)  # (n_f,), E = n_c per line on noise
    p = p / max(float(np.mean(p)), np.finfo(float).tiny)  # relative to the band average (the s^2 of cov)
    spacing = float(np.median(np.diff(pb.f))) if pb.f.size > 1 else 1.0
    infl = np.ones(m)
    for i in range(m):  # loop over modes
        near = np.abs(pb.f - f_hz[i]) <= max(LOCAL_BANDWIDTHS * eta[i] * f_hz[i], 3 * spacing)
        if near.any():
            infl[i] = max(1.0, float(np.mean(p[near])))
    var = (np.diag(cov) + (_params(lam2) - x_ml) ** 2) * np.concatenate([infl, infl])
    var = np.where(np.isnan(var), np.inf, var)  # not determined by the data: infinite std
    sd = np.sqrt(np.maximum(var, 0.0))
    out["f_std"] = 0.5 * f_hz * sd[:m]
    out["eta_std"] = eta * sd[m:]
    out["ml_lambda2"] = lam_ml
    out["lack_of_fit"] = infl
    return out


@one_thread
def fixed_pole_selection(
    f: np.ndarray,
    H: np.ndarray,
    kind: str,
    lambda2: np.ndarray,
    *,
    damping: str = "hysteretic",
    lower_residual: bool = True,
    upper_residual: bool = True,
    alpha: float = ALPHA,
    snr_floor: float = SNR_FLOOR,
    n_modes: int | None = None,
    max_add: int = 8,
    fixed_lambda2: np.ndarray | None = None,
) -> tuple[np.ndarray, list]:
    """Which poles the data support, without moving any pole (the ``refine=False`` paths).

    1. The test of :func:`select_modes` (likelihood ratio of each mode with the
       others fixed above ``chi2.isf(alpha / n_f, 2 + 2 n_frf)`` and modal SNR >=
       ``snr_floor``; poles outside the band, without damping or closer than one
       line to another dropped) applied to the given poles: the least significant
       failing pole is dropped until all pass.
    2. Where the whitened residual peaks above the false-alarm level (a mode the
       estimator missed, e.g. in the shoulder of a stronger one), farther than
       half a half-power bandwidth (and two lines) from every kept pole, a pole at that
       line with the best loss factor of a small grid is added when it passes
       the same test and the ML fit of all poles (used only for this decision)
       keeps every mode distinct (half a half-power bandwidth apart) and
       significant (at most ``max_add``, stopping after ``MAX_FAILED_ADDS``
       failures); the others are not moved.  Such a pole is only as good as the
       line spacing and the grid: :func:`linear_uncertainty` reports it with a
       standard deviation that includes its distance to the ML pole.
    3. At most ``n_modes`` (the most significant) are kept.

    Returns
    -------
    lambda2 : ndarray of complex
        The kept poles [rad^2/s^2] (given ones first, in their order, then added ones).
    found_by : list of str
        "start" or "residual" per kept pole.
    """
    pb = _Problem(f, H, kind, damping, lower_residual, upper_residual, fixed_lambda2)
    n_f = pb.f.size
    thr = float(chdtri(2 + 2 * pb.n_c, alpha / n_f))
    thr_add = float(chdtri(2 * pb.n_c, alpha / n_f))
    spacing = float(np.median(np.diff(pb.f))) if n_f > 1 else 1.0
    lam2 = np.asarray(lambda2, complex).reshape(-1)
    fe, ee = _f_eta(lam2)
    ok = np.isfinite(fe) & (fe >= pb.f.min()) & (fe <= pb.f.max()) & (ee > 0) & (ee < 0.5)
    lam2, found = lam2[ok], ["start"] * int(ok.sum())

    def drop_loop(l2, fb):
        drop = np.zeros(0)
        while l2.size:
            C, r = pb.resid(l2)
            sig = pb.sigma(r, l2.size)
            drop = pb.delta_chi2(l2, sig)
            score = np.minimum(drop / thr, pb.snr(l2, C, np.minimum(sig, pb.sigma_robust(r))) / snr_floor)
            fl = _f_eta(l2)[0]
            srt = np.argsort(fl)
            close = np.flatnonzero(np.diff(fl[srt]) < spacing)
            if close.size:
                pair = srt[[close[0], close[0] + 1]]
                worst = int(pair[np.argmin(score[pair])])
            else:
                worst = int(np.argmin(score))
                if score[worst] >= 1.0:
                    break
            l2 = np.delete(l2, worst)
            fb = [v for i, v in enumerate(fb) if i != worst]
            drop = np.delete(drop, worst)
        return l2, fb, drop

    def confirmed(l2, sig) -> bool:
        """The ML fit (used only for this decision) keeps every mode distinct and significant:
        a pole added where the residual is the model error of a fixed neighbour is not."""
        try:
            ml = pb.fit(l2, sig, reweight=False, max_nfev=15)["lambda2"]
        except (FitError, np.linalg.LinAlgError, ValueError):
            return False
        fm, em = _f_eta(ml)
        if not np.all(np.isfinite(fm) & (fm >= pb.f.min()) & (fm <= pb.f.max()) & (em > 0) & (em < 0.5)):
            return False
        d = np.abs(fm[:, None] - fm[None, :])
        lim = 0.5 * np.maximum((em * fm)[:, None], (em * fm)[None, :])
        np.fill_diagonal(d, np.inf)
        if np.any(d < np.maximum(lim, spacing)):
            return False
        C, r = pb.resid(ml)
        sg = pb.sigma(r, ml.size)
        snr = pb.snr(ml, C, np.minimum(sg, pb.sigma_robust(r)))
        return bool(np.all(pb.delta_chi2(ml, sg) >= thr) and np.all(snr >= snr_floor))

    lam2, found, drop = drop_loop(lam2, found)
    failed = added = 0
    tried: list[float] = []
    while failed < MAX_FAILED_ADDS and added < int(max_add) and (n_modes is None or lam2.size < n_modes):
        _, r = pb.resid(lam2)
        sig = pb.sigma(r, lam2.size)
        p = 2.0 * np.sum(np.abs(r / sig[None]) ** 2, axis=1)
        for ft in tried:
            p[np.abs(pb.f - ft) <= 2 * spacing] = 0.0
        # not within half a half-power bandwidth of a kept pole: there the residual is the
        # kept pole's own error (it is not moved), not another mode
        fk, ek = _f_eta(lam2)
        for fr, er in zip(fk, ek):
            p[np.abs(pb.f - fr) < max(2 * spacing, 0.5 * er * fr)] = 0.0
        j = int(np.argmax(p))
        if p[j] <= thr_add:
            break
        tried.append(float(pb.f[j]))
        wc2 = (2 * np.pi * pb.f[j]) ** 2
        costs = [float(np.sum(np.abs(pb.resid(np.append(lam2, wc2 * (1 + 1j * e)))[1] / sig[None]) ** 2))
                 for e in _ETA_GRID]
        trial = np.append(lam2, wc2 * (1 + 1j * _ETA_GRID[int(np.argmin(costs))]))
        l2, fb, dr = drop_loop(trial, found + ["residual"])
        if l2.size <= lam2.size or not confirmed(l2, sig):
            failed += 1
            continue
        lam2, found, drop, failed, added, tried = l2, fb, dr, 0, added + 1, []
    if n_modes is not None and lam2.size > n_modes:
        keep = np.sort(np.argsort(-drop, kind="stable")[: int(n_modes)])
        lam2, found = lam2[keep], [found[i] for i in keep]
    return lam2, found
