"""Degree-of-freedom labels in the UFF convention.

A DOF is a node number, a direction and a sign, written ``"3Z+"`` (node 3,
+Z translation) or ``"12RX-"`` (node 12, minus rotation about X).  A scalar
DOF (sound pressure, a force cell without direction) has direction ``""`` and
is written ``"7"`` or ``"7+"``.

UFF datasets 58 and 55 store the direction as an integer code: 0 scalar,
1..6 = X, Y, Z, RX, RY, RZ, negative for the minus sense.

Examples
--------
>>> from ematk.dof import DOF
>>> d = DOF.parse("3Z+")
>>> d.node, d.direction, d.sign, d.uff_code
(3, 'Z', 1, 3)
>>> str(DOF.from_uff(101, -4))
'101RX-'
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import DataError

__all__ = ["DOF", "DIRECTIONS", "as_dofs"]

#: Direction names indexed by |UFF direction code|.
DIRECTIONS: tuple[str, ...] = ("", "X", "Y", "Z", "RX", "RY", "RZ")

_PATTERN = re.compile(r"^\s*(\d+)\s*(RX|RY|RZ|X|Y|Z)?\s*([+-])?\s*$", re.IGNORECASE)


@dataclass(frozen=True, order=True)
class DOF:
    """One measurement degree of freedom.

    Parameters
    ----------
    node : int
        Node (point) number [-], >= 0.
    direction : str
        One of ``""`` (scalar), ``"X"``, ``"Y"``, ``"Z"``, ``"RX"``, ``"RY"``, ``"RZ"``.
    sign : int
        +1 or -1: sense of the measurement axis relative to the direction.
    """

    node: int
    direction: str = "Z"
    sign: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.node, (int,)) or isinstance(self.node, bool) or self.node < 0:
            raise DataError(f"DOF node must be a non-negative integer, got {self.node!r}")
        direction = str(self.direction).upper()
        if direction not in DIRECTIONS:
            raise DataError(f"DOF direction must be one of {DIRECTIONS}, got {self.direction!r}")
        object.__setattr__(self, "direction", direction)
        if self.sign not in (1, -1):
            raise DataError(f"DOF sign must be +1 or -1, got {self.sign!r}")

    @classmethod
    def parse(cls, text: "str | DOF") -> "DOF":
        """Parse a label such as ``"3Z+"``, ``"3z"``, ``"12RX-"`` or ``"7"``.

        A missing sign means ``+``; a missing direction means scalar.
        """
        if isinstance(text, DOF):
            return text
        m = _PATTERN.match(str(text))
        if m is None:
            raise DataError(f"cannot parse DOF label {text!r} (expected e.g. '3Z+')")
        node, direction, sign = m.groups()
        return cls(int(node), (direction or "").upper(), -1 if sign == "-" else 1)

    @classmethod
    def from_uff(cls, node: int, code: int) -> "DOF":
        """Build from a UFF node number and signed direction code (0..6, negative = minus)."""
        code = int(code)
        if abs(code) >= len(DIRECTIONS):
            raise DataError(f"UFF direction code must be in -6..6, got {code}")
        return cls(int(node), DIRECTIONS[abs(code)], -1 if code < 0 else 1)

    @property
    def uff_code(self) -> int:
        """Signed UFF direction code (0 scalar, 1..6, negative for minus)."""
        return DIRECTIONS.index(self.direction) * self.sign

    def __str__(self) -> str:
        return f"{self.node}{self.direction}{'+' if self.sign > 0 else '-'}"


def as_dofs(labels, n: int | None = None, what: str = "DOF") -> tuple[DOF, ...]:
    """Convert a sequence of labels (str or DOF) to a tuple of :class:`DOF`.

    Parameters
    ----------
    labels : sequence of str or DOF, or a single str/DOF
        Labels to convert.
    n : int, optional
        Required number of labels; a mismatch raises :class:`~ematk.errors.DataError`.
    what : str
        Name used in error messages (e.g. ``"response"``).
    """
    if isinstance(labels, (str, DOF)):
        labels = [labels]
    out = tuple(DOF.parse(x) for x in labels)
    if n is not None and len(out) != n:
        raise DataError(f"{len(out)} {what} labels given for {n} {what} channels")
    return out
