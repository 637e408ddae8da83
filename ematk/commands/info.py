"""``ematk info FILE [--json]``: list the datasets of a lab file.

Reading goes through :func:`ematk.io.describe_file`; this module only formats.
"""

from __future__ import annotations

import argparse
import json

HELP = "list the datasets of a lab file (UFF, CSV, MAT, HDF5)"

_COLUMNS = ("#", "number", "function", "response", "reference", "n", "x_min", "x_max", "x_unit", "y_unit")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``ematk info``."""
    parser.add_argument("file", metavar="FILE", help="UFF (.uff/.unv), CSV/text, .mat or .h5 file")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    parser.add_argument(
        "--lenient",
        action="store_true",
        help="UFF: accept a declared point/byte count that disagrees with the data (use the data "
        "present, with a note) instead of failing with exit code 2 (the default)",
    )
    parser.add_argument(
        "--max-input-size",
        metavar="SIZE",
        default=None,
        help="refuse input files larger than SIZE (bytes, or e.g. 500M, 4G; default 2G or "
        "$EMATK_MAX_INPUT_BYTES)",
    )
    parser.epilog = (
        "Files that break their format are an error by default (exit code 2, message naming file, "
        "dataset and line).  A UFF file whose header declares more or fewer points than its data "
        "block holds can still be listed with --lenient (strict=False in ematk.io.read_uff)."
    )


def printable(text: str) -> str:
    """``text`` with control and format characters escaped (``\\x1b``), safe to print to a terminal.

    Labels and names come from the file: an ANSI escape sequence in a unit
    label must not reach the terminal as such.
    """
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _cell(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.6g}"
    return printable(str(v))


def format_table(summary: dict) -> str:
    """Human-readable table of :func:`ematk.io.describe_file` output."""
    rows = [[str(i)] + [_cell(d[c]) for c in _COLUMNS[1:]] for i, d in enumerate(summary["datasets"])]
    widths = [max(len(c), *(len(r[k]) for r in rows)) if rows else len(c) for k, c in enumerate(_COLUMNS)]
    lines = [f"{printable(summary['file'])}: {len(rows)} dataset(s)"]
    lines.append("  ".join(c.ljust(w) for c, w in zip(_COLUMNS, widths)).rstrip())
    for r in rows:
        lines.append("  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip())
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Print the summary; returns 0 (errors propagate as EmatkError, exit code 2).

    A point or byte count that disagrees with the data, a stray ``-1`` line
    or an invalid dataset number is an error (exit 2) unless ``--lenient``;
    notes (warnings) are printed once each, control characters escaped.
    """
    import warnings

    from ..io import describe_file

    max_bytes = getattr(args, "max_input_size", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        summary = describe_file(args.file, strict=not args.lenient, max_bytes=max_bytes)
    if args.json:
        print(json.dumps(summary, ensure_ascii=False))
    else:
        print(format_table(summary))
        for msg in dict.fromkeys(str(w.message) for w in caught):
            print(f"note: {printable(msg)}")
    return 0
