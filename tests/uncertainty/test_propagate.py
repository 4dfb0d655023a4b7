"""propagate / variance_shares: closed forms, exact collapse, additivity, the DMA routes (inputs: test_propagate_inputs)."""

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from fricxr.uncertainty import QUANTILES, draw_parameters, propagate, variance_shares

from .conftest import PRESSURE

V = np.array([1e-4, 1e-3, 1e-2])


def _surface(truth, scale=1.0):
    """Granite descriptors with small standard errors (relative 1 %·scale, D's 0.005·scale)."""
    _, surf, _ = truth
    out = surf.copy()
    for k in ("xi_perp", "xi_par", "lambda2"):
        out[f"{k}_stderr"] = 0.01 * scale * surf[k]
    out["D1_stderr"] = out["D2_stderr"] = xr.DataArray(0.005 * scale)
    out["s_stderr"] = xr.DataArray(0.005 * scale)
    return out


def _material(truth, level):
    mat, _, _ = truth
    return mat.assign(modulus_level_stderr=xr.DataArray(level))


def _dry(gen, b_se=0.0, tau_se=0.0, lv_se=0.0, rho=0.0):
    ds = xr.Dataset({"b": gen.b, "tau0": gen.tau0, "log10_vc": np.log10(gen.vc), "b_stderr": b_se,
                     "tau0_stderr": tau_se, "log10_vc_stderr": lv_se,
                     "modulus_ratio": gen.modulus_ratio_tsweep, "n": gen.n})
    corr = np.eye(3)
    corr[1, 2] = corr[2, 1] = rho
    names = ["b", "tau0", "log10_vc"]
    ds["correlation"] = xr.DataArray(corr, dims=("parameter", "parameter_2"),
                                     coords={"parameter": names, "parameter_2": names})
    return ds


def test_linear_toy_quantiles_match_closed_form(truth):
    """Wet mu is linear in b (mu = b mu_1): with b ~ N(7, 0.2^2) its quantiles are mu_1 (7 + z_q 0.2)."""
    mat, surf, gen = truth
    res = propagate(mat, surf, V, PRESSURE, {"b": 7.0, "b_stderr": 0.2}, sources=["parameters"], draws=4000,
                    seed=5, temperature=20.0)
    mu1 = res["mu"] / 7.0
    z = stats.norm.ppf(QUANTILES)
    expected = mu1 * xr.DataArray(7.0 + 0.2 * z, dims="quantile", coords={"quantile": list(QUANTILES)})
    # standard error of a sample quantile: sigma sqrt(q (1 - q) / N) / phi(z_q) (times mu_1); 4 of them allowed
    q = np.asarray(QUANTILES)
    se = xr.DataArray(0.2 * np.sqrt(q * (1 - q) / 4000) / stats.norm.pdf(z), dims="quantile",
                      coords={"quantile": list(QUANTILES)}) * mu1
    error = abs(res["mu_quantile"] - expected)
    assert bool((error < 4 * se).all()), (error / se).values
    np.testing.assert_allclose(res["mu_std"], 0.2 * mu1, rtol=0.04)


def test_zero_uncertainty_collapses_exactly(truth):
    """No standard errors anywhere: every quantile IS the central value (bit for bit), std 0."""
    mat, surf, gen = truth
    res = propagate(mat.assign(modulus_level_stderr=xr.DataArray(0.0)), surf, V, PRESSURE, _dry(gen), draws=30,
                    seed=1, temperature=20.0)
    assert res.attrs["uncertainty_sources"] == ["dma", "surface", "parameters"]
    for q in QUANTILES:
        assert np.array_equal(res["mu_quantile"].sel(quantile=q).values, res["mu"].values)
    assert np.all(res["mu_std"].values == 0.0)


def _additivity(truth, velocity, sources="all"):
    mat, _, gen = truth
    return variance_shares(_material(truth, 0.002), _surface(truth, 0.2), velocity, PRESSURE,
                           _dry(gen, 0.01, 50.0, 0.005), sources=sources, draws=400, seed=3, temperature=20.0)


@pytest.mark.slow
def test_variances_add_up_for_small_independent_sources(truth):
    shares = _additivity(truth, V)
    assert list(shares["source"].values) == ["dma", "surface", "parameters"]
    # the sample cross-covariances of independent sources scatter by ~1/sqrt(N): N = 400 keeps them < 10 %
    np.testing.assert_allclose(shares["additivity"], 1.0, atol=0.10)
    np.testing.assert_allclose(shares["share"].sum("source"), 1.0, rtol=1e-12)
    assert np.all(shares["variance"] > 0)


def test_variances_add_up_cheaply(truth):
    """The default-run variant: two sources at one velocity (three engine calls instead of four; the
    draws cost little, each call's fixed cost is what counts).  Still 400 draws and the 10 % rule."""
    shares = _additivity(truth, V[1:2], sources=["surface", "parameters"])
    np.testing.assert_allclose(shares["additivity"], 1.0, atol=0.10)
    np.testing.assert_allclose(shares["share"].sum("source"), 1.0, rtol=1e-12)
    assert np.all(shares["share"] > 0.02)       # both sources move mu (none silently at its central value)


