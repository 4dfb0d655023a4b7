"""Labelled fits of the bifractal and monofractal HDC laws (THEORY.md §2.5).

Both fits run through one implementation, :func:`fricxr.surface.bifractal.fit_law_arrays`
(an ``lmfit.Model`` of ``log10 C_z`` whose parameter names are those of the
law's signature).  Every result carries ``roughness_flag`` (:data:`ROUGHNESS_FIT_FLAGS`) and a
:class:`~fricxr.errors.FitWarning` for each flag raised.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import fitresult, schema
from ..errors import FitWarning, SchemaError
from ..flags import Flags
from .bifractal import bifractal_hdc, fit_law_arrays, law_parameters, monofractal_hdc

#: flags of the roughness fits (``roughness_flag``); one FitWarning per raised flag
ROUGHNESS_FIT_FLAGS = Flags("roughness_flag", schema.VARIABLES["roughness_flag"][1],
                            ["not_converged", "at_bound", "not_moved", "poorly_determined", "no_second_range",
                             "outside_sampled_band"])

#: shortest mesoscopic range ξ∥/λ2 accepted as a second scaling range (0.3 decade)
MIN_RANGE_RATIO = 2.0

#: automatic lag window (``lag_max=None``): the HDC bends into its first plateau where the local
#: log-log slope falls below PLATEAU_SLOPE (meso slopes 2(3 - D1) stay above it for D1 < 2.75);
#: the window ends where it rises above it again (a longer-wave component) ...
PLATEAU_SLOPE = 0.5
#: ... between 1.25 and PLATEAU_FACTOR times the lag where the slope fell below PLATEAU_SLOPE
PLATEAU_FACTOR = 4.0


def auto_lag_max(lag, value):
    """Upper end [m] of the automatic fit window of an HDC, and the rule applied (THEORY.md §2.5).

    The local slope d ln C_z / d ln λ first falls below :data:`PLATEAU_SLOPE`
    where the HDC bends into its first plateau (λ_p, near ξ∥).  The window
    ends where the slope rises above it again (a longer-wave component:
    megatexture, unevenness, form), at least 1.25 λ_p, at most
    :data:`PLATEAU_FACTOR` λ_p and the largest lag.  Without a bend every
    lag is used (None).  A 20 m road profile at 1 mm is so fitted on its
    macro- and microtexture, not on its unevenness.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr.surface import bifractal_hdc
    >>> from fricxr.surface.fit import auto_lag_max
    >>> lag = np.logspace(-3, 0.5, 60)                   # 1 mm ... 3 m
    >>> c = bifractal_hdc(lag, 2.3, 2.15, 1e-3, 0.04, 0.01) + 2e-5 * lag ** 2   # + a long wave
    >>> end, rule = auto_lag_max(lag, c)
    >>> round(end, 4)                                    # m: past ξ∥ = 0.04, before the long wave
    0.1366
    """
    ok = np.isfinite(value) & (value > 0)
    lag, value = np.asarray(lag, float)[ok], np.asarray(value, float)[ok]
    if lag.size < 8:
        return None, "all lags (too few to look for a plateau)"
    slope = np.gradient(np.log(value), np.log(lag))
    bend = np.flatnonzero(slope < PLATEAU_SLOPE)
    if bend.size == 0:
        return None, f"all lags (no plateau: the local slope never falls below {PLATEAU_SLOPE:g})"
    i = int(bend[0])
    rise = np.flatnonzero((slope > PLATEAU_SLOPE) & (np.arange(lag.size) > i))
    end = lag[rise[0]] if rise.size else lag[-1]
    end = float(min(max(end, 1.25 * lag[i]), PLATEAU_FACTOR * lag[i], lag[-1]))
    rule = (f"auto: plateau from {lag[i]:.4g} m (local slope < {PLATEAU_SLOPE:g}); fit up to {end:.4g} m "
            f"(where the slope rises above {PLATEAU_SLOPE:g} again, within 1.25-{PLATEAU_FACTOR:g} x the plateau "
            "start and the largest lag)")
    return end, rule


BIFRACTAL = tuple(law_parameters(bifractal_hdc))
MONOFRACTAL = tuple(law_parameters(monofractal_hdc))


def _hdc_of(obj) -> xr.DataArray:
    if isinstance(obj, xr.DataArray):
        obj = obj.rename("hdc").to_dataset()
    return schema.conform(obj, "hdc")["hdc"]


def named(ds: xr.Dataset, names) -> xr.Dataset:
    """``ds`` with the schema's units and long_name on each fitted parameter (fit attrs kept)."""
    out = ds.copy(deep=False)
    for k in names:
        out[k] = schema.set_attrs(out[k], k)
    return out


