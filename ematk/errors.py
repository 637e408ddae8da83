"""Exception hierarchy of ematk.

Every error that ematk raises on purpose derives from :class:`EmatkError`, so a
caller (or the CLI) can catch one type and print its message without a
traceback.
"""

from __future__ import annotations

__all__ = [
    "EmatkError",
    "FormatError",
    "DataError",
    "ModelError",
    "FitError",
    "UpdateError",
    "EmatkWarning",
    "ModelWarning",
]


class EmatkError(Exception):
    """Base class of every exception that ematk raises deliberately."""


class FormatError(EmatkError, ValueError):
    """A file does not follow its format.

    The message names the file, the dataset/record index and the line or byte
    offset where the problem was found, and what was wrong.

    Parameters
    ----------
    message : str
        What was wrong.
    path : str or None
        File name (or ``"<buffer>"``).
    record : int or None
        Zero-based index of the dataset/record in the file.
    line : int or None
        One-based line number in the file.
    offset : int or None
        Zero-based byte offset in the file.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | None = None,
        record: int | None = None,
        line: int | None = None,
        offset: int | None = None,
    ) -> None:
        self.path = path
        self.record = record
        self.line = line
        self.offset = offset
        self.reason = message
        where = []
        if path is not None:
            where.append(str(path))
        if record is not None:
            where.append(f"dataset {record}")
        if line is not None:
            where.append(f"line {line}")
        if offset is not None:
            where.append(f"byte {offset}")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class DataError(EmatkError, ValueError):
    """Arrays or labels given to a function are inconsistent (shapes, units, DOFs)."""


class ModelError(EmatkError, ValueError):
    """A physical model was given invalid parameters or could not be solved."""


class FitError(EmatkError, RuntimeError):
    """A modal parameter estimation failed or was given an unusable band/data."""


class UpdateError(EmatkError, RuntimeError):
    """A model-updating run could not be set up or did not converge."""


class EmatkWarning(UserWarning):
    """Base class of the warnings ematk issues (results that need a second look)."""


class ModelWarning(EmatkWarning):
    """A model result could not be verified (e.g. an eigen-solution whose completeness count failed)."""
