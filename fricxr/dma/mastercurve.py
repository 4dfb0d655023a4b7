"""Master curves from DMA sweeps and shift tables, their inverse, and re-referencing (THEORY.md §3.2).

* :func:`master_curve` applies a shift table to DMA sweeps.
* :func:`unshift` rebuilds the isotherms of a tabulated master curve.
* :func:`rereference` moves a shift table to another reference temperature.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import constructors, schema
from ..errors import DataQualityWarning, ModelError, SchemaError
from .common import MODULI, case_dims, conform_input, label_moduli
from .laws import wlf_shift_reference
from .pairs import reference_weights


def master_curve(sweeps, shifts) -> xr.Dataset:
    """Shift DMA sweeps into a master curve at the shift table's reference temperature.

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep (``storage_modulus``, ``loss_modulus`` over temperature, frequency).
    shifts : xarray.Dataset
        Shift table from :func:`shift_factors` (``log_aT``; optional
        ``log_bT_storage``, ``log_bT_loss``).  When ``log_aT`` has an extra
        dim such as ``filler``, one master curve is built per case and they
        are stacked along it on the union of their reduced frequencies (NaN
        where a case has no point; identical grids when the horizontal shifts
        are common, as in the chapter).

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus``, ``tan_delta`` over reduced
        ``frequency`` = a_T f [Hz] (sorted), with coordinate
        ``source_temperature`` [degC] of each point; G_ref = G / b_T.
        Non-positive moduli become NaN (with a DataQualityWarning); points
        that are NaN in both moduli (ragged, NaN-padded sweeps) are left out.

    Raises
    ------
    SchemaError
        When the shift table has a case dim the sweeps do not have (shifts of
        several compounds for the sweeps of one), or lacks an isotherm.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> master = fricxr.dma.master_curve(sweeps, fricxr.dma.shift_factors(sweeps, 20.0))
    >>> master.attrs["reference_temperature"], master.sizes["frequency"] == sweeps.storage_modulus.size
    (20.0, True)
    """
    sweeps = conform_input(sweeps, "dma_sweep", "master_curve")
    shifts = conform_input(shifts, "shifts", "master_curve")
    cases = case_dims(shifts["log_aT"], "temperature")
    if cases:
        missing = [d for d in cases if d not in sweeps.dims]
        if missing:
            raise SchemaError(
                f"master_curve: the shift table has the case dim(s) {missing} (sizes "
                f"{[shifts.sizes[d] for d in missing]}) but the sweeps do not: shifts of several compounds cannot "
                "label the data of one. Pass the sweeps of all those compounds (stacked on the same dim), or "
                f"select the matching shifts, e.g. shifts.isel({missing[0]}=0).")
        return _per_case(sweeps, shifts, cases[0])
    sweeps, shifts = _drop_unshifted(sweeps, shifts)
    temps = sweeps["temperature"].values
    missing = [t for t in temps if not np.any(np.isclose(shifts["temperature"].values, t, atol=1e-6))]
    if missing:
        raise SchemaError(f"master_curve: no shift for temperatures {missing[:5]} degC; compute shifts on the same "
                          "sweeps or interpolate the table to them.")
    sh = shifts.sel(temperature=temps, method="nearest")
    a = 10.0 ** sh["log_aT"].values
    out = {}
    for name, bname in (("storage_modulus", "log_bT_storage"), ("loss_modulus", "log_bT_loss")):
        g = sweeps[name]
        if bname in sh:
            b = sh[bname].assign_coords(temperature=sweeps["temperature"])
            g = g / 10.0 ** b
        out[name] = g
    ds = xr.Dataset(out)
    red = (a[:, None] * sweeps["frequency"].values[None, :])
    src = np.broadcast_to(temps[:, None], red.shape)
    ds = ds.transpose(..., "temperature", "frequency")
    extra = [d for d in ds.dims if d not in ("temperature", "frequency")]
    flat = ds.stack(_point=("temperature", "frequency")).reset_index("_point", drop=True)
    flat = flat.drop_vars([v for v in ("temperature", "frequency") if v in flat.coords])
    fr = red.ravel()
    empty = np.all(np.isnan(flat["storage_modulus"].values.reshape(-1, fr.size))
                   & np.isnan(flat["loss_modulus"].values.reshape(-1, fr.size)), axis=0)
    order = np.argsort(fr, kind="stable")
    order = order[~empty[order]]
    flat = flat.isel(_point=order)
    fr, src = fr[order], src.ravel()[order]
    flat = flat.assign_coords(frequency=("_point", fr), source_temperature=("_point", src)).swap_dims(_point="frequency")
    # identical reduced frequencies (equal shifts) would break the index: average them
    if np.unique(fr).size != fr.size:
        flat = flat.groupby("frequency").mean()
        flat = flat.assign_coords(source_temperature=("frequency", _first_source(fr, src)))
    for name in MODULI:
        bad = np.isfinite(flat[name].values) & (flat[name].values <= 0)
        if bad.any():
            where = flat["frequency"].values[np.any(bad.reshape(-1, flat.sizes["frequency"]), axis=0)][:5]
            warnings.warn(f"master_curve: {int(bad.sum())} non-positive {name} value(s) at reduced frequency "
                          f"{np.round(where, 5).tolist()} Hz set to NaN (phase/compliance error); fix the data "
                          "to keep them.", DataQualityWarning, stacklevel=2)
            flat[name] = flat[name].where(~bad)
    flat["tan_delta"] = flat["loss_modulus"] / flat["storage_modulus"]
    flat = flat.transpose(*extra, "frequency")
    for name in ("storage_modulus", "loss_modulus", "tan_delta", "frequency"):
        flat[name].attrs = {}
    flat.attrs = {"reference_temperature": float(shifts.attrs["reference_temperature"]),
                  "deformation": sweeps.attrs.get("deformation", "shear")}
    flat = label_moduli(schema.annotate(flat))
    schema.validate(flat, "master_curve")
    return schema.add_provenance(flat, "dma.master_curve", parameters={"vertical": "log_bT_storage" in shifts})


def unshift(master, shifts, frequency):
    """Rebuild the isotherms of a tabulated master curve from its shift list (inverse of :func:`master_curve`).

    For instrument exports (e.g. Eplexor master files) whose points are
    a_T f with f on a known test-frequency grid: each point is assigned to the
    temperature and test frequency whose a_T f lies nearest in log10.

    Parameters
    ----------
    master : xarray.Dataset
        Master curve over reduced ``frequency`` [Hz].
    shifts : xarray.Dataset
        Its shift table (``log_aT`` over ``temperature``).
    frequency : array_like
        The test frequencies f [Hz] of the isotherms.

    Returns
    -------
    xarray.Dataset
        DMA sweep over (temperature, frequency); NaN where no master point maps.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> master = fricxr.dma.master_curve(sweeps, shifts)
    >>> back = fricxr.dma.unshift(master, shifts, sweeps["frequency"])
    >>> ratio = back["storage_modulus"] / sweeps["storage_modulus"]
    >>> bool(abs(ratio - 1).max() < 1e-6)                           # the isotherms again
    True
    """
    master = conform_input(master, "master_curve", "unshift")
    shifts = conform_input(shifts, "shifts", "unshift")
    lf = np.log10(master["frequency"].values)
    la = shifts["log_aT"].values
    try:
        f_test = np.atleast_1d(np.asarray(frequency, dtype=float))
    except (TypeError, ValueError):
        raise SchemaError(f"unshift: frequency={frequency!r} is not numeric; give the test frequencies [Hz].") from None
    if f_test.size == 0 or not np.all(np.isfinite(f_test) & (f_test > 0)):
        raise SchemaError("unshift: the test frequencies must be finite and positive [Hz].")
    lg = np.log10(f_test)
    dist = np.abs((lf[:, None] - la[None, :])[:, :, None] - lg[None, None, :])
    k_t = dist.min(-1).argmin(1)
    k_f = dist[np.arange(lf.size), k_t].argmin(-1)
    grids = {name: np.full((la.size, lg.size), np.nan) for name in MODULI}
    for name, grid in grids.items():
        grid[k_t, k_f] = master[name].values
    return constructors.dma_sweep_dataset(shifts["temperature"].values, 10.0**lg, grids["storage_modulus"], grids["loss_modulus"],
                            deformation=master.attrs.get("deformation", "shear"))


def _per_case(sweeps, shifts, dim):
    """One master curve per label of ``dim``, stacked along it (see :func:`master_curve`)."""
    parts = [master_curve(sweeps.isel({dim: i}), shifts.isel({dim: i})) for i in range(shifts.sizes[dim])]
    grids = [p["frequency"].values for p in parts]
    if any(g.shape != grids[0].shape or not np.allclose(g, grids[0], rtol=1e-12) for g in grids[1:]):
        warnings.warn(f"master_curve: the cases along {dim!r} have different reduced-frequency grids (different "
                      "horizontal shifts); they are stacked on the union of the grids with NaN elsewhere. "
                      f"Select one case (e.g. .sel({dim}=...)) to work on its own grid.", DataQualityWarning, stacklevel=3)
        parts = [p.drop_vars("source_temperature") for p in parts]
    else:
        parts = [p.assign_coords(frequency=parts[0]["frequency"]) for p in parts]   # bit-identical index
    out = xr.concat(parts, dim=dim, join="outer", coords="different", compat="equals", combine_attrs="override")
    return label_moduli(schema.annotate(out.assign_coords({dim: shifts[dim]})))


def _first_source(fr, src):
    u, first = np.unique(fr, return_index=True)
    return src[first]


def _drop_unshifted(sweeps, shifts):
    """Leave out isotherms whose shift is NaN (warn when they hold data); check every isotherm has a shift."""
    temps = sweeps["temperature"].values
    table = shifts["temperature"].values
    missing = [float(t) for t in temps if not np.any(np.isclose(table, t, atol=1e-6))]
    if missing:
        raise SchemaError(f"master_curve: no shift for temperatures {missing[:5]} degC; compute shifts on the same "
                          "sweeps or interpolate the table to them.")
    la = shifts["log_aT"].sel(temperature=temps, method="nearest").values
    nan = ~np.isfinite(la)
    if not nan.any():
        return sweeps, shifts
    if nan.all():
        raise SchemaError("master_curve: every log_aT of the shift table is NaN; compute the shifts again "
                          "(fricxr.dma.shift_factors) or give them.")
    has_data = [bool(sweeps["storage_modulus"].isel(temperature=k).notnull().any()
                     | sweeps["loss_modulus"].isel(temperature=k).notnull().any()) for k in np.flatnonzero(nan)]
    lost = temps[np.flatnonzero(nan)[has_data]]
    if lost.size:
        warnings.warn(f"master_curve: log_aT is NaN at T = {np.round(lost, 3).tolist()} degC (see shift_flag); "
                      "those isotherms are left out of the master curve. Give their shifts (overrides=) to keep "
                      "them.", DataQualityWarning, stacklevel=3)
    keep = temps[~nan]
    return sweeps.sel(temperature=keep), shifts.sel(temperature=keep, method="nearest")


def rereference(shifts, reference_temperature) -> xr.Dataset:
    """The same shift table referred to another reference temperature (THEORY.md §3.2).

    log a_T'(T) = log a_T(T) - log a_T(T_r'), with log a_T(T_r') interpolated
    in the table (cubic spline over temperature; exact when T_r' is an
    isotherm); vertical shifts likewise.  For a WLF-like table this is exact:
    a WLF law re-referenced is again a WLF law (C2' = C2 + T_r' - T_r,
    C1' = C1 C2 / C2'), and WLF constants in attrs are converted so.

    Parameters
    ----------
    shifts : xarray.Dataset
        Shift table (``log_aT`` over ``temperature``, optionally over case dims).
    reference_temperature : float
        The new reference T_r' [degC]; must lie inside the table.

    Returns
    -------
    xarray.Dataset
        The table with ``log_aT`` (and ``log_bT_*``) = 0 at T_r' and
        ``attrs["reference_temperature"]`` = T_r'.

    Raises
    ------
    ModelError
        When T_r' lies outside the tabulated temperatures.

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> t = np.arange(-20.0, 61.0, 10.0)
    >>> table = xr.Dataset({"log_aT": ("temperature", fricxr.dma.wlf_log_aT(t, 8.86, 101.6, 0.0))},
    ...                    coords={"temperature": ("temperature", t, {"units": "degC"})},
    ...                    attrs={"reference_temperature": 0.0})
    >>> moved = fricxr.dma.rereference(table, 20.0)
    >>> c1, c2 = fricxr.dma.laws.wlf_shift_reference(8.86, 101.6, 0.0, 20.0)
    >>> bool(np.allclose(moved.log_aT, fricxr.dma.wlf_log_aT(t, c1, c2, 20.0), atol=1e-12))
    True
    """
    shifts = conform_input(shifts, "shifts", "rereference")
    new = schema.check_parameter("reference_temperature", reference_temperature, what="rereference", scalar=True)
    t = shifts["temperature"].values.astype(float)
    out = shifts.copy()
    for name in ("log_aT", "log_bT_storage", "log_bT_loss"):
        if name not in shifts:
            continue
        da = shifts[name].transpose(..., "temperature")
        vals = da.values.reshape(-1, t.size).copy()
        for row in vals:
            ok = np.isfinite(row)
            if ok.sum() < 2 or not (t[ok].min() - 1e-9 <= new <= t[ok].max() + 1e-9):
                raise ModelError(
                    f"rereference: reference_temperature={new:g} degC lies outside the tabulated temperatures "
                    f"[{t[ok].min() if ok.any() else np.nan:.4g}, {t[ok].max() if ok.any() else np.nan:.4g}] degC "
                    f"of {name!r}; choose one inside, or extrapolate with a fitted law (fricxr.dma.fit_wlf).")
            row[ok] -= reference_weights(t[ok], new) @ row[ok]
        out[name] = da.copy(data=vals.reshape(da.shape)).transpose(*shifts[name].dims)
    old = float(shifts.attrs["reference_temperature"])
    out.attrs["reference_temperature"] = new
    if "wlf_C1" in shifts.attrs and "wlf_C2" in shifts.attrs:
        c1, c2 = wlf_shift_reference(shifts.attrs["wlf_C1"], shifts.attrs["wlf_C2"], old, new)
        out.attrs.update(wlf_C1=float(c1), wlf_C2=float(c2))
    return schema.add_provenance(out, "dma.rereference", parameters={"from": old, "to": new})


# the representations lived here before the split by topic; kept importable from here
from .conversions import to_shear, to_tensile  # noqa: E402,F401
from .parameters import modulus_ratio  # noqa: E402,F401
from .representations import evaluate, fit_polynomial, fit_prony, prony_nnls  # noqa: E402,F401

__all__ = ["master_curve", "unshift", "rereference"]
