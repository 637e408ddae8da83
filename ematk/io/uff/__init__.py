"""Universal File Format (UFF / UNV) reader and writer.

Supported datasets
------------------
======  ==========================================================
58      function at nodal DOF, ASCII (time, spectra, FRF, coherence, PSD ...)
58b     the same with binary data: both byte orders, 4/8-byte, real/complex,
        even/uneven abscissa
55      data at nodes (mode shapes, operating shapes), real and complex
15      nodes (single precision)
2411    nodes (double precision)
18      coordinate systems (old)
2420    coordinate systems
82      trace lines
151     header
164     units
2412    elements (read and written)
2414    analysis results: mode shapes, responses at nodes / on elements
        (read and written; "data at points" is skipped)
2467    groups (read only)
2400    model header (read only)
1858    dataset 58 qualifiers (read only)
======  ==========================================================

The containers of the read-only datasets are described in
:mod:`ematk.io.uff.fe_datasets`.  Any other dataset is skipped with a
:class:`UFFSkipWarning` (a :class:`UserWarning`) naming its number and index
and carrying ``number``, ``index`` and ``reason``.  Everything that does not follow the format raises
:class:`ematk.errors.FormatError` naming the file, the dataset index, the line
or byte offset and what was wrong; nothing else escapes and no partial result
is returned.

Record type
-----------
:class:`UFFRecord` ``(number, header, x, y, data)``:

* ``number`` -- dataset number (58 for both 58 and 58b; ``header["binary"]``
  tells which).
* ``header`` -- decoded header fields.  For 58 the names follow the UFF
  record fields (and pyuff's names): ``id1`` .. ``id5``, ``func_type``,
  ``func_id``, ``ver_num``, ``load_case_id``, ``rsp_ent_name``, ``rsp_node``,
  ``rsp_dir``, ``ref_ent_name``, ``ref_node``, ``ref_dir``,
  ``ord_data_type`` (2 real single, 4 real double, 5 complex single,
  6 complex double), ``num_pts``, ``abscissa_spacing`` (1 even, 0 uneven),
  ``abscissa_min``, ``abscissa_inc``, ``z_axis_value`` and for each axis
  ``<axis>_spec_data_type``, ``<axis>_len_unit_exp``,
  ``<axis>_force_unit_exp``, ``<axis>_temp_unit_exp``, ``<axis>_axis_lab``,
  ``<axis>_axis_units_lab`` with ``<axis>`` in ``abscissa``, ``ordinate``,
  ``orddenom``, ``z_axis``; binary files add ``byte_ordering`` (1 little,
  2 big), ``fp_format``, ``n_ascii_lines``, ``n_bytes``.
* ``x`` / ``y`` -- for 58: abscissa (float64) and ordinate (float64 or
  complex128), ``None`` when read with ``headers_only=True``.
* ``data`` -- dict of arrays for the other datasets (e.g. ``node``, ``xyz``
  for 15/2411; ``node``, ``values`` for 55).

Examples
--------
>>> from ematk.io import read_uff                      # doctest: +SKIP
>>> recs = read_uff("measurements/hammer.uff")        # doctest: +SKIP
>>> [r.number for r in recs]                          # doctest: +SKIP
[151, 164, 15, 58, 58]

Modules
-------
:mod:`~ematk.io.uff.records` (record type, file-structure scanner),
:mod:`~ematk.io.uff.dataset58` (58 / 58b),
:mod:`~ematk.io.uff.datasets` (55, 15, 2411, 18, 2420, 82, 151, 164),
:mod:`~ematk.io.uff.fe_datasets` (read only: 2412 elements, 2414 analysis
results / mode shapes, 2467 groups, 2400 model header, 1858 qualifiers),
:mod:`~ematk.io.uff.reader` (dataset loop, :func:`read_uff`),
:mod:`~ematk.io.uff.writer` (:func:`format_uff`, :func:`write_uff`).
"""

from __future__ import annotations

from .dataset58 import (  # noqa: F401  (re-exported for older imports)
    _assemble_58,
    _fast_58_header,
    _parse_58_header,
    _read_58,
)
from .datasets import _55_NAMES, _parse_55, _parse_nodes  # noqa: F401
from .reader import _parse_uff, _skip_binary, read_uff  # noqa: F401
from .records import FUNCTION_TYPES, READ_DATASETS, SUPPORTED_DATASETS, UFFRecord, UFFSkipWarning, _Ctx  # noqa: F401
from .writer import _encode_58, _encode_other, format_uff, write_uff  # noqa: F401

__all__ = [
    "UFFRecord",
    "read_uff",
    "write_uff",
    "format_uff",
    "FUNCTION_TYPES",
    "SUPPORTED_DATASETS",
    "READ_DATASETS",
    "UFFSkipWarning",
]
