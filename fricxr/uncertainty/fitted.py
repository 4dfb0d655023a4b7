"""The band of a fitted friction curve: :func:`fit_band` (THEORY.md §17).

A :func:`fricxr.friction.fit` result carries b, τ0, v_c with their standard
errors and correlations per case, the adhesion constants it used and the
pressure; this module propagates them (and, when selected, the master curve's
and the surface's uncertainties) for every fitted condition: wet (hysteresis,
b only) and dry (b, τ0, v_c).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import SchemaError
from .propagate import propagate

__all__ = ["fit_band"]


def _pressure(fitted, pressure):
    if pressure is not None:
        return pressure
    if "pressure" not in fitted:
        raise SchemaError("fit_band: the fit result has no 'pressure'; pass pressure= [Pa].")
    values = np.unique(np.asarray(fitted["pressure"].values, float))
    values = values[np.isfinite(values)]
    return float(values[0]) if values.size == 1 else fitted["pressure"]


def fit_band(fitted, material, surface, *, pressure=None, sources="all", draws=200, seed=0, **engine_kwargs):
    """Quantiles of the fitted μ(v) per condition from the fit's (and the inputs') uncertainties.

    Parameters
    ----------
    fitted : xarray.Dataset
        :func:`fricxr.friction.fit` output (``condition`` wet and/or dry, ``velocity``).
    material, surface : xarray.Dataset
        The material and descriptors the fit used.
    pressure : float or DataArray, optional
        [Pa]; default the fit's ``pressure``.
    sources, draws, seed, **engine_kwargs
        As :func:`fricxr.uncertainty.propagate`.

    Returns
    -------
    xarray.Dataset
        ``mu_simulated_quantile`` over (``quantile``, ``condition``, case dims, ``velocity``) and
        ``mu_simulated_std``, with the attrs of the propagation.
    """
    if not isinstance(fitted, xr.Dataset) or "b" not in fitted or "condition" not in fitted.dims:
        raise SchemaError("fit_band: expected a fricxr.friction.fit result (b, tau0, vc over cases, condition).")
    p = _pressure(fitted, pressure)
    velocity = fitted["velocity"]
    parts, last = [], None
    for cond in [str(c) for c in fitted["condition"].values]:
        keep = ["b", "b_stderr"] + (["tau0", "tau0_stderr", "log10_vc", "log10_vc_stderr", "correlation",
                                     "modulus_ratio", "n"] if cond == "dry" else [])
        params = fitted[[k for k in keep if k in fitted]].assign_attrs(fitted.attrs)
        last = propagate(material, surface, velocity.values, p, params, sources=sources, draws=draws, seed=seed,
                         **engine_kwargs)
        parts.append(last[["mu_quantile", "mu_std"]].rename(mu_quantile="mu_simulated_quantile",
                                                            mu_std="mu_simulated_std"))
    out = xr.concat(parts, dim=fitted["condition"], coords="minimal", compat="override")
    out = out.transpose("quantile", "condition", ...)
    out.attrs = dict(last.attrs)
    return out
