"""The one rule for labelled inputs (docs/CONVENTIONS.md, "Labelled inputs").

Every entry point of fricxr resolves its unit-bearing arguments here:

* :func:`magnitude` — a number, array, DataArray or pint-style string
  (``"50 degF"``, ``"12.3 kPa"``, ``"1/mm"``) as plain numbers in a canonical unit;
* :func:`as_dataarray` — the same as a float DataArray in canonical units, its
  coordinates converted, a 1-D array over its own dimension labelled with the
  values actually used;
* :func:`check_dtype` — datetime, timedelta, string, complex and object values
  are refused where numbers are meant.

The rule: units on the data or on the coordinate are honoured and converted; when
both carry units they must be the same unit; a 1-D DataArray whose data and own
coordinate (the coordinate named like its dimension, e.g. velocity over
``velocity``) differ in values or units is refused with a SchemaError naming both;
plain numbers are in the canonical unit.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import xarray as xr

from . import units as _units
from .errors import FricxrTypeError, SchemaError, UnitError
from .registry import PSD_UNITS, VARIABLES

__all__ = ["magnitude", "as_dataarray", "check_dtype", "NON_NUMERIC_KINDS", "to_canonical_units",
           "canonical_unit_in"]

#: numpy dtype kinds that never hold a physical quantity
NON_NUMERIC_KINDS = {"M": "datetime", "m": "timedelta", "U": "string", "S": "bytes", "c": "complex",
                     "O": "object", "V": "structured"}

#: relative tolerance within which data and their own coordinate count as the same values
SAME_VALUES_RTOL = 1e-9


def check_dtype(dtype, name: str, what: str) -> None:
    """Refuse non-numeric values of a physical quantity (FricxrTypeError naming it).

    Examples
    --------
    >>> check_dtype(np.dtype(float), "velocity", "simulate")
    >>> check_dtype(np.dtype("datetime64[ns]"), "velocity", "simulate")
    Traceback (most recent call last):
    ...
    fricxr.errors.FricxrTypeError: simulate: velocity holds datetime values (datetime64[ns]); ...
    """
    kind = np.dtype(dtype).kind
    if kind in NON_NUMERIC_KINDS:
        raise FricxrTypeError(f"{what}: {name} holds {NON_NUMERIC_KINDS[kind]} values ({dtype}); give real numbers "
                              "in its unit (e.g. convert times or text to floats first).")


def _unit_of(attrs, name, what):
    unit = attrs.get("units")
    if unit is not None and not isinstance(unit, str):
        raise UnitError(f"{what}: {name} has a non-text attrs['units'] ({unit!r}); set a unit string.")
    return unit


def _convert(values, unit, canonical, name, what):
    """Values in ``unit`` (None: already canonical) converted to ``canonical`` (lazy-safe affine map)."""
    if unit is None or _units.same_unit(unit, canonical):
        return values
    factor, offset = _units.affine_map(unit, canonical, what=f"{what}: {name}")
    if offset and factor != 1.0:
        ratio = _small_ratio(factor, offset)
        if ratio is not None:   # e.g. degF -> degC as (5 x - 160) / 9: exact at whole degrees
            num, off, den = ratio
            return (values * num + off) / den
    return values * factor + offset if offset else values * factor


def _small_ratio(factor, offset):
    """(num, off, den) with factor = num/den and offset = off/den in small integers, or None."""
    f, o = Fraction(factor).limit_denominator(1000), Fraction(offset).limit_denominator(1000)
    if not (math.isclose(float(f), factor, rel_tol=1e-14) and math.isclose(float(o), offset, rel_tol=1e-14)):
        return None
    den = math.lcm(f.denominator, o.denominator)
    return float(f * den), float(o * den), float(den)


def _text(value, canonical, name, what):
    if not _units._QUANTITY.match(value):
        raise FricxrTypeError(f"{what}: {name} = {value!r} is not a number; give a float in {canonical} "
                              f"or a quantity such as '1.5 {canonical}'.")
    number, unit = _units.parse_quantity(value, what=f"{what}: {name}")
    if unit is None:
        return np.asarray(number)
    return np.asarray(_convert(number, unit, canonical, name, what), dtype=float)


def magnitude(value, canonical: str, *, name: str = "value", what: str = "fricxr") -> np.ndarray:
    """``value`` as a float ndarray in the unit ``canonical``.

    Parameters
    ----------
    value : number, array_like, str, DataArray or pint Quantity
        Numbers are taken in ``canonical``; a string is a number with a unit
        (``"50 degF"``, ``"12.3 kPa"``, ``"1/mm"``); a DataArray's ``attrs["units"]``
        (or, without them, those of its own coordinate) are converted; a pint
        Quantity is converted through its unit.
    canonical : str
        The unit the caller computes in (``"m"``, ``"Pa"``, ``"degC"``, ``"1/m"`` ...).

    Raises
    ------
    UnitError, SchemaError, FricxrTypeError

    Examples
    --------
    >>> float(magnitude("50 degF", "degC"))
    10.0
    >>> import xarray as xr
    >>> magnitude(xr.DataArray([0.01, 0.02], dims="lag", attrs={"units": "mm"}), "m").tolist()
    [1e-05, 2e-05]
    """
    if isinstance(value, str):
        return _text(value, canonical, name, what)
    if isinstance(value, (bool, np.bool_)) or getattr(getattr(value, "dtype", None), "kind", "") == "b":
        raise FricxrTypeError(f"{what}: {name} = {value!r} is a bool, not a number; give a float in {canonical}.")
    if isinstance(value, xr.DataArray):
        return np.asarray(as_dataarray(value, name, canonical, what=what).values, dtype=float)
    if isinstance(value, xr.Dataset):
        raise FricxrTypeError(f"{what}: {name} must be a number, array or DataArray, got a Dataset.")
    if hasattr(value, "magnitude") and hasattr(value, "units") and not isinstance(value, np.ndarray):
        return np.asarray(_convert(np.asarray(value.magnitude, dtype=float), str(value.units), canonical, name, what))
    if isinstance(value, (list, tuple)) and any(isinstance(v, str) for v in value):
        return np.asarray([_text(v, canonical, name, what) if isinstance(v, str) else float(v) for v in value])
    arr = np.asarray(value)
    check_dtype(arr.dtype, name, what)
    try:
        return arr.astype(float)
    except (TypeError, ValueError):
        raise FricxrTypeError(f"{what}: {name} = {value!r} is not a number; give a float in {canonical}.") from None


def _own_coordinate(da, dim, canonical, name, what):
    """Data and coordinate of a 1-D DataArray over ``dim``, resolved by the rule (both canonical, equal)."""
    coord = da[dim]
    check_dtype(coord.dtype, f"{name}'s coordinate {dim!r}", what)
    du, cu = _unit_of(da.attrs, name, what), _unit_of(coord.attrs, f"coordinate {dim!r}", what)
    if du is not None and cu is not None and not _units.same_unit(du, cu):
        raise SchemaError(f"{what}: {name} is in {du!r} but its own coordinate {dim!r} in {cu!r}; a 1-D array over "
                          f"its own dimension must carry one unit (set both to {canonical!r}, or drop the "
                          f"coordinate with da.drop_vars({dim!r})).")
    unit = du if du is not None else cu
    lazy = _convert(da.variable.data.astype(float), unit, canonical, name, what)   # dask stays dask
    data = np.asarray(lazy)
    cvals = np.asarray(_convert(coord.values.astype(float), unit, canonical, name, what))
    same = np.isclose(data, cvals, rtol=SAME_VALUES_RTOL, atol=0.0) | (np.isnan(data) & np.isnan(cvals))
    if not np.all(same):
        bad = ~same
        raise SchemaError(
            f"{what}: {name} values {data[bad][:3].tolist()} differ from its own coordinate {dim!r} "
            f"{cvals[bad][:3].tolist()} ({canonical}); fricxr computes with the values it labels, so give one: "
            f"drop the coordinate (da.drop_vars({dim!r})) or make the data equal to it.")
    return lazy, data   # the coordinate: the values computed with


def as_dataarray(value: xr.DataArray, name: str, canonical: str, *, what: str = "fricxr") -> xr.DataArray:
    """A DataArray as a float DataArray in ``canonical`` with canonical coordinates.

    A 1-D DataArray over its own dimension ``name`` (velocity over ``velocity``)
    follows the rule of this module and comes back with data and coordinate equal,
    in ``canonical``; other coordinates with units are converted to their canonical
    unit (``fricxr.registry.VARIABLES``).  Lazy (dask) data stay lazy except for the
    own-coordinate case, which is small by nature.

    Examples
    --------
    >>> import xarray as xr
    >>> v = xr.DataArray([10.0, 20.0], dims="velocity", coords={"velocity": ("velocity", [10.0, 20.0],
    ...                  {"units": "mm/s"})})
    >>> out = as_dataarray(v, "velocity", "m/s")
    >>> out.values.tolist(), out.velocity.values.tolist(), out.attrs["units"]
    ([0.01, 0.02], [0.01, 0.02], 'm/s')
    """
    check_dtype(value.dtype, name, what)
    attrs = {**value.attrs, "units": canonical}
    if value.ndim == 1 and value.dims[0] == name and name in value.coords:
        data, coord = _own_coordinate(value, name, canonical, name, what)
        coord_attrs = {**value[name].attrs, "units": canonical}
        rest = {k: c for k, c in value.coords.items() if k != name}
        out = xr.DataArray(data, dims=(name,), coords=rest, name=value.name, attrs=attrs)
        return out.assign_coords({name: (name, coord, coord_attrs)})
    for key, coord in value.coords.items():
        if key in VARIABLES and VARIABLES[key][0] != "1":
            check_dtype(coord.dtype, f"{name}'s coordinate {key!r}", what)
    out = value
    if any("units" in c.attrs and k in VARIABLES for k, c in value.coords.items()):
        out = to_canonical_units(value.to_dataset(name="_value"))["_value"].rename(value.name)
    out = _convert(out.astype(float), _unit_of(value.attrs, name, what), canonical, name, what)
    out.attrs = attrs
    if value.ndim == 1 and value.dims[0] == name:   # over its own dim without a coordinate: label it
        out = out.assign_coords({name: (name, np.asarray(out.values), {"units": canonical})})
    return out


def canonical_unit_in(ds, name: str) -> str | None:
    """Canonical unit of variable ``name`` in the context of ``ds`` (None if not canonical).

    Only ``psd`` depends on its dataset: m^3 for a profile PSD, m^4 for an areal one
    (``attrs["psd_dimension"]`` of the variable or of the dataset).
    """
    if name not in VARIABLES:
        return None
    if name == "psd":
        dim = ds[name].attrs.get("psd_dimension", getattr(ds, "attrs", {}).get("psd_dimension", 1))
        try:
            return PSD_UNITS[int(dim)]
        except (KeyError, TypeError, ValueError):
            raise SchemaError(f"psd: attrs['psd_dimension'] is {dim!r}; set 1 (profile PSD, m^3) "
                              "or 2 (isotropic areal PSD, m^4).") from None
    return VARIABLES[name][0]


def _converted(var: xr.DataArray, name: str, canon: str, kind: str) -> xr.DataArray:
    unit = var.attrs["units"]
    if not isinstance(unit, str):
        raise UnitError(f"{kind}: {name!r} has a non-text attrs['units'] ({unit!r}); set a unit string such as {canon!r}.")
    if _units.same_unit(unit, canon):
        return var
    factor, offset = _units.affine_map(unit, canon, what=f"{kind}: {name!r}")
    if var.dtype.kind not in "fiu":
        raise UnitError(f"{kind}: {name!r} has units {unit!r} but holds {var.dtype} values; give numbers.")
    out = var.astype(float) * factor + offset if offset else var.astype(float) * factor
    out.attrs = {**var.attrs, "units": canon}
    if unit != canon:
        out.attrs.setdefault("original_units", unit)
    return out


def _in_canonical_units(ds: xr.Dataset, what: str) -> xr.Dataset:
    """A shallow copy of ``ds`` with every canonical variable and coordinate that has units converted."""
    out = ds.copy(deep=False)
    new_coords, new_vars = {}, {}
    for name in list(out.variables):
        var = out[name]
        canon = canonical_unit_in(out, name)
        if canon is None or "units" not in var.attrs:
            continue
        converted = _converted(var, name, canon, what)
        if converted is not var:
            (new_coords if name in out.coords else new_vars)[name] = converted
    for name, var in new_vars.items():
        out[name] = var.variable
    if new_coords:
        out = out.assign_coords({k: (v.dims, v.data, v.attrs) for k, v in new_coords.items()})
    return out


def to_canonical_units(ds):
    """Return a copy of ``ds`` with every canonical variable and coordinate in its canonical unit.

    Like :func:`conform` without the validation (lazy for dask arrays).

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> mm = xr.Dataset({"height": ("x", np.ones(4), {"units": "um"})}, coords={"x": ("x", np.arange(4.0), {"units": "mm"})})
    >>> si = fricxr.to_canonical_units(mm)
    >>> float(si["height"][0]), si["x"].values.tolist(), si["x"].attrs["units"]
    (1e-06, [0.0, 0.001, 0.002, 0.003], 'm')
    """
    if not isinstance(ds, (xr.Dataset, xr.DataArray)):
        raise FricxrTypeError(f"to_canonical_units: expected an xarray Dataset or DataArray, got {type(ds).__name__}.")
    is_da = isinstance(ds, xr.DataArray)
    out = _in_canonical_units(ds.to_dataset(name=ds.name or "_value") if is_da else ds, "to_canonical_units")
    return out[ds.name or "_value"] if is_da else out
