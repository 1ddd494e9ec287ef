"""The one place where numba options are set.

``jit`` compiles in nopython mode (``numba.njit``) with ``nogil`` and ``cache=True``. ``fastmath`` is
never used: the exact predicates rely on strict IEEE-754 rounding, and the rest of the kernel calls them.

numba's on-disk cache checks only the timestamp of the file that holds a function, not of the files
holding the functions it calls: after an edit of ``predicates.py`` a cached ``insert.py`` kernel would
keep the old predicates inlined. So the cache is keyed on the kernel as a whole: a digest of every
kernel source file is kept beside the cache, and when it changes the kernel's cache files are removed
before anything is compiled or loaded.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_OPTIONS = dict(nogil=True, cache=True, fastmath=False, error_model="numpy")


def _kernel_digest(folder: Path) -> str:
    h = hashlib.sha1()
    for path in sorted(folder.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _drop_stale_cache() -> None:
    """Remove this package's numba cache files when any kernel source changed since they were written."""
    folder = Path(__file__).resolve().parent
    try:
        digest = _kernel_digest(folder)
        cache_dirs = [folder / "__pycache__"]
        user_dir = os.environ.get("NUMBA_CACHE_DIR")
        if user_dir:
            cache_dirs.append(Path(user_dir))
        for cache in cache_dirs:
            stamp = cache / "delvor-kernel.digest"
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if cache.is_dir():
                for f in cache.rglob("*"):
                    if f.suffix in (".nbi", ".nbc") and ("delvor" in str(f) or cache.name == "__pycache__"):
                        f.unlink(missing_ok=True)
            cache.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
    except OSError:  # a read-only installation: its sources do not change either
        pass


_drop_stale_cache()


def jit(*args, **kwargs):
    """``numba.njit`` with delvor's options; usable bare (``@jit``) or with extra options."""
    options = {**_OPTIONS, **kwargs}
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return numba.njit(**options)(args[0])
    return numba.njit(*args, **options)
