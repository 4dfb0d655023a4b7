"""HDC against brute force, dropouts, line weighting, areal scans, dask (THEORY.md §2.3).

Direct sums are exact to a few ulp (achieved <= 7e-16 relative against math.fsum);
the FFT variant to ~3e-13 on these 1500-point lines.
"""

import math

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
from fricxr.errors import SchemaError
from fricxr.surface import hdc
from fricxr.surface.hdc import default_lags, hdc_bruteforce, hdc_sums, hdc_sums_fft

#: relative tolerance of the exact sums (a few times the 4-7e-16 achieved)
EXACT = 2e-15
#: relative tolerance of the FFT variant (achieved 2.2-2.8e-13)
FFT = 1e-12


def brute_double_loop(z, k):
    """The estimator of THEORY.md §2.3 written as the plain double loop (valid pairs only)."""
    terms = []
    for i in range(len(z) - k):
        a, b = z[i], z[i + k]
        if np.isfinite(a) and np.isfinite(b):
            terms.append((b - a) ** 2)
    return math.fsum(terms) / len(terms), len(terms)


@pytest.fixture
def walk():
    rng = np.random.default_rng(7)
    return np.cumsum(rng.standard_normal(1500)) * 1e-6 + 3e-3  # offset: differences must not care


@pytest.mark.parametrize("small_work", [0, 10**9], ids=["numba", "numpy"])
@pytest.mark.parametrize("dropout", [0.0, 0.12])
def test_equals_double_loop(walk, dropout, small_work):
    z = walk.copy()
    z[np.random.default_rng(3).random(z.size) < dropout] = np.nan
    lags = default_lags(z.size, max_fraction=0.5)
    s, c = hdc_sums(z, lags, small_work=small_work)
    for j, k in enumerate(lags):
        ref, n = brute_double_loop(z, k)
        assert c[j] == n
        assert abs(s[j] / c[j] - ref) <= EXACT * ref


def test_block_boundaries_and_long_dropout_runs():
    rng = np.random.default_rng(0)
    z = np.cumsum(rng.standard_normal(40000))
    z[1000:5000] = np.nan          # a long gap crossing kernel blocks
    z[rng.random(z.size) < 0.05] = np.nan
    lags = np.array([1, 2, 7, 16383, 16384, 16385, 20000, 39998, 39999])
    s, c = hdc_sums(z, lags, block=4096, small_work=0)
    ref, cnt = hdc_bruteforce(z, lags)
    assert np.array_equal(c, cnt)
    ok = c > 0
    assert not ok[-1] and np.isnan(ref[-1])   # the last lag pairs two dropouts only
    assert np.allclose(s[ok] / c[ok], ref[ok], rtol=EXACT, atol=0)


def test_all_lags_mode_and_fft(walk):
    p = constructors.profile_dataset(walk, dx=2e-6)
    out = hdc(p, lags="all", max_fraction=0.5)
    assert out.sizes["lag"] == int(0.5 * (walk.size - 1))
    assert np.allclose(out["lag"].values, 2e-6 * np.arange(1, out.sizes["lag"] + 1))
    ref, _ = hdc_bruteforce(walk, np.arange(1, out.sizes["lag"] + 1))
    assert np.allclose(out["hdc"].values, ref, rtol=EXACT, atol=0)
    fft = hdc(p, lags="all", max_fraction=0.5, method="fft")
    assert np.allclose(fft["hdc"].values, ref, rtol=FFT, atol=0)
    assert np.array_equal(fft["pair_count"].values, out["pair_count"].values)


def test_fft_variant_with_dropouts(walk):
    z = walk.copy()
    z[::7] = np.nan
    lags = default_lags(z.size)
    s, c = hdc_sums_fft(z, lags)
    ref, cnt = hdc_bruteforce(z, lags)
    assert np.array_equal(c, cnt)
    assert np.allclose(s / c, ref, rtol=FFT, atol=0)


def test_default_lags_rule():
    k = default_lags(2**22)
    assert k[0] == 1 and k[-1] == int(0.25 * (2**22 - 1))
    assert len(k) == 85
    per_decade = len(k[k >= 100]) / math.log10(k[-1] / 100)
    assert 14 <= per_decade <= 16


def test_lines_weighted_by_pairs():
    rng = np.random.default_rng(1)
    z = np.cumsum(rng.standard_normal((3, 800)), axis=1)
    z[0, rng.random(800) < 0.5] = np.nan   # a line with many dropouts weighs less
    p = constructors.profile_dataset(z * 1e-6, dx=1e-6)
    out = hdc(p)
    k = np.rint(out["lag"].values / 1e-6).astype(int)
    s, c = hdc_sums(z * 1e-6, k)
    assert np.allclose(out["hdc"].values, s.sum(0) / c.sum(0), rtol=1e-14)
    assert np.array_equal(out["pair_count"].values, c.sum(0))
    per_line = hdc(p, average=False)
    assert per_line["hdc"].dims == ("line", "lag")
    assert np.allclose(per_line["hdc"].values, s / c, rtol=1e-14)


