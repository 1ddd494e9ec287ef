"""The one place where numba options are set.

``jit`` compiles in nopython mode (``numba.njit``) with ``nogil`` and ``cache=True``. ``fastmath`` is
never used: the exact predicates rely on strict IEEE-754 rounding, and the rest of the kernel calls them.

numba's on-disk cache checks only the timestamp of the file that holds a function, not of the files
holding the functions it calls: after an edit of ``predicates.py`` a cached ``insert.py`` kernel would
keep the old predicates inlined. So the cache is keyed on the kernel as a whole: a digest of every
kernel source file is kept beside the cache, and when it changes the kernel's cache files are removed
before anything is compiled or loaded. numba keeps them in ``__pycache__`` beside the sources, or, with
``NUMBA_CACHE_DIR`` set, in the subfolder of that directory it names after the source folder
(``kernel_<sha1 of the folder's path>``); the digest is kept in that folder too.

numba compiles a jitted callee once per argument type, and an integer or boolean constant passed from
jitted code is typed as a literal (``Literal[int](0)``): ``f(x, 0)``, ``f(x, 1)`` and ``f(x, i)`` are three
compilations of ``f``, each copied into every kernel that calls it. A variable first set to a constant
(``t = 0`` before a loop) triggers one for the constant as well. Where that would compile a callee
twice, kernels pass the value as ``np.int64(...)`` / ``np.bool_(...)``.

A call from one compiled function to another that LLVM does not inline passes each array argument as
all its fields (pointer, sizes, strides: nine values for a 2-D array), which costs more than the work of
small helpers that take many arrays. Where LLVM does not inline such a helper by itself and the time
shows, numba inlines it (``inline="always"``): ``try_node`` and ``target_size`` in the insertion loop,
``flip`` and ``is_locally_delaunay`` in the Lawson pass, ``star`` and the shape-cache helpers in the
smoothing pass. Every other helper is a plain call (LLVM inlines the small ones, ``_push``,
``chain_is_star``, the side and slot helpers, at no compilation cost); ``size_at`` (the background
interpolation, 2 s of compilation when inlined at its two places) is a call behind an in-place read of a
constant size, and the larger ones with several callers (``walk``, ``remeshing_block``,
``boundary_chain``, ``fan``) stay calls, since numba's inlining copies a callee into every caller and
lengthens the compilation from an empty cache. For the same reason the exact predicates ``orient2d``
and ``incircle`` (scalar arguments only, a call costs little) are left to LLVM, which inlines their
filtered fast path anyway. Their exact stages are not compiled into any kernel at all: they are C
functions compiled once and called by name (:func:`c_entry`).

Helpers that only other kernels call are compiled without numba's Python entry point
(``jit(internal=True)``, :class:`CompiledOnly`); tests call them through :func:`python_callable`.

numba's CPU target, when it is first set up, probes for BLAS by importing ``scipy.linalg`` (about a fifth of
a fresh process's start-up); the kernel never calls BLAS, so that probe is answered without the import
(:func:`_set_up_numba_without_blas_import`).
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.util
import os
import sys
import threading
from pathlib import Path

import llvmlite.binding
import numba
from numba.core import types
from numba.core.registry import CPUDispatcher


def _set_up_numba_without_blas_import() -> None:
    """Import ``numba.np.arraymath`` (which the CPU target imports when first set up) without ``scipy.linalg``.

    At its import the module sets ``_HAVE_BLAS`` by importing ``scipy.linalg.cython_blas`` (0.2 to 0.3 s,
    for ``np.cov`` and ``np.corrcoef`` only). Here that import is declined for the importing thread while
    the module loads, and the flag is then set to what the probe finds when it succeeds: whether
    ``scipy.linalg`` is installed, looked up without being imported. Every function that does use BLAS
    (``np.dot``, ``np.linalg``, the BLAS branch of ``np.cov``) calls numba's own ``ensure_blas()`` when it
    is compiled, which imports it then. Nothing is done when the module, or ``scipy.linalg``, is already
    imported, or when numba no longer has the flag.
    """
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    owner = threading.get_ident()

    class _DeclineScipyLinalg(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if threading.get_ident() == owner and (name == "scipy.linalg" or name.startswith("scipy.linalg.")):
                raise ImportError(f"{name}: not imported while numba's CPU target is set up")
            # any other module: not this finder's (None), the next finder looks

    finder = _DeclineScipyLinalg()
    sys.meta_path.insert(0, finder)
    try:
        from numba.np import arraymath
    finally:
        sys.meta_path.remove(finder)
    if hasattr(arraymath, "_HAVE_BLAS"):
        try:
            arraymath._HAVE_BLAS = importlib.util.find_spec("scipy.linalg") is not None
        except ImportError:  # no scipy at all
            arraymath._HAVE_BLAS = False


_set_up_numba_without_blas_import()

# no_cfunc_wrapper: the C-callable wrapper numba builds for every function by default is never used (the
# kernels are called from Python or from each other), and building it lengthens compilation by about 3 %
_OPTIONS = dict(nogil=True, cache=True, fastmath=False, error_model="numpy", no_cfunc_wrapper=True)


def _kernel_digest(folder: Path) -> str:
    h = hashlib.sha1()
    for path in sorted(folder.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _cache_dirs(folder: str) -> list[Path]:
    """The folders where numba caches the functions of the source folder ``folder``."""
    dirs = [Path(folder) / "__pycache__"]
    user_dir = os.environ.get("NUMBA_CACHE_DIR")
    if user_dir:
        # numba's UserProvidedCacheLocator: <NUMBA_CACHE_DIR>/<folder name>_<sha1 of the folder's path>
        dirs.append(Path(user_dir) / f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}")
    return dirs


def _drop_stale_cache() -> None:
    """Remove this package's numba cache files when any kernel source changed since they were written."""
    folder = os.path.dirname(os.path.abspath(__file__))
    try:
        digest = _kernel_digest(Path(folder))
        for cache in _cache_dirs(folder):
            stamp = cache / "delvor-kernel.digest"
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if cache.is_dir():
                for f in cache.iterdir():
                    if f.suffix in (".nbi", ".nbc"):
                        f.unlink(missing_ok=True)
            cache.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
    except OSError:  # a read-only installation: its sources do not change either
        pass


