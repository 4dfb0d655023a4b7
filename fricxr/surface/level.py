"""Profile levelling and scalar roughness, THEORY.md §2.1.

Levelling subtracts the least-squares straight line ``a + b x`` of each line
(or the least-squares plane ``a + b x + c y`` of an areal scan) fitted to the
valid points only; dropouts stay NaN.  No other filtering is applied (a
high-pass would change ξ∥ and ξ⊥).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, SchemaError
from ._common import dask_kwargs, height_of, profile_of


# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------

def detrend_lines(z, x):
    """Subtract the least-squares line of every row of ``z`` (THEORY.md §2.1).

    Parameters
    ----------
    z : array_like, shape (..., n)
        Heights [m]; NaN points are ignored in the fit and stay NaN.
    x : array_like, shape (n,)
        Positions [m].

    Returns
    -------
    numpy.ndarray
        Levelled heights, zero mean and zero slope per row over the valid points.
    """
    z = np.asarray(z, dtype=float)
    x = np.asarray(x, dtype=float)
    w = np.isfinite(z)
    zf = np.where(w, z, 0.0)
    xc = x - x.mean()  # conditioning only
    n = w.sum(axis=-1, keepdims=True).astype(float)
    if np.any(n < 2):
        warnings.warn(f"level: {int(np.sum(n < 2))} line(s) have fewer than two valid points; they are left "
                      "all NaN (drop them with ds.dropna('line', how='all')).", DataQualityWarning, stacklevel=2)
        w = w & (n >= 2)
        zf = np.where(w, z, 0.0)
        n = np.maximum(n * (n >= 2), 1.0)
    sx = (w * xc).sum(axis=-1, keepdims=True)
    sz = zf.sum(axis=-1, keepdims=True)
    mx, mz = sx / n, sz / n
    dxw = np.where(w, xc - mx, 0.0)
    sxx = (dxw * dxw).sum(axis=-1, keepdims=True)
    sxz = (dxw * zf).sum(axis=-1, keepdims=True)
    slope = np.divide(sxz, sxx, out=np.zeros_like(sxz), where=sxx > 0)
    return np.where(w, z - mz - slope * (xc - mx), np.nan)


def detrend_plane(z, x, y):
    """Subtract the least-squares plane ``a + b x + c y`` from ``z`` of shape (..., ny, nx)."""
    z = np.asarray(z, dtype=float)
    X, Y = np.meshgrid(np.asarray(x, float) - np.mean(x), np.asarray(y, float) - np.mean(y))
    out = np.empty_like(z)
    flat = z.reshape((-1,) + z.shape[-2:])
    res = out.reshape(flat.shape)
    for r, zz in enumerate(flat):
        w = np.isfinite(zz)
        if w.sum() < 3:
            raise SchemaError("level: an areal scan has fewer than three valid points.")
        A = np.column_stack([np.ones(w.sum()), X[w], Y[w]])
        coef, *_ = np.linalg.lstsq(A, zz[w], rcond=None)
        res[r] = np.where(w, zz - (coef[0] + coef[1] * X + coef[2] * Y), np.nan)
    return out


def piecewise_linear_rms(x, z):
    """RMS height and RMS slope of a possibly non-uniform line, heights linear between points.

    ``h_rms² = (1/L) ∫ (h - ⟨h⟩)² dx`` with ⟨h⟩ the same integral mean and
    ``h'_rms² = (1/L) Σ Δh_i² / Δx_i`` (L = x_{N-1} - x_0).  This is the
    convention of SurfaceTopography's non-uniform line scans.  Segments
    touching a NaN are left out (L is then the summed valid length).
    """
    x = np.asarray(x, float)
    z = np.asarray(z, float)
    dx = np.diff(x)
    ok = np.isfinite(z[:-1]) & np.isfinite(z[1:])
    if not np.any(ok) or np.any(dx <= 0):
        raise SchemaError("rms: positions must increase and at least one segment must be valid.")
    L = dx[ok].sum()
    h1, h2, d = z[:-1][ok], z[1:][ok], dx[ok]
    with np.errstate(over="ignore", invalid="ignore"):
        mean = np.sum(d * (h1 + h2) / 2) / L
        a, b = h1 - mean, h2 - mean
        var = np.sum(d * (a * a + a * b + b * b) / 3) / L
        slope2 = np.sum((h2 - h1) ** 2 / d) / L
    if not (np.isfinite(var) and np.isfinite(slope2)):
        raise SchemaError("rms: the squared heights or slopes overflow; check the height and position units.")
    return float(np.sqrt(var)), float(np.sqrt(slope2))


# --------------------------------------------------------------------------
# labelled functions
# --------------------------------------------------------------------------

def level(profile, *, plane: bool | None = None) -> xr.Dataset:
    """Zero mean and zero slope per line, or a least-squares plane for areal data (THEORY.md §2.1).

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        ``height`` over ``x`` (optionally ``line``) or over (``y``, ``x``); any
        length unit in ``attrs["units"]`` (mm, um, nm …) is converted to m.
    plane : bool, optional
        Areal scans: subtract one plane (default) or, with False, a line per
        ``y`` row.  Ignored without a ``y`` dim.

    Returns
    -------
    xarray.Dataset
        A copy of the profile with levelled ``height`` [m]; the input is unchanged.

    Raises
    ------
    SchemaError, UnitError
        Not a valid profile (see :func:`fricxr.schema.validate`).

    Examples
    --------
    A tilted straight line in mm levels to zero; the result is in m:

    >>> import numpy as np
    >>> from fricxr import constructors
    >>> from fricxr.surface import level
    >>> x = np.arange(20) * 0.1                          # mm
    >>> flat = level(constructors.profile_dataset(2.0 + 0.5 * x, x, height_unit="mm", x_unit="mm"))
    >>> flat.height.attrs["units"], bool(np.abs(flat.height).max() < 1e-15)
    ('m', True)
    """
    ds = profile_of(profile)
    height = ds["height"]
    areal = "y" in height.dims and (plane is None or plane)
    if areal:
        new = xr.apply_ufunc(detrend_plane, height, height["x"], height["y"],
                             input_core_dims=[["y", "x"], ["x"], ["y"]], output_core_dims=[["y", "x"]],
                             dask="parallelized", output_dtypes=[float],
                             dask_gufunc_kwargs=dask_kwargs(height))
    else:
        new = xr.apply_ufunc(detrend_lines, height, height["x"], input_core_dims=[["x"], ["x"]],
                             output_core_dims=[["x"]], dask="parallelized", output_dtypes=[float],
                             dask_gufunc_kwargs=dask_kwargs(height))
    new = new.transpose(*height.dims)
    new.attrs = dict(height.attrs)
    out = ds.copy()
    out["height"] = new
    return schema.add_provenance(out, "surface.level", parameters={"method": "plane" if areal else "line"})


def rms_height(profile) -> xr.DataArray:
    """RMS height [m] of each line, heights linear between points (works on non-uniform x).

    No levelling is applied here (call :func:`level` first if wanted); the
    mean is removed.  See :func:`piecewise_linear_rms`.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import constructors
    >>> x = np.linspace(0.0, 1e-3, 4001)                           # 1 mm, one sine of 1 µm amplitude
    >>> p = constructors.profile_dataset(1e-6 * np.sin(2 * np.pi * x / 1e-3), dx=x[1])
    >>> round(float(rms_height(p)) * 1e6, 4)                          # A/sqrt(2) [µm]
    0.7071
    """
    return _rms(profile, 0, "rms_height")


def rms_slope(profile) -> xr.DataArray:
    """RMS slope [1] of each line from the piecewise-linear profile (works on non-uniform x).

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import constructors
    >>> x = np.linspace(0.0, 1e-3, 4001)
    >>> p = constructors.profile_dataset(1e-6 * np.sin(2 * np.pi * x / 1e-3), dx=x[1])
    >>> round(float(rms_slope(p) / (2 * np.pi * 1e-3 / np.sqrt(2))), 4)  # A k/sqrt(2)
    1.0
    """
    return _rms(profile, 1, "rms_slope")


def _rms(profile, which, name):
    height = height_of(profile)
    out = xr.apply_ufunc(lambda z: np.apply_along_axis(lambda r: piecewise_linear_rms(height["x"].values, r)[which], -1, z),
                         height, input_core_dims=[["x"]], dask="parallelized", output_dtypes=[float],
                         dask_gufunc_kwargs=dask_kwargs(height))
    out.attrs = {}
    return schema.set_attrs(out.rename(name), name)


__all__ = ["level", "detrend_lines", "detrend_plane", "piecewise_linear_rms", "rms_height", "rms_slope"]
