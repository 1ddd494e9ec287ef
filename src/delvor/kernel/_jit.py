"""The one place where numba options are set.

``jit`` compiles in nopython mode (``numba.njit``) with ``nogil`` and ``cache=True``. ``fastmath`` is never used: the exact
predicates rely on strict IEEE-754 rounding, and the rest of the kernel calls them.
"""

from __future__ import annotations

import numba

_OPTIONS = dict(nogil=True, cache=True, fastmath=False, error_model="numpy")


def jit(*args, **kwargs):
    """``numba.njit`` with delvor's options; usable bare (``@jit``) or with extra options."""
    options = {**_OPTIONS, **kwargs}
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return numba.njit(**options)(args[0])
    return numba.njit(*args, **options)
