"""Prony kernel and the synthetic compounds of THEORY.md §11.2."""

import numpy as np
import pytest
import xarray as xr

from fricxr.datasets import load
from fricxr.dma.prony import prony_moduli
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import ModelError

CHAPTER_T3 = load("busse2010_materials")   # Table 3, one bundled source


def table3(name):
    return CHAPTER_T3[{"R": "modulus_ratio_tsweep"}.get(name, name)]


def test_single_maxwell_closed_form():
    w = np.logspace(-3, 3, 13)
    s, l = prony_moduli(w, np.array([0.5]), np.array([2.0]), 1.0)
    x = w * 0.5
    np.testing.assert_allclose(s, 1.0 + 2.0 * x**2 / (1 + x**2), rtol=1e-14)
    np.testing.assert_allclose(l, 2.0 * x / (1 + x**2), rtol=1e-14)


def test_broadcasting_over_leading_dims_and_chunks():
    rng = np.random.default_rng(1)
    tau = np.logspace(-4, 4, 30)
    g = rng.uniform(0, 1, (3, 2, 30))
    ge = rng.uniform(0, 1, (3, 2))
    w = np.logspace(-5, 5, 41)
    s, l = prony_moduli(w, tau, g, ge)
    s2, l2 = prony_moduli(w, tau, g, ge, chunk=50)
    assert s.shape == (3, 2, 41)
    np.testing.assert_allclose(s, s2, rtol=1e-14)
    s11, l11 = prony_moduli(w, tau, g[1, 1], ge[1, 1])
    np.testing.assert_allclose(s[1, 1], s11, rtol=1e-14)
    np.testing.assert_allclose(l[1, 1], l11, rtol=1e-14)


def test_synthetic_compound_series():
    ds = synthetic_compound(table3("R"), table3("m"), 1e6)
    assert ds.attrs["representation"] == "prony"
    assert ds.relaxation_strength.dims == ("filler", "relaxation_time")
    assert list(ds.sample.values) == list(CHAPTER_T3["sample"].values)
    assert ds.relaxation_strength.attrs["units"] == "Pa"
    g = ds.relaxation_strength.values
    ge = ds.equilibrium_modulus.values
    # G'(inf)/G'(0) = modulus ratio (THEORY.md §11.2)
    np.testing.assert_allclose((ge + g.sum(-1)) / ge, CHAPTER_T3["modulus_ratio_tsweep"].values, rtol=1e-12)
    w = np.logspace(-2, 12, 141)
    s, l = prony_moduli(w, ds.relaxation_time.values, g, ge)
    tan = l / s
    # SBR-like: plateau loss factor 0.03-0.14 at 1 rad/s, glass transition (tan max) at 1e5-1e8 rad/s
    i1 = np.argmin(abs(w - 1))
    assert np.all((tan[:, i1] > 0.03) & (tan[:, i1] < 0.14))
    wpk = w[np.argmax(l, axis=-1)]
    assert np.all((wpk > 1e5) & (wpk < 1e9))
    assert np.all(np.diff(s, axis=-1) > 0)


def test_synthetic_scalar_equals_series_member():
    ds = synthetic_compound(table3("R"), table3("m"), 1e6)
    one = synthetic_compound(475.2, 0.594, 1e6)
    np.testing.assert_allclose(one.relaxation_strength.values, ds.relaxation_strength.sel(filler=40).values, rtol=1e-13)


def test_synthetic_errors():
    with pytest.raises(ModelError, match="modulus_ratio"):
        synthetic_compound(0.5, 0.5)
    with pytest.raises(ModelError, match="deformation"):
        synthetic_compound(100, 0.5, deformation="bulk")
