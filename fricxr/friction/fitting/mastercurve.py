"""Friction master curves: mu(v) measured at several temperatures shifted to one reference temperature.

As in Grosch's experiments, friction measured at temperature T and velocity v
equals friction at the reference temperature and the reduced velocity
``a_T v``, with the a_T of the rubber's DMA shift table (THEORY.md §8).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import FitError, FricxrTypeError
from ...dma import rereference
from ... import schema
from ...schema import conform


def _shift_at(shifts, temperature, what):
    """log10 a_T at ``temperature`` [degC], interpolated over the table as the DMA stage does
    (cubic spline, exact at tabulated temperatures; :func:`fricxr.dma.pairs.reference_weights`)."""
    from ...dma.pairs import spline_at

    t = np.asarray(shifts["temperature"].values, dtype=float)
    la = np.asarray(shifts["log_aT"].values, dtype=float)
    ok = np.isfinite(la)
    t, la = t[ok], la[ok]
    temperature = np.atleast_1d(np.asarray(temperature, dtype=float))
    if not t.size:
        raise FitError("friction_master_curve: the shift table has no finite log_aT; give a DMA shift table.")
    outside = temperature[(temperature < t.min() - 1e-9) | (temperature > t.max() + 1e-9)]
    if outside.size:
        raise FitError(f"friction_master_curve: {what} {list(outside)} degC lie outside the shift table "
                       f"({t.min():g} to {t.max():g} degC); extend the DMA shift table or drop those temperatures.")
    return spline_at(t, la, temperature)


def friction_master_curve(mu, shifts, reference_temperature=None):
    """Shift mu(v) measured at several temperatures to one reference temperature (THEORY.md §8).

    Friction at temperature T and velocity v is placed at the reduced
    velocity ``v_reduced = a_T v`` of the reference temperature, with
    log10 a_T of the DMA shift table interpolated over temperature as the
    DMA stage does (cubic spline, exact at the tabulated temperatures); another
    reference temperature re-references the table with
    :func:`fricxr.dma.rereference`.

    Parameters
    ----------
    mu : xarray.Dataset or DataArray
        Friction (``mu`` over ``velocity`` [m/s] and ``temperature`` [degC];
        other dims such as ``condition`` are kept; units attrs converted).
    shifts : xarray.Dataset
        Shift table: ``log_aT`` over ``temperature`` with
        ``attrs['reference_temperature']`` (schema kind ``"shifts"``).
    reference_temperature : float, optional
        Reference temperature [degC] of the result (default: the shift
        table's); the table is re-referenced by interpolation.

    Returns
    -------
    xarray.Dataset
        Friction Dataset with ``mu`` over the reduced ``velocity`` [m/s]
        (all points of all temperatures, sorted), coordinates
        ``source_temperature`` [degC], ``measured_velocity`` [m/s] and
        ``log_aT`` per point, and ``attrs['reference_temperature']``.

    Raises
    ------
    FitError
        A measured temperature (or the reference) outside the shift table, or
        two points at the same reduced velocity.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from fricxr import constructors
    >>> from fricxr.friction import friction_master_curve
    >>> v = np.logspace(-4, -1, 4)
    >>> mu = constructors.friction_dataset(v, np.ones((2, 4)), dims=("temperature", "velocity"),
    ...                      coords={"temperature": [20.0, 40.0]})
    >>> shifts = xr.Dataset({"log_aT": ("temperature", [0.0, -2.5], {"units": "1"})},
    ...                     coords={"temperature": ("temperature", [20.0, 40.0], {"units": "degC"})},
    ...                     attrs={"reference_temperature": 20.0})
    >>> mc = friction_master_curve(mu, shifts)
    >>> np.log10(mc["velocity"].values).round(1).tolist()
    [-6.5, -5.5, -4.5, -4.0, -3.5, -3.0, -2.0, -1.0]
    """
    return _master_curve(_as_friction(mu), _as_shifts(shifts), reference_temperature)


def _master_curve(ds, table, reference_temperature):
    t_ref = float(table.attrs["reference_temperature"]) if reference_temperature is None else \
        schema.check_parameter("reference_temperature", reference_temperature, what="friction_master_curve",
                               scalar=True)
    if not np.isfinite(t_ref) or t_ref <= -273.15:
        raise FitError(f"friction_master_curve: reference_temperature={reference_temperature!r} is not a temperature "
                       "above absolute zero [degC].")
    if reference_temperature is not None and t_ref != float(table.attrs["reference_temperature"]):
        _shift_at(table, [t_ref], "the reference temperature")  # inside the table, else a FitError
        table = rereference(table, t_ref)
    temps = np.asarray(ds["temperature"].values, dtype=float)
    log_at = _shift_at(table, temps, "measured temperatures")
    stacked = ds["mu"].stack(point=("temperature", "velocity"))
    t_pt = stacked["temperature"].values.astype(float)
    v_pt = stacked["velocity"].values.astype(float)
    la_pt = np.interp(t_pt, np.sort(temps), log_at[np.argsort(temps)])
    v_red = v_pt * 10.0 ** la_pt
    order = np.argsort(v_red, kind="stable")
    if np.unique(v_red).size != v_red.size:
        raise FitError("friction_master_curve: two points fall on the same reduced velocity (equal a_T v at two "
                       "temperatures); drop one of the duplicated temperatures or velocities.")
    out = stacked.drop_vars(["point", "temperature", "velocity"]).isel(point=order).rename(point="velocity")
    out = out.assign_coords(
        velocity=("velocity", v_red[order], {"units": "m/s", "long_name": "reduced velocity a_T v"}),
        source_temperature=("velocity", t_pt[order], {"units": "degC",
                                                      "long_name": "temperature the point was measured at"}),
        measured_velocity=("velocity", v_pt[order], {"units": "m/s", "long_name": "measured sliding velocity"}),
        log_aT=("velocity", la_pt[order], {"units": "1", "long_name": "log10 of the shift factor a_T"}))
    res = out.to_dataset(name="mu")
    res["mu"].attrs = dict(ds["mu"].attrs)
    res.attrs = {**ds.attrs, "reference_temperature": t_ref,
                 "comment": "friction master curve: mu(T, v) placed at v_reduced = a_T v (THEORY.md §8)"}
    return conform(res, "friction")


def _as_friction(mu):
    if isinstance(mu, xr.DataArray):
        mu = mu.to_dataset(name=mu.name or "mu")
    if not isinstance(mu, xr.Dataset):
        raise FricxrTypeError(f"friction_master_curve: mu must be a friction Dataset or DataArray, got {type(mu).__name__}.")
    ds = conform(mu, "friction")
    if "temperature" not in ds["mu"].dims:
        raise FitError("friction_master_curve: mu has no 'temperature' dim; give mu(v) measured at several "
                       "temperatures, e.g. xr.concat(curves, dim='temperature').")
    if "temperature" not in ds.coords:
        raise FitError("friction_master_curve: the 'temperature' dim has no coordinate; assign the temperatures [degC].")
    return ds


def _as_shifts(shifts):
    if not isinstance(shifts, xr.Dataset):
        raise FricxrTypeError(f"friction_master_curve: shifts must be a Dataset with log_aT over temperature, got "
                              f"{type(shifts).__name__}.")
    table = conform(shifts, "shifts")
    if set(table["log_aT"].dims) != {"temperature"}:
        raise FitError(f"friction_master_curve: log_aT has dims {table['log_aT'].dims}; select one compound's shift "
                       "table (dims: temperature only).")
    return table


__all__ = ["friction_master_curve"]
