"""Reading ``plugin_manifest.toml``: from the installed package, or the source tree in an editable install."""

from __future__ import annotations

import copy
from functools import lru_cache
from pathlib import Path

__all__ = ["load", "path"]

_NAME = "plugin_manifest.toml"


def path() -> Path:
    """Where the manifest is read from: ``delvor/plugin_manifest.toml`` in a wheel (hatch force-includes it),
    else the top-level file of the source tree (editable installs, running from a checkout)."""
    here = Path(__file__).resolve().parent
    packaged = here / _NAME
    if packaged.is_file():
        return packaged
    source = here.parent.parent / _NAME  # src/delvor/ -> the repository root
    if source.is_file():
        return source
    raise FileNotFoundError(f"{_NAME} is neither in {here} nor in {here.parent.parent}")


@lru_cache(maxsize=1)
def _load() -> dict:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        try:
            import tomli as tomllib  # type: ignore[no-redef]
        except ModuleNotFoundError:
            raise ImportError(
                "reading the plugin manifest on Python < 3.11 needs tomli (pip install tomli)"
            ) from None
    with open(path(), "rb") as f:
        return tomllib.load(f)


def load() -> dict:
    """The manifest as a dict (a fresh copy each call)."""
    return copy.deepcopy(_load())