def test_each_source_alone_moves_only_what_it_draws(truth):
    """The DMA level draw scales E', E'' only: with just it the band is non-degenerate; a source with no
    stored uncertainty (the Table 1 descriptors) gives zero width."""
    mat, surf, gen = truth
    alone = propagate(_material(truth, 0.05), surf, V, PRESSURE, {"b": 7.0}, sources="dma", draws=40, seed=2,
                      temperature=20.0)
    assert np.all(alone["mu_std"] > 0)
    none = propagate(mat, surf, V, PRESSURE, {"b": 7.0}, sources="surface", draws=10, seed=2, temperature=20.0)
    assert np.all(none["mu_std"].values == 0.0)


def test_parameter_draws_are_truncated_and_correlated():
    """b with a stderr as large as itself stays positive; tau0-log10 vc keep their correlation."""
    ds = xr.Dataset({"b": 1.0, "b_stderr": 1.0, "tau0": 1e4, "tau0_stderr": 1e3, "log10_vc": -3.0,
                     "log10_vc_stderr": 0.1})
    names = ["b", "tau0", "log10_vc"]
    corr = np.array([[1.0, np.nan, np.nan], [np.nan, 1.0, 0.8], [np.nan, 0.8, 1.0]])   # b from a separate wet fit
    ds["correlation"] = xr.DataArray(corr, dims=("parameter", "parameter_2"),
                                     coords={"parameter": names, "parameter_2": names})
    out = draw_parameters(ds, 5000, np.random.default_rng(0))
    assert float(out["b"].min()) > 0
    r = np.corrcoef(out["tau0"].values[1:], np.log10(out["vc"].values[1:]))[0, 1]
    assert abs(r - 0.8) < 0.03
    assert float(out["b"][0]) == 1.0 and float(out["tau0"][0]) == 1e4


def test_dma_level_as_equivalent_pressure_matches_material_draws(truth):
    """The DMA level enters as sigma0 exp(-eps), tau0 exp(-eps) (one modulus table): the same mu as drawing
    the Prony strengths themselves (a table per draw), with the same stream of the seed."""
    from fricxr.friction import simulate
    from fricxr.uncertainty import draw_material, level_route

    mat, surf, gen = truth
    material = _material(truth, 0.05)
    kw = dict(vc=gen.vc, modulus_ratio=gen.modulus_ratio_tsweep, n=gen.n, temperature=20.0)
    assert level_route(PRESSURE, kw) == "pressure"
    assert level_route(PRESSURE, {"closure": lambda p, m, s: 1e-5}) == "material"
    res = propagate(material, surf, V, PRESSURE, {"b": 7.0}, sources="dma", draws=6, seed=8, tau0=gen.tau0, **kw)
    assert res.attrs["uncertainty_dma_route"] == "pressure"
    rng = np.random.default_rng(np.random.SeedSequence(8).spawn(3)[0])    # the dma stream (SOURCES order)
    direct = simulate(draw_material(material, 6, rng), surf, V, PRESSURE, b=7.0, tau0=gen.tau0, **kw)["mu"]
    np.testing.assert_allclose(res["mu_quantile"], direct.isel(draw=slice(1, None)).quantile(
        list(QUANTILES), dim="draw").transpose("quantile", ...), rtol=1e-12)


def test_drawn_frequency_shift_is_the_engines_own_shift(truth):
    """A Prony series moved by delta = -0.5 decades along log tau (10 grid steps) is the material at the
    temperature where the WLF log a_T is -0.5: the same mu as the engine's own a_T."""
    from fricxr.friction import simulate
    from fricxr.uncertainty import wlf_shift_stderr
    from fricxr.uncertainty.sources import _shifted

    mat, surf, _ = truth
    moved = mat.copy()
    moved["relaxation_strength"] = mat["relaxation_strength"].copy(
        data=_shifted(mat["relaxation_strength"].values, -0.5, tau=mat["relaxation_time"].values))
    c1, c2 = 3.85, 91.2                                   # the engine's default WLF constants (the chapter's)
    warm = 20.0 + 0.5 * c2 / (c1 - 0.5)                   # -C1 dT / (C2 + dT) = -0.5
    a = simulate(moved, surf, V, PRESSURE, b=7.0, temperature=20.0)["mu"]
    b = simulate(mat, surf, V, PRESSURE, b=7.0, temperature=warm)["mu"]
    np.testing.assert_allclose(a, b, rtol=1e-9)
    wlf = xr.Dataset({"C1": c1, "C2": c2, "C1_stderr": 0.05, "C2_stderr": 2.0}, attrs={"reference_temperature": 20.0})
    sd = float(wlf_shift_stderr(wlf, 0.0))
    res = propagate(mat.assign(log_aT_stderr=xr.DataArray(sd), modulus_level_stderr=xr.DataArray(0.0)), surf, V,
                    PRESSURE, {"b": 7.0}, sources="dma", draws=40, seed=2, temperature=20.0)
    assert res.attrs["uncertainty_dma_route"] == "material" and np.all(res["mu_std"] > 0)
