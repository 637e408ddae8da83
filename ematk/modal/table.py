"""The result of every modal parameter estimator: :class:`ModalTable`.

A table holds, per mode, the complex eigenvalue
``lambda^2 = omega_r^2 (1 + i eta_r)`` (see :mod:`ematk.modal.poles` for the
conventions), from which ``f_hz``, ``eta``, ``zeta`` and ``f_n_hz`` are
derived, their standard deviations, the residues / modal constants per
(response, reference) pair, mode shapes and quality metrics.
"""

from __future__ import annotations

import copy as _copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DataError
from ..frf import FRF
from .mac import mac as _mac
from .mac import mpc as _mpc
from .mac import mpd as _mpd
from .modal_model import modal_frf_array
from .poles import f_eta_from_lambda2, fn_from_lambda2, omega_pole_from_lambda2, zeta_from_lambda2
from .shape_layout import mode_rows

__all__ = ["ModalTable", "shapes_from_residues", "synthesis_error", "hysteretic_constants"]

_DAMPING = ("hysteretic", "viscous")


def _ro(a: np.ndarray | None) -> np.ndarray | None:
    if a is not None:
        a.setflags(write=False)
    return a


def hysteretic_constants(lambda2: ArrayLike, residues: ArrayLike, damping: str) -> np.ndarray:
    """Modal constants ``A_r`` [1/kg] of the hysteretic form from either model.

    For viscous residues ``R_r`` the equivalent is ``A_r = 2 i omega_p R_r``
    (same contribution at resonance, ``omega_p = sqrt(lambda^2)``).
    """
    res = np.asarray(residues, dtype=complex)
    if damping == "hysteretic":
        return res
    wp = omega_pole_from_lambda2(lambda2)
    return 2j * wp[:, None, None] * res


def shapes_from_residues(
    lambda2: ArrayLike,
    residues: ArrayLike,
    response: Sequence[str],
    reference: Sequence[str],
    damping: str = "hysteretic",
) -> np.ndarray:
    """Mode shapes ``(n_dof, n_modes)`` from residues of one reference column.

    With more references than responses (roving hammer, one accelerometer)
    the roles are swapped by reciprocity and the shapes run over the
    references (the table's ``dofs`` are then the reference labels).

    The reference column with the largest residues of each mode is used.  If
    that reference is also a response (driving point ``A_kk``), shapes are
    scaled to unit modal mass, ``phi_j = A_jk / sqrt(A_kk)`` [1/sqrt(kg)];
    otherwise they are scaled so that the largest component is 1 (real).

    Parameters
    ----------
    lambda2 : array_like, shape (n_modes,)
        Eigenvalues [rad^2/s^2].
    residues : array_like, shape (n_modes, n_out, n_in)
        Residues in the model ``damping``.
    response, reference : sequence of str
        DOF labels of outputs and inputs.
    damping : {"hysteretic", "viscous"}
        Residue model.

    Returns
    -------
    ndarray of complex, shape (n_out, n_modes)
    """
    a = hysteretic_constants(lambda2, residues, damping)
    resp = [str(r) for r in response]
    refs = [str(r) for r in reference]
    if a.shape[2] > a.shape[1]:
        # more references than responses (roving hammer): shapes along the
        # references, by reciprocity A_jk = A_kj
        a = a.transpose(0, 2, 1)
        resp, refs = refs, resp
    n_modes, n_out, n_in = a.shape
    phi = np.zeros((n_out, n_modes), dtype=complex)
    for r in range(n_modes):
        k = int(np.argmax(np.sum(np.abs(a[r]) ** 2, axis=0)))
        col = a[r, :, k]
        ref = refs[k]
        if ref in resp and a[r, resp.index(ref), k] != 0:
            phi[:, r] = col / np.sqrt(a[r, resp.index(ref), k])
        else:
            j = int(np.argmax(np.abs(col)))
            phi[:, r] = col / col[j] if col[j] != 0 else col
    return phi


