"""lmfit Parameters and fitresult Datasets of one case of a :func:`fit` result, rebuilt from plain data.

Nothing is unpickled: the stored JSON is read by :func:`fricxr.fitresult.parameters_from_json`
(numbers and strings only, constraint expressions checked), so a crafted archive cannot run code.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import FitError
from ...fitresult import parameters_from_json


def fit_parameters(fitted, condition="dry", **indexers):
    """lmfit ``Parameters`` of one case and condition of a :func:`fit` result (also after netCDF I/O).

    Example: ``fit_parameters(fitted, "dry", filler=40.0, substrate="granite")``.
    """
    da = fitted["lmfit_params"].sel(condition=condition, **indexers)
    if da.ndim:
        raise FitError(f"fit_parameters: select one case; dims {da.dims} are left (give them as keywords).")
    text = str(da.values)
    if not text:
        raise FitError(f"fit_parameters: no lmfit result stored for condition={condition!r} {indexers}; "
                       f"fit_message: {str(fitted['fit_message'].sel(condition=condition, **indexers).values)!r}")
    return parameters_from_json(text, what="fit_parameters")


def fit_result(fitted, condition="dry", **indexers):
    """One case of a :func:`fit` result in the :func:`fricxr.fitresult.to_dataset` layout.

    Built directly from the stored values: one variable per fitted
    parameter with ``_stderr``, a ``correlation`` over (parameter,
    parameter_2), and the goodness of fit in attrs.
    """
    params = fit_parameters(fitted, condition, **indexers)
    sel = fitted.sel(condition=condition, **indexers)
    units = {"tau0": "Pa", "vc": "m/s", "log10_vc": "1", "b": "1"}
    names = list(params)
    data = {}
    for name in names:
        p = params[name]
        unit = units.get(name, "1")
        data[name] = xr.DataArray(float(p.value), attrs={"units": unit, "vary": int(bool(p.vary)),
                                                          "min": float(p.min), "max": float(p.max)})
        data[f"{name}_stderr"] = xr.DataArray(np.nan if p.stderr is None else float(p.stderr),
                                              attrs={"units": unit, "long_name": f"standard error of {name}"})
    corr = np.full((len(names), len(names)), np.nan)
    for i, a in enumerate(names):
        corr[i, i] = 1.0 if params[a].vary else np.nan
        for b, c in (params[a].correl or {}).items():
            if b in names:
                corr[i, names.index(b)] = corr[names.index(b), i] = float(c)
    data["correlation"] = xr.DataArray(corr, dims=("parameter", "parameter_2"),
                                       coords={"parameter": names, "parameter_2": names},
                                       attrs={"units": "1", "long_name": "parameter correlation"})
    attrs = {"fit_success": int(sel["fit_success"]), "fit_message": str(sel["fit_message"].values),
             **{k: float(sel[k]) for k in ("chisqr", "redchi", "aic", "bic")},
             "ndata": int(sel["ndata"]), "nvarys": int(sel["nvarys"]), "fit_method": "leastsq",
             "lmfit_params": str(sel["lmfit_params"].values)}
    return xr.Dataset(data, attrs=attrs)


__all__ = ["fit_parameters", "fit_result"]
