"""The vectorised fixed-width parser gives exactly what Python's float() gives."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.errors import FormatError
from ematk.io._fields import parse_fixed


def _raise(msg, li=None):
    raise FormatError(msg, line=None if li is None else li + 1)


def _values(seed=0, n=20000):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal(n) * 10.0 ** rng.integers(-40, 40, n)
    return np.concatenate([v, [0.0, -0.0, 1.0, -1.0, 1e22, 1e-22, 9.999999999999e99, 5e-324, 1e-100, -3e150]])


@pytest.mark.parametrize("fmt,width,k", [("13.5E", 13, 6), ("20.12E", 20, 4), ("20.11e", 20, 4), ("13.6e", 13, 6),
                                         ("25.16E", 25, 3)])
@pytest.mark.parametrize("eol", [b"\n", b"\r\n"])
def test_bit_exact_against_python_float(fmt, width, k, eol):
    v = _values()
    toks = [format(x, fmt) for x in v]
    toks = [t if len(t) == width else t[len(t) - width:] if t.startswith(" ") else None for t in toks]
    keep = [i for i, t in enumerate(toks) if t is not None and len(t) == width]
    toks = [toks[i] for i in keep]
    lines = ["".join(toks[i : i + k]) for i in range(0, len(toks), k)]
    text = eol.join(s.encode() for s in lines)
    got = parse_fixed(text, [width] * k, len(toks), _raise)
    ref = np.array([float(t) for t in toks])
    assert np.array_equal(got, ref)
    assert np.array_equal(np.signbit(got), np.signbit(ref))


def test_mixed_widths_and_fortran_d():
    x = np.array([1.5, 2.25, 3.125])
    y = np.array([-1.234567890123e-5, 2.0e30, -0.0])
    pairs = [f"{a:13.5E}{b:20.12E}".replace("E", "D") for a, b in zip(x, y)]
    lines = [pairs[0] + pairs[1], pairs[2]]
    got = parse_fixed("\n".join(lines).encode(), [13, 20, 13, 20], 6, _raise)
    np.testing.assert_array_equal(got, np.ravel(np.c_[x, y]))


def test_irregular_tokens_fall_back_exactly():
    toks = [" 1.0E+00     ", "        2.5E1", "-3           ", "  4.00000E+00", " .5          ", "  6.00000E-01"]
    got = parse_fixed("".join(toks).encode(), [13] * 6, 6, _raise)
    np.testing.assert_array_equal(got, [1.0, 25.0, -3.0, 4.0, 0.5, 0.6])


@pytest.mark.parametrize("bad", ["  1.00000E+0x", "  1.000-0E+00", "             ", "  nan        ", " -inf        ",
                                 "  1.00000E+00 2", " 1.00000 E+00"])
def test_bad_tokens_raise_with_line(bad):
    good = "  1.00000E+00" * 6
    text = "\n".join([good, good, (bad + "  1.00000E+00" * 6)[:78], good]).encode()
    with pytest.raises(FormatError) as exc:
        parse_fixed(text, [13] * 6, 24, _raise)
    assert exc.value.line == 3


@pytest.mark.parametrize("first", [" 1.00000E+000", "-1.00000E-100", " 1.0000E+0", "      1.5E+00"])
@pytest.mark.parametrize("bad", [" 1.00000E+9x9", " 1.00000E+\xff\xff\xff", "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff",
                                 " 9.99999E+999", "-1.00000E-999"])
def test_garbage_after_an_unusual_first_field(first, bad):
    text = (first + bad).encode("latin-1")
    # Only a 13-character first field keeps the second field aligned; of the second fields only the
    # underflow is a number (float() reads it as -0.0); garbage and overflow (inf) are refused.
    if len(first) == 13 and bad == "-1.00000E-999":
        got = parse_fixed(text, [13] * 2, 2, _raise)
        np.testing.assert_array_equal(got, [float(first), float(bad)])
        assert np.signbit(got[1])
    else:
        with pytest.raises(FormatError):
            parse_fixed(text, [13] * 2, 2, _raise)
