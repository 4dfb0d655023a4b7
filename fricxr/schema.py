"""The fricxr data model: canonical names, dimensions, units and checks.

Every labelled object fricxr reads, makes or writes follows this module.
Quantities are SI (m, s, Pa, m/s, Hz), temperatures degC, filler contents phr;
the unit is the string ``attrs["units"]`` of each variable and coordinate.

Kinds of dataset (``kind`` argument of :func:`validate`)
--------------------------------------------------------
``"dma_sweep"``
    ``storage_modulus``, ``loss_modulus`` [Pa] over ``temperature`` [degC] and
    ``frequency`` [Hz]; ``attrs["deformation"]`` is ``"shear"`` or ``"tensile"``.
``"master_curve"``
    the same moduli over reduced ``frequency`` [Hz] with
    ``attrs["reference_temperature"]`` [degC].
``"shifts"``
    ``log_aT`` [decades] over ``temperature``; reduced frequency = a_T · f.
``"profile"``
    ``height`` [m] over ``x`` [m]; optionally a ``line`` dim (several scans)
    or ``y`` and ``x`` (areal scan).
``"hdc"``
    ``hdc`` [m^2] over ``lag`` [m].
``"descriptors"``
    surface descriptors ``D1``, ``D2``, ``xi_perp``, ``xi_par``, ``lambda2``
    (and ``s``) as scalars or over ``substrate``.
``"friction"``
    ``mu`` over ``velocity`` [m/s], optionally with ``filler`` [phr]
    (label coordinate ``sample``), ``substrate`` and ``condition``.
``"prony"``
    the material currency of the friction models: ``relaxation_strength`` [Pa]
    over ``relaxation_time`` [s] and ``equilibrium_modulus`` [Pa], with
    ``attrs["reference_temperature"]`` [degC] and ``attrs["deformation"]``.
``"psd"``
    ``psd`` over ``wavenumber`` [1/m] with ``attrs["psd_dimension"]``: 1 for a
    one-sided profile PSD [m^3], 2 for an isotropic areal PSD [m^4].

Entry points call :func:`conform`, which converts what they are given to the
canonical units, sorts the ordered coordinates of :data:`fricxr.registry.ORDERED` (data with
them; duplicates refused) and then validates; :func:`check_parameter` checks scalar
model and fit parameters against one table of physical ranges.
"""

from __future__ import annotations


import numpy as np
import xarray as xr

from . import units as _units
from .errors import FricxrTypeError, SchemaError, UnitError
from .quantity import _in_canonical_units, canonical_unit_in, check_dtype, to_canonical_units
from .registry import (DEFORMATIONS, KINDS, LABELS, MAX_PROFILE_HEIGHT, NON_NEGATIVE, ORDERED,  # noqa: F401
                       PSD_UNITS, QUANTITY_ATTRS, VARIABLES)
from .rules import quantity_attrs, sorted_along

# the canonical names, kinds and units live in the leaf module fricxr.registry (re-exported here)

def canonical_unit(name: str) -> str:
    """Canonical unit string of a canonical variable or coordinate name."""
    try:
        return VARIABLES[name][0]
    except KeyError:
        raise SchemaError(f"{name!r} is not a canonical fricxr name; known names: {sorted(VARIABLES)}") from None


def set_attrs(da: xr.DataArray, name: str | None = None, **extra) -> xr.DataArray:
    """Return ``da`` with the canonical ``units`` and ``long_name`` of ``name`` attached."""
    name = name or da.name
    unit, long_name = VARIABLES[name]
    da = da.copy(deep=False)
    da.attrs = {**da.attrs, "units": unit, "long_name": long_name, **extra}
    return da


def annotate(ds: xr.Dataset | xr.DataArray):
    """Attach canonical units/long_names to every canonical variable and coordinate lacking them."""
    out = ds.copy(deep=False)
    items = list(out.coords.items()) + (list(out.data_vars.items()) if isinstance(out, xr.Dataset) else [])
    for key, var in items:
        if key in VARIABLES and "units" not in var.attrs:
            unit, long_name = VARIABLES[key]
            var.attrs.update(units=unit, long_name=var.attrs.get("long_name", long_name))
    if isinstance(out, xr.DataArray) and out.name in VARIABLES and "units" not in out.attrs:
        out.attrs.update(units=VARIABLES[out.name][0], long_name=VARIABLES[out.name][1])
    return out


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------

