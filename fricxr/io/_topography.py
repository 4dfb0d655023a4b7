"""Reader of areal topographies through SurfaceTopography (:func:`read_topography`)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import FricxrError, ReadError, UnitError
from . import _files


def read_topography(path, **kwargs) -> xr.Dataset:
    """Read any topography format known to SurfaceTopography (optional dependency).

    Parameters
    ----------
    path : str or path-like
    **kwargs
        Passed to ``reader.topography(...)`` (for example ``unit='um'``,
        ``physical_sizes=...``, ``channel_index=...``).

    Returns
    -------
    xarray.Dataset
        ``profile`` kind: ``height`` [m] over ``x`` [m] for line scans (uniform or not),
        over (``y``, ``x``) for areal scans.

    Raises
    ------
    FricxrError
        If SurfaceTopography is not installed (``pip install 'fricxr[topography]'``).
    ReadError
        If it cannot read the file.
    """
    p = _files.check_path(path)
    try:
        import SurfaceTopography as st
    except ImportError:
        raise ReadError(
            f"{p}: read_topography needs the optional package SurfaceTopography, which is not installed; "
            "install it with pip install 'fricxr[topography]' (or pip install SurfaceTopography), "
            "or use fricxr.io.read_profile for CAPTIF, Dektak and plain-text files.") from None
    try:
        reader = st.open_topography(str(p))
        topo = reader.topography(**kwargs)
    except Exception as exc:  # the library raises many reader-specific classes
        raise ReadError(f"{p}: SurfaceTopography cannot read it ({type(exc).__name__}: {exc}).") from None
    unit = topo.unit
    if unit is None:
        raise UnitError(f"{p}: the file states no length unit; pass unit='um' (or 'nm', 'mm', 'm').")
    to_m = float(_units.convert(1.0, str(unit), "m", what=f"{p}: unit"))
    attrs = {"source_format": f"SurfaceTopography:{type(reader).__name__}", "topography_unit": str(unit)}
    if topo.dim == 1:
        x, h = topo.positions_and_heights()
        ds = xr.Dataset({"height": ("x", np.asarray(h, float) * to_m)}, coords={"x": ("x", np.asarray(x, float) * to_m)},
                        attrs=attrs)
    else:
        x, y = topo.positions()
        h = np.asarray(topo.heights(), float)  # shape (nx, ny)
        ds = xr.Dataset({"height": (("y", "x"), h.T * to_m)},
                        coords={"x": ("x", np.asarray(x, float)[:, 0] * to_m), "y": ("y", np.asarray(y, float)[0, :] * to_m)},
                        attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    return schema.add_provenance(ds, "io.read_topography", source=p, parameters=kwargs)