def degenerate_flags(result, names, *, what: str, fit_range: str = "") -> tuple[int, list[str]]:
    """Flag value (:data:`ROUGHNESS_FIT_FLAGS`) and one message per problem of an lmfit result.

    Checks convergence, parameters at a bound (relative 1e-6 of the range end)
    or not moved from their start (relative 1e-9), and standard errors above
    half the value or not estimable.
    """
    flag, notes = 0, []
    if not getattr(result, "success", False):
        flag |= ROUGHNESS_FIT_FLAGS.bit("not_converged")
        notes.append(f"{what}: the optimiser did not converge ({getattr(result, 'message', '')}).")
    init = getattr(result, "init_values", {}) or {}
    for k in names:
        p = result.params[k]
        if not p.vary:
            continue
        if np.isclose(p.value, p.min, rtol=1e-6) or np.isclose(p.value, p.max, rtol=1e-6):
            flag |= ROUGHNESS_FIT_FLAGS.bit("at_bound")
            notes.append(f"{what}: parameter {k} = {p.value:.4g} sits at its bound [{p.min:.4g}, {p.max:.4g}]; "
                         f"the data {fit_range}may not contain that regime.")
        if k in init and np.isclose(p.value, init[k], rtol=1e-9, atol=0):
            flag |= ROUGHNESS_FIT_FLAGS.bit("not_moved")
            notes.append(f"{what}: parameter {k} = {p.value:.4g} did not move from its start; "
                         "the data do not constrain it.")
    poor = [k for k in names if result.params[k].vary and (
        result.params[k].stderr is None or not np.isfinite(result.params[k].stderr)
        or abs(result.params[k].stderr) > 0.5 * abs(result.params[k].value))]
    if poor:
        flag |= ROUGHNESS_FIT_FLAGS.bit("poorly_determined")
        notes.append(f"{what}: {poor} poorly determined (standard error above half the value or not "
                     f"estimable); a scaling range {fit_range}is probably too short or missing.")
    return flag, notes


def _one(lag, value, law, lag_min, lag_max):
    names = law_parameters(law)
    rule = "all lags" if lag_max == "all" else f"given: {lag_max} m"
    if lag_max is None:
        lag_max, rule = auto_lag_max(lag, value)
    elif lag_max == "all":
        lag_max = None
    result = fit_law_arrays(law, lag, value, lag_min=lag_min, lag_max=lag_max)
    ds = named(fitresult.to_dataset(result, names=names), names)
    used = result.fit_lag
    ds["hdc_fit"] = schema.set_attrs(xr.DataArray(law(lag, **result.best_values), dims="lag"), "hdc_fit")
    ds.attrs.update(fit_lag_min=float(used[0]), fit_lag_max=float(used[-1]), fit_npoints=int(used.size),
                    lag_window=rule)
    what = f"fit_{'bi' if 'lambda2' in names else 'mono'}fractal"
    flag, notes = degenerate_flags(result, names, what=what, fit_range=f"in [{used[0]:.3g}, {used[-1]:.3g}] m ")
    if "lambda2" in names and not result.params["xi_par"].value >= MIN_RANGE_RATIO * result.params["lambda2"].value:
        flag |= ROUGHNESS_FIT_FLAGS.bit("no_second_range")
        notes.append(f"{what}: xi_par / lambda2 = {result.params['xi_par'].value / result.params['lambda2'].value:.3g} "
                     f"< {MIN_RANGE_RATIO:g}; the HDC shows no second scaling range (use fit_monofractal).")
    for note in notes:
        warnings.warn(note, FitWarning, stacklevel=5)
    return ROUGHNESS_FIT_FLAGS.attach(ds, xr.DataArray(np.int32(flag)))


def _fit(obj, law, step, lag_min, lag_max):
    if isinstance(lag_max, str) and lag_max != "all":
        raise SchemaError(f"{step}: lag_max={lag_max!r}; give a length in m, None (automatic window) or 'all'.")
    lag_min, lag_max = (v if v is None or (isinstance(v, str) and v == "all")
                        else schema.check_parameter("lag", v, what=f"{step}: {name}", scalar=True)
                        for name, v in (("lag_min", lag_min), ("lag_max", lag_max)))  # lengths [m], converted
    h = _hdc_of(obj)
    lag = h["lag"].values
    rest = [d for d in h.dims if d != "lag"]
    if not rest:
        out = _one(lag, h.values, law, lag_min, lag_max)
    else:
        stacked = h.stack(case=rest).transpose("case", "lag").compute()
        parts = [_one(lag, stacked.isel(case=i).values, law, lag_min, lag_max)
                 for i in range(stacked.sizes["case"])]
        attrs = {k: [p.attrs[k] for p in parts] for k in ("fit_lag_min", "fit_lag_max", "chisqr", "lag_window")}
        out = xr.concat(parts, dim="case", combine_attrs="drop").assign_coords(case=stacked["case"]).unstack("case")
        out.attrs.update({k: str(v) for k, v in attrs.items()})
    out = out.assign_coords(lag=h["lag"])
    out = schema.annotate(out)
    out.attrs["model"] = step
    source = {**h.attrs, **getattr(obj, "attrs", {})}
    for key in ("sampling_step", "undefined_count"):   # of the data behind the HDC
        if key in source:
            out.attrs[key] = source[key]
    return schema.add_provenance(out, f"surface.{step}", parameters={"lag_min": lag_min, "lag_max": lag_max})


