"""Inputs of the labelled fit: the measurement, the parameters, the DMA constants and the simulation basis."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ... import schema
from ...errors import FitError, FricxrTypeError, ModelError, SchemaError
from ...quantity import magnitude
from ..material.inputs import as_parameter as _model_parameter

CONDITIONS = ("wet", "dry")
#: dims of the measurement over which b, tau0 and v_c are shared (fitted together), not separate cases
SHARED_DIMS = ("pressure",)


def check_fit_parameter(name, value):
    """:func:`fricxr.schema.check_parameter` in the context of the fit (ModelError naming the parameter)."""
    return schema.check_parameter(name, value, what="fit")


def as_measured(measured):
    """Conformed copy of the measured friction as a Dataset with a ``condition`` dim, sorted by velocity."""
    if isinstance(measured, xr.DataArray):
        measured = measured.to_dataset(name=measured.name or "mu")
    if not isinstance(measured, xr.Dataset):
        raise FricxrTypeError(f"fit: measured must be an xarray Dataset with 'mu' over 'velocity', got "
                              f"{type(measured).__name__}.")
    ds = schema.conform(measured, "friction")
    if ds.sizes["velocity"] == 0:
        raise FitError("fit: measured has no velocity points; give mu over at least a few velocities.")
    if "condition" not in ds.coords:
        raise SchemaError("fit: measured has no 'condition' coordinate; add one with "
                          "ds.expand_dims(condition=['wet']) (or 'dry').")
    if "condition" not in ds["mu"].dims:
        ds = ds.assign(mu=ds["mu"].expand_dims(condition=np.atleast_1d(ds["condition"].values)))
    conds = [str(c) for c in ds["condition"].values]
    bad = sorted(set(conds) - set(CONDITIONS))
    if bad or len(set(conds)) != len(conds):
        raise SchemaError(f"fit: condition values {conds} are not understood; use 'wet' (lubricated, hysteresis only) "
                          "and 'dry', each once.")
    return ds.sortby("velocity")


def as_fit_parameter(name, value):
    """A parameter of the fit as a checked float DataArray (units converted), or None.

    The friction models' own resolution (:func:`fricxr.friction.material.inputs.as_parameter`): ``units``
    attrs converted to the canonical unit, range checked with ``schema.check_parameter`` (ModelError).
    """
    if value is None:
        return None
    return _model_parameter(name, value, what="fit")


def pressure_of(pressure, ds):
    """The nominal pressure [Pa] (argument, else the measurement's ``pressure`` coordinate), checked."""
    if pressure is None:
        if "pressure" not in ds.coords:
            raise FitError("fit: give the nominal pressure [Pa] (the reference study used 12.3e3 Pa), or a 'pressure' "
                           "coordinate in the measurement.")
        pressure = ds["pressure"]
        if "pressure" in pressure.dims:  # the coordinate of a pressure dim (converted to Pa by conform)
            try:
                check_fit_parameter("pressure", pressure.values)
            except ModelError as exc:
                raise FitError(f"fit: the measurement's pressure coordinate: {exc}") from None
            return pressure
    try:
        return as_fit_parameter("pressure", pressure)
    except ModelError as exc:
        raise FitError(f"fit: pressure must be positive and finite [Pa]: {exc}") from None


def check_range(name, pair, what, unit="1"):
    """A (lo, hi) pair of finite, positive, increasing floats in ``unit`` (labelled scalars, '1 mm/s' converted)."""
    if isinstance(pair, (str, bytes, dict)):   # a string is never split into a pair ('15' is not (1, 5))
        raise FitError(f"fit: {name}={pair!r}: give two numbers (lo, hi) {what}.")
    try:
        lo, hi = pair
        lo, hi = (float(magnitude(x, unit, name=name, what="fit").reshape(())) for x in (lo, hi))
    except (TypeError, ValueError, FricxrTypeError):
        raise FitError(f"fit: {name}={pair!r}: give two numbers (lo, hi) {what}.") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise FitError(f"fit: {name}={pair!r}: give finite 0 < lo < hi {what}.")
    return lo, hi


def check_weights(weights, mu):
    """Weights broadcast against ``mu``; ModelError-free FitError naming the weights when negative or not finite."""
    if weights is None:
        return xr.ones_like(mu)
    try:
        w = weights if isinstance(weights, xr.DataArray) else xr.DataArray(magnitude(weights, "1", name="weights",
                                                                                      what="fit"))
    except FricxrTypeError:
        raise FitError(f"fit: weights={weights!r} are not numbers; give finite weights >= 0 (a DataArray "
                       "broadcasting against mu, or a number).") from None
    if w.dtype.kind not in "fiub":
        raise FitError(f"fit: weights hold {w.dtype} values; give finite numbers >= 0.")
    try:
        w = xr.broadcast(mu, w)[1]
    except ValueError as exc:
        raise FitError(f"fit: weights do not broadcast against mu {dict(mu.sizes)}: {exc}") from None
    vals = np.asarray(w.values, dtype=float)
    if np.any(~np.isfinite(vals)) or np.any(vals < 0):
        raise FitError("fit: weights must be finite and >= 0 (0 drops a point, 1/sigma weights a residual); "
                       f"got values down to {np.nanmin(vals):g} and {int(np.sum(~np.isfinite(vals)))} non-finite.")
    return w


def resolve_dma(name, value, material, measured):
    """E_inf/E0 or n (Eq. 16) and where it came from.

    Order: the argument > the material's variable (its ``attrs['source']``
    recorded) or attr > for n, Eq. 17 of the material's m > the
    ``busse2010_materials`` table (Table 3, T-sweep E_inf/E0 by A12) matched by filler.
    """
    if value is not None:
        return as_fit_parameter(name, value), "argument"
    if material is not None:
        if name in getattr(material, "data_vars", {}):
            return _on_measured_dims(material[name], measured, name), "material"
        if name in getattr(material, "attrs", {}):
            return as_fit_parameter(name, material.attrs[name]), "material attrs"
        if name == "n" and "m" in getattr(material, "data_vars", {}):
            from ...dma.spectrum import exponent_from_slope

            return xr.apply_ufunc(exponent_from_slope, material["m"]).assign_attrs(material["m"].attrs), \
                "Eq. 17 from the material's m"
    if "filler" in measured.dims:
        try:
            from ...datasets import load

            table = load("busse2010_materials")
            col = "modulus_ratio_tsweep" if name == "modulus_ratio" else name
            found = table[col].sel(filler=measured["filler"].values)
            return found.drop_vars("sample", errors="ignore"), \
                "busse2010_materials (Table 3" + (", T-sweep, A12)" if name == "modulus_ratio" else ")")
        except (KeyError, ImportError, ValueError, OSError):  # table absent or fillers not tabulated
            pass
    raise FitError(f"fit: {name} (Eq. 16) is not known; pass {name}=... (from the DMA analysis, Table 3), or give a "
                   f"material with a '{name}' variable.")


def _on_measured_dims(da, measured, name):
    """A material variable on the measurement's dims: a label dim such as ``sample`` selected along its
    coordinate (e.g. ``sample`` over ``filler``); a dim the measurement lacks is an error."""
    for dim in da.dims:
        if dim in measured.dims:
            continue
        if dim in measured.coords and dim in da.coords:
            try:
                da = da.sel({dim: measured[dim]})
            except KeyError:
                raise FitError(f"fit: the material's {name} lacks some measured {dim} values "
                               f"{list(measured[dim].values)}.") from None
            continue
        raise FitError(f"fit: the material's {name} has a {dim!r} dim ({da.sizes[dim]} values) that the measurement "
                       f"lacks; select the compound, e.g. material.sel({dim}=...).")
    return da


def shared_material_dims(basis, ds):
    """Compound or surface dims of the measurement that the simulation basis lacks (one material for all)."""
    return [d for d in ("filler", "sample", "substrate") if d in ds.dims and ds.sizes[d] > 1 and d not in basis.dims]


def source_detail(da):
    """The ``attrs['source']`` of a DMA constant, '' when absent."""
    return str(da.attrs.get("source", "")) if isinstance(da, xr.DataArray) else ""


def simulate_basis(material, surface, velocity, pressure, **simulate_kwargs):
    """mu_Hys with b = 1 and A_c/A0 from :func:`fricxr.friction.simulate` (the fitting basis).

    Returns
    -------
    xarray.Dataset
        ``mu_hys`` (b = 1), ``contact_area_ratio`` and ``penetration_depth`` [m] (for the
        excitation depth b⟨z_p⟩ of the fitted b) over the broadcast dims of the material,
        surface, ``pressure`` and ``velocity``.
    """
    from ..dik.model import simulate

    kw = {k: val for k, val in simulate_kwargs.items() if k not in ("b", "tau0", "vc")}
    sim = simulate(material, surface, velocity, pressure, b=1.0, **kw)  # wet run: mu_hys(b = 1), A_c/A0
    out = sim[["mu_hys", "contact_area_ratio", "penetration_depth"]]
    out.attrs = dict(sim.attrs)
    return out


def align_basis(basis, ds):
    """Select the basis at the measured coordinates (fillers, substrates, pressures, velocities)."""
    for var in ("mu_hys", "contact_area_ratio"):
        if var not in basis:
            raise FitError(f"fit: the simulation basis lacks {var!r}; it must hold mu_hys (computed with b = 1) and "
                           "contact_area_ratio over velocity.")
    basis = basis[["mu_hys", "contact_area_ratio"] + (["penetration_depth"] if "penetration_depth" in basis else [])]
    for dim in basis.dims:
        if dim in ds.dims and dim in basis.coords:
            basis = _select(basis, dim, ds[dim])
    extra = [d for d in basis.dims if d not in ds.dims]
    if extra:
        raise FitError(f"fit: the simulation has dims {extra} that the measurement lacks; select one case or add "
                       "the dims to the measurement.")
    return basis.drop_vars([c for c in basis.coords if c not in basis.dims and c in ds.coords], errors="ignore")


def _select(basis, dim, want_da):
    want = want_da.values
    if basis[dim].dtype.kind in "fc":
        got = basis[dim].values
        idx = [int(np.argmin(np.abs(got - w))) for w in want]
        if not np.allclose(got[idx], want, rtol=1e-9, atol=0):
            missing = [w for w, i in zip(want, idx) if not np.isclose(got[i], w, rtol=1e-9, atol=0)]
            raise FitError(f"fit: the simulation has no {dim} = {missing[:5]}; simulate at the measured {dim} values.")
        return basis.isel({dim: idx}).assign_coords({dim: want_da})
    try:
        return basis.sel({dim: want})
    except KeyError:
        raise FitError(f"fit: the simulation lacks some measured {dim} values {list(want)}; "
                       f"it has {list(basis[dim].values)}.") from None


__all__ = ["simulate_basis"]
