"""Helpers shared by the surface functions: input checks and grid spacing."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, FricxrTypeError, SchemaError

#: Largest deviation of x from a uniform grid, in units of the step, accepted silently.
UNIFORM_RTOL = 0.05
#: Largest deviation accepted with a DataQualityWarning (beyond it a uniform step is refused).
UNIFORM_RTOL_MAX = 0.5


def profile_of(profile) -> xr.Dataset:
    """The profile Dataset converted to SI and validated (:func:`fricxr.schema.conform`).

    ``height``, ``x`` and ``y`` given in mm, µm, nm … (``attrs["units"]``) are
    converted to m; a dask-backed height stays lazy (only its first line is
    checked eagerly).  The caller's object is not modified.
    """
    if isinstance(profile, xr.DataArray):
        if profile.name is None:
            profile = profile.rename("height")
        if profile.name != "height":
            raise SchemaError(f"profile: expected the DataArray 'height', got {profile.name!r}; "
                              "rename it with da.rename('height') if it holds heights.")
        ds = profile.to_dataset()
    elif isinstance(profile, xr.Dataset):
        ds = profile
    else:
        raise FricxrTypeError(f"profile: expected an xarray Dataset or DataArray, got {type(profile).__name__}.")
    if "height" not in ds.data_vars:
        raise SchemaError(f"profile: variable 'height' is missing; present are {list(ds.data_vars)}.")
    if ds["height"].chunks is None:
        return schema.conform(ds, "profile")
    ds = schema.to_canonical_units(ds)
    _validate_lazy(ds)
    return ds


def height_of(profile) -> xr.DataArray:
    """The ``height`` DataArray [m] of a profile Dataset or DataArray (see :func:`profile_of`)."""
    return profile_of(profile)["height"]


def _validate_lazy(ds):
    """schema.validate without computing a dask array (coordinates are still checked)."""
    if "x" not in ds.dims:
        raise SchemaError(f"profile: dimension 'x' is missing; dims are {tuple(ds.dims)}.")
    light = ds[["height"]].isel({d: slice(0, 1) for d in ds["height"].dims if d != "x"}).compute()
    schema.validate(light, "profile")


def spacing(height: xr.DataArray, dim: str) -> float:
    """Uniform sampling step [m] of ``height`` along ``dim``.

    Positions may deviate from the uniform grid ``x0 + i dx`` (dx from the end
    points) by up to ``UNIFORM_RTOL`` dx silently (rounded instrument output),
    up to ``UNIFORM_RTOL_MAX`` dx with a :class:`DataQualityWarning`.
    """
    if dim not in height.coords:
        raise SchemaError(f"profile: dimension {dim!r} has no coordinate; assign positions in m.")
    x = np.asarray(height[dim].values, dtype=float)  # no copy of a float coordinate
    if x.size < 2:
        raise SchemaError(f"profile: only {x.size} point(s) along {dim!r}.")
    dx = (x[-1] - x[0]) / (x.size - 1)
    if not dx > 0:
        raise SchemaError(f"profile: {dim!r} must increase; sort with ds.sortby('{dim}').")
    dev = _grid_deviation(x, dx) / dx
    if dev > UNIFORM_RTOL_MAX:
        raise SchemaError(
            f"profile: {dim!r} is not uniformly spaced (a point lies {dev:.2f} steps off the uniform grid); "
            f"resample it to a uniform grid first, e.g. ds.interp({dim}=np.linspace(x0, x1, n)).")
    if dev > UNIFORM_RTOL:
        warnings.warn(
            f"profile: {dim!r} deviates from a uniform grid by up to {dev:.2f} steps; it is treated as "
            f"uniform with step {dx:.6g} m. Resample with ds.interp({dim}=...) if that matters.",
            DataQualityWarning, stacklevel=3)
    return float(dx)


def _grid_deviation(x, dx, block=1 << 16):
    """max |x_i - (x_0 + i dx)| in cache-sized blocks (O(n), no full-size temporaries).

    Long coordinates (those whose HDC is summed by numba anyway) take the compiled single pass.
    """
    if x.size >= 1 << 18:
        from ._hdc_numba import grid_deviation

        return float(grid_deviation(x, dx))
    steps = dx * np.arange(min(block, x.size))
    dev = 0.0
    for i in range(0, x.size, block):
        part = x[i:i + block]
        dev = max(dev, float(np.max(np.abs(part - (x[0] + i * dx) - steps[:part.size]))))
    return dev


def other_dims(da: xr.DataArray, core: str) -> list[str]:
    return [d for d in da.dims if d != core]


def dask_kwargs(da: xr.DataArray, **sizes):
    kw = {"allow_rechunk": True}
    if sizes:
        kw["output_sizes"] = sizes
    return kw


#: Dims that hold repeated scans of one surface; averaging pools these and keeps
#: every other (labelled case) dim such as ``substrate`` or ``sample``.
SCAN_DIMS = ("line", "x", "y")


def pooled_dims(da: xr.DataArray, core: str, out_core: str) -> list[str]:
    """The scan dims of ``da`` to pool when averaging along ``core`` (not ``out_core``)."""
    return [d for d in da.dims if d in SCAN_DIMS and d not in (core, out_core)]


def undefined_count(height: xr.DataArray):
    """Number of undefined (NaN) heights, or None for a lazy (dask) array (not computed here)."""
    if height.chunks is not None:
        return None
    return int(np.count_nonzero(~np.isfinite(np.asarray(height.values))))


def note_undefined(out: xr.Dataset, height: xr.DataArray) -> xr.Dataset:
    """``out`` with ``attrs["undefined_count"]``: the NaN heights (dropouts, masked pixels) it skipped."""
    n = undefined_count(height)
    if n is not None:
        out.attrs["undefined_count"] = n
    return out
