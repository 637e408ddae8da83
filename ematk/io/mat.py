"""FRFs from MATLAB ``.mat`` files: v5/v7 through scipy.io, v7.3 (HDF5) through h5py."""

from __future__ import annotations

import io
import os
import zlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import DataError, FormatError
from ..frf import FRF
from ._errors import InputDataError, check_coherence, check_frequency_axis
from ._source import open_input

__all__ = ["read_mat_frf", "read_mat_variables"]

_F_NAMES = ("f", "f_hz", "freq", "frequency", "frequencies", "freqs", "fvec", "hz", "w_hz")
_H_NAMES = ("h", "frf", "frfs", "data", "h1", "h_data", "frf_data", "a", "accelerance", "mobility", "receptance")
_COH_NAMES = ("coherence", "coh", "gamma2", "cxy")


def _is_v73(head: bytes) -> bool:
    """True for a MATLAB v7.3 (HDF5) file from its first 520 bytes."""
    return b"MATLAB 7.3" in head[:128] or head[512:520] == b"\x89HDF\r\n\x1a\n" or head[:8] == b"\x89HDF\r\n\x1a\n"


def _read_v73(source) -> dict[str, np.ndarray]:
    import h5py

    out: dict[str, np.ndarray] = {}
    with h5py.File(source, "r") as h5:
        for name, obj in h5.items():
            if not isinstance(obj, h5py.Dataset) or name.startswith("#"):
                continue
            a = obj[()]
            if a.dtype.names and {"real", "imag"} <= set(a.dtype.names):
                a = a["real"] + 1j * a["imag"]
            a = np.asarray(a)
            if a.dtype.kind not in "fciu":
                continue
            # MATLAB stores column-major: h5py sees the transposed array
            out[name] = a.T
    return out


def read_mat_variables(path: str | os.PathLike, *, max_bytes: int | str | None = None) -> dict[str, np.ndarray]:
    """Numeric variables of a ``.mat`` file (any version) as numpy arrays.

    Parameters
    ----------
    path : path-like
        The file (a pipe or FIFO is read whole; devices are refused).
    max_bytes : int or str, optional
        Input-size limit [bytes]; default ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB.
    """
    src = open_input(path, max_bytes=max_bytes)
    path_s = src.path
    v73 = _is_v73(src.head(520))
    source = io.BytesIO(src.data) if src.is_stream else path_s
    if v73:
        try:
            return _read_v73(source)
        except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
            raise FormatError(f"not a readable MATLAB v7.3 file: {exc}", path=path_s) from exc
    import scipy.io
    from scipy.io.matlab import MatReadError

    try:
        raw = scipy.io.loadmat(source, squeeze_me=False)
    except (MatReadError, ValueError, TypeError, OSError, NotImplementedError, EOFError, KeyError, IndexError,
            AssertionError, UnicodeDecodeError, OverflowError, MemoryError, zlib.error) as exc:
        raise FormatError(f"not a readable MATLAB file: {exc}", path=path_s) from exc
    return {
        k: np.asarray(v)
        for k, v in raw.items()
        if not k.startswith("__") and isinstance(v, np.ndarray) and v.dtype.kind in "fciu"
    }


def _pick(vars_: dict, key: str | None, names: Sequence[str], what: str, path: str) -> str | None:
    if key is not None:
        if key not in vars_:
            raise DataError(f"{path}: variable {key!r} not found (have {sorted(vars_)})")
        return key
    low = {k.lower(): k for k in vars_}
    for n in names:
        if n in low:
            return low[n]
    return None


def read_mat_frf(
    path: str | os.PathLike,
    *,
    f_key: str | None = None,
    data_key: str | None = None,
    coherence_key: str | None = None,
    kind: str = "accelerance",
    response: Sequence[str] | None = None,
    reference: Sequence[str] | None = None,
    scale: float = 1.0,
    max_bytes: int | str | None = None,
) -> FRF:
    """Read an FRF from a MATLAB file.

    Parameters
    ----------
    path : path-like
        ``.mat`` file (v5, v7 or v7.3).
    f_key, data_key, coherence_key : str, optional
        Variable names of the frequency vector [Hz], the complex FRF and the
        coherence; by default common names (``f``, ``freq``, ``H``, ``FRF``,
        ``coherence`` ...) are tried.
    kind : str
        FRF kind of the data.
    response, reference : sequence of str, optional
        DOF labels (default numbered scalar DOFs).
    scale : float
        Factor to SI units of ``kind`` [-].
    max_bytes : int or str, optional
        Input-size limit [bytes] (see :func:`read_mat_variables`).

    Returns
    -------
    FRF
        The data axis whose length equals the frequency count becomes the
        first axis; 2-D data are (n_f, n_out), 3-D (n_f, n_out, n_in) after
        moving that axis first.
    """
    src = open_input(path, max_bytes=max_bytes)
    path_s = src.path
    vars_ = read_mat_variables(src)
    fk = _pick(vars_, f_key, _F_NAMES, "frequency", path_s)
    hk = _pick(vars_, data_key, _H_NAMES, "FRF", path_s)
    if fk is None or hk is None:
        raise DataError(
            f"{path_s}: cannot find the frequency and FRF variables among {sorted(vars_)}; "
            "pass f_key= and data_key="
        )
    f = np.asarray(vars_[fk], dtype=float).reshape(-1)
    h = np.asarray(vars_[hk])
    axis = _f_axis(h, f.size, path_s, hk)
    h = np.moveaxis(h, axis, 0)
    if h.ndim == 1:
        h = h[:, None, None]
    elif h.ndim == 2:
        h = h[:, :, None]
    elif h.ndim != 3:
        raise DataError(f"{path_s}: FRF variable {hk!r} has {h.ndim} dimensions")
    ck = _pick(vars_, coherence_key, _COH_NAMES, "coherence", path_s)
    coh = None
    if ck is not None:
        c = np.asarray(vars_[ck])
        c = np.moveaxis(c, _f_axis(c, f.size, path_s, ck), 0).real.astype(float)
        coh = c.reshape(h.shape)
    n_out, n_in = h.shape[1], h.shape[2]
    resp = list(response) if response is not None else [f"{j + 1}+" for j in range(n_out)]
    ref = list(reference) if reference is not None else [f"{j + 1}+" for j in range(n_in)]
    meta: dict[str, Any] = {"source": path_s, "format": "mat", "variables": {"f": fk, "data": hk, "coherence": ck}}
    check_frequency_axis(f, path=path_s, what=f"variable {fk!r}: frequency")
    if coh is not None:
        try:
            check_coherence(coh, path=path_s)
        except InputDataError as exc:
            raise InputDataError(f"variable {ck!r}: {exc.reason}", path=path_s) from None
    try:
        return FRF(f, h.astype(complex) * float(scale), resp, ref, kind=kind, coherence=coh, metadata=meta)
    except DataError as exc:
        raise InputDataError(str(exc), path=path_s) from exc


def _f_axis(a: np.ndarray, n_f: int, path: str, key: str) -> int:
    axes = [i for i, s in enumerate(a.shape) if s == n_f]
    if not axes:
        raise DataError(f"{path}: variable {key!r} of shape {a.shape} has no axis of length n_f = {n_f}")
    return axes[0]
