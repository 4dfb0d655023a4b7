"""Ragged data: a real-format export with one frequency grid per isotherm, and compounds stacked on ``sample``."""

import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fricxr.dma as dma
from fricxr import io
from fricxr.dma.laws import arrhenius_log, wlf_log_aT

from .data.make_ragged import TRUTH

RAGGED = Path(__file__).parent / "data" / "polyisoprene_ragged.csv"


@pytest.fixture(scope="module")
def ragged():
    return io.read_dma(RAGGED)


def test_ragged_file_reads_with_one_grid_per_isotherm(ragged):
    assert ragged.sizes["temperature"] == 11 and ragged.attrs["deformation"] == "shear"
    counts = ragged.storage_modulus.notnull().sum("frequency").values
    assert counts.min() >= 8 and counts.max() <= 14 and np.unique(counts).size > 3     # ragged grids
    omega = np.loadtxt(RAGGED, delimiter=",", skiprows=2, usecols=1, encoding="utf-8")
    assert float(ragged.frequency.min()) == pytest.approx(omega.min() / (2 * np.pi), rel=1e-9)  # rad/s -> Hz


def test_ragged_tts_with_vertical_shifts_recovers_the_truth(ragged):
    t = TRUTH
    truth = wlf_log_aT(ragged.temperature.values, t["C1"], t["C2"], t["reference_temperature"])
    sh = dma.shift_factors(ragged, 0.0, vertical=True)   # its timing belongs to benchmarks/bench_dma.py
    err = float(np.sqrt(np.mean((sh.log_aT.values - truth) ** 2)))
    assert err < 0.05           # achieved 0.022 (1 % noise, 8-14 points per isotherm)
    assert np.all(sh.shift_flag.values == 0)
    assert sh.attrs["arrhenius_slope_storage"] == pytest.approx(t["arrhenius_storage"], rel=0.1)   # 241 vs 250
    assert sh.attrs["arrhenius_slope_loss"] == pytest.approx(t["arrhenius_loss"], rel=0.06)        # 391 vs 400
    b = arrhenius_log(ragged.temperature.values, t["arrhenius_loss"], 0.0)
    assert float(np.abs(sh.log_bT_loss - b).max()) < 0.02
    m = dma.master_curve(ragged, sh)
    assert m.sizes["frequency"] == int(ragged.storage_modulus.notnull().sum())   # NaN padding left out
    assert bool(m.storage_modulus.notnull().all())


def test_fit_prony_grid_is_decade_aligned(ragged):
    m = dma.master_curve(ragged, dma.shift_factors(ragged, 0.0, vertical=True))
    rep = dma.fit_prony(m, per_decade=3)
    k = np.log10(rep.relaxation_time.values) * 3
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    assert rep.relaxation_time.values[0] <= 1 / (2 * np.pi * m.frequency.values.max()) / 3


def _master(truth, fmin, fmax, n):
    f = np.logspace(np.log10(fmin), np.log10(fmax), n)
    ev = dma.evaluate(truth, f)
    from fricxr import constructors, schema
    return constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values, reference_temperature=20.0)


def test_stack_materials_with_different_grids_is_exact():
    a = dma.fit_prony(_master(dma.synthetic_compound(300.0, 0.6, per_decade=10), 1e-2, 1e8, 50))
    b = dma.fit_prony(_master(dma.synthetic_compound(50.0, 0.4, per_decade=10), 1e0, 1e6, 40))
    assert a.sizes["relaxation_time"] != b.sizes["relaxation_time"]
    both = dma.stack_materials({"S0K": a, "S8K": b})
    assert both.relaxation_strength.dims == ("sample", "relaxation_time")
    assert both.sizes["relaxation_time"] == a.sizes["relaxation_time"]        # b's grid lies inside a's
    f = np.logspace(0, 6, 30)
    for label, one in (("S0K", a), ("S8K", b)):
        np.testing.assert_allclose(dma.evaluate(both, f).storage_modulus.sel(sample=label),
                                   dma.evaluate(one, f).storage_modulus, rtol=1e-13)
    assert both.attrs["frequency_min"] == 1.0 and both.attrs["frequency_max"] == pytest.approx(1e6)
    masters = dma.stack_materials([_master(dma.synthetic_compound(300.0, 0.6), 1e-2, 1e8, 50),
                                   _master(dma.synthetic_compound(50.0, 0.4), 1e0, 1e6, 40)])
    assert int(masters.storage_modulus.isel(sample=1).notnull().sum()) == 40     # NaN padding elsewhere
    rep = dma.fit_prony(masters)                                                  # every stage accepts them
    assert rep.relaxation_strength.dims == ("sample", "relaxation_time")
    with pytest.raises(Exception, match="reference temperatures differ"):
        dma.stack_materials([a, b.assign_attrs(reference_temperature=40.0)])


def test_characterise_attaches_parameters_with_their_source():
    truth = dma.synthetic_compound(xr.DataArray([300.0, 50.0], dims="filler", coords={"filler": [0.0, 80.0]}),
                                   xr.DataArray([0.7, 0.4], dims="filler"), per_decade=10)
    master = _master(truth.isel(filler=0), 1e-2, 1e9, 120)
    rep = dma.fit_prony(master)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = dma.characterise(rep, master)
    assert set(("modulus_ratio", "m", "n", "parameter_flag")) <= set(out.data_vars)
    assert "master curve" in out.modulus_ratio.attrs["source"] and "spectrum_slope" in out.m.attrs["source"]
    assert float(out.n) == pytest.approx((1 - float(out.m)) / (2 - float(out.m)), rel=1e-12)
    assert float(out.m) == pytest.approx(0.72, abs=0.05)
    ratio = float(dma.modulus_ratio(master))
    assert float(out.modulus_ratio) == pytest.approx(ratio, rel=1e-12)
    both = dma.characterise(truth.assign_attrs(frequency_min=1e-2, frequency_max=1e9))
    assert both.m.dims == ("filler",) and float(both.m[0]) > float(both.m[1])


def test_wlf_fits_run_per_compound_over_a_case_dim():
    from ._data import synthetic_sweeps

    temps = np.linspace(-40, 55, 20)
    s1, _ = synthetic_sweeps(temps, noise=0.01, seed=8)
    s2, _ = synthetic_sweeps(temps, C1=8.86, C2=101.6, noise=0.01, seed=9)
    both = xr.concat([s1, s2], dim=xr.DataArray(["S0K", "S8K"], dims="sample"))
    fit = dma.fit_wlf(dma.shift_factors(both, 20.0))
    assert fit.C1.dims == ("sample",)
    np.testing.assert_allclose(fit.C1, [3.85, 8.86], rtol=0.01)      # achieved 0.1-0.3 %
    np.testing.assert_allclose(fit.C2, [91.2, 101.6], rtol=0.01)
    assert fit.wlf_flag.values.tolist() == [0, 0]
