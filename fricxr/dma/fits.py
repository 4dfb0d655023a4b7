"""Fits of shift-factor laws to a shift table (THEORY.md §3.2): WLF and Arrhenius, with lmfit."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import fitresult, schema
from ..errors import FitError, FitWarning, SchemaError
from ..flags import Flags
from . import laws


def _select(shifts, variable, temperature_range, what):
    if not isinstance(shifts, xr.Dataset):
        raise SchemaError(f"{what}: expected a shift table Dataset (from shift_factors), got {type(shifts).__name__}.")
    shifts = schema.conform(shifts, "shifts")
    if variable not in shifts:
        raise SchemaError(f"{what}: shift table has no {variable!r}; available: {list(shifts.data_vars)}.")
    da = shifts[variable]
    extra = [d for d in da.dims if d != "temperature"]
    if extra:
        raise SchemaError(f"{what}: {variable!r} has extra dims {extra}; fit one case at a time "
                          f"(e.g. shifts.isel({extra[0]}=0)), or call {what} on the whole table.")
    t = shifts["temperature"].values.astype(float)
    y = da.values.astype(float)
    se = shifts[f"{variable}_stderr"].values.astype(float) if f"{variable}_stderr" in shifts else np.full(t.size, np.nan)
    keep = np.isfinite(y)
    if temperature_range is not None:
        lo, hi = temperature_range_in_degC(temperature_range, what)
        keep &= (t >= (-np.inf if lo is None else lo)) & (t <= (np.inf if hi is None else hi))
    return t[keep], y[keep], se[keep]


def temperature_range_in_degC(pair, what):
    """(lo, hi) [degC] of a temperature range (None for an open side; units attrs and '300 K' converted)."""
    try:
        lo, hi = pair
    except (TypeError, ValueError):
        raise SchemaError(f"{what}: temperature_range={pair!r}; give (low, high) in degC, None for an open side.") from None
    return tuple(None if t is None else schema.check_parameter("temperature", t, what=f"{what}: temperature_range",
                                                               scalar=True) for t in (lo, hi))


def _weights(se, floor):
    se = np.where(np.isfinite(se), se, 0.0)
    return 1.0 / np.sqrt(se ** 2 + floor ** 2)


def _warn_bounds(result, what, only_stderr=False):
    for name, p in result.params.items():
        if not only_stderr and p.vary and (np.isclose(p.value, p.min, rtol=1e-6, atol=1e-9) or np.isclose(p.value, p.max, rtol=1e-6, atol=1e-9)):
            warnings.warn(f"{what}: parameter {name} = {p.value:.4g} sits at its bound; the law does not describe "
                          "the selected temperatures; restrict temperature_range.", FitWarning, stacklevel=3)
        if p.vary and p.stderr is None:
            warnings.warn(f"{what}: standard error of {name} could not be estimated (singular fit).", FitWarning,
                          stacklevel=3)


#: flags of a WLF fit (``wlf_flag``)
WLF_FLAGS = Flags("wlf_flag", "WLF fit flags", ("at_bound", "sign_reversed", "unphysical", "ill_conditioned"))

#: WLF constants outside these ranges are far from physical for an elastomer above Tg (THEORY.md §3.2)
WLF_PHYSICAL = {"C1": (1.0, 30.0), "C2": (20.0, 300.0)}


def wlf_temperature_range(temperature, log_aT):
    """The WLF branch of a shift table: the isotherms from the steepest step upwards (THEORY.md §3.2).

    Above the glass transition |d log a_T/dT| grows towards colder
    temperatures (WLF); below it the shifts follow an Arrhenius law with a
    smaller slope.  When the steepest step (3-point median of the step
    slopes) is not the coldest and the coldest step is clearly flatter (by
    20 %), the WLF range starts at its cold end, leaving at least four
    isotherms; otherwise every isotherm is used.

    Returns
    -------
    (float, float)
        [T_min, T_max] of the WLF branch [degC].
    """
    t = np.asarray(temperature, dtype=float)
    y = np.asarray(log_aT, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    order = np.argsort(t[ok])
    t, y = t[ok][order], y[ok][order]
    if t.size < 6:
        return float(t.min()), float(t.max())
    slope = -np.diff(y) / np.diff(t)
    smooth = np.array([np.median(slope[max(i - 1, 0):i + 2]) for i in range(slope.size)])
    k = int(np.argmax(smooth[: slope.size - 3]))          # keep at least four isotherms above
    if k > 0 and smooth[0] < 0.8 * smooth[k]:
        return float(t[k]), float(t.max())
    return float(t.min()), float(t.max())


def _wlf_flags(result, t, y, tref, c1, c2):
    """Flag bits and warning texts of a WLF fit."""
    bits, notes = 0, []
    if np.polyfit(t - tref, y, 1)[0] >= 0:
        bits |= WLF_FLAGS.bit("sign_reversed")
        notes.append("the shifts increase with temperature (sign-reversed: a_T > 1 above T_ref?); Ferry's convention "
                     "is log a_T < 0 above T_ref (THEORY.md §3.2): negate log_aT if the table uses the other sign")
    for name, p in result.params.items():
        if p.vary and (np.isclose(p.value, p.min, rtol=1e-6, atol=1e-9) or np.isclose(p.value, p.max, rtol=1e-6, atol=1e-9)):
            bits |= WLF_FLAGS.bit("at_bound")
            notes.append(f"{name} = {p.value:.4g} sits at its bound")
    (lo1, hi1), (lo2, hi2) = WLF_PHYSICAL["C1"], WLF_PHYSICAL["C2"]
    if not (lo1 <= c1 <= hi1 and lo2 <= c2 <= hi2):
        bits |= WLF_FLAGS.bit("unphysical")
        notes.append(f"C1 = {c1:.3g}, C2 = {c2:.3g} K are far from physical for an elastomer above Tg "
                     f"(C1 in [{lo1:g}, {hi1:g}], C2 in [{lo2:g}, {hi2:g}] K); only C1/C2 = {c1 / c2:.3g} 1/K "
                     "(the slope at T_ref) is determined: the shifts are nearly linear in T over the range")
    corr = (result.params["C1"].correl or {}).get("C2") if result.params["C1"].vary else None
    if corr is not None and abs(corr) > 0.999:
        bits |= WLF_FLAGS.bit("ill_conditioned")
        notes.append(f"C1 and C2 are correlated by {corr:.4f}")
    return bits, notes


def _case_dims(shifts, variable):
    if isinstance(shifts, xr.Dataset) and variable in shifts:
        return [d for d in shifts[variable].dims if d != "temperature"]
    return []


def _per_case(fit, shifts, name, **kwargs):
    """Fit every case of a shift table over case dims (e.g. ``sample``) and stack the results along them."""
    stacked = shifts.stack(_case=_case_dims(shifts, name))
    parts = [fit(stacked.isel(_case=k, drop=True), **kwargs) for k in range(stacked.sizes["_case"])]
    out = xr.concat(parts, dim="_case", combine_attrs="drop_conflicts", coords="minimal", compat="override")
    return out.assign_coords(_case=stacked["_case"]).unstack("_case")


def fit_wlf(shifts, *, temperature_range="auto", reference_temperature=None, weighted=True,
            stderr_floor=0.01) -> xr.Dataset:
    """Fit the WLF law log a_T = -C1 (T - Tr)/(C2 + T - Tr) (Ferry, C1 > 0; THEORY.md §3.2).

    Parameters
    ----------
    shifts : xarray.Dataset
        Shift table (``log_aT`` over ``temperature``, attrs ``reference_temperature``).
    temperature_range : 'auto', None or (float, float)
        Fit only isotherms in [Tmin, Tmax] degC.  'auto' (default): the WLF
        branch found from the data (:func:`wlf_temperature_range`: above the
        glass transition; fit the Arrhenius branch below with
        :func:`fit_arrhenius`); None: every isotherm.
    reference_temperature : float, optional
        Tr of the law [degC]; default the table's.  If it differs, an offset
        log a_T(Tr) is fitted as well (the table is referred to its own Tr).
    weighted : bool
        Weight points by 1/sqrt(stderr^2 + stderr_floor^2).
    stderr_floor : float
        Added in quadrature to each stderr [decades] (the reference isotherm has 0).

    Returns
    -------
    xarray.Dataset
        Fit result (:mod:`fricxr.fitresult` convention; over the case dims of
        ``log_aT``, one fit per case, when it has any) with ``C1`` [1], ``C2``
        [K], their ``_stderr``, ``C1_signed`` (the chapter's form),
        ``wlf_flag`` (``at_bound``, ``sign_reversed``, ``unphysical``,
        ``ill_conditioned``; any of them warns with a FitWarning and sets
        attrs ``fit_success`` = 0), attrs ``reference_temperature``,
        ``temperature_min``, ``temperature_max``, ``temperature_range_method``.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> law = fricxr.dma.fit_wlf(fricxr.dma.shift_factors(sweeps, 20.0))
    >>> round(float(law["C1"]), 2), round(float(law["C2"]), 1), int(law["wlf_flag"])   # C1 [1], C2 [K]
    (4.39, 96.8, 0)
    """
    if _case_dims(shifts, "log_aT"):
        return _per_case(fit_wlf, shifts, "log_aT", temperature_range=temperature_range,
                         reference_temperature=reference_temperature, weighted=weighted, stderr_floor=stderr_floor)
    if isinstance(temperature_range, str) and temperature_range != "auto":
        raise SchemaError(f"fit_wlf: temperature_range={temperature_range!r}; use 'auto', None or (Tmin, Tmax).")
    method = "given"
    if temperature_range == "auto":
        full_t, full_y, _ = _select(shifts, "log_aT", None, "fit_wlf")
        if full_t.size < 3:
            raise FitError(f"fit_wlf: only {full_t.size} finite log_aT values; need at least 3 isotherms.")
        temperature_range = wlf_temperature_range(full_t, full_y)
        method = ("auto: every isotherm" if temperature_range[0] <= full_t.min()
                  else f"auto: above the steepest step (glass transition near {temperature_range[0]:g} degC)")
    elif temperature_range is None:
        method = "every isotherm"
    t, y, se = _select(shifts, "log_aT", temperature_range, "fit_wlf")
    tref0 = float(shifts.attrs["reference_temperature"])
    tref = tref0 if reference_temperature is None else float(
        schema.check_parameter("reference_temperature", reference_temperature, what="fit_wlf"))
    offset_free = not np.isclose(tref, tref0)
    if t.size < 3 + offset_free:
        raise FitError(f"fit_wlf: only {t.size} isotherms in temperature_range={temperature_range}; need at least "
                       f"{3 + offset_free}. Widen the range.")
    c2_min = max(tref - t.min(), 0.0) + 1e-3
    slope = np.polyfit(t - tref, y, 1)[0]
    from .. import _lsq   # a three-parameter law needs no lmfit (whose import costs about a second)

    c2 = max(100.0, c2_min + 20.0)
    params = _lsq.parameters(("C2", c2, True, c2_min, 1e5), ("C1", max(-slope * c2, 0.1), True, 0.0, 1e4),
                             ("offset", 0.0, offset_free, -np.inf, np.inf))
    w = _weights(se, stderr_floor) if weighted else np.ones_like(y)
    x = t - tref

    def model(C1, C2, offset):
        return laws.wlf_log_aT(t, C1, C2, tref) + offset

    def jacobian(C1, C2, offset):          # log aT = -C1 x / (C2 + x) + offset
        return {"C1": -x / (C2 + x), "C2": C1 * x / (C2 + x) ** 2, "offset": np.ones_like(x)}

    result = _lsq.fit(model, params, y, w, jacobian)
    if not result.success:
        raise FitError(f"fit_wlf: the fit did not converge ({result.message}); restrict temperature_range.")
    _warn_bounds(result, "fit_wlf", only_stderr=True)
    out = fitresult.to_dataset(result, units={"C1": "1", "C2": "K", "offset": "1"})
    c1, c2 = float(out["C1"]), float(out["C2"])
    bits, notes = _wlf_flags(result, t, y, tref, c1, c2)
    if notes:
        warnings.warn("fit_wlf: " + "; ".join(notes) + " (see wlf_flag).", FitWarning, stacklevel=2)
        out.attrs["fit_success"] = 0
        out.attrs["fit_message"] = "; ".join(notes)
    out = WLF_FLAGS.attach(out, xr.DataArray(np.int32(bits)))
    out["C1_signed"] = xr.DataArray(-c1, attrs={"units": "1", "long_name": "C1 in the chapter's signed form"})
    out.attrs.update(reference_temperature=tref, temperature_min=float(t.min()), temperature_max=float(t.max()),
                     temperature_range_method=method, law="wlf",
                     convention="Ferry: log aT = -C1 (T-Tr)/(C2+T-Tr), C1 > 0")
    return schema.add_provenance(out, "dma.fit_wlf", parameters={"temperature_range": list(temperature_range)
                                                              if temperature_range is not None else None,
                                                              "weighted": weighted})


def fit_arrhenius(shifts, *, variable="log_aT", temperature_range=None, free_offset=None, weighted=True,
                  stderr_floor=0.01) -> xr.Dataset:
    """Fit log10 a = A (1/T - 1/Tr) + offset (T in K; THEORY.md §3.2) -> activation energy.

    Parameters
    ----------
    shifts : xarray.Dataset
        Shift table.
    variable : {'log_aT', 'log_bT_storage', 'log_bT_loss'}
        Which shift to fit.
    temperature_range : (float, float), optional
        Fit only isotherms in [Tmin, Tmax] degC (Arrhenius below Tg).
    free_offset : bool, optional
        Fit an offset (needed when the range excludes T_ref); default true for
        ``log_aT``, false for the vertical shifts (b_T(T_ref) = 1 by definition).

    Returns
    -------
    xarray.Dataset
        Fit result with ``slope`` A [K], ``offset`` [1], ``activation_energy``
        E_a = A R ln 10 [J/mol] and its stderr.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> law = fricxr.dma.fit_arrhenius(fricxr.dma.shift_factors(sweeps, 20.0))
    >>> round(float(law["activation_energy"]) / 1e3)                  # kJ/mol
    141
    """
    if _case_dims(shifts, variable):
        return _per_case(fit_arrhenius, shifts, variable, variable=variable, temperature_range=temperature_range,
                         free_offset=free_offset, weighted=weighted, stderr_floor=stderr_floor)
    t, y, se = _select(shifts, variable, temperature_range, "fit_arrhenius")
    tref = float(shifts.attrs["reference_temperature"])
    free_offset = (variable == "log_aT") if free_offset is None else bool(free_offset)
    if t.size < 2 + free_offset:
        raise FitError(f"fit_arrhenius: only {t.size} isotherms in temperature_range={temperature_range}; "
                       "widen the range.")
    u = 1.0 / (t + laws.T0_KELVIN) - 1.0 / (tref + laws.T0_KELVIN)
    from .. import _lsq   # linear in slope and offset: closed-form least squares, no lmfit

    start = np.polyfit(u, y, 1)[0] if u.size > 1 and np.ptp(u) > 0 else 1000.0
    params = _lsq.parameters(("slope", start, True, -np.inf, np.inf), ("offset", 0.0, free_offset, -np.inf, np.inf))
    w = _weights(se, stderr_floor) if weighted else np.ones_like(y)
    result = _lsq.fit(lambda slope, offset: slope * u + offset, params, y, w,
                      lambda slope, offset: {"slope": u, "offset": np.ones_like(u)}, linear=True)
    _warn_bounds(result, "fit_arrhenius")
    out = fitresult.to_dataset(result, units={"slope": "K", "offset": "1"})
    fac = laws.R_GAS * np.log(10.0)
    out["activation_energy"] = xr.DataArray(float(out["slope"]) * fac, attrs={"units": "J/mol",
                                            "long_name": "activation energy E_a = A R ln 10"})
    out["activation_energy_stderr"] = xr.DataArray(float(out["slope_stderr"]) * fac, attrs={"units": "J/mol"})
    out.attrs.update(reference_temperature=tref, temperature_min=float(t.min()), temperature_max=float(t.max()),
                     law="arrhenius", variable=variable)
    return schema.add_provenance(out, "dma.fit_arrhenius", parameters={"variable": variable,
                                                                    "temperature_range": temperature_range})


def wlf_shifts(temperature, fit) -> xr.DataArray:
    """log a_T of a :func:`fit_wlf` result at ``temperature`` [degC] (DataArray, array or number).

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> law = fricxr.dma.fit_wlf(fricxr.dma.shift_factors(sweeps, 20.0))
    >>> float(fricxr.dma.wlf_shifts(20.0, law))                 # a_T = 1 at the reference temperature
    0.0
    >>> fricxr.dma.wlf_shifts([0.0, 40.0], law).round(2).values.tolist()
    [1.14, -0.75]
    """
    if not isinstance(fit, xr.Dataset) or not {"C1", "C2"} <= set(fit.data_vars):
        raise SchemaError(f"wlf_shifts: expected the Dataset of fricxr.dma.fit_wlf (C1, C2), got {type(fit).__name__}.")
    from ..quantity import as_dataarray, magnitude

    if isinstance(temperature, xr.DataArray):
        t = as_dataarray(temperature, "temperature", "degC", what="wlf_shifts")
    else:
        values = np.asarray(magnitude(temperature, "degC", name="temperature", what="wlf_shifts"), float)
        t = xr.DataArray(values, dims=("temperature",) if values.ndim else ())   # a number gives a number
    vals = laws.wlf_log_aT(t.values, float(fit["C1"]), float(fit["C2"]), fit.attrs["reference_temperature"])
    vals = vals + float(fit["offset"]) if "offset" in fit else vals
    return schema.set_attrs(t.copy(data=vals).rename("log_aT"), "log_aT")


__all__ = ["fit_wlf", "fit_arrhenius", "wlf_shifts", "wlf_temperature_range", "WLF_FLAGS", "WLF_PHYSICAL"]
