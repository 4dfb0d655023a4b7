"""Greenwood-Williamson functions (THEORY.md §2.9)."""

import numpy as np
import pytest
import xarray as xr
from scipy import integrate

from fricxr.errors import ModelError
from fricxr.friction import greenwood_williamson
from fricxr.friction.dik.gw import (EmpiricalGW, f1_gaussian, gw_empirical, gw_gaussian, log_f32_fast,
                                    log_gw_gaussian)

CHECK = [(0, 0, 0.5), (1, 0, 0.3989422804), (1.5, 0, 0.4300199937), (0, 1, 0.1586552539),
         (1, 1, 0.0833154706), (1.5, 1, 0.0756681774), (1.5, 0.5, 0.1952036037),
         (1.5, -1, 1.4045974700), (1.5, 2, 0.0066481776)]


def _quad(n, t):
    f = lambda x: (x - t) ** n * np.exp(-0.5 * x * x) / np.sqrt(2 * np.pi)  # noqa: E731
    return (integrate.quad(f, t, t + 1, epsabs=0, epsrel=1e-13, limit=400)[0]
            + integrate.quad(f, t + 1, t + 60, epsabs=0, epsrel=1e-13, limit=400)[0])


@pytest.mark.parametrize("n,t,ref", CHECK)
@pytest.mark.parametrize("method", ["quadrature", "pbdv"])
def test_check_values(n, t, ref, method):
    # check values of THEORY.md §2.9, printed with 10 decimals (F_3/2(-1) = 1.40459747047 is rounded down there)
    assert greenwood_williamson(n, t, method=method) == pytest.approx(ref, abs=6e-10)


@pytest.mark.parametrize("n", [0.5, 1.0, 1.5])
@pytest.mark.parametrize("t", [-19.0, -12.0, -8.01, -7.99, -6.0, -2.5, 0.3, 3.0, 5.8, 9.0, 20.0, 30.0])
def test_against_adaptive_quadrature(n, t):
    assert gw_gaussian(n, np.array([t]))[0] == pytest.approx(_quad(n, t), rel=1e-12)


def test_negative_expansion_continuous_and_large_t_zero():
    from fricxr.friction.dik.gw import _log_gw_quadrature, _series_negative
    for n in (0.5, 1.5):
        t = np.array([-20.0, -25.0])
        np.testing.assert_allclose(np.log(_series_negative(n, t)), _log_gw_quadrature(n, t), atol=1e-13)
    assert np.all(gw_gaussian(1.5, np.array([35.5, 40.0, 1e3])) == 0)
    assert np.all(np.isfinite(log_gw_gaussian(1.5, np.array([40.0, 100.0]))))


def test_derivative_relation():
    t = np.linspace(-5, 8, 27)
    h = 1e-5
    for n in (1.0, 1.5):
        num = (gw_gaussian(n, t + h) - gw_gaussian(n, t - h)) / (2 * h)
        np.testing.assert_allclose(num, -n * gw_gaussian(n - 1, t), rtol=1e-7)


def test_fast_table_and_f1():
    t = np.linspace(-8.4, 30.4, 4001)
    np.testing.assert_allclose(log_f32_fast(t), log_gw_gaussian(1.5, t), atol=1e-12, rtol=0)
    val, der = log_f32_fast(t, derivative=True)
    np.testing.assert_allclose(der, -1.5 * np.exp(log_gw_gaussian(0.5, t) - log_gw_gaussian(1.5, t)), rtol=1e-9)
    np.testing.assert_allclose(f1_gaussian(t[t < 35]), np.exp(log_gw_gaussian(1, t[t < 35])), rtol=1e-11)


def test_empirical_exact_and_gaussian_limit():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(400)
    t = np.array([-1.0, 0.0, 0.7, 2.0])
    xs = (x - x.mean()) / x.std()
    for n in (0, 1, 1.5):
        brute = np.array([np.mean(np.where(xs > tt, np.abs(xs - tt), 0.0) ** n * (xs > tt)) for tt in t])
        np.testing.assert_allclose(greenwood_williamson(n, t, x), brute, rtol=1e-12)
    big = rng.standard_normal(400_000)
    for n in (0, 1, 1.5):
        np.testing.assert_allclose(gw_empirical(n, t, big), gw_gaussian(n, t), rtol=2e-2)


def test_empirical_table_matches_exact():
    rng = np.random.default_rng(4)
    x = rng.gamma(4.0, size=20_000)
    emp = EmpiricalGW(x)
    t = np.linspace(-3, 3.5, 57)
    for n in (0, 1, 1.5):
        np.testing.assert_allclose(emp(n, t), gw_empirical(n, t, x), rtol=1e-6, atol=1e-12)


def test_dataarray_and_errors():
    t = xr.DataArray([0.0, 1.0], dims="x")
    out = greenwood_williamson(1.5, t)
    assert out.attrs["units"] == "1"
    np.testing.assert_allclose(out.values, [0.4300199937, 0.0756681774], atol=1e-9)
    with pytest.raises(ModelError, match="order"):
        greenwood_williamson(-2, 0.0)
    with pytest.raises(ModelError, match="samples"):
        greenwood_williamson(1, 0.0, samples=[1.0, 2.0])
