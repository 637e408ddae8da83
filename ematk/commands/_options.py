"""Bounds of the ematk command options: every number is checked before any work starts.

Options that size an allocation or a loop (mode counts, element counts,
model extras, seeds) get an integer range; every float option must be a
finite number (``nan`` and ``inf`` are refused) and, where it has one, lie in
its range.  Each command checks its parsed options with these helpers first
thing in ``run``: a bad value is a :class:`~ematk.errors.DataError`, i.e. one
line on stderr and exit 2, never a traceback or a giant allocation.
"""

from __future__ import annotations

from .._checks import check_number
from ..errors import DataError

__all__ = [
    "MAX_N_MODES",
    "MAX_N_ELEMENTS",
    "MAX_FIT_MODES",
    "MAX_EXTRA",
    "MAX_SEED",
    "MAX_F_HZ",
    "check_int",
    "check_float",
    "check_floats",
]

#: Largest number of beam modes ``ematk modes`` computes (about 4 s for the exact model; the
#: highest of 1000 modes of the paper's beam is at about 2.3 MHz).
MAX_N_MODES = 1000
#: Largest number of finite elements (5000 elements: about 2 s per solve).
MAX_N_ELEMENTS = 5000
#: Largest number of modes ``ematk fit`` identifies in a band.
MAX_FIT_MODES = 200
#: Largest number of extra (computational) modes of the RFP fits.
MAX_EXTRA = 50
#: Largest random seed (numpy's generators take any integer >= 0; 2**63 - 1 keeps it a C long).
MAX_SEED = 2**63 - 1
#: Largest frequency [Hz] an option may ask for (1 MHz: far above any modal test).
MAX_F_HZ = 1e6


def check_int(value: int | None, flag: str, lo: int, hi: int) -> int | None:
    """``value`` when ``lo <= value <= hi`` (None passes through), else :class:`DataError`.

    Parameters
    ----------
    value : int or None
        Parsed option value.
    flag : str
        Option name for the message, e.g. ``"--n-modes"``.
    lo, hi : int
        Inclusive bounds.
    """
    if value is None:
        return None
    if isinstance(value, bool) or int(value) != value or not lo <= int(value) <= hi:
        raise DataError(f"{flag} must be an integer in {lo}..{hi}, got {value!r}")
    return int(value)


def check_float(value: float | None, flag: str, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float | None:
    """``value`` when it is finite and in range (None passes through), else :class:`DataError`.

    The one range check of :func:`ematk._checks.check_number` (the library's checks use it too).
    """
    return check_number(value, flag, lo, hi, lo_open=lo_open, hi_open=hi_open, unit=unit)


def check_floats(values, flag: str, lo: float | None = None, hi: float | None = None,
                 **bounds) -> tuple[float, ...] | None:
    """:func:`check_float` on every item of a ``nargs`` option (None passes through)."""
    if values is None:
        return None
    return tuple(check_float(v, flag, lo, hi, **bounds) for v in values)


def add_input_options(parser) -> None:
    """``--lenient`` and ``--max-input-size``, as ``ematk info`` has them, for a command that reads a lab file."""
    parser.add_argument("--lenient", action="store_true",
                        help="UFF: use the data present when a declared point/byte count or a unit label disagrees "
                        "(a note names it) instead of failing with exit code 2 (the default)")
    parser.add_argument("--max-input-size", metavar="SIZE", default=None,
                        help="refuse input files larger than SIZE (bytes, or e.g. 500M, 4G; default 2G or "
                        "$EMATK_MAX_INPUT_BYTES)")


def input_kwargs(args) -> dict:
    """Reader keywords (``strict``, ``max_bytes``) from the options of :func:`add_input_options`."""
    from ..io._source import parse_size

    size = getattr(args, "max_input_size", None)
    return {"strict": not getattr(args, "lenient", False),
            "max_bytes": None if size is None else parse_size(size)}
