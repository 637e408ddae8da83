"""Layout of a supported beam for the exact solver: nodes, segments, scaled supports, caches.

The beam is split into segments at the supports (and, for a harmonic response,
at the force points); :class:`_Layout` holds the scaled node positions, the
scaled 3x3 support matrices and their undamped symmetric parts, the
orthonormal constraint rows and the row/column offsets of the global matrix.
Layouts of recently solved systems are kept (:func:`_layout_cached`, keyed by
:func:`_system_key`); a layout's own cache holds the per-system constants of the
eigen-solver (fast assembly maps, static nullity, eta bound).  Also the
conversions between ``lambda^2`` and the non-dimensional ``sh = (beta_w L)^4``.
"""

from __future__ import annotations

import collections
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ...errors import DataError
from ..system import Beam, BeamSystem


@dataclass(frozen=True, eq=False)
class _Layout:
    beam: Beam
    xh: np.ndarray  # scaled node positions, sorted, 0 ... 1
    ell: np.ndarray  # scaled segment lengths
    K: tuple  # scaled 3x3 complex support matrices per node
    K0: tuple  # scaled undamped symmetric part per node
    C: tuple  # scaled constraint rows per node (m, 3), orthonormal
    alpha: float
    mult_off: np.ndarray  # column offset of each node's multipliers
    n_unknowns: int
    jump_row: np.ndarray  # first row of each node's jump equations
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)  # fast maps

    @property
    def n_nodes(self) -> int:
        return int(self.xh.size)

    @property
    def n_seg(self) -> int:
        return int(self.ell.size)


def _scale_q(beam: Beam) -> np.ndarray:
    return np.array([beam.L, beam.L, 1.0])


def _orth_rows(C: np.ndarray) -> np.ndarray:
    if C.shape[0] == 0:
        return np.zeros((0, 3))
    _, sv, vt = np.linalg.svd(C, full_matrices=False)
    rank = int(np.sum(sv > 1e-12 * sv.max()))
    return vt[:rank].copy()


def _layout(system: BeamSystem, extra_x: Sequence[float] = ()) -> _Layout:
    beam = system.beam
    L = beam.L
    xs = [0.0, 1.0] + [s.x / L for s in system.supports] + [float(x) / L for x in extra_x]
    xs_sorted: list[float] = []
    for x in sorted(xs):
        if x < -1e-12 or x > 1 + 1e-12:
            raise DataError(f"position {x * L} m lies outside the beam [0, {L}] m")
        x = min(max(x, 0.0), 1.0)
        if not xs_sorted or x - xs_sorted[-1] > 1e-12:
            xs_sorted.append(x)
    xh = np.array(xs_sorted)
    Sq = _scale_q(beam)
    fac = L / beam.EI
    Ks, K0s, Cs = [], [], []
    for x in xh:
        K = np.zeros((3, 3), complex)
        rows = []
        for s in system.supports:
            if abs(s.x / L - x) <= 1e-12:
                K = K + s.K
                rows.append(np.asarray(s.C))
        Kh = fac * (Sq[:, None] * K * Sq[None, :])
        Ks.append(Kh)
        K0s.append(0.5 * (Kh + Kh.T).real)
        C = np.vstack(rows) if rows else np.zeros((0, 3))
        Cs.append(_orth_rows(C * Sq[None, :]) if C.shape[0] else np.zeros((0, 3)))
    n_seg = xh.size - 1
    m = np.array([c.shape[0] for c in Cs])
    mult_off = 6 * n_seg + np.concatenate([[0], np.cumsum(m)[:-1]])
    jump_row = np.zeros(xh.size, int)
    row = 0
    for j in range(xh.size):
        if 0 < j < n_seg:
            row += 3
        jump_row[j] = row
        row += 3 + m[j]
    return _Layout(
        beam=beam,
        xh=xh,
        ell=np.diff(xh),
        K=tuple(Ks),
        K0=tuple(K0s),
        C=tuple(Cs),
        alpha=beam.A * L * L / beam.I,
        mult_off=mult_off,
        n_unknowns=int(6 * n_seg + m.sum()),
        jump_row=jump_row,
    )


#: Layouts of recently solved systems, keyed by their content (the layout holds the
#: per-system constants of the eigen-solver: fast assembly maps, static nullity, eta bound).
_LAYOUTS: collections.OrderedDict = collections.OrderedDict()


_LAYOUTS_MAX = 16


_MAPS_PER_LAYOUT = 8  # fast maps kept per layout (continuation visits many support matrices)


def _system_key(system: BeamSystem) -> tuple:
    b = system.beam
    sup = tuple(
        (float(s.x), np.asarray(s.K).dtype.str, np.asarray(s.K).tobytes(), np.asarray(s.C).shape,
         np.asarray(s.C, float).tobytes())
        for s in system.supports
    )
    return (float(b.E), float(b.rho), float(b.L), float(b.A), float(b.I)) + sup


def _layout_cached(system: BeamSystem) -> _Layout:
    """:func:`_layout` of ``system`` (no extra points), reused for a system of equal content."""
    key = _system_key(system)
    lay = _LAYOUTS.get(key)
    if lay is not None and lay.beam == system.beam:
        _LAYOUTS.move_to_end(key)
        return lay
    lay = _layout(system)
    _LAYOUTS[key] = lay
    while len(_LAYOUTS) > _LAYOUTS_MAX:
        _LAYOUTS.popitem(last=False)
    return lay


def _cache_put(lay: _Layout, key: tuple, value) -> None:
    """Store ``value`` in the layout cache, keeping at most ``_MAPS_PER_LAYOUT`` fast maps
    (and as many block maps and sparse maps)."""
    if key[0] in ("maps", "sparse", "blocks"):
        maps = [k for k in lay._cache if k[0] == key[0]]
        for k in maps[: max(0, len(maps) - _MAPS_PER_LAYOUT + 1)]:
            del lay._cache[k]
    lay._cache[key] = value


def _support_mats(lay: _Layout, t: float) -> tuple:
    if t == 1.0:
        return lay.K
    return tuple(k0 + t * (k - k0) for k, k0 in zip(lay.K, lay.K0))


def _sh_from_lambda2(beam: Beam, lam2) -> np.ndarray:
    return np.asarray(lam2) * beam.mu * beam.L**4 / beam.EI


def _lambda2_from_sh(beam: Beam, sh) -> np.ndarray:
    return np.asarray(sh) * beam.EI / (beam.mu * beam.L**4)
