"""Constructors of the fricxr kinds from plain arrays, with units given explicitly.

``dma_sweep_dataset``, ``master_curve_dataset``, ``profile_dataset``,
``areal_profile_dataset`` and ``friction_dataset`` convert what they are given
to SI here and only here, attach the canonical units and long names of the
registry :mod:`fricxr.schema` and validate the result.  The ``_dataset`` names
do not shadow :func:`fricxr.dma.master_curve`, the :mod:`fricxr.friction`
package or :mod:`fricxr.io.profile`.  The registry does not import this module;
its old names (``fricxr.profile_dataset(...)``) remain as deprecated aliases.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import units as _units
from .errors import SchemaError, UnitError
from .rules import numbers
from .schema import DEFORMATIONS, VARIABLES, canonical_unit, validate

__all__ = ["dma_sweep_dataset", "master_curve_dataset", "profile_dataset", "areal_profile_dataset", "friction_dataset"]


def _array(name, values, unit, what=None):
    what = what or name
    values = numbers(values, name, "constructors")
    canon = canonical_unit(name)
    if unit is None:
        raise UnitError(f"{what}: give its unit explicitly (for example units={{'{name}': '{canon}'}}).")
    return _units.to_canonical(values, unit, canon, what=what)


def _var(name, dims, values, unit=None):
    unit = canonical_unit(name) if unit is None else unit
    data = _array(name, values, unit)
    if np.ndim(data) != len(dims):
        raise SchemaError(f"{name}: expected {len(dims)}-D values over {dims}, got shape {np.shape(data)}.")
    return xr.Variable(dims, data, {"units": canonical_unit(name), "long_name": VARIABLES[name][1]})


def dma_sweep_dataset(temperature, frequency, storage_modulus, loss_modulus, *, deformation="shear",
              temperature_unit="degC", frequency_unit="Hz", modulus_unit="Pa", attrs=None) -> xr.Dataset:
    """Build a DMA sweep Dataset from a temperature × frequency grid.

    Parameters
    ----------
    temperature : array_like, shape (nT,)
        Isotherm temperatures in ``temperature_unit``.
    frequency : array_like, shape (nf,)
        Test frequencies in ``frequency_unit`` ('Hz' or 'rad/s').
    storage_modulus, loss_modulus : array_like, shape (nT, nf)
        Moduli in ``modulus_unit``; NaN marks missing points.
    deformation : {'shear', 'tensile'}
        What the moduli are: G (shear) or E (tensile).  No conversion is made.

    Examples
    --------
    >>> import numpy as np
    >>> s = dma_sweep_dataset([0.0, 20.0], [1.0, 10.0], np.full((2, 2), 2.0), np.full((2, 2), 0.2), modulus_unit="MPa")
    >>> dict(s.sizes), float(s["storage_modulus"][0, 0])
    ({'temperature': 2, 'frequency': 2}, 2000000.0)
    """
    if deformation not in DEFORMATIONS:
        raise SchemaError(f"deformation={deformation!r}: use 'shear' or 'tensile'.")
    t = _var("temperature", ("temperature",), temperature, temperature_unit)
    f = _var("frequency", ("frequency",), frequency, frequency_unit)
    ds = xr.Dataset(
        {
            "storage_modulus": _var("storage_modulus", ("temperature", "frequency"), storage_modulus, modulus_unit),
            "loss_modulus": _var("loss_modulus", ("temperature", "frequency"), loss_modulus, modulus_unit),
        },
        coords={"temperature": t, "frequency": f},
        attrs={"deformation": deformation, **(attrs or {})},
    )
    return validate(ds, "dma_sweep")


def master_curve_dataset(frequency, storage_modulus, loss_modulus, *, reference_temperature, deformation="shear",
                 frequency_unit="Hz", modulus_unit="Pa", temperature_unit="degC", attrs=None) -> xr.Dataset:
    """Build a master-curve Dataset over reduced frequency at a reference temperature.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.logspace(-2, 6, 9)
    >>> m = master_curve_dataset(f, 1e6 * (1 + f**0.3), 2e5 * f**0.3, reference_temperature=20.0)
    >>> m.attrs["reference_temperature"], m["storage_modulus"].attrs["units"]
    (20.0, 'Pa')
    """
    if deformation not in DEFORMATIONS:
        raise SchemaError(f"deformation={deformation!r}: use 'shear' or 'tensile'.")
    f = _var("frequency", ("frequency",), frequency, frequency_unit)
    tref = _units.to_canonical(numbers(reference_temperature, "reference_temperature", "master_curve_dataset"),
                               temperature_unit, "degC", what="reference_temperature")
    if np.size(tref) != 1:
        raise SchemaError(f"reference_temperature: give one temperature, not {np.size(tref)} values.")
    tref = float(np.reshape(tref, ()))
    ds = xr.Dataset(
        {
            "storage_modulus": _var("storage_modulus", ("frequency",), storage_modulus, modulus_unit),
            "loss_modulus": _var("loss_modulus", ("frequency",), loss_modulus, modulus_unit),
        },
        coords={"frequency": f},
        attrs={"deformation": deformation, "reference_temperature": tref, **(attrs or {})},
    )
    ds = ds.sortby("frequency")
    return validate(ds, "master_curve")


def profile_dataset(height, x=None, *, dx=None, height_unit="m", x_unit="m", lines=None, attrs=None) -> xr.Dataset:
    """Build a line-profile Dataset (``height`` over ``x``, optionally over ``line``).

    Give either the positions ``x`` or the uniform spacing ``dx``.  A 2-D
    ``height`` of shape (n_lines, n_x) gives a ``line`` dim.

    Examples
    --------
    >>> import numpy as np
    >>> p = profile_dataset(np.array([0.0, 1.5, -0.5] * 6), dx=2.0, height_unit="um", x_unit="um")
    >>> p["height"].attrs["units"], float(p["x"][1]), float(p["height"][1])     # SI inside
    ('m', 2e-06, 1.5e-06)
    """
    h = numbers(height, "height", "profile_dataset")
    if h.ndim not in (1, 2):
        raise SchemaError(f"height: expected 1-D (x) or 2-D (line, x) values, got shape {h.shape}.")
    nx = h.shape[-1]
    if x is None:
        if dx is None:
            raise SchemaError("profile: give the positions x or the spacing dx.")
        x = np.arange(nx) * float(dx)
    dims = ("x",) if h.ndim == 1 else ("line", "x")
    coords = {"x": _var("x", ("x",), x, x_unit)}
    if h.ndim == 2:
        coords["line"] = ("line", np.arange(h.shape[0]) if lines is None else np.asarray(lines))
    ds = xr.Dataset({"height": _var("height", dims, h, height_unit)}, coords=coords, attrs=dict(attrs or {}))
    return validate(ds, "profile")


def areal_profile_dataset(height, x, y, *, height_unit="m", x_unit="m", y_unit="m", attrs=None) -> xr.Dataset:
    """Build an areal scan (``height`` over ``y``, ``x``).

    Examples
    --------
    >>> import numpy as np
    >>> x, y = np.arange(32.0), np.arange(20.0)
    >>> m = areal_profile_dataset(np.zeros((20, 32)), x, y, height_unit="nm", x_unit="um", y_unit="um")
    >>> m["height"].dims, float(m["x"][1])
    (('y', 'x'), 1e-06)
    """
    ds = xr.Dataset(
        {"height": _var("height", ("y", "x"), height, height_unit)},
        coords={"x": _var("x", ("x",), x, x_unit), "y": _var("y", ("y",), y, y_unit)},
        attrs=dict(attrs or {}),
    )
    return validate(ds, "profile")


def friction_dataset(velocity, mu, *, velocity_unit="m/s", dims=("velocity",), coords=None, attrs=None) -> xr.Dataset:
    """Build a friction Dataset (``mu`` over ``velocity`` and optional extra dims).

    ``dims`` names the axes of ``mu`` (``velocity`` among them); ``coords``
    gives the other coordinates, for example ``{"filler": [0, 40],
    "substrate": ["granite"], "condition": ["wet", "dry"]}``.

    Examples
    --------
    >>> import numpy as np
    >>> f = friction_dataset([1.0, 10.0, 100.0], [0.8, 1.0, 1.2], velocity_unit="mm/s")
    >>> f["velocity"].values.tolist(), f["velocity"].attrs["units"]
    ([0.001, 0.01, 0.1], 'm/s')
    """
    coords = dict(coords or {})
    c = {"velocity": _var("velocity", ("velocity",), velocity, velocity_unit)}
    for key, values in coords.items():
        values = np.asarray(values)
        c[key] = xr.Variable((key,), values, {"units": VARIABLES.get(key, ("1",))[0]} if values.dtype.kind in "fiu" else {})
    ds = xr.Dataset({"mu": _var("mu", dims, mu, "1")}, coords=c, attrs=dict(attrs or {}))
    return validate(ds, "friction")
