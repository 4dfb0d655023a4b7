"""Single line, stack (line, x) and areal (y, x) scans, eager and dask-chunked, give the same results."""

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
import fricxr.surface as S

dask = pytest.importorskip("dask")


@pytest.fixture(scope="module")
def stack():
    p = S.synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, 2**14, 5e-6, seed=5, lines=4)
    z = p["height"].values.copy()
    z[np.random.default_rng(1).random(z.shape) < 0.04] = np.nan
    return p.copy(data={"height": z})


def test_stack_equals_pooled_single_lines(stack):
    pooled = S.hdc(stack)
    sums = counts = 0
    for i in range(stack.sizes["line"]):
        one = S.hdc(stack.isel(line=i))
        sums = sums + one["hdc"] * one["pair_count"]
        counts = counts + one["pair_count"]
    assert np.allclose(pooled["hdc"].values, (sums / counts).values, rtol=1e-13)


@pytest.mark.parametrize("func", ["level", "hdc", "psd", "height_distribution", "hdc_lines"])
def test_dask_equal(stack, func):
    f = {"level": S.level, "hdc": S.hdc, "psd": S.psd, "height_distribution": S.height_distribution,
         "hdc_lines": lambda p: S.hdc(p, average=False)}[func]
    eager = f(stack)
    lazy = f(stack.chunk(line=1))
    lazy = lazy.compute() if hasattr(lazy, "compute") else lazy
    for name in eager.data_vars:
        np.testing.assert_allclose(lazy[name].values, eager[name].values, rtol=1e-13, equal_nan=True)


def test_areal_scan_dask_and_axes(stack):
    z = stack["height"].values
    x = stack["x"].values
    y = np.arange(z.shape[0]) * 5e-6
    areal = constructors.areal_profile_dataset(z, x, y)
    lv = S.level(areal)
    assert lv["height"].dims == ("y", "x")
    h = S.hdc(lv, lags=[5e-6, 10e-6])
    xr.testing.assert_allclose(S.hdc(lv.chunk(y=2), lags=[5e-6, 10e-6]).compute(), h)
    hy = S.hdc(lv, axis="y", lags=[5e-6, 10e-6])
    assert np.all(hy["pair_count"].values == [np.sum(np.isfinite(lv["height"].values[1:] - lv["height"].values[:-1])),
                                              np.sum(np.isfinite(lv["height"].values[2:] - lv["height"].values[:-2]))])
    c = S.psd(lv)
    assert c["psd"].dims == ("wavenumber",)
    assert S.psd(lv, axis="y")["psd"].sizes["wavenumber"] == 2


def test_synthetic_lines_are_independent_and_reproducible():
    a = S.synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, 2**14, 5e-6, seed=9, lines=2)
    b = S.synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, 2**14, 5e-6, seed=9, lines=2)
    xr.testing.assert_identical(a["height"], b["height"])
    r = np.corrcoef(np.diff(a["height"].values, axis=1))[0, 1]   # increments decorrelate fast
    assert abs(r) < 0.05
    assert a.attrs["true_D1"] == 2.37
