"""Derived modal quantities of the exact model (paper Sections 3.2, 7 and 8).

* modal strain energies ``Pi_b`` (Eq. 47) and ``Pi_l`` (Eq. 48) and their
  ratios (Table 4);
* normalised modal loss factor ``eta_r / gamma`` (Fig. 9);
* non-proportionality index ``delta_r`` (Eqs. 49-51, Fig. 10) with an explicit
  phase convention;
* modal energies of the FE modes (:func:`fe_energies`) and of the exact dsm modes
  (:func:`dsm_energies`): bending, shear, axial, supports; their shares (:func:`energy_fractions`);
* the self-adjointness check of Section 3.2 and the bilinear orthogonality
  matrices ``int Psi_m^T M Psi_n dx`` and ``int Psi_m^T K Psi_n dx``.

All functions are pure: they take a :class:`~ematk.beam.exact.BeamModes` (or
a :class:`~ematk.beam.system.BeamSystem`) and return arrays or dicts.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError
from .exact import BeamModes, _gauss
from .system import BeamSystem

__all__ = [
    "strain_energies",
    "strain_energy_ratios",
    "normalized_loss_factor",
    "nonproportionality",
    "self_adjointness",
    "orthogonality",
    "fe_energies",
    "dsm_energies",
    "energy_fractions",
]


def _quadrature(modes: BeamModes) -> tuple[np.ndarray, np.ndarray]:
    xq, wq = _gauss(modes._lay, modes._sh)
    L = modes.system.beam.L
    return xq * L, wq * L


def strain_energies(modes: BeamModes, square: str = "abs") -> tuple[np.ndarray, np.ndarray]:
    """Modal strain energies of bending and of axial deformation (Eqs. 47-48).

    Parameters
    ----------
    modes : BeamModes
        Exact modes (Eq. 23 normalisation).
    square : {"abs", "plain"}
        ``"abs"``: ``|W''|^2`` and ``|U'|^2`` (real, the peak energy of the
        complex mode); ``"plain"``: ``W''^2`` and ``U'^2`` literally as printed
        (complex for complex modes).  Identical for real modes.

    Returns
    -------
    Pi_b, Pi_l : ndarray, shape (n_modes,)
        ``0.5 EI int (W_r'')^2 dx`` and ``0.5 EA int (U_r')^2 dx`` [J per unit
        modal coordinate squared].  Strain energy of the beam only; the
        supports' energy is not included (as in the paper).
    """
    if square not in ("abs", "plain"):
        raise DataError(f"square must be 'abs' or 'plain', got {square!r}")
    beam = modes.system.beam
    x, w = _quadrature(modes)
    d = modes.derivatives(x)
    if square == "abs":
        b2 = np.abs(d["d2W"]) ** 2
        u2 = np.abs(d["dU"]) ** 2
    else:
        b2 = d["d2W"] ** 2
        u2 = d["dU"] ** 2
    Pi_b = 0.5 * beam.EI * (b2 @ w)
    Pi_l = 0.5 * beam.EA * (u2 @ w)
    return Pi_b, Pi_l


def strain_energy_ratios(modes: BeamModes, square: str = "abs") -> tuple[np.ndarray, np.ndarray]:
    """``Pi_b / (Pi_b + Pi_l)`` and ``Pi_l / (Pi_b + Pi_l)`` per mode (Table 4).

    Parameters
    ----------
    modes : BeamModes
        Exact modes.
    square : {"abs", "plain"}
        See :func:`strain_energies`.

    Returns
    -------
    ratio_b, ratio_l : ndarray, shape (n_modes,)
        Fractions [-]; NaN for modes without beam strain energy (rigid-body zeros).
    """
    Pi_b, Pi_l = strain_energies(modes, square)
    tot = Pi_b + Pi_l
    scale = np.max(np.abs(tot)) if tot.size else 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        rb = np.where(np.abs(tot) > 1e-12 * scale, Pi_b / tot, np.nan)
        rl = np.where(np.abs(tot) > 1e-12 * scale, Pi_l / tot, np.nan)
    if square == "abs":
        rb, rl = rb.real, rl.real
    return rb, rl


def normalized_loss_factor(modes: BeamModes, gamma: float) -> np.ndarray:
    """``eta_r / gamma`` [-] (Fig. 9); ``gamma`` is the support loss factor [-]."""
    gamma = float(gamma)
    if gamma == 0:
        raise DataError("gamma must be non-zero to normalise the modal loss factor")
    return modes.eta / gamma


def nonproportionality(modes: BeamModes, phase: str = "eq23", x=None) -> np.ndarray:
    """Non-proportionality index ``delta_r`` of Eqs. 49-51.

    ``(Im/Re)_r = max|Im [U_r; W_r]| / max|Re [U_r; W_r]|`` over the sample
    points, ``delta_r = (Im/Re)_r`` if below 1 else its inverse.

    Parameters
    ----------
    modes : BeamModes
        Exact modes.
    phase : {"eq23", "w0_real", "max_real"}
        How the phase of each complex eigenfunction is fixed before taking
        real and imaginary parts (the paper does not say):
        ``"eq23"`` as normalised by Eq. 23 (plain transpose; the phase is then
        fixed up to a sign), ``"w0_real"`` rotated so that ``W_r(0)`` is real
        (NOTES.md: reaches the printed 0.18-0.45 range), ``"max_real"`` rotated
        so that the largest-modulus sample is real.
    x : array_like, optional
        Sample positions [m]; default every 5 mm (as Fig. 11), ends included.

    Returns
    -------
    ndarray, shape (n_modes,)
        ``delta_r`` in [0, 1] [-] (0 for real modes).
    """
    L = modes.system.beam.L
    if x is None:
        x = np.linspace(0.0, L, max(2, int(round(L / 0.005)) + 1))
    U, W, _ = modes.shapes(x)
    V = np.concatenate([U, W], axis=1)
    if phase == "eq23":
        rot = np.ones(V.shape[0], complex)
    elif phase == "w0_real":
        w0 = modes.shapes(np.array([0.0]))[1][:, 0]
        bad = np.abs(w0) <= 1e-9 * np.abs(W).max(axis=1)
        ref = np.where(bad, W[np.arange(W.shape[0]), np.argmax(np.abs(W), axis=1)], w0)
        rot = np.exp(-1j * np.angle(ref))
    elif phase == "max_real":
        ref = V[np.arange(V.shape[0]), np.argmax(np.abs(V), axis=1)]
        rot = np.exp(-1j * np.angle(ref))
    else:
        raise DataError(f"phase must be 'eq23', 'w0_real' or 'max_real', got {phase!r}")
    V = V * rot[:, None]
    im = np.abs(V.imag).max(axis=1)
    re = np.abs(V.real).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = im / re
        return np.where(ratio > 1, 1.0 / ratio, ratio)


def self_adjointness(system: BeamSystem) -> dict:
    """Section 3.2: the system is self-adjoint iff every support matrix is symmetric.

    Parameters
    ----------
    system : BeamSystem
        Beam and supports.

    Returns
    -------
    dict
        ``{"self_adjoint": bool, "supports": [{"x": m, "name": str,
        "asymmetry": ||K - K^T|| / ||K||}, ...]}``.
    """
    rep = []
    for s in system.supports:
        nrm = float(np.linalg.norm(s.K))
        asym = float(np.linalg.norm(s.K - s.K.T)) / nrm if nrm > 0 else 0.0
        rep.append({"x": s.x, "name": s.name, "asymmetry": asym, "symmetric": s.is_symmetric})
    return {"self_adjoint": system.is_self_adjoint, "supports": rep}


def orthogonality(modes: BeamModes) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear (plain transpose) mass and stiffness products of the eigenfunctions.

    ``Mmn = int mu (W_m W_n + U_m U_n) dx`` (Eq. 23) and ``Kmn`` = beam strain
    energy form plus the support terms ``q_m(x_s)^T K_s q_n(x_s)`` (Eqs. 20-22).
    For a self-adjoint system ``M = I`` and ``K = diag(lambda^2)``; for a
    non-symmetric support matrix the off-diagonal terms do not vanish.

    Returns
    -------
    M : ndarray, complex, (n_modes, n_modes) [-]
    K : ndarray, complex, (n_modes, n_modes) [rad^2/s^2]
    """
    beam = modes.system.beam
    x, w = _quadrature(modes)
    d = modes.derivatives(x)
    M = beam.mu * ((d["W"] * w) @ d["W"].T + (d["U"] * w) @ d["U"].T)
    K = beam.EI * ((d["d2W"] * w) @ d["d2W"].T) + beam.EA * ((d["dU"] * w) @ d["dU"].T)
    for s in modes.system.supports:
        U, W, S = modes.shapes(np.array([s.x]))
        q = np.stack([U[:, 0], W[:, 0], S[:, 0]], axis=1)  # (n, 3)
        K = K + q @ s.K @ q.T
    return M, K


