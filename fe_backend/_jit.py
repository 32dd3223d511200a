"""The back end's kernels use the project's one set of Numba decorators (``rigidring._jit``)."""

from rigidring._jit import get_threads, njit_parallel, njit_serial, prange, set_threads

__all__ = ["njit_serial", "njit_parallel", "prange", "set_threads", "get_threads"]
