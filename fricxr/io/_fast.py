"""First-call speed: keep xarray from importing dask (and other duck-array libraries) needlessly.

xarray checks every new Variable against ``dask.array.Array`` (and pint, sparse,
cupy ... types), importing those libraries on the first check: with dask
installed, the first Dataset a process builds costs the import of dask.array and
scipy.sparse (about a second here).  No object can be a dask array before dask is
imported, so :func:`install` puts lazy entries in xarray's cache of duck-array
modules: the type check is ``()`` until the library is imported by someone else,
and then the real entry is built.  Asking for the module or its version imports it
as before; ``is_dask_collection`` answers False without importing dask while dask
has not been imported.  Nothing changes for code that uses dask.
"""

from __future__ import annotations

import sys

#: library -> the module whose presence means arrays of that library may exist
_MODULES = {"dask": "dask.array", "pint": "pint", "sparse": "sparse", "cupy": "cupy", "cubed": "cubed"}


def install() -> bool:
    """Install the lazy duck-array entries (idempotent); False if xarray's layout is unknown."""
    try:
        from xarray.namedarray import pycompat
    except ImportError:  # pragma: no cover - other xarray layout: do nothing
        return False
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    real = getattr(pycompat, "DuckArrayModule", None)
    if not isinstance(cache, dict) or real is None:
        return False

    class LazyDuckArrayModule(real):
        """A duck-array module entry that imports its library only when it is needed."""

        def __init__(self, mod):  # noqa: D107 - deliberately no import here
            self._mod = mod

        def _load(self):
            entry = real(self._mod)
            cache[self._mod] = entry
            return entry

        @property
        def type(self):
            if _MODULES[self._mod] not in sys.modules:
                return ()
            return self._load().type

        @property
        def module(self):
            return self._load().module

        @property
        def version(self):
            return self._load().version

        @property
        def available(self):
            return self._load().available

    for mod in _MODULES:
        if mod not in cache and _MODULES[mod] not in sys.modules:
            cache[mod] = LazyDuckArrayModule(mod)
    _lazy_dask_collection_check()
    return True


def _lazy_dask_collection_check():
    """``is_dask_collection`` is False without importing dask when dask was never imported."""
    try:
        from xarray.namedarray import utils
    except ImportError:  # pragma: no cover
        return
    original = getattr(utils, "is_dask_collection", None)
    if original is None or getattr(original, "_fricxr_lazy", False):
        return

    def is_dask_collection(x):
        if "dask" not in sys.modules:
            return False
        return original(x)

    is_dask_collection._fricxr_lazy = True
    is_dask_collection.__doc__ = original.__doc__
    utils.is_dask_collection = is_dask_collection


__all__ = ["install"]
