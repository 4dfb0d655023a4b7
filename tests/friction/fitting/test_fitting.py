"""Tests of the b / tau0 / v_c identification (THEORY.md §8, issue 6).

Kernels are tested on analytic stand-ins for mu1(v) = mu_Hys(v; b=1) and
A_c/A0(v); the labelled API is tested in closed loop on the synthetic S0K-S8K
series with the Table 4 parameters (THEORY.md §0.1) when the model is present.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import fricxr
from fricxr.errors import FitError
from fricxr.friction import fitting as F
from fricxr.friction.fitting.flags import FIT_FLAGS

P0 = 12.3e3  # Pa, nominal pressure of the reference study
V = np.logspace(-5, np.log10(3e-2), 20)  # 0.01-30 mm/s


def standins(v=V, scale_hys=0.1, scale_ac=2e-3):
    """Analytic stand-ins: mu1 rises with v, A_c/A0 falls with v (THEORY.md §14 trends)."""
    mu1 = scale_hys * (v / 1e-3) ** 0.1
    ac = scale_ac * (v / 1e-3) ** -0.15
    return mu1, ac


# Table 4 / Table 3 (granite S4K, S8K, asphalt S4K): b, tau0 [Pa], vc [m/s], E_inf/E0 (T-sweep), n
CASES = [
    (7.0, 15.4e3, 1.90e-3, 475.2, 0.283),
    (7.5, 48.8e3, 0.33e-3, 291.7, 0.390),
    (4.5, 150e3, 9.00e-3, 475.2, 0.283),
    (7.0, 5.91e3, 0.02e-3, 491.2, 0.209),
]


def truth(case, v=V):
    b, tau0, vc, R, n = case
    mu1, ac = standins(v)
    dry, _, _ = F.friction_model(v, mu1, ac, b, tau0, vc, R, n, P0)
    return mu1, ac, b * mu1, dry


# ------------------------------------------------------------------ model pieces

def test_adhesion_basis_limits_eq16():
    mu1, ac = standins()
    R, n = 475.2, 0.283
    slow = F.adhesion_basis(np.array([1e-30]), np.array([1.0]), 1e-3, R, n, P0)
    fast = F.adhesion_basis(np.array([1e30]), np.array([1.0]), 1e-3, R, n, P0)
    at_vc = F.adhesion_basis(np.array([1e-3]), np.array([1.0]), 1e-3, R, n, P0)
    assert slow[0] * P0 == pytest.approx(1.0, rel=1e-3)
    assert fast[0] * P0 == pytest.approx(1.0 + R, rel=1e-3)
    assert at_vc[0] * P0 == pytest.approx(1.0 + R * 2.0 ** -n, rel=1e-12)


def test_jacobian_matches_finite_differences():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac = standins()
    lv = np.log10(vc)
    from fricxr.friction.fitting.model import jacobian_dry

    jac = jacobian_dry(V, mu1, ac, b, tau0, lv, R, n, P0)
    base = np.array([b, tau0, lv])
    for k in range(3):
        h = 1e-6 * max(abs(base[k]), 1.0)
        up, dn = base.copy(), base.copy()
        up[k] += h
        dn[k] -= h
        f = lambda p: F.friction_model(V, mu1, ac, p[0], p[1], 10 ** p[2], R, n, P0)[0]  # noqa: E731
        np.testing.assert_allclose(jac[:, k], (f(up) - f(dn)) / (2 * h), rtol=1e-6)


# ------------------------------------------------------------------ wet: b

@pytest.mark.parametrize("residual", ["log", "linear"])
def test_fit_b_exact_noiseless(residual):
    mu1, _ = standins()
    fit = F.fit_b(V, 27.0 * mu1, mu1, residual=residual)
    assert fit.flag == 0 and fit.message == ""
    assert fit.values["b"] == pytest.approx(27.0, rel=1e-10)
    assert fit.velocity_min == pytest.approx(V[0]) and fit.velocity_max == pytest.approx(V[-1])


@pytest.mark.parametrize("residual", ["log", "linear"])
def test_fit_b_closed_form_equals_lmfit(residual):
    rng = np.random.default_rng(3)
    mu1, _ = standins()
    mu = 7.0 * mu1 * (1 + 0.03 * rng.standard_normal(V.size))
    b, se = F.fit_b_closed_form(mu, mu1, residual=residual)
    fit = F.fit_b(V, mu, mu1, residual=residual)
    assert fit.values["b"] == pytest.approx(b, rel=1e-9)
    # lmfit's stderr (Jacobian, scaled by redchi) equals the residual-variance formula
    assert fit.stderr["b"] == pytest.approx(se, rel=1e-3)
    assert fit.ndata == V.size and fit.nvarys == 1


def test_fit_b_weights_and_range():
    mu1, _ = standins()
    mu = 10.0 * mu1
    mu[-3:] *= 1.5  # the model is "too steep" at high speed: exclude by range or weight
    ranged = F.fit_b(V, mu, mu1, velocity_range=(None, 5e-3))
    assert ranged.values["b"] == pytest.approx(10.0, rel=1e-9)
    assert ranged.velocity_max <= 5e-3 and ranged.ndata == int(np.sum(V <= 5e-3))
    w = np.where(V > 5e-3, 0.0, 1.0)  # zero weight drops the point
    weighted = F.fit_b(V, mu, mu1, weights=w)
    assert weighted.values["b"] == pytest.approx(10.0, rel=1e-9)


def test_fit_b_too_few_points_is_flagged_not_faked():
    mu1, _ = standins()
    mu = 5.0 * mu1
    mu[2:] = np.nan
    fit = F.fit_b(V, mu, mu1)
    assert np.isnan(fit.values["b"]) and np.isnan(fit.stderr["b"])
    assert fit.flag & F.FLAG_TOO_FEW_POINTS
    assert "2 usable point" in fit.message and "velocity range" in fit.message


def test_fit_b_bad_residual_name():
    mu1, _ = standins()
    with pytest.raises(FitError, match="residual"):
        F.fit_b(V, mu1, mu1, residual="squared")


# ------------------------------------------------------------------ dry: tau0, vc

def test_profile_tau0_is_the_least_squares_tau0():
    from scipy.optimize import minimize_scalar

    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(1)
    y = dry * (1 + 0.03 * rng.standard_normal(V.size)) - wet
    grid = np.array([-5.0, -3.0, -2.0])
    t, ssr = F.profile_tau0(grid, V, y, ac, R, n, P0)
    for lv, tk, sk in zip(grid, t, ssr):
        beta = F.adhesion_basis(V, ac, 10 ** lv, R, n, P0)
        res = minimize_scalar(lambda s: np.sum((y - s * beta) ** 2), bounds=(0, 1e6), method="bounded",
                              options={"xatol": 1e-6})
        assert tk == pytest.approx(res.x, rel=1e-9)
        assert sk == pytest.approx(res.fun, rel=1e-8)


@pytest.mark.parametrize("case", CASES[:3])
@pytest.mark.parametrize("residual", ["log", "linear"])
def test_fit_adhesion_exact_noiseless(case, residual):
    b, tau0, vc, R, n = case
    mu1, ac, wet, dry = truth(case)
    fit = F.fit_adhesion(V, dry, F.DryBasis(mu1, ac, P0, R, n), b=b, options=F.CaseOptions(residual=residual))
    assert fit.flag == 0, fit.message
    assert fit.values["tau0"] == pytest.approx(tau0, rel=1e-9)
    assert fit.values["vc"] == pytest.approx(vc, rel=1e-9)


def test_fit_adhesion_no_signal():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(2)
    fit = F.fit_adhesion(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), F.DryBasis(mu1, ac, P0, R, n), b=b)
    assert fit.flag & F.FLAG_NO_ADHESION_SIGNAL
    assert np.isnan(fit.values["tau0"]) and np.isnan(fit.values["vc"]) and np.isnan(fit.stderr["tau0"])
    assert "adhesion signal" in fit.message


def test_fit_adhesion_vc_at_bound():
    # true vc far below the search interval: tau_s is saturated over the whole range
    b, tau0, _, R, n = CASES[0]
    mu1, ac = standins()
    dry, _, _ = F.friction_model(V, mu1, ac, b, tau0, 1e-12, R, n, P0)
    fit = F.fit_adhesion(V, dry, F.DryBasis(mu1, ac, P0, R, n), b=b, options=F.CaseOptions(vc_bounds=(1e-9, 1.0)))
    assert fit.flag & F.FLAG_AT_BOUND
    assert np.isnan(fit.values["vc"]) and np.isnan(fit.values["tau0"])
    assert "bound" in fit.message and "estimates before blanking" in fit.message


def test_fit_adhesion_too_few_points():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    fit = F.fit_adhesion(V, dry, F.DryBasis(mu1, ac, P0, R, n), b=b,
                         options=F.CaseOptions(velocity_range=(1e-3, 2e-3)))
    assert fit.flag & F.FLAG_TOO_FEW_POINTS and np.isnan(fit.values["tau0"])


def test_fit_adhesion_invalid_b():
    mu1, ac, wet, dry = truth(CASES[0])
    fit = F.fit_adhesion(V, dry, F.DryBasis(mu1, ac, P0, 475.2, 0.283), b=np.nan)
    assert fit.flag & F.FLAG_NO_DATA and np.isnan(fit.values["tau0"]) and "wet" in fit.message


def test_b_uncertainty_propagates_into_dry_errors():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(4)
    y = dry * (1 + 0.03 * rng.standard_normal(V.size))
    plain = F.fit_adhesion(V, y, F.DryBasis(mu1, ac, P0, R, n), b=b)
    prop = F.fit_adhesion(V, y, F.DryBasis(mu1, ac, P0, R, n), b=b, b_stderr=0.05 * b)
    assert prop.values["tau0"] == plain.values["tau0"]
    assert prop.stderr["tau0"] > plain.stderr["tau0"]
    assert prop.stderr["log10_vc"] >= plain.stderr["log10_vc"]


def test_fit_joint_exact_noiseless():
    b, tau0, vc, R, n = CASES[1]
    mu1, ac, wet, dry = truth(CASES[1])
    fit = F.fit_joint(V, wet, dry, F.DryBasis(mu1, ac, P0, R, n))
    assert fit.flag & ~F.FLAG_NO_STDERR == 0, fit.message
    assert fit.values["b"] == pytest.approx(b, rel=1e-9)
    assert fit.values["tau0"] == pytest.approx(tau0, rel=1e-9)
    assert fit.values["vc"] == pytest.approx(vc, rel=1e-9)
    assert fit.covariance.shape == (3, 3)


def test_fit_joint_noisy_has_full_covariance():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(5)
    fit = F.fit_joint(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), dry * (1 + 0.03 * rng.standard_normal(V.size)),
                      F.DryBasis(mu1, ac, P0, R, n))
    assert fit.flag == 0, fit.message
    assert np.all(np.isfinite(fit.covariance))
    assert fit.values["b"] == pytest.approx(b, rel=0.03)
    assert -1 < fit.correlation("tau0", "log10_vc") < 1
    assert fit.ndata == 2 * V.size


# ------------------------------------------------------------------ statistics

@pytest.mark.parametrize("case", CASES)
def test_recovery_and_coverage_standins(case):
    """3 % noise, 50 repeats: errors within the issue's limits, 95 % intervals cover the truth >= 90 %."""
    b, tau0, vc, R, n = case
    mu1, ac, wet, dry = truth(case)
    rng = np.random.default_rng(11)
    hits = np.zeros(3, int)
    est = []
    for _ in range(50):
        fw = F.fit_b(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), mu1)
        fd = F.fit_adhesion(V, dry * (1 + 0.03 * rng.standard_normal(V.size)), F.DryBasis(mu1, ac, P0, R, n),
                            b=fw.values["b"], b_stderr=fw.stderr["b"])
        qw, qd = F.quantile(0.95, fw.dof), F.quantile(0.95, fd.dof)
        hits += [abs(fw.values["b"] - b) <= qw * fw.stderr["b"],
                 abs(fd.values["tau0"] - tau0) <= qd * fd.stderr["tau0"],
                 abs(fd.values["log10_vc"] - np.log10(vc)) <= qd * fd.stderr["log10_vc"]]
        est.append((fw.values["b"], fd.values["tau0"], fd.values["vc"]))
    est = np.array(est)
    med = np.median(est, axis=0)
    assert np.all(np.abs(est[:, 0] / b - 1) < 0.03)
    assert abs(med[1] / tau0 - 1) < 0.10
    assert 1 / 1.5 < med[2] / vc < 1.5
    assert np.all(hits >= 45), hits


