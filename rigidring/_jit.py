"""Numba decorators and environment switches for every compiled kernel of the project (rigidring, fe_backend, vehicle), in one place.

``RIGIDRING_NUMBA_CACHE=0`` turns the on-disk cache off; ``NUMBA_NUM_THREADS`` (Numba's own
switch) sets the thread count. Kernels use ``fastmath=False`` so that results are reproducible
and equal to the NumPy references in the tests.
"""

from __future__ import annotations

import os

import numba

__all__ = ["njit_serial", "njit_parallel", "njit_inline", "prange", "set_threads", "get_threads"]

CACHE = os.environ.get("RIGIDRING_NUMBA_CACHE", "1") != "0"

njit_serial = numba.njit(cache=CACHE, fastmath=False, nogil=True)
njit_parallel = numba.njit(parallel=True, cache=CACHE, fastmath=False, nogil=True)
# For small scalar helpers called from a hot kernel: inlined at the Numba IR level.
njit_inline = numba.njit(cache=CACHE, fastmath=False, nogil=True, inline="always")
prange = numba.prange


def set_threads(n: int) -> None:
    """Use ``n`` threads in parallel kernels (at most ``NUMBA_NUM_THREADS``)."""
    numba.set_num_threads(int(n))


def get_threads() -> int:
    return numba.get_num_threads()
