"""Williams-Ferry spectrum (THEORY.md §3.4): A(m), exactness on a power law, flank slope, n."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
import xarray as xr

import fricxr.dma as dma
from fricxr import constructors, schema

from ._data import material, synthetic_sweeps


def test_correction_factor_check_values():
    A = dma.correction_factor(np.array([1e-12, 0.5, 0.714, 1.0]))
    np.testing.assert_allclose(A, [1.0, 0.90032, 0.80315, 2 / np.pi], atol=5e-6)
    m = np.linspace(0.05, 1.9, 20)
    np.testing.assert_allclose(dma.correction_factor(m), 2 * np.sin(np.pi * m / 2) / (np.pi * m), rtol=1e-12)


@pytest.mark.parametrize("m", [0.3, 0.714])
def test_williams_ferry_exact_on_power_law(m):
    # H = H0 tau^-m  =>  G'(w) = H0 w^m pi / (2 sin(pi m / 2))  (no equilibrium modulus)
    H0 = 1e5
    f = np.logspace(-2, 6, 81)
    w = 2 * np.pi * f
    gp = H0 * w ** m * np.pi / (2 * np.sin(np.pi * m / 2))
    gpp = gp * np.tan(np.pi * m / 2)
    master = constructors.master_curve_dataset(f, gp, gpp, reference_temperature=20.0)
    sp = dma.relaxation_spectrum(master, smoothing="polynomial", degree=3)
    tau = sp.relaxation_time.values
    np.testing.assert_allclose(sp.relaxation_spectrum, H0 * tau ** (-m), rtol=1e-6)
    assert float(dma.spectrum_slope(sp, window=(1e-5, 1e-1))) == pytest.approx(m, abs=1e-6)


def test_flank_slope_of_synthetic_pipeline():
    temps = np.linspace(-40, 55, 20)
    sweeps, _ = synthetic_sweeps(temps, noise=0.01, seed=1)
    master = dma.master_curve(sweeps, dma.shift_factors(sweeps, 20.0))
    for rep in (dma.fit_polynomial(master, degree=10), dma.fit_prony(master)):
        sp = dma.relaxation_spectrum(rep)
        m = dma.spectrum_slope(sp, window=(1e-7, 1e-4))
        assert float(m) == pytest.approx(0.6, abs=0.06)  # THEORY.md §3.4: sliding max overestimates by 0.02-0.04
        assert m.attrs["window_min"] == pytest.approx(1e-7, rel=0.2)
    sp_truth = dma.relaxation_spectrum(material().assign_attrs(frequency_min=1e-2, frequency_max=1e9))
    assert float(dma.spectrum_slope(sp_truth, window=(1e-7, 1e-4))) == pytest.approx(0.62, abs=0.03)
    # default window: from one decade above the maximum to the knee, where the true spectrum is steeper
    # than its nominal m = 0.6.  The truth there: the log-log slope of the material's own Prony strengths
    # (spectrum H_i = g_i / d ln tau on a uniform log grid) over the steepest decade the estimate reports;
    # the sliding maximum overestimates it by 0.02-0.04 (THEORY.md §3.4)
    m_default = dma.spectrum_slope(sp_truth)
    lo, hi = m_default.attrs["steepest_window"]
    mat = material()
    tau, g = mat.relaxation_time.values, mat.relaxation_strength.values
    inside = (tau >= lo * (1 - 1e-9)) & (tau <= hi * (1 + 1e-9))
    truth = -np.polyfit(np.log(tau[inside]), np.log(g[inside]), 1)[0]
    assert inside.sum() >= 10 and truth > 0.6          # the knee steepens the flank (0.68 here)
    assert float(m_default) == pytest.approx(truth, abs=0.04)
    assert float(m_default) >= truth - 0.005            # a sliding maximum does not underestimate
    assert m_default.attrs["window_end"] == "knee" and not bool(m_default.outside_range)


def test_adhesion_exponent():
    n = dma.adhesion_exponent(xr.DataArray([0.0, 0.714, 1.0], dims="filler"))
    np.testing.assert_allclose(n, [0.5, (1 - 0.714) / (2 - 0.714), 0.0])
    assert n.attrs["units"] == "1" and n.name == "n"


def test_spectrum_vectorised_over_filler():
    rep = dma.synthetic_compound(xr.DataArray([300.0, 30.0], dims="filler", coords={"filler": [0.0, 80.0]}),
                                 xr.DataArray([0.7, 0.4], dims="filler"))
    rep = rep.assign_attrs(frequency_min=1e-2, frequency_max=1e9)
    sp = dma.relaxation_spectrum(rep)
    m = dma.spectrum_slope(sp, window=(1e-7, 1e-4))
    assert m.dims == ("filler",)
    assert float(m.sel(filler=0.0)) > float(m.sel(filler=80.0))  # THEORY.md §14: m falls with filler


def test_virtual_lab_flank_slopes_follow_table3():
    """The chapter's route (THEORY.md §14): horizontal factors from the unfilled compound, shared by the
    filled ones, which get vertical factors on top.  The filled compounds' flat loss curves make a free
    horizontal-plus-vertical shift of each one ill-posed (a power law shifted sideways is a power law
    shifted up), which is why the chapter took S0K's factors; per compound they drift by up to 0.13 decade."""
    from fricxr import datasets

    lab = datasets.load("virtual_lab_dma")
    table = datasets.load("busse2010_materials")
    base = dma.shift_factors(lab.isel(filler=0)[["storage_modulus", "loss_modulus"]], 20.0, vertical=False)
    assert float(np.sqrt(((base.log_aT - lab.true_log_aT) ** 2).mean())) < 0.012   # measured 0.0086
    ms = []
    for f in lab.filler.values:
        sub = lab.sel(filler=f)[["storage_modulus", "loss_modulus"]]
        sh = dma.shift_factors(sub, 20.0, vertical=True, fixed=base["log_aT"].values)
        ms.append(float(dma.spectrum_slope(dma.relaxation_spectrum(dma.master_curve(sub, sh)))))
    ms = np.array(ms)
    # THEORY.md §3.4: the sliding-window maximum overestimates the flank slope slightly
    assert np.all(np.abs(ms - table.m.values) < 0.05)
    assert ms[0] > ms[2] > ms[3] > ms[4]  # THEORY.md §14: m falls with filler


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(-3, 3), min_size=3, max_size=40), st.sampled_from([None, 0.5, 1.0, 2.5]),
       st.sampled_from([None, 0.0, 1.5]))
def test_find_peaks_matches_scipy(values, prominence, height):
    """Our peak finder (used to avoid importing scipy.signal) agrees with scipy's, plateaus and ties included."""
    from scipy.signal import find_peaks as scipy_find_peaks

    from fricxr.dma.common import find_peaks

    y = np.asarray(values, dtype=float)
    expected, _ = scipy_find_peaks(y, prominence=prominence, height=height)
    np.testing.assert_array_equal(find_peaks(y, prominence=prominence, height=height), expected)
    padded = np.r_[-np.inf, y, -np.inf]
    np.testing.assert_array_equal(find_peaks(padded, prominence=prominence),
                                  scipy_find_peaks(padded, prominence=prominence)[0])
