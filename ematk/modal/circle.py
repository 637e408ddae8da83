"""Circle fit (Kennedy-Pancu / Ewins) of the Nyquist plot near each resonance.

Near an isolated mode the FRF of the appropriate form traces a circle:

* hysteretic damping: the **receptance** ``A / (omega_r^2 (1 + i eta) - omega^2) + B``
  is exactly a circle; the angle of a point about the centre is
  ``psi = psi_r + 2 arctan((omega_r^2 - omega^2) / (eta omega_r^2))``;
* viscous damping: the **mobility** ``i omega A / (omega_n^2 - omega^2 + 2 i zeta omega_n omega) + B``
  is exactly a circle with
  ``psi = psi_r - 2 arctan((omega^2 - omega_n^2) / (2 zeta omega_n omega))``.

For each mode and each FRF the procedure is:

1. pick the lines around the peak (initial estimates from
   :func:`ematk.modal.peaks.peak_picking`) spanning about +-127 deg of the
   circle (``|omega^2 - omega_r^2| <= 2 eta omega_r^2``, at least 9 lines,
   never past half-way to a neighbouring mode);
2. algebraic least-squares circle (Taubin's fit, unbiased for short arcs);
3. natural frequency at the maximum sweep rate ``d psi / d omega^2``: the
   SDOF angle law above is fitted to the measured angles (its maximum rate
   is at ``omega_r``), which interpolates between lines exactly;
4. damping from every pair of points ``a`` below and ``b`` above resonance,
   ``eta_ab = (omega_b^2 - omega_a^2) / (omega_r^2 (tan(theta_a/2) + tan(theta_b/2)))``
   (viscous: ``zeta_ab = (omega_b^2 - omega_a^2) / (2 omega_n (omega_a tan(theta_a/2) + omega_b tan(theta_b/2)))``);
   the mean is reported and the standard deviation of the pair estimates
   is in ``extra["eta_pair_scatter"]``;
5. modal constant from the diameter and the angle of the resonance point
   (hysteretic ``|A| = D eta omega_r^2``, ``arg A = psi_r + pi/2``; viscous
   ``|A| = 2 D zeta omega_n``, ``arg A = psi_r``), and the residual offset
   ``B`` = the point of the circle opposite the resonance point
   (``extra["offset"]``, in the fitted form: receptance [m/N] or
   mobility [m/s/N]).

With several FRFs, per-FRF frequencies and damping are averaged with
weights ``D^2``; residues are per FRF.  From the second pass on
(``n_pass``), the terms of the other fitted modes are subtracted before
each circle is fitted, which removes most of the bias that neighbouring
modes put on an SDOF circle.  ``f_std``/``eta_std`` come from a
delete-group jackknife over the points of each circle, combined over the
FRFs with the weights and scaled by the Birge ratio ``sqrt(chi2 / (n - 1))``
of the FRFs' estimates when it exceeds 1 (a circle biased differently on
each FRF makes them disagree by more than their own stds).

Accuracy (measured; tests/modal/test_circle.py, systems of
tests/modal/conftest.py, max over modes and 5 seeds):

* separated modes (eta 0.01-0.05, 2-36 lines per half-power band), 9 FRFs,
  1 % noise: accelerance f 0.003 %, eta 0.36 %; receptance f 0.019 %,
  eta 1.8 %; viscous variant on viscous data: f 0.003 %, zeta 0.35 %;
  log-spaced grid: f 0.02 %, eta 0.35 %;
* driving point alone, 1 % noise, 40 draws: f 0.03 %, eta 1.25 %; the
  jackknife std / scatter ratio is 0.75-1.15 (f) and 0.88-1.0 (eta);
* no noise: f 1e-9, eta 1e-6 relative (classic independent fits,
  ``n_pass=1``: 0.06 % and 9 % on the 300 Hz mode);
* limitations: close modes (1 % apart) merge into one circle (one mode
  found, eta 3.5 % off); heavily damped overlapping modes (eta 0.2) are
  not detected as peaks and, if given through ``f_hz``, are 45 % off in
  eta; circles with fewer than ~2 lines per half-power band are rejected
  (:class:`FitError` naming the resolution).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares

from ..errors import FitError
from ..frf import FRF
from .peaks import peak_picking, prepare, snr_and_pairs
from .poles import (
    f_eta_from_lambda2,
    hysteretic_to_viscous,
    lambda2_from_f_eta,
    lambda2_from_omega_pole,
    omega_pole_from_fn_zeta,
)
from .synth import modal_receptance
from .table import ModalTable, synthesis_error

__all__ = ["circle_fit", "fit_circle"]


def fit_circle(z: np.ndarray) -> tuple[complex, float]:
    """Algebraic (Taubin) least-squares circle through complex points.

    Parameters
    ----------
    z : ndarray of complex, shape (n,), n >= 3
        Points in the complex plane [FRF unit].

    Returns
    -------
    centre : complex
    radius : float
    """
    z = np.asarray(z, dtype=complex)
    if z.size < 3:
        raise FitError(f"a circle needs at least 3 points, got {z.size}")
    zm = z.mean()
    u, v = (z - zm).real, (z - zm).imag
    s = u * u + v * v
    smean = s.mean()
    if smean <= 0:
        raise FitError("circle fit: all points coincide")
    Z0 = (s - smean) / (2.0 * np.sqrt(smean))
    M = np.column_stack([Z0, u, v])
    _, _, Vt = np.linalg.svd(M, full_matrices=False)
    a = Vt[-1].copy()
    a0 = a[0] / (2.0 * np.sqrt(smean))
    a3 = -smean * a0
    if a0 == 0:
        raise FitError("circle fit: points are collinear")
    cx = -a[1] / (2 * a0)
    cy = -a[2] / (2 * a0)
    r = np.sqrt(a[1] ** 2 + a[2] ** 2 - 4 * a0 * a3) / (2 * abs(a0))
    return complex(zm + cx + 1j * cy), float(r)


def _angle_model(p, x, viscous):
    psi_r, lnr, lnd = p
    r2 = np.exp(lnr)  # omega_r^2 (hyst) / omega_n^2 (visc)
    d = np.exp(lnd)  # eta / zeta
    if viscous:
        wn = np.sqrt(r2)
        w = np.sqrt(x)
        return psi_r - 2 * np.arctan((x - r2) / (2 * d * wn * w))
    return psi_r + 2 * np.arctan((r2 - x) / (d * r2))


def _one_circle(omega, z, nu0, d0, viscous):
    """Circle + angle-law fit of one mode in one FRF. Returns dict or None."""
    centre, radius = fit_circle(z)
    psi = np.unwrap(np.angle(z - centre))
    dpsi = np.diff(psi)
    if np.any(dpsi < -0.8 * np.pi) or psi[0] - psi[-1] < 0.5 * np.pi:
        # the angle must sweep clockwise by less than ~145 deg a line and
        # cover a quarter circle at least: otherwise the resonance is
        # under-resolved (or noise dominates)
        return None
    nu = omega**2
    k0 = int(np.argmin(np.abs(nu - nu0)))
    p0 = [psi[k0], np.log(nu0), np.log(max(d0, 1e-6))]
    sol = least_squares(_angle_model_res, p0, args=(nu, psi, viscous), method="lm")
    psi_r, lnr, lnd = sol.x
    nu_r = float(np.exp(lnr))
    # covariance of the angle-law fit -> std of omega_r^2
    dof = max(psi.size - 3, 1)
    s2 = float(np.sum(sol.fun**2)) / dof
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2
        std_lnr = float(np.sqrt(max(cov[1, 1], 0.0)))
        std_lnd = float(np.sqrt(max(cov[2, 2], 0.0)))
    except np.linalg.LinAlgError:
        std_lnr = std_lnd = np.nan
    below = nu < nu_r
    above = nu > nu_r
    th_a = psi[below] - psi_r
    th_b = psi_r - psi[above]
    ok_a = (th_a > 0) & (th_a < np.pi)
    ok_b = (th_b > 0) & (th_b < np.pi)
    nua, nub = nu[below][ok_a], nu[above][ok_b]
    ta, tb = np.tan(th_a[ok_a] / 2), np.tan(th_b[ok_b] / 2)
    if nua.size == 0 or nub.size == 0:
        return None
    if viscous:
        wn = np.sqrt(nu_r)
        wa, wb = np.sqrt(nua), np.sqrt(nub)
        est = (nub[None, :] - nua[:, None]) / (2 * wn * (wa[:, None] * ta[:, None] + wb[None, :] * tb[None, :]))
    else:
        est = (nub[None, :] - nua[:, None]) / (nu_r * (ta[:, None] + tb[None, :]))
    est = est.ravel()
    d_mean = float(np.mean(est))
    scatter = float(np.std(est, ddof=1)) if est.size > 1 else np.nan
    n_ind = min(nua.size, nub.size)
    diam = 2 * radius
    if viscous:
        amp = 2 * diam * d_mean * np.sqrt(nu_r)
        arg = psi_r
    else:
        amp = diam * d_mean * nu_r
        arg = psi_r + np.pi / 2
    return {
        "nu_r": nu_r,
        "nu_std": nu_r * std_lnr,
        "damp": d_mean,
        "damp_std": d_mean * std_lnd,
        "damp_std_pairs": scatter / np.sqrt(n_ind) if np.isfinite(scatter) else np.nan,
        "scatter": scatter,
        "n_pairs": est.size,
        "A": amp * np.exp(1j * arg),
        "offset": centre - radius * np.exp(1j * psi_r),
        "diameter": diam,
        "n_points": psi.size,
    }


def _mode_terms(omega, lam2, res, good, viscous):
    """Each mode's own term in the fitted form (receptance or mobility)."""
    n = lam2.size
    out = np.zeros((n, omega.size) + res.shape[1:], dtype=complex)
    for r in np.flatnonzero(good):
        h = modal_receptance(omega, lam2[r:r + 1], res[r:r + 1], "viscous" if viscous else "hysteretic")
        out[r] = h * (1j * omega)[:, None, None] if viscous else h
    return out


