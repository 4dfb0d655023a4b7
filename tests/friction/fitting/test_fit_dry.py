"""Dry-only fits (issue 11): b, tau0, v_c from dry friction alone by profiling b (THEORY.md §8)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
from fricxr.datasets import load
from fricxr.errors import FitWarning
from fricxr.friction import fitting as F

P0 = 12.3e3
V_WIDE = np.logspace(-6, 0, 25)  # 1 um/s to 1 m/s: both sides of the adhesion peak
TRUTH = (7.0, 15.4e3, 1.9e-3)    # b, tau0 [Pa], vc [m/s] (S4K granite, Table 4)
T3 = load("busse2010_materials")
R4, N4 = float(T3["modulus_ratio_tsweep"].sel(filler=40.0)), float(T3["n"].sel(filler=40.0))


@pytest.fixture(scope="module")
def s4k():
    """S4K on granite: the simulate() dry curve with the TRUTH parameters and the fitting basis."""
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.friction import simulate

    material = synthetic_compound(T3["modulus_ratio_tsweep"], T3["m"]).sel(filler=40.0)
    surface = load("busse2010_surfaces").sel(substrate="granite")
    b, t0, vc = TRUTH
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = simulate(material, surface, V_WIDE, P0, b=b, tau0=t0, vc=vc, modulus_ratio=R4, n=N4)
        basis = F.simulate_basis(material, surface, V_WIDE, P0)
    return material, surface, sim["mu"].values, basis


def dry(mu, v=V_WIDE):
    return constructors.friction_dataset(v, np.asarray(mu)[None], dims=("condition", "velocity"), coords={"condition": ["dry"]})


def test_dry_only_recovers_b_tau0_vc_from_simulate(s4k):
    """3 % noise, 5 seeds: b within 10 %, tau0 within 15 %, vc within x1.5; 95 % intervals cover the truth."""
    material, surface, mu, basis = s4k
    b, t0, vc = TRUTH
    rng = np.random.default_rng(7)
    hits, rel = np.zeros(4, int), []
    for seed in range(5):
        noisy = mu * (1 + 0.03 * rng.standard_normal(mu.size))
        if seed == 0:  # once through material and surface (simulate inside fit)
            measured_at = dry(noisy).assign_coords(temperature=((), 20.0, {"units": "degC"}))
            out = F.fit(measured_at, material, surface, P0, modulus_ratio=R4, n=N4)
        else:
            out = F.fit(dry(noisy), pressure=P0, basis=basis, modulus_ratio=R4, n=N4)
        assert int(out["fit_flag"].sel(condition="dry")) == 0, str(out["fit_message"].sel(condition="dry").values)
        assert out.attrs["b_method"] == "dry profile"
        rel.append((float(out["b"]) / b, float(out["tau0"]) / t0, float(out["vc"]) / vc))
        ci = F.confidence_intervals(out)
        hits += [float(ci["b_lower"]) <= b <= float(ci["b_upper"]),
                 float(ci["tau0_lower"]) <= t0 <= float(ci["tau0_upper"]),
                 float(ci["vc_lower"]) <= vc <= float(ci["vc_upper"]),
                 float(out["b_profile_lower"]) <= b <= float(out["b_profile_upper"])]
    rel = np.array(rel)
    assert np.all(np.abs(rel[:, 0] - 1) < 0.10), rel[:, 0]
    assert np.all(np.abs(rel[:, 1] - 1) < 0.15), rel[:, 1]
    assert np.all((rel[:, 2] > 1 / 1.5) & (rel[:, 2] < 1.5)), rel[:, 2]
    assert np.all(hits >= 4), hits
    # the profile of b is in the result, with its minimum at the fitted b
    prof = out["b_profile_chisqr"]
    assert prof.dims == ("b_grid",) and out["b_grid"].attrs["units"] == "1"
    b_min = float(out["b_grid"][int(np.argmin(prof.values))])
    assert b_min == pytest.approx(float(out["b"]), rel=0.15)
    assert float(prof.min()) >= float(out["chisqr"].sel(condition="dry")) * (1 - 1e-6)


@pytest.mark.slow
def test_dry_only_interval_coverage_100_repeats(s4k):
    _, _, mu, basis = s4k
    b, t0, vc = TRUTH
    rng = np.random.default_rng(100)
    hits = np.zeros(4)
    for _ in range(100):
        out = F.fit(dry(mu * (1 + 0.03 * rng.standard_normal(mu.size))), pressure=P0, basis=basis,
                    modulus_ratio=R4, n=N4)
        ci = F.confidence_intervals(out)
        hits += [float(ci["b_lower"]) <= b <= float(ci["b_upper"]),
                 float(ci["tau0_lower"]) <= t0 <= float(ci["tau0_upper"]),
                 float(ci["vc_lower"]) <= vc <= float(ci["vc_upper"]),
                 float(out["b_profile_lower"]) <= b <= float(out["b_profile_upper"])]
    assert np.all(hits / 100 >= 0.88), hits


def test_dry_only_joint_true_is_the_same_fit(s4k):
    _, _, mu, basis = s4k
    meas = dry(mu * (1 + 0.03 * np.random.default_rng(3).standard_normal(mu.size)))
    a = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R4, n=N4)
    j = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R4, n=N4, joint=True)
    assert j.attrs["joint"] == 1 and j.attrs["b_method"] == "dry profile"
    for k in ("b", "tau0", "vc", "b_stderr"):
        assert float(j[k]) == pytest.approx(float(a[k]), rel=1e-9)
    # b from the dry residuals: its interval uses their degrees of freedom
    assert np.isfinite(float(F.confidence_intervals(j)["b_lower"]))


def test_dry_only_far_above_vc_says_b_is_not_identified(s4k):
    """Data only at 0.3-30 m/s, far above vc = 1.9 mm/s: the adhesion term is saturated."""
    material, surface, _, _ = s4k
    from fricxr.friction import simulate

    v = np.logspace(-0.5, 1.5, 12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mu = simulate(material, surface, v, P0, b=7.0, tau0=15.4e3, vc=1.9e-3, modulus_ratio=R4, n=N4)["mu"].values
        basis = F.simulate_basis(material, surface, v, P0)
    flagged = 0
    for seed in range(3):
        noisy = mu * (1 + 0.03 * np.random.default_rng(seed).standard_normal(v.size))
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always")
            out = F.fit(dry(noisy, v), pressure=P0, basis=basis, modulus_ratio=R4, n=N4)
        flag = int(out["fit_flag"].sel(condition="dry"))
        if flag & (F.FLAG_B_NOT_IDENTIFIABLE | F.FLAG_AT_BOUND | F.FLAG_POORLY_DETERMINED):
            flagged += 1
            assert any(issubclass(r.category, FitWarning) for r in rec)
    assert flagged >= 2


def standin(v=V_WIDE):
    mu1 = 0.1 * (v / 1e-3) ** 0.15
    ac = 2e-3 * (v / 1e-3) ** -0.1
    return mu1, ac


def standin_basis(mu1, ac, v=V_WIDE):
    return xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": v})


def test_collinear_terms_give_a_flat_profile_flag_and_warning():
    """mu1 proportional to A_c/A0 and data far below vc: b mu1 and tau0 beta have one shape."""
    v = np.logspace(-6, -4, 12)
    ac = 2e-3 * (v / 1e-3) ** -0.1
    mu1 = 50.0 * ac
    mu = F.friction_model(v, mu1, ac, 7.0, 15e3, 10.0, 400.0, 0.3, P0)[0]
    mu = mu * (1 + 0.03 * np.random.default_rng(0).standard_normal(v.size))
    with pytest.warns(FitWarning, match="not identified"):
        out = F.fit(dry(mu, v), pressure=P0, basis=standin_basis(mu1, ac, v), modulus_ratio=400.0, n=0.3)
    assert int(out["fit_flag"].sel(condition="dry")) & F.FLAG_B_NOT_IDENTIFIABLE
    assert "b_not_identifiable" in F.fit_flag_names(int(out["fit_flag"].sel(condition="dry")))
    assert "b_not_identifiable" in out["fit_flag"].attrs["flag_meanings"].split()


def test_too_few_dry_points_are_flagged_not_faked():
    mu1, ac = standin()
    mu = F.friction_model(V_WIDE, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, P0)[0]
    sparse = np.where(np.arange(V_WIDE.size) % 8 == 0, mu, np.nan)  # 4 points
    with pytest.warns(FitWarning, match="usable point"):
        out = F.fit(dry(sparse), pressure=P0, basis=standin_basis(mu1, ac), modulus_ratio=400.0, n=0.3)
    assert int(out["fit_flag"].sel(condition="dry")) & F.FLAG_TOO_FEW_POINTS
    assert np.isnan(float(out["b"])) and np.isnan(float(out["tau0"]))


def test_b_below_one_warns_and_flags():
    mu1, ac = standin()
    mu = F.friction_model(V_WIDE, mu1, ac, 0.4, 15e3, 2e-3, 400.0, 0.3, P0)[0]
    with pytest.warns(FitWarning, match="b = 0.4 < 1"):
        out = F.fit(dry(mu), pressure=P0, basis=standin_basis(mu1, ac), modulus_ratio=400.0, n=0.3)
    assert float(out["b"]) == pytest.approx(0.4, rel=1e-9)
    assert int(out["fit_flag"].sel(condition="dry")) & F.FLAG_B_BELOW_ONE
    wet = constructors.friction_dataset(V_WIDE, (0.4 * mu1)[None], dims=("condition", "velocity"), coords={"condition": ["wet"]})
    with pytest.warns(FitWarning, match="< 1"):
        out = F.fit(wet, pressure=P0, basis=standin_basis(mu1, ac))
    assert int(out["fit_flag"].sel(condition="wet")) & F.FLAG_B_BELOW_ONE


def test_vc_bounds_default_reach_tyre_speeds_and_are_stated():
    mu1, ac = standin()
    vc = 5.0  # m/s: above the old 1 m/s upper bound
    v = np.logspace(-3, 1.5, 20)
    mu1, ac = standin(v)
    mu = F.friction_model(v, mu1, ac, 7.0, 15e3, vc, 400.0, 0.3, P0)[0]
    meas = constructors.friction_dataset(v, np.stack([7.0 * mu1, mu]), dims=("condition", "velocity"),
                           coords={"condition": ["wet", "dry"]})
    out = F.fit(meas, pressure=P0, basis=standin_basis(mu1, ac, v), modulus_ratio=400.0, n=0.3)
    assert float(out["vc"]) == pytest.approx(vc, rel=1e-9)
    lo, hi = out.attrs["vc_bounds"]
    assert hi == 100.0 and lo <= 1e-4 * v[0]
    with pytest.warns(FitWarning, match="bound"):
        F.fit(meas, pressure=P0, basis=standin_basis(mu1, ac, v), modulus_ratio=400.0, n=0.3, vc_bounds=(1e-9, 1.0))


def test_temperature_dim_simulates_the_basis_at_each_temperature(s4k):
    """fit(measured over temperature, material, surface): simulate() runs at the measured temperatures."""
    material, surface, _, _ = s4k
    from fricxr.friction import simulate

    temps = xr.DataArray([10.0, 30.0], dims="temperature", coords={"temperature": [10.0, 30.0]})
    v = np.logspace(-6, 0, 12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = simulate(material, surface, v, P0, b=7.0, tau0=15.4e3, vc=1.9e-3, modulus_ratio=R4, n=N4,
                       temperature=temps)
        meas = constructors.friction_dataset(v, sim["mu"].transpose("temperature", "velocity").values[None],
                               dims=("condition", "temperature", "velocity"),
                               coords={"condition": ["dry"], "temperature": [10.0, 30.0]})
        out = F.fit(meas, material, surface, P0, modulus_ratio=R4, n=N4, b=7.0)
    assert out["tau0"].dims == ("temperature",)
    np.testing.assert_allclose(out["tau0"], 15.4e3, rtol=1e-9)
    hys = out["mu_hys"].transpose("temperature", "velocity").values
    assert not np.allclose(hys[0], hys[1])  # a different hysteresis basis at each temperature


def test_dry_only_band_uses_the_full_covariance(s4k):
    _, _, mu, basis = s4k
    meas = dry(mu * (1 + 0.03 * np.random.default_rng(4).standard_normal(mu.size)))
    out = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R4, n=N4, band=0.95)
    corr = out["correlation"].values
    assert np.all(np.isfinite(corr)) and abs(corr[0, 1]) > 0.1  # b and tau0 are estimated together, correlated
    sim = out["mu_simulated"].sel(condition="dry")
    lo, hi = out["mu_lower"].sel(condition="dry"), out["mu_upper"].sel(condition="dry")
    assert np.all(lo < sim) and np.all(sim < hi)
    assert float(((hi - lo) / sim).max()) < 0.1  # a few percent wide with 3 % noise on 25 points
