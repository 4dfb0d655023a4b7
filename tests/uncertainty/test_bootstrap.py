"""Resampling sources: the isotherm jackknife and the bootstrap over profile lines (THEORY.md §17.2b)."""

import warnings

import numpy as np
import pytest
import xarray as xr

from fricxr.errors import ModelError, SchemaError
from fricxr.uncertainty import bootstrap_isotherms, bootstrap_profiles, bootstrap_psd, propagate
from fricxr.uncertainty.bootstrap import line_weights, removable_isotherms

from .conftest import PRESSURE

FEW = np.arange(-20.0, 60.1, 10.0)       # 9 isotherms 10 K apart: cheap, still overlapping above -20 degC
SMALL = dict(D1=2.3, D2=2.6, xi_perp=20e-6, xi_par=200e-6, lambda2=10e-6, n=2 ** 12, dx=1e-6)


def _sweeps(seed=5, noise=0.01, temperatures=FEW):
    from fricxr.datasets import virtual_lab

    sw = virtual_lab.make_dma_sweeps(seed=seed, noise=noise, temperatures=temperatures)
    return sw.sel(filler=40.0, drop=True)[["storage_modulus", "loss_modulus"]]


def _central(sweeps, tau_range=None):
    from fricxr import dma

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return dma.fit_prony(dma.master_curve(sweeps, dma.shift_factors(sweeps, 20.0, refine=False)),
                             tau_range=tau_range)


def _log_moduli(prony, f):
    from fricxr.dma.prony import prony_moduli

    g = np.atleast_2d(prony["relaxation_strength"].values)
    S, L = prony_moduli(2 * np.pi * f[None, :], prony["relaxation_time"].values, g,
                        np.atleast_1d(prony["equilibrium_modulus"].values))
    return np.log10(np.c_[S, L])


# --------------------------------------------------------------------------
# isotherms
# --------------------------------------------------------------------------

def test_removable_isotherms_keep_the_ends_the_reference_and_the_overlap():
    """-45 degC cannot go (its neighbours -50 and -40 are 3.8 decades apart, windows of 3), nor the ends or
    20 degC (the reference); in the rubbery range (0.2 decades per 5 K) every interior isotherm can."""
    from fricxr import dma

    sw = _sweeps(temperatures=np.arange(-50.0, 60.1, 5.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        shifts = dma.shift_factors(sw, 20.0, refine=False)
    temps = sw["temperature"].values
    gone = temps[removable_isotherms(sw, shifts, 20.0)]
    assert -45.0 not in gone and -50.0 not in gone and 60.0 not in gone and 20.0 not in gone
    assert set(temps[(temps > 0) & (temps < 60) & (temps != 20)]) <= set(gone)


def test_each_draw_is_the_scaled_fit_without_its_isotherms():
    """Entry 0 is the fit on all isotherms; entry d is central + sqrt((n - k)/k) (fit without the left-out
    isotherms - central), recomputed here by hand from the temperatures that draw kept."""
    sw = _sweeps()
    b = bootstrap_isotherms(sw, 20.0, draws=2, seed=4, leave_out=1)
    central = _central(sw)
    assert np.array_equal(b["relaxation_strength"].isel(draw=0).values, central["relaxation_strength"].values)
    n, k = b.attrs["bootstrap_removable"], b.attrs["bootstrap_leave_out"]
    assert b.attrs["bootstrap_scale"] == pytest.approx(np.sqrt((n - k) / k))
    # the left-out isotherm of draw 1 is where its shift is NaN before scaling: find it from log_aT_draws
    la = b["log_aT_draws"].isel(draw=1)
    dropped = float(sw["temperature"][np.isnan(la.values)].item())
    tau = central["relaxation_time"].values
    alone = _central(sw.drop_sel(temperature=dropped), (tau[0], tau[-1]))
    expected = central["relaxation_strength"] + b.attrs["bootstrap_scale"] * (
        alone["relaxation_strength"] - central["relaxation_strength"])
    np.testing.assert_allclose(b["relaxation_strength"].isel(draw=1), expected.clip(min=0), rtol=1e-12,
                               atol=1e-12 * float(central["relaxation_strength"].max()))
    assert b.attrs["uncertainty_method"].startswith("bootstrap over isotherms")


def test_isotherm_draws_enter_propagate_as_drawn():
    from fricxr.datasets import virtual_lab

    sw = _sweeps()
    b = bootstrap_isotherms(sw, 20.0, draws=3, seed=1)
    surf = virtual_lab.surfaces().sel(substrate="granite")
    v = [1e-4, 1e-2]
    kw = dict(temperature=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["dma"], draws=3, **kw)
        off = propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["surface"], draws=3, **kw)
    assert res.attrs["uncertainty_dma_route"] == "bootstrap" and np.all(res["mu_std"] > 0)
    assert "dma" not in res.attrs["uncertainty_sources_without_uncertainty"]
    assert np.all(off["mu_std"].values == 0.0)            # not drawn: the material's entry 0
    np.testing.assert_allclose(off["mu"], res["mu"], rtol=1e-12)
    with pytest.raises(ModelError, match="draws=3"):
        propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["dma"], draws=5, **kw)


def test_isotherm_bootstrap_refuses_a_set_too_sparse():
    with pytest.raises(ModelError, match="leave_out"):
        bootstrap_isotherms(_sweeps(), 20.0, draws=2, leave_out=50)


