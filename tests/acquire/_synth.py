"""Synthetic impact tests on a viscous MDOF system with known modal parameters.

The accelerance of a viscously damped modal model is causal, so its impulse
response is an exact sum of decaying exponentials.  Records are synthesised
on a long periodic grid (``pad`` times the record) by multiplying the exact
FRF with the exact continuous spectrum of the (delayed, possibly repeated)
half-sine pulse, low-pass filtered identically on both channels (an ideal
zero-phase anti-aliasing filter), and taking the first ``n`` samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Modal:
    f_n: np.ndarray  # natural frequencies [Hz]
    zeta: np.ndarray  # viscous damping ratios [-]
    residue: np.ndarray  # (n_modes, n_channels) modal constants phi_j phi_k / m_r [1/kg]

    def accelerance(self, f: np.ndarray) -> np.ndarray:
        """Exact accelerance (n_channels, n_f) [m/s^2/N], e^{+i omega t}."""
        w = 2 * np.pi * np.asarray(f, dtype=float)
        wn = 2 * np.pi * self.f_n
        den = wn[:, None] ** 2 - w[None, :] ** 2 + 2j * self.zeta[:, None] * wn[:, None] * w[None, :]
        h = np.einsum("rc,rf->cf", self.residue, 1.0 / den)
        return -(w**2)[None, :] * h

    def windowed_accelerance(self, f: np.ndarray, tau: float) -> np.ndarray:
        """Accelerance of the system whose impulse response is multiplied by exp(-t/tau).

        Mode r: receptance c/(wn^2 - w^2 + 2i zeta wn w) has the poles p = wd + i zeta wn
        and q = -conj(p) (both Im > 0, causal) and
        A_r = -w^2 H_r = c - c/(p - q) [p^2/(p - w) - q^2/(q - w)]:
        a delta c (unchanged by a window equal to 1 at t = 0) plus exponentials
        1/(p - w) <-> -i exp(i p t), t > 0, whose poles the window moves to p + i/tau.
        """
        w = 2 * np.pi * np.asarray(f, dtype=float)[None, :]
        wn = 2 * np.pi * self.f_n
        out = np.zeros((self.residue.shape[1], w.size), dtype=complex)
        for r in range(self.f_n.size):
            p = wn[r] * (np.sqrt(1 - self.zeta[r] ** 2) + 1j * self.zeta[r])
            q = -np.conj(p)
            c = self.residue[r][:, None]
            ps, qs = p + 1j / tau, q + 1j / tau
            out += c - c / (p - q) * (p**2 / (ps - w) - q**2 / (qs - w))
        return out

    def eta_true(self) -> np.ndarray:
        """Loss factor Im(p^2)/Re(p^2) of each pole p [-]."""
        p = 2 * np.pi * self.f_n * (np.sqrt(1 - self.zeta**2) + 1j * self.zeta)
        lam2 = p**2
        return lam2.imag / lam2.real

    def f_true(self) -> np.ndarray:
        """omega_r / 2 pi with omega_r^2 = Re(p^2) [Hz]."""
        p = 2 * np.pi * self.f_n * (np.sqrt(1 - self.zeta**2) + 1j * self.zeta)
        return np.sqrt((p**2).real) / (2 * np.pi)


def half_sine_spectrum(f: np.ndarray, duration: float, amplitude: float = 1.0, delay: float = 0.0) -> np.ndarray:
    """Continuous Fourier transform of amplitude*sin(pi t/T), 0<=t<=T, delayed [N s]."""
    w = 2 * np.pi * np.asarray(f, dtype=float)
    a = np.pi / duration
    w_safe = np.where(np.abs(np.abs(w) - a) < 1e-9 * a, w * (1 + 1e-7) + 1e-7 * a, w)
    F = amplitude * a * (1 + np.exp(-1j * w_safe * duration)) / (a**2 - w_safe**2)
    return F * np.exp(-1j * w * delay)


def aa_filter(f: np.ndarray, f_c: float, order: int = 8) -> np.ndarray:
    """Zero-phase Butterworth magnitude."""
    return 1.0 / np.sqrt(1.0 + (np.asarray(f) / f_c) ** (2 * order))


def impacts(
    system: Modal,
    n_impacts: int,
    rng: np.random.Generator,
    *,
    fs: float = 4096.0,
    n: int = 4096,
    pad: int = 4,
    duration: float = 0.3e-3,
    duration_jitter: float = 0.1,
    pre_trigger: float = 0.01,
    force_noise: float = 0.0,
    response_noise: float = 0.0,
    double_hits: tuple[int, ...] = (),
    overloads: tuple[int, ...] = (),
    amplitude: float = 100.0,
    full_scale_factor: float = 1.5,
):
    """Force (n_impacts, n) [N] and response (n_impacts, n_ch, n) records plus truth.

    Noise levels are RMS fractions of the largest clean peak of each channel.
    Overloaded impacts are hit 3-5 times harder than the hardest clean one and both channels are clipped at
    full scale = full_scale_factor * the largest clean peak.
    """
    m = pad * n
    f = np.fft.rfftfreq(m, 1 / fs)
    acc = system.accelerance(f)
    aa = aa_filter(f, 0.4 * fs)
    force = np.empty((n_impacts, n))
    resp = np.empty((n_impacts, acc.shape[0], n))
    planted_double = {}
    for i in range(n_impacts):
        amp = amplitude * rng.uniform(0.6, 1.4)
        if i in overloads:
            amp = amplitude * 1.4 * rng.uniform(3.0, 5.0)  # at least twice the full scale
        T = duration * (1 + duration_jitter * rng.uniform(-1, 1))
        delay = pre_trigger + rng.uniform(0, 1) / fs
        F = half_sine_spectrum(f, T, amp, delay)
        if i in double_hits:
            dt = rng.uniform(1.5e-3, 6e-3)
            rel = rng.uniform(0.2, 0.8)
            planted_double[i] = (dt, rel)
            F = F + half_sine_spectrum(f, T, amp * rel, delay + T + dt)
        F = F * aa * fs  # sampled-signal scaling: x[k] ~ irfft(F * fs)
        force[i] = np.fft.irfft(F, m)[:n]
        resp[i] = np.fft.irfft(acc * F[None, :], m, axis=-1)[:, :n]
    clean = [i for i in range(n_impacts) if i not in overloads]
    fpk = np.abs(force[clean]).max()
    xpk = np.abs(resp[clean]).max(axis=(0, 2))
    force = force + force_noise * fpk * rng.standard_normal(force.shape)
    resp = resp + response_noise * xpk[None, :, None] * rng.standard_normal(resp.shape)
    fs_force = full_scale_factor * fpk
    fs_resp = full_scale_factor * xpk
    if overloads:
        force = np.clip(force, -fs_force, fs_force)
        resp = np.clip(resp, -fs_resp[None, :, None], fs_resp[None, :, None])
    info = {
        "fs_force": fs_force,
        "fs_resp": fs_resp,
        "double": planted_double,
        "sigma_force": force_noise * fpk,
        "sigma_resp": response_noise * xpk,
    }
    return force, resp, info


def example_system() -> Modal:
    """Four well separated modes, a driving point (all residues > 0) and a cross point."""
    f_n = np.array([120.0, 310.0, 640.0, 1150.0])
    zeta = np.array([0.02, 0.015, 0.01, 0.008])
    residue = np.array([[0.5, 0.4], [0.4, -0.3], [0.3, 0.25], [0.2, -0.15]])
    return Modal(f_n, zeta, residue)
