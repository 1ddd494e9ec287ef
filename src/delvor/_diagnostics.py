"""Which numba kernels a process has compiled or loaded (used by ``tests/test_startup.py`` and
``benchmarks/bench_startup.py``)."""

from __future__ import annotations

import sys

__all__ = ["delvor_dispatchers", "kernel_dispatchers"]


def kernel_dispatchers() -> dict[str, tuple[int, int, int]]:
    """Every numba dispatcher defined in a loaded ``delvor`` module that holds at least one signature.

    Returns ``{"kernel.insert.boundary_triangulation": (signatures, cache hits, cache misses), ...}``: a
    hit is a signature loaded from numba's on-disk cache, a miss one compiled in this process. Empty when
    numba was never imported. Callees compiled into a kernel loaded from the cache are not loaded
    themselves and do not appear.
    """
    found = {}
    for name, attr, obj in delvor_dispatchers():
        stats = obj.stats
        key = f"{name[len('delvor.'):]}.{attr}"
        found[key] = (len(obj.signatures), sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
    return found


def delvor_dispatchers():
    """``(module name, attribute, dispatcher)`` for every numba dispatcher defined in a loaded ``delvor``
    module that holds at least one signature (none when numba was never imported)."""
    if "numba" not in sys.modules:
        return
    from numba.core.registry import CPUDispatcher

    for name, module in list(sys.modules.items()):
        if module is None or not (name == "delvor" or name.startswith("delvor.")):
            continue
        for attr, obj in list(vars(module).items()):
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == name and obj.signatures:
                yield name, attr, obj
