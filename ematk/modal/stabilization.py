"""Stabilisation-diagram data and deterministic automatic pole selection.

Estimator-agnostic: :func:`build_diagram` takes the poles of any estimator
over model orders (omega-plane poles ``omega_p`` with ``Im > 0`` for
``e^{+i omega t}``, plus participation vectors), flags each pole as stable in
frequency, damping and vector against the previous order, and returns a
:class:`StabilizationDiagram`; :func:`select_poles` clusters the stable
poles (complete-linkage hierarchical clustering, no GUI, deterministic) and
returns the medoid of each physical cluster.  :func:`ematk.modal.lscf.stabilization`
computes the PolyMAX poles and calls :func:`build_diagram`.

Pole conversions follow :mod:`ematk.modal.poles`: ``lambda^2 = omega_p^2 =
omega_r^2 (1 + i eta)``, ``f_hz = omega_r / 2 pi``, ``zeta = Im omega_p / |omega_p|``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.spatial.distance import squareform

from ..errors import DataError
from .poles import f_eta_from_lambda2, fn_zeta_from_omega_pole, lambda2_from_omega_pole

__all__ = [
    "StabilizationDiagram",
    "PoleSelection",
    "build_diagram",
    "select_poles",
    "pole_parameters",
]


# --------------------------------------------------------------------------
# pole conversions (e^{+i omega t}; omega-plane pole omega_p, Im > 0 physical)
# --------------------------------------------------------------------------
def pole_parameters(omega_p: np.ndarray) -> dict[str, np.ndarray]:
    """Modal parameters of omega-plane poles.

    Parameters
    ----------
    omega_p : array_like of complex
        Poles in the omega-plane [rad/s], ``omega_p = w_n (sqrt(1 - zeta^2) + i zeta)``
        (``e^{+i omega t}``; physical poles have ``Im > 0``).

    Returns
    -------
    dict
        ``lambda2`` = ``omega_p^2`` [rad^2/s^2], ``f_hz`` = ``sqrt(Re lambda2) / 2 pi``
        [Hz], ``eta`` = ``Im lambda2 / Re lambda2`` [-] (both NaN where
        ``Re lambda2 <= 0``), ``zeta`` = ``Im omega_p / |omega_p|`` [-] and
        ``f_n_hz`` = ``|omega_p| / 2 pi`` [Hz] (via :mod:`ematk.modal.poles`).
    """
    wp = np.asarray(omega_p, dtype=complex)
    lam2 = lambda2_from_omega_pole(wp)
    f_hz, eta = f_eta_from_lambda2(lam2)
    f_n_hz, zeta = fn_zeta_from_omega_pole(wp)
    return {"lambda2": lam2, "f_hz": f_hz, "eta": eta, "zeta": zeta, "f_n_hz": f_n_hz}


# --------------------------------------------------------------------------
# stabilisation diagram
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class StabilizationDiagram:
    """Poles of a PolyMAX fit over model orders, with stability flags.

    All per-pole arrays have the same length ``n_poles`` (poles of all orders
    concatenated, sorted by order then frequency).

    Attributes
    ----------
    order : ndarray of int
        Model order ``p`` [-] of each pole.
    omega_p : ndarray of complex
        Omega-plane pole [rad/s] (``e^{+i omega t}``, ``Im > 0``).
    f_hz : ndarray
        ``omega_r / 2 pi`` [Hz] with ``lambda^2 = omega_p^2 = omega_r^2 (1 + i eta)``.
    eta : ndarray
        Loss factor [-].
    zeta : ndarray
        Viscous damping ratio ``Im omega_p / |omega_p|`` [-].
    participation : ndarray, shape (n_poles, n_in)
        Unit-norm participation vectors [-].
    stable_f, stable_damping, stable_vector : ndarray of bool
        The pole has a partner at the previous evaluated order within
        ``tol_f`` (relative frequency), ``tol_damping`` (relative zeta) and
        ``tol_mac`` (1 - MAC of participation vectors).
    orders : ndarray of int
        The orders evaluated [-].
    band : tuple of float
        Fitted band (f_min, f_max) [Hz].
    dt : float
        Sampling time of the z-basis [s].
    kind : str
        FRF kind that was fitted.
    tol_f, tol_damping, tol_mac : float
        Stability tolerances used [-].
    selection : PoleSelection or None
        The automatic pole selection made on this diagram
        (:func:`ematk.modal.polymax` sets it; None otherwise).
    """

    order: np.ndarray
    omega_p: np.ndarray
    f_hz: np.ndarray
    eta: np.ndarray
    zeta: np.ndarray
    participation: np.ndarray
    stable_f: np.ndarray
    stable_damping: np.ndarray
    stable_vector: np.ndarray
    orders: np.ndarray
    band: tuple[float, float]
    dt: float
    kind: str
    tol_f: float = 0.01
    tol_damping: float = 0.1
    tol_mac: float = 0.02
    selection: PoleSelection | None = None

    @property
    def stable(self) -> np.ndarray:
        """Poles stable in frequency, damping and vector (bool, n_poles)."""
        return self.stable_f & self.stable_damping & self.stable_vector

    @property
    def lambda2(self) -> np.ndarray:
        """``lambda^2 = omega_p^2`` [rad^2/s^2]."""
        return self.omega_p**2

    def at_order(self, p: int) -> np.ndarray:
        """Indices of the poles of order ``p``."""
        return np.flatnonzero(self.order == p)

    def to_dataframe(self):
        """One row per pole: order, f_hz, eta, zeta, stable flags."""
        import pandas as pd

        return pd.DataFrame(
            {
                "order": self.order,
                "f_hz": self.f_hz,
                "eta": self.eta,
                "zeta": self.zeta,
                "stable_f": self.stable_f,
                "stable_damping": self.stable_damping,
                "stable_vector": self.stable_vector,
                "stable": self.stable,
            }
        )

    def to_dict(self) -> dict:
        """Plain dict of arrays / numbers / strings (HDF5 store)."""
        return {
            "order": np.array(self.order),
            "omega_p": np.array(self.omega_p),
            "f_hz": np.array(self.f_hz),
            "eta": np.array(self.eta),
            "zeta": np.array(self.zeta),
            "participation": np.array(self.participation),
            "stable_f": np.array(self.stable_f),
            "stable_damping": np.array(self.stable_damping),
            "stable_vector": np.array(self.stable_vector),
            "orders": np.array(self.orders),
            "band": np.array(self.band, dtype=float),
            "dt": float(self.dt),
            "kind": str(self.kind),
            "tol_f": float(self.tol_f),
            "tol_damping": float(self.tol_damping),
            "tol_mac": float(self.tol_mac),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "StabilizationDiagram":
        """Inverse of :meth:`to_dict` (without the cached fit)."""
        band = tuple(float(x) for x in np.asarray(d["band"]).ravel())
        return cls(
            order=np.asarray(d["order"], int),
            omega_p=np.asarray(d["omega_p"], complex),
            f_hz=np.asarray(d["f_hz"], float),
            eta=np.asarray(d["eta"], float),
            zeta=np.asarray(d["zeta"], float),
            participation=np.asarray(d["participation"], complex),
            stable_f=np.asarray(d["stable_f"], bool),
            stable_damping=np.asarray(d["stable_damping"], bool),
            stable_vector=np.asarray(d["stable_vector"], bool),
            orders=np.asarray(d["orders"], int),
            band=(band[0], band[1]),
            dt=float(d["dt"]),
            kind=str(d["kind"]),
            tol_f=float(d.get("tol_f", 0.01)),
            tol_damping=float(d.get("tol_damping", 0.1)),
            tol_mac=float(d.get("tol_mac", 0.02)),
        )


def build_diagram(
    per_order: Sequence[tuple[int, np.ndarray, np.ndarray]],
    band: tuple[float, float],
    dt: float,
    kind: str,
    n_i: int,
    *,
    tol_f: float = 0.01,
    tol_damping: float = 0.1,
    tol_mac: float = 0.02,
) -> StabilizationDiagram:
    """Stability flags of poles over model orders.

    Each pole of an order is compared with the pole of the previous listed
    order nearest in frequency: stable in frequency if within ``tol_f``
    (relative), in damping if also ``|zeta - zeta_prev| <= tol_damping *
    zeta_prev``, in vector if also ``1 - MAC(w, w_prev) <= tol_mac`` for the
    participation vectors ``w``.  Poles of the first order are unstable.

    Parameters
    ----------
    per_order : sequence of (int, ndarray, ndarray)
        ``(order, omega_p, participation)`` per model order, increasing;
        ``omega_p`` complex [rad/s], ``participation`` (n_poles, n_i) unit
        vectors [-].
    band : (float, float)
        Fitted band [Hz].
    dt : float
        Sampling time of the estimator's z-basis [s] (0 if none).
    kind : str
        FRF kind that was fitted.
    n_i : int
        Length of the participation vectors [-].
    tol_f, tol_damping, tol_mac : float
        Stability tolerances [-].

    Returns
    -------
    StabilizationDiagram
    """
    rec = list(per_order)
    if not rec:
        raise DataError("build_diagram needs the poles of at least one model order")
    orders = np.array([int(p) for p, _, _ in rec], int)
    order_l, wp_l, w_l, sf_l, sd_l, sv_l = [], [], [], [], [], []
    prev = None
    for p, wp, w in rec:
        par = pole_parameters(wp)
        n = wp.size
        sf = np.zeros(n, bool)
        sd = np.zeros(n, bool)
        sv = np.zeros(n, bool)
        if prev is not None and prev[0].size and n:
            pf, pz, pw = prev
            df = np.abs(par["f_hz"][:, None] - pf[None, :]) / par["f_hz"][:, None]
            j = np.argmin(df, axis=1)
            sf = df[np.arange(n), j] < tol_f
            sd = sf & (np.abs(par["zeta"] - pz[j]) <= tol_damping * np.abs(pz[j]))
            mac = np.abs(np.sum(w * pw[j].conj(), axis=1)) ** 2
            sv = sf & (1.0 - mac <= tol_mac)
        prev = (par["f_hz"], par["zeta"], w)
        order_l.append(np.full(n, p))
        wp_l.append(wp)
        w_l.append(w)
        sf_l.append(sf)
        sd_l.append(sd)
        sv_l.append(sv)

    wp_all = np.concatenate(wp_l) if wp_l else np.zeros(0, complex)
    par = pole_parameters(wp_all)
    return StabilizationDiagram(
        order=np.concatenate(order_l).astype(int),
        omega_p=wp_all,
        f_hz=par["f_hz"],
        eta=par["eta"],
        zeta=par["zeta"],
        participation=np.concatenate(w_l) if w_l else np.zeros((0, n_i), complex),
        stable_f=np.concatenate(sf_l),
        stable_damping=np.concatenate(sd_l),
        stable_vector=np.concatenate(sv_l),
        orders=orders,
        band=(float(band[0]), float(band[1])),
        dt=dt,
        kind=kind,
        tol_f=tol_f,
        tol_damping=tol_damping,
        tol_mac=tol_mac,
    )


# --------------------------------------------------------------------------
# automatic pole selection
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class PoleSelection:
    """Physical poles picked from a stabilisation diagram.

    Attributes
    ----------
    index : ndarray of int
        Index into the diagram's pole arrays of each selected pole (cluster
        medoid), sorted by frequency.
    cluster_size : ndarray of int
        Number of stable poles in each selected cluster [-].
    members : list of ndarray
        Diagram indices of every pole in each selected cluster.
    """

    index: np.ndarray
    cluster_size: np.ndarray
    members: list


def select_poles(
    diagram: StabilizationDiagram,
    n_modes: int | None = None,
    *,
    cluster_tol_f: float = 0.003,
    cluster_tol_damping: float = 0.25,
    cluster_tol_bandwidth: float = 0.25,
    min_fraction: float = 0.3,
    min_size: int = 3,
    require_damping: bool = True,
) -> PoleSelection:
    """Deterministic automatic selection of physical poles.

    Stable poles (frequency, damping and vector) of all orders are grouped by
    complete-linkage hierarchical clustering on the distance
    ``max(|f_i - f_j| / (w_ij f_ij), |zeta_i - zeta_j| /
    (cluster_tol_damping * max(zeta_i, zeta_j)))`` cut at 1, with the
    relative frequency width ``w_ij = max(cluster_tol_f, cluster_tol_bandwidth
    * 2 max(zeta_i, zeta_j))`` (a fraction of the half-power bandwidth, since
    the frequency scatter of a pole grows with its damping), so the members of
    a cluster are pairwise within ``w`` in frequency and
    ``cluster_tol_damping`` (relative) in damping.  A cluster is physical when
    it holds at least ``max(min_size, min_fraction * n_orders)`` poles; its
    representative is the medoid (member with the smallest summed distance to
    the others; ties -> lowest index).

    Parameters
    ----------
    diagram : StabilizationDiagram
        Output of :func:`stabilization`.
    n_modes : int, optional
        Keep at most this many clusters (the largest ones).
    cluster_tol_f : float
        Relative frequency width of a cluster [-].
    cluster_tol_damping : float
        Relative zeta width of a cluster [-].
    cluster_tol_bandwidth : float
        Frequency width of a cluster as a fraction of the half-power
        bandwidth ``2 zeta f`` [-] (when larger than ``cluster_tol_f``).
    min_fraction : float
        Minimum cluster size as a fraction of the number of orders [-].
    min_size : int
        Minimum cluster size [-].
    require_damping : bool
        Cluster only poles that are also stable in damping (else stable in
        frequency and vector suffices).

    Returns
    -------
    PoleSelection
    """
    flags = diagram.stable if require_damping else diagram.stable_f & diagram.stable_vector
    idx = np.flatnonzero(flags)
    empty = PoleSelection(np.zeros(0, int), np.zeros(0, int), [])
    if idx.size == 0:
        return empty
    f = diagram.f_hz[idx]
    z = diagram.zeta[idx]
    if idx.size == 1:
        labels = np.ones(1, int)
        D = np.zeros((1, 1))
    else:
        fm = 0.5 * (f[:, None] + f[None, :])
        zm = np.maximum(np.maximum(z[:, None], z[None, :]), 1e-12)
        dz = np.abs(z[:, None] - z[None, :]) / (cluster_tol_damping * zm)
        width = np.maximum(cluster_tol_f, cluster_tol_bandwidth * 2.0 * zm)
        D = np.maximum(np.abs(f[:, None] - f[None, :]) / (width * fm), dz)
        np.fill_diagonal(D, 0.0)
        labels = fcluster(
            linkage(squareform(D, checks=False), method="complete"), t=1.0, criterion="distance"
        )
    threshold = max(min_size, int(np.ceil(min_fraction * diagram.orders.size)))
    clusters = []
    for lab in np.unique(labels):
        m = np.flatnonzero(labels == lab)
        if m.size < threshold:
            continue
        med = m[np.argmin(D[np.ix_(m, m)].sum(axis=1))]
        clusters.append((m.size, float(f[med]), med, m))
    if n_modes is not None:
        clusters.sort(key=lambda c: (-c[0], c[1]))
        clusters = clusters[: int(n_modes)]
    clusters.sort(key=lambda c: c[1])
    return PoleSelection(
        index=np.array([idx[c[2]] for c in clusters], int),
        cluster_size=np.array([c[0] for c in clusters], int),
        members=[idx[c[3]] for c in clusters],
    )
