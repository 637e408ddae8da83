"""Parse unit labels found in lab files (``m/s²``, ``g/N``, ``(1/N)*(m/s^2)``, ``in/s/lbf`` ...).

A label is reduced to a scale factor to SI and a dimension vector of
(length, time, force) exponents, which is enough to tell receptance
(L F^-1), mobility (L T^-1 F^-1) and accelerance (L T^-2 F^-1) apart and to
convert g, mm, in, lbf ... to SI.
"""

from __future__ import annotations

import re

__all__ = ["parse_unit", "UnitParseError", "G0", "LBF", "KIND_DIMS", "kind_from_dims", "resolve_unit_label"]

G0 = 9.80665  #: standard gravity [m/s^2]
LBF = 4.4482216152605  #: pound-force [N]
INCH = 0.0254  #: inch [m]

# name -> (scale to SI, (L, T, F))
_UNITS: dict[str, tuple[float, tuple[int, int, int]]] = {
    "m": (1.0, (1, 0, 0)),
    "mm": (1e-3, (1, 0, 0)),
    "cm": (1e-2, (1, 0, 0)),
    "um": (1e-6, (1, 0, 0)),
    "µm": (1e-6, (1, 0, 0)),
    "μm": (1e-6, (1, 0, 0)),
    "km": (1e3, (1, 0, 0)),
    "in": (INCH, (1, 0, 0)),
    "inch": (INCH, (1, 0, 0)),
    "ft": (0.3048, (1, 0, 0)),
    "s": (1.0, (0, 1, 0)),
    "sec": (1.0, (0, 1, 0)),
    "ms": (1e-3, (0, 1, 0)),
    "hz": (1.0, (0, -1, 0)),
    "n": (1.0, (0, 0, 1)),
    "kn": (1e3, (0, 0, 1)),
    "mn": (1e-3, (0, 0, 1)),
    "lbf": (LBF, (0, 0, 1)),
    "lb": (LBF, (0, 0, 1)),
    "kgf": (G0, (0, 0, 1)),
    "g": (G0, (1, -2, 0)),
    "gn": (G0, (1, -2, 0)),
    "mg": (1e-3 * G0, (1, -2, 0)),  # milli-g (vibration use; a mass in mg would be meaningless here)
    "pa": (1.0, (-2, 0, 1)),
    "kpa": (1e3, (-2, 0, 1)),
    "kg": (1.0, (-1, 2, 1)),
    "rad": (1.0, (0, 0, 0)),
}
# case-sensitive spellings whose lower-case form would collide
_CASE = {"mN": "mn", "MN": None, "Mg": None, "MG": None, "G": "g", "N": "n", "Hz": "hz", "Pa": "pa", "kPa": "kpa", "kN": "kn"}

KIND_DIMS: dict[tuple[int, int, int], str] = {
    (1, 0, -1): "receptance",
    (1, -1, -1): "mobility",
    (1, -2, -1): "accelerance",
}

_TOKEN = re.compile(r"\s*(?:([A-Za-zµμ]+)|(\d+(?:\.\d*)?)|(\*\*|[*/^()·.])|(-))")


class UnitParseError(ValueError):
    """A unit label could not be parsed (internal; callers turn it into a DataError/None)."""


def _lookup(name: str) -> tuple[float, tuple[int, int, int]]:
    if name in _CASE:
        key = _CASE[name]
        if key is None:
            raise UnitParseError(f"ambiguous unit {name!r}")
        return _UNITS[key]
    if name == "M":
        raise UnitParseError("ambiguous unit 'M'")
    key = name.lower()
    if key not in _UNITS:
        raise UnitParseError(f"unknown unit {name!r}")
    return _UNITS[key]


