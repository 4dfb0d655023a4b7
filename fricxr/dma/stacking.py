"""Ragged collections: materials or master curves of several compounds on one ``sample`` dim (THEORY.md §3.3)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from .. import schema
from ..errors import FricxrTypeError, SchemaError
from .common import conform_input, label_moduli

#: reference temperatures closer than this are taken as equal [K]
REFERENCE_TOLERANCE = 0.1


def _labelled(materials):
    if isinstance(materials, Mapping):
        return list(materials.keys()), list(materials.values())
    if isinstance(materials, (str, bytes, xr.Dataset, xr.DataArray)) or not hasattr(materials, "__iter__"):
        raise FricxrTypeError(f"stack_materials: give a list or dict of material Datasets, got {type(materials).__name__}.")
    items = list(materials)
    return [ds.attrs.get("sample", str(i)) if isinstance(ds, xr.Dataset) else str(i) for i, ds in enumerate(items)], items


def _common_attr(items, key, what):
    vals = [ds.attrs.get(key) for ds in items]
    if key == "reference_temperature":
        t = np.asarray(vals, dtype=float)
        if np.ptp(t) > REFERENCE_TOLERANCE:
            raise SchemaError(f"{what}: the reference temperatures differ ({t.tolist()} degC); re-reference them "
                              "first (fricxr.dma.rereference on the shift tables, then fit again).")
        return float(t.mean())
    if len(set(vals)) > 1:
        raise SchemaError(f"{what}: attrs[{key!r}] differ ({vals}); convert first (fricxr.dma.to_tensile/to_shear).")
    return vals[0]


def stack_materials(materials, dim="sample") -> xr.Dataset:
    """Stack Prony materials (or master curves) of several compounds on one dim, exactly.

    Prony materials with different relaxation-time grids are put on the union
    of the grids with zero strengths where a material has no term (exact: a
    zero mode is no mode); master curves with different frequency grids are
    put on the union of the grids with NaN padding.  Use
    :func:`fricxr.dma.fit_prony`'s decade-aligned grids to keep the union small.

    Parameters
    ----------
    materials : sequence or mapping of xarray.Dataset
        All Prony materials or all master curves; a mapping's keys label ``dim``
        (else ``attrs['sample']`` or the position).
    dim : str
        Name of the new dim.

    Returns
    -------
    xarray.Dataset
        Over (``dim``, ...); attrs of the first, with the common
        ``reference_temperature`` and ``deformation`` (SchemaError when they
        differ) and, for materials, the frequency range valid for all.

    Examples
    --------
    >>> import fricxr
    >>> soft, stiff = fricxr.dma.synthetic_compound(100.0, 0.5), fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> both = fricxr.dma.stack_materials([soft, stiff], dim="sample")
    >>> both.sizes["sample"], both["modulus_ratio"].values.tolist()
    (2, [100.0, 300.0])
    """
    labels, items = _labelled(materials)
    if not items:
        raise SchemaError("stack_materials: no materials given.")
    prony = [isinstance(ds, xr.Dataset) and ds.attrs.get("representation") == "prony" for ds in items]
    if any(prony) and not all(prony):
        raise SchemaError("stack_materials: mix of Prony materials and master curves; stack one kind at a time.")
    kind = "prony" if prony[0] else "master_curve"
    items = [conform_input(ds, kind, "stack_materials") for ds in items]
    if any(dim in ds.dims for ds in items):
        raise SchemaError(f"stack_materials: dim {dim!r} exists already; choose another name with dim=.")
    tref = _common_attr(items, "reference_temperature", "stack_materials")
    deformation = _common_attr(items, "deformation", "stack_materials")
    if kind == "prony":
        grid = np.unique(np.concatenate([ds["relaxation_time"].values for ds in items]))
        keep = np.r_[True, np.diff(np.log10(grid)) > 1e-9]     # the same decade-aligned time in two grids
        grid = grid[keep]
        items = [ds.reindex(relaxation_time=grid, method="nearest", tolerance=grid * 1e-9, fill_value=0.0)
                 for ds in items]
    out = xr.concat([ds.expand_dims({dim: [lab]}) for lab, ds in zip(labels, items)], dim=dim, join="outer",
                    combine_attrs="override", coords="minimal", compat="override")
    out.attrs = {**items[0].attrs, "reference_temperature": tref, "deformation": deformation}
    if kind == "prony":
        lo = max(float(ds.attrs.get("frequency_min", 0.0)) for ds in items)
        hi = min(float(ds.attrs.get("frequency_max", np.inf)) for ds in items)
        if not lo < hi:
            raise SchemaError(f"stack_materials: the materials' frequency ranges do not overlap (common range "
                              f"[{lo:.3g}, {hi:.3g}] Hz is empty); evaluate them one by one.")
        out.attrs.update(frequency_min=lo, frequency_max=hi)
    out[dim].attrs = {"long_name": schema.VARIABLES.get(dim, ("1", dim))[1]}
    out = label_moduli(schema.annotate(out))
    return schema.add_provenance(out, "dma.stack_materials", parameters={"dim": dim, "labels": [str(v) for v in labels]})


__all__ = ["stack_materials", "REFERENCE_TOLERANCE"]
