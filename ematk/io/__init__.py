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

Inputs
------
Every reader opens its file through :func:`open_input`: regular files,
pipes and FIFOs are read (a stream once, whole; a FIFO without a writer is
refused at once), devices, folders and sockets are refused, and inputs
larger than the size limit are refused before anything is read.  The limit
is the ``max_bytes=`` keyword of every reader (:func:`read_uff`,
:func:`read_frf`, :func:`read_csv_frf`, :func:`read_csv_coherence`,
:func:`read_mat_frf`, :func:`describe_file`; bytes or ``"500M"``/``"4G"``),
else the environment variable ``EMATK_MAX_INPUT_BYTES``, else 2 GiB
(:data:`DEFAULT_MAX_BYTES`); ``ematk info --max-input-size SIZE`` sets it on
the command line.  Bad data in a file (a negative or non-increasing
frequency axis, coherence outside [0, 1], an unknown unit label) raise
:class:`InputDataError`, a :class:`~ematk.errors.FormatError` naming the
file and dataset or line that is also a :class:`~ematk.errors.DataError`.

Modules
-------
``uff/`` (the UFF package: records, dataset58, datasets, reader, writer),
``uff_frf`` (UFF 58 records <-> :class:`ematk.FRF`, 55 mode shapes),
``text`` (CSV), ``mat`` (MATLAB), ``store`` (HDF5 project store),
``formats`` (format from suffix/content, :func:`read_frf`/:func:`write_frf`),
``info`` (:func:`describe_file`), ``_source`` (opening inputs, size limit),
``_atomic`` (atomic outputs, :func:`check_not_input`), ``_errors``
(:class:`InputDataError`, axis and coherence checks), ``_units`` (unit
labels), ``_fields`` / ``_fastfloat`` (fixed-width number parsing).
"""

from __future__ import annotations

from ._atomic import atomic_path, atomic_write, check_not_input, file_size, make_dir, write_bytes, write_text
from ._errors import InputDataError
from ._source import DEFAULT_MAX_BYTES, MAX_BYTES_ENV, Input, max_input_bytes, open_input, parse_size
from ._units import UnitParseError, parse_unit, resolve_unit_label
from .formats import file_format, read_frf, write_frf
from .geometry import (
    Geometry,
    geometry_from_nodes,
    geometry_from_records,
    read_frf_and_geometry,
    read_geometry,
)
from .info import describe_file
from .mat import read_mat_frf, read_mat_variables
from .store import load, load_store, register_type, registered_types, save, save_store
from .text import CSVCoherence, format_csv_frf, read_csv_coherence, read_csv_frf
from .uff import FUNCTION_TYPES, SUPPORTED_DATASETS, UFFRecord, format_uff, read_uff, write_uff
from .uff_frf import (
    UFFModes,
    frf_to_records,
    modes_to_uff55,
    modes_to_uff2414,
    read_frf_uff,
    read_modes_uff,
    records_to_frf,
    records_to_modes,
    uff_scale,
    write_frf_uff,
    write_modes_uff,
)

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
    "modes_to_uff2414",
    "UFFModes",
    "records_to_modes",
    "read_modes_uff",
    "write_modes_uff",
    "Geometry",
    "geometry_from_records",
    "geometry_from_nodes",
    "read_geometry",
    "read_frf_and_geometry",
    "uff_scale",
    "read_csv_frf",
    "read_csv_coherence",
    "CSVCoherence",
    "format_csv_frf",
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
    "resolve_unit_label",
    "open_input",
    "Input",
    "max_input_bytes",
    "parse_size",
    "DEFAULT_MAX_BYTES",
    "MAX_BYTES_ENV",
    "InputDataError",
]