def test_band_delta_method_matches_sampling():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(6)
    fit = F.fit_joint(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), dry * (1 + 0.03 * rng.standard_normal(V.size)),
                      F.DryBasis(mu1, ac, P0, R, n))
    p = [fit.values[k] for k in ("b", "tau0", "log10_vc")]
    lo, hi = F.friction_band(V, F.DryBasis(mu1, ac, P0, R, n), p, fit.covariance, level=0.95)
    draws = rng.multivariate_normal(p, fit.covariance, size=4000)
    sims = np.array([F.friction_model(V, mu1, ac, d[0], d[1], 10 ** d[2], R, n, P0)[0] for d in draws])
    sd_mc = sims.std(axis=0)
    sd_delta = (hi - lo) / (2 * 1.959964)
    np.testing.assert_allclose(sd_delta, sd_mc, rtol=0.15)
    mu_fit = F.friction_model(V, mu1, ac, p[0], p[1], 10 ** p[2], R, n, P0)[0]
    assert np.all(lo < mu_fit) and np.all(mu_fit < hi)
    # wet band: b only
    lo_w, hi_w = F.friction_band(V, F.DryBasis(mu1, ac, P0, R, n), (p[0], 0.0, np.nan), fit.covariance)
    np.testing.assert_allclose((hi_w - lo_w) / 2, 1.959964 * np.sqrt(fit.covariance[0, 0]) * mu1, rtol=1e-6)


