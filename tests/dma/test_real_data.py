"""Real DMA data: the Eplexor set (vs the Eplexor software's shift list) and the TA ARES-G2 set."""

import warnings

import numpy as np
import pytest

import fricxr.dma as dma
from fricxr.errors import DataQualityWarning

from fricxr.dma import unshift

from ._data import ARES, EPLEXOR

io = pytest.importorskip("fricxr.io")
pytestmark = pytest.mark.filterwarnings("ignore::fricxr.errors.FitWarning")


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


@pytest.fixture(scope="module")
def eplexor(external):
    path = external / EPLEXOR / "examples" / "freq_Eplexor_master.xls"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        master = io.read_master_curve(path)
        ref = io.read_shift_table(path)
    # the master holds every isotherm point at f_red = a_T f with f on the 0.1-100 Hz grid
    sweeps = unshift(master, ref, np.logspace(-1, 2, 10))
    return sweeps, ref


def test_eplexor_shifts_match_the_eplexor_software(eplexor):
    sweeps, ref = eplexor
    assert int(sweeps.storage_modulus.isnull().sum()) == 0  # every master point found its isotherm
    sh = dma.shift_factors(sweeps, 25.0, quantities=("storage",))  # the Eplexor software shifts E'
    err = rms(sh.log_aT, ref.log_aT)
    print(f"Eplexor: rms(fricxr - Eplexor shift list) = {err:.3f} decades over {sh.sizes['temperature']} isotherms")
    assert err < 0.3
    # monotonic (colder is slower) except on the flat rubbery plateau above 80 degC
    assert np.all(np.diff(sh.log_aT.sel(temperature=slice(None, 80)).values) < 0)
    fit = dma.fit_wlf(sh)
    ref_fit = dma.fit_wlf(ref)
    print(f"Eplexor WLF at 25 degC: fricxr C1={float(fit.C1):.2f}, C2={float(fit.C2):.1f} K; same fit of the "
          f"software's shift list C1={float(ref_fit.C1):.2f}, C2={float(ref_fit.C2):.1f} K; software's own "
          f"C1={ref.attrs['wlf_C1']}, C2={ref.attrs['wlf_C2']} K")
    # the WLF law of our shifts reproduces the software's WLF law within 0.5 decades over -50..100 degC
    t = sh.temperature.values
    ours = dma.wlf_log_aT(t, float(fit.C1), float(fit.C2), 25.0)
    theirs = dma.wlf_log_aT(t, ref.attrs["wlf_C1"], ref.attrs["wlf_C2"], 25.0)
    assert rms(ours, theirs) < 0.5


def test_eplexor_master_curve_is_smooth(eplexor):
    sweeps, ref = eplexor
    sh = dma.shift_factors(sweeps, 25.0, quantities=("storage",))
    m = dma.master_curve(sweeps, sh)
    rep = dma.fit_prony(m)
    assert rep.attrs["fit_rms_log"] < 0.1
    assert m.attrs["deformation"] == "tensile"


@pytest.fixture(scope="module")
def ares(external):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        return io.read_dma(external / ARES)


def test_ares_master_curve_through_the_glass_transition(ares):
    sh = dma.shift_factors(ares, 20.0)
    assert np.all(sh.shift_flag.values == 0)
    assert np.all(np.diff(sh.log_aT.values) < 0)
    assert float(sh.overlap_residual.max()) < 0.1
    m = dma.master_curve(ares, sh)
    decades = np.log10(m.frequency.values[-1] / m.frequency.values[0])
    assert decades > 12
    rep = dma.fit_prony(m)
    print(f"ARES: master over {decades:.1f} decades, Prony rms misfit {rep.attrs['fit_rms_log']:.4f} decades, "
          f"max overlap residual {float(sh.overlap_residual.max()):.3f}")
    assert rep.attrs["fit_rms_log"] < 0.03
    # through the glass transition: G' spans > 4 decades, tan delta has an interior maximum near 1.2
    g = m.storage_modulus.values
    assert np.log10(np.nanmax(g) / np.nanmin(g)) > 4
    td = m.tan_delta.values
    k = int(np.nanargmax(td))
    assert 0 < k < td.size - 1 and 1.0 < td[k] < 1.5
    fit = dma.fit_wlf(sh, temperature_range=(0, None))
    assert 0 < float(fit.C1) < 50 and float(fit.C2) > 0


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
