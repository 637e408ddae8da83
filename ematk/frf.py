"""The FRF container shared by every part of ematk.

One object holds a frequency axis, a complex FRF matrix ``(n_f, n_out, n_in)``
(frequency first), the response and reference DOF labels, the FRF ``kind``
(receptance, mobility or accelerance), optional ordinary coherence, SI unit
labels (with the labels found in the file kept under ``units["original"]``)
and a plain metadata dict.

Only the frequency in Hz is stored (``f``); ``omega`` is derived.  Conversions
between kinds multiply or divide by powers of ``i omega`` (time dependence
``e^{+i omega t}``): mobility ``V = i omega H``, accelerance
``A = -omega^2 H``.

Examples
--------
>>> import numpy as np
>>> from ematk import FRF
>>> f = np.linspace(1.0, 100.0, 100)
>>> k, m, gamma = 1.0e4, 1.0, 0.05
>>> H = 1.0 / (k * (1 + 1j * gamma) - (2 * np.pi * f) ** 2 * m)
>>> frf = FRF(f, H, response=["1Z+"], reference=["1Z+"], kind="receptance")
>>> acc = frf.to_kind("accelerance")
>>> bool(np.allclose(acc.data[:, 0, 0], -(2 * np.pi * f) ** 2 * H))
True
"""

from __future__ import annotations

import copy as _copy
from collections.abc import Sequence
from typing import Any

import numpy as np

from .dof import DOF, as_dofs
from .errors import DataError

__all__ = ["FRF", "KINDS", "KIND_POWER", "SI_UNITS"]

#: FRF kinds and the power of ``i omega`` that turns a receptance into them.
KIND_POWER: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}
KINDS: tuple[str, ...] = tuple(KIND_POWER)

#: SI unit label of each kind for a translational response and a force reference.
SI_UNITS: dict[str, str] = {
    "receptance": "m/N",
    "mobility": "m/s/N",
    "accelerance": "m/s^2/N",
}
_RESPONSE_UNIT = {"receptance": "m", "mobility": "m/s", "accelerance": "m/s^2"}


def _check_kind(kind: str) -> str:
    k = str(kind).lower()
    if k not in KIND_POWER:
        raise DataError(f"FRF kind must be one of {KINDS}, got {kind!r}")
    return k