#: values per block of the O(n) scans below (a block stays in the CPU cache; no full-size temporaries)
_BLOCK = 1 << 16


def _strictly(compare, values):
    """True if ``compare(values[i+1], values[i])`` holds for every i (blocks of one reused buffer; NaN fails)."""
    out = np.empty(min(_BLOCK, values.size - 1), dtype=bool)
    for i in range(0, values.size - 1, _BLOCK):
        later = values[i + 1:i + 1 + _BLOCK]
        part = out[:later.size]
        if not compare(later, values[i:i + later.size], out=part).all():
            return False
    return True


def _extremes(values):
    """(min, max) of the finite-or-infinite values of an array, NaN ignored; (nan, nan) if all NaN.

    Two passes without temporaries (``np.fmin``/``np.fmax`` skip NaN but not inf).
    """
    flat = np.ravel(values)
    if flat.size == 0:
        return np.nan, np.nan
    return float(np.fmin.reduce(flat)), float(np.fmax.reduce(flat))


def _coordinate_problem(values, dim, kind):
    """The SchemaError of a coordinate that failed the fast monotonicity scan (slow path, errors only)."""
    if not np.all(np.isfinite(values)):
        return SchemaError(f"{kind}: coordinate {dim!r} has NaN or inf values; drop or fix those entries.")
    ordered = np.sort(values)
    dup = ordered[1:][np.diff(ordered) == 0]
    if dup.size:
        return SchemaError(f"{kind}: coordinate {dim!r} has duplicated values {np.unique(dup)[:5]}; average or drop "
                           f"duplicates (e.g. ds.groupby('{dim}').mean()).")
    return SchemaError(f"{kind}: coordinate {dim!r} is not monotonic; sort it with ds.sortby('{dim}').")


def _check_coordinate(ds, dim, kind, positive):
    """Finite, strictly monotonic (hence unique) and, where required, positive: O(n), no sort."""
    if dim not in ds.coords:
        raise SchemaError(f"{kind}: dimension {dim!r} has no coordinate; assign one with .assign_coords({dim}=...).")
    coord = ds[dim]
    if dim not in LABELS:
        check_dtype(coord.dtype, f"coordinate {dim!r}", kind)
    if coord.dtype.kind not in "fiu":
        return
    values = np.asarray(coord.values)
    if values.dtype.kind != "f":
        values = values.astype(float)
    if values.size == 0:
        return
    # strictly monotonic with finite end points means finite everywhere (and unique); NaN fails the comparison
    monotonic = values.size == 1 or _strictly(np.greater, values) or _strictly(np.less, values)
    if not (monotonic and np.isfinite(values[0]) and np.isfinite(values[-1])):
        raise _coordinate_problem(values, dim, kind)
    if dim in positive and min(values[0], values[-1]) <= 0:
        raise SchemaError(f"{kind}: coordinate {dim!r} must be positive; found {values[values <= 0][:5]}.")


def _check_units(var, name, kind, canon=None):
    canon = canon if canon is not None else VARIABLES.get(name, (None,))[0]
    if canon is None:
        return
    unit = var.attrs.get("units")
    if unit is None:
        if canon == "1":
            return
        raise UnitError(f"{kind}: {name!r} has no attrs['units']; set it (canonical: {canon!r}).")
    _units.check_convertible(unit, canon, what=f"{kind}: {name!r}")
    if not _units.same_unit(unit, canon):
        raise UnitError(
            f"{kind}: {name!r} is in {unit!r}; fricxr works in {canon!r}. "
            f"Convert at the edge with fricxr.to_canonical_units(ds)."
        )