def _lines_per_bandwidth(f: np.ndarray, f0: np.ndarray, halfw: np.ndarray) -> np.ndarray:
    """Number of lines inside each half-power band (from the initial estimates)."""
    lo = f0 * np.sqrt(np.clip(1 - halfw, 0, None))
    hi = f0 * np.sqrt(1 + halfw)
    return np.searchsorted(f, hi) - np.searchsorted(f, lo)


def _birge(values, stds, mean) -> float:
    """Birge ratio ``max(1, sqrt(chi2 / (n - 1)))`` of estimates ``values`` with ``stds`` about ``mean``."""
    x = np.asarray(values, float)
    s = np.asarray(stds, float)
    ok = np.isfinite(x) & np.isfinite(s) & (s > 0)
    if ok.sum() < 2:
        return 1.0
    chi2 = float(np.sum(((x[ok] - mean) / s[ok]) ** 2))
    return max(1.0, float(np.sqrt(chi2 / (ok.sum() - 1))))


def _jackknife(omega, z, nu0, d0, viscous, full, n_groups):
    """Delete-group jackknife (interleaved points) of nu_r and the damping of one circle."""
    n = z.size
    G = min(int(n_groups), n)
    if G < 2 or n - int(np.ceil(n / G)) < 5:
        return full["nu_std"], full["damp_std"]
    idx = np.arange(n)
    nus, ds = [], []
    for g in range(G):
        keep = idx % G != g
        try:
            ft = _one_circle(omega[keep], z[keep], full["nu_r"], full["damp"], viscous)
        except (FitError, np.linalg.LinAlgError, ValueError):
            ft = None
        if ft is not None:
            nus.append(ft["nu_r"])
            ds.append(ft["damp"])
    if len(nus) < 2:
        return full["nu_std"], full["damp_std"]
    nus, ds = np.array(nus), np.array(ds)
    Gv = nus.size
    return (float(np.sqrt((Gv - 1) / Gv * np.sum((nus - nus.mean()) ** 2))),
            float(np.sqrt((Gv - 1) / Gv * np.sum((ds - ds.mean()) ** 2))))


