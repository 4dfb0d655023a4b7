"""Road defaults (issue 18 item 5): a 20 m profile at 1 mm fitted on its macro/microtexture, the
resolution flag from the profile's own step, PSD-fit descriptors outside the sampled band flagged."""

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr.surface as S
from fricxr.errors import FitWarning

TRUTH = dict(D1=2.3, D2=2.15, xi_perp=1.0e-3, xi_par=40e-3, lambda2=10e-3)
#: unevenness (10, 4, 1.7 m) and a megatexture wave (0.7 m): wavelength [m], amplitude [m]
LONG_WAVES = [(10.0, 6e-3), (4.0, 3e-3), (1.7, 1.5e-3), (0.7, 0.8e-3)]


@pytest.fixture(scope="module")
def road():
    p = S.synthetic_profile(**TRUTH, n=20000, dx=1e-3, seed=4)          # 20 m at 1 mm
    x = p["x"].values
    rng = np.random.default_rng(4)
    long = sum(a * np.sin(2 * np.pi * x / lam + rng.uniform(0, 2 * np.pi)) for lam, a in LONG_WAVES)
    out = p.copy()
    out["height"] = p["height"] + xr.DataArray(long, dims="x")
    return S.level(out)


def _close(fit, truth=TRUTH):
    assert float(fit["D1"]) == pytest.approx(truth["D1"], abs=0.06)   # the long waves add a little meso power
    assert float(fit["D2"]) == pytest.approx(truth["D2"], abs=0.03)
    for k in ("xi_perp", "xi_par"):          # 10-20 % high on seeds 4-7: the long waves add variance at xi_par
        assert float(fit[k]) == pytest.approx(truth[k], rel=0.25), k
    assert 0.8 < float(fit["lambda2"]) / truth["lambda2"] < 1.5   # lambda2 = 10 dx: the least resolved length


def test_default_window_recovers_the_macrotexture(road):
    h = S.hdc(road)                                         # lags to L/4 = 5 m
    fit = S.fit_bifractal(h)
    assert fit.attrs["lag_window"].startswith("auto: plateau")
    assert 0.05 < fit.attrs["fit_lag_max"] < 0.2            # m: past xi_par = 40 mm, below the megatexture
    _close(fit)
    assert int(fit["roughness_flag"]) == 0
    assert fit.attrs["sampling_step"] == pytest.approx(1e-3)


def test_every_lag_lands_on_the_unevenness(road):
    """The behaviour the default replaces: with every lag the plateau is put metres away."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        fit = S.fit_bifractal(S.hdc(road), lag_max="all")
    assert float(fit["xi_par"]) > 1.0
    assert fit.attrs["fit_lag_max"] > 4.0


def test_fit_psd_uses_the_same_window(road):
    fit = S.fit_psd(S.psd(road, bins=10))
    _close(fit)
    assert int(fit["roughness_flag"]) == 0 and not bool(fit["flag_outside_sampled_band"])


def test_lag_max_option_is_checked(road):
    from fricxr.errors import SchemaError

    with pytest.raises(SchemaError, match="lag_max='auto'"):
        S.fit_bifractal(S.hdc(road), lag_max="auto")


def test_auto_window_without_plateau_uses_every_lag():
    lag = np.logspace(-4, -1, 40)
    end, rule = S.fit.auto_lag_max(lag, 1e-8 * (lag / 1e-4) ** 1.2)       # pure power law
    assert end is None and rule.startswith("all lags")


def test_band_flag_on_lengths_outside_the_sampled_wavelengths():
    from fricxr.surface.psd_fit import band_flag

    q = np.logspace(2, 3.5, 20)                 # wavelengths 2 pi/10^3.5 = 2.0 mm ... 63 mm
    flag, notes = band_flag({"lambda2": 12e-9, "xi_par": 0.02}, q)
    assert flag == S.fit.ROUGHNESS_FIT_FLAGS.bit("outside_sampled_band") and "lambda2 = 1.2e-08" in notes[0]
    flag, notes = band_flag({"lambda2": 5e-3, "xi_par": 0.5}, q)
    assert flag and "xi_par" in notes[0]
    assert band_flag({"lambda2": 1.5e-3, "xi_par": 0.1}, q) == (0, [])   # within a factor 2 of the band


def test_fit_psd_flags_a_crossover_far_below_the_step():
    """A bifractal PSD whose lambda2 (93 µm) lies far below the shortest sampled wavelength (6.3 mm):
    whatever lambda2 the fit returns below 3 mm is flagged, one in the band is not."""
    import fricxr

    table = fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite")
    c = S.bifractal_psd(table, np.logspace(1.5, 3.0, 31), psd_dimension=1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = S.fit_psd(c, method="spectrum")
    lo = 2 * np.pi / 1e3
    outside = float(fit["lambda2"]) < lo / 2 or float(fit["xi_par"]) > 2 * 2 * np.pi / 10**1.5
    assert bool(fit["flag_outside_sampled_band"]) == outside
    assert any("sampled wavelength" in str(w.message) for w in caught) == outside


def test_resolution_flag_from_the_sampling_step():
    import fricxr
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.friction import simulate
    from fricxr.friction.dik.descriptors import sampling_step_of

    material = synthetic_compound(450.0, 0.6, 1.2e6)
    granite = fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite")
    coarse = granite.assign_attrs(sampling_step=1e-3)                       # a road profile at 1 mm
    assert sampling_step_of(coarse) == (1e-3, "sampling step of the fitted data (descriptors attrs)")
    v = np.logspace(-4, -2, 3)
    fine = simulate(material, granite, v, 12.3e3, temperature=20.0)
    road = simulate(material, coarse, v, 12.3e3, temperature=20.0)
    assert fine.attrs["resolution"] == 1e-6 and road.attrs["resolution"] == 1e-3
    lam = road["lambda_min"].values
    assert np.array_equal(road["flag_lambda_min_below_resolution"].values, lam < 1e-3)
    assert bool(road["flag_lambda_min_below_resolution"].any())             # lambda_min ~ µm: below 1 mm
    given = simulate(material, coarse, v, 12.3e3, temperature=20.0, resolution=1e-7)
    assert given.attrs["resolution"] == 1e-7