def validate(obj, kind: str):
    """Check that ``obj`` is a valid fricxr object of the given ``kind``.

    Checks dims, unique monotonic coordinates, units present and canonical,
    finite values (NaN allowed as a mask, inf never) and physical signs.
    Returns ``obj`` unchanged so that it can be used inline.

    Raises
    ------
    SchemaError, UnitError
        With a message naming the variable, the problem and the fix.

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> good = fricxr.constructors.profile_dataset(np.zeros(32), dx=1e-6)
    >>> fricxr.validate(good, "profile") is good
    True
    >>> bad = good.assign(height=good["height"].assign_attrs(units="furlong"))
    >>> try:
    ...     fricxr.validate(bad, "profile")
    ... except fricxr.FricxrError as exc:
    ...     print(type(exc).__name__)
    UnitError
    """
    if not isinstance(kind, str) or kind not in KINDS:
        raise SchemaError(f"unknown kind {str(kind)[:40]!r}; use one of {sorted(KINDS)}.")
    if isinstance(obj, xr.DataArray):
        if obj.name is None:
            raise SchemaError(f"{kind}: the DataArray has no name; name it, e.g. da.rename('{KINDS[kind]['vars'][0]}').")
        obj_ds = obj.to_dataset()
    elif isinstance(obj, xr.Dataset):
        obj_ds = obj
    else:
        raise FricxrTypeError(f"{kind}: expected an xarray Dataset or DataArray, got {type(obj).__name__}.")
    spec = KINDS[kind]
    known = {}  # (min, max) of variables already scanned
    for name in spec["vars"]:
        if name not in obj_ds.data_vars and name not in obj_ds.coords:
            raise SchemaError(f"{kind}: variable {name!r} is missing; present are {list(obj_ds.data_vars)}.")
    for dim in spec["dims"]:
        if dim not in obj_ds.dims:
            raise SchemaError(f"{kind}: dimension {dim!r} is missing; dims are {tuple(obj_ds.dims)}.")
        _check_coordinate(obj_ds, dim, kind, spec.get("positive", ()))
    for attr in spec.get("attrs", ()):
        if attr not in obj_ds.attrs:
            hint = "1 or 2" if attr == "psd_dimension" else "degC"
            raise SchemaError(f"{kind}: attrs[{attr!r}] is missing; set it ({hint}).")
    for attr, (unit, _) in QUANTITY_ATTRS.items():
        value = obj_ds.attrs.get(attr)
        if value is not None and (isinstance(value, (bool, np.bool_, str, bytes)) or np.ndim(value) != 0):
            raise SchemaError(f"{kind}: attrs[{attr!r}] = {value!r} is not one number in {unit}; convert it with "
                              f"fricxr.schema.conform(ds, {kind!r}) (which reads quantity strings such as '20 degC').")
    if kind == "prony" and obj_ds.attrs.get("deformation", "shear") not in DEFORMATIONS:
        raise SchemaError(f"prony: attrs['deformation'] is {obj_ds.attrs['deformation']!r}; set 'shear' (G) or 'tensile' (E).")
    if kind in ("dma_sweep", "master_curve"):
        deformation = obj_ds.attrs.get("deformation")
        if deformation not in DEFORMATIONS:
            raise SchemaError(f"{kind}: attrs['deformation'] is {deformation!r}; set 'shear' (G) or 'tensile' (E).")
    if kind == "profile":
        n = obj_ds.sizes["x"]
        if n < spec["min_points"]:
            raise SchemaError(f"profile: only {n} points along x; at least {spec['min_points']} are needed.")
        heights = obj_ds["height"].values
        lo, hi = known["height"] = _extremes(heights) if heights.dtype.kind == "f" else _extremes(heights.astype(float))
        if lo != lo:
            raise SchemaError("profile: 'height' is all NaN; nothing to analyse (check the reader's trimming and dropouts).")
        peak = max(abs(lo), abs(hi))
        if np.isinf(peak):
            raise SchemaError("profile: 'height' contains inf values; replace them with NaN to mask or fix the source.")
        if peak > MAX_PROFILE_HEIGHT:
            raise SchemaError(f"profile: heights reach {peak:.3g} m; no surface profile is that rough "
                              f"(limit {MAX_PROFILE_HEIGHT:g} m) — check attrs['units'] of 'height'.")
    for name in list(obj_ds.data_vars) + list(obj_ds.coords):
        var = obj_ds[name]
        if name in VARIABLES:
            if name not in LABELS:
                check_dtype(var.dtype, repr(name), kind)
            _check_units(var, name, kind, canonical_unit_in(obj_ds, name))
        if var.dtype.kind == "f" and name not in spec["dims"]:  # dims were checked finite above
            lo, hi = known[name] if name in known else _extremes(var.values)
            if np.isinf(lo) or np.isinf(hi):
                raise SchemaError(f"{kind}: {name!r} contains inf values; replace them with NaN to mask or fix the source.")
            if name in NON_NEGATIVE and lo < 0:
                raise SchemaError(f"{kind}: {name!r} has negative values; it must be >= 0 (mask bad points with NaN).")
    return obj


