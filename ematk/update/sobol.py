"""Scrambled Sobol' points without importing :mod:`scipy.stats` (1 s of docstring processing).

:func:`sobol_points` returns exactly the points of
``scipy.stats.qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)`` (the
Joe-Kuo direction numbers that scipy ships, its linear matrix scramble and
digital shift drawn from ``numpy.random.default_rng(seed)`` in scipy's order,
Gray-code order, 30 bits); ``tests/update/test_sobol.py`` compares them with
scipy's.  Used by the multi-start of :func:`ematk.update.update`.
"""

from __future__ import annotations

import functools
import os

import numpy as np

__all__ = ["sobol_points"]

_BITS = 30


@functools.cache
def _direction_data() -> tuple[np.ndarray, np.ndarray] | None:
    import scipy

    path = os.path.join(os.path.dirname(scipy.__file__), "stats", "_sobol_direction_numbers.npz")
    if not os.path.isfile(path):  # pragma: no cover - another scipy layout: scipy.stats.qmc does it
        return None
    with np.load(path) as dns:
        return np.asarray(dns["poly"]), np.asarray(dns["vinit"])


def _direction_numbers(d: int, poly: np.ndarray, vinit: np.ndarray) -> np.ndarray:
    v = np.zeros((d, _BITS), dtype=np.uint64)
    v[0, :] = 1
    for k in range(1, d):
        p = int(poly[k])
        m = p.bit_length() - 1
        row = [int(x) for x in vinit[k, :m]]
        for j in range(m, _BITS):
            new = row[j - m]
            pow2 = 1
            for i in range(m):
                pow2 <<= 1
                if (p >> (m - 1 - i)) & 1:
                    new ^= pow2 * row[j - i - 1]
            row.append(new)
        v[k, :] = row[:_BITS]
    shifts = (_BITS - 1 - np.arange(_BITS)).astype(np.uint64)
    return v << shifts[None, :]


def sobol_points(d: int, m: int, seed: int | None = 0) -> np.ndarray:
    """``2**m`` scrambled Sobol' points in ``[0, 1)^d`` (those of scipy's ``Sobol(d, seed=seed).random_base2(m)``).

    Parameters
    ----------
    d : int
        Dimension (1 .. 21201).
    m : int
        ``log2`` of the number of points.
    seed : int or None
        Seed of :func:`numpy.random.default_rng` for the scramble.

    Returns
    -------
    ndarray, shape (2**m, d)
    """
    data = _direction_data()
    if data is None:  # pragma: no cover
        from scipy.stats import qmc

        return qmc.Sobol(d=d, scramble=True, seed=seed).random_base2(m)
    poly, vinit = data
    v = _direction_numbers(int(d), poly, vinit)
    rng = np.random.default_rng(seed)
    pw = np.uint64(2) ** np.arange(_BITS, dtype=np.uint64)
    shift = rng.integers(0, 2, size=(d, _BITS), dtype=np.uint32).astype(np.uint64) @ pw
    ltm = np.tril(rng.integers(0, 2, size=(d, _BITS, _BITS), dtype=np.uint32)).astype(np.int64)
    idx = np.arange(_BITS)
    ltm[:, idx, idx] = 1
    msb = (_BITS - 1 - idx).astype(np.uint64)
    bits = ((v[:, :, None] >> msb[None, None, :]) & np.uint64(1)).astype(np.int64)  # (d, j, bit from the MSB)
    scr = np.einsum("dpk,djk->djp", ltm, bits) & 1
    v = (scr.astype(np.uint64) << msb[None, None, :]).sum(axis=2, dtype=np.uint64)
    n = 2 ** int(m)
    out = np.empty((n, d))
    q = shift.copy()
    scale = 1.0 / 2**_BITS
    out[0] = q * scale
    for i in range(n - 1):  # Gray-code order: flip the direction number of the lowest zero bit of i
        low = (~i & (i + 1)).bit_length() - 1
        q ^= v[:, low]
        out[i + 1] = q * scale
    return out