def _deta_dzeta(zeta: float) -> float:
    h = 1e-6
    e = [f_eta_from_lambda2(lambda2_from_omega_pole(omega_pole_from_fn_zeta(1.0, z)))[1]
         for z in (zeta - h, zeta + h)]
    return float((e[1] - e[0]) / (2 * h))


def _angle_model_res(p, x, psi, viscous):
    return _angle_model(p, x, viscous) - psi


def circle_fit(
    frf: FRF,
    band: Sequence[float] | None = None,
    n_modes: int | None = None,
    *,
    damping: str = "hysteretic",
    f_hz: Sequence[float] | None = None,
    span: float = 2.0,
    min_points: int = 9,
    n_pass: int = 3,
    n_groups: int = 8,
    response: Sequence[str] | str | None = None,
    reference: Sequence[str] | str | None = None,
) -> ModalTable:
    """Circle fit of every resonance in a band (see module docstring).

    Measured accuracy (1 % noise, separated modes, accelerance): f 0.003 %,
    eta 0.36 % over 9 FRFs; driving point alone f 0.03 %, eta 1.25 %.

    Parameters
    ----------
    frf : FRF
        Any kind (converted exactly to receptance or mobility), any grid.
    band : (float, float), optional
        ``(f_min, f_max)`` [Hz].
    n_modes : int, optional
        Number of resonances (most prominent peaks of the first CMIF).
    damping : {"hysteretic", "viscous"}
        Receptance circle (loss factor) or mobility circle (damping ratio).
    f_hz : sequence of float, optional
        Initial natural frequencies [Hz] instead of peak picking.
    span : float
        Half-width of the fitted range in units of the half-power
        half-bandwidth (``|omega^2 - omega_r^2| <= span eta omega_r^2``) [-].
    min_points : int
        Minimum number of lines per circle (>= 4).
    n_pass : int
        Passes; from the second on, the terms of the other fitted modes are
        subtracted from the data before each circle is fitted (removes the
        bias from neighbouring modes; 1 = classic independent SDOF fits).
    n_groups : int
        Delete-group jackknife over the points of each circle for
        ``f_std``/``eta_std`` (< 2: standard errors of the angle-law fit).
    response, reference : label(s), optional
        DOF sub-selection.

    Returns
    -------
    ModalTable
        ``method="circle"``; residues per FRF; ``synthesis_error`` over the
        band without residual terms; ``extra``: ``eta_pair_scatter``
        (std of the pair estimates of eta or zeta), ``n_pairs``, ``offset``
        (n_modes, n_out, n_in), ``diameter`` (n_modes, n_out, n_in),
        ``lines_per_bandwidth``, and the estimated modal SNR ``snr`` [-]
        and pair flag ``pair`` with the meaning they have for rfp, grfp and
        polymax (:func:`ematk.modal.peaks.snr_and_pairs`).
    """
    if damping not in ("hysteretic", "viscous"):
        raise FitError(f"damping must be 'hysteretic' or 'viscous', got {damping!r}")
    viscous = damping == "viscous"
    target = "mobility" if viscous else "receptance"
    prep = prepare(frf, band, target, response, reference, min_lines=max(min_points, 4))
    omega = prep.omega
    nu = omega**2
    n_f, n_out, n_in = prep.data.shape
    with warnings.catch_warnings():
        # peak picking only gives the starting values here; the circle fit reports its own
        # resolution problems (lines per half-power bandwidth) below
        warnings.filterwarnings("ignore", message="peak_picking: mode at", category=UserWarning)
        init = peak_picking(frf, band, n_modes, damping=damping, response=response, reference=reference)
    if f_hz is not None:
        f0 = np.asarray(f_hz, dtype=float)
        # nearest peak-picking damping, else 1 %
        d_init = []
        for fr in f0:
            j = int(np.argmin(np.abs(init.f_hz - fr))) if init.n_modes else -1
            d_init.append(init.eta[j] if j >= 0 and abs(init.f_hz[j] / fr - 1) < 0.05 else 0.01)
        d0 = np.asarray(d_init)
    else:
        f0 = init.f_hz
        d0 = init.eta
    d0 = np.where(np.isfinite(d0) & (d0 > 0), d0, 0.01)
    order = np.argsort(f0)
    f0, d0 = f0[order], d0[order]
    if viscous:
        fn0, z0 = hysteretic_to_viscous(f0, d0)
        nu0 = (2 * np.pi * fn0) ** 2
        dd0 = z0
        halfw = 2 * z0  # |omega^2 - omega_n^2| ~ 2 zeta omega_n^2 at half power
    else:
        nu0 = (2 * np.pi * f0) ** 2
        dd0 = d0
        halfw = d0
    n_modes_ = f0.size
    lam2 = np.full(n_modes_, np.nan + 0j)
    f_std = np.full(n_modes_, np.nan)
    d_std = np.full(n_modes_, np.nan)
    scat = np.full(n_modes_, np.nan)
    npairs = np.zeros(n_modes_, dtype=int)
    res = np.zeros((n_modes_, n_out, n_in), dtype=complex)
    offs = np.full((n_modes_, n_out, n_in), np.nan + 0j)
    diams = np.zeros((n_modes_, n_out, n_in))
    def _fit_mode(r, data_r, hw, dd, last):
        lo = nu0[r] * (1 - span * hw)
        hi = nu0[r] * (1 + span * hw)
        if r > 0:
            lo = max(lo, 0.5 * (nu0[r] + nu0[r - 1]))
        if r < n_modes_ - 1:
            hi = min(hi, 0.5 * (nu0[r] + nu0[r + 1]))
        sel = np.flatnonzero((nu >= lo) & (nu <= hi))
        if sel.size < min_points:
            sel = np.sort(np.argsort(np.abs(nu - nu0[r]))[:min_points])
        out = []
        for j in range(n_out):
            for k in range(n_in):
                try:
                    fit = _one_circle(omega[sel], data_r[sel, j, k], nu0[r], dd, viscous)
                    if fit is not None and last and n_groups >= 2:
                        fit["nu_std"], fit["damp_std"] = _jackknife(
                            omega[sel], data_r[sel, j, k], nu0[r], dd, viscous, fit, n_groups)
                except (FitError, np.linalg.LinAlgError, ValueError):
                    fit = None
                if fit is not None:
                    out.append((j, k, fit))
        return out

    n_pass = max(1, int(n_pass))
    for it in range(n_pass):
        last = it == n_pass - 1
        others = None
        if it > 0:
            good = np.isfinite(lam2)
            if not np.any(good):
                break
            terms = _mode_terms(omega, lam2, res, good, viscous)  # (n_modes, n_f, n_out, n_in)
            others = terms.sum(axis=0)
            nu0 = np.where(good, lam2.real if not viscous else np.abs(lam2), nu0)
            dd0 = np.where(good, (lam2.imag / lam2.real) if not viscous else np.sin(
                0.5 * np.angle(lam2)), dd0)
        for r in range(n_modes_):
            data_r = prep.data if others is None else prep.data - (others - terms[r])
            fits = []
            # widen the range if the initial damping guess was too small
            for widen in (1.0, 3.0, 10.0) if it == 0 else (1.0,):
                fits = _fit_mode(r, data_r, halfw[r] * widen, dd0[r] * widen, last)
                if fits:
                    break
            for j, k, fit in fits:
                offs[r, j, k] = fit["offset"]
                diams[r, j, k] = fit["diameter"]
            if not fits:
                continue
            wts = np.array([ft["diameter"] ** 2 for _, _, ft in fits])
            wts = wts / wts.sum()
            nur = float(np.sum(wts * [ft["nu_r"] for _, _, ft in fits]))
            dmp = float(np.sum(wts * [ft["damp"] for _, _, ft in fits]))
            nstd = np.sqrt(np.sum(wts**2 * np.array([ft["nu_std"] for _, _, ft in fits]) ** 2))
            dstd = np.sqrt(np.sum(wts**2 * np.array([ft["damp_std"] for _, _, ft in fits]) ** 2))
            # the FRFs' estimates of one mode scatter by more than their own stds when an SDOF
            # circle is biased differently on each (neighbour leakage, residual terms): scale the
            # combined std by the Birge ratio sqrt(chi2 / (n - 1)) when it exceeds 1 (the PDG scale
            # factor for inconsistent measurements of one quantity)
            nstd *= _birge([ft["nu_r"] for _, _, ft in fits], [ft["nu_std"] for _, _, ft in fits], nur)
            dstd *= _birge([ft["damp"] for _, _, ft in fits], [ft["damp_std"] for _, _, ft in fits], dmp)
            scat[r] = float(np.sum(wts * [ft["scatter"] for _, _, ft in fits]))
            npairs[r] = int(sum(ft["n_pairs"] for _, _, ft in fits))
            if viscous:
                wp = omega_pole_from_fn_zeta(np.sqrt(nur) / (2 * np.pi), dmp)
                lam2[r] = lambda2_from_omega_pole(wp)
                # first-order propagation zeta -> eta (d eta / d zeta ~ 2)
                deta = _deta_dzeta(dmp)
                d_std[r] = deta * dstd
                scat[r] *= deta
                f_std[r] = nstd / (2 * np.sqrt(nur)) / (2 * np.pi)
                for j, k, ft in fits:
                    res[r, j, k] = ft["A"] / (2j * wp.real)
            else:
                lam2[r] = lambda2_from_f_eta(np.sqrt(nur) / (2 * np.pi), dmp)
                d_std[r] = dstd
                f_std[r] = nstd / (2 * np.sqrt(nur)) / (2 * np.pi)
                for j, k, ft in fits:
                    res[r, j, k] = ft["A"]
    ok = np.isfinite(lam2)
    lines_bw = _lines_per_bandwidth(prep.f, f0, halfw)
    if not np.any(ok):
        raise FitError(
            "circle fit failed for every mode: the Nyquist circles are not resolved (at most "
            f"{np.array2string(lines_bw, precision=2)} lines per half-power bandwidth by peak picking; "
            "a circle needs several lines across the resonance)"
        )
    syn = modal_receptance(omega, lam2[ok], res[ok], damping)
    if viscous:
        syn = syn * (1j * omega)[:, None, None]
    sw = np.sqrt(prep.weight)[:, None, None]
    return ModalTable(
        lambda2=lam2[ok],
        f_std=f_std[ok],
        eta_std=d_std[ok],
        synthesis_error=synthesis_error(prep.data * sw, syn * sw),
        residues=res[ok],
        response=prep.response,
        reference=prep.reference,
        damping=damping,
        method="circle",
        band=(float(prep.f[0]), float(prep.f[-1])),
        extra={
            "eta_pair_scatter": scat[ok],
            "n_pairs": npairs[ok],
            "offset": offs[ok],
            "diameter": diams[ok],
            "lines_per_bandwidth": lines_bw[ok],
            **snr_and_pairs(prep, lam2[ok], damping),
        },
    )
