"""propagate: dask, archive, Persson, masked cases and the input rules."""

import numpy as np
import pytest
import xarray as xr

from fricxr.errors import FricxrTypeError, ModelError
from fricxr.uncertainty import band, propagate

from .conftest import PRESSURE
from .test_propagate import V, _dry, _material, _surface

def test_dask_chunked_equals_in_memory(truth):
    mat, _, gen = truth
    kw = dict(draws=24, seed=9, temperature=20.0)
    mem = propagate(_material(truth, 0.01), _surface(truth), V, PRESSURE, _dry(gen, 0.1, 500.0, 0.05, 0.9), **kw)
    lazy = propagate(_material(truth, 0.01), _surface(truth), V, PRESSURE, _dry(gen, 0.1, 500.0, 0.05, 0.9),
                     chunks=5, **kw)
    assert lazy.attrs["uncertainty_scheduler"].startswith("dask")
    xr.testing.assert_allclose(mem[["mu", "mu_quantile", "mu_std"]], lazy[["mu", "mu_quantile", "mu_std"]],
                               rtol=1e-12)


def test_archive_round_trip(truth, tmp_path):
    import fricxr

    mat, _, gen = truth
    res = propagate(mat, _surface(truth), V, PRESSURE, _dry(gen, 0.1, 500.0, 0.05), draws=12, seed=4,
                    temperature=20.0)
    path = tmp_path / "band.nc"
    fricxr.to_netcdf(res, path)
    back = fricxr.open_dataset(path)
    xr.testing.assert_identical(back[["mu", "mu_quantile", "mu_std"]].load(), res[["mu", "mu_quantile", "mu_std"]])
    assert back.attrs["uncertainty_seed"] == 4
    assert "uncertainty.propagate_parameters" in back.attrs


def test_persson_band(truth):
    mat, _, _ = truth
    res = propagate(mat, _surface(truth), V, PRESSURE, theory="persson", draws=8, seed=1, temperature=20.0)
    lo, hi = band(res, 0.95)
    assert res.attrs["uncertainty_sources"] == ["dma", "surface"]
    assert np.all(lo < hi) and "mu_visc" in res


@pytest.mark.parametrize("kw, error, text", [
    ({"draws": 1}, ModelError, "draws=1"),
    ({"draws": 2.5}, FricxrTypeError, "draws"),
    ({"seed": -1}, ModelError, "seed"),
    ({"sources": ["roughness"]}, ModelError, "roughness"),
    ({"sources": []}, ModelError, "empty"),
    ({"theory": "gw"}, ModelError, "theory"),
])
def test_bad_arguments_are_refused(truth, kw, error, text):
    mat, surf, _ = truth
    with pytest.raises(error, match=text):
        propagate(mat, surf, V, PRESSURE, {"b": 7.0}, temperature=20.0, **kw)


def test_engine_validation_applies(truth):
    """Inputs go through the engine's own checks: a negative velocity is the engine's error."""
    mat, surf, _ = truth
    with pytest.raises(Exception, match="velocity"):
        propagate(mat, surf, [-1e-3], PRESSURE, {"b": 7.0}, draws=4, temperature=20.0)


def test_a_masked_case_stays_nan_with_the_engines_warning_only(truth):
    """A case without parameters (asphalt S0K has no Table 4 entry) is NaN in every quantile; the engine's
    DataQualityWarning says so and no raw numpy warning leaks from the reduction."""
    import warnings

    from fricxr.datasets import virtual_lab
    from fricxr.errors import DataQualityWarning

    mat, _, _ = truth
    b = xr.DataArray([7.0, np.nan], dims="substrate", coords={"substrate": ["granite", "asphalt"]})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = propagate(mat, virtual_lab.surfaces(), V[:1], PRESSURE, {"b": b, "b_stderr": 0.1}, draws=6,
                        temperature=20.0)
    assert {type(w.message) for w in caught} == {DataQualityWarning}
    q = res["mu_quantile"].sel(velocity=V[0])
    assert np.all(np.isnan(q.sel(substrate="asphalt"))) and np.all(np.isfinite(q.sel(substrate="granite")))
