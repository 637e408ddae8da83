"""Vectorised, correctly rounded parsing of fixed-layout Fortran ``E`` fields.

Universal files write every value of a block with the same ``printf``-style
format (``E13.5``, ``E20.12``): the sign, the digits, the decimal point and
the exponent sit in the same columns of every field.  :func:`parse_strided`
uses that: it learns the layout from the first field, then checks and
converts the digits of *all* fields at once with numpy views of the raw
bytes at fixed offsets (eight digits per 64-bit word, the SWAR technique of
fast JSON parsers).  The value is built as ``(-1)^s * M * 10^k`` from the
integer mantissa ``M`` (at most 15 digits, exact in float64) and
``k = exponent - fraction digits``; for ``|k| <= 22`` the power of ten is
exact as well, so one IEEE multiplication or division gives the correctly
rounded result -- bit for bit what ``float(text)`` returns (Clinger's fast
path).  Fields that do not fit the layout or the fast path are reported in
the ``ok`` mask and left to an exact fallback.
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["parse_strided"]

_LAYOUT = re.compile(rb"^( *)([+-]?)(\d+)(?:\.(\d*))?([EeDd])([+-])(\d{1,3})$")
_POW10 = 10.0 ** np.arange(23)
# tables indexed by k + _K0 for every k = exponent - fraction digits a field can hold
# (3-digit exponents, <= 15 fraction digits): multiply by 10^k (0 <= k <= 22) or divide
# by 10^-k (-22 <= k < 0) -- both exact; _KOK is False outside that fast-path range.
_K0 = 1100
_kk = np.arange(2 * _K0 + 1) - _K0
_KOK = np.abs(_kk) <= 22
_KMUL = np.where((_kk >= 0) & _KOK, 10.0 ** np.clip(_kk, 0, 22), 1.0)
_KDIV = np.where((_kk < 0) & _KOK, 10.0 ** np.clip(-_kk, 0, 22), 1.0)
del _kk
_U8 = np.uint64


def _view(buf: bytes, dtype, offset: int, shape: tuple[int, int], strides: tuple[int, int]) -> np.ndarray:
    """The words of type ``dtype`` at ``offset`` of every field, gathered into a contiguous array.

    numpy's loops over strided, unaligned views are an order of magnitude
    slower than over contiguous arrays, and most words feed several
    operations, so they are gathered once.
    """
    return np.ascontiguousarray(np.ndarray(shape, dtype=dtype, buffer=buf, offset=offset, strides=strides))


def _run(buf, off: int, length: int, shape, strides) -> tuple[np.ndarray, np.ndarray]:
    """Integer value of a run of ``length`` ASCII digits at byte ``off`` of every field.

    Eight digits per 64-bit word, four per 32-bit, two per 16-bit word (SWAR);
    returns the uint64 values and the mask of runs made of digits only.
    """
    val = ok = None
    pos = off
    left = length
    while left:
        if left >= 8:
            v = _view(buf, "<u8", pos, shape, strides)
            t = ((v & _U8(0xF0F0F0F0F0F0F0F0)) | (((v + _U8(0x0606060606060606)) & _U8(0xF0F0F0F0F0F0F0F0)) >> _U8(4))) == _U8(0x3333333333333333)
            x = ((v & _U8(0x0F0F0F0F0F0F0F0F)) * _U8(2561)) >> _U8(8)
            x = ((x & _U8(0x00FF00FF00FF00FF)) * _U8(6553601)) >> _U8(16)
            x = ((x & _U8(0x0000FFFF0000FFFF)) * _U8(42949672960001)) >> _U8(32)
            n = 8
        elif left >= 4:
            v = _view(buf, "<u4", pos, shape, strides)
            t = ((v & np.uint32(0xF0F0F0F0)) | (((v + np.uint32(0x06060606)) & np.uint32(0xF0F0F0F0)) >> np.uint32(4))) == np.uint32(0x33333333)
            x = ((v & np.uint32(0x0F0F0F0F)) * np.uint32(2561)) >> np.uint32(8)
            x = ((x & np.uint32(0x00FF00FF)) * np.uint32(6553601)) >> np.uint32(16)
            x &= np.uint32(0xFFFF)
            n = 4
        elif left >= 2:
            v = _view(buf, "<u2", pos, shape, strides)
            t = ((v & np.uint16(0xF0F0)) | (((v + np.uint16(0x0606)) & np.uint16(0xF0F0)) >> np.uint16(4))) == np.uint16(0x3333)
            x = (v & np.uint16(0x0F)) * np.uint16(10) + ((v >> np.uint16(8)) & np.uint16(0x0F))
            n = 2
        else:
            x = _view(buf, "u1", pos, shape, strides) - np.uint8(48)
            t = x <= 9
            n = 1
        if val is None:
            val, ok = x.astype(np.uint64), t
        else:
            val *= _U8(10**n)
            val += x
            ok &= t
        pos += n
        left -= n
    return val, ok


def parse_strided(
    buf: bytes, offset: int, shape: tuple[int, int], strides: tuple[int, int], width: int
) -> tuple[np.ndarray, np.ndarray] | None:
    """Parse fixed-layout fields laid out in ``buf`` on a 2-D byte grid.

    Parameters
    ----------
    buf : bytes or mmap
        Raw text (any object with the buffer protocol).
    offset : int
        Byte offset of the first field.
    shape : (int, int)
        Grid of fields, e.g. (fields per line, lines): numpy's inner loops run
        over the last axis, so put the long one last.
    strides : (int, int)
        Byte distance between neighbours along each grid axis.
    width : int
        Field width [characters].

    Returns
    -------
    (values, ok) or None
        float64 values and a bool mask of the fields converted exactly by the
        fast path; None when the first field has no usable layout.
    """
    first = bytes(buf[offset : offset + width])
    m = _LAYOUT.match(first)
    if m is None:
        return None
    spaces, sign, idig, fdig, _e, _es, edig = m.groups()
    has_dot = m.group(4) is not None
    fdig = fdig or b""
    p = len(spaces)
    if sign:
        sign_col, d0 = p, p + 1
    else:
        sign_col, d0 = (p - 1 if p >= 1 else None), p
    n_int, n_frac, n_exp = len(idig), len(fdig), len(edig)
    if n_int + n_frac > 15:
        return None
    dot_col = d0 + n_int if has_dot else None
    e_col = d0 + n_int + (1 + n_frac if has_dot else 0)
    es_col = e_col + 1
    if es_col + 1 + n_exp != width:
        return None

    def u1(col: int) -> np.ndarray:
        return _view(buf, "u1", offset + col, shape, strides)

    def u2(col: int) -> np.ndarray:
        return _view(buf, "<u2", offset + col, shape, strides)

    lead_end = sign_col if sign_col is not None else d0
    neg = None
    ok = None

    def both(mask):
        nonlocal ok
        if ok is None:
            ok = mask
        else:
            ok &= mask

    if sign_col is not None and sign_col >= 1 and d0 == sign_col + 1 and n_int == 1 and has_dot:
        # the common head " -d." in one 32-bit word: blank, sign or blank, digit, point
        for j in range(sign_col - 1):
            both(u1(j) == 32)
        w = _view(buf, "<u4", offset + sign_col - 1, shape, strides)
        both((w & np.uint32(0xFF0000FF)) == np.uint32(0x2E000020))
        sg = (w >> np.uint32(8)) & np.uint32(0xFF)
        neg = sg == 0x2D
        ok &= neg | (sg == 0x20) | (sg == 0x2B)
        d = ((w >> np.uint32(16)) & np.uint32(0xFF)) - np.uint32(48)
        ok &= d <= 9
        mant = d.astype(np.uint64)
    else:
        if sign_col is not None and sign_col >= 1:
            # the last leading blank and the sign in one 16-bit word: "  ", " -" or " +"
            for j in range(lead_end - 1):
                both(u1(j) == 32)
            v = u2(sign_col - 1)
            neg = v == 0x2D20
            both(neg | (v == 0x2020) | (v == 0x2B20))
        else:
            for j in range(lead_end):
                both(u1(j) == 32)
            if sign_col is not None:
                c = u1(sign_col)
                neg = c == 45
                both(neg | (c == 32) | (c == 43))
        mant, ok_i = _run(buf, offset + d0, n_int, shape, strides)
        both(ok_i)
        if has_dot:
            ok &= u1(dot_col) == 46
    if has_dot and n_frac:
        frac, ok_f = _run(buf, offset + dot_col + 1, n_frac, shape, strides)
        ok &= ok_f
        mant *= _U8(10**n_frac)
        mant += frac
    if n_exp == 2:
        # the common tail "E+dd" in one 32-bit word
        w = _view(buf, "<u4", offset + e_col, shape, strides)
        ok &= (w & np.uint32(0xDF)) == np.uint32(0x45)
        es = (w >> np.uint32(8)) & np.uint32(0xFF)
        eneg = es == 0x2D
        ok &= eneg | (es == 0x2B)
        dd = w >> np.uint32(16)
        ok &= ((dd & np.uint32(0xF0F0)) | (((dd + np.uint32(0x0606)) & np.uint32(0xF0F0)) >> np.uint32(4))) == np.uint32(0x3333)
        ex = (dd & np.uint32(0x0F)) * np.uint32(10) + ((dd >> np.uint32(8)) & np.uint32(0x0F))
    else:
        # exponent letter and sign in one 16-bit word: "E+", "E-", "e+", "e-"
        v = u2(e_col) | np.uint16(0x0020)
        eneg = v == 0x2D65
        ok &= eneg | (v == 0x2B65)
        ex, ok_e = _run(buf, offset + es_col + 1, n_exp, shape, strides)
        ok &= ok_e
        np.minimum(ex, _U8(999), out=ex)  # non-digits make garbage (flagged above): keep indices valid
    # power of ten by table lookup: index = signed exponent - fraction digits + _K0
    k = ex.astype(np.int32)
    np.negative(k, out=k, where=eneg)
    k += _K0 - n_frac
    ok &= _KOK[k]
    mf = mant.astype(np.float64)
    mf *= _KMUL[k]  # exactly one of the two factors differs from 1
    mf /= _KDIV[k]
    if neg is not None:
        np.negative(mf, out=mf, where=neg)
    return mf, ok
