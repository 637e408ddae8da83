"""DOF labels: parsing, formatting and UFF direction codes."""

import pytest

from ematk import DOF, DataError
from ematk.dof import as_dofs


@pytest.mark.parametrize(
    "label, node, direction, sign, code, text",
    [
        ("3Z+", 3, "Z", 1, 3, "3Z+"),
        ("3z", 3, "Z", 1, 3, "3Z+"),
        ("12RX-", 12, "RX", -1, -4, "12RX-"),
        (" 7 ", 7, "", 1, 0, "7+"),
        ("101Y-", 101, "Y", -1, -2, "101Y-"),
        ("5RZ+", 5, "RZ", 1, 6, "5RZ+"),
    ],
)
def test_parse_format_and_uff_code(label, node, direction, sign, code, text):
    d = DOF.parse(label)
    assert (d.node, d.direction, d.sign, d.uff_code) == (node, direction, sign, code)
    assert str(d) == text
    assert DOF.from_uff(node, code) == d
    assert DOF.parse(str(d)) == d


@pytest.mark.parametrize("bad", ["", "Z3", "3Q+", "-3Z", "3Z++", "x"])
def test_bad_labels_raise_data_error(bad):
    with pytest.raises(DataError, match="DOF"):
        DOF.parse(bad)


def test_bad_uff_code():
    with pytest.raises(DataError):
        DOF.from_uff(1, 7)


def test_as_dofs_count_checked():
    assert as_dofs(["1Z+", "2Z-"], 2) == (DOF(1, "Z"), DOF(2, "Z", -1))
    with pytest.raises(DataError, match="3 response labels given for 2"):
        as_dofs(["1Z", "2Z", "3Z"], 2, "response")