def synthesis_error(measured: ArrayLike, synthesized: ArrayLike) -> float:
    """Relative RMS synthesis error ``||H_syn - H|| / ||H||`` over all lines and FRFs.

    Lines where either array is not finite are left out of both norms.

    Parameters
    ----------
    measured : array_like of complex, e.g. shape (n_f, n_out, n_in)
        Measured FRFs (any kind and unit, e.g. [m/N] or [m/s^2/N]).
    synthesized : array_like of complex, same shape
        Re-synthesised FRFs in the same kind and unit.

    Returns
    -------
    float
        Relative error [-]; NaN when the measured FRFs are all zero.
    """
    h = np.asarray(measured, dtype=complex)
    s = np.asarray(synthesized, dtype=complex)
    ok = np.isfinite(h) & np.isfinite(s)
    den = np.sqrt(np.sum(np.abs(h[ok]) ** 2))
    return float(np.sqrt(np.sum(np.abs(s[ok] - h[ok]) ** 2)) / den) if den > 0 else float("nan")


@dataclass(frozen=True, eq=False)
class ModalTable:
    """Modal parameters estimated from FRFs (or known truth).

    Parameters
    ----------
    lambda2 : array_like of complex, shape (n_modes,)
        ``lambda_r^2 = omega_r^2 (1 + i eta_r)`` [rad^2/s^2]; for a viscous
        mode ``lambda^2 = omega_p^2`` with ``omega_p`` the physical
        omega-plane pole (``Im > 0``).  Modes are kept in the given order.
    f_std : array_like, shape (n_modes,), optional
        Standard deviation of ``f_hz`` [Hz] (NaN = unknown).
    eta_std : array_like, shape (n_modes,), optional
        Standard deviation of ``eta`` [-] (NaN = unknown).
    residues : array_like of complex, shape (n_modes, n_out, n_in), optional
        Hysteretic modal constants ``A_r`` [1/kg] (receptance
        ``sum A_r / (lambda_r^2 - omega^2)``) or, for ``damping="viscous"``,
        residues ``R_r`` [m/N rad/s] of
        ``sum R_r/(i omega - s_r) + conj(R_r)/(i omega - conj(s_r))``.
    response, reference : sequence of str, optional
        DOF labels of the residue rows / columns.
    shapes : array_like of complex, shape (n_dof, n_modes), optional
        Mode shapes; derived from the residues if omitted.
    dofs : sequence of str, optional
        Labels of the shape rows (default: ``response``).
    damping : {"hysteretic", "viscous"}
        Damping model of the residues and of :meth:`synthesize`.
    lower_residual, upper_residual : array_like, shape (n_out, n_in), optional
        Residual terms ``-L/omega^2`` [1/kg] and ``U`` [m/N] (receptance).
    synthesis_error : float
        Relative RMS error of the FRFs re-synthesised from this table over
        the fitted band [-] (NaN if not computed).
    method : str
        Name of the estimator.
    band : tuple of float, optional
        Fitted band (f_min, f_max) [Hz].
    extra : dict
        Method-specific per-mode diagnostics (arrays of length n_modes or
        scalars), e.g. circle-fit pair scatter.
    diagram : object, optional
        The estimator's stabilisation diagram
        (:class:`ematk.modal.stabilization.StabilizationDiagram` from
        :func:`ematk.modal.polymax`, its pole selection in
        ``diagram.selection``); kept by :meth:`replace` / :meth:`select`, not
        stored by :meth:`to_dict`.
    """

    lambda2: Any
    f_std: Any = None
    eta_std: Any = None
    residues: Any = None
    response: Sequence[str] | None = None
    reference: Sequence[str] | None = None
    shapes: Any = None
    dofs: Sequence[str] | None = None
    damping: str = "hysteretic"
    lower_residual: Any = None
    upper_residual: Any = None
    synthesis_error: float = float("nan")
    method: str = ""
    band: tuple[float, float] | None = None
    extra: dict = field(default_factory=dict)
    diagram: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        lam2 = np.atleast_1d(np.array(self.lambda2, dtype=complex)).reshape(-1)
        n = lam2.size
        set_(self, "lambda2", _ro(lam2))
        for name in ("f_std", "eta_std"):
            v = getattr(self, name)
            arr = np.full(n, np.nan) if v is None else np.array(v, dtype=float).reshape(-1)
            if arr.size != n:
                raise DataError(f"ModalTable.{name} has {arr.size} values for {n} modes")
            set_(self, name, _ro(arr))
        if self.damping not in _DAMPING:
            raise DataError(f"damping must be one of {_DAMPING}, got {self.damping!r}")
        res = self.residues
        if res is not None:
            res = np.array(res, dtype=complex)
            if res.ndim == 1:
                res = res[:, None, None]
            if res.ndim != 3 or res.shape[0] != n:
                raise DataError(f"residues must be (n_modes={n}, n_out, n_in), got {res.shape}")
            resp = self.response or [f"{j + 1}" for j in range(res.shape[1])]
            ref = self.reference or [f"{j + 1}" for j in range(res.shape[2])]
            if len(resp) != res.shape[1] or len(ref) != res.shape[2]:
                raise DataError(
                    f"residues {res.shape} do not match {len(resp)} responses / {len(ref)} references"
                )
            set_(self, "response", tuple(str(r) for r in resp))
            set_(self, "reference", tuple(str(r) for r in ref))
        else:
            set_(self, "response", None if self.response is None else tuple(map(str, self.response)))
            set_(self, "reference", None if self.reference is None else tuple(map(str, self.reference)))
        set_(self, "residues", _ro(res))
        shapes = self.shapes
        dofs = self.dofs
        if shapes is None and res is not None:
            shapes = shapes_from_residues(lam2, res, self.response, self.reference, self.damping)
            if dofs is None:
                dofs = self.reference if res.shape[2] > res.shape[1] else self.response
        if shapes is not None:
            shapes = np.array(shapes, dtype=complex)
            if shapes.ndim == 1:
                shapes = shapes[:, None]
            if shapes.shape[1] != n:
                raise DataError(f"shapes must be (n_dof, n_modes={n}), got {shapes.shape}")
            if dofs is None:
                dofs = [f"{j + 1}" for j in range(shapes.shape[0])]
            if len(dofs) != shapes.shape[0]:
                raise DataError(f"{len(dofs)} dof labels for {shapes.shape[0]} shape rows")
            dofs = tuple(str(d) for d in dofs)
        set_(self, "shapes", _ro(shapes))
        set_(self, "dofs", dofs)
        for name in ("lower_residual", "upper_residual"):
            v = getattr(self, name)
            if v is not None:
                set_(self, name, _ro(np.array(v, dtype=complex)))
        set_(self, "synthesis_error", float(self.synthesis_error))
        if self.band is not None:
            set_(self, "band", (float(self.band[0]), float(self.band[1])))
        set_(self, "extra", _copy.deepcopy(dict(self.extra)))

    # -------------------------------------------------------------- derived
    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return self.lambda2.size

    def __len__(self) -> int:
        return self.n_modes

    @property
    def f_hz(self) -> np.ndarray:
        """Natural frequencies ``omega_r / 2 pi = sqrt(Re lambda^2) / 2 pi`` [Hz]."""
        return f_eta_from_lambda2(self.lambda2)[0]

    @property
    def eta(self) -> np.ndarray:
        """Loss factors ``Im lambda^2 / Re lambda^2`` [-]."""
        return f_eta_from_lambda2(self.lambda2)[1]

    @property
    def zeta(self) -> np.ndarray:
        """Viscous damping ratios ``Im omega_p / |omega_p|`` [-], ``omega_p = sqrt(lambda^2)``."""
        return zeta_from_lambda2(self.lambda2)

    @property
    def f_n_hz(self) -> np.ndarray:
        """Undamped (viscous) natural frequencies ``|omega_p| / 2 pi`` [Hz]."""
        return fn_from_lambda2(self.lambda2)

    @property
    def omega_pole(self) -> np.ndarray:
        """Physical omega-plane poles ``omega_p = sqrt(lambda^2)`` [rad/s] (Im > 0)."""
        return omega_pole_from_lambda2(self.lambda2)

    @property
    def zeta_std(self) -> np.ndarray:
        """First-order standard deviation of ``zeta`` from ``eta_std`` [-]."""
        eta = self.eta
        dz = 0.5 * np.cos(0.5 * np.arctan(eta)) / (1.0 + eta**2)
        return np.abs(dz) * self.eta_std

    @property
    def shape_rows(self) -> np.ndarray | None:
        """The shapes in ematk's mode-shape layout, ``(n_modes, n_dof)``, one row per mode.

        ``shapes`` itself is stored ``(n_dof, n_modes)`` (the layout of the files and stores
        already written); this is its transpose, the form :func:`ematk.modal.mac`, the plots
        and ``update(modal_test=)`` take.  None without shapes.
        """
        return None if self.shapes is None else self.shapes.T

    @property
    def mpc(self) -> np.ndarray:
        """Modal phase collinearity of each shape [-] (NaN without shapes)."""
        if self.shapes is None:
            return np.full(self.n_modes, np.nan)
        return _mpc(self.shapes, layout="points_modes")

    @property
    def mpd(self) -> np.ndarray:
        """Mean phase deviation of each shape [deg] (NaN without shapes)."""
        if self.shapes is None:
            return np.full(self.n_modes, np.nan)
        return _mpd(self.shapes, layout="points_modes")

    @property
    def modal_constants(self) -> np.ndarray | None:
        """Hysteretic-form modal constants ``A_r`` [1/kg], shape (n_modes, n_out, n_in)."""
        if self.residues is None:
            return None
        return hysteretic_constants(self.lambda2, self.residues, self.damping)

    # --------------------------------------------------------------- output
    def to_dataframe(self):
        """One row per mode: f_hz, eta, zeta, f_n_hz, f_std, eta_std, mpc, mpd."""
        import pandas as pd

        df = pd.DataFrame(
            {
                "mode": np.arange(1, self.n_modes + 1),
                "f_hz": self.f_hz,
                "eta": self.eta,
                "zeta": self.zeta,
                "f_n_hz": self.f_n_hz,
                "f_std": self.f_std,
                "eta_std": self.eta_std,
                "mpc": self.mpc,
                "mpd": self.mpd,
            }
        ).set_index("mode")
        df.attrs["method"] = self.method
        df.attrs["damping"] = self.damping
        df.attrs["synthesis_error"] = self.synthesis_error
        return df

    def to_records(self) -> list[dict]:
        """List of per-mode dicts with f_hz, eta, zeta, f_std, eta_std, mpc (JSON-ready)."""
        def num(x: float) -> float | None:
            return None if not np.isfinite(x) else float(x)

        return [
            {
                "f_hz": num(self.f_hz[r]),
                "eta": num(self.eta[r]),
                "zeta": num(self.zeta[r]),
                "f_std": num(self.f_std[r]),
                "eta_std": num(self.eta_std[r]),
                "mpc": num(self.mpc[r]),
            }
            for r in range(self.n_modes)
        ]

    def to_dict(self) -> dict:
        """Nested dict of arrays / numbers / strings for the HDF5 store."""
        d: dict[str, Any] = {
            "type": "ModalTable",
            "lambda2": np.array(self.lambda2),
            "f_std": np.array(self.f_std),
            "eta_std": np.array(self.eta_std),
            "damping": self.damping,
            "synthesis_error": self.synthesis_error,
            "method": self.method,
        }
        if self.residues is not None:
            d["residues"] = np.array(self.residues)
        for name in ("response", "reference", "dofs"):
            v = getattr(self, name)
            if v is not None:
                d[name] = list(v)
        if self.shapes is not None:
            d["shapes"] = np.array(self.shapes)
        for name in ("lower_residual", "upper_residual"):
            v = getattr(self, name)
            if v is not None:
                d[name] = np.array(v)
        if self.band is not None:
            d["band"] = np.array(self.band, dtype=float)
        if self.extra:
            d["extra"] = {
                k: (np.array(v) if isinstance(v, (np.ndarray, list, tuple)) else v)
                for k, v in self.extra.items()
            }
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "ModalTable":
        """Inverse of :meth:`to_dict`."""
        def strs(v):
            return None if v is None else [x.decode() if isinstance(x, bytes) else str(x) for x in v]

        def text(v, default=""):
            if v is None:
                return default
            if isinstance(v, bytes):
                return v.decode()
            if isinstance(v, np.ndarray):
                return str(v.item()) if v.shape == () else str(v)
            return str(v)

        band = d.get("band")
        return cls(
            lambda2=np.asarray(d["lambda2"]),
            f_std=d.get("f_std"),
            eta_std=d.get("eta_std"),
            residues=d.get("residues"),
            response=strs(d.get("response")),
            reference=strs(d.get("reference")),
            shapes=d.get("shapes"),
            dofs=strs(d.get("dofs")),
            damping=text(d.get("damping"), "hysteretic"),
            lower_residual=d.get("lower_residual"),
            upper_residual=d.get("upper_residual"),
            synthesis_error=float(d.get("synthesis_error", float("nan"))),
            method=text(d.get("method"), ""),
            band=None if band is None else tuple(np.asarray(band, dtype=float)),
            extra=dict(d.get("extra", {}) or {}),
        )

    def replace(self, **changes: Any) -> "ModalTable":
        """Copy with some fields replaced."""
        args = {k: getattr(self, k) for k in self.__dataclass_fields__}
        args.update(changes)
        return ModalTable(**args)

    def select(self, modes: Sequence[int] | np.ndarray) -> "ModalTable":
        """Table with a subset of the modes (indices or bool mask), in that order."""
        idx = np.arange(self.n_modes)[np.asarray(modes)]
        extra = {
            k: (np.asarray(v)[idx] if np.ndim(v) == 1 and np.size(v) == self.n_modes else v)
            for k, v in self.extra.items()
        }
        return self.replace(
            lambda2=self.lambda2[idx],
            f_std=self.f_std[idx],
            eta_std=self.eta_std[idx],
            residues=None if self.residues is None else self.residues[idx],
            shapes=None if self.shapes is None else self.shapes[:, idx],
            extra=extra,
        )

    def to_uff(self, path, **kwargs: Any):
        """Write the mode shapes as UFF dataset 55 records (via :mod:`ematk.io`).

        Parameters
        ----------
        path : str or path-like
            Output file (written atomically by the io module).
        **kwargs
            Passed to :func:`ematk.io.modes_to_uff55`.
        """
        from .. import io as _io

        if self.shapes is None:
            raise DataError("ModalTable has no mode shapes to export as UFF 55")
        modes_to_uff55 = getattr(_io, "modes_to_uff55", None)
        if modes_to_uff55 is None:
            from ..io.uff_frf import modes_to_uff55
        records = modes_to_uff55(self.f_hz, self.eta, self.shapes, self.dofs, **kwargs)
        return _io.write_uff(path, records)

    # ----------------------------------------------------------- comparison
    def _common_shapes(self, other: "ModalTable | ArrayLike", layout: str | None = None
                       ) -> tuple[np.ndarray, np.ndarray]:
        if self.shapes is None:
            raise DataError("ModalTable has no mode shapes for a MAC")
        if isinstance(other, ModalTable):
            if other.shapes is None:
                raise DataError("other ModalTable has no mode shapes for a MAC")
            common = [d for d in self.dofs if d in other.dofs]
            if not common:
                raise DataError(
                    f"no common DOFs between tables ({list(self.dofs)} vs {list(other.dofs)})"
                )
            ia = [self.dofs.index(d) for d in common]
            ib = [other.dofs.index(d) for d in common]
            return self.shapes[ia].T, other.shapes[ib].T
        b = mode_rows(other, "other", layout=layout, n_points=self.shapes.shape[0], func="ModalTable.mac")
        return self.shapes.T, b

    def mac(self, other: "ModalTable | ArrayLike | None" = None, *, layout: str | None = None) -> np.ndarray:
        """MAC matrix (n_modes, n_other) against another table or shape array.

        DOFs are matched by label between tables; ``other=None`` gives the
        auto-MAC.  An array ``other`` is ``(n_other, n_dof)`` on this table's
        DOFs, one row per mode (ematk's mode-shape layout; 1-D: one mode).  An
        array that fits only the old ``(n_dof, n_other)`` is read that way with a
        :class:`DeprecationWarning`; a square one (n_other = n_dof) is read as
        ``(n_other, n_dof)`` with a :class:`FutureWarning` unless ``layout`` says
        (``"modes_points"``, or ``"points_modes"`` for ``(n_dof, n_other)``, e.g. the
        ``shapes`` of another table; :mod:`ematk.modal.shape_layout`).
        ``self.shapes`` itself stays ``(n_dof, n_modes)``.
        """
        if other is None:
            other = self
        a, b = self._common_shapes(other, layout)
        return _mac(a, b, layout="modes_points")

    def pair(
        self,
        other: "ModalTable",
        *,
        max_df_rel: float = 0.1,
        min_mac: float = 0.0,
        mac_weight: float = 1.0,
    ) -> list[tuple[int, int]]:
        """Pair modes of this table with those of another.

        Optimal one-to-one assignment (:func:`ematk.modal.pairing.pair_modes`,
        Hungarian) minimising ``|f_a - f_b| / f_b + mac_weight * (1 - MAC)``
        (``a`` this table, ``b`` the other; the MAC term only when both tables
        have shapes on common DOFs); pairs outside the limits are never formed
        and a mode without an allowed partner stays unpaired.  Modes of
        ``other`` without a finite frequency > 0 are never paired.

        Parameters
        ----------
        other : ModalTable
            Table to pair with (e.g. the truth or a second method).
        max_df_rel : float
            Largest relative frequency difference ``|f_a - f_b| / f_b`` of a pair [-].
        min_mac : float
            Smallest MAC of a pair [-].
        mac_weight : float
            Weight of ``1 - MAC`` in the cost [-].

        Returns
        -------
        list of (int, int)
            ``(index in self, index in other)``, sorted by the first index.
        """
        from .pairing import pair_modes

        fa, fb = self.f_hz, other.f_hz
        m = None
        try:
            if self.shapes is not None and other.shapes is not None:
                m = self.mac(other)
        except DataError:
            m = None
        ok = np.flatnonzero(np.isfinite(fb) & (fb > 0))  # the distance is relative to other
        res = pair_modes(fb[ok], fa, mac=None if m is None else m[:, ok].T, rel_tol=max_df_rel,
                         mac_min=min_mac, mac_weight=mac_weight)
        return sorted((int(i), int(ok[j])) for j, i in res.pairs)

    # ----------------------------------------------------------- synthesis
    def synthesize(
        self,
        f: ArrayLike,
        kind: str = "accelerance",
        lower_residual: ArrayLike | None | bool = True,
        upper_residual: ArrayLike | None | bool = True,
        *,
        response: Sequence[str] | None = None,
        reference: Sequence[str] | None = None,
    ) -> FRF:
        """Re-synthesise FRFs from the table.

        Parameters
        ----------
        f : array_like, shape (n_f,)
            Frequency lines [Hz].
        kind : {"receptance", "mobility", "accelerance"}
            Output kind.
        lower_residual : array_like (n_out, n_in), bool or None
            ``L`` [1/kg] of the term ``-L/omega^2``; ``True`` (default) uses
            the table's own, ``None``/``False`` none.
        upper_residual : array_like (n_out, n_in), bool or None
            ``U`` [m/N]; ``True`` uses the table's own, ``None``/``False`` none.
        response, reference : sequence of str, optional
            Subset of the table's response / reference labels.

        Returns
        -------
        FRF
        """
        if self.residues is None:
            raise DataError("ModalTable has no residues: cannot synthesise FRFs")
        f = np.asarray(f, dtype=float)
        io_ = list(range(len(self.response))) if response is None else [
            self.response.index(str(r)) for r in response
        ]
        ii = list(range(len(self.reference))) if reference is None else [
            self.reference.index(str(r)) for r in reference
        ]

        def pick(v, own):
            if v is True:
                v = own
            if v is None or v is False:
                return None
            v = np.asarray(v, dtype=complex)
            if v.shape == (len(self.response), len(self.reference)):
                v = v[np.ix_(io_, ii)]
            return v

        lo = pick(lower_residual, self.lower_residual)
        up = pick(upper_residual, self.upper_residual)
        res = self.residues[:, io_][:, :, ii]
        data = modal_frf_array(2 * np.pi * f, self.lambda2, res, kind, self.damping, lo, up)
        return FRF(
            f, data, [self.response[i] for i in io_], [self.reference[i] for i in ii], kind=kind,
            metadata={"synthesized_from": self.method},
        )

    def __repr__(self) -> str:
        rows = ", ".join(f"{f:.4g} Hz/eta={e:.3g}" for f, e in zip(self.f_hz, self.eta))
        return f"ModalTable(method={self.method!r}, n_modes={self.n_modes}: {rows})"