def fe_energies(model, modes) -> dict:
    """Modal energies of FE modes, any beam theory and support laws (energy method for ``eta_r``).

    Per element the beam part is split from the element's end forces ``f = K_e q_e`` on
    ``[w1, psi1, w2, psi2]`` (the Euler and the interdependent-interpolation Timoshenko elements are
    statically exact, so the bending moment is linear and the shear force constant along the element):

    * bending ``0.5 int |M|^2 / EI dx = l (|M_1|^2 + Re(M_1 conj M_2) + |M_2|^2) / (6 EI)``,
      ``M_1 = -f_psi1``, ``M_2 = f_psi2`` (the energy of ``psi'``, ``= w''`` for Euler, Eq. 47);
    * shear ``0.5 kappa G A int |w' - psi|^2 dx = 0.5 l |V|^2 / (kappa G A)``, ``V = -f_w1`` (0 without
      shear);
    * axial ``0.5 phi^H K_axial phi`` (Eq. 48).

    Supports: ``U_s = 0.5 q_s^H Re K_s(omega_r) q_s`` (stored) and ``0.5 q_s^H Im K_s(omega_r) q_s``
    (dissipated per radian), ``K_s`` the constant matrix or the law matrix at the real ``omega_r``,
    ``q_s = [u, w, rotation]`` at the support node (``psi`` for Timoshenko).  The modal strain energy
    estimate of the loss factor (the beam undamped) is
    ``eta_energy = sum_s Im U_s / (U_b + U_shear + U_axial + sum_s Re U_s)``: first order in the
    damping, equal to ``Im lambda^2 / Re lambda^2`` of the complex mode to ``O(eta^2)``.

    Parameters
    ----------
    model : FEModel
        The model the modes were solved on.
    modes : FEModes
        Its modes (``phi`` on all DOFs, ``phi^T M phi = 1``).

    Returns
    -------
    dict of ndarray, shape (n_modes,) unless stated
        ``"bending"``, ``"shear"``, ``"axial"`` [J per unit modal coordinate squared];
        ``"support_storage"``, ``"support_loss"`` (n_modes, n_supports) [J]; ``"total"`` (beam plus
        stored support energy) [J]; ``"eta_energy"`` [-] (NaN for a zero total).
    """
    from .timoshenko_fe import timoshenko_beam_element

    system = model.system
    beam = system.beam
    theory = model.theory
    phi = np.asarray(modes.phi)
    n = phi.shape[1]
    x = model.x_nodes
    le = np.diff(x)
    if theory is None or theory.is_euler:
        G, kappa, shear, rotary = beam.E / 2.6, 1.0, False, False  # G unused without shear
    else:
        G, kappa, shear, rotary = theory.G(beam.E), theory.kappa, bool(theory.shear), bool(theory.rotary_inertia)
    bending = np.zeros(n)
    shear_e = np.zeros(n)
    lengths, inverse = np.unique(np.round(le, 15), return_inverse=True)
    idx = 3 * np.arange(le.size)[:, None] + np.array([1, 2, 4, 5])[None, :]  # [w1, psi1, w2, psi2]
    q = phi[idx]  # (n_el, 4, n)
    for j, l_ in enumerate(lengths):
        sel = inverse == j
        kb, _ = timoshenko_beam_element(beam.E, G, beam.rho, beam.A, beam.I, kappa, float(l_), shear, rotary)
        f = np.einsum("ab,ebn->ean", kb, q[sel])
        M1, M2, V = -f[:, 1], f[:, 3], -f[:, 0]
        bending += np.sum(l_ * (np.abs(M1) ** 2 + np.real(M1 * M2.conj()) + np.abs(M2) ** 2) / (6 * beam.EI), axis=0)
        if shear:
            shear_e += np.sum(0.5 * l_ * np.abs(V) ** 2 / (kappa * G * beam.A), axis=0)
    Ka = model.K_axial
    axial = 0.5 * np.real(np.sum(phi.conj() * (Ka @ phi), axis=0))
    omega = np.asarray(modes.omega, float)
    stor = np.zeros((n, len(system.supports)))
    loss = np.zeros_like(stor)
    for k, s in enumerate(system.supports):
        d = 3 * model.node_index(s.x) + np.arange(3)
        qs = phi[d]  # (3, n)
        Ks = s.matrix(omega) if callable(getattr(s, "matrix", None)) else np.broadcast_to(s.K, (n, 3, 3))
        stor[:, k] = 0.5 * np.real(np.einsum("an,nab,bn->n", qs.conj(), np.real(Ks), qs))
        loss[:, k] = 0.5 * np.real(np.einsum("an,nab,bn->n", qs.conj(), np.imag(Ks), qs))
    total = bending + shear_e + axial + stor.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta_e = np.where(total > 0, loss.sum(axis=1) / np.where(total > 0, total, 1.0), np.nan)
    return {"bending": bending, "shear": shear_e, "axial": axial, "support_storage": stor,
            "support_loss": loss, "total": total, "eta_energy": eta_e}


