"""PSD as a surface input (THEORY.md §16.1): binning, 1-D <-> 2-D, bifractal PSD, PSD fits."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.errors import ModelError, SchemaError
from fricxr.surface.bifractal import bifractal_hdc
from fricxr.surface.psd_convert import _I, hdc_from_psd_arrays, self_affine_factor

NAMES = ("D1", "D2", "xi_perp", "xi_par", "lambda2")


@pytest.fixture(scope="module")
def table():
    return fricxr.datasets.load("busse2010_surfaces")


def one_sided(q, c):
    return xr.Dataset({"psd": ("wavenumber", c, {"units": "m^3"})},
                      coords={"wavenumber": ("wavenumber", q, {"units": "1/m"})}, attrs={"psd_dimension": 1})


def synthetic(table, sub):
    row = table.sel(substrate=sub)
    return fricxr.surface.synthetic_profile(*(float(row[k]) for k in NAMES), 2**15, 2e-6, seed=7, lines=8)


def test_binned_psd_counts_and_means(table):
    prof = synthetic(table, "granite")
    raw = fricxr.surface.psd(prof)
    b = fricxr.surface.psd(prof, bins=10)
    assert int(b["count"].sum()) == raw.sizes["wavenumber"]
    assert b.attrs["psd_dimension"] == 1 and b.attrs["bins_per_decade"] == 10
    # the last bin is the mean of the raw values in its decade slice, at their geometric-mean wavenumber
    k = np.floor(np.log10(raw.wavenumber.values) * 10 + 1e-9)
    sel = k == k[-1]
    assert float(b.psd[-1]) == pytest.approx(float(raw.psd.values[sel].mean()), rel=1e-12)
    assert float(b.wavenumber[-1]) == pytest.approx(math.exp(np.log(raw.wavenumber.values[sel]).mean()), rel=1e-12)
    with pytest.raises(SchemaError, match="bins"):
        fricxr.surface.psd(prof, bins=0)


def test_self_affine_factor_and_abel_agree_on_power_law():
    assert float(self_affine_factor(0.656)) == pytest.approx(0.546, abs=5e-4)
    q = np.logspace(3, 6, 61)
    H = 0.656
    one = one_sided(q, 1e-12 * (q / 1e3) ** (-(1 + 2 * H)))
    a = fricxr.surface.psd_2d(one)
    b = fricxr.surface.psd_2d(one, method="self_affine")
    c = fricxr.surface.psd_2d(one, method="self_affine", hurst=H)
    assert a.psd.attrs["units"] == "m^4" and a.attrs["psd_dimension"] == 2
    np.testing.assert_allclose(a.psd, c.psd, rtol=1e-12)      # measured 9e-15 (power-law continuation exact)
    np.testing.assert_allclose(b.psd, c.psd, rtol=1e-9)


def test_projection_abel_round_trip_and_parseval(table):
    q = np.logspace(0, 8, 321)
    row = table.sel(substrate="granite")
    two = fricxr.surface.bifractal_psd(row, q)
    one = fricxr.surface.psd_1d(two)
    back = fricxr.surface.psd_2d(one)
    inner = (q > 10) & (q < 1e7)
    np.testing.assert_allclose(back.psd.values[inner], two.psd.values[inner], rtol=1e-2)   # 6e-3 at the q0 corner
    np.testing.assert_allclose(back.psd.values[q > 1e4], two.psd.values[q > 1e4], rtol=1e-3)
    var1 = np.trapezoid(one.psd.values * q, np.log(q))
    var2 = 2 * math.pi * np.trapezoid(two.psd.values * q * q, np.log(q))
    assert var1 == pytest.approx(var2, rel=3e-3)                                         # measured 1.3e-3
    assert var2 == pytest.approx(float(row.xi_perp) ** 2 / 2, rel=3e-3)                  # 'variance' roll-off
    # the 1-D model matches the projection exactly on the power-law ranges
    model1 = fricxr.surface.bifractal_psd(row, q, psd_dimension=1)
    deep = q > 1e5
    np.testing.assert_allclose(one.psd.values[deep], model1.psd.values[deep], rtol=1e-3)


def test_bifractal_psd_is_consistent_with_the_hdc_model(table):
    # per range: the power law of the given amplitude has exactly the model's HDC
    H, a = 0.63, 2.0
    q = np.logspace(-3, 12, 3001)
    lag = np.logspace(-4, -1, 4)
    c1 = 2 * a / (4 * _I(H)) * q ** (-(1 + 2 * H))
    np.testing.assert_allclose(hdc_from_psd_arrays(lag, q, c1, 1), a * lag ** (2 * H), rtol=1e-3)
    c2 = a / (4 * _I(H)) * self_affine_factor(H) * q ** (-2 - 2 * H)
    np.testing.assert_allclose(hdc_from_psd_arrays(lag, q, c2, 2), a * lag ** (2 * H), rtol=1e-3)
    # the whole surface: plateau xi_perp^2; below xi_par the sharp-cornered model is only approached (the HDC
    # is not local in q): measured ratios 0.62-0.89 (granite) and 0.39-0.78 (asphalt, lowest near lambda2)
    qq = np.logspace(0, 8, 801)
    for sub in ("granite", "asphalt"):
        row = table.sel(substrate=sub)
        d = [float(row[k]) for k in NAMES]
        c = fricxr.surface.bifractal_psd(row, qq).psd.values
        lags = np.logspace(-6, math.log10(d[3]), 20)
        ratio = hdc_from_psd_arrays(lags, qq, c, 2) / bifractal_hdc(lags, *d)
        assert 0.35 < ratio.min() and ratio.max() < 1.0
        assert hdc_from_psd_arrays(np.array([100 * d[3]]), qq, c, 2)[0] == pytest.approx(d[2] ** 2, rel=0.02)
    low = fricxr.surface.bifractal_psd(table.sel(substrate="granite"), qq, roll_off="xi_par")
    assert float(low.roll_off_wavenumber) == pytest.approx(2 * math.pi / 2490e-6)
    var = 2 * math.pi * np.trapezoid(low.psd.values * qq * qq, np.log(qq))
    assert var / (310e-6**2 / 2) == pytest.approx(0.134, abs=0.005)


def test_bifractal_psd_errors(table):
    with pytest.raises(ModelError, match="wavenumber"):
        fricxr.surface.bifractal_psd(table, [1e3, 1e2])
    with pytest.raises(ModelError, match="roll_off"):
        fricxr.surface.bifractal_psd(table, [1e2, 1e3], roll_off="none")
    bad = table.copy()
    bad["D1"] = bad["D1"] * 0 + 3.2
    with pytest.raises((ModelError, SchemaError)):
        fricxr.surface.bifractal_psd(bad, [1e2, 1e3])


def test_fit_psd_recovers_synthetic_descriptors(table):
    for sub in ("granite", "asphalt"):
        row = table.sel(substrate=sub)
        truth = {k: float(row[k]) for k in NAMES}
        prof = synthetic(table, sub)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fit = fricxr.surface.fit_psd(fricxr.surface.psd(prof))
        for k in ("D1", "D2"):
            assert abs(float(fit[k]) - truth[k]) < 0.03, (sub, k, float(fit[k]))
        for k in ("xi_perp", "xi_par", "lambda2"):
            assert abs(float(fit[k]) / truth[k] - 1) < 0.15, (sub, k, float(fit[k]))
        assert f"{'D1'}_stderr" in fit and "correlation" in fit


def test_fit_psd_spectrum_recovers_its_model_over_substrates(table):
    c = fricxr.surface.bifractal_psd(table, np.logspace(1.5, 6, 91), psd_dimension=2)
    fit = fricxr.surface.fit_psd(c, method="spectrum")
    assert fit.D1.dims == ("substrate",)
    g = fit.sel(substrate="granite")
    for k in NAMES:
        assert float(g[k]) == pytest.approx(float(table[k].sel(substrate="granite")), rel=1e-9)
    assert float(g.hurst1) == pytest.approx(3 - 2.37, rel=1e-9)
    # asphalt's mesoscopic range spans only 0.09 decade of q in this PSD (q0 = 829, q2 = 1023 1/m): D1 is not
    # identifiable from the spectrum, the rest is
    a = fit.sel(substrate="asphalt")
    assert float(a.D2) == pytest.approx(2.09, abs=5e-4)
    assert float(a.xi_perp) == pytest.approx(430e-6, rel=5e-4)
    mono = fricxr.surface.fit_psd(c.sel(substrate="granite"), model="monofractal")
    assert 2.0 < float(mono.D1) < 3.0 and "D2" not in mono
    with pytest.raises(ModelError, match="model"):
        fricxr.surface.fit_psd(c, model="trifractal")


def test_log_bins_are_the_mean_of_their_periodogram_values_per_line():
    """psd(bins=) against a per-bin mean computed by hand, on a stack of lines (one line with a NaN bin value)."""
    from fricxr.surface.psd import bin_psd, log_bin

    rng = np.random.default_rng(3)
    q = np.linspace(10.0, 1e5, 3000)
    values = rng.lognormal(size=(2, q.size))
    values[1, 2500] = np.nan
    raw = xr.Dataset({"psd": (("line", "wavenumber"), values, {"units": "m^3"})},
                     coords={"wavenumber": ("wavenumber", q, {"units": "1/m"})})
    binned = bin_psd(raw, 10)
    idx, nb, centre, counts = log_bin(q, 10)
    expected = np.array([[row[idx == k].mean() for k in range(nb)] for row in values])
    np.testing.assert_allclose(binned.psd.values, expected, rtol=1e-13)
    assert np.isnan(binned.psd.values[1, idx[2500]]) and np.isfinite(binned.psd.values[0]).all()
    np.testing.assert_array_equal(binned["count"].values, counts)
    np.testing.assert_allclose(binned.wavenumber.values, centre, rtol=0)
