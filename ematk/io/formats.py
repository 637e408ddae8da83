"""Pick the reader or writer of a lab file from its suffix (then its content).

:func:`file_format` names the format, :func:`read_frf` / :func:`write_frf`
dispatch to the UFF, CSV/text, MATLAB and HDF5-store readers and writers.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import DataError, FormatError
from ..frf import FRF
from ._source import open_input
from .mat import read_mat_frf
from .store import load_store, save_store
from .text import read_csv_frf
from .uff_frf import read_frf_uff, write_frf_uff

__all__ = ["file_format", "read_frf", "write_frf"]

_UFF_SUFFIXES = {".uff", ".unv", ".uf", ".bunv", ".ufb", ".buf"}
_TEXT_SUFFIXES = {".csv", ".txt", ".dat", ".tsv"}
_MAT_SUFFIXES = {".mat"}
_H5_SUFFIXES = {".h5", ".hdf5", ".hdf"}


def file_format(path: str | os.PathLike) -> str:
    """``"uff"``, ``"text"``, ``"mat"`` or ``"hdf5"`` from the suffix (then the content).

    The content is sniffed from the first 512 bytes without consuming a
    pipe or FIFO: its content is held (see :func:`ematk.io.open_input`) and
    the reader called next gets the same bytes.
    """
    suffix = Path(os.fspath(path)).suffix.lower()
    if suffix in _UFF_SUFFIXES:
        return "uff"
    if suffix in _TEXT_SUFFIXES:
        return "text"
    if suffix in _MAT_SUFFIXES:
        return "mat"
    if suffix in _H5_SUFFIXES:
        return "hdf5"
    try:
        head = open_input(path).head(512)
    except FormatError:
        return "uff"  # the reader reports the problem
    if head.startswith(b"\x89HDF"):
        return "hdf5"
    if head.startswith(b"MATLAB"):
        return "mat"
    if head.lstrip(b" \r\n").startswith(b"-1"):
        return "uff"
    return "text"


def read_frf(path: str | os.PathLike, **kwargs: Any) -> FRF:
    """Read the FRFs of a lab file into one :class:`ematk.FRF`.

    The format follows the suffix: ``.uff``/``.unv`` (:func:`read_frf_uff`),
    ``.csv``/``.txt`` (:func:`read_csv_frf`), ``.mat`` (:func:`read_mat_frf`),
    ``.h5`` (the one FRF of a project store).  Keyword arguments go to that
    reader; ``max_bytes=`` (input-size limit [bytes], default
    ``$EMATK_MAX_INPUT_BYTES`` or 2 GiB) applies to every format; ``strict=False``
    (``--lenient``) reads a UFF file whose declared counts or labels disagree with its
    data, with a warning (other formats ignore it).  Pipes and
    FIFOs are read whole; devices are refused (:func:`ematk.io.open_input`).
    """
    max_bytes = kwargs.pop("max_bytes", None)
    strict = kwargs.pop("strict", True)  # UFF only: the other formats have no lenient reading
    src = open_input(path, max_bytes=max_bytes)
    fmt = file_format(src)
    if fmt == "uff":
        return read_frf_uff(src, strict=strict, **kwargs)
    if fmt == "text":
        return read_csv_frf(src, **kwargs)
    if fmt == "mat":
        return read_mat_frf(src, **kwargs)
    if src.is_stream:
        raise FormatError("an HDF5 store cannot be read from a pipe; save it to a file first", path=src.path)
    items = load_store(path)
    name = kwargs.get("name")
    frfs = {k: v for k, v in items.items() if isinstance(v, FRF)}
    if name is not None:
        if name not in frfs:
            raise DataError(f"{os.fspath(path)}: no FRF named {name!r} (have {sorted(frfs)})")
        return frfs[name]
    if len(frfs) != 1:
        raise DataError(f"{os.fspath(path)}: {len(frfs)} FRFs in the store {sorted(frfs)}; pass name=")
    return next(iter(frfs.values()))


def write_frf(path: str | os.PathLike, frf: FRF, **kwargs: Any) -> None:
    """Write an FRF: UFF for ``.uff``/``.unv`` (:func:`write_frf_uff`), else the HDF5 store."""
    fmt = Path(path).suffix.lower()
    if fmt in _UFF_SUFFIXES:
        write_frf_uff(path, frf, **kwargs)
    elif fmt in _H5_SUFFIXES:
        save_store(path, {kwargs.pop("name", "frf"): frf}, **kwargs)
    else:
        raise DataError(f"cannot write FRFs to {fmt!r} files (use .uff, .unv or .h5)")
