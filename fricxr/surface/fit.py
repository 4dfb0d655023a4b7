"""Labelled fits of the bifractal and monofractal HDC models (MODEL.md §2.5)."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import fitresult, schema
from ..errors import FitWarning, SchemaError
from .bifractal import bifractal_hdc, fit_bifractal_arrays, fit_monofractal_arrays, monofractal_hdc

BIFRACTAL = ("D1", "D2", "xi_perp", "xi_par", "lambda2")
MONOFRACTAL = ("D1", "xi_perp", "xi_par")


def _hdc_of(obj) -> xr.DataArray:
    if isinstance(obj, xr.DataArray):
        obj = obj.rename("hdc").to_dataset()
    schema.validate(obj, "hdc")
    return obj["hdc"]


def _one(lag, value, names, kernel, model, lag_min, lag_max):
    result = kernel(lag, value, lag_min=lag_min, lag_max=lag_max)
    ds = fitresult.to_dataset(result, names=list(names))
    used = result.fit_lag
    par = [result.params[k].value for k in names]
    fitted = model(lag, *par)
    ds["hdc_fit"] = xr.DataArray(fitted, dims="lag", attrs={"units": "m^2", "long_name": "fitted HDC model"})
    ds.attrs.update(fit_lag_min=float(used[0]), fit_lag_max=float(used[-1]), fit_npoints=int(used.size))
    for k in names:
        p = result.params[k]
        if p.vary and (np.isclose(p.value, p.min, rtol=1e-6) or np.isclose(p.value, p.max, rtol=1e-6)):
            warnings.warn(f"fit: parameter {k} = {p.value:.4g} sits at its bound; the HDC range "
                          f"[{used[0]:.3g}, {used[-1]:.3g}] m may not contain that regime.", FitWarning, stacklevel=4)
    poor = [k for k in names if result.params[k].stderr is not None
            and abs(result.params[k].stderr) > 0.5 * abs(result.params[k].value)]
    if poor or not all(result.params[k].stderr is not None for k in names):
        warnings.warn(f"fit: {poor or 'the covariance'} poorly determined (standard error above half the value "
                      "or not estimable); a scaling range is probably too short or missing in "
                      f"[{used[0]:.3g}, {used[-1]:.3g}] m — compare with fit_monofractal.", FitWarning, stacklevel=4)
    if "lambda2" in names and not ds["lambda2"] < ds["xi_par"]:
        warnings.warn("fit_bifractal: lambda2 >= xi_par; the HDC shows no second scaling range "
                      "(use fit_monofractal).", FitWarning, stacklevel=4)
    return ds


def _fit(obj, names, kernel, model, step, lag_min, lag_max):
    h = _hdc_of(obj)
    lag = h["lag"].values
    rest = [d for d in h.dims if d != "lag"]
    if not rest:
        out = _one(lag, h.values, names, kernel, model, lag_min, lag_max)
    else:
        stacked = h.stack(case=rest).transpose("case", "lag").compute()
        parts = [_one(lag, stacked.isel(case=i).values, names, kernel, model, lag_min, lag_max)
                 for i in range(stacked.sizes["case"])]
        attrs = {k: [p.attrs[k] for p in parts] for k in ("fit_lag_min", "fit_lag_max", "chisqr")}
        out = xr.concat(parts, dim="case", combine_attrs="drop").assign_coords(case=stacked["case"]).unstack("case")
        out.attrs.update({k: str(v) for k, v in attrs.items()})
    out = out.assign_coords(lag=h["lag"])
    out = schema.annotate(out)
    out.attrs["model"] = step
    return schema.add_provenance(out, f"surface.{step}", parameters={"lag_min": lag_min, "lag_max": lag_max})


def fit_bifractal(hdc, *, lag_min: float | None = None, lag_max: float | None = None) -> xr.Dataset:
    """Fit the three-regime bifractal HDC (MODEL §2.5, Eqs. 3-4) in log space.

    Parameters
    ----------
    hdc : xarray.Dataset or DataArray
        ``hdc`` [m^2] over ``lag`` [m] (from :func:`fricxr.surface.hdc`);
        other dims (e.g. ``line``) are fitted case by case.
    lag_min, lag_max : float, optional
        Fit range [m] (default: all lags with a positive, finite HDC).

    Returns
    -------
    xarray.Dataset
        ``D1``, ``D2`` [1], ``xi_perp``, ``xi_par``, ``lambda2`` [m] with
        ``<name>_stderr``, ``correlation`` (fricxr.fitresult convention), the
        fitted curve ``hdc_fit`` over ``lag`` and attrs ``fit_lag_min``,
        ``fit_lag_max`` [m] (the range actually used).

    Raises
    ------
    FitError
        Too few usable points or no bifractal shape.
    """
    return _fit(hdc, BIFRACTAL, fit_bifractal_arrays, bifractal_hdc, "fit_bifractal", lag_min, lag_max)


def fit_monofractal(hdc, *, lag_min: float | None = None, lag_max: float | None = None) -> xr.Dataset:
    """Fit ``ξ⊥² min(λ/ξ∥, 1)^{2(3-D1)}`` (one scaling range) in log space; output as :func:`fit_bifractal`
    with ``D1``, ``xi_perp``, ``xi_par``."""
    return _fit(hdc, MONOFRACTAL, fit_monofractal_arrays, monofractal_hdc, "fit_monofractal", lag_min, lag_max)


__all__ = ["fit_bifractal", "fit_monofractal"]
