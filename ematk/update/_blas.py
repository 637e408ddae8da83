"""One BLAS thread around the model FRFs' batched tiny solves: the one implementation is :mod:`ematk._blas`."""

from __future__ import annotations

from .._blas import single_blas_thread

__all__ = ["single_blas_thread"]
