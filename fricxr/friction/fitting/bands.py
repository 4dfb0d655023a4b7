"""Confidence intervals of the fitted parameters and confidence bands of mu(v) (THEORY.md §8)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import FitError, FricxrTypeError
from .model import friction_model, jacobian_dry
from .settings import DryBasis

PARAMETERS = ("b", "tau0", "log10_vc")


def quantile(level=0.95, dof=None):
    """Two-sided Student-t (or normal when ``dof`` is None) quantile for a confidence level."""
    from scipy import stats

    return float(stats.norm.ppf(0.5 + level / 2) if dof is None or dof <= 0 else stats.t.ppf(0.5 + level / 2, dof))


def friction_band(velocity, basis, parameters, covariance, *, level=0.95, dof=None, method="delta", samples=2000,
                  seed=0):
    """Confidence band of the model mu(v) from the parameter covariance (Eqs. 8, 15, 16).

    ``method="delta"``: ``var mu(v) = g^T C g`` with ``g = d mu / d(b, tau0,
    log10_vc)`` and a Student-t (or normal) quantile. ``method="sampling"``:
    percentiles of mu(v) over ``samples`` parameter draws from the normal
    distribution with covariance C (captures the curvature in log10 vc).

    Parameters
    ----------
    velocity : ndarray, shape (N,)
        Velocity [m/s].
    basis : DryBasis
        mu_Hys(b = 1), A_c/A0, the pressure [Pa] and E_inf/E0, n of the model.
    parameters : (b, tau0, log10_vc)
        The fitted values; tau0 = 0 (or NaN) gives the wet band (hysteresis only).
    covariance : ndarray, shape (3, 3)
        Covariance over (b, tau0, log10_vc); NaN entries count as zero
        correlation where the diagonals are finite (e.g. b from a separate wet fit).
    level : float
        Two-sided confidence level.
    dof : int, optional
        Degrees of freedom for a Student-t quantile (normal when None; delta only).

    Returns
    -------
    lower, upper : ndarray [1]
        NaN where the needed variances are unknown.
    """
    if method not in ("delta", "sampling"):
        raise FitError(f"method={method!r}: use 'delta' or 'sampling'.")
    v = np.asarray(velocity, dtype=float)
    b, tau0, log10_vc = parameters
    mu1, ac = np.asarray(basis.mu1, float), np.asarray(basis.ac, float)
    modulus_ratio, n, pressure = basis.modulus_ratio, basis.n, basis.pressure
    wet = not np.isfinite(tau0) or tau0 == 0
    t0 = 0.0 if wet else tau0
    lv = log10_vc if np.isfinite(log10_vc) else 0.0
    cov = np.array(covariance, dtype=float, copy=True)
    diag = np.diag(cov).copy()
    cov = np.where(np.isfinite(cov), cov, 0.0)
    if wet:
        cov[1:, :] = 0.0
        cov[:, 1:] = 0.0
    if not np.isfinite(diag[0]) or (not wet and not np.all(np.isfinite(diag[1:]))):
        nan = np.full(v.shape, np.nan)
        return nan, nan.copy()
    if method == "sampling":
        draws = np.random.default_rng(seed).multivariate_normal([b, t0, lv], cov, size=int(samples))
        mus = friction_model(v, mu1, ac, draws[:, :1], draws[:, 1:2], 10.0 ** draws[:, 2:3], modulus_ratio, n,
                             pressure)[0]
        lo, hi = np.percentile(mus, [50 * (1 - level), 50 * (1 + level)], axis=0)
        return lo, hi
    mu = friction_model(v, mu1, ac, b, t0, 10.0 ** lv, modulus_ratio, n, pressure)[0]
    jac = jacobian_dry(v, mu1, ac, b, t0, lv, modulus_ratio, n, pressure)
    var = np.einsum("...i,ij,...j->...", jac, cov, jac)
    half = quantile(level, dof) * np.sqrt(np.maximum(var, 0.0))
    return mu - half, mu + half


def _b_condition(fitted):
    """The condition whose residuals determined b (its degrees of freedom give the quantile)."""
    conds = [str(c) for c in fitted["condition"].values]
    if bool(fitted.attrs.get("joint", 0)) or "wet" not in conds:
        return "dry"
    return "wet"


def confidence_intervals(fitted, level=0.95):
    """Lower and upper confidence limits of b, tau0 and vc (Student t; vc in log10 space).

    Returns
    -------
    xarray.Dataset
        ``<name>_lower``, ``<name>_upper`` for b, tau0, vc over the case dims.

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
    >>> limits = fricxr.friction.confidence_intervals(fitted)
    >>> bool(limits["tau0_lower"] < 15e3 < limits["tau0_upper"])       # the truth inside its 95 % interval
    True
    """
    if not isinstance(fitted, xr.Dataset) or "condition" not in fitted.dims:
        raise FricxrTypeError(f"confidence_intervals: expected the Dataset of fricxr.friction.fit (over 'condition'), got "
                              f"{type(fitted).__name__}.")
    out = xr.Dataset()
    conds = [str(c) for c in fitted["condition"].values]

    from scipy import stats   # on use: scipy.stats costs 0.25 s at import

    def q(cond):
        if cond not in conds:
            return xr.DataArray(np.nan)
        dof = (fitted["ndata"] - fitted["nvarys"]).sel(condition=cond, drop=True)
        return xr.apply_ufunc(lambda d: stats.t.ppf(0.5 + level / 2, np.where(d > 0, d, np.nan)), dof)

    qb, qd = q(_b_condition(fitted)), q("dry")
    for name, qq in (("b", qb), ("tau0", qd)):
        unit = fitted[name].attrs.get("units", "1")
        out[f"{name}_lower"] = (fitted[name] - qq * fitted[f"{name}_stderr"]).assign_attrs(units=unit)
        out[f"{name}_upper"] = (fitted[name] + qq * fitted[f"{name}_stderr"]).assign_attrs(units=unit)
    lv, lse = fitted["log10_vc"], fitted["log10_vc_stderr"]
    out["vc_lower"] = (10.0 ** (lv - qd * lse)).assign_attrs(units="m/s")
    out["vc_upper"] = (10.0 ** (lv + qd * lse)).assign_attrs(units="m/s")
    out.attrs["confidence_level"] = float(level)
    return out


def confidence_band(fitted, level=0.95, method="delta", samples=2000, seed=0):
    """Add ``mu_lower``/``mu_upper``: confidence band of mu(v) from the parameter covariance.

    Uses the stored ``mu_hys``/b (= mu1), ``contact_area_ratio``, standard
    errors and ``correlation`` of a :func:`fit` result (Eqs. 8, 15, 16);
    ``method`` is 'delta' (default) or 'sampling' (see :func:`friction_band`).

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
    >>> band = fricxr.friction.confidence_band(fitted)
    >>> inside = (band["mu_lower"] <= band["mu_simulated"]) & (band["mu_simulated"] <= band["mu_upper"])
    >>> bool(inside.all()), bool((band["mu_upper"] - band["mu_lower"]).max() < 0.2)
    (True, True)
    """
    if not isinstance(fitted, xr.Dataset) or "condition" not in fitted.dims:
        raise FricxrTypeError(f"confidence_band: expected the Dataset of fricxr.friction.fit (over 'condition'), got "
                              f"{type(fitted).__name__}.")
    if method not in ("delta", "sampling"):
        raise FitError(f"method={method!r}: use 'delta' or 'sampling'.")
    errors = [fitted[f"{k}_stderr"] for k in PARAMETERS]
    if int(fitted.attrs.get("b_fixed", 0)):
        errors[0] = errors[0].fillna(0.0)           # b given by the user: exact, it adds no width to the band
    sd = xr.concat(errors, dim="parameter").assign_coords(parameter=list(PARAMETERS))
    corr = fitted["correlation"].fillna(0.0)
    cov = corr * sd * sd.rename(parameter="parameter_2").assign_coords(parameter_2=list(PARAMETERS))
    dof = fitted["ndata"] - fitted["nvarys"]
    tau0 = xr.where(fitted["condition"] == "dry", fitted["tau0"], 0.0)

    def one(mu1, ac, b, t0, lv, c, r, nn, p, d):
        if not np.isfinite(b) or (t0 != 0 and not np.isfinite(t0)):
            nan = np.full(mu1.shape, np.nan)
            return nan, nan.copy()
        return friction_band(fitted["velocity"].values, DryBasis(mu1, ac, p, r, nn), (b, t0, lv), c, level=level,
                             dof=int(d) if d > 0 else None, method=method, samples=samples, seed=seed)

    lower, upper = xr.apply_ufunc(
        one, fitted["mu_hys"] / fitted["b"], fitted["contact_area_ratio"], fitted["b"], tau0, fitted["log10_vc"], cov,
        fitted["modulus_ratio"], fitted["n"], fitted["pressure"], dof,
        input_core_dims=[["velocity"], ["velocity"], [], [], [], ["parameter", "parameter_2"], [], [], [], []],
        output_core_dims=[["velocity"], ["velocity"]], vectorize=True)
    attrs = {"units": "1", "confidence_level": float(level),
             "method": ("delta method" if method == "delta" else f"{samples} parameter draws") + " from the parameter covariance"}
    out = fitted.copy()
    order = fitted["mu_simulated"].dims
    out["mu_lower"] = lower.transpose(*order).assign_attrs(long_name="lower confidence limit of the simulated friction", **attrs)
    out["mu_upper"] = upper.transpose(*order).assign_attrs(long_name="upper confidence limit of the simulated friction", **attrs)
    return out


__all__ = ["quantile", "friction_band", "confidence_intervals", "confidence_band", "PARAMETERS"]
