"""Reproducible random test systems with known modes (for tests and benchmarks).

Independent of the estimators' own synthesis code (:mod:`ematk.modal.synth`,
:mod:`ematk.modal.lsfd`): the FRFs are built here directly from the
pole-residue formula of the project's convention (time dependence
``e^{+i omega t}``)::

    H_j(omega) = (i omega)^k  sum_r A_rj / (omega_r^2 (1 + i eta_r) - omega^2)

with ``k = 0, 1, 2`` for receptance, mobility, accelerance and real modal
constants ``A_rj = c_r phi_rj phi_r0`` (real mode shapes ``phi`` over the
responses, driving point at response 0, one reference).

A system (:func:`random_system`) has ``n_modes`` (default 5 or 6) modes in
60..900 Hz: one close pair 2 % apart with ``eta = 0.01`` each, the others
at least 8 % apart from every other mode with ``eta`` log-uniform in
0.005..0.1; the peak of each mode in the requested kind (``|c_r| omega_r^k /
(omega_r^2 eta_r)``) is log-uniform over a factor ``peak_range``; complex
circular Gaussian noise of standard deviation ``noise`` times the RMS of each
clean FRF is added (``E|n|^2 = (noise rms_j)^2``).  The lines run from
``f_min`` to ``f_max`` at ``df`` (default 20..1000 Hz at 0.5 Hz, 0 Hz is never
a line).

Modal SNR (:func:`modal_snr`, the rule of :mod:`ematk.modal.selection`): the
largest over the lines of the noise-whitened norm of the mode's own term,
``max_l sqrt(sum_j |term_rj(omega_l)|^2 / sigma_j^2)`` -- the peak of the mode
seen by all responses together, over the noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DataError
from ..frf import KIND_POWER

__all__ = ["RandomSystem", "random_system", "modal_snr", "match_modes"]

_KIND_POWER = KIND_POWER  # the one kind table (ematk.frf)


@dataclass(frozen=True)
class RandomSystem:
    """A random system and its noisy FRFs (see :func:`random_system`).

    Attributes
    ----------
    f : ndarray (n_f,)
        Lines [Hz].
    H : ndarray (n_f, n_out, 1)
        Noisy FRFs in ``kind`` [SI unit of the kind].
    clean : ndarray (n_f, n_out, 1)
        Noise-free FRFs.
    f_hz, eta : ndarray (n_modes,)
        True frequencies [Hz] and loss factors [-], sorted by frequency.
    A : ndarray (n_modes, n_out)
        Modal constants [1/kg] (receptance form).
    sigma : ndarray (n_out,)
        Complex noise standard deviation of each FRF [SI unit of the kind].
    snr : ndarray (n_modes,)
        Modal SNR of every mode (:func:`modal_snr`) [-].
    pair : tuple of int
        Indices of the close pair.
    kind : str
    seed : int
    """

    f: np.ndarray
    H: np.ndarray
    clean: np.ndarray
    f_hz: np.ndarray
    eta: np.ndarray
    A: np.ndarray
    sigma: np.ndarray
    snr: np.ndarray
    pair: tuple[int, int]
    kind: str
    seed: int

    def frf(self, clean: bool = False):
        """The FRFs as an :class:`ematk.FRF` (responses ``1Z+..``, reference ``1Z+``)."""
        from ..frf import FRF

        n_out = self.H.shape[1]
        return FRF(self.f, self.clean if clean else self.H, [f"{j + 1}Z+" for j in range(n_out)], ["1Z+"],
                   kind=self.kind)

    def redraw(self, seed: int) -> "RandomSystem":
        """Same system, new noise draw (noise seeded by ``seed``)."""
        rng = np.random.default_rng(seed)
        shape = self.clean.shape
        n = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) / np.sqrt(2.0)
        H = self.clean + n * self.sigma[None, :, None]
        return RandomSystem(self.f, H, self.clean, self.f_hz, self.eta, self.A, self.sigma, self.snr,
                            self.pair, self.kind, self.seed)


def _terms(f: np.ndarray, f_hz: np.ndarray, eta: np.ndarray, A: np.ndarray, kind: str) -> np.ndarray:
    """Each mode's own term, shape (n_f, n_modes, n_out)."""
    w = 2 * np.pi * np.asarray(f, float)
    wr2 = (2 * np.pi * np.asarray(f_hz, float)) ** 2
    den = wr2[None, :] * (1 + 1j * np.asarray(eta, float)[None, :]) - (w**2)[:, None]
    iwk = (1j * w) ** _KIND_POWER[kind]
    return (iwk[:, None] / den)[:, :, None] * np.asarray(A)[None, :, :]


