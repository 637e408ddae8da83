"""The switch between the compiled kernels (:mod:`.fast`) and their numpy reference.

``_USE_KERNELS = True``: the batched determinant, Newton, nodal-stiffness and
normalisation evaluations run in the numba kernels of :mod:`.fast` (imported,
and compiled or loaded from numba's on-disk cache, at first use: nothing is
compiled at import).  ``False``: the numpy reference functions alone, as the
equivalence tests do.  Every user reads the flag from this module at call time,
so ``ematk.beam.exact.switch._USE_KERNELS = False`` and (the package forwards the
assignment here) ``ematk.beam.exact._USE_KERNELS = False`` both take effect.
"""

from __future__ import annotations

import functools

#: Run the batched evaluations in the compiled kernels of :mod:`.fast` (True) or in
#: their numpy reference functions alone (False).  Read at call time (``switch._USE_KERNELS``).
_USE_KERNELS = True


@functools.cache
def _kern():
    """The kernel module :mod:`.fast` (imports numba on the first call)."""
    from . import fast

    return fast
