"""Shared fixtures of the io tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from ematk_io_fixtures import DATA


@pytest.fixture(scope="session")
def pyuff_data() -> Path:
    """Folder of the third-party UFF files (``../shared/data/pyuff``)."""
    if not DATA.is_dir():
        raise FileNotFoundError(f"third-party test files not found at {DATA}")
    return DATA