@pytest.mark.slow
def test_isotherm_bootstrap_recovers_the_noise_spread():
    """Known truth: the virtual lab's sweeps with 1 % noise redrawn 20 times give the real spread of the
    master curve; the jackknife of ONE noisy set gives about the same spread where friction probes the
    curve (the transition, 10 Hz ... 1 MHz), within a factor 2.  (On the rubbery plateau below 10 Hz, where
    the true spread is 0.03 %, the jackknife gives up to 5x more: conservative; THEORY.md §17.2b.)"""
    temps = np.arange(-50.0, 60.1, 5.0)
    f = np.logspace(1, 6, 6)
    mc = np.std([_log_moduli(_central(_sweeps(seed=s, temperatures=temps)), f)[0] for s in range(20)], axis=0,
                ddof=1)
    ratios = []
    for seed in range(2):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            b = bootstrap_isotherms(_sweeps(seed=100 + seed, temperatures=temps), 20.0, draws=40, seed=seed)
        x = _log_moduli(b, f)
        ratios.append(np.sqrt(np.mean((x[1:] - x[0]) ** 2, axis=0)) / mc)
    g = np.exp(np.mean(np.log(ratios)))
    assert 0.5 < g < 2.0, np.round(ratios, 2)


# --------------------------------------------------------------------------
# profile lines
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def lines():
    from fricxr.surface import synthetic_profile

    return synthetic_profile(**SMALL, seed=3, lines=6)


def _repeated(profiles, w):
    idx = np.repeat(np.arange(w.size), w.astype(int))
    return profiles.isel(line=idx).assign_coords(line=np.arange(idx.size))


def test_weighted_pooling_is_the_hdc_and_psd_of_the_resampled_lines(lines):
    """The bootstrap pools per-line sums with the multiplicities: the same as hdc/psd of the lines repeated
    (brute force), to 1e-12; entry 0 is the pooled result of all lines."""
    from fricxr.surface import hdc, level, psd
    from fricxr.uncertainty.bootstrap import _pooled

    levelled = level(lines)
    w = line_weights(6, 3, seed=2)
    per = hdc(levelled, average=False)
    pooled = _pooled(per["hdc"], per["pair_count"], w, "line")
    for d in range(4):
        brute = hdc(_repeated(levelled, w.values[d]))["hdc"]
        np.testing.assert_allclose(pooled.isel(draw=d), brute, rtol=1e-12)
    spectra = bootstrap_psd(lines, draws=3, seed=2)
    for d in range(4):
        brute = psd(_repeated(levelled, w.values[d]), bins=10)["psd"]
        np.testing.assert_allclose(spectra["psd"].isel(draw=d), brute, rtol=1e-12)
    assert int(w.values[1:].sum(axis=1).min()) == 6 and np.all(w.values[0] == 1)


def test_profile_bootstrap_entry0_is_the_pooled_fit_and_draws_vary(lines):
    from fricxr.surface import fit_bifractal, fit_s_parameter, hdc, level

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = bootstrap_profiles(lines, draws=3, seed=1)
        central = fit_bifractal(hdc(level(lines)))
    for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2"):
        assert float(b[k].isel(draw=0)) == pytest.approx(float(central[k]), rel=1e-9)
        assert float(b[k].std("draw")) > 0
    assert float(b["s"].isel(draw=0)) == pytest.approx(float(fit_s_parameter(level(lines))["s"]), rel=1e-12)
    with pytest.raises(SchemaError, match="'row'"):
        bootstrap_profiles(lines, draws=3, dim="row")


def test_bootstrapped_psd_gives_a_persson_band(lines, truth):
    mat, _, _ = truth
    spectra = bootstrap_psd(lines, draws=4, seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = propagate(mat, spectra, [1e-3], 3e5, theory="persson", sources=["surface"], draws=4,
                        temperature=20.0)
    assert res.attrs["uncertainty_surface_method"] == "bootstrap over profile lines"
    assert np.all(res["mu_visc_std"] > 0)


@pytest.mark.slow
def test_profile_bootstrap_recovers_the_line_to_line_spread():
    """Known truth: 30 independent sets of 8 lines of one bifractal spectrum give the real spread of the
    descriptors; the bootstrap of ONE set recovers it (geometric mean of the ratios over the five
    descriptors within 0.6 ... 1.4), where the HDC fit's standard errors miss it by up to 10x."""
    from fricxr.surface import fit_bifractal, hdc, level, synthetic_profile

    truth = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6)
    names = list(truth)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fits = [fit_bifractal(hdc(level(synthetic_profile(**truth, n=2 ** 14, dx=5e-6, seed=s, lines=8))))
                for s in range(30)]
        mc = np.array([np.std([float(f[k]) for f in fits], ddof=1) for k in names])
        for seed in (100, 101):
            b = bootstrap_profiles(synthetic_profile(**truth, n=2 ** 14, dx=5e-6, seed=seed, lines=8), draws=40,
                                   seed=seed)
            bs = np.array([float(np.sqrt(((b[k][1:] - b[k][0]) ** 2).mean())) for k in names])
            g = np.exp(np.mean(np.log(bs / mc)))
            assert 0.6 < g < 1.4, np.round(bs / mc, 2)
