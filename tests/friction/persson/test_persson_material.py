"""The measured master curve as given (THEORY.md §16.6): tabulated route vs an independent evaluation, Prony deviation."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.errors import DataQualityWarning, ModelError
from fricxr.friction import persson, simulate
from fricxr.friction.persson.reference import persson_point_tabulated, tabulated_modulus
from fricxr.friction.material.tabulated import smooth_loglog, tabulated_table


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **k)


def real_like_curve(seed=0, noise=0.04, scatter=0.08, outliers=4):
    """A master curve as a DMA lab delivers it: overlapping temperature segments of a known compound
    (synthetic_compound 300, 0.45), each with its own vertical offset (scatter), 4 % noise and a few outliers."""
    truth = fricxr.dma.synthetic_compound(300.0, 0.45, per_decade=10)
    rng = np.random.default_rng(seed)
    f = np.concatenate([np.logspace(a, a + 1.6, 14) for a in np.arange(-3.0, 8.5, 1.2)])
    f = np.sort(f * 10 ** rng.uniform(-0.02, 0.02, f.size))
    ev = fricxr.dma.evaluate(truth, f)
    seg = np.floor((np.log10(f) + 3.0) / 1.2)
    offset = 1 + scatter * rng.standard_normal(int(seg.max()) + 1)
    s = ev.storage_modulus.values * offset[seg.astype(int)] * (1 + noise * rng.standard_normal(f.size))
    l_ = ev.loss_modulus.values * offset[seg.astype(int)] * (1 + noise * rng.standard_normal(f.size))
    bad = rng.choice(f.size, outliers, replace=False)
    l_[bad] *= 1.6
    s[bad[:2]] *= 0.7
    return fricxr.constructors.master_curve_dataset(f, s, l_, reference_temperature=20.0)


@pytest.fixture(scope="module")
def curve():
    return real_like_curve()


@pytest.fixture(scope="module")
def road1():
    psd = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 5, 31))
    return psd.isel(substrate=0)


def test_table_returns_the_data_and_continues_the_end_slopes(curve):
    tab = tabulated_table(curve, log10_range=(-8.0, 14.0), per_decade=128)
    ref = tabulated_modulus(curve.frequency.values, curve.storage_modulus.values, curve.loss_modulus.values,
                            factor=3.0)
    lw = tab.attrs["ln_omega0"] + tab.attrs["ln_omega_step"] * np.arange(tab.sizes["omega_node"])
    got_loss = np.exp(tab.ln_loss_modulus.values)
    want_loss = np.array([ref(np.exp(x))[1] for x in lw])
    # on the grid the table is the PCHIP itself (and beyond the data the same power laws)
    np.testing.assert_allclose(got_loss, want_loss, rtol=1e-9)
    # far beyond the data: a power law of slope within the bounds
    hi = np.diff(np.log(got_loss[-200:])) / np.diff(lw[-200:])
    assert np.allclose(hi, hi[0]) and -1.0 <= hi[0] <= 1.0


@pytest.mark.parametrize("velocity", [1e-4, 1e-2])
def test_tabulated_persson_equals_an_independent_evaluation_on_the_same_curve(curve, road1, velocity):
    res = quiet(persson, curve, road1, [velocity], 0.3e6, temperature=20.0).squeeze()
    mu, area = persson_point_tabulated(road1.wavenumber.values, road1.psd.values, velocity, 0.3e6,
                                       curve.frequency.values, curve.storage_modulus.values,
                                       curve.loss_modulus.values, factor=3.0, rtol=1e-6)
    assert float(res.mu_visc) == pytest.approx(mu, rel=0.01)          # measured 2e-4 .. 5e-4 (table of a zigzag)
    assert float(res.contact_area_ratio) == pytest.approx(area, rel=0.01)
    assert res.attrs["material_representation"].startswith("tabulated")
    assert float(res.material_deviation) < 0.02        # the 128/decade table of the PCHIP at the data: 0.9 %


def test_prony_route_reports_its_deviation_and_warns(curve, road1):
    with pytest.warns(DataQualityWarning, match="departs by more than 5"):
        res = persson(curve, road1, [1e-4, 1e-2], 0.3e6, temperature=20.0, material_representation="prony")
    assert res.attrs["material_representation"].startswith("prony (fricxr.dma.fit_prony")
    dev = float(res.material_deviation)
    assert dev > 0.05 and bool(res.flag_material_deviates.all())
    tab = quiet(persson, curve, road1, [1e-4, 1e-2], 0.3e6, temperature=20.0)
    assert not bool(tab.flag_material_deviates.any())
    # a Prony Dataset as given: no data to compare with
    prony = quiet(fricxr.dma.fit_prony, curve)
    given = quiet(persson, prony, road1, [1e-2], 0.3e6, temperature=20.0)
    assert given.attrs["material_representation"] == "prony (as given)"
    assert np.isnan(given.material_deviation.values).all()


def test_fit_prony_quality_report(curve):
    with pytest.warns(DataQualityWarning, match="cannot follow"):
        prony = fricxr.dma.fit_prony(curve)
    for key in ("storage", "loss", "tan_delta"):
        band = prony[f"fit_residual_{key}"]
        assert band.dims == ("frequency_band",) and band.attrs["units"] == "1"
    assert prony.attrs["fit_residual_max"] > 0.1
    # a clean curve of the same compound: followed within 1 % everywhere, no warning
    truth = fricxr.dma.synthetic_compound(300.0, 0.45, per_decade=10)
    f = np.logspace(-2, 7, 60)
    ev = fricxr.dma.evaluate(truth, f)
    clean = fricxr.constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values, reference_temperature=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        good = fricxr.dma.fit_prony(clean)
    assert good.attrs["fit_residual_max"] < 0.01


def test_smoothing_is_stated_and_pulls_outliers_back(curve, road1):
    x = np.log10(curve.frequency.values)
    y = np.log(curve.loss_modulus.values)
    sm = smooth_loglog(x, y, 0.3)
    truth = fricxr.dma.evaluate(fricxr.dma.synthetic_compound(300.0, 0.45, per_decade=10), curve.frequency.values)
    raw_err = np.abs(y - np.log(truth.loss_modulus.values))
    sm_err = np.abs(sm - np.log(truth.loss_modulus.values))
    assert sm_err.max() < raw_err.max() / 2          # the outliers (factor 1.6) lose their pull
    res = quiet(persson, curve, road1, [1e-2], 0.3e6, temperature=20.0, material_smoothing=0.3)
    assert "robust smoothing 0.3 decades" in res.attrs["material_representation"]
    with pytest.raises(ModelError, match="material_smoothing"):
        persson(curve, road1, [1e-2], 0.3e6, temperature=20.0, material_smoothing=-1.0)


def test_persson_does_not_check_dik_parameters(curve, road1):
    odd = curve.assign(m=xr.DataArray(1.02, attrs={"units": "1"}))
    res = quiet(persson, odd, road1, [1e-2], 0.3e6, temperature=20.0)
    assert np.isfinite(res.mu_visc).all()
    prony = quiet(fricxr.dma.fit_prony, curve).assign(m=xr.DataArray(1.02, attrs={"units": "1"}))
    assert np.isfinite(quiet(persson, prony, road1, [1e-2], 0.3e6, temperature=20.0).mu_visc).all()
    surface = fricxr.datasets.load("busse2010_surfaces").isel(substrate=0)
    # the DIK model still checks its own parameter: the message names m, its value and the range
    with pytest.raises(ModelError, match=r"material m: m = 1\.02 is outside \(0, 1\)"):
        quiet(simulate, prony, surface, [1e-2], 0.3e6, temperature=20.0)


def test_simulate_uses_the_tabulated_curve(curve):
    surface = fricxr.datasets.load("busse2010_surfaces").isel(substrate=0)
    tab = quiet(simulate, curve, surface, [1e-3, 1e-2], 12.3e3, b=7.0, temperature=20.0)
    pr = quiet(simulate, curve, surface, [1e-3, 1e-2], 12.3e3, b=7.0, temperature=20.0,
               material_representation="prony")
    assert tab.attrs["material_representation"] == "tabulated"
    assert float(tab.material_deviation) < 0.02 and float(pr.material_deviation) > 0.05
    assert bool((pr.flags & fricxr.friction.dik.model.FLAGS.bit("material_deviates")).all())
    assert np.isfinite(tab.mu_hys).all() and not np.allclose(tab.mu_hys, pr.mu_hys, rtol=1e-3)


def test_default_shift_law_is_stated_away_from_the_reference(curve, road1):
    """Issue 28: at 50 degC without shifts or a chosen law, the chapter's WLF constants are named and flagged."""
    with pytest.warns(DataQualityWarning, match=r"persson: .* default WLF law .* C1 = 3.85, C2 = 91.2 K"):
        res = persson(curve, road1, velocity=[1e-2], pressure=2e5, temperature=float(
            curve.attrs["reference_temperature"]) + 30.0)
    assert res.attrs["flag_default_shift_law"] == 1 and "C1 = 3.85" in res.attrs["shift_law"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chosen = persson(curve, road1, velocity=[1e-2], pressure=2e5,
                         temperature=float(curve.attrs["reference_temperature"]) + 30.0, wlf=(8.86, 101.6))
    assert "flag_default_shift_law" not in chosen.attrs