def conform(obj, kind: str):
    """Return ``obj`` converted to canonical units and validated as ``kind``.

    Every canonical variable and coordinate with a ``units`` attribute is
    converted to its canonical SI unit (lazily for dask arrays; the original
    unit is kept in ``attrs["original_units"]``), then :func:`validate` runs.
    The caller's object is never modified.

    Raises
    ------
    UnitError
        Naming the variable whose unit is unknown or of the wrong kind.
    SchemaError
        As :func:`validate`.

    Examples
    --------
    >>> import xarray as xr
    >>> mu = xr.Dataset({"mu": ("velocity", [0.5, 0.7])},
    ...                 coords={"velocity": ("velocity", [1.0, 10.0], {"units": "mm/s"})})
    >>> conform(mu, "friction").velocity.values.tolist()
    [0.001, 0.01]
    """
    if not isinstance(kind, str) or kind not in KINDS:
        raise SchemaError(f"unknown kind {str(kind)[:40]!r}; use one of {sorted(KINDS)}.")
    if isinstance(obj, xr.DataArray):
        if obj.name is None:
            raise SchemaError(f"{kind}: the DataArray has no name; name it, e.g. da.rename('{KINDS[kind]['vars'][0]}').")
        return conform(obj.to_dataset(), kind)[obj.name]
    if not isinstance(obj, xr.Dataset):
        raise FricxrTypeError(f"{kind}: expected an xarray Dataset or DataArray, got {type(obj).__name__}.")
    out = _in_canonical_units(obj, kind)
    attrs = quantity_attrs(out.attrs, what=kind)   # '20 degC', '2 um' read from a file: numbers in SI
    if attrs != out.attrs:
        out = out.copy(deep=False)
        out.attrs = attrs
    for dim in KINDS[kind]["dims"]:   # the order rule: an ordered coordinate in another order is sorted, data with it
        if dim in ORDERED and dim in out.dims and dim in out.coords and out[dim].dtype.kind in "fiu":
            out = sorted_along(out, dim, name=kind, what=kind)
    return validate(out, kind)


# --------------------------------------------------------------------------
# parameter ranges and provenance live in their own leaf modules (re-exported here; they import
# nothing of fricxr but errors); the constructors are built on this registry in fricxr.constructors
# --------------------------------------------------------------------------

from .provenance import add_provenance, file_sha256  # noqa: E402
from .ranges import PHYSICAL_RANGES, check_parameter  # noqa: E402

#: the constructors' old names here -> their names in :mod:`fricxr.constructors` (deprecated aliases)
_RENAMED = {name: f"{name}_dataset" for name in ("dma_sweep", "master_curve", "profile", "areal_profile", "friction")}


def __getattr__(name):
    """``schema.profile(...)`` and the other old constructor names: a DeprecationWarning, then the constructor."""
    if name in _RENAMED:
        import sys
        import warnings

        # fricxr/__init__ loads fricxr.constructors (built on this module) before any attribute of it is read:
        # the deprecated names forward to it without importing the layer above (no circle)
        constructors = sys.modules["fricxr.constructors"]
        warnings.warn(f"fricxr.schema.{name} is deprecated; use fricxr.constructors.{_RENAMED[name]} (it does not "
                      f"shadow fricxr.dma.master_curve or the fricxr.friction package).", DeprecationWarning,
                      stacklevel=2)
        return getattr(constructors, _RENAMED[name])
    raise AttributeError(f"module 'fricxr.schema' has no attribute {name!r}")


__all__ = [
    "VARIABLES", "KINDS", "DEFORMATIONS", "canonical_unit", "set_attrs", "annotate",
    "validate", "conform", "to_canonical_units", "add_provenance", "file_sha256",
    "PHYSICAL_RANGES", "check_parameter", "canonical_unit_in", "PSD_UNITS",
]