def dsm_energies(modes, n_gauss: int = 10) -> dict:
    """Modal energies of the exact dsm modes (:func:`ematk.beam.dsm.energy.dsm_energies`): the keys of
    :func:`fe_energies` and ``"kinetic"``, from the exact shapes and section forces."""
    from .dsm.energy import dsm_energies as _dsm

    return _dsm(modes, n_gauss)


def energy_fractions(energies: dict) -> dict:
    """Shares of the modal strain energy, from :func:`fe_energies` or :func:`dsm_energies`.

    Parameters
    ----------
    energies : dict
        ``"bending"``, ``"shear"``, ``"axial"``, ``"support_storage"`` (n_modes, n_supports) [J].

    Returns
    -------
    dict of ndarray, shape (n_modes,) unless stated
        ``"bending"``, ``"shear"``, ``"axial"`` (beam), ``"supports"`` (all supports) and
        ``"per_support"`` (n_modes, n_supports): fractions of ``total`` [-], NaN where the total is 0.
    """
    tot = np.asarray(energies["total"], float)
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = np.where(tot > 0, 1.0 / np.where(tot > 0, tot, 1.0), np.nan)
    stor = np.asarray(energies["support_storage"], float)
    return {"bending": energies["bending"] * inv, "shear": energies["shear"] * inv,
            "axial": energies["axial"] * inv, "supports": stor.sum(axis=1) * inv,
            "per_support": stor * inv[:, None]}
