"""Pay the data-independent start-up costs now, on request: :func:`warm_up`.

Three costs do not depend on the data: numba's start (its import and CPU
target, ~0.3 s; the compiled kernels themselves come from the on-disk cache),
lmfit's import (with scipy.stats and scipy.optimize, ~0.5 s) and the array
libraries xarray imports when the first Dataset of a process is built (its
checks for duck arrays: ``dask.array``, ``pint`` ... when installed, ~0.5 s).  Importing fricxr or a
stage package pays none of them: a function pays them at its first call that
needs them (small problems take the numpy paths and never start numba; a
command without fits never imports lmfit).  A session that wants its first
calls at warm speed (a notebook, the demo) calls :func:`warm_up` once.
"""

from __future__ import annotations

import importlib
import sys
import time

__all__ = ["warm_up"]


def warm_up(*, numba: bool = True, fits: bool = True, xarray: bool = True) -> dict:
    """Start numba, import lmfit, build a first Dataset now, so that the first calls of this process run at warm speed.

    Nothing is patched or configured: the libraries are imported as the first
    calls would import them.

    Parameters
    ----------
    numba : bool
        Start numba (import and CPU target, by loading one trivial cached kernel).
    fits : bool
        Import lmfit (and with it scipy.optimize and scipy.stats), used by every fit.
    xarray : bool
        Build one tiny Dataset (xarray then imports the duck-array libraries it checks for,
        ``dask.array`` ... when installed, as the first real Dataset would) and fricxr's pint
        unit registry (the readers' conversions).

    Returns
    -------
    dict
        Seconds spent per part (0.0 for a part already loaded, not wanted or not installed).

    Examples
    --------
    >>> import fricxr
    >>> spent = fricxr.warm_up(numba=False)
    >>> sorted(spent), spent["numba"]
    (['fits', 'numba', 'xarray'], 0.0)
    """
    global _XARRAY_DONE
    spent = {"numba": 0.0, "fits": 0.0, "xarray": 0.0}
    for part, wanted, module in (("fits", fits, "lmfit"), ("numba", numba, "fricxr._numba_start")):
        if wanted and module not in sys.modules:
            start = time.perf_counter()
            importlib.import_module(module)
            spent[part] = time.perf_counter() - start
    if xarray and not _XARRAY_DONE:
        import numpy as np
        import xarray as xr

        from . import units

        start = time.perf_counter()
        xr.Dataset({"warm_up": ("x", np.zeros(2), {"units": "m"})}).mean()
        units.registry()   # the readers' unit conversions (pint)
        spent["xarray"] = time.perf_counter() - start
        _XARRAY_DONE = True
    return spent


_XARRAY_DONE = False