# ------------------------------------------------------------------ labelled API (stand-in basis)

import xarray as xr  # noqa: E402

from fricxr import constructors, schema  # noqa: E402
from fricxr.errors import FitWarning, SchemaError  # noqa: E402

from fricxr.datasets import load  # noqa: E402

#: the chapter's Tables 1, 3, 4 from their one bundled source (checked value by value in tests/test_datasets.py)
CHAPTER_T1 = load("busse2010_surfaces")
CHAPTER_T3 = load("busse2010_materials")
CHAPTER_T4 = load("busse2010_friction_parameters")

FILLER = np.array([40.0, 80.0])
SUBSTRATES = ["granite", "asphalt"]
#: (filler, substrate) -> b, tau0 [Pa], vc [m/s] (Table 4, SI)
TABLE4 = {(f, s): tuple(float(CHAPTER_T4[k].sel(filler=f, substrate=s)) for k in ("b", "tau0", "vc"))
          for f in FILLER for s in SUBSTRATES}
R_DA = CHAPTER_T3["modulus_ratio_tsweep"].sel(filler=FILLER).drop_vars("sample").drop_attrs()
N_DA = CHAPTER_T3["n"].sel(filler=FILLER).drop_vars("sample").drop_attrs()


def standin_basis(v=V):
    vel = xr.DataArray(v, dims="velocity", coords={"velocity": v})
    c = {"filler": FILLER, "substrate": SUBSTRATES}
    sh = xr.DataArray([[0.10, 0.08], [0.12, 0.10]], dims=("filler", "substrate"), coords=c)
    sa = xr.DataArray([[2e-3, 3e-4], [1e-3, 1e-4]], dims=("filler", "substrate"), coords=c)
    return xr.Dataset({"mu_hys": sh * (vel / 1e-3) ** 0.1, "contact_area_ratio": sa * (vel / 1e-3) ** -0.15})


def measured_from(basis, noise=0.03, seed=0, table=TABLE4):
    rng = np.random.default_rng(seed)
    v = basis["velocity"].values
    mu = np.zeros((2, FILLER.size, len(SUBSTRATES), v.size))
    for i, f in enumerate(FILLER):
        for j, s in enumerate(SUBSTRATES):
            b, t0, vc = table[(f, s)]
            m1 = basis["mu_hys"].sel(filler=f, substrate=s).values
            ac = basis["contact_area_ratio"].sel(filler=f, substrate=s).values
            mu[0, i, j] = b * m1
            mu[1, i, j] = F.friction_model(v, m1, ac, b, t0, vc, float(R_DA[i]), float(N_DA[i]), P0)[0]
    mu *= 1 + noise * rng.standard_normal(mu.shape)
    ds = constructors.friction_dataset(v, mu, dims=("condition", "filler", "substrate", "velocity"),
                         coords={"condition": ["wet", "dry"], "filler": FILLER, "substrate": SUBSTRATES})
    return ds.assign_coords(sample=("filler", ["S4K", "S8K"]))


