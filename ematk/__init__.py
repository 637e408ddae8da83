"""ematk: experimental modal analysis and model updating.

Importers for lab FRF files, modal parameter estimation, the coupled
flexural-longitudinal beam model of Noll, Dreyer & Singh, model updating of
isolator stiffness and loss factor, and test-versus-model reports.

Importing ``ematk`` is cheap: submodules (``ematk.io``, ``ematk.modal``,
``ematk.beam``, ``ematk.update``, ``ematk.report``) load on first use and
matplotlib is imported only by ``ematk.report`` when a figure is made.
"""

from __future__ import annotations

import importlib
from typing import Any

from .dof import DOF
from .errors import DataError, EmatkError, FitError, FormatError, ModelError, UpdateError
from .frf import FRF

__version__ = "0.1.0"

__all__ = [
    "DOF",
    "FRF",
    "EmatkError",
    "FormatError",
    "DataError",
    "ModelError",
    "FitError",
    "UpdateError",
    "read_frf",
    "__version__",
]

_SUBMODULES = {"io", "modal", "beam", "update", "report", "acquire", "simulate", "cli"}


def read_frf(path, *args: Any, **kwargs: Any) -> FRF:
    """Read the FRFs of a lab file into one :class:`FRF` (see :func:`ematk.io.read_frf`)."""
    from .io import read_frf as _read_frf

    return _read_frf(path, *args, **kwargs)


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'ematk' has no attribute {name!r}")
