"""Careless inputs to the DMA stage: units converted, bad data flagged or refused with a FricxrError, never raw."""

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr.dma as dma
from fricxr.errors import DataQualityWarning, FitWarning, FricxrError, ModelError, SchemaError

from ._data import synthetic_sweeps

TEMPS = np.linspace(-30, 60, 10)


@pytest.fixture(scope="module")
def sweeps():
    return synthetic_sweeps(TEMPS, noise=0.005, seed=3)


def test_all_nan_isotherm_is_left_out_with_a_flag(sweeps):
    sw, truth = sweeps
    bad = sw.copy(deep=True)
    bad["storage_modulus"][3] = np.nan
    with pytest.warns(DataQualityWarning, match="no data"):
        sh = dma.shift_factors(bad, 20.0)
    assert np.isnan(float(sh.log_aT[3])) and dma.shifting.SHIFT_FLAGS.names_of(int(sh.shift_flag[3])) == ["no_data"]
    ok = np.arange(TEMPS.size) != 3
    assert float(np.sqrt(np.mean((sh.log_aT.values[ok] - truth[ok]) ** 2))) < 0.02
    with pytest.warns(DataQualityWarning, match="log_aT is NaN"):   # its loss data are lost: said so
        m = dma.master_curve(bad, sh)                               # no AlignmentError: left out
    assert bool(np.all(m.source_temperature.values != TEMPS[3]))
    with pytest.raises(SchemaError, match="two or more valid"):
        dma.shift_factors(bad.where(bad.temperature == TEMPS[0]), 20.0)


def test_nan_in_log_aT_warns_and_leaves_the_isotherm_out(sweeps):
    sw, _ = sweeps
    sh = dma.shift_factors(sw, 20.0)
    sh["log_aT"] = sh.log_aT.where(sh.temperature != TEMPS[-1])
    with pytest.warns(DataQualityWarning, match="log_aT is NaN"):
        m = dma.master_curve(sw, sh)
    assert m.sizes["frequency"] == (TEMPS.size - 1) * sw.sizes["frequency"]


def test_shifts_of_five_compounds_for_the_sweeps_of_one_raise(sweeps):
    sw, _ = sweeps
    sh = dma.shift_factors(sw, 20.0)
    five = xr.concat([sh] * 5, dim=xr.DataArray([0.0, 20.0, 40.0, 60.0, 80.0], dims="filler", attrs={"units": "phr"}))
    with pytest.raises(SchemaError, match="cannot label the data of one"):
        dma.master_curve(sw, five)


def test_units_are_converted_at_the_door(sweeps):
    sw, truth = sweeps
    other = sw.copy()
    other["storage_modulus"] = sw.storage_modulus / 1e6
    other["storage_modulus"].attrs = {"units": "MPa"}
    other["loss_modulus"] = sw.loss_modulus / 1e3
    other["loss_modulus"].attrs = {"units": "kPa"}
    other = other.assign_coords(temperature=("temperature", TEMPS + 273.15, {"units": "K"}),
                                frequency=("frequency", sw.frequency.values * 60.0, {"units": "cycles/min"}))
    a, b = dma.shift_factors(sw, 20.0), dma.shift_factors(other, 20.0)
    np.testing.assert_allclose(b.log_aT, a.log_aT, atol=1e-9)
    np.testing.assert_allclose(b.temperature, TEMPS, atol=1e-9)
    m = dma.master_curve(other, b)
    np.testing.assert_allclose(m.storage_modulus, dma.master_curve(sw, a).storage_modulus, rtol=1e-9)
    assert m.storage_modulus.attrs["units"] == "Pa"


def test_parameters_are_checked(sweeps):
    sw, _ = sweeps
    for kwargs in ({"reference_temperature": np.nan}, {"reference_temperature": 20.0, "min_overlap": -1},
                   {"reference_temperature": 20.0, "bounds": (1, -1)}, {"reference_temperature": 20.0, "neighbours": 0},
                   {"reference_temperature": 20.0, "pinned": {20.0: np.inf}}):
        with pytest.raises(FricxrError):
            dma.shift_factors(sw, **kwargs)
    m = dma.master_curve(sw, dma.shift_factors(sw, 20.0))
    with pytest.raises(ModelError, match="relaxation_time"):
        dma.fit_prony(m, tau_range=(-1.0, 1.0))
    with pytest.raises(SchemaError, match="per_decade"):
        dma.fit_prony(m, per_decade=0)
    with pytest.raises(SchemaError, match="expected"):
        dma.shift_factors(sw.storage_modulus, 20.0)


