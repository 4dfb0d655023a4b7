"""DIK and Persson side by side (the demo's table; THEORY.md §16.5)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .. import schema
from ..errors import FricxrTypeError, ModelError, SchemaError

__all__ = ["compare_theories"]


def compare_theories(dik_result, persson_result, velocities=(1e-5, 1e-3, 3e-2)) -> xr.Dataset:
    """DIK and Persson side by side at a few velocities (for the demo table).

    Parameters
    ----------
    dik_result : xarray.Dataset
        :func:`fricxr.friction.simulate` output (``mu_hys``, ``contact_area_ratio``).
    persson_result : xarray.Dataset
        :func:`persson` output (``mu_visc``, ``contact_area_ratio``).
    velocities : sequence of float
        Velocities [m/s]; both results are interpolated in log v (within their ranges).

    Returns
    -------
    xarray.Dataset
        ``mu_ratio`` = μ_Hys(DIK)/μ_visc(Persson), ``mu_dik``, ``mu_persson``,
        ``contact_area_dik``, ``contact_area_persson`` over the common case dims and ``velocity``.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> v = np.logspace(-5, -2, 7)
    >>> dik = fricxr.friction.simulate(material, surfaces, v, 12.3e3, b=7.0, temperature=20.0)
    >>> per = fricxr.friction.persson(material, fricxr.surface.bifractal_psd(surfaces, np.logspace(2, 6, 41)), v, 12.3e3,
    ...                               temperature=20.0)
    >>> table = compare_theories(dik, per, velocities=(1e-4, 1e-3))
    >>> bool((table["mu_persson"] > 0).all() and (table["contact_area_persson"] < 1).all())
    True
    >>> dict(table["mu_ratio"].sizes)
    {'substrate': 2, 'velocity': 2}
    """
    for name, ds, need in (("dik_result", dik_result, ("mu_hys", "contact_area_ratio")),
                           ("persson_result", persson_result, ("mu_visc", "contact_area_ratio"))):
        if not isinstance(ds, xr.Dataset):
            raise FricxrTypeError(f"compare_theories: {name} must be a Dataset, got {type(ds).__name__}.")
        for k in need:
            if k not in ds:
                raise SchemaError(f"compare_theories: {name} lacks {k!r}.")
        if "velocity" not in ds.dims:
            raise SchemaError(f"compare_theories: {name} has no 'velocity' dimension.")
    vel = np.atleast_1d(schema.check_parameter("velocity", velocities, what="compare_theories"))  # units converted
    if isinstance(vel, xr.DataArray):
        vel = np.atleast_1d(vel.values)

    def at(da):
        lv = np.log(da["velocity"])
        lo, hi = float(lv.min()), float(lv.max())
        if np.any((np.log(vel) < lo - 1e-9) | (np.log(vel) > hi + 1e-9)):
            raise ModelError(f"compare_theories: velocities {vel} leave the result's range "
                             f"[{math.exp(lo):.3g}, {math.exp(hi):.3g}] m/s.")
        out = da.assign_coords(log_v=("velocity", lv.values)).swap_dims(velocity="log_v").drop_vars("velocity")
        out = out.interp(log_v=np.log(vel)).rename(log_v="velocity")
        return out.assign_coords(velocity=("velocity", vel, {"units": "m/s", "long_name": "sliding velocity"}))

    def clean(da):
        return da.drop_vars([k for k in da.coords if k not in da.dims and k not in ("sample",)])

    mu_d, mu_p = clean(at(dik_result["mu_hys"])), clean(at(persson_result["mu_visc"]))
    a_d, a_p = clean(at(dik_result["contact_area_ratio"])), clean(at(persson_result["contact_area_ratio"]))
    out = xr.Dataset({
        "mu_dik": mu_d.assign_attrs(units="1", long_name="DIK hysteresis friction mu_hys"),
        "mu_persson": mu_p.assign_attrs(units="1", long_name="Persson viscoelastic friction mu_visc"),
        "mu_ratio": (mu_d / mu_p).assign_attrs(units="1", long_name="mu_hys (DIK) / mu_visc (Persson)"),
        "contact_area_dik": a_d.assign_attrs(units="1", long_name="DIK real contact area ratio A_c/A_0"),
        "contact_area_persson": a_p.assign_attrs(units="1", long_name="Persson contact area ratio P(q1)"),
    })
    return schema.add_provenance(out, "friction.compare_theories", parameters={"velocities": vel.tolist()})
