"""One BLAS thread around many small products: the estimators (PolyMAX, the ML update) and the model FRFs.

The variable-projection fits of :mod:`ematk.modal.lsfd` and
:mod:`ematk.modal.selection` make hundreds of products of tall thin matrices
(``2 n_f x 4 n_modes`` by ``2 n_f x n_frf``).  OpenBLAS threads gain little
on such shapes, and on a shared, loaded machine they thrash.  Measured on the
2-core build machine (load 8-12 from other jobs), numpy's default threads
against one: ``polymax`` on the three measured beam FRFs (976 lines) 21 s
against 3.3 s; on 300 FRFs x 4097 lines 168 s against 3.5 s.
:func:`one_thread` runs a function with numpy's bundled OpenBLAS set to one
thread, and scipy's too (through the exported ``*_set_num_threads*`` symbols, found with
:mod:`ctypes`, the mechanism of ``threadpoolctl``) and restores the count
afterwards.  Without such a library it does nothing.  The model FRFs of the
identification (:mod:`ematk.update`) use it too: ``numpy.linalg.solve`` on a stack of
small matrices (one per frequency line) gains nothing from threads; under load 11 one FE
Timoshenko evaluation at 460 lines took 150 s with the default threads and 4.4 s with one.
``single_blas_thread`` is the name that code uses.  This module sits at the top of the
package so that neither :mod:`ematk.modal` nor :mod:`ematk.update` imports the other for it.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import glob
import os
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["one_blas_thread", "one_thread", "single_blas_thread"]


@functools.cache
def _openblas():
    """``(set, get)`` of numpy's OpenBLAS thread count, or None."""
    libs = _all_openblas()
    return libs[0] if libs else None


@functools.cache
def _all_openblas() -> tuple:
    """``(set, get)`` of every bundled OpenBLAS (numpy's and scipy's wheels each ship one)."""
    import numpy as np

    site = os.path.dirname(os.path.dirname(np.__file__))
    out = []
    for folder in ("numpy.libs", "scipy.libs"):
        for path in sorted(glob.glob(os.path.join(site, folder, "*openblas*"))):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for set_name, get_name in (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
                                       ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
                                       ("openblas_set_num_threads", "openblas_get_num_threads")):
                if hasattr(lib, set_name) and hasattr(lib, get_name):
                    s, g = getattr(lib, set_name), getattr(lib, get_name)
                    s.argtypes, s.restype, g.restype = [ctypes.c_int], None, ctypes.c_int
                    out.append((s, g))
                    break
    return tuple(out)


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with one thread in every bundled OpenBLAS, restoring the previous counts."""
    libs = [(s, int(g())) for s, g in _all_openblas()]
    libs = [(s, n) for s, n in libs if n > 1]
    for s, _ in libs:
        s(1)
    try:
        yield
    finally:
        for s, n in libs:
            s(n)


def one_thread(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Decorator: run ``fn`` with one OpenBLAS thread (:func:`one_blas_thread`)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with one_blas_thread():
            return fn(*args, **kwargs)

    return wrapper


#: The name the identification's model FRFs use (:mod:`ematk.update`).
single_blas_thread = one_blas_thread