def modal_snr(f, f_hz, eta, A, sigma, kind: str) -> np.ndarray:
    """Modal SNR of each mode [-].

    Parameters
    ----------
    f : ndarray (n_f,)
        Lines [Hz].
    f_hz, eta : ndarray (n_modes,)
        Frequencies [Hz] and loss factors [-].
    A : ndarray (n_modes, n_out)
        Modal constants (receptance form) [1/kg].
    sigma : ndarray (n_out,)
        Complex noise std of each FRF [SI unit of the kind].
    kind : str
        FRF kind.

    Returns
    -------
    ndarray (n_modes,)
        ``max_l sqrt(sum_j |A_rj (i omega_l)^k / (omega_r^2 (1 + i eta_r) - omega_l^2)|^2 / sigma_j^2)``.
    """
    t = _terms(f, f_hz, eta, A, kind) / np.asarray(sigma, float)[None, None, :]
    return np.sqrt(np.max(np.sum(np.abs(t) ** 2, axis=2), axis=0))


def random_system(
    seed: int,
    kind: str = "accelerance",
    *,
    n_modes: int | None = None,
    n_out: int = 6,
    noise: float = 0.01,
    f_min: float = 20.0,
    f_max: float = 1000.0,
    df: float = 0.5,
    peak_range: float = 100.0,
) -> RandomSystem:
    """Random system with a close pair and noisy FRFs (module docstring).

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng`` (system and noise).
    kind : {"receptance", "mobility", "accelerance"}
        FRF kind.
    n_modes : int, optional
        5 or more (default: 5 or 6 at random).
    n_out : int
        Number of responses [-].
    noise : float
        Complex noise std relative to each FRF's RMS [-].
    f_min, f_max, df : float
        Lines [Hz].
    peak_range : float
        Ratio of the largest to the smallest modal peak [-].

    Returns
    -------
    RandomSystem
    """
    if kind not in _KIND_POWER:
        raise DataError(f"kind must be one of {tuple(_KIND_POWER)}, got {kind!r}")
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 7)) if n_modes is None else int(n_modes)
    if n < 3:
        raise DataError(f"a random system needs at least 3 modes, got {n}")
    fp = float(np.exp(rng.uniform(np.log(100.0), np.log(800.0))))
    freqs = [fp, 1.02 * fp]
    etas = [0.01, 0.01]
    while len(freqs) < n:
        fc = float(np.exp(rng.uniform(np.log(60.0), np.log(900.0))))
        if np.min(np.abs(np.array(freqs) / fc - 1)) > 0.08:
            freqs.append(fc)
            etas.append(float(np.exp(rng.uniform(np.log(0.005), np.log(0.1)))))
    order = np.argsort(freqs)
    f_hz = np.array(freqs)[order]
    eta = np.array(etas)[order]
    pair = tuple(int(i) for i in np.flatnonzero(np.isin(order, [0, 1])))
    phi = rng.standard_normal((n, n_out))
    phi[:, 0] = np.sign(phi[:, 0]) * np.maximum(np.abs(phi[:, 0]), 0.5)  # driving point not at a node
    phi /= np.linalg.norm(phi, axis=1, keepdims=True)
    shape = phi * phi[:, :1]
    wr = 2 * np.pi * f_hz
    peak = np.exp(rng.uniform(0.0, np.log(peak_range), n))
    # peak of the mode in the kind: |c| wr^k / (wr^2 eta) * max_j |shape_j|
    c = peak * wr**2 * eta / wr ** _KIND_POWER[kind] / np.max(np.abs(shape), axis=1)
    A = c[:, None] * shape
    f = np.arange(f_min, f_max + 0.5 * df, df)
    clean = np.sum(_terms(f, f_hz, eta, A, kind), axis=1)[:, :, None]
    rms = np.sqrt(np.mean(np.abs(clean[:, :, 0]) ** 2, axis=0))
    sigma = noise * rms
    nz = (rng.standard_normal(clean.shape) + 1j * rng.standard_normal(clean.shape)) / np.sqrt(2.0)
    H = clean + nz * sigma[None, :, None]
    snr = modal_snr(f, f_hz, eta, A, sigma, kind)
    return RandomSystem(f, H, clean, f_hz, eta, A, sigma, snr, pair, kind, int(seed))


def match_modes(f_true: np.ndarray, eta_true: np.ndarray, f_est: np.ndarray, tol: float = 0.5):
    """One-to-one matching of estimated to true modes.

    An estimate matches a true mode when ``|f_est - f_true| < tol * eta_true * f_true``
    (within ``tol`` half-power bandwidths) and the pairing is the nearest one,
    greedily from the closest pair.

    Returns
    -------
    ndarray of int (n_true,)
        Index of the matched estimate per true mode, -1 if missed.
    ndarray of bool (n_est,)
        Estimates matched to no true mode (spurious).
    """
    f_true = np.asarray(f_true, float)
    f_est = np.asarray(f_est, float)
    d = np.abs(f_est[None, :] - f_true[:, None]) / (np.asarray(eta_true, float)[:, None] * f_true[:, None])
    hit = np.full(f_true.size, -1)
    used = np.zeros(f_est.size, bool)
    if f_est.size:
        for flat in np.argsort(d, axis=None, kind="stable"):
            i, j = divmod(int(flat), f_est.size)
            if d[i, j] >= tol:
                break
            if hit[i] < 0 and not used[j]:
                hit[i] = j
                used[j] = True
    return hit, ~used
