"""Input resolution of the friction models: labelled inputs in, checked SI DataArrays out.

Shared by every friction theory (DIK :func:`fricxr.friction.simulate`, Persson):

* :func:`resolve_material` — a Prony material (or a master curve) at the test
  temperature: converted to SI (``schema.conform(..., "prony")``), checked, in
  memory, with its horizontal shift ``log_aT`` to the test temperature
  (THEORY.md §3.2, A27);
* :func:`as_parameter` — a scalar/array/DataArray parameter in canonical units,
  checked against ``schema.PHYSICAL_RANGES``;
* :func:`as_velocity`, :func:`as_pressure` — the loading conditions.

Units of DataArrays (``attrs["units"]``) are honoured; plain numbers are taken
in the canonical unit of ``fricxr.schema.VARIABLES`` (m/s, Pa, degC ...).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ... import schema
from ...quantity import as_dataarray, magnitude
from ...errors import DataQualityWarning, FricxrTypeError, ModelError, SchemaError
from .tables import as_prony
from ..options import WLF_CHAPTER

__all__ = ["resolve_material", "as_parameter", "as_velocity", "as_pressure", "check_aligned", "REFERENCE_TOLERANCE"]

#: reference temperatures of a material and its shift table that differ by less than this [K]
#: are taken as equal (with a DataQualityWarning), THEORY.md §3.2
REFERENCE_TOLERANCE = 0.1


def assume_canonical(ds: xr.Dataset) -> xr.Dataset:
    """A shallow copy of ``ds`` where canonical variables without ``units`` get their canonical unit.

    Plain numbers are taken in canonical units throughout the friction models; this applies the
    same rule to labelled inputs that carry no unit at all.
    """
    missing = [k for k in ds.variables if k in schema.VARIABLES and "units" not in ds[k].attrs
               and schema.VARIABLES[k][0] != "1"]
    if not missing:
        return ds
    out = ds.copy()
    for k in missing:
        out[k].attrs["units"] = schema.VARIABLES[k][0]
    return out


def as_parameter(name, value, *, dim=None, check=True, allow=None, mask=False, what="simulate"):
    """``value`` as a float DataArray in the canonical unit of ``name``, range-checked.

    The argument order is that of :func:`fricxr.check_parameter`: name first.

    Parameters
    ----------
    name : str
        Canonical name (``schema.VARIABLES``) and ``schema.PHYSICAL_RANGES`` key.
    value : float, array_like, str or DataArray
        A DataArray's ``attrs["units"]`` (or its own coordinate's) is converted (e.g. mm/s,
        kPa, K) under the labelled-input rule of :mod:`fricxr.quantity`; a string is a
        quantity such as ``"12.3 kPa"``; numbers are canonical.
        Only when ``dim`` is given may a plain 1-D array stand for that dimension.
    check : bool
        Check the values against ``schema.PHYSICAL_RANGES[name]`` (NaN and inf rejected).
    allow : (low, high), optional
        Explicitly allowed range replacing the physical one.
    mask : bool
        Accept NaN entries of an array as masked cases (never all NaN; inf is always rejected).

    Raises
    ------
    ModelError, UnitError, FricxrTypeError
    """
    if not isinstance(name, str):
        raise FricxrTypeError(f"as_parameter(name, value): the name comes first (got name={name!r}); "
                              "e.g. as_parameter('tau0', 2e4).")
    unit = schema.VARIABLES[name][0] if name in schema.VARIABLES else "1"
    if isinstance(value, xr.Dataset):
        raise FricxrTypeError(f"{what}: {name} must be a number, array or DataArray, got a Dataset.")
    if isinstance(value, xr.DataArray):
        da = as_dataarray(value, name, unit, what=what)
    else:
        try:
            arr = magnitude(value, unit, name=name, what=what)
        except FricxrTypeError as exc:
            raise ModelError(str(exc)) from None
        if arr.ndim == 0:
            da = xr.DataArray(arr)
        elif dim is not None and arr.ndim == 1:
            da = xr.DataArray(arr, dims=(dim,), coords={dim: (dim, arr, {"units": unit})})
        else:
            raise ModelError(f"{what}: {name}: give an array as a DataArray with named dims "
                             "(only velocity may be a plain 1-D array).")
    if da.size == 0:
        raise ModelError(f"{what}: {name} is empty; give at least one value.")
    if check:
        vals = np.asarray(da.values, dtype=float)
        if mask and np.any(np.isnan(vals)):
            if np.all(np.isnan(vals)):
                raise ModelError(f"{what}: {name} is NaN everywhere; give a value "
                                 f"({schema.PHYSICAL_RANGES[name][4]}).")
            vals = vals[~np.isnan(vals)]  # NaN entries mask cases (e.g. a gap in Table 4); flagged by the kernel
        schema.check_parameter(name, vals, allow=allow, what=what)
    return da


def _same_labels(a, b):
    if a.dtype.kind in "fiu" and b.dtype.kind in "fiu":
        return bool(np.allclose(a.astype(float), b.astype(float), rtol=1e-12, atol=0))
    return bool(np.array_equal(a.astype(str), b.astype(str)))


def check_aligned(arrays: dict, what="simulate"):
    """ModelError unless the named inputs agree on every dimension they share (size and coordinate labels).

    Inputs broadcast against each other by dimension name; two that share a dim must hold the same
    coordinate there (e.g. ``b`` over ``velocity`` needs the velocities of ``velocity``).

    Examples
    --------
    >>> v = xr.DataArray([1e-3, 2e-3], dims="velocity", coords={"velocity": [1e-3, 2e-3]})
    >>> check_aligned({"velocity": v, "b": xr.DataArray([7.0, 8.0], dims="velocity")})
    >>> check_aligned({"velocity": v, "b": xr.DataArray([7.0], dims="velocity", coords={"velocity": [5e-3]})})
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: simulate: velocity and b disagree along 'velocity' (2 vs 1 values, ...
    """
    items = [(k, v) for k, v in arrays.items() if isinstance(v, xr.DataArray)]
    for i, (name, da) in enumerate(items):
        for other, db in items[i + 1:]:
            for dim in set(da.dims) & set(db.dims):
                same_size = da.sizes[dim] == db.sizes[dim]
                a = da[dim].values if dim in da.coords else None
                b = db[dim].values if dim in db.coords else None
                same_labels = a is None or b is None or (same_size and _same_labels(a, b))
                if not (same_size and same_labels):
                    raise ModelError(f"{what}: {name} and {other} disagree along {dim!r} ({da.sizes[dim]} vs "
                                     f"{db.sizes[dim]} values, coordinates "
                                     f"{None if a is None else a[:3].tolist()} vs {None if b is None else b[:3].tolist()}); "
                                     f"give them the same {dim} coordinate or different dim names.")


def as_velocity(velocity, what="simulate"):
    """Sliding velocity [m/s] as a DataArray (a plain 1-D array becomes the ``velocity`` dim)."""
    v = as_parameter("velocity", velocity, dim="velocity", check=False, what=what)
    vals = np.asarray(v.values, dtype=float)
    if not np.all(np.isfinite(vals) & (vals > 0)):
        raise ModelError(f"{what}: velocity: sliding velocities must be positive and finite [m/s]; zero or negative "
                         "values have no excitation frequency (omega = 2 pi v/lambda); got "
                         f"{vals[~(np.isfinite(vals) & (vals > 0))][:3].tolist()}.")
    return v


def as_pressure(pressure, what="simulate"):
    """Nominal pressure [Pa] (> 0, finite) as a DataArray."""
    return as_parameter("pressure", pressure, what=what)


# --------------------------------------------------------------------------
# material and temperature
# --------------------------------------------------------------------------

def _in_memory(material):
    """The material as numpy (a Prony table is small; dask chunks are computed, the input is untouched)."""
    if any(v.chunks is not None for v in material.variables.values()):
        return material.compute()
    return material


def _checked_master(material, what):
    """(master curve in SI, checked; True when it has no reference temperature) — for resolve_material."""
    missing = "reference_temperature" not in material.attrs
    if missing:
        material = material.copy()
        material.attrs["reference_temperature"] = float("nan")
    master = schema.conform(assume_canonical(material), "master_curve")
    for name in ("storage_modulus", "loss_modulus"):
        vals = np.asarray(master[name].values, float)
        if not np.any(np.isfinite(vals) & (vals > 0)):
            raise ModelError(f"{what}: material: {name} has no finite positive value; check the master curve.")
    if not missing:
        schema.check_parameter("reference_temperature", master.attrs["reference_temperature"], what=f"{what}: material")
    return master, missing


def _checked_material(material, representation, check_dik, what):
    """The material checked in SI (a master curve or a Prony Dataset), attrs ``material_representation``."""
    from .tabulated import MATERIAL_REPRESENTATIONS, is_tabulated

    if not isinstance(material, xr.Dataset):
        raise FricxrTypeError(f"{what}: material: expected a Prony Dataset or a master curve, "
                              f"got {type(material).__name__}.")
    tabulated = is_tabulated(material)
    if representation is not None and representation not in MATERIAL_REPRESENTATIONS:
        raise ModelError(f"{what}: material_representation={representation!r}: use 'tabulated' (the master curve "
                         "as given, THEORY.md §16.6), 'prony' (fit_prony) or None (tabulated for master curves, a "
                         "Prony Dataset as it is).")
    if representation == "tabulated" and not tabulated:
        raise ModelError(f"{what}: material_representation='tabulated' needs a tabulated master curve (storage_modulus, "
                         "loss_modulus over frequency); a Prony Dataset is used as it is (material_representation=None).")
    if not tabulated or representation == "prony":
        prony, missing = _checked_prony(material, what, check_dik)
        if tabulated:
            master = _checked_master(_in_memory(material), what)[0]
            prony = prony.copy()
            prony["measured_storage_modulus"] = master["storage_modulus"]
            prony["measured_loss_modulus"] = master["loss_modulus"]
            prony.attrs["material_representation"] = "prony (fricxr.dma.fit_prony of the tabulated master curve)"
        else:
            prony.attrs["material_representation"] = "prony (as given)"
        return prony, missing
    master, missing = _checked_master(_in_memory(material), what)
    if check_dik:
        _check_dik_parameters(master, what)
    master = master.copy()
    master.attrs["material_representation"] = "tabulated"
    return master, missing


def _check_dik_parameters(material, what):
    """Range checks of the DIK-only parameters a material may carry (THEORY.md §6, Eq. 16-17)."""
    for name in ("modulus_ratio", "m", "n"):
        if name in material:
            if material[name].dtype.kind not in "fiub":
                raise ModelError(f"{what}: material: {name} holds {material[name].dtype} values; give numbers.")
            vals = np.asarray(material[name].values, dtype=float)
            if np.any(np.isfinite(vals)):
                schema.check_parameter(name, vals[np.isfinite(vals)], what=f"{what}: material {name}")


def _checked_prony(material, what, check_dik=True):
    if not isinstance(material, xr.Dataset):
        raise FricxrTypeError(f"{what}: material: expected a Prony Dataset or a master curve, "
                              f"got {type(material).__name__}.")
    prony = as_prony(_in_memory(material))
    for name in ("relaxation_strength", "equilibrium_modulus", "relaxation_time"):
        if name in prony.variables and prony[name].dtype.kind not in "fiub":
            raise ModelError(f"{what}: material: {name} holds {prony[name].dtype} values; give numbers.")
    missing_reference = "reference_temperature" not in prony.attrs
    if missing_reference:
        prony = prony.copy()
        prony.attrs["reference_temperature"] = float("nan")
    prony = schema.conform(assume_canonical(prony), "prony")
    for name in ("relaxation_strength", "equilibrium_modulus"):
        schema.check_parameter(name, prony[name].values, what=f"{what}: material")
    schema.check_parameter("relaxation_time", prony["relaxation_time"].values, what=f"{what}: material")
    if not np.all(prony["relaxation_strength"].sum("relaxation_time").values > 0):
        raise ModelError(f"{what}: material: a compound has no relaxation mode (all relaxation_strength zero); "
                         "refit the Prony series (fricxr.dma.fit_prony).")
    if check_dik:
        _check_dik_parameters(prony, what)
    if not missing_reference:
        schema.check_parameter("reference_temperature", prony.attrs["reference_temperature"], what=f"{what}: material")
    return prony, missing_reference


def _shift_table(shifts, temperature, reference, what, stacklevel):
    """log10 a_T at ``temperature`` from a shift table re-referenced to ``reference`` (A27)."""
    if isinstance(shifts, xr.DataArray):
        shifts = shifts.to_dataset(name=shifts.name or "log_aT", promote_attrs=True)
    if not isinstance(shifts, xr.Dataset):
        raise FricxrTypeError(f"{what}: shifts must be a shift-table Dataset (log_aT over temperature), "
                              f"got {type(shifts).__name__}.")
    shifts = schema.conform(assume_canonical(shifts), "shifts")
    t_ref = schema.check_parameter("reference_temperature", shifts.attrs["reference_temperature"],
                                         what=f"{what}: shifts", scalar=True)
    note = None
    if abs(t_ref - reference) > 1e-9:
        if not abs(t_ref - reference) <= REFERENCE_TOLERANCE:
            raise ModelError(
                f"{what}: shifts: reference_temperature {t_ref:g} degC differs from the material's {reference:g} degC "
                f"by more than {REFERENCE_TOLERANCE} K; re-reference the table first: "
                f"shifts = fricxr.dma.rereference(shifts, reference_temperature={reference:g}).")
        note = (f"shift table referenced at {t_ref:g} degC, material at {reference:g} degC "
                f"(within {REFERENCE_TOLERANCE} K)")
        tt = shifts["temperature"].values
        if np.nanmin(tt) <= reference <= np.nanmax(tt):
            from ...dma import rereference

            shifts = rereference(shifts, reference)
            note += ": the table was re-referenced to the material (fricxr.dma.rereference)"
        else:
            note += ": the material's reference lies outside the table, so it is used as it is"
        warnings.warn(f"{what}: {note}.", DataQualityWarning, stacklevel=stacklevel)
    log_aT = shifts["log_aT"].astype(float)
    if log_aT.dims != ("temperature",):
        raise ModelError(f"{what}: shifts: log_aT must be 1-D over 'temperature' (one table per call); "
                         f"it has dims {log_aT.dims}.")
    ok = np.isfinite(log_aT.values)
    tt, la = log_aT["temperature"].values[ok], log_aT.values[ok]
    order = np.argsort(tt)
    tt, la = tt[order], la[order]
    if tt.size < 2:
        raise ModelError(f"{what}: shifts: fewer than two finite log_aT values; a table needs at least two temperatures.")
    T = np.asarray(temperature.values, dtype=float)
    if np.any((T < tt.min()) | (T > tt.max())):
        raise ModelError(f"{what}: temperature: outside the shift table range [{tt.min():g}, {tt.max():g}] degC; "
                         "extend the table or use WLF (shifts=None, wlf=(C1, C2)).")
    from ...dma.pairs import spline_at  # the interpolation of the DMA stage, so every route agrees

    return xr.DataArray(spline_at(tt, la, T), dims=temperature.dims, coords=temperature.coords), note


def _default_law_statement(T, reference, wlf, what, stacklevel):
    """Attrs (and a warning) when the default WLF constants shift the material to another temperature.

    The default constants (C1 = 3.85, C2 = 91.2 K, THEORY.md §3.2) belong to the chapter's compound, not to
    the user's material; a result computed with them away from the reference temperature says so.
    """
    away = np.abs(np.asarray(T.values, dtype=float) - reference) > 1e-9
    if tuple(wlf) != tuple(WLF_CHAPTER) or not away.any():
        return {}
    C1, C2 = wlf
    shown = ", ".join(f"{t:g}" for t in np.unique(np.asarray(T.values, dtype=float))[:6])
    note = (f"the test temperature ({shown} degC) differs from the material's reference temperature ({reference:g} "
            f"degC) and no shift table or law was given: the moduli were shifted with the default WLF law log10 aT "
            f"= -C1 (T - Tr) / (C2 + T - Tr), C1 = {C1:g}, C2 = {C2:g} K (the constants of another compound, "
            "THEORY.md §3.2), not this material's own")
    warnings.warn(f"{what}: {note}; pass shifts= (the material's shift table) or wlf=(C1, C2) to state its law.",
                  DataQualityWarning, stacklevel=stacklevel)
    return {"flag_default_shift_law": 1, "shift_law_note": note}


def resolve_material(material, temperature=None, shifts=None, *, wlf=WLF_CHAPTER, what="simulate", stacklevel=2,
                     representation=None, check_dik=True):
    """The material at the test temperature: a checked SI Prony Dataset with its shift ``log_aT``.

    Every friction theory evaluates the moduli of a compound at the temperature of the
    friction test; this function resolves the material once (THEORY.md §3.2, A27):
    master curves are kept as tabulated (or fitted with ``fricxr.dma.fit_prony`` when
    ``representation='prony'``); units are converted
    (``schema.conform(material, "prony")``: relaxation_strength in MPa, relaxation_time
    in ms ... become Pa, s); dask chunks are computed; the Prony strengths, relaxation
    times, equilibrium modulus (> 0) and any ``modulus_ratio``, ``m``, ``n`` carried are
    range-checked; and the horizontal shift from the material's reference temperature to
    ``temperature`` is attached.

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset (``relaxation_strength``, ``equilibrium_modulus`` over
        ``relaxation_time``; attrs ``reference_temperature`` [degC], ``deformation``) or a
        tabulated master curve.  Zero strengths (ragged compounds stacked on a common
        ``relaxation_time`` grid) are allowed.
    temperature : float or DataArray, optional
        Test temperature [degC; a DataArray's units are converted, e.g. K].  Without it the
        material's reference temperature is used and a DataQualityWarning says so.
    shifts : xarray.Dataset, optional
        Shift table (``log_aT`` over ``temperature``, attrs ``reference_temperature``); a
        reference within 0.1 K of the material's is accepted with a warning and the table
        re-referenced; otherwise ``fricxr.dma.rereference`` is named as the fix.
    wlf : (float, float)
        Ferry WLF constants (C1, C2 [K]) used when ``shifts`` is not given.
    representation : {None, 'tabulated', 'prony'}
        How a tabulated master curve is used (THEORY.md §16.6): 'tabulated' (default for
        master curves) keeps the data, checked and in SI, for
        :func:`fricxr.friction.material.tabulated.tabulated_table`; 'prony' fits ``fricxr.dma.fit_prony``
        and keeps the data as ``measured_storage_modulus``, ``measured_loss_modulus`` (over
        ``frequency``) for the deviation report.  A Prony Dataset is used as it is.
    check_dik : bool
        Range-check the DIK-only parameters a material may carry (``modulus_ratio``, ``m``,
        ``n``); Persson's theory does not use them and passes False.
    what : str
        Name of the calling model for messages.
    stacklevel : int
        ``stacklevel`` of the warnings as seen from this function (2: its caller; a model
        calling it through one helper passes 4 so that the warning points at the user's line).

    Returns
    -------
    xarray.Dataset
        The Prony Dataset in SI with a variable ``log_aT`` [decades] (0-d, or over the dims
        of ``temperature``) such that E_T(omega) = E_ref(a_T omega); attrs
        ``test_temperature_source`` ('argument' or 'reference temperature (no temperature
        given)'), ``shift_source`` ('none', 'shift table', 'WLF') and, when a
        re-referencing or fallback happened, ``temperature_note``.

    Raises
    ------
    ModelError, SchemaError, UnitError, FricxrTypeError

    Examples
    --------
    >>> from fricxr.dma.synthetic import synthetic_compound
    >>> material = resolve_material(synthetic_compound(450.0, 0.6, 1.2e6), 40.0)   # Tr = 20 degC, WLF
    >>> round(float(material.log_aT), 4), material.attrs["shift_source"]
    (-0.6924, 'WLF')
    """
    prony, missing_reference = _checked_material(material, representation, check_dik, what)
    reference = float(prony.attrs["reference_temperature"])
    attrs = {}
    if temperature is None:
        where = f"{reference:g} degC" if not missing_reference else "the (unstated) temperature of its data"
        note = (f"no test temperature given: the material is used at its reference temperature, {where} "
                "(pass temperature=... [degC] and shifts=... or wlf=...)")
        warnings.warn(f"{what}: {note}.", DataQualityWarning, stacklevel=stacklevel)
        log_aT = xr.DataArray(0.0)
        attrs.update(test_temperature_source="reference temperature (no temperature given)", shift_source="none",
                     temperature_note=note)
    else:
        if missing_reference:
            raise ModelError(f"{what}: material: attrs['reference_temperature'] is missing; it is needed to shift "
                             "to the test temperature (set it in degC).")
        T = as_parameter("temperature", temperature, what=what).compute()   # a few values: loaded (dask too)
        attrs["test_temperature_source"] = "argument"
        if shifts is not None:
            log_aT, note = _shift_table(shifts, T, reference, what, stacklevel + 1)
            attrs["shift_source"] = "shift table"
            if note:
                attrs["temperature_note"] = note
        else:
            C1, C2 = (float(x) for x in wlf)
            from ...dma.laws import wlf_log_aT
            log_aT = xr.apply_ufunc(wlf_log_aT, T, C1, C2, reference)
            attrs.update(shift_source="WLF", wlf_C1=C1, wlf_C2=C2,
                         shift_law=f"WLF log10 aT = -C1 (T - Tr) / (C2 + T - Tr), C1 = {C1:g}, C2 = {C2:g} K, "
                                   f"Tr = {reference:g} degC")
            attrs.update(_default_law_statement(T, reference, (C1, C2), what, stacklevel + 1))
        if not np.all(np.isfinite(np.asarray(log_aT.values, dtype=float))):
            raise ModelError(f"{what}: temperature: the shift factor is undefined (below the WLF singularity "
                             "T - T_ref <= -C2); use a tabulated shift table (shifts=...).")
    out = prony.copy()
    out["log_aT"] = schema.set_attrs(log_aT.astype(float), "log_aT")
    out.attrs.update(attrs)
    return out


def material_parameter(value, material, name, source="tsweep", what="simulate"):
    """A material parameter (E_inf/E_0, n) from the argument, a materials table or the material.

    Returns (DataArray or None, description of the source).
    """
    if isinstance(value, xr.Dataset):
        key = f"{name}_{source}" if f"{name}_{source}" in value else name
        if key not in value:
            raise SchemaError(f"{what}: {name}: the table given has no {key!r} "
                              "(e.g. fricxr.datasets.load('busse2010_materials')).")
        return value[key].astype(float), f"table {key}"
    if value is not None:
        return as_parameter(name, value, check=False, what=what), "argument"
    if name in material:
        return material[name].astype(float), f"material {name}"
    return None, None
