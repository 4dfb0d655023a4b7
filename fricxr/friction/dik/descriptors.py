"""Surface inputs of the DIK model: descriptors and measured heights (THEORY.md §2.4-2.9).

:func:`resolve_surface` converts the descriptors to SI
(``schema.conform(surface, "descriptors")``), checks their physical ranges and
the order of the cut-off lengths, and builds the Greenwood-Williamson
functions of measured heights (empirical, THEORY.md §2.9) with the sigma_HD
(A3) and z_max (A5) they imply.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import xarray as xr

from ... import schema
from ...errors import FricxrTypeError, ModelError, SchemaError
from .geometry import sigma_from_xi_perp
from ...rules import attr_quantity
from .gw import EmpiricalGW
from ..material.inputs import as_parameter, assume_canonical

__all__ = ["Surface", "resolve_surface", "sampling_step_of", "DESCRIPTORS"]

#: the descriptors the DIK model needs (plus optional sigma_hd, z_max)
DESCRIPTORS = ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")


@dataclasses.dataclass(frozen=True)
class Surface:
    """Resolved surface: descriptor DataArrays [SI], sigma_HD, z_max/sigma_HD and the GW functions."""

    descriptors: dict
    sigma_hd: xr.DataArray
    zmax_hat: xr.DataArray
    gw: object  # None (Gaussian), EmpiricalGW, or dict substrate -> EmpiricalGW

    @property
    def height_distribution(self) -> str:
        return "gaussian" if self.gw is None else "empirical"


def _checked_descriptors(surface, what):
    if not isinstance(surface, xr.Dataset):
        raise FricxrTypeError(f"{what}: surface: expected a descriptors Dataset (D1, D2, xi_perp, xi_par, lambda2, s), "
                              f"got {type(surface).__name__}.")
    # a handful of numbers per substrate: dask-backed descriptors are computed here (results equal in-memory ones)
    surface = schema.conform(assume_canonical(surface), "descriptors").compute()
    if "s" not in surface:
        raise SchemaError(f"{what}: surface: the affine summit parameter 's' is missing (Table 1: 1.25).")
    out = {}
    for key in DESCRIPTORS + ("sigma_hd", "z_max"):
        if key in surface and surface[key].dtype.kind not in "fiub":
            raise ModelError(f"{what}: surface: {key} holds {surface[key].dtype} values; give numbers.")
    for key in DESCRIPTORS + ("sigma_hd",):
        if key in surface:
            out[key] = surface[key].astype(float)
            schema.check_parameter(key, out[key].values, what=f"{what}: surface")
    if np.any(out["D2"].values <= 2.0):
        raise ModelError(f"{what}: surface: D2 = 2 gives no summits (n_s = (D2 - 2)/(D2 - 1) = 0, THEORY.md §2.8); "
                         "the DIK model needs 2 < D2 < 3.")
    if np.any((out["lambda2"] >= out["xi_par"]).values):
        raise ModelError(f"{what}: surface: lambda2 >= xi_par; the cross-over length must lie below the lateral "
                         "cut-off (lambda2 < xi_par, THEORY.md §2.5). Check the order of the descriptors.")
    if "z_max" in surface:
        z = surface["z_max"].astype(float)
        if not np.all(np.isfinite(z.values)):
            raise ModelError(f"{what}: surface: z_max contains NaN or inf; give the fixed point of Eq. (7) [m].")
        out["z_max"] = z
    return out


def sampling_step_of(surface, heights=None):
    """``(step [m], source)``: the sampling step of the data behind a surface, or (None, reason).

    Read from ``attrs["sampling_step"]`` of the descriptors (set by
    :func:`fricxr.surface.fit_bifractal` and :func:`fricxr.surface.fit_psd`)
    or from the spacing of the ``x`` coordinate of measured ``heights``; the
    λ_min resolution flag of :func:`fricxr.friction.simulate` uses it as the
    profile's resolution when none is given.
    """
    attrs = getattr(surface, "attrs", {}) or {}
    if "sampling_step" in attrs:   # a number [m] or a quantity string such as '2 um' (the attrs rule)
        step = attr_quantity(attrs, "sampling_step", "m", what="surface")
        if step > 0:
            return step, "sampling step of the fitted data (descriptors attrs)"
    if isinstance(heights, (xr.Dataset, xr.DataArray)) and "x" in heights.coords and heights.sizes.get("x", 0) > 1:
        x = schema.to_canonical_units(heights)["x"]    # x in mm counts in m (Dataset or DataArray)
        step = float((x[-1] - x[0]) / (x.size - 1))
        if step > 0:
            return step, "sampling step of the measured heights"
    return None, "not known"


def _height_values(heights, what):
    """Heights [m] as a DataArray (profile Datasets and DataArrays converted to SI)."""
    if isinstance(heights, xr.Dataset):
        if "height" not in heights:
            raise SchemaError(f"{what}: heights: a Dataset must hold 'height' (a levelled profile).")
        return schema.to_canonical_units(heights)["height"]
    if isinstance(heights, xr.DataArray):
        return as_parameter("height", heights, check=False, what=what)
    try:
        return xr.DataArray(np.asarray(heights, dtype=float).ravel())
    except (TypeError, ValueError):
        raise ModelError(f"{what}: heights must be numbers [m].") from None


def _empirical(values, what, label=""):
    vals = np.asarray(values, dtype=float).ravel()
    vals = vals[np.isfinite(vals)]
    if vals.size < 16 or not np.ptp(vals) > 0:
        raise ModelError(f"{what}: heights{label}: fewer than 16 finite, non-constant values; give a measured "
                         "profile [m].")
    emp = EmpiricalGW(vals)
    return emp, float(np.std(vals)), _mode_hat(emp)


def _mode_hat(emp):
    """Mode of the standardised height distribution (histogram with Gaussian smoothing), A5."""
    x = emp.x
    edges = np.linspace(x[0], x[-1], 201)
    hist, _ = np.histogram(x, edges)
    kern = np.exp(-0.5 * (np.arange(-10, 11) / 4.0) ** 2)
    smooth = np.convolve(hist, kern / kern.sum(), mode="same")
    i = int(np.argmax(smooth))
    return 0.5 * (edges[i] + edges[i + 1])


def resolve_surface(surface, heights=None, z_max="mode", *, what="simulate") -> Surface:
    """Checked SI descriptors, sigma_HD, z_max/sigma_HD and the GW functions (THEORY.md §2.9, A3, A5).

    Parameters
    ----------
    surface : xarray.Dataset
        Descriptors D1, D2 [1], xi_perp, xi_par, lambda2 [m; units converted], s [1],
        optional sigma_hd, z_max [m], scalars or over ``substrate``.
    heights : array_like, DataArray or profile Dataset, optional
        Measured heights [m; units converted]; over ``substrate`` for one distribution each.
    z_max : 'mode' or float
        Fixed point of Eq. (7): the mode, or z_max/sigma_HD.
    """
    desc = _checked_descriptors(surface, what)
    sigma_hd = desc.pop("sigma_hd", None)
    surf_zmax = desc.pop("z_max", None)
    gw, std_da, mode_da = None, None, None
    if heights is not None:
        h = _height_values(heights, what)
        if "substrate" in h.dims:
            subs = h["substrate"].values
            parts = [_empirical(h.sel(substrate=k).values, what, f" (substrate {k})") for k in subs]
            gw = {k: p[0] for k, p in zip(subs, parts)}
            coord = {"substrate": subs}
            std_da = xr.DataArray([p[1] for p in parts], dims="substrate", coords=coord)
            mode_da = xr.DataArray([p[2] for p in parts], dims="substrate", coords=coord)
        else:
            gw, std, mode = _empirical(h.values, what)
            std_da, mode_da = xr.DataArray(std), xr.DataArray(mode)
    if sigma_hd is None:
        sigma_hd = std_da if std_da is not None else xr.apply_ufunc(sigma_from_xi_perp, desc["xi_perp"])  # A3
    if z_max == "mode":
        if surf_zmax is not None:
            zmax_hat = surf_zmax / sigma_hd
        else:
            zmax_hat = mode_da if mode_da is not None else xr.DataArray(0.0)
    else:
        zmax_hat = xr.DataArray(float(z_max))
    return Surface(desc, sigma_hd, zmax_hat, gw)
