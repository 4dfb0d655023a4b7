"""Tests of the b / tau0 / v_c identification (MODEL.md section 8, issue 6).

Kernels are tested on analytic stand-ins for mu1(v) = mu_Hys(v; b=1) and
A_c/A0(v); the labelled API is tested in closed loop on the synthetic S0K-S8K
series with the Table 4 parameters (MODEL.md 0.1) when the model is present.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from fricxr.errors import FitError
from fricxr.friction import fitting as F

P0 = 12.3e3  # Pa, nominal pressure of the reference study
V = np.logspace(-5, np.log10(3e-2), 20)  # 0.01-30 mm/s


def standins(v=V, scale_hys=0.1, scale_ac=2e-3):
    """Analytic stand-ins: mu1 rises with v, A_c/A0 falls with v (MODEL 14 trends)."""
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
    jac = F._jacobian_dry(V, mu1, ac, b, tau0, lv, R, n, P0)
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
    assert fit.values["b"] == pytest.approx(b, rel=1e-6)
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
        assert tk == pytest.approx(res.x, rel=1e-6)
        assert sk == pytest.approx(res.fun, rel=1e-8)


@pytest.mark.parametrize("case", CASES[:3])
@pytest.mark.parametrize("residual", ["log", "linear"])
def test_fit_adhesion_exact_noiseless(case, residual):
    b, tau0, vc, R, n = case
    mu1, ac, wet, dry = truth(case)
    fit = F.fit_adhesion(V, dry, mu1, ac, b=b, modulus_ratio=R, n=n, pressure=P0, residual=residual)
    assert fit.flag == 0, fit.message
    assert fit.values["tau0"] == pytest.approx(tau0, rel=1e-5)
    assert fit.values["vc"] == pytest.approx(vc, rel=1e-4)


def test_fit_adhesion_no_signal():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(2)
    fit = F.fit_adhesion(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), mu1, ac, b=b, modulus_ratio=R, n=n,
                         pressure=P0)
    assert fit.flag & F.FLAG_NO_ADHESION_SIGNAL
    assert np.isnan(fit.values["tau0"]) and np.isnan(fit.values["vc"]) and np.isnan(fit.stderr["tau0"])
    assert "adhesion signal" in fit.message


def test_fit_adhesion_vc_at_bound():
    # true vc far below the search interval: tau_s is saturated over the whole range
    b, tau0, _, R, n = CASES[0]
    mu1, ac = standins()
    dry, _, _ = F.friction_model(V, mu1, ac, b, tau0, 1e-12, R, n, P0)
    fit = F.fit_adhesion(V, dry, mu1, ac, b=b, modulus_ratio=R, n=n, pressure=P0, vc_bounds=(1e-9, 1.0))
    assert fit.flag & F.FLAG_AT_BOUND
    assert np.isnan(fit.values["vc"]) and np.isnan(fit.values["tau0"])
    assert "bound" in fit.message and "estimates before blanking" in fit.message


def test_fit_adhesion_too_few_points():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    fit = F.fit_adhesion(V, dry, mu1, ac, b=b, modulus_ratio=R, n=n, pressure=P0, velocity_range=(1e-3, 2e-3))
    assert fit.flag & F.FLAG_TOO_FEW_POINTS and np.isnan(fit.values["tau0"])


def test_fit_adhesion_invalid_b():
    mu1, ac, wet, dry = truth(CASES[0])
    fit = F.fit_adhesion(V, dry, mu1, ac, b=np.nan, modulus_ratio=475.2, n=0.283, pressure=P0)
    assert fit.flag & F.FLAG_NO_DATA and np.isnan(fit.values["tau0"]) and "wet" in fit.message


def test_b_uncertainty_propagates_into_dry_errors():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(4)
    y = dry * (1 + 0.03 * rng.standard_normal(V.size))
    plain = F.fit_adhesion(V, y, mu1, ac, b=b, modulus_ratio=R, n=n, pressure=P0)
    prop = F.fit_adhesion(V, y, mu1, ac, b=b, modulus_ratio=R, n=n, pressure=P0, b_stderr=0.05 * b)
    assert prop.values["tau0"] == plain.values["tau0"]
    assert prop.stderr["tau0"] > plain.stderr["tau0"]
    assert prop.stderr["log10_vc"] >= plain.stderr["log10_vc"]


def test_fit_joint_exact_noiseless():
    b, tau0, vc, R, n = CASES[1]
    mu1, ac, wet, dry = truth(CASES[1])
    fit = F.fit_joint(V, wet, dry, mu1, ac, modulus_ratio=R, n=n, pressure=P0)
    assert fit.flag & ~F.FLAG_NO_STDERR == 0, fit.message
    assert fit.values["b"] == pytest.approx(b, rel=1e-6)
    assert fit.values["tau0"] == pytest.approx(tau0, rel=1e-5)
    assert fit.values["vc"] == pytest.approx(vc, rel=1e-4)
    assert fit.covariance.shape == (3, 3)


def test_fit_joint_noisy_has_full_covariance():
    b, tau0, vc, R, n = CASES[0]
    mu1, ac, wet, dry = truth(CASES[0])
    rng = np.random.default_rng(5)
    fit = F.fit_joint(V, wet * (1 + 0.03 * rng.standard_normal(V.size)), dry * (1 + 0.03 * rng.standard_normal(V.size)),
                      mu1, ac, modulus_ratio=R, n=n, pressure=P0)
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
        fd = F.fit_adhesion(V, dry * (1 + 0.03 * rng.standard_normal(V.size)), mu1, ac, b=fw.values["b"],
                            modulus_ratio=R, n=n, pressure=P0, b_stderr=fw.stderr["b"])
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
                      mu1, ac, modulus_ratio=R, n=n, pressure=P0)
    p = [fit.values[k] for k in ("b", "tau0", "log10_vc")]
    lo, hi = F.friction_band(V, mu1, ac, *p, fit.covariance, modulus_ratio=R, n=n, pressure=P0, level=0.95)
    draws = rng.multivariate_normal(p, fit.covariance, size=4000)
    sims = np.array([F.friction_model(V, mu1, ac, d[0], d[1], 10 ** d[2], R, n, P0)[0] for d in draws])
    sd_mc = sims.std(axis=0)
    sd_delta = (hi - lo) / (2 * 1.959964)
    np.testing.assert_allclose(sd_delta, sd_mc, rtol=0.15)
    mu_fit = F.friction_model(V, mu1, ac, p[0], p[1], 10 ** p[2], R, n, P0)[0]
    assert np.all(lo < mu_fit) and np.all(mu_fit < hi)
    # wet band: b only
    lo_w, hi_w = F.friction_band(V, mu1, ac, p[0], 0.0, np.nan, fit.covariance, modulus_ratio=R, n=n, pressure=P0)
    np.testing.assert_allclose((hi_w - lo_w) / 2, 1.959964 * np.sqrt(fit.covariance[0, 0]) * mu1, rtol=1e-6)
