"""Modal energies of the exact (dynamic stiffness) modes: beam bending, shear, axial, supports, kinetic.

The same quantities and keys as the FE's :func:`ematk.beam.energy.fe_energies`, from the exact shapes:

* section forces at a point ``x`` of a member ``(a, b)`` are the end forces of the sub-member between
  ``x`` and the farther node (length >= half the member: no cancellation of a short member's large
  stiffness), ``f = D_sub(lambda_r) [q_node; q_x]`` with ``q_x`` from the local condensation of
  :func:`~ematk.beam.dsm.nodal.interior_responses`; the member dynamic stiffness is exact, so
  ``[N, V, M]`` are the exact section forces of the mode;
* bending ``0.5 int |M|^2 / EI dx`` (the energy of ``psi'``; ``w''`` for Euler, Eq. 47), shear
  ``0.5 int |V|^2 / (kappa G A) dx`` (0 without shear deformation: ``V`` is then a reaction, not a
  strain), axial ``0.5 int |N|^2 / EA dx`` (Eq. 48), Gauss-Legendre on every member (members are
  shorter than their clamped-clamped half-wave at the band's top: the pole-free nodes);
* kinetic ``0.5 omega_r^2 int (mu (|U|^2 + |W|^2) + rho I |Psi|^2) dx``;
* supports ``0.5 q_s^H Re K_s(omega_r) q_s`` (stored) and ``0.5 q_s^H Im K_s(omega_r) q_s``
  (dissipated per radian), laws at the real ``omega_r`` as in the FE.

Shapes are the right modes normalised by :func:`ematk.beam.dsm.modes._finish` (``u^T (-dD/dsh) v = 1``,
the plain-transpose mass normalisation for constant supports, the FE's ``phi^T M phi = 1``), so the
absolute energies compare with the FE's for constant supports; the fractions compare always.
"""

from __future__ import annotations

import numpy as np

from ...errors import DataError
from .modes import DSMModes
from .newton import _omega_of_sh
from .nodal import interior_responses, member_blocks

_N_GAUSS = 10  # Gauss points per member


def dsm_energies(modes: DSMModes, n_gauss: int = _N_GAUSS) -> dict:
    """Modal energies of exact dsm modes (the keys of :func:`ematk.beam.energy.fe_energies`, and ``kinetic``).

    Parameters
    ----------
    modes : DSMModes
        Exact modes (any theory; constant, law or general supports).
    n_gauss : int
        Gauss-Legendre points per member.

    Returns
    -------
    dict of ndarray, shape (n_modes,) unless stated
        ``"bending"``, ``"shear"``, ``"axial"``, ``"kinetic"`` [J per unit modal coordinate squared];
        ``"support_storage"``, ``"support_loss"`` (n_modes, n_supports) [J]; ``"total"`` (beam plus
        stored support energy) [J]; ``"eta_energy"`` [-] (NaN for a zero total: rigid-body zeros).
    """
    if not isinstance(modes, DSMModes):
        raise DataError(f"modes must be DSMModes of the exact dsm model (ematk.beam.dsm.modes.dsm_modes), got "
                        f"{type(modes).__name__} (for the old Euler solver's BeamModes use strain_energies)")
    system = modes.system
    beam = system.beam
    th = system.theory
    model = modes._model
    L = beam.L
    N = model.n_dof
    Sq = model.scale_q
    EI, EA = beam.EI, beam.E * beam.A
    Fs = float(th.shear_flexibility(beam))
    rhoI = float(th.rotary_inertia_per_length(beam))
    xg, wg = np.polynomial.legendre.leggauss(int(n_gauss))
    t = 0.5 * (xg + 1.0)
    seg = np.repeat(np.arange(model.ell.size), t.size)
    tt = np.tile(t, model.ell.size)
    xh = model.xh[seg] + tt * model.ell[seg]  # scaled positions
    wq = np.tile(0.5 * wg, model.ell.size) * model.ell[seg] * L  # [m]
    left = tt >= 0.5  # sub-member from the left node (the farther one) to x
    l_sub = np.where(left, tt, 1.0 - tt) * model.ell[seg]
    n = modes.n_modes
    out = {k: np.zeros(n) for k in ("bending", "shear", "axial", "kinetic")}
    nsup = len(system.supports)
    stor = np.zeros((n, nsup))
    loss = np.zeros((n, nsup))
    omega_r = modes.omega
    for r in range(modes.n_rigid, n):
        sh = np.array([modes._sh[r]])
        om = _omega_of_sh(system, sh)
        v = modes._right[r, :N]
        q = interior_responses(model, om, v[None, :, None], xh * L)[0, :, :, 0]  # (n_pt, 3) scaled
        Me = member_blocks(model, sh, l_sub)[..., 0]  # (6, 6, n_pt)
        ja = 3 * seg
        qa = v[ja[:, None] + np.arange(3)]  # left node of the member
        qb = v[ja[:, None] + 3 + np.arange(3)]  # right node
        # left sub-member [a, x]: forces at its x end = rows 3:6 of D [q_a; q_x];
        # right sub-member [x, b]: forces at its x end = rows 0:3 of D [q_x; q_b]
        fl = np.einsum("ijp,pj->pi", Me[3:, :3], qa) + np.einsum("ijp,pj->pi", Me[3:, 3:], q)
        fr = np.einsum("ijp,pj->pi", Me[:3, :3], q) + np.einsum("ijp,pj->pi", Me[:3, 3:], qb)
        f = np.where(left[:, None], fl, fr) * (EI / (L * Sq))[None, :]  # physical [N, V, M]
        qp = q * Sq[None, :]  # physical [u, w, psi]
        out["axial"][r] = 0.5 * np.sum(wq * np.abs(f[:, 0]) ** 2) / EA
        out["shear"][r] = 0.5 * Fs * np.sum(wq * np.abs(f[:, 1]) ** 2)
        out["bending"][r] = 0.5 * np.sum(wq * np.abs(f[:, 2]) ** 2) / EI
        kin = beam.mu * (np.abs(qp[:, 0]) ** 2 + np.abs(qp[:, 1]) ** 2) + rhoI * np.abs(qp[:, 2]) ** 2
        out["kinetic"][r] = 0.5 * omega_r[r] ** 2 * np.sum(wq * kin)
        for k, s in enumerate(system.supports):
            j = model.node(s.x)
            qs = v[3 * j : 3 * j + 3] * Sq
            Ks = (np.asarray(s.matrix(np.array([omega_r[r]])), complex)[0] if callable(getattr(s, "matrix", None))
                  else np.asarray(s.K, complex))
            stor[r, k] = 0.5 * float(np.real(qs.conj() @ Ks.real @ qs))
            loss[r, k] = 0.5 * float(np.real(qs.conj() @ Ks.imag @ qs))
    total = out["bending"] + out["shear"] + out["axial"] + stor.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta_e = np.where(total > 0, loss.sum(axis=1) / np.where(total > 0, total, 1.0), np.nan)
    return {**out, "support_storage": stor, "support_loss": loss, "total": total, "eta_energy": eta_e}
