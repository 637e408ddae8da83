"""One BLAS thread around the many small products of the ML pole update.

The variable-projection fits of :mod:`ematk.modal.lsfd` and
:mod:`ematk.modal.selection` make hundreds of products of tall thin matrices
(``2 n_f x 4 n_modes`` by ``2 n_f x n_frf``).  OpenBLAS threads gain nothing
on such sizes, and on a shared, loaded machine they thrash: measured on the
2-core build machine under load 12, ``polymax`` on the three measured beam FRFs
(976 lines) took 21 s with numpy's default threads and 3.7 s with one.
:func:`small_blas` runs a function with numpy's bundled OpenBLAS set to one
thread (through its exported ``*_set_num_threads*`` symbol, found with
:mod:`ctypes`, the mechanism of ``threadpoolctl``) when its data argument
holds fewer than :data:`SMALL_BLAS_ELEMENTS` elements, and restores the count
afterwards; larger problems (e.g. 300 FRFs x 4097 lines) keep the threads.
Without such a library it does nothing.  (:mod:`ematk.update._blas` holds the
same mechanism for the model FRFs.)
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import glob
import os
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["one_blas_thread", "small_blas", "SMALL_BLAS_ELEMENTS"]

#: data arrays (FRF values) below this many elements are fitted with one BLAS thread [-]
SMALL_BLAS_ELEMENTS = 1 << 18


@functools.cache
def _openblas():
    """``(set, get)`` of numpy's OpenBLAS thread count, or None."""
    import numpy as np

    base = os.path.dirname(os.path.dirname(np.__file__))
    for path in sorted(glob.glob(os.path.join(base, "numpy.libs", "*openblas*"))):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for set_name, get_name in (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
                                   ("openblas_set_num_threads", "openblas_get_num_threads")):
            if hasattr(lib, set_name) and hasattr(lib, get_name):
                s, g = getattr(lib, set_name), getattr(lib, get_name)
                s.argtypes, s.restype, g.restype = [ctypes.c_int], None, ctypes.c_int
                return s, g
    return None


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with one OpenBLAS thread (numpy's), restoring the previous count."""
    fns = _openblas()
    if fns is None:
        yield
        return
    s, g = fns
    n = int(g())
    if n <= 1:
        yield
        return
    s(1)
    try:
        yield
    finally:
        s(n)


def small_blas(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Decorator: one BLAS thread while ``fn(a, data, ...)`` runs on a small ``data`` (2nd argument)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        data = args[1] if len(args) > 1 else None
        if getattr(data, "size", SMALL_BLAS_ELEMENTS) < SMALL_BLAS_ELEMENTS:
            with one_blas_thread():
                return fn(*args, **kwargs)
        return fn(*args, **kwargs)

    return wrapper