def fit_bifractal(hdc, *, lag_min: float | None = None, lag_max: float | str | None = None) -> xr.Dataset:
    """Fit the three-regime bifractal HDC (THEORY.md §2.5, Eqs. 3-4) in log space.

    Parameters
    ----------
    hdc : xarray.Dataset or DataArray
        ``hdc`` [m^2] over ``lag`` [m] (from :func:`fricxr.surface.hdc`; other
        length units in ``attrs["units"]`` are converted); other dims (e.g.
        ``line``) are fitted case by case.
    lag_min : float, optional
        Smallest lag fitted [m] (default: the smallest with a positive, finite HDC).
    lag_max : float, None or 'all'
        Largest lag fitted [m].  None (default): the automatic window of
        :func:`auto_lag_max` — up to the end of the first plateau (at most
        4 × its start), so a long profile (a 20 m road at 1 mm) is fitted on
        its macro/microtexture and not on megatexture or unevenness; 'all':
        every lag (the HDC's own lags reach L/4 of the profile).

    Returns
    -------
    xarray.Dataset
        ``D1``, ``D2`` [1], ``xi_perp``, ``xi_par``, ``lambda2`` [m] with
        ``<name>_stderr``, ``correlation`` (fricxr.fitresult convention), the
        fitted curve ``hdc_fit`` over ``lag``, ``roughness_flag`` with the booleans
        ``flag_<name>`` (:data:`ROUGHNESS_FIT_FLAGS`: not converged, a parameter at a
        bound or not moved from its start, poorly determined, no second
        range — ξ∥/λ2 below :data:`MIN_RANGE_RATIO`; each raised flag also
        gives a FitWarning) and attrs
        ``fit_lag_min``, ``fit_lag_max`` [m] (the range actually used) and
        ``lag_window`` (the rule that chose it).

    Raises
    ------
    FitError
        Too few usable points or no bifractal shape.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from fricxr.surface import bifractal_hdc, fit_bifractal
    >>> lag = np.logspace(-6, -2, 40)
    >>> truth = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6)
    >>> c = xr.Dataset({"hdc": ("lag", bifractal_hdc(lag, **truth), {"units": "m^2"})},
    ...                coords={"lag": ("lag", lag, {"units": "m"})})
    >>> fit = fit_bifractal(c)
    >>> round(float(fit.D1), 3), round(float(fit.D2), 3), int(fit.roughness_flag)
    (2.37, 2.14, 0)
    """
    return _fit(hdc, bifractal_hdc, "fit_bifractal", lag_min, lag_max)


def fit_monofractal(hdc, *, lag_min: float | None = None, lag_max: float | str | None = None) -> xr.Dataset:
    """Fit ``ξ⊥² min(λ/ξ∥, 1)^{2(3-D1)}`` (one scaling range, THEORY.md §2.5) in log space.

    Same inputs, implementation and outputs as :func:`fit_bifractal`, with the
    parameters ``D1``, ``xi_perp``, ``xi_par``.

    Examples
    --------
    >>> import numpy as np
    >>> lag = np.logspace(-6, -2, 30)
    >>> c = xr.Dataset({"hdc": ("lag", fricxr.surface.monofractal_hdc(lag, 2.4, 1e-4, 1e-3), {"units": "m^2"})},
    ...                coords={"lag": ("lag", lag, {"units": "m"})})                   # exact data
    >>> fit = fricxr.surface.fit_monofractal(c)
    >>> round(float(fit["D1"]), 3), round(float(fit["xi_par"]) * 1e3, 3)            # D1, xi_par [mm]
    (2.4, 1.0)
    """
    return _fit(hdc, monofractal_hdc, "fit_monofractal", lag_min, lag_max)


__all__ = ["fit_bifractal", "fit_monofractal", "auto_lag_max", "ROUGHNESS_FIT_FLAGS", "degenerate_flags", "named"]
