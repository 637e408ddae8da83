"""File input/output: the only part of ematk that opens files.

* UFF (universal file format): :func:`read_uff` / :func:`write_uff` for
  datasets 58/58b, 55, 15, 2411, 18, 2420, 82, 151, 164 (records are
  :class:`UFFRecord`); :func:`read_frf_uff` / :func:`write_frf_uff` gather FRF
  and coherence datasets into one :class:`ematk.FRF`; :func:`modes_to_uff55`
  exports mode shapes.
* CSV / text: :func:`read_csv_frf` (FRFs), :func:`read_csv_coherence`
  (one real column per channel, e.g. coherence); MATLAB: :func:`read_mat_frf`.
* HDF5 project store: :func:`save_store`, :func:`load_store`, :func:`save`,
  :func:`load`, :func:`register_type`.
* :func:`read_frf` / :func:`write_frf` pick the format from the file suffix;
  :func:`describe_file` lists the datasets of a file (used by ``ematk info``).

Every writer is atomic (temporary file in the same folder, then rename);
:func:`atomic_write` / :func:`atomic_path` give the same to other writers
(the report) and :func:`check_not_input` refuses to overwrite an input file.
:func:`make_dir` creates an output folder (``mkdir -p``) and
:func:`file_size` reports a file's size; file-system failures of all these
are raised as :class:`ematk.errors.DataError` naming the path and the reason.
:func:`parse_unit` turns a unit label (``g``, ``m/s²``, ``lbf``, ...) into
its SI scale factor and dimensions.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import DataError
from ..frf import FRF
from ._atomic import atomic_path, atomic_write, check_not_input, file_size, make_dir, write_bytes, write_text
from ._units import UnitParseError, parse_unit
from .info import describe_file
from .mat import read_mat_frf, read_mat_variables
from .store import load, load_store, register_type, registered_types, save, save_store
from .text import CSVCoherence, read_csv_coherence, read_csv_frf
from .uff import FUNCTION_TYPES, SUPPORTED_DATASETS, UFFRecord, format_uff, read_uff, write_uff
from .uff_frf import frf_to_records, modes_to_uff55, read_frf_uff, records_to_frf, uff_scale, write_frf_uff

__all__ = [
    "UFFRecord",
    "read_uff",
    "write_uff",
    "format_uff",
    "FUNCTION_TYPES",
    "SUPPORTED_DATASETS",
    "read_frf",
    "write_frf",
    "read_frf_uff",
    "write_frf_uff",
    "records_to_frf",
    "frf_to_records",
    "modes_to_uff55",
    "uff_scale",
    "read_csv_frf",
    "read_csv_coherence",
    "CSVCoherence",
    "read_mat_frf",
    "read_mat_variables",
    "save_store",
    "load_store",
    "save",
    "load",
    "register_type",
    "registered_types",
    "describe_file",
    "file_format",
    "atomic_write",
    "atomic_path",
    "write_bytes",
    "write_text",
    "check_not_input",
    "make_dir",
    "file_size",
    "parse_unit",
    "UnitParseError",
]

_UFF_SUFFIXES = {".uff", ".unv", ".uf", ".bunv", ".ufb", ".buf"}
_TEXT_SUFFIXES = {".csv", ".txt", ".dat", ".tsv"}
_MAT_SUFFIXES = {".mat"}
_H5_SUFFIXES = {".h5", ".hdf5", ".hdf"}


def file_format(path: str | os.PathLike) -> str:
    """``"uff"``, ``"text"``, ``"mat"`` or ``"hdf5"`` from the suffix (then the content)."""
    suffix = Path(path).suffix.lower()
    if suffix in _UFF_SUFFIXES:
        return "uff"
    if suffix in _TEXT_SUFFIXES:
        return "text"
    if suffix in _MAT_SUFFIXES:
        return "mat"
    if suffix in _H5_SUFFIXES:
        return "hdf5"
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError:
        return "uff"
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
    reader.
    """
    fmt = file_format(path)
    if fmt == "uff":
        return read_frf_uff(path, **kwargs)
    if fmt == "text":
        return read_csv_frf(path, **kwargs)
    if fmt == "mat":
        return read_mat_frf(path, **kwargs)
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
