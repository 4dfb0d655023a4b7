"""Shear <-> tensile conversion of DMA data (THEORY.md §3.1): E = 3 G for an incompressible solid (nu = 1/2)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from ..errors import SchemaError
from .common import label_moduli

#: variables that scale with the modulus
SCALED = ("storage_modulus", "loss_modulus", "complex_modulus", "relaxation_strength", "equilibrium_modulus")


def _convert(ds, factor, target, what):
    if not isinstance(ds, xr.Dataset):
        raise SchemaError(f"{what}: expected a Dataset with attrs['deformation'].")
    current = ds.attrs.get("deformation")
    if current not in schema.DEFORMATIONS:
        raise SchemaError(f"{what}: attrs['deformation'] is {current!r}; set it to 'shear' or 'tensile' first.")
    if current == target:
        raise SchemaError(f"{what}: data are already {target}; no conversion made.")
    out = schema.to_canonical_units(ds)
    for name in SCALED:
        if name in out:
            out[name] = out[name] * factor
            out[name].attrs = dict(ds[name].attrs, units="Pa")
    for key in ("storage_coefficients", "loss_coefficients"):
        if key in out:
            c = out[key].copy()
            c.loc[{"degree": 0}] = c.sel(degree=0) + np.log10(factor)
            out[key] = c
    out.attrs = {**ds.attrs, "deformation": target}
    out = label_moduli(out)
    return schema.add_provenance(out, f"dma.{what}", parameters={"factor": factor, "poisson_ratio": 0.5})


def to_tensile(ds) -> xr.Dataset:
    """E = 3 G (incompressible, nu = 1/2; THEORY.md §3.1) for sweeps, master curves and representations.

    Examples
    --------
    >>> import fricxr
    >>> shear = fricxr.dma.synthetic_compound(300.0, 0.45, 1.0e6)
    >>> tensile = fricxr.dma.to_tensile(shear)
    >>> tensile.attrs["deformation"], float(tensile["equilibrium_modulus"])
    ('tensile', 3000000.0)
    """
    return _convert(ds, 3.0, "tensile", "to_tensile")


def to_shear(ds) -> xr.Dataset:
    """G = E / 3 (incompressible, nu = 1/2; THEORY.md §3.1) for sweeps, master curves and representations.

    Examples
    --------
    >>> import fricxr
    >>> tensile = fricxr.dma.to_tensile(fricxr.dma.synthetic_compound(300.0, 0.45, 1.0e6))
    >>> float(fricxr.dma.to_shear(tensile)["equilibrium_modulus"])
    1000000.0
    """
    return _convert(ds, 1.0 / 3.0, "shear", "to_shear")


__all__ = ["to_tensile", "to_shear"]
