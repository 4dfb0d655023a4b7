"""lmfit Parameters and fitresult Datasets of one case of a :func:`fit` result, rebuilt from plain data.

Nothing is unpickled: the stored JSON is read by :func:`fricxr.fitresult.parameters_from_json`
(numbers and strings only, constraint expressions checked), so a crafted archive cannot run code.
"""

from __future__ import annotations

from types import SimpleNamespace

import xarray as xr

from ...errors import FitError, FricxrTypeError
from ...fitresult import parameters_from_json, to_dataset


def fit_parameters(fitted, condition="dry", **indexers):
    """lmfit ``Parameters`` of one case and condition of a :func:`fit` result (also after netCDF I/O).

    Example: ``fit_parameters(fitted, "dry", filler=40.0, substrate="granite")``.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from fricxr import schema
    >>> from fricxr.friction.fitting import fit, friction_model
    >>> v = np.logspace(-6, 0, 25)
    >>> mu1, ac = 0.1 * (v / 1e-3) ** 0.15, 2e-3 * (v / 1e-3) ** -0.1            # mu_hys per unit b, A_c/A_0
    >>> mu = friction_model(v, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]   # b, tau0, vc, E_inf/E_0, n, sigma0
    >>> noisy = mu * np.exp(0.02 * np.random.default_rng(1).standard_normal(v.size))
    >>> meas = fricxr.constructors.friction_dataset(v, noisy[None], dims=("condition", "velocity"), coords={"condition": ["dry"]})
    >>> basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)},
    ...                    coords={"velocity": v})
    >>> fitted = fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3, b=7.0)
    >>> params = fricxr.friction.fit_parameters(fitted, condition="dry")     # lmfit Parameters, also after netCDF I/O
    >>> list(params), round(params["tau0"].value / 15e3, 1)          # b was given: tau0 and v_c were fitted
    (['tau0', 'log10_vc', 'vc'], 1.0)
    """
    if not isinstance(fitted, xr.Dataset) or "lmfit_params" not in fitted:
        raise FricxrTypeError(f"fit_parameters: expected the Dataset of fricxr.friction.fit (with 'lmfit_params'), "
                              f"got {type(fitted).__name__}.")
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

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from fricxr import schema
    >>> from fricxr.friction.fitting import fit, friction_model
    >>> v = np.logspace(-6, 0, 25)
    >>> mu1, ac = 0.1 * (v / 1e-3) ** 0.15, 2e-3 * (v / 1e-3) ** -0.1            # mu_hys per unit b, A_c/A_0
    >>> mu = friction_model(v, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]   # b, tau0, vc, E_inf/E_0, n, sigma0
    >>> noisy = mu * np.exp(0.02 * np.random.default_rng(1).standard_normal(v.size))
    >>> meas = fricxr.constructors.friction_dataset(v, noisy[None], dims=("condition", "velocity"), coords={"condition": ["dry"]})
    >>> basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)},
    ...                    coords={"velocity": v})
    >>> fitted = fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3, b=7.0)
    >>> one = fricxr.friction.fit_result(fitted, condition="dry")
    >>> round(float(one["tau0"]) / 15e3, 1), one["tau0"].attrs["units"]
    (1.0, 'Pa')
    """
    params = fit_parameters(fitted, condition, **indexers)
    sel = fitted.sel(condition=condition, **indexers)
    stored = SimpleNamespace(params=params, success=bool(int(sel["fit_success"])),
                             message=str(sel["fit_message"].values), method="leastsq",
                             ndata=int(sel["ndata"]), nvarys=int(sel["nvarys"]),
                             **{k: float(sel[k]) for k in ("chisqr", "redchi", "aic", "bic")})
    return to_dataset(stored)


__all__ = ["fit_parameters", "fit_result"]