@pytest.fixture(scope="module")
def labelled():
    basis = standin_basis()
    meas = measured_from(basis)
    out = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, band=0.95)
    return basis, meas, out


def test_fit_labelled_layout_and_values(labelled):
    basis, meas, out = labelled
    for name in ("b", "tau0", "vc", "b_stderr", "tau0_stderr", "vc_stderr", "tau0_vc_correlation"):
        assert out[name].dims == ("filler", "substrate"), name
    assert out["correlation"].dims == ("filler", "substrate", "parameter", "parameter_2")
    for name in ("mu", "mu_simulated", "mu_adh", "residual", "fit_mask", "mu_lower", "mu_upper"):
        assert set(out[name].dims) == {"condition", "filler", "substrate", "velocity"}, name
    assert out["tau0"].attrs["units"] == "Pa" and out["vc"].attrs["units"] == "m/s"
    assert out["mu_simulated"].attrs["units"] == "1" and out["velocity"].attrs["units"] == "m/s"
    assert list(out["sample"].values) == ["S4K", "S8K"]
    assert np.all(out["fit_flag"].values == 0)
    for (f, s), (b, t0, vc) in TABLE4.items():
        case = out.sel(filler=f, substrate=s)
        assert float(case["b"]) == pytest.approx(b, rel=0.03)
        assert float(case["tau0"]) == pytest.approx(t0, rel=0.10)
        assert 1 / 1.5 < float(case["vc"]) / vc < 1.5
    # measurement and simulation side by side: compare by coordinate
    pt = out.sel(condition="dry", filler=80.0, substrate="granite").sel(velocity=1e-3, method="nearest")
    assert float(pt["residual"]) == pytest.approx(float(pt["mu"] - pt["mu_simulated"]), abs=1e-15)
    wet = out.sel(condition="wet")
    xr.testing.assert_allclose(wet["mu_simulated"], wet["mu_hys"].transpose(*wet["mu_simulated"].dims))
    assert np.all(wet["mu_adh"].values == 0)
    assert np.all(out["mu_lower"] < out["mu_simulated"]) and np.all(out["mu_simulated"] < out["mu_upper"])
    # the simulated dry friction at the fitted parameters
    case = out.sel(filler=40.0, substrate="asphalt")
    mu_dry = F.friction_model(V, basis["mu_hys"].sel(filler=40.0, substrate="asphalt").values,
                              basis["contact_area_ratio"].sel(filler=40.0, substrate="asphalt").values,
                              float(case["b"]), float(case["tau0"]), float(case["vc"]), 475.2, 0.283, P0)[0]
    np.testing.assert_allclose(case["mu_simulated"].sel(condition="dry").values, mu_dry, rtol=1e-12)
    assert float(out["velocity_min"].min()) == pytest.approx(V[0])
    assert int(out["ndata"].sel(condition="dry", filler=40.0, substrate="granite")) == V.size


def test_fit_netcdf_round_trip(labelled, tmp_path):
    _, _, out = labelled
    path = tmp_path / "fit.nc"
    out.to_netcdf(path)
    back = xr.open_dataset(path).load()
    for name in ("b", "tau0", "vc", "tau0_stderr", "correlation", "mu_simulated", "residual", "fit_flag"):
        xr.testing.assert_allclose(back[name], out[name])
    assert str(back["fit_message"].sel(condition="dry", filler=40.0, substrate="granite").values) == ""
    params = F.fit_parameters(back, "dry", filler=40.0, substrate="granite")
    case = out.sel(filler=40.0, substrate="granite")
    assert params["tau0"].value == pytest.approx(float(case["tau0"]), rel=1e-12)
    assert params["tau0"].stderr == pytest.approx(float(case["tau0_stderr"]), rel=1e-12)
    assert params["vc"].value == pytest.approx(float(case["vc"]), rel=1e-12)
    assert params["tau0"].correl["log10_vc"] == pytest.approx(float(case["tau0_vc_correlation"]), rel=1e-9)
    assert F.fit_parameters(back, "wet", filler=80.0, substrate="asphalt")["b"].value == pytest.approx(
        float(out["b"].sel(filler=80.0, substrate="asphalt")), rel=1e-12)
    from fricxr import fitresult

    res = F.fit_result(back, "dry", filler=40.0, substrate="granite")
    assert fitresult.summary(res)["tau0"][0] == pytest.approx(float(case["tau0"]))
    assert res.attrs["ndata"] == V.size
    ci = F.confidence_intervals(back)
    assert np.all(ci["vc_lower"] < back["vc"]) and np.all(back["vc"] < ci["vc_upper"])


def test_fit_linear_residuals_and_ranges():
    basis = standin_basis()
    meas = measured_from(basis, noise=0.0)
    out = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, residual="linear",
                velocity_range={"wet": (None, 3e-3), "dry": (3e-5, None)})
    assert float(out["velocity_max"].sel(condition="wet").max()) <= 3e-3
    assert float(out["velocity_min"].sel(condition="dry").min()) >= 3e-5
    assert int(out["fit_mask"].sel(condition="wet").isel(filler=0, substrate=0).sum()) == int(np.sum(V <= 3e-3))
    for (f, s), (b, t0, vc) in TABLE4.items():
        case = out.sel(filler=f, substrate=s)
        assert float(case["b"]) == pytest.approx(b, rel=1e-8)
        assert float(case["tau0"]) == pytest.approx(t0, rel=1e-9)
        assert float(case["vc"]) == pytest.approx(vc, rel=1e-9)


