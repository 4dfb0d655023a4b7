"""fit_wlf / fit_arrhenius on exact laws, ranges, conversions."""

import numpy as np
import pytest
import xarray as xr

import fricxr.dma as dma
from fricxr.dma.laws import arrhenius_log, wlf_log_aT
from fricxr.errors import FitError


def table(t, la, tref):
    ds = xr.Dataset({"log_aT": ("temperature", la)}, coords={"temperature": ("temperature", t, {"units": "degC"})},
                    attrs={"reference_temperature": tref})
    return ds


def test_fit_wlf_recovers_chapter_constants_and_signed_form():
    t = np.linspace(-40, 60, 21)
    fit = dma.fit_wlf(table(t, wlf_log_aT(t, 3.85, 91.2, 20.0), 20.0))
    assert float(fit.C1) == pytest.approx(3.85, rel=1e-6)
    assert float(fit.C2) == pytest.approx(91.2, rel=1e-6)
    assert float(fit.C1_signed) == pytest.approx(-3.85, rel=1e-6)
    assert fit.C2.attrs["units"] == "K"
    np.testing.assert_allclose(dma.wlf_shifts([40.0, 0.0, -45.0], fit), [-0.6924, 1.0815, 9.5515], atol=1e-4)


def test_fit_wlf_temperature_range_and_too_few():
    t = np.linspace(-80, 60, 29)
    la = np.where(t > -40, wlf_log_aT(t, 3.85, 91.2, 20.0), np.nan)
    la[t <= -40] = wlf_log_aT(-40, 3.85, 91.2, 20.0) + arrhenius_log(t[t <= -40], 4000, -40)
    fit = dma.fit_wlf(table(t, la, 20.0), temperature_range=(-35, None))
    assert float(fit.C1) == pytest.approx(3.85, rel=1e-4)
    assert fit.attrs["temperature_min"] == pytest.approx(-35.0)
    with pytest.raises(FitError, match="only"):
        dma.fit_wlf(table(t, la, 20.0), temperature_range=(55, 60))
    arr = dma.fit_arrhenius(table(t, la, 20.0), temperature_range=(None, -40))
    assert float(arr.slope) == pytest.approx(4000, rel=1e-6)
    assert arr.activation_energy.attrs["units"] == "J/mol"