def _tokens(label: str) -> list[tuple[str, str]]:
    s = label.replace("²", "^2").replace("³", "^3").replace("⁻", "-").replace("¹", "1")
    out = []
    pos = 0
    s = s.strip()
    while pos < len(s):
        m = _TOKEN.match(s, pos)
        if m is None or m.end() == pos:
            raise UnitParseError(f"unexpected character {s[pos]!r} in unit label {label!r}")
        name, num, op, minus = m.groups()
        if name:
            out.append(("name", name))
        elif num:
            out.append(("num", num))
        elif op:
            out.append(("op", "^" if op == "**" else "*" if op in "·." else op))
        elif minus:
            out.append(("op", "-"))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, tokens):
        self.t = tokens
        self.i = 0

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else (None, None)

    def take(self):
        tok = self.peek()
        self.i += 1
        return tok

    def expr(self):
        scale, dims = self.term()
        while True:
            kind, val = self.peek()
            if kind == "op" and val in "*/":
                self.take()
                s2, d2 = self.term()
                if val == "*":
                    scale, dims = scale * s2, tuple(a + b for a, b in zip(dims, d2))
                else:
                    scale, dims = scale / s2, tuple(a - b for a, b in zip(dims, d2))
            elif kind == "name" or (kind == "op" and val == "("):
                s2, d2 = self.term()  # implicit multiplication ("N m", "m s^-2")
                scale, dims = scale * s2, tuple(a + b for a, b in zip(dims, d2))
            else:
                return scale, dims

    def term(self):
        scale, dims = self.factor()
        kind, val = self.peek()
        exp = None
        if kind == "op" and val == "^":
            self.take()
            exp = self.signed_int()
        elif kind == "op" and val == "-":  # "s-2"
            exp = self.signed_int()
        elif kind == "num" and self.i > 0 and self.t[self.i - 1][0] == "name":  # "s2"
            exp = self.signed_int()
        if exp is not None:
            scale, dims = scale**exp, tuple(a * exp for a in dims)
        return scale, dims

    def signed_int(self) -> int:
        sign = 1
        kind, val = self.peek()
        if kind == "op" and val == "-":
            self.take()
            sign = -1
            kind, val = self.peek()
        if kind == "op" and val == "(":
            self.take()
            e = self.signed_int()
            if self.take() != ("op", ")"):
                raise UnitParseError("unbalanced parenthesis in exponent")
            return sign * e
        if kind != "num" or "." in val:
            raise UnitParseError("exponent must be an integer")
        self.take()
        return sign * int(val)

    def factor(self):
        kind, val = self.take()
        if kind == "name":
            return _lookup(val)
        if kind == "num":
            return float(val), (0, 0, 0)
        if kind == "op" and val == "(":
            r = self.expr()
            if self.take() != ("op", ")"):
                raise UnitParseError("unbalanced parenthesis")
            return r
        raise UnitParseError(f"unexpected token {val!r}")


def parse_unit(label: str) -> tuple[float, tuple[int, int, int]]:
    """Scale to SI and (length, time, force) exponents of a unit label.

    Parameters
    ----------
    label : str
        e.g. ``"m/s^2"``, ``"g"``, ``"(1/N)*(m/s²)"``, ``"in/s/lbf"``.

    Returns
    -------
    scale : float
        Multiply a value in ``label`` units by this to get SI [-].
    dims : tuple of int
        Exponents of length, time and force.

    Raises
    ------
    UnitParseError
        Unknown or malformed label (also for ``""`` and ``"NONE"``).
    """
    s = (label or "").strip()
    if not s or s.upper() == "NONE":
        raise UnitParseError("no unit label")
    p = _Parser(_tokens(s))
    result = p.expr()
    if p.i != len(p.t):
        raise UnitParseError(f"trailing tokens in unit label {label!r}")
    return result


def kind_from_dims(dims: tuple[int, int, int]) -> str | None:
    """FRF kind of a (length, time, force) dimension vector, or None."""
    return KIND_DIMS.get(tuple(dims))


def resolve_unit_label(
    label: str,
    allowed_dims,
    *,
    strict: bool = True,
    path: str | None = None,
    record: int | None = None,
    what: str = "unit label",
) -> tuple[float, tuple[int, int, int]] | None:
    """Scale to SI and dimensions of a unit label read from a file, refusing what cannot be used.

    Parameters
    ----------
    label : str
        The label as found in the file (e.g. a dataset-58 ordinate unit).
    allowed_dims : iterable of tuple of int
        The (length, time, force) dimension vectors the caller can use, e.g.
        ``{(1, -2, 0), (1, -1, 0), (1, 0, 0)}`` for a response record.
    strict : bool
        True: a label that is set but unknown (``g's``, ``V``) or of another
        dimension (``Pa`` for a response) raises :class:`ematk.io.InputDataError`
        naming the label, ``path`` and ``record``; False: a warning naming the
        label and the dataset, and None is returned (the caller falls back on
        the specific data types).
    path, record : optional
        File and dataset index for the message.
    what : str
        What the label describes, for the message.

    Returns
    -------
    (scale, dims) or None
        None for an empty or ``NONE`` label (nothing to check), or for a
        refused label in lenient mode.
    """
    import warnings

    from ._errors import InputDataError

    s = (label or "").strip()
    if not s or s.upper() == "NONE":
        return None
    allowed = {tuple(d) for d in allowed_dims}
    try:
        scale, dims = parse_unit(s)
    except UnitParseError as exc:
        problem = f"{what} {s!r}: {exc}"
    else:
        if dims in allowed:
            return scale, dims
        problem = f"{what} {s!r} has dimensions {dims} (length, time, force), not one of {sorted(allowed)}"
    if strict:
        raise InputDataError(
            f"{problem}; the scale to SI is unknown (fix the label or read with strict=False / --lenient "
            "to use the specific data types)",
            path=path,
            record=record,
        )
    where = f"{path}: dataset {record}" if path is not None else f"dataset {record}"
    warnings.warn(f"{where}: {problem}; using the specific data types instead", stacklevel=2)
    return None