class FRF:
    """Frequency response functions on a common frequency axis.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequency lines [Hz], finite and strictly increasing (may start above
        0 Hz and need not be uniform).
    data : array_like, shape (n_f, n_out, n_in), (n_f, n_out) or (n_f,)
        Complex FRF values in SI units of ``kind`` (e.g. [m/s^2/N] for
        accelerance).  Lower-rank input is promoted to 3-D.
    response : sequence of str or DOF
        Response DOF labels, one per output, e.g. ``["3Z+", "4Z+"]``.
    reference : sequence of str or DOF
        Reference (excitation) DOF labels, one per input.
    kind : {"receptance", "mobility", "accelerance"}
        What the FRF relates: displacement [m], velocity [m/s] or
        acceleration [m/s^2] per force [N].
    coherence : array_like, optional
        Ordinary coherence [-] with the shape of ``data`` (values in 0..1).
    units : dict, optional
        Unit labels: ``"data"`` (SI label of the FRF), ``"response"``,
        ``"reference"`` and ``"original"`` (labels as found in the source
        file).  Missing SI labels are filled from ``kind``.
    metadata : dict, optional
        Plain data about the test: name, date, averages, window,
        ``"nodes"`` = ``{node: [x, y, z]}`` coordinates [m] ...

    Notes
    -----
    Arrays are copied on construction and returned read-only, so an FRF is
    safe to share; every method returns a new object.
    """

    __slots__ = ("_f", "_data", "_coherence", "response", "reference", "kind", "units", "metadata")

    def __init__(
        self,
        f: Any,
        data: Any,
        response: Sequence[str | DOF] | str | DOF,
        reference: Sequence[str | DOF] | str | DOF,
        kind: str = "accelerance",
        coherence: Any = None,
        units: dict | None = None,
        metadata: dict | None = None,
    ) -> None:
        f = np.array(f, dtype=float).reshape(-1)
        if f.size == 0:
            raise DataError("FRF needs at least one frequency line")
        if not np.all(np.isfinite(f)):
            raise DataError("FRF frequency axis contains NaN or Inf")
        if f.size > 1 and not np.all(np.diff(f) > 0):
            raise DataError("FRF frequency axis must be strictly increasing")
        data = np.array(data, dtype=complex)
        if data.ndim == 1:
            data = data[:, None, None]
        elif data.ndim == 2:
            data = data[:, :, None]
        if data.ndim != 3 or data.shape[0] != f.size:
            raise DataError(
                f"FRF data must have shape (n_f, n_out, n_in) with n_f = {f.size}, got {data.shape}"
            )
        self.kind = _check_kind(kind)
        self.response = as_dofs(response, data.shape[1], "response")
        self.reference = as_dofs(reference, data.shape[2], "reference")
        if coherence is not None:
            coherence = np.array(coherence, dtype=float)
            if coherence.shape != data.shape:
                coherence = coherence.reshape(data.shape) if coherence.size == data.size else None
                if coherence is None:
                    raise DataError(f"coherence must have the shape of data {data.shape}")
            coherence.setflags(write=False)
        f.setflags(write=False)
        data.setflags(write=False)
        self._f = f
        self._data = data
        self._coherence = coherence
        units = dict(units or {})
        units.setdefault("data", SI_UNITS[self.kind])
        units.setdefault("response", _RESPONSE_UNIT[self.kind])
        units.setdefault("reference", "N")
        units.setdefault("original", {})
        self.units = units
        self.metadata = _copy.deepcopy(dict(metadata or {}))

    # ------------------------------------------------------------------ arrays
    @property
    def f(self) -> np.ndarray:
        """Frequency lines [Hz], shape (n_f,)."""
        return self._f

    @property
    def omega(self) -> np.ndarray:
        """Angular frequency [rad/s], shape (n_f,)."""
        return 2.0 * np.pi * self._f

    @property
    def data(self) -> np.ndarray:
        """Complex FRF values, shape (n_f, n_out, n_in), SI units of ``kind``."""
        return self._data

    @property
    def coherence(self) -> np.ndarray | None:
        """Ordinary coherence [-], shape (n_f, n_out, n_in), or None."""
        return self._coherence

    @property
    def n_f(self) -> int:
        """Number of frequency lines."""
        return self._f.size

    @property
    def n_out(self) -> int:
        """Number of responses."""
        return self._data.shape[1]

    @property
    def n_in(self) -> int:
        """Number of references."""
        return self._data.shape[2]

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_f, n_out, n_in)``."""
        return self._data.shape  # type: ignore[return-value]

    def __repr__(self) -> str:
        return (
            f"FRF(kind={self.kind!r}, n_f={self.n_f}, f={self.f[0]:g}..{self.f[-1]:g} Hz, "
            f"response={[str(d) for d in self.response]}, "
            f"reference={[str(d) for d in self.reference]})"
        )

    # ------------------------------------------------------------- derivation
    def replace(self, **changes: Any) -> "FRF":
        """Return a copy with some constructor arguments replaced."""
        args = dict(
            f=self._f,
            data=self._data,
            response=self.response,
            reference=self.reference,
            kind=self.kind,
            coherence=self._coherence,
            units=self.units,
            metadata=self.metadata,
        )
        args.update(changes)
        args["units"] = _copy.deepcopy(args["units"])
        return FRF(**args)

    def copy(self) -> "FRF":
        """Deep copy."""
        return self.replace()

    def to_kind(self, kind: str) -> "FRF":
        """Convert to another FRF kind exactly.

        Multiplying by ``(i omega)^p`` is exact at every line.  Dividing
        (e.g. accelerance -> receptance) is undefined at ``f = 0``: such a
        line becomes NaN (never a silent inf or 0) and
        ``metadata["undefined_lines"]`` lists its index.

        Parameters
        ----------
        kind : {"receptance", "mobility", "accelerance"}
            Target kind.

        Returns
        -------
        FRF
            New object; units["data"] is set to the SI label of the new kind.
        """
        kind = _check_kind(kind)
        p = KIND_POWER[kind] - KIND_POWER[self.kind]
        if p == 0:
            return self.copy()
        iw = 1j * self.omega
        meta = _copy.deepcopy(self.metadata)
        if p > 0:
            factor = iw**p
            new = self._data * factor[:, None, None]
        else:
            zero = iw == 0
            with np.errstate(divide="ignore", invalid="ignore"):
                factor = np.where(zero, np.nan, 1.0 / np.where(zero, 1.0, iw) ** (-p))
            new = self._data * factor[:, None, None]
            if np.any(zero):
                meta["undefined_lines"] = [int(i) for i in np.flatnonzero(zero)]
        units = dict(self.units)
        units["data"] = SI_UNITS[kind]
        units["response"] = _RESPONSE_UNIT[kind]
        return self.replace(data=new, kind=kind, units=units, metadata=meta)

    def band(self, f_min: float | None = None, f_max: float | None = None) -> "FRF":
        """The lines of a frequency band.

        Parameters
        ----------
        f_min, f_max : float or None
            Band limits [Hz], inclusive; None leaves that side open.

        Returns
        -------
        FRF
            The lines with ``f_min <= f <= f_max`` (coherence cut alike).

        Raises
        ------
        DataError
            If the band is inverted or holds no line.
        """
        lo = -np.inf if f_min is None else float(f_min)
        hi = np.inf if f_max is None else float(f_max)
        if lo > hi:
            raise DataError(f"band lower bound {lo} Hz is above upper bound {hi} Hz")
        keep = (self._f >= lo) & (self._f <= hi)
        if not np.any(keep):
            raise DataError(
                f"band {lo:g}..{hi:g} Hz holds no line of {self._f[0]:g}..{self._f[-1]:g} Hz"
            )
        return self.replace(
            f=self._f[keep],
            data=self._data[keep],
            coherence=None if self._coherence is None else self._coherence[keep],
        )

    def _indices(self, wanted, have: tuple[DOF, ...], what: str) -> list[int]:
        if wanted is None:
            return list(range(len(have)))
        out = []
        for d in as_dofs(wanted, what=what):
            if d in have:
                out.append(have.index(d))
                continue
            # allow a match with opposite sign or a label given without sign
            alt = [i for i, h in enumerate(have) if h.node == d.node and h.direction == d.direction]
            if not alt:
                raise DataError(f"{what} DOF {d} not in {[str(h) for h in have]}")
            out.append(alt[0])
        return out

    def select(
        self,
        response: Sequence[str | DOF] | str | DOF | None = None,
        reference: Sequence[str | DOF] | str | DOF | None = None,
    ) -> "FRF":
        """Sub-matrix for some response and reference DOFs.

        Parameters
        ----------
        response, reference : label, DOF or sequence of them, optional
            DOFs to keep, in the order given (``"3Z+"`` or :class:`DOF`);
            None keeps all.  A label that matches a stored DOF only up to its
            sign selects that DOF as stored (no sign flip).

        Returns
        -------
        FRF
            ``(n_f, len(response), len(reference))`` with coherence alike.

        Raises
        ------
        DataError
            If a DOF is not in the FRF.
        """
        io = self._indices(response, self.response, "response")
        ii = self._indices(reference, self.reference, "reference")
        data = self._data[:, io][:, :, ii]
        coh = None if self._coherence is None else self._coherence[:, io][:, :, ii]
        return self.replace(
            data=data,
            coherence=coh,
            response=[self.response[i] for i in io],
            reference=[self.reference[i] for i in ii],
        )

    def get(self, response: str | DOF, reference: str | DOF) -> np.ndarray:
        """One FRF as an array.

        Parameters
        ----------
        response, reference : str or DOF
            Response and reference DOF (``"3Z+"``).

        Returns
        -------
        ndarray, complex, shape (n_f,)
            The FRF in SI units of ``kind`` (a copy).
        """
        sub = self.select([response], [reference])
        return np.array(sub.data[:, 0, 0])

    # -------------------------------------------------------------- pandas
    def to_dataframe(self):
        """Long-format :class:`pandas.DataFrame`.

        Columns: ``f_hz``, ``response``, ``reference``, ``real``, ``imag``
        and (when present) ``coherence``; ``df.attrs`` holds kind, units and
        metadata so that :meth:`from_dataframe` restores the object.
        """
        import pandas as pd

        n_f, n_out, n_in = self.shape
        f = np.repeat(self._f, n_out * n_in)
        resp = np.tile(np.repeat([str(d) for d in self.response], n_in), n_f)
        ref = np.tile(np.tile([str(d) for d in self.reference], n_out), n_f)
        flat = self._data.reshape(-1)
        cols = {"f_hz": f, "response": resp, "reference": ref, "real": flat.real, "imag": flat.imag}
        if self._coherence is not None:
            cols["coherence"] = self._coherence.reshape(-1)
        df = pd.DataFrame(cols)
        df.attrs["kind"] = self.kind
        df.attrs["units"] = _copy.deepcopy(self.units)
        df.attrs["metadata"] = _copy.deepcopy(self.metadata)
        df.attrs["response"] = [str(d) for d in self.response]
        df.attrs["reference"] = [str(d) for d in self.reference]
        return df

    @classmethod
    def from_dataframe(cls, df, kind: str | None = None) -> "FRF":
        """Inverse of :meth:`to_dataframe` (long format, any row order).

        Parameters
        ----------
        df : pandas.DataFrame
            Columns ``f_hz``, ``response``, ``reference``, ``real``, ``imag``
            and optionally ``coherence``.
        kind : str, optional
            Overrides ``df.attrs["kind"]`` (default "accelerance" if absent).
        """
        need = {"f_hz", "response", "reference", "real", "imag"}
        missing = need - set(df.columns)
        if missing:
            raise DataError(f"DataFrame lacks columns {sorted(missing)}")
        resp = list(df.attrs.get("response") or dict.fromkeys(df["response"].astype(str)))
        ref = list(df.attrs.get("reference") or dict.fromkeys(df["reference"].astype(str)))
        f = np.unique(df["f_hz"].to_numpy(float))
        n_f, n_out, n_in = f.size, len(resp), len(ref)
        fi = np.searchsorted(f, df["f_hz"].to_numpy(float))
        oi = np.array([resp.index(r) for r in df["response"].astype(str)])
        ii = np.array([ref.index(r) for r in df["reference"].astype(str)])
        data = np.full((n_f, n_out, n_in), np.nan + 0j)
        data[fi, oi, ii] = df["real"].to_numpy(float) + 1j * df["imag"].to_numpy(float)
        coh = None
        if "coherence" in df.columns:
            coh = np.full((n_f, n_out, n_in), np.nan)
            coh[fi, oi, ii] = df["coherence"].to_numpy(float)
        if len(df) != n_f * n_out * n_in:
            raise DataError(f"DataFrame has {len(df)} rows, expected {n_f * n_out * n_in}")
        return cls(
            f,
            data,
            resp,
            ref,
            kind=kind or df.attrs.get("kind", "accelerance"),
            coherence=coh,
            units=df.attrs.get("units"),
            metadata=df.attrs.get("metadata"),
        )

    # ---------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        """Plain nested dict of arrays/strings for the HDF5 store."""
        d: dict[str, Any] = {
            "f": np.array(self._f),
            "data": np.array(self._data),
            "response": [str(x) for x in self.response],
            "reference": [str(x) for x in self.reference],
            "kind": self.kind,
            "units": _copy.deepcopy(self.units),
            "metadata": _copy.deepcopy(self.metadata),
        }
        if self._coherence is not None:
            d["coherence"] = np.array(self._coherence)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "FRF":
        """Inverse of :meth:`to_dict`."""
        return cls(
            d["f"],
            d["data"],
            d["response"],
            d["reference"],
            kind=d.get("kind", "accelerance"),
            coherence=d.get("coherence"),
            units=d.get("units"),
            metadata=d.get("metadata"),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FRF):
            return NotImplemented
        same_coh = (self._coherence is None and other._coherence is None) or (
            self._coherence is not None
            and other._coherence is not None
            and np.array_equal(self._coherence, other._coherence, equal_nan=True)
        )
        return (
            self.kind == other.kind
            and self.response == other.response
            and self.reference == other.reference
            and np.array_equal(self._f, other._f)
            and np.array_equal(self._data, other._data, equal_nan=True)
            and same_coh
        )

    __hash__ = None  # type: ignore[assignment]
