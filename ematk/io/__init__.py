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

from ._atomic import atomic_path, atomic_write, check_not_input, file_size, make_dir, write_bytes, write_text
from ._units import UnitParseError, parse_unit
from .formats import file_format, read_frf, write_frf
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
