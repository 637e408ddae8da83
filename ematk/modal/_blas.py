"""One BLAS thread around the estimators: the one implementation is :mod:`ematk._blas`."""

from __future__ import annotations

from .._blas import _all_openblas, _openblas, one_blas_thread, one_thread

__all__ = ["one_blas_thread", "one_thread", "_openblas", "_all_openblas"]