def test_fit_joint_option():
    basis = standin_basis()
    meas = measured_from(basis, seed=2)
    seq = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    joint = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, joint=True)
    assert joint.attrs["joint"] == 1
    ranged = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, joint=True,
                   velocity_range={"wet": (None, 3e-3), "dry": (1e-4, None)})
    assert float(ranged["velocity_max"].sel(condition="wet").max()) <= 3e-3
    assert float(ranged["velocity_min"].sel(condition="dry").min()) >= 1e-4
    assert int(ranged["ndata"].sel(condition="dry").isel(filler=0, substrate=0)) == int(np.sum(V >= 1e-4))
    assert np.all(np.isfinite(joint["correlation"].sel(parameter="b", parameter_2="tau0")))
    np.testing.assert_allclose(joint["b"], seq["b"], rtol=0.03)
    np.testing.assert_allclose(joint["tau0"], seq["tau0"], rtol=0.10)


def test_fit_flags_undeterminable_case():
    basis = standin_basis()
    meas = measured_from(basis, seed=3)
    # no adhesion on one pair: dry equals wet
    dry = meas["mu"].sel(condition="dry").copy()
    dry.loc[{"filler": 80.0, "substrate": "asphalt"}] = meas["mu"].sel(condition="wet", filler=80.0, substrate="asphalt").values
    mu = meas["mu"].copy()
    mu.loc[{"condition": "dry"}] = dry
    # too few points on another pair
    mu.loc[{"condition": "wet", "filler": 40.0, "substrate": "asphalt"}] = np.where(np.arange(V.size) < 2, 1.0, np.nan) * 0.3
    bad = meas.assign(mu=mu)
    with pytest.warns(FitWarning) as rec:
        out = F.fit(bad, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    text = " ".join(str(r.message) for r in rec)
    assert "filler=80.0, substrate=asphalt" in text and "adhesion signal" in text
    assert "too_few" not in text and "usable point" in text
    case = out.sel(filler=80.0, substrate="asphalt")
    assert np.isnan(float(case["tau0"])) and np.isnan(float(case["vc"]))
    assert int(case["fit_flag"].sel(condition="dry")) & F.FLAG_NO_ADHESION_SIGNAL
    assert np.all(np.isnan(case["mu_simulated"].sel(condition="dry")))
    assert "adhesion signal" in str(case["fit_message"].sel(condition="dry").values)
    few = out.sel(filler=40.0, substrate="asphalt")
    assert np.isnan(float(few["b"])) and int(few["fit_flag"].sel(condition="wet")) & F.FLAG_TOO_FEW_POINTS
    assert np.isnan(float(few["tau0"]))  # no b, no dry fit
    good = out.sel(filler=40.0, substrate="granite")
    assert int(good["fit_flag"].sel(condition="dry")) == 0 and np.isfinite(float(good["tau0"]))
    with pytest.raises(FitError, match="adhesion signal|usable point"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            F.fit(bad, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, errors="raise")


def test_fit_dry_only_profiles_b_or_takes_it():
    """Issue 11: dry-only data are fitted by profiling b (was a FitError); a given b still fixes it."""
    basis = standin_basis()
    meas = measured_from(basis, noise=0.0).sel(condition=["dry"])
    free = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    assert free.attrs["b_method"] == "dry profile" and "b_profile_chisqr" in free
    assert float(free["b"].sel(filler=80.0, substrate="granite")) == pytest.approx(7.5, rel=1e-9)
    b = xr.DataArray([[7.0, 4.5], [7.5, 7.0]], dims=("filler", "substrate"),
                     coords={"filler": FILLER, "substrate": SUBSTRATES})
    out = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, b=b)
    assert float(out["tau0"].sel(filler=80.0, substrate="granite")) == pytest.approx(48.8e3, rel=1e-9)
    assert list(out["condition"].values) == ["dry"]


def test_fit_input_errors():
    basis = standin_basis()
    meas = measured_from(basis)
    with pytest.raises(SchemaError, match="condition"):
        F.fit(meas.assign_coords(condition=["wet", "icy"]), pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    with pytest.raises(SchemaError, match="condition"):
        F.fit(meas.isel(condition=0, drop=True), pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    with pytest.raises(FitError, match="pressure"):
        F.fit(meas, pressure=-1.0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    with pytest.raises(FitError, match="n \\(Eq. 16\\)|modulus_ratio"):
        F.fit(meas.drop_vars(["filler", "sample"]).isel(filler=0), pressure=P0,
              basis=basis.isel(filler=0, drop=True), modulus_ratio=475.2)
    with pytest.raises(FitError, match="simulation has no filler"):
        F.fit(meas.assign_coords(filler=("filler", [40.0, 60.0], {"units": "phr"})), pressure=P0, basis=basis, modulus_ratio=R_DA.values[0], n=0.3)
    # input not modified in place
    before = meas["mu"].copy()
    F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    xr.testing.assert_identical(before, meas["mu"])


def test_fit_dask_chunked_input_equal():
    pytest.importorskip("dask")
    basis = standin_basis()
    meas = measured_from(basis, seed=4)
    ref = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    lazy = F.fit(meas.chunk({"filler": 1}), pressure=P0, basis=basis.chunk({"velocity": 5}), modulus_ratio=R_DA, n=N_DA)
    for name in ("b", "tau0", "vc", "tau0_stderr", "mu_simulated"):
        xr.testing.assert_allclose(lazy[name].compute(), ref[name])


# ------------------------------------------------------------------ closed loop on the synthetic S0K-S8K series

# the chapter's tables, from their one bundled source (checked value by value in tests/test_datasets.py)
SAMPLES = [str(s) for s in CHAPTER_T3["sample"].values]
FILL5 = CHAPTER_T3["filler"].values
V_STUDY = np.logspace(-5, np.log10(3e-2), 20)  # 0.01-30 mm/s


def table4_si():
    """{(sample, substrate): (b, tau0 [Pa], vc [m/s])} where Table 4 has a value (none for S0K on asphalt, A21)."""
    out = {}
    for f, smp in zip(FILL5, SAMPLES):
        for sub in CHAPTER_T4["substrate"].values:
            row = CHAPTER_T4.sel(filler=f, substrate=sub)
            if np.isfinite(row.b):
                out[(smp, str(sub))] = (float(row.b), float(row.tau0), float(row.vc))
    return out


def table1_surfaces():
    return CHAPTER_T1


def table3_da(name):
    return CHAPTER_T3[{"modulus_ratio": "modulus_ratio_tsweep"}.get(name, name)]


@pytest.fixture(scope="module")
def series():
    """Synthetic compound series, Table 1 surfaces, and mu_hys(b=1), A_c/A0 from one simulate call."""
    from fricxr.friction.dik import model
    if not hasattr(model, "simulate"):
        pytest.skip("fricxr.friction.simulate is not available yet")
    from fricxr.dma.synthetic import synthetic_compound

    material = synthetic_compound(table3_da("modulus_ratio"), table3_da("m"))
    surface = table1_surfaces()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        basis = F.simulate_basis(material, surface, V_STUDY, P0)
    return material, surface, basis


def synthetic_measurement(basis, rng, noise=0.03):
    """Wet and dry mu of the Table 4 truth with multiplicative noise; NaN for S0K on asphalt."""
    truth = table4_si()
    subs = [str(s) for s in basis["substrate"].values]
    mu = np.full((2, 5, len(subs), V_STUDY.size), np.nan)
    for i, smp in enumerate(SAMPLES):
        for j, sub in enumerate(subs):
            if (smp, sub) not in truth:
                continue
            b, t0, vc = truth[(smp, sub)]
            m1 = basis["mu_hys"].isel(filler=i).sel(substrate=sub).values
            ac = basis["contact_area_ratio"].isel(filler=i).sel(substrate=sub).values
            mu[0, i, j] = b * m1
            mu[1, i, j] = F.friction_model(V_STUDY, m1, ac, b, t0, vc, float(CHAPTER_T3.modulus_ratio_tsweep[i]), float(CHAPTER_T3.n[i]), P0)[0]
    mu *= 1 + noise * rng.standard_normal(mu.shape)
    ds = constructors.friction_dataset(V_STUDY, mu, dims=("condition", "filler", "substrate", "velocity"),
                         coords={"condition": ["wet", "dry"], "filler": FILL5, "substrate": subs})
    return ds.assign_coords(sample=("filler", SAMPLES))


def test_closed_loop_labelled_fit_with_simulate(series):
    material, surface, basis = series
    meas = synthetic_measurement(basis, np.random.default_rng(20))
    with pytest.warns(FitWarning, match="S0K|filler=0.0, substrate=asphalt"):
        out = F.fit(meas, material, surface, P0, modulus_ratio=table3_da("modulus_ratio"), n=table3_da("n"), band=0.95)
    ci = F.confidence_intervals(out)
    for (smp, sub), (b, t0, vc) in table4_si().items():
        case = out.sel(substrate=sub).isel(filler=SAMPLES.index(smp))
        for cond in ("wet", "dry"):  # clean, except where the model itself exceeds the mu bound (as simulate flags)
            flag = int(case["fit_flag"].sel(condition=cond))
            above = bool(case["mu_simulated"].sel(condition=cond).max() > 10.0)
            assert flag == (FIT_FLAGS.bit("mu_above_bound") if above else 0), (smp, sub, cond, flag)
        assert float(case["b"]) == pytest.approx(b, rel=0.03)
        assert float(case["tau0"]) == pytest.approx(t0, rel=0.10)
        assert 1 / 1.5 < float(case["vc"]) / vc < 1.5, (smp, sub)
        cc = ci.sel(substrate=sub).isel(filler=SAMPLES.index(smp))
        assert float(cc["vc_lower"]) < float(case["vc"]) < float(cc["vc_upper"])
    # no fit where the chapter has none: NaN, flag and message
    s0a = out.sel(substrate="asphalt", filler=0.0)
    assert np.isnan(float(s0a["b"])) and np.isnan(float(s0a["tau0"]))
    assert int(s0a["fit_flag"].sel(condition="wet")) & F.FLAG_TOO_FEW_POINTS
    # the stored simulation equals simulate() run at the fitted parameters
    from fricxr.friction.dik.model import simulate

    sel = dict(substrate="granite", filler=40.0)
    case = out.sel(**sel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        direct = simulate(material.sel(filler=[40.0]), surface.sel(substrate=["granite"]), V_STUDY, P0,
                          b=float(case["b"]), tau0=float(case["tau0"]), vc=float(case["vc"]),
                          modulus_ratio=475.2, n=0.283).isel(filler=0, substrate=0)
    np.testing.assert_allclose(case["mu_simulated"].sel(condition="dry").values, direct["mu"].values, rtol=1e-9)
    np.testing.assert_allclose(case["mu_hys"].values, direct["mu_hys"].values, rtol=1e-9)
    np.testing.assert_allclose(case["mu_adh"].sel(condition="dry").values, direct["mu_adh"].values, rtol=1e-9)
    np.testing.assert_allclose(case["contact_area_ratio"].values, direct["contact_area_ratio"].values, rtol=1e-12)


def test_closed_loop_recovery_and_coverage_50_repeats(series):
    """Issue 6 validation: 3 % noise, 50 repeats per Table 4 pair (simulate once, reuse mu1 and A_c)."""
    _, _, basis = series
    truth = table4_si()
    rng = np.random.default_rng(2010)
    report = {}
    for (smp, sub), (b, t0, vc) in truth.items():
        i = SAMPLES.index(smp)
        m1 = basis["mu_hys"].isel(filler=i).sel(substrate=sub).values
        ac = basis["contact_area_ratio"].isel(filler=i).sel(substrate=sub).values
        R, n = float(CHAPTER_T3.modulus_ratio_tsweep[i]), float(CHAPTER_T3.n[i])
        wet = b * m1
        dry = F.friction_model(V_STUDY, m1, ac, b, t0, vc, R, n, P0)[0]
        hits, est = np.zeros(3, int), []
        for _ in range(50):
            fw = F.fit_b(V_STUDY, wet * (1 + 0.03 * rng.standard_normal(V_STUDY.size)), m1)
            fd = F.fit_adhesion(V_STUDY, dry * (1 + 0.03 * rng.standard_normal(V_STUDY.size)),
                                F.DryBasis(m1, ac, P0, R, n), b=fw.values["b"], b_stderr=fw.stderr["b"])
            assert fw.flag == 0 and fd.flag == 0, (smp, sub, fd.message)
            qw, qd = F.quantile(0.95, fw.dof), F.quantile(0.95, fd.dof)
            hits += [abs(fw.values["b"] - b) <= qw * fw.stderr["b"],
                     abs(fd.values["tau0"] - t0) <= qd * fd.stderr["tau0"],
                     abs(fd.values["log10_vc"] - np.log10(vc)) <= qd * fd.stderr["log10_vc"]]
            est.append((fw.values["b"] / b, fd.values["tau0"] / t0, fd.values["vc"] / vc))
        est = np.array(est)
        report[(smp, sub)] = (hits, est)
        assert np.all(np.abs(est[:, 0] - 1) < 0.03), (smp, sub)
        med = np.median(est, axis=0)
        assert abs(med[1] - 1) < 0.10 and 1 / 1.5 < med[2] < 1.5, (smp, sub, med)
        assert np.mean(np.abs(est[:, 1] - 1) < 0.10) >= 0.9, (smp, sub)
    hits = np.array([h for h, _ in report.values()])
    assert np.all(hits >= 45), {k: tuple(h) for k, (h, _) in report.items()}


def test_fit_labelled_weights_equal_range():
    basis = standin_basis()
    meas = measured_from(basis, seed=8)
    w = xr.DataArray(np.where(V <= 5e-3, 1.0, 0.0), dims="velocity", coords={"velocity": meas["velocity"]})
    weighted = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, weights=w)
    ranged = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA, velocity_range=(None, 5e-3))
    for name in ("b", "tau0", "vc", "b_stderr", "tau0_stderr", "velocity_max", "ndata"):
        xr.testing.assert_allclose(weighted[name], ranged[name], rtol=1e-6)
    assert float(weighted["velocity_max"].max()) <= 5e-3


def test_fit_takes_dma_parameters_from_material(series):
    material, surface, basis = series
    meas = synthetic_measurement(basis, np.random.default_rng(21)).sel(filler=[40.0, 80.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        out = F.fit(meas, material.sel(filler=[40.0, 80.0]), surface, P0, basis=basis)
    assert out.attrs["modulus_ratio_source"] == "material"
    np.testing.assert_allclose(out["modulus_ratio"].isel(substrate=0), [475.2, 291.7])
    # the material carries m, not n: Eq. 17 (A13: differs from the printed n by up to 0.013)
    assert out.attrs["n_source"].startswith("Eq. 17")
    np.testing.assert_allclose(out["n"].isel(substrate=0), [(1 - 0.594) / (2 - 0.594), (1 - 0.358) / (2 - 0.358)])
    # no material, no arguments: Table 3 via fricxr.datasets (T-sweep E_inf/E0, A12; printed n)
    fricxr.datasets.load("busse2010_materials")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        tab = F.fit(meas, pressure=P0, basis=basis)
    assert tab.attrs["n_source"].startswith("busse2010_materials")
    np.testing.assert_allclose(tab["n"].isel(substrate=0), [0.283, 0.390])
    np.testing.assert_allclose(tab["modulus_ratio"].isel(substrate=0), [475.2, 291.7])
    np.testing.assert_allclose(tab["tau0"], out["tau0"], rtol=0.2)


#: Busse, Le Gal & Klüppel (2010), Table 4, converted to SI by hand (tau0 kPa -> Pa, vc mm/s -> m/s):
#: an independent transcription against which the loader's unit conversion is checked
TABLE4_SI_BY_HAND = {
    ("S0K", "granite"): (70.0, 5910.0, 2.0e-5), ("S2K", "granite"): (27.0, 6560.0, 4.5e-5),
    ("S4K", "granite"): (7.0, 15400.0, 1.9e-3), ("S6K", "granite"): (6.8, 18800.0, 9.0e-4),
    ("S8K", "granite"): (7.5, 48800.0, 3.3e-4), ("S2K", "asphalt"): (10.0, 64000.0, 6.2e-4),
    ("S4K", "asphalt"): (4.5, 150000.0, 9.0e-3), ("S6K", "asphalt"): (5.5, 110000.0, 6.0e-4),
    ("S8K", "asphalt"): (7.0, 420000.0, 1.0e-3),
}


def test_table4_conversion_matches_bundled_table():
    """load() gives Table 4 in SI: against the hand conversion above, with the units it declares."""
    from fricxr import datasets
    table = datasets.load("busse2010_friction_parameters")
    assert (table["tau0"].attrs["units"], table["vc"].attrs["units"], table["b"].attrs["units"]) == ("Pa", "m/s", "1")
    assert set(table4_si()) == set(TABLE4_SI_BY_HAND)
    for (smp, sub), (b, t0, vc) in TABLE4_SI_BY_HAND.items():
        row = table.sel(substrate=sub).isel(filler=SAMPLES.index(smp))
        assert str(row["sample"].values) == smp
        assert float(row["b"]) == pytest.approx(b, rel=1e-12)
        assert float(row["tau0"]) == pytest.approx(t0, rel=1e-12)
        assert float(row["vc"]) == pytest.approx(vc, rel=1e-12)
    assert np.isnan(float(table["b"].sel(substrate="asphalt", filler=0.0)))


@pytest.mark.slow
def test_closed_loop_coverage_400_repeats(series):
    """Coverage of the 95 % intervals over 400 repeats per pair lies near 0.95 (not only >= 0.9)."""
    _, _, basis = series
    rng = np.random.default_rng(400)
    for (smp, sub), (b, t0, vc) in table4_si().items():
        i = SAMPLES.index(smp)
        m1 = basis["mu_hys"].isel(filler=i).sel(substrate=sub).values
        ac = basis["contact_area_ratio"].isel(filler=i).sel(substrate=sub).values
        R, n = float(CHAPTER_T3.modulus_ratio_tsweep[i]), float(CHAPTER_T3.n[i])
        dry = F.friction_model(V_STUDY, m1, ac, b, t0, vc, R, n, P0)[0]
        hits = np.zeros(3)
        for _ in range(400):
            fw = F.fit_b(V_STUDY, b * m1 * (1 + 0.03 * rng.standard_normal(V_STUDY.size)), m1)
            fd = F.fit_adhesion(V_STUDY, dry * (1 + 0.03 * rng.standard_normal(V_STUDY.size)),
                                F.DryBasis(m1, ac, P0, R, n), b=fw.values["b"], b_stderr=fw.stderr["b"])
            qw, qd = F.quantile(0.95, fw.dof), F.quantile(0.95, fd.dof)
            hits += [abs(fw.values["b"] - b) <= qw * fw.stderr["b"],
                     abs(fd.values["tau0"] - t0) <= qd * fd.stderr["tau0"],
                     abs(fd.values["log10_vc"] - np.log10(vc)) <= qd * fd.stderr["log10_vc"]]
        assert np.all(hits / 400 >= 0.92), (smp, sub, hits / 400)


def test_fit_independent_of_order_and_input_type():
    basis = standin_basis()
    meas = measured_from(basis, seed=1)
    ref = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    rev = meas.isel(condition=[1, 0], velocity=slice(None, None, -1)).transpose("velocity", "substrate", "condition", "filler")
    out = F.fit(rev, pressure=P0, basis=basis.isel(velocity=slice(None, None, -1)), modulus_ratio=R_DA, n=N_DA)
    assert list(out["condition"].values) == ["dry", "wet"]
    for name in ("b", "tau0", "vc", "tau0_stderr"):
        xr.testing.assert_allclose(out[name].transpose(*ref[name].dims), ref[name])
    xr.testing.assert_allclose(out["mu_simulated"].sel(condition="wet").transpose(*ref["mu_simulated"].dims[1:]),
                               ref["mu_simulated"].sel(condition="wet"))
    as_da = F.fit(meas["mu"], pressure=P0, basis=basis, modulus_ratio=R_DA, n=N_DA)
    xr.testing.assert_allclose(as_da["b"], ref["b"])


def test_fit_round_trip_through_fricxr_io(labelled, tmp_path):
    import fricxr.io as fio
    _, _, out = labelled
    path = tmp_path / "fit_io.nc"
    fio.to_netcdf(out, path)
    back = fio.open_dataset(path).load()
    for name in ("b", "tau0_stderr", "correlation", "mu_lower", "fit_mask"):
        xr.testing.assert_allclose(back[name], out[name])
    assert back.attrs["vc_bounds"] == out.attrs["vc_bounds"] or list(back.attrs["vc_bounds"]) == out.attrs["vc_bounds"]
    p = F.fit_parameters(back, "dry", filler=80.0, substrate="asphalt")
    assert p["log10_vc"].value == pytest.approx(float(out["log10_vc"].sel(filler=80.0, substrate="asphalt")), rel=1e-12)


def test_band_sampling_method_agrees_with_delta(labelled):
    _, _, out = labelled
    samp = F.confidence_band(out, level=0.95, method="sampling", samples=4000, seed=1)
    width_d = (out["mu_upper"] - out["mu_lower"]).sel(condition="dry")
    width_s = (samp["mu_upper"] - samp["mu_lower"]).sel(condition="dry")
    np.testing.assert_allclose(width_s, width_d, rtol=0.2)
    assert "draws" in samp["mu_lower"].attrs["method"]
    with pytest.raises(FitError, match="method"):
        F.confidence_band(out, method="bootstrap")
