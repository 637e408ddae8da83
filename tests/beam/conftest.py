"""Shared fixtures of the beam tests (session-cached exact solutions)."""

from __future__ import annotations

import pytest

from ematk.beam import Beam, exact_modes, ideal_setup, paper_setup


@pytest.fixture(scope="session")
def paper_beam() -> Beam:
    return Beam.paper()


@pytest.fixture(scope="session")
def table2_system():
    return paper_setup(34.0, 7.2, 0.1, theta_deg=45.0)


@pytest.fixture(scope="session")
def table2_modes(table2_system):
    return exact_modes(table2_system, n_modes=10)


@pytest.fixture(scope="session")
def ideal_modes():
    """Exact modes of the ideal end conditions of Table 3 below 6 kHz (zeros included)."""
    return {ends: exact_modes(ideal_setup(ends), f_max=6000.0) for ends in ("free", "pinned", "roller")}
