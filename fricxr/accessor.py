"""The ``.fricxr`` namespace on xarray objects: convenience only.

Every method forwards to the function of the same name in a fricxr module,
with the object as first argument, and adds nothing: ``ds.fricxr.hdc()`` is
``fricxr.surface.hdc(ds)``.  Functions are the API; see their docstrings.
"""

from __future__ import annotations

import functools
import importlib

import xarray as xr


def _forward(module: str, name: str):
    """A method that calls ``fricxr.<module>.<name>(obj, *args, **kwargs)``."""

    def method(self, *args, **kwargs):
        func = getattr(importlib.import_module(f"fricxr.{module}"), name)
        return func(self._obj, *args, **kwargs)

    method.__name__ = name
    method.__qualname__ = f"FricxrAccessor.{name}"
    method.__doc__ = f"Forward to :func:`fricxr.{module}.{name}` with this object as first argument."
    return method


#: method name -> module that holds the function
FORWARDS = {
    # data model and archive
    "validate": "schema",
    "conform": "schema",
    "to_canonical_units": "schema",
    "to_netcdf": "io",
    # DMA
    "shift_factors": "dma",
    "fit_wlf": "dma",
    "fit_arrhenius": "dma",
    "master_curve": "dma",
    "unshift": "dma",
    "fit_prony": "dma",
    "fit_polynomial": "dma",
    "evaluate": "dma",
    "relaxation_spectrum": "dma",
    "spectrum_slope": "dma",
    "modulus_ratio": "dma",
    "adhesion_exponent": "dma",
    "to_tensile": "dma",
    "to_shear": "dma",
    "rereference": "dma",
    "characterise": "dma",
    # surface
    "level": "surface",
    "height_distribution": "surface",
    "summits": "surface",
    "summit_height_distribution": "surface",
    "fit_s_parameter": "surface",
    "hdc": "surface",
    "psd": "surface",
    "fit_bifractal": "surface",
    "fit_monofractal": "surface",
    "rms_height": "surface",
    "rms_slope": "surface",
    "to_surfacetopography": "surface",
    "to_velocity_frame": "surface",
    "psd_2d": "surface",
    "psd_1d": "surface",
    "bifractal_psd": "surface",
    "fit_psd": "surface",
    "areal_psd": "surface",
    # friction
    "simulate": "friction",
    "fit": "friction",
    "confidence_band": "friction",
    "confidence_intervals": "friction",
    "friction_master_curve": "friction",
    "persson": "friction",
    # uncertainty (the material is the first argument)
    "propagate": "uncertainty",
    "variance_shares": "uncertainty",
    "fit_band": "uncertainty",
    "bootstrap_isotherms": "uncertainty",     # the sweep set first
    "bootstrap_profiles": "uncertainty",      # the profile set first
    "bootstrap_psd": "uncertainty",
}


class FricxrAccessor:
    """``obj.fricxr``: forwards to the fricxr functions (see :data:`FORWARDS`)."""

    def __init__(self, obj):
        self._obj = obj

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(FORWARDS))


for _name, _module in FORWARDS.items():
    setattr(FricxrAccessor, _name, _forward(_module, _name))


@functools.lru_cache(maxsize=1)
def register() -> None:
    """Register the accessor on Dataset and DataArray (idempotent)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", xr.core.extensions.AccessorRegistrationWarning)
        xr.register_dataset_accessor("fricxr")(FricxrAccessor)
        xr.register_dataarray_accessor("fricxr")(FricxrAccessor)
