"""The .fricxr accessor only forwards: same result as the function, for every entry."""

from __future__ import annotations

import importlib

import numpy as np
import xarray as xr

import fricxr
from fricxr import accessor


def test_every_forward_target_exists():
    for name, module in accessor.FORWARDS.items():
        mod = importlib.import_module(f"fricxr.{module}")
        assert callable(getattr(mod, name)), f"fricxr.{module}.{name} is missing"


def test_accessor_equals_function_on_a_profile():
    z = np.random.default_rng(1).standard_normal(256) * 1e-5
    ds = fricxr.schema.profile(z, dx=1e-6)
    via_accessor = ds.fricxr.level()
    via_function = fricxr.surface.level(ds)
    xr.testing.assert_identical(via_accessor.drop_attrs(), via_function.drop_attrs())


def test_accessor_on_dataarray_and_dir():
    da = xr.DataArray(np.zeros(3), dims="x", name="height")
    assert "hdc" in dir(da.fricxr) and "simulate" in dir(da.fricxr)
