"""An independent continuous-beam solver for the virtual test (not the identification's model).

The virtual test (:mod:`ematk.simulate`, :mod:`ematk.virtual_test`) must not be
the model that :mod:`ematk.update` fits, so it does not call ematk's exact
solver (:mod:`ematk.beam.exact`, Euler only) nor the FE model
(:mod:`ematk.beam.fe`, a discretisation).  This module solves the *continuous*
Timoshenko (or Euler) beam with point supports and point masses exactly, at
any complex angular frequency, by a global collocation of closed-form segment
solutions -- no mesh, no modal truncation, no discretisation error.  Those
other two models are its references (tests/test_virtual_test.py): the Euler
limit against :func:`ematk.beam.exact_frf_array` to rounding, the Timoshenko
beam against the FE model converging as ``h^2`` in the number of elements.

Equations (time dependence ``e^{+i omega t}``, free vibration between nodes)::

    E A u'' + rho A omega^2 u = 0
    kappa G A (w'' - psi') + rho A omega^2 w = 0
    E I psi'' + kappa G A (w' - psi) + rho I omega^2 psi = 0

with the section forces ``N = E A u'``, ``V = kappa G A (w' - psi)`` and
``M = E I psi'`` (from the third equation ``V = -M' - rho I omega^2 psi``,
which also holds in the Euler limit ``kappa G A -> inf``).  On a segment
``[x_a, x_b]`` of length ``l`` and local ``xi = x - x_a``:

* axial: ``u = sum_j a_j phi_j(xi)``, exponents ``e = +-i omega sqrt(rho / E)``;
* bending: ``w = sum_j b_j phi_j(xi)``, ``psi = sum_j b_j Psi_j phi_j(xi)``,
  exponents ``e = +-beta_1, +-beta_2`` with ``beta^2`` the roots of
  ``E I beta^4 + omega^2 (rho I + rho A E I F) beta^2 + rho A omega^2 (rho I F omega^2 - 1) = 0``
  (``F = 1 / (kappa G A)``, 0 without shear; ``rho I`` 0 without rotary
  inertia) and ``Psi = e + rho A omega^2 F / e``;
* ``phi(xi) = exp(e xi)`` for ``Re e <= 0`` and ``exp(e (xi - l))`` otherwise,
  so every basis function is bounded by 1 on its segment (the growing and
  decaying evanescent waves of long segments at high frequency do not overflow
  or cancel).

Nodes (beam ends, supports, masses, force and response points) join the
segments: ``u, w, psi`` continuous, and per node the equilibrium
``S(x+) - S(x-) + P - (K_s(omega) - omega^2 M_n) q = 0`` of the section
forces ``S = [N, V, M]`` with the external load ``P`` on ``q = [u, w, psi]``,
the support stiffness ``K_s`` (a 3x3 matrix on ``q``; support force
``-K_s q``) and the point mass ``M_n``; free ends have no neighbour
segment.  The ``6 n_segments`` equations are row- and column-equilibrated and
solved for all frequency lines at once (chunks of lines bound the memory).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import DataError, ModelError

__all__ = ["PointSupport", "PointMass", "ContinuousBeam", "inclined_support_matrix", "continuous_receptance"]

_DIRS = {"u": 0, "w": 1, "psi": 2, "slope": 2}


@dataclass(frozen=True)
class PointSupport:
    """A point support of the continuous beam.

    Parameters
    ----------
    x : float
        Position [m].
    matrix : callable
        ``matrix(omega) -> (n_w, 3, 3)`` complex stiffness on ``[u, w, psi]``
        [N/m, N, N m] at the complex angular frequencies ``omega`` (n_w,)
        [rad/s]; the support force on the beam is ``-matrix(omega) q``.
    """

    x: float
    matrix: Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class PointMass:
    """A rigid point mass (e.g. an accelerometer) of the continuous beam.

    Parameters
    ----------
    x : float
        Position [m].
    m_u, m_w : float
        Mass acting in the axial and in the transverse direction [kg] (an
        accelerometer modelled in its measurement direction only has one of
        them zero).
    """

    x: float
    m_u: float = 0.0
    m_w: float = 0.0


def inclined_support_matrix(law: Any, theta_deg: float, R: float) -> Callable[[np.ndarray], np.ndarray]:
    """3x3 stiffness of an inclined elastomer mount on ``[u, w, psi]``, written out independently.

    ``k_l = R k_t(omega)`` along ``e_l = [cos theta, sin theta]`` and ``k_t(omega)``
    along ``e_t = [-sin theta, cos theta]`` in the ``(u, w)`` plane; no
    rotational stiffness.

    Parameters
    ----------
    law : object with ``k(omega)``
        Transverse law ``k_t*(omega)`` [N/m] (e.g. a
        :class:`ematk.beam.laws.SupportLaw`), evaluated at complex ``omega``.
    theta_deg : float
        Inclination of ``e_l`` from the beam axis [deg].
    R : float
        Constant ratio ``k_l / k_t`` [-].

    Returns
    -------
    callable
        ``omega (n_w,) -> (n_w, 3, 3)``.
    """
    th = np.deg2rad(float(theta_deg))
    el = np.array([np.cos(th), np.sin(th), 0.0])
    et = np.array([-np.sin(th), np.cos(th), 0.0])
    shape = float(R) * np.outer(el, el) + np.outer(et, et)

    def matrix(omega: np.ndarray) -> np.ndarray:
        kt = np.asarray(law.k(np.asarray(omega, complex)), complex).reshape(-1)
        return kt[:, None, None] * shape[None, :, :]

    return matrix


def _node_positions(L: float, xs: Sequence[float]) -> np.ndarray:
    """Sorted distinct node positions (ends included; points closer than 1e-9 L merged) [m]."""
    pts = np.sort(np.concatenate([[0.0, L], np.asarray(xs, float)]))
    if pts[0] < -1e-12 * L or pts[-1] > L * (1 + 1e-12):
        raise DataError(f"every point must lie on the beam, 0 <= x <= {L} m")
    keep = np.concatenate([[True], np.diff(pts) > 1e-9 * L])
    return np.clip(pts[keep], 0.0, L)


def _node_of(nodes: np.ndarray, x: float) -> int:
    return int(np.argmin(np.abs(nodes - float(x))))


def _bending_exponents(omega: np.ndarray, EI: float, mu: float, F: float, J: float) -> np.ndarray:
    """``+-beta_1, +-beta_2`` (n_w, 4) of the Timoshenko (Euler for F = J = 0) segment equation."""
    w2 = omega**2
    b = w2 * (J + mu * EI * F)
    c = mu * w2 * (J * F * w2 - 1.0)
    disc = np.sqrt(b * b - 4.0 * EI * c)
    sgn = np.where((np.conj(b) * disc).real >= 0.0, 1.0, -1.0)
    q = -0.5 * (b + sgn * disc)  # the larger root in modulus: no cancellation
    s1 = q / EI
    s2 = c / q
    r1, r2 = np.sqrt(s1), np.sqrt(s2)
    return np.stack([r1, -r1, r2, -r2], axis=1)


def _segment_ends(omega, l, EA, EI, mu, F, J, ka, eb):
    """Displacements ``[u, w, psi]`` and section forces ``[N, V, M]`` at both ends of one segment.

    Returns four arrays (n_w, 3, 6): D0, S0 (at xi = 0) and Dl, Sl (at xi = l),
    columns ``[a_1, a_2, b_1 .. b_4]``.
    """
    n_w = omega.size
    ea = np.stack([1j * ka, -1j * ka], axis=1)  # (n_w, 2)
    out = []
    w2 = omega**2
    psi = eb + (mu * w2 * F)[:, None] / eb  # Psi_j (n_w, 4)
    shear = -(EI * eb**2 + (J * w2)[:, None]) * psi  # V per unit coefficient
    moment = EI * psi * eb
    for at_end in (False, True):
        ph_a = _phi(ea, l, at_end)
        ph_b = _phi(eb, l, at_end)
        D = np.zeros((n_w, 3, 6), complex)
        S = np.zeros((n_w, 3, 6), complex)
        D[:, 0, :2] = ph_a
        D[:, 1, 2:] = ph_b
        D[:, 2, 2:] = psi * ph_b
        S[:, 0, :2] = EA * ea * ph_a
        S[:, 1, 2:] = shear * ph_b
        S[:, 2, 2:] = moment * ph_b
        out += [D, S]
    return out


def _phi(e: np.ndarray, l: float, at_end: bool) -> np.ndarray:
    """Scaled exponential basis at ``xi = 0`` or ``xi = l`` (modulus <= 1)."""
    grow = e.real > 0.0
    if at_end:
        return np.where(grow, 1.0 + 0j, np.exp(np.where(grow, 0.0, e * l)))
    return np.where(grow, np.exp(np.where(grow, -e * l, 0.0)), 1.0 + 0j)


class ContinuousBeam:
    """The continuous beam with its point supports and masses (nodes and segments fixed).

    Parameters
    ----------
    beam : ematk.beam.Beam
        ``E`` [Pa], ``rho`` [kg/m^3], ``L`` [m], ``A`` [m^2], ``I`` [m^4].
    theory : ematk.beam.BeamTheory
        Euler or Timoshenko (shear ``kappa G A`` and rotary inertia ``rho I`` flags).
    supports : sequence of PointSupport
        Point supports (stiffness matrices on ``[u, w, psi]``).
    masses : sequence of PointMass
        Point masses.
    points : sequence of float
        Further positions that must be nodes (force and response points) [m].
    """

    def __init__(self, beam: Any, theory: Any, supports: Sequence[PointSupport] = (),
                 masses: Sequence[PointMass] = (), points: Sequence[float] = ()) -> None:
        self.beam = beam
        self.theory = theory
        self.supports = tuple(supports)
        self.masses = tuple(masses)
        xs = [s.x for s in self.supports] + [m.x for m in self.masses] + [float(x) for x in points]
        self.nodes = _node_positions(beam.L, xs)
        self.n_segments = self.nodes.size - 1
        self.lengths = np.diff(self.nodes)
        self.n_unknowns = 6 * self.n_segments
        self._F = float(theory.shear_flexibility(beam))
        self._J = float(theory.rotary_inertia_per_length(beam))

    def node_index(self, x: float) -> int:
        """Index of the node at ``x`` [m] (raises if ``x`` is not a node)."""
        k = _node_of(self.nodes, x)
        if abs(self.nodes[k] - float(x)) > 1e-9 * self.beam.L:
            raise DataError(f"x = {x} m is not a node of the continuous beam; pass it in points=")
        return k

    def _ends(self, w: np.ndarray) -> list:
        b = self.beam
        EA, EI, mu = b.E * b.A, b.E * b.I, b.rho * b.A
        ka = w * np.sqrt(b.rho / b.E)
        eb = _bending_exponents(w, EI, mu, self._F, self._J)
        return [_segment_ends(w, lv, EA, EI, mu, self._F, self._J, ka, eb) for lv in self.lengths]

    def matrix(self, omega: Any, ends: list | None = None) -> np.ndarray:
        """The collocation matrix (n_w, 6 n_segments, 6 n_segments) at angular frequencies ``omega`` [rad/s].

        Rows: per node the continuity of ``[u, w, psi]`` (inner nodes) and
        the equilibrium ``S(x+) - S(x-) - Z q`` (``Z = K_s - omega^2 M``);
        columns: the six wave coefficients of every segment.  Singular
        exactly at the eigenvalues of the structure.
        """
        w = np.atleast_1d(np.asarray(omega, complex)).reshape(-1)
        n_w = w.size
        ends = self._ends(w) if ends is None else ends
        nodes = self.nodes
        Z = np.zeros((nodes.size, n_w, 3, 3), complex)
        for s in self.supports:
            Z[_node_of(nodes, s.x)] += np.asarray(s.matrix(w), complex).reshape(n_w, 3, 3)
        for m in self.masses:
            k = _node_of(nodes, m.x)
            Z[k, :, 0, 0] -= w**2 * m.m_u
            Z[k, :, 1, 1] -= w**2 * m.m_w
        n, n_seg = self.n_unknowns, self.n_segments
        A = np.zeros((n_w, n, n), complex)
        row = 0
        for k in range(nodes.size):
            left = k - 1 if k > 0 else None  # segment ending at node k
            right = k if k < n_seg else None  # segment starting at node k
            if left is not None and right is not None:
                D0r, S0r = ends[right][0], ends[right][1]
                Dll, Sll = ends[left][2], ends[left][3]
                A[:, row : row + 3, 6 * right : 6 * right + 6] = D0r
                A[:, row : row + 3, 6 * left : 6 * left + 6] = -Dll
                row += 3
                A[:, row : row + 3, 6 * right : 6 * right + 6] = S0r - Z[k] @ D0r
                A[:, row : row + 3, 6 * left : 6 * left + 6] = -Sll
            elif right is not None:
                D0r, S0r = ends[right][0], ends[right][1]
                A[:, row : row + 3, 6 * right : 6 * right + 6] = S0r - Z[k] @ D0r
            else:
                Dll, Sll = ends[left][2], ends[left][3]
                A[:, row : row + 3, 6 * left : 6 * left + 6] = -Sll - Z[k] @ Dll
            row += 3
        return A

    def _equilibrium_row(self, k: int) -> int:
        """First row of the equilibrium equations of node ``k`` in :meth:`matrix`."""
        return 0 if k == 0 else 6 * k - 3 if k == self.n_segments else 6 * k

    def receptance(
        self,
        omega: Any,
        x_force: Sequence[float] | float,
        force_dir: Sequence[str] | str,
        x_response: Sequence[float] | float,
        response_dir: Sequence[str] | str,
        *,
        chunk: int = 2048,
    ) -> np.ndarray:
        """Receptances (n_w, n_out, n_in) at real or complex angular frequencies ``omega`` [rad/s].

        Parameters
        ----------
        omega : array_like, shape (n_w,)
            Angular frequencies [rad/s]; ``Im omega < 0`` is a damped
            evaluation (an exponential window, a numerical Laplace step).
            ``omega = 0`` gives 0 (the beam may be free).
        x_force : float or sequence of float
            Force positions [m] (nodes; n_in).
        force_dir : str or sequence of str
            ``"u"`` (axial force), ``"w"`` (transverse force) [N] or ``"psi"`` (moment) [N m].
        x_response : float or sequence of float
            Response positions [m] (nodes; n_out).
        response_dir : str or sequence of str
            ``"u"``, ``"w"`` [m] or ``"psi"`` [rad] per response.
        chunk : int
            Frequency lines per batched solve (memory ``chunk (6 n_segments)^2`` complex).

        Returns
        -------
        ndarray, complex, shape (n_w, n_out, n_in)
        """
        w_all = np.atleast_1d(np.asarray(omega, complex)).reshape(-1)
        xf = np.atleast_1d(np.asarray(x_force, float))
        xr = np.atleast_1d(np.asarray(x_response, float))
        fdirs = _dir_list(force_dir, xf.size, "force_dir")
        rdirs = _dir_list(response_dir, xr.size, "response_dir")
        f_nodes = [self.node_index(x) for x in xf]
        r_nodes = [self.node_index(x) for x in xr]
        n_seg = self.n_segments
        out = np.zeros((w_all.size, xr.size, xf.size), complex)
        ok = np.flatnonzero(w_all != 0)
        for a in range(0, ok.size, int(chunk)):
            idx = ok[a : a + int(chunk)]
            w = w_all[idx]
            ends = self._ends(w)
            A = self.matrix(w, ends)
            rhs = np.zeros((w.size, self.n_unknowns, xf.size), complex)
            for j, (k, d) in enumerate(zip(f_nodes, fdirs)):
                rhs[:, self._equilibrium_row(k) + _DIRS[d], j] = -1.0
            # equilibrate rows and columns (mixed units: metres, newtons, newton metres)
            rs = np.max(np.abs(A), axis=2)
            rs = np.where(rs > 0, rs, 1.0)
            A /= rs[:, :, None]
            rhs /= rs[:, :, None]
            cs = np.max(np.abs(A), axis=1)
            cs = np.where(cs > 0, cs, 1.0)
            A /= cs[:, None, :]
            try:
                coef = np.linalg.solve(A, rhs) / cs[:, :, None]
            except np.linalg.LinAlgError:
                raise ModelError("continuous beam: singular system at a frequency line (an undamped resonance?)") from None
            for i, (k, d) in enumerate(zip(r_nodes, rdirs)):
                seg, which = (k, 0) if k < n_seg else (n_seg - 1, 2)
                Dsel = ends[seg][which][:, _DIRS[d], :]
                out[idx, i, :] = np.einsum("fc,fcj->fj", Dsel, coef[:, 6 * seg : 6 * seg + 6, :])
        return out

    def eigenvalues(self, seeds: Any, *, tol: float = 1e-10, max_iter: int = 40) -> np.ndarray:
        """Complex eigenvalues ``lambda`` (``Im > 0``) [rad/s] by Newton on ``log det`` from ``seeds``.

        Newton on ``g(lambda) = log det A(lambda)``: ``g' = tr(A^-1 dA/dlambda)``
        with ``dA/dlambda`` from a central difference of the (smooth) matrix
        and the rows/columns equilibrated at the seed; the step is ``-1/g'``.
        Each root is refined until ``|step| <= tol |lambda|``; supports are
        evaluated at the complex ``lambda`` (laws analytic there).

        Parameters
        ----------
        seeds : array_like
            Start values [rad/s] (e.g. from a frozen-support FE model).
        tol, max_iter : float, int
            Relative step tolerance and iteration limit.

        Returns
        -------
        ndarray, complex
            One root per seed (``lambda^2 = omega_r^2 (1 + i eta_r)``).

        Raises
        ------
        ModelError
            If a root does not converge.
        """
        lam = np.atleast_1d(np.asarray(seeds, complex)).copy()
        A0 = self.matrix(lam)
        r = np.max(np.abs(A0), axis=2)
        rs = 1.0 / np.where(r > 0, r, 1.0)
        c = np.max(np.abs(A0 * rs[:, :, None]), axis=1)
        cs = 1.0 / np.where(c > 0, c, 1.0)

        def scaled(z: np.ndarray) -> np.ndarray:
            return self.matrix(z) * rs[:, :, None] * cs[:, None, :]

        # a step never goes further than a third of the way to the nearest other seed (close,
        # heavily damped pairs: an undamped Newton step may jump to the neighbour's root)
        if lam.size > 1:
            dist = np.abs(lam[:, None] - lam[None, :]) + np.diag(np.full(lam.size, np.inf))
            reach = np.min(dist, axis=1) / 3.0
        else:
            reach = np.full(lam.size, np.inf)
        done = np.zeros(lam.size, bool)
        for _ in range(int(max_iter)):
            h = 1e-6 * np.abs(lam)
            dA = (scaled(lam + h) - scaled(lam - h)) / (2 * h)[:, None, None]
            with np.errstate(all="ignore"):
                dg = np.trace(np.linalg.solve(scaled(lam), dA), axis1=1, axis2=2)
                step = np.where(done, 0.0, -1.0 / dg)
                big = np.abs(step) > reach
                step = np.where(big, step / np.abs(step) * reach, step)
            if not np.all(np.isfinite(step)):
                break
            lam = lam + step
            done |= np.abs(step) <= tol * np.abs(lam)
            if done.all():
                break
        if not done.all():
            bad = lam[~done] / (2 * np.pi)
            raise ModelError(f"continuous beam: eigenvalue iteration did not converge near {bad} Hz")
        return np.where(lam.imag < 0, -np.conj(lam), lam)


def _dir_list(d: Sequence[str] | str, n: int, label: str) -> list[str]:
    out = [d] * n if isinstance(d, str) else list(d)
    if len(out) != n:
        raise DataError(f"{label} needs one direction per point ({n}), got {len(out)}")
    for v in out:
        if v not in _DIRS:
            raise DataError(f"{label}: direction must be one of {sorted(_DIRS)}, got {v!r}")
    return out


def continuous_receptance(
    beam: Any,
    theory: Any,
    supports: Sequence[PointSupport],
    masses: Sequence[PointMass],
    omega: Any,
    x_force: Sequence[float] | float,
    force_dir: Sequence[str] | str,
    x_response: Sequence[float] | float,
    response_dir: Sequence[str] | str,
) -> np.ndarray:
    """Receptance (n_w, n_out, n_in) of the continuous beam: :meth:`ContinuousBeam.receptance`.

    Parameters as in :class:`ContinuousBeam` and :meth:`ContinuousBeam.receptance`.
    """
    pts = list(np.atleast_1d(np.asarray(x_force, float))) + list(np.atleast_1d(np.asarray(x_response, float)))
    model = ContinuousBeam(beam, theory, supports, masses, pts)
    return model.receptance(omega, x_force, force_dir, x_response, response_dir)