def test_spectrum_without_room_for_a_window_says_why():
    f = np.logspace(5, 8, 40)      # only the glassy end: the maximum lies at the edge of the data
    truth = dma.synthetic_compound(300.0, 0.6, per_decade=10)
    ev = dma.evaluate(truth, f)
    from fricxr import constructors, schema
    master = constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values, reference_temperature=20.0)
    with pytest.raises(FricxrError) as info:
        dma.spectrum_slope(dma.relaxation_spectrum(master))
    text = str(info.value)
    assert "no flank window" in text and "data end" in text and "window=" in text
    lo, hi = (float(v) for v in text.split("maximum is at tau = ")[1].split(" s and the data end at ")[:1] +
              [text.split("data end at ")[1].split(" s")[0]])
    assert lo < hi


def test_m_and_n_outside_their_ranges_are_flagged():
    with pytest.warns(FitWarning, match="outside"):
        n = dma.adhesion_exponent(xr.DataArray([0.5, 1.2], dims="filler"))
    assert n.outside_range.values.tolist() == [False, True]


def test_rereference_is_exact_for_wlf_tables_and_refuses_outside():
    t = np.arange(-20.0, 61.0, 10.0)
    table = xr.Dataset({"log_aT": ("temperature", dma.wlf_log_aT(t, 8.86, 101.6, 0.0)),
                        "log_bT_storage": ("temperature", dma.laws.arrhenius_log(t, 300.0, 0.0))},
                       coords={"temperature": ("temperature", t, {"units": "degC"})},
                       attrs={"reference_temperature": 0.0, "wlf_C1": 8.86, "wlf_C2": 101.6})
    moved = dma.rereference(table, 30.0)
    c1, c2 = dma.laws.wlf_shift_reference(8.86, 101.6, 0.0, 30.0)
    np.testing.assert_allclose(moved.log_aT, dma.wlf_log_aT(t, c1, c2, 30.0), atol=1e-12)
    np.testing.assert_allclose(moved.log_bT_storage, dma.laws.arrhenius_log(t, 300.0, 30.0), atol=1e-12)
    assert moved.attrs["wlf_C1"] == pytest.approx(c1) and moved.attrs["wlf_C2"] == pytest.approx(c2)
    between = dma.rereference(table, 25.0)     # between isotherms: spline interpolation
    np.testing.assert_allclose(between.log_aT, dma.wlf_log_aT(t, *dma.laws.wlf_shift_reference(8.86, 101.6, 0.0, 25.0),
                                                              25.0), atol=2e-3)
    with pytest.raises(ModelError, match="outside the tabulated"):
        dma.rereference(table, 80.0)


def test_fit_wlf_on_sign_reversed_shifts_does_not_report_success():
    t = np.linspace(-40, 60, 21)
    table = xr.Dataset({"log_aT": ("temperature", -dma.wlf_log_aT(t, 3.85, 91.2, 20.0))},
                       coords={"temperature": ("temperature", t, {"units": "degC"})},
                       attrs={"reference_temperature": 20.0})
    with pytest.warns(FitWarning, match="sign-reversed"):
        fit = dma.fit_wlf(table)
    assert bool(fit.flag_sign_reversed) and fit.attrs["fit_success"] == 0


BAD_CALLS = {
    "string reference": lambda sw, sh, m, rep: dma.shift_factors(sw, "hot"),
    "no reference": lambda sw, sh, m, rep: dma.shift_factors(sw, None),
    "override not numeric": lambda sw, sh, m, rep: dma.shift_factors(sw, 20.0, pinned={"x": 1}),
    "unknown density key": lambda sw, sh, m, rep: dma.shift_factors(sw, 20.0, vertical="density", density={"foo": 1}),
    "all-NaN sweep": lambda sw, sh, m, rep: dma.shift_factors(sw * np.nan, 20.0),
    "all-NaN shifts": lambda sw, sh, m, rep: dma.master_curve(sw, sh.assign(log_aT=sh.log_aT * np.nan)),
    "tau_range text": lambda sw, sh, m, rep: dma.fit_prony(m, tau_range="x"),
    "frequency text": lambda sw, sh, m, rep: dma.evaluate(rep, "abc"),
    "WLF of NaN table": lambda sw, sh, m, rep: dma.fit_wlf(sh.assign(log_aT=sh.log_aT * np.nan)),
    "m text": lambda sw, sh, m, rep: dma.adhesion_exponent("a"),
    "negative test frequency": lambda sw, sh, m, rep: dma.unshift(m, sh, [-1.0]),
    "spectrum per_decade 0": lambda sw, sh, m, rep: dma.relaxation_spectrum(rep, per_decade=0),
    "characterise a master curve": lambda sw, sh, m, rep: dma.characterise(m),
    "stack a list of numbers": lambda sw, sh, m, rep: dma.stack_materials([1, 2]),
}


@pytest.fixture(scope="module")
def products(sweeps):
    sw, _ = sweeps
    sh = dma.shift_factors(sw, 20.0)
    m = dma.master_curve(sw, sh)
    return sw, sh, m, dma.fit_prony(m)


@pytest.mark.parametrize("case", sorted(BAD_CALLS))
def test_bad_input_gives_a_fricxr_error_not_a_raw_exception(case, products):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(FricxrError):
            BAD_CALLS[case](*products)