def test_user_lags_in_metres(walk):
    p = constructors.profile_dataset(walk, dx=2e-6)
    out = hdc(p, lags=[2e-6, 10e-6, 1e-4])
    assert np.allclose(out["lag"].values, [2e-6, 10e-6, 1e-4])
    ref, _ = hdc_bruteforce(walk, [1, 5, 50])
    assert np.allclose(out["hdc"].values, ref, rtol=EXACT, atol=0)
    assert out["hdc"].attrs["units"] == "m^2" and out["lag"].attrs["units"] == "m"


def test_areal_both_axes():
    rng = np.random.default_rng(2)
    z = np.cumsum(np.cumsum(rng.standard_normal((60, 80)), axis=0), axis=1) * 1e-7
    z[rng.random(z.shape) < 0.05] = np.nan
    x, y = np.arange(80) * 1e-6, np.arange(60) * 1e-6
    p = constructors.areal_profile_dataset(z, x, y)
    hx, hy = hdc(p, axis="x", lags=[1e-6, 5e-6]), hdc(p, axis="y", lags=[1e-6, 5e-6])
    sx, cx = hdc_sums(z, np.array([1, 5]))
    sy, cy = hdc_sums(z.T, np.array([1, 5]))
    assert np.allclose(hx["hdc"].values, sx.sum(0) / cx.sum(0), rtol=1e-13)
    assert np.allclose(hy["hdc"].values, sy.sum(0) / cy.sum(0), rtol=1e-13)
    both = hdc(p, axis="both", lags=[1e-6, 5e-6])
    assert np.allclose(both["hdc"].values, (sx.sum(0) + sy.sum(0)) / (cx.sum(0) + cy.sum(0)), rtol=1e-13)


def test_dask_chunked_equal():
    rng = np.random.default_rng(4)
    z = np.cumsum(rng.standard_normal((6, 3000)), axis=1) * 1e-6
    z[rng.random(z.shape) < 0.05] = np.nan
    p = constructors.profile_dataset(z, dx=1e-6)
    eager = hdc(p)
    lazy = hdc(p.chunk(line=2))
    assert lazy["hdc"].chunks is not None
    xr.testing.assert_allclose(lazy.compute(), eager, rtol=1e-14)
    eager_lines = hdc(p, average=False)
    lazy_lines = hdc(p.chunk(line=1), average=False).compute()
    assert np.array_equal(lazy_lines["hdc"].values, eager_lines["hdc"].values)


def test_input_not_modified_and_errors(walk):
    z = walk.copy()
    z[5] = np.nan
    p = constructors.profile_dataset(z, dx=1e-6)
    before = p.copy(deep=True)
    hdc(p)
    xr.testing.assert_identical(p, before)
    with pytest.raises(SchemaError, match="axis"):
        hdc(p, axis="z")
    with pytest.raises(SchemaError, match="method"):
        hdc(p, method="magic")
    xbad = np.r_[0.0, np.cumsum(np.random.default_rng(0).uniform(0.2, 3, z.size - 1))] * 1e-6
    bad = p.assign_coords(x=("x", xbad, {"units": "m"}))
    with pytest.raises(SchemaError, match="uniform"):
        hdc(bad)


def test_dataarray_input_and_schema(walk):
    p = constructors.profile_dataset(walk, dx=1e-6)
    a = hdc(p["height"])
    b = hdc(p)
    xr.testing.assert_identical(a["hdc"], b["hdc"])
    schema.validate(b, "hdc")


def test_average_pools_lines_but_keeps_case_dims():
    import xarray as xr

    import fricxr

    rng = np.random.default_rng(7)
    z = rng.standard_normal((2, 3, 400)) * np.array([1.0, 3.0])[:, None, None] * 1e-5
    ds = xr.Dataset({"height": (("substrate", "line", "x"), z, {"units": "m"})},
                    coords={"substrate": ["granite", "asphalt"], "x": ("x", np.arange(400) * 1e-6, {"units": "m"})})
    h = fricxr.surface.hdc(ds)
    assert h.hdc.dims == ("substrate", "lag")
    for sub in ("granite", "asphalt"):
        one = fricxr.surface.hdc(ds.sel(substrate=sub))
        np.testing.assert_allclose(h.hdc.sel(substrate=sub), one.hdc, rtol=1e-14)
    assert float(h.hdc.sel(substrate="asphalt")[0] / h.hdc.sel(substrate="granite")[0]) > 5  # 3x the heights
    p = fricxr.surface.psd(ds)
    assert p.psd.dims == ("substrate", "wavenumber")