_drop_stale_cache()


class CompiledOnly(CPUDispatcher):
    """A kernel function compiled without a Python entry point (``jit(internal=True)``).

    numba builds, for every function it compiles, a CPython wrapper that unboxes each argument (for an
    array: its type check, buffer and strides) and boxes the result; for a helper that only other kernels
    call it is never used, and for the helpers that the mesher calls it was about 1.2 s of the
    compilation from an empty cache. Without it a call from Python would jump into nothing, so this
    dispatcher refuses one.
    """

    def __call__(self, *args, **kwargs):
        raise TypeError(
            f"{self.py_func.__module__}.{self.py_func.__qualname__} is called from compiled kernels only; "
            "delvor.kernel._jit.python_callable() gives a version that Python can call"
        )


def jit(*args, allocates: bool = False, internal: bool = False, **kwargs):
    """``numba.njit`` with delvor's options; usable bare (``@jit``) or with extra options.

    A function that creates arrays says so with ``allocates=True``; every other one is compiled without
    numba's reference counting (``_nrt=False``): it only reads and writes arrays it is given, and the
    atomic reference-count updates that numba otherwise makes on every array argument at each call (a
    callee that LLVM does not inline increments and decrements each one) cost more than the work of the
    small kernels that the insertion loop calls millions of times.

    A function that only other kernels call says so with ``internal=True``: it is compiled without a
    Python entry point (:class:`CompiledOnly`).
    """
    options = {**_OPTIONS, "_nrt": allocates, **kwargs}
    if internal:
        decorate = _compiled_only(options)
        return decorate(args[0]) if args else decorate
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return numba.njit(**options)(args[0])
    return numba.njit(*args, **options)


def _compiled_only(options: dict):
    def decorate(py_func):
        if numba.config.DISABLE_JIT:
            return py_func
        # what numba.njit passes to its dispatcher, plus no CPython wrapper
        targetoptions = {k: v for k, v in options.items() if k != "cache"}
        targetoptions.update(nopython=True, boundscheck=None, no_cpython_wrapper=True)
        dispatcher = CompiledOnly(py_func=py_func, locals={}, targetoptions=targetoptions)
        if options.get("cache"):
            dispatcher.enable_caching()
        return dispatcher

    return decorate


def python_callable(dispatcher):
    """A kernel function compiled afresh, outside the cache, with a Python entry point.

    For tests of the functions that have none (``jit(internal=True)``); same source and options. Never
    cached: numba keys its cache files by function and signature, so this compilation and the
    dispatcher's would share entries.
    """
    drop = ("cache", "nopython", "boundscheck", "no_cpython_wrapper")
    return numba.njit(**{k: v for k, v in dispatcher.targetoptions.items() if k not in drop})(dispatcher.py_func)


def c_entry(py_func, signature, symbol: str):
    """Compile ``py_func`` once, as a C function named ``symbol``, and return a callable for compiled code.

    numba links every compiled callee into each caller and optimises and generates machine code for the
    whole again: a large callee called from many kernels is compiled as many times. For a rarely taken
    path with scalar arguments (the exact stages of the predicates) a call through a C symbol avoids
    that. The C function is compiled (or loaded from the cache) at import; callers refer to it by name,
    which the JIT resolves when it links them, from the cache too. ``signature``: a numba signature with
    scalar types, for example ``types.float64(types.float64, types.float64)``.
    """
    if numba.config.DISABLE_JIT:  # plain Python throughout: call the function itself
        return py_func
    compiled = numba.cfunc(signature, cache=True, fastmath=False, error_model="numpy")(py_func)
    llvmlite.binding.add_symbol(symbol, compiled.address)
    return types.ExternalFunction(symbol, signature)
