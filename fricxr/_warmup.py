"""Pay the data-independent start-up costs now, on request: :func:`warm_up`.

Three costs do not depend on the data: numba's start (its import and CPU
target, ~0.3 s; the compiled kernels themselves come from the on-disk cache),
lmfit's import (with scipy.stats and scipy.optimize, ~0.5 s) and, with dask
installed, ``dask.array``, which xarray imports when the first Dataset of a
process is built (its check for dask arrays, ~0.4 s).  Importing fricxr or a
stage package pays none of them: a function pays them at its first call that
needs them (small problems take the numpy paths and never start numba; a
command without fits never imports lmfit).  A session that wants its first
calls at warm speed (a notebook, the demo) calls :func:`warm_up` once.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import time

__all__ = ["warm_up"]


def warm_up(*, numba: bool = True, fits: bool = True, dask: bool = True) -> dict:
    """Start numba, import lmfit and dask.array now, so that the first calls of this process run at warm speed.

    Nothing is patched or configured: the libraries are imported as the first
    calls would import them.

    Parameters
    ----------
    numba : bool
        Start numba (import and CPU target, by loading one trivial cached kernel).
    fits : bool
        Import lmfit (and with it scipy.optimize and scipy.stats), used by every fit.
    dask : bool
        Import ``dask.array`` when dask is installed (xarray imports it at the first Dataset).

    Returns
    -------
    dict
        Seconds spent per part (0.0 for a part already loaded, not wanted or not installed).

    Examples
    --------
    >>> import fricxr
    >>> spent = fricxr.warm_up(numba=False)
    >>> sorted(spent), spent["numba"]
    (['dask', 'fits', 'numba'], 0.0)
    """
    spent = {"numba": 0.0, "fits": 0.0, "dask": 0.0}
    parts = (("fits", fits, "lmfit"), ("numba", numba, "fricxr._numba_start"),
             ("dask", dask and importlib.util.find_spec("dask") is not None, "dask.array"))
    for part, wanted, module in parts:
        if wanted and module not in sys.modules:
            start = time.perf_counter()
            importlib.import_module(module)
            spent[part] = time.perf_counter() - start
    return spent
