"""The bootstrap over profile lines (THEORY.md §17.2b): brute-force pooling, refits, a known spread."""

import warnings

import numpy as np
import pytest

from fricxr.errors import SchemaError
from fricxr.uncertainty import bootstrap_profiles, bootstrap_psd, propagate
from fricxr.uncertainty.bootstrap import line_weights

SMALL = dict(D1=2.3, D2=2.6, xi_perp=20e-6, xi_par=200e-6, lambda2=10e-6, n=2 ** 12, dx=1e-6)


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
    from fricxr.datasets import virtual_lab

    mat = virtual_lab.materials().sel(filler=40.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = propagate(mat, b, [1e-4, 1e-2], 12.3e3, {"b": 7.0}, sources=["surface"], draws=3, temperature=20.0)
    assert res.attrs["uncertainty_surface_method"] == "bootstrap over profile lines"
    assert np.all(res["mu_std"] > 0) and "surface" not in res.attrs["uncertainty_sources_without_uncertainty"]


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
