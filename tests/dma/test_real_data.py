"""Real DMA data (bundled copies): the Eplexor sets (vs the Eplexor software's shift list) and the TA ARES-G2 set.

Bands sit a few times the run-to-run tolerance around the values these deterministic analyses give.
"""

import warnings

import numpy as np
import pytest

import fricxr.dma as dma
from fricxr import datasets
from fricxr.errors import DataQualityWarning, FitWarning

pytestmark = pytest.mark.filterwarnings("ignore::fricxr.errors.FitWarning")


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


@pytest.fixture(scope="module")
def eplexor():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        master = datasets.load("eplexor_master")
        ref = datasets.load("eplexor_master_shifts")
    # the master holds every isotherm point at f_red = a_T f with f on the 0.1-100 Hz grid
    return dma.unshift(master, ref, np.logspace(-1, 2, 10)), ref


def test_eplexor_shifts_match_the_eplexor_software(eplexor):
    sweeps, ref = eplexor
    assert int(sweeps.storage_modulus.isnull().sum()) == 0  # every master point found its isotherm
    sh = dma.shift_factors(sweeps, 25.0, quantities=("storage",))  # the Eplexor software shifts E'
    err = rms(sh.log_aT, ref.log_aT)
    assert err == pytest.approx(0.202, abs=0.03)     # the plateau end (> 80 degC) dominates
    # monotonic (colder is slower) except on the flat rubbery plateau above 80 degC
    assert np.all(np.diff(sh.log_aT.sel(temperature=slice(None, 80)).values) < 0)
    fit = dma.fit_wlf(sh)
    assert float(fit.C1) == pytest.approx(15.06, rel=0.03) and float(fit.C2) == pytest.approx(156.0, rel=0.03)
    assert int(fit.wlf_flag) == 0 and fit.attrs["fit_success"] == 1
    # the WLF law of our shifts reproduces the software's WLF law within 0.5 decades over -50..100 degC
    t = sh.temperature.values
    ours = dma.wlf_log_aT(t, float(fit.C1), float(fit.C2), 25.0)
    theirs = dma.wlf_log_aT(t, ref.attrs["wlf_C1"], ref.attrs["wlf_C2"], 25.0)
    assert rms(ours, theirs) < 0.5


def test_eplexor_master_curve_is_smooth(eplexor):
    sweeps, ref = eplexor
    m = dma.master_curve(sweeps, dma.shift_factors(sweeps, 25.0, quantities=("storage",)))
    assert dma.fit_prony(m).attrs["fit_rms_log"] == pytest.approx(0.050, abs=0.01)
    assert m.attrs["deformation"] == "tensile"
    assert m.storage_modulus.attrs["long_name"].endswith("E'")     # labels say E for tensile data


def test_eplexor_raw_wlf_is_fitted_above_the_glass_transition_and_flagged():
    """The demo's C1 = 90.1, C2 = 426 K came from a fit from -42.5 degC, through the glassy branch."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = datasets.load("eplexor_raw")[["storage_modulus", "loss_modulus"]]
    sh = dma.shift_factors(raw, 17.5, quantities=("storage",), refine=False)
    demo = dma.fit_wlf(sh, temperature_range=(-42.5, None))            # the demo's former range
    assert float(demo.C1) == pytest.approx(90.1, rel=0.05) and float(demo.C2) == pytest.approx(426.3, rel=0.05)
    with pytest.warns(FitWarning, match="far from physical"):
        fit = dma.fit_wlf(sh)
    assert fit.attrs["temperature_min"] == -12.5            # the steepest steps; Arrhenius branch below
    assert bool(fit.flag_unphysical) and fit.attrs["fit_success"] == 0
    assert float(fit.C1) / float(fit.C2) == pytest.approx(0.23, rel=0.05)    # what the data determine
    arr = dma.fit_arrhenius(sh, temperature_range=(None, -12.5))
    assert float(arr.slope) > 0


@pytest.fixture(scope="module")
def ares():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        return datasets.load("ares_3m468mp")[["storage_modulus", "loss_modulus"]]


def test_ares_master_curve_through_the_glass_transition(ares):
    sh = dma.shift_factors(ares, 20.0)
    assert np.all(sh.shift_flag.values == 0)
    assert np.all(np.diff(sh.log_aT.values) < 0)
    assert float(sh.overlap_residual.max()) == pytest.approx(0.069, abs=0.01)
    m = dma.master_curve(ares, sh)
    assert np.log10(m.frequency.values[-1] / m.frequency.values[0]) == pytest.approx(14.67, abs=0.1)
    assert dma.fit_prony(m).attrs["fit_rms_log"] == pytest.approx(0.013, abs=0.003)
    # through the glass transition: G' spans 4.7 decades, tan delta has an interior maximum of 1.18
    g = m.storage_modulus.values
    assert np.log10(np.nanmax(g) / np.nanmin(g)) == pytest.approx(4.74, abs=0.05)
    td = m.tan_delta.values
    k = int(np.nanargmax(td))
    assert 0 < k < td.size - 1 and td[k] == pytest.approx(1.18, abs=0.02)
    fit = dma.fit_wlf(sh, temperature_range=(0, None))
    assert float(fit.C1) == pytest.approx(9.17, rel=0.02) and float(fit.C2) == pytest.approx(132.5, rel=0.02)
    auto = dma.fit_wlf(sh)
    assert float(auto.C1) == pytest.approx(9.00, rel=0.02) and int(auto.wlf_flag) == 0


def test_ares_negative_loss_point_handled(ares):
    raw = ares.copy(deep=True)
    i = int(np.argmin(raw.temperature.values))
    j = int(np.argmax(raw.frequency.values))
    assert np.isnan(raw.loss_modulus.values[i, j])  # the reader masked the negative G'' point
    raw["loss_modulus"][i, j] = -2.99e7  # put it back as it is in the file
    with pytest.warns(DataQualityWarning, match="non-positive"):
        sh = dma.shift_factors(raw, 20.0)
    ref = dma.shift_factors(ares, 20.0)
    np.testing.assert_allclose(sh.log_aT, ref.log_aT, atol=1e-9)
    with pytest.warns(DataQualityWarning, match="non-positive"):
        m = dma.master_curve(raw, sh)
    assert int((m.loss_modulus <= 0).sum()) == 0


@pytest.mark.parametrize("name", ["ares", "eplexor_master", "lab"])
def test_spectrum_slope_default_window_is_valid_on_real_curves(name, ares, eplexor):
    if name == "ares":
        master = dma.master_curve(ares, dma.shift_factors(ares, 20.0))
    elif name == "eplexor_master":
        master = datasets.load("eplexor_master")
    else:
        sweeps = datasets.load("virtual_lab_dma")[["storage_modulus", "loss_modulus"]]
        base = dma.shift_factors(sweeps.sel(filler=0.0), 20.0)          # the chapter's route: S0K's a_T
        lab = sweeps.sel(filler=40.0)
        master = dma.master_curve(lab, dma.shift_factors(lab, 20.0, vertical=True, fixed=base["log_aT"].values))
    m = dma.spectrum_slope(dma.relaxation_spectrum(master))
    assert m.attrs["window_max"] / m.attrs["window_min"] >= 10.0     # at least width=1 decade, min < max
    expected = {"ares": 0.483, "eplexor_master": 0.323, "lab": 0.608}[name]   # lab: Table 3 m = 0.594
    assert float(m) == pytest.approx(expected, abs=0.02)
    assert not bool(m.outside_range)
