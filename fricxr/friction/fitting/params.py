"""lmfit Parameters and fitresult Datasets of one case of a :func:`fit` result, rebuilt from plain data.

Nothing is unpickled: the stored JSON is read by :func:`fricxr.fitresult.parameters_from_json`
(numbers and strings only, constraint expressions checked), so a crafted archive cannot run code.
"""

from __future__ import annotations

from types import SimpleNamespace

from ...errors import FitError
from ...fitresult import parameters_from_json, to_dataset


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

    The stored parameters and goodness of fit go through :func:`fricxr.fitresult.to_dataset`
    itself: one variable per fitted parameter with ``_stderr``, a ``correlation`` over
    (parameter, parameter_2), and the goodness of fit in attrs.
    """
    params = fit_parameters(fitted, condition, **indexers)
    sel = fitted.sel(condition=condition, **indexers)
    stored = SimpleNamespace(params=params, success=bool(int(sel["fit_success"])),
                             message=str(sel["fit_message"].values), method="leastsq",
                             ndata=int(sel["ndata"]), nvarys=int(sel["nvarys"]),
                             **{k: float(sel[k]) for k in ("chisqr", "redchi", "aic", "bic")})
    return to_dataset(stored)


__all__ = ["fit_parameters", "fit_result"]
