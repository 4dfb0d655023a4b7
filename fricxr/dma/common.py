"""Helpers shared by the DMA modules (written once, used by several)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from ..errors import SchemaError

#: the two moduli every DMA kind carries
MODULI = ("storage_modulus", "loss_modulus")


def log10_positive(values):
    """log10 of the positive values, NaN elsewhere (zero, negative, NaN); never warns."""
    a = np.asarray(values, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a > 0, np.log10(np.where(a > 0, a, 1.0)), np.nan)


def modulus_symbol(obj) -> str:
    """'E' for tensile data, 'G' for shear (from ``attrs['deformation']``, default shear)."""
    return "E" if getattr(obj, "attrs", {}).get("deformation") == "tensile" else "G"


def label_moduli(ds):
    """Set the long_names of the moduli to say E or G as the data are (THEORY.md §3.1)."""
    sym = modulus_symbol(ds)
    words = "tensile" if sym == "E" else "shear"
    for name, text in (("storage_modulus", f"{words} storage modulus {sym}'"),
                       ("loss_modulus", f"{words} loss modulus {sym}''"),
                       ("complex_modulus", f"magnitude of the {words} complex modulus |{sym}*|"),
                       ("relaxation_strength", f"Prony relaxation strength ({words}, {sym})"),
                       ("equilibrium_modulus", f"equilibrium {words} modulus {sym}_e")):
        if name in ds.variables:
            ds[name].attrs["long_name"] = text
    return ds


def conform_input(obj, kind, what):
    """Check ``obj`` is a Dataset and return it converted to canonical units (``schema.conform``)."""
    if not isinstance(obj, xr.Dataset):
        raise SchemaError(f"{what}: expected a {kind.replace('_', ' ')} Dataset, got {type(obj).__name__}.")
    return schema.conform(obj, kind)


def case_dims(da, core):
    """Dims of ``da`` other than the ``core`` dims (the case dims, e.g. filler or sample)."""
    core = (core,) if isinstance(core, str) else tuple(core)
    return [d for d in da.dims if d not in core]


def iter_cases(da, core):
    """Iterate (index dict, values over ``core``) over all case dims of ``da``."""
    extra = case_dims(da, core)
    if not extra:
        yield {}, da.values
        return
    for idx in np.ndindex(*[da.sizes[d] for d in extra]):
        sel = dict(zip(extra, idx))
        yield sel, da.isel(sel).values


def case_coords(ds, dims):
    """Coordinates of ``ds`` that live on the case ``dims`` only."""
    return {k: v for k, v in ds.coords.items() if set(v.dims) <= set(dims) and v.dims}


__all__ = ["MODULI", "log10_positive", "modulus_symbol", "label_moduli", "conform_input", "case_dims", "iter_cases",
           "case_coords"]


def find_peaks(y, *, prominence=None, height=None):
    """Indices of the local maxima of ``y`` that reach ``height`` and stand out by ``prominence``.

    The definitions are scipy.signal.find_peaks' (a plateau counts once, at its
    middle; the prominence is the peak's height above the higher of the lowest
    points on either side before a higher point or the end of the data), written
    here so that the spectrum analysis does not import scipy.signal (0.1-0.3 s).
    """
    y = np.asarray(y, dtype=float)
    peaks = []
    i = 1
    while i < y.size - 1:
        if y[i - 1] < y[i]:
            ahead = i + 1
            while ahead < y.size - 1 and y[ahead] == y[i]:
                ahead += 1
            if y[ahead] < y[i]:
                peaks.append((i + ahead - 1) // 2)
                i = ahead
        i += 1
    peaks = np.array(peaks, dtype=int)
    if height is not None:
        peaks = peaks[y[peaks] >= height]
    if prominence is not None:
        peaks = peaks[[_prominence(y, p) >= prominence for p in peaks]] if peaks.size else peaks
    return peaks


def _prominence(y, p):
    """Topographic prominence of the peak ``y[p]`` (see :func:`find_peaks`)."""
    left = y[:p + 1][::-1]
    right = y[p:]
    lowest = []
    for side in (left, right):
        higher = np.flatnonzero(side > y[p])
        stop = higher[0] if higher.size else side.size
        lowest.append(side[:stop].min())
    return y[p] - max(lowest)
