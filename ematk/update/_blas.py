"""One BLAS thread around the many tiny batched solves of the model FRFs.

``numpy.linalg.solve`` on a stack of small matrices (one per frequency line) gains
nothing from OpenBLAS threads, and on a shared, loaded machine the threads thrash:
measured on the 2-core build machine under load 11, one FE Timoshenko evaluation
at 460 lines took 150 s with the default threads and 4.4 s with one.
:func:`single_blas_thread` sets numpy's bundled OpenBLAS to one thread for the
duration of a block (through its exported ``*_set_num_threads*`` symbol, found
with :mod:`ctypes`; the same mechanism as ``threadpoolctl``) and restores it.
Without such a library it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import glob
import os
from collections.abc import Iterator

__all__ = ["single_blas_thread"]


@functools.cache
def _openblas():
    """``(set, get)`` of numpy's OpenBLAS, or None."""
    libs = _openblas_libs()
    return libs[0] if libs else None


@functools.cache
def _openblas_libs() -> tuple:
    """``(set, get)`` of every bundled OpenBLAS: numpy's (``numpy.linalg``) and scipy's (``scipy.linalg``)."""
    import numpy as np

    base = os.path.dirname(os.path.dirname(np.__file__))
    out = []
    for folder in ("numpy.libs", "scipy.libs"):
        for path in glob.glob(os.path.join(base, folder, "*openblas*")):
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
def single_blas_thread() -> Iterator[None]:
    """Run the block with one OpenBLAS thread (numpy's and scipy's), restoring the previous counts.

    scipy's own OpenBLAS (``scipy.linalg``: the FE law modes' generalised eigenproblems) thrashes
    as numpy's does: the report's structure modes of measurements/ took 11.1 s wall (21.8 s CPU)
    with two threads and 7.2 s with one (load 1.9).
    """
    libs = _openblas_libs()
    saved = [(s, int(g())) for s, g in libs]
    for s, n in saved:
        if n > 1:
            s(1)
    try:
        yield
    finally:
        for s, n in saved:
            if n > 1:
                s(n)
