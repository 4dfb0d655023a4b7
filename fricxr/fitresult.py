"""Fit results as netCDF-safe Datasets.

Convention (used by every fit in fricxr): one variable per parameter holding
its value, ``<name>_stderr`` with its standard error (NaN when the fit could
not estimate it), a ``correlation`` matrix over ``(parameter, parameter_2)``,
and in attrs the goodness of fit (``chisqr``, ``redchi``, ``aic``, ``bic``,
``ndata``, ``nvarys``), the success flag as an integer and the lmfit report.
Extra dims (for example ``filler`` or ``substrate``) are added by stacking
per-case results with :func:`xarray.concat`.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from . import schema


def _param_units(name, units):
    if units and name in units:
        return units[name]
    return schema.VARIABLES.get(name, ("1",))[0]


def to_dataset(result, *, units: dict | None = None, names=None) -> xr.Dataset:
    """Turn an lmfit ``MinimizerResult`` or ``ModelResult`` into a Dataset.

    Parameters
    ----------
    result : lmfit.minimizer.MinimizerResult or lmfit.model.ModelResult
    units : dict, optional
        Unit string per parameter name (default: canonical unit or '1').
    names : sequence of str, optional
        Parameters to include (default: all, including fixed ones).
    """
    params = result.params
    names = list(names or params.keys())
    data = {}
    for name in names:
        p = params[name]
        unit = _param_units(name, units)
        stderr = np.nan if p.stderr is None else float(p.stderr)
        data[name] = xr.DataArray(float(p.value), attrs={"units": unit, "vary": int(bool(p.vary)),
                                                          "min": float(p.min), "max": float(p.max)})
        data[f"{name}_stderr"] = xr.DataArray(stderr, attrs={"units": unit, "long_name": f"standard error of {name}"})
    corr = np.full((len(names), len(names)), np.nan)
    for i, a in enumerate(names):
        corr[i, i] = 1.0 if params[a].vary else np.nan
        for j, b in enumerate(names):
            c = (params[a].correl or {}).get(b) if params[a].correl else None
            if c is not None:
                corr[i, j] = corr[j, i] = float(c)
    data["correlation"] = xr.DataArray(
        corr, dims=("parameter", "parameter_2"),
        coords={"parameter": names, "parameter_2": names},
        attrs={"units": "1", "long_name": "parameter correlation"},
    )
    attrs = {
        "fit_success": int(bool(getattr(result, "success", False))),
        "fit_message": str(getattr(result, "message", "")),
        "chisqr": float(getattr(result, "chisqr", np.nan)),
        "redchi": float(getattr(result, "redchi", np.nan)),
        "aic": float(getattr(result, "aic", np.nan)),
        "bic": float(getattr(result, "bic", np.nan)),
        "ndata": int(getattr(result, "ndata", 0)),
        "nvarys": int(getattr(result, "nvarys", 0)),
        "fit_method": str(getattr(result, "method", "")),
        "lmfit_params": params.dumps(),
    }
    return xr.Dataset(data, attrs=attrs)


def parameters(ds: xr.Dataset):
    """Rebuild lmfit ``Parameters`` (values, bounds, stderr, correlations) from :func:`to_dataset` output."""
    import lmfit

    params = lmfit.Parameters()
    if "lmfit_params" in ds.attrs:
        params.loads(ds.attrs["lmfit_params"])
        return params
    for name in ds["correlation"]["parameter"].values:
        name = str(name)
        var = ds[name]
        params.add(name, value=float(var), vary=bool(var.attrs.get("vary", 1)),
                   min=var.attrs.get("min", -np.inf), max=var.attrs.get("max", np.inf))
        params[name].stderr = float(ds[f"{name}_stderr"])
    return params


def summary(ds: xr.Dataset) -> dict:
    """Plain dict {name: (value, stderr)} of a fit-result Dataset."""
    out = {}
    for name in ds["correlation"]["parameter"].values:
        name = str(name)
        out[name] = (float(ds[name]), float(ds[f"{name}_stderr"]))
    return out


def dumps_report(report: dict) -> str:
    """A JSON string for attrs (netCDF attrs cannot hold dicts)."""
    return json.dumps(report, sort_keys=True, default=str)


__all__ = ["to_dataset", "parameters", "summary", "dumps_report"]
