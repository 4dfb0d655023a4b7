"""The .fricxr accessor only forwards: for every entry, the same result as the function it names."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import accessor


@pytest.mark.parametrize("name, module", sorted(accessor.FORWARDS.items()))
def test_every_forward_calls_its_function_with_the_object_first(name, module, monkeypatch):
    """Each method passes the object, positional and keyword arguments through and returns the result unchanged."""
    mod = importlib.import_module(f"fricxr.{module}")
    assert callable(getattr(mod, name)), f"fricxr.{module}.{name} is missing"
    calls = []
    sentinel = object()

    def recorder(*args, **kwargs):
        calls.append((args, kwargs))
        return sentinel

    monkeypatch.setattr(mod, name, recorder)
    ds = xr.Dataset({"height": ("x", np.arange(4.0))})
    for obj in (ds, ds["height"]):
        assert getattr(obj.fricxr, name)(1, "two", key=3) is sentinel
        assert calls[-1][0][0] is obj and calls[-1][0][1:] == (1, "two") and calls[-1][1] == {"key": 3}
    assert len(calls) == 2


@pytest.fixture(scope="module")
def profile():
    z = np.random.default_rng(1).standard_normal(4096) * 1e-5
    return fricxr.constructors.profile_dataset(z, dx=1e-6)


@pytest.mark.parametrize("name", ["level", "hdc", "psd", "rms_height", "rms_slope"])
def test_accessor_equals_function_on_a_profile(profile, name):
    via_accessor = getattr(profile.fricxr, name)()
    via_function = getattr(fricxr.surface, name)(profile)
    strip = (lambda o: o.drop_attrs()) if hasattr(via_function, "drop_attrs") else (lambda o: o)
    xr.testing.assert_identical(strip(via_accessor), strip(via_function))


def test_accessor_equals_function_on_a_dma_sweep():
    rep = fricxr.dma.synthetic_compound(300.0, 0.6, 1e6, per_decade=10)
    f = np.logspace(-1, 2, 8)
    temps = np.array([0.0, 20.0, 40.0])
    red = f[None, :] * 10.0 ** fricxr.dma.wlf_log_aT(temps, 3.85, 91.2, 20.0)[:, None]
    s, l = fricxr.dma.prony_moduli(2 * np.pi * red, rep.relaxation_time.values, rep.relaxation_strength.values,
                                   float(rep.equilibrium_modulus))
    sweeps = fricxr.constructors.dma_sweep_dataset(temps, f, s, l)
    via_accessor = sweeps.fricxr.shift_factors(20.0)
    via_function = fricxr.dma.shift_factors(sweeps, 20.0)
    xr.testing.assert_identical(via_accessor.drop_attrs(), via_function.drop_attrs())
    np.testing.assert_allclose(via_accessor["log_aT"].values, fricxr.dma.wlf_log_aT(temps, 3.85, 91.2, 20.0),
                               atol=1e-3)


def test_accessor_lists_its_forwards_in_dir():
    da = xr.DataArray(np.zeros(3), dims="x", name="height")
    assert set(accessor.FORWARDS) <= set(dir(da.fricxr))
