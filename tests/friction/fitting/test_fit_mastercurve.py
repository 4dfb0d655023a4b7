"""Friction master curves (issue 11): mu(v) at several temperatures shifted with the DMA's a_T."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
from fricxr.errors import FitError
from fricxr.friction import friction_master_curve

T_REF = 20.0
TEMPS = [0.0, 20.0, 40.0]


def wlf(t, c1=8.86, c2=101.6, t_ref=T_REF):
    return -c1 * (np.asarray(t) - t_ref) / (c2 + np.asarray(t) - t_ref)


def mu_ref(v):
    """One friction curve at the reference temperature: an adhesion peak near 1 mm/s on a rising background."""
    x = np.log10(v)
    return 0.6 + 0.8 * np.exp(-0.5 * ((x + 3.0) / 1.2) ** 2) + 0.05 * x


def shift_table(temps=np.arange(-10.0, 61.0, 5.0)):
    return xr.Dataset({"log_aT": ("temperature", wlf(temps), {"units": "1"})},
                      coords={"temperature": ("temperature", temps, {"units": "degC"})},
                      attrs={"reference_temperature": T_REF})


def measured(v=np.logspace(-5, -1, 9)):
    """mu(T, v) = mu_ref(a_T v), at three temperatures, from the one reference curve."""
    mu = np.stack([mu_ref(10.0 ** wlf(t) * v) for t in TEMPS])
    return constructors.friction_dataset(v, mu, dims=("temperature", "velocity"), coords={"temperature": TEMPS})


def test_three_temperatures_collapse_onto_the_reference_curve():
    mc = friction_master_curve(measured(), shift_table())
    assert mc.sizes["velocity"] == 27 and np.all(np.diff(mc["velocity"].values) > 0)
    np.testing.assert_allclose(mc["mu"].values, mu_ref(mc["velocity"].values), rtol=1e-12)
    # each point keeps where it came from
    for t in TEMPS:
        pts = mc.where(mc["source_temperature"] == t, drop=True)
        np.testing.assert_allclose(pts["velocity"], pts["measured_velocity"] * 10.0 ** wlf(t), rtol=1e-12)
    assert mc.attrs["reference_temperature"] == T_REF
    assert mc["source_temperature"].attrs["units"] == "degC" and mc["velocity"].attrs["units"] == "m/s"
    # 0 degC is slower-equivalent: its reduced velocities lie above the measured ones (a_T > 1)
    cold = mc.where(mc["source_temperature"] == 0.0, drop=True)
    assert np.all(cold["velocity"] > cold["measured_velocity"])


def test_log_aT_interpolated_between_table_temperatures():
    """A coarse table (every 20 K): log_aT between the isotherms from the DMA's spline, close to the WLF truth."""
    coarse = shift_table(np.array([-10.0, 10.0, 30.0, 50.0]))
    mc = friction_master_curve(measured(), coarse)
    for t in TEMPS:
        got = float(mc["log_aT"].where(mc["source_temperature"] == t, drop=True)[0])
        assert got == pytest.approx(float(wlf(t)), abs=0.05)


def test_other_reference_temperature():
    mc = friction_master_curve(measured(), shift_table(), reference_temperature=40.0)
    # at 40 degC the 40 degC curve is unshifted
    hot = mc.where(mc["source_temperature"] == 40.0, drop=True)
    np.testing.assert_allclose(hot["velocity"], hot["measured_velocity"], rtol=1e-12)
    assert mc.attrs["reference_temperature"] == 40.0


def test_temperature_outside_the_shift_table_is_an_error():
    with pytest.raises(FitError, match="outside the shift table"):
        friction_master_curve(measured(), shift_table(np.array([10.0, 20.0, 30.0])))
    with pytest.raises(FitError, match="reference temperature"):
        friction_master_curve(measured(), shift_table(), reference_temperature=90.0)


def test_other_dims_are_kept_and_kelvin_converted():
    m = measured()
    both = xr.concat([m, m * 1.1], dim=xr.DataArray(["wet", "dry"], dims="condition", name="condition"))
    kelvin = both.assign_coords(temperature=("temperature", np.array(TEMPS) + 273.15, {"units": "K"}))
    mc = friction_master_curve(kelvin, shift_table())
    assert set(mc["mu"].dims) == {"condition", "velocity"}
    np.testing.assert_allclose(mc["mu"].sel(condition="dry"), 1.1 * mu_ref(mc["velocity"].values), rtol=1e-12)
    with pytest.raises(FitError, match="temperature"):
        friction_master_curve(m.isel(temperature=0, drop=True), shift_table())


def test_master_curve_plot_draws_each_temperature_at_its_reduced_velocity():
    import matplotlib

    matplotlib.use("Agg")
    from fricxr.plot.friction import friction_master_curve as plot_master_curve

    mc = friction_master_curve(measured(), shift_table())
    ax = plot_master_curve(mc)
    shifted_lines = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert [ln.get_label() for ln in shifted_lines] == ["0 °C", "20 °C", "40 °C"]
    for line, t in zip(shifted_lines, TEMPS):
        pts = mc.where(mc["source_temperature"] == t, drop=True)
        np.testing.assert_allclose(line.get_xdata(), pts["velocity"].values, rtol=1e-12)     # m/s, the CLI's unit
        np.testing.assert_allclose(line.get_ydata(), pts["mu"].values, rtol=1e-12)
    assert "reduced velocity" in ax.get_xlabel() and "20" in ax.get_xlabel()
