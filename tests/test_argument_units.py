"""Every argument that has a unit converts it (issue 21, item 2): each public unit-bearing argument given in
a non-SI unit — a scalar DataArray with ``attrs["units"]``, a DataArray over a dim, or a pint-style string —
gives the same result as the SI number.  The audit table in docs/CONVENTIONS.md lists these tests.
"""

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import schema
from fricxr.datasets import load
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import FricxrError, ModelError
from fricxr.friction import fitting as F


def q(value, unit):
    """A labelled scalar."""
    return xr.DataArray(value, attrs={"units": unit})


@pytest.fixture(scope="module")
def sweeps():
    return load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]


@pytest.fixture(scope="module")
def shifts(sweeps):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fricxr.dma.shift_factors(sweeps, 20.0)


@pytest.fixture(scope="module")
def material():
    return synthetic_compound(450.0, 0.6, 1.2e6)


@pytest.fixture(scope="module")
def granite():
    return load("busse2010_surfaces").sel(substrate="granite")


@pytest.fixture(scope="module")
def profile():
    return fricxr.surface.synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, n=2 ** 14, dx=5e-6, seed=3)


@pytest.fixture(scope="module")
def road_psd():
    return fricxr.surface.bifractal_psd(load("busse2010_surfaces").sel(substrate="granite"), np.logspace(2, 6, 41))


def same(a, b, rtol=1e-9):
    """Two results agree in every float variable and coordinate."""
    if isinstance(a, xr.DataArray):
        a, b = a.to_dataset(name="_"), b.to_dataset(name="_")
    for k in list(a.data_vars) + list(a.coords):
        if a[k].dtype.kind == "f":
            np.testing.assert_allclose(a[k].values, b[k].values, rtol=rtol, atol=1e-12, err_msg=k)


def quiet(f, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*args, **kw)


# ----------------------------------------------------------------------------------------- dma

@pytest.mark.parametrize("tref", [q(68.0, "degF"), "293.15 K", q(293.15, "K")])
def test_shift_factors_reference_temperature(sweeps, shifts, tref):
    got = quiet(fricxr.dma.shift_factors, sweeps, tref)
    np.testing.assert_allclose(got["log_aT"].values, shifts["log_aT"].values, atol=1e-9)
    assert got.attrs["reference_temperature"] == pytest.approx(20.0, abs=1e-9)


def test_shift_factors_temperature_coordinate_in_kelvin(sweeps, shifts):
    sw = sweeps.assign_coords(temperature=("temperature", sweeps.temperature.values + 273.15, {"units": "K"}))
    np.testing.assert_allclose(quiet(fricxr.dma.shift_factors, sw, "293.15 K")["log_aT"].values,
                               shifts["log_aT"].values, atol=1e-9)


def test_shift_factors_string_temperature_coordinate_is_a_fricxr_error(sweeps):
    sw = sweeps.assign_coords(temperature=("temperature", sweeps.temperature.values.astype(str),
                                           {"units": "degC"}))
    with pytest.raises(FricxrError, match="temperature"):
        fricxr.dma.shift_factors(sw, 20.0)


@pytest.mark.parametrize("tref", ["303.15 K", q(86.0, "degF")])
def test_rereference_reference_temperature(shifts, tref):
    same(fricxr.dma.rereference(shifts, tref), fricxr.dma.rereference(shifts, 30.0), rtol=1e-7)


@pytest.mark.parametrize("rng", [("273.15 K", "333.15 K"), (q(31.0, "degF"), q(141.0, "degF"))])
def test_fit_wlf_temperature_range_and_reference(shifts, rng):
    ref = quiet(fricxr.dma.fit_wlf, shifts, temperature_range=(0.0, 60.0), reference_temperature=20.0)
    got = quiet(fricxr.dma.fit_wlf, shifts, temperature_range=rng, reference_temperature="293.15 K")
    for k in ("C1", "C2"):
        assert float(got[k]) == pytest.approx(float(ref[k]), rel=1e-6)


def test_fit_arrhenius_temperature_range(shifts):
    ref = quiet(fricxr.dma.fit_arrhenius, shifts, temperature_range=(20.0, 80.0))
    got = quiet(fricxr.dma.fit_arrhenius, shifts, temperature_range=("293.15 K", "353.15 K"))
    same(got, ref, rtol=1e-7)


def test_wlf_shifts_temperature(shifts):
    fit = quiet(fricxr.dma.fit_wlf, shifts)
    t = xr.DataArray([293.15, 313.15], dims="temperature", coords={"temperature": ("temperature", [293.15, 313.15])},
                     attrs={"units": "K"})
    np.testing.assert_allclose(fricxr.dma.wlf_shifts(t, fit).values, fricxr.dma.wlf_shifts([20.0, 40.0], fit).values,
                               rtol=1e-9)
    np.testing.assert_allclose(fricxr.dma.wlf_shifts(["293.15 K"], fit).values,
                               fricxr.dma.wlf_shifts([20.0], fit).values, rtol=1e-9)


@pytest.mark.parametrize("kw", [dict(equilibrium_modulus=q(1.2, "MPa")), dict(equilibrium_modulus="1.2 MPa"),
                                dict(reference_temperature="293.15 K"), dict(tau_range=("1e-10 ms", "1e14 ms"))])
def test_synthetic_compound_units(material, kw):
    same(synthetic_compound(450.0, 0.6, **{"equilibrium_modulus": 1.2e6, **kw}), material)


# ----------------------------------------------------------------------------------------- surface

@pytest.mark.parametrize("lags", [xr.DataArray([0.01, 0.02], dims="lag", attrs={"units": "mm"}),
                                  ["10 um", "20 um"], q(0.01, "mm")])
def test_hdc_lags(profile, lags):
    ref = fricxr.surface.hdc(profile, lags=[1e-5, 2e-5] if np.size(lags) == 2 else [1e-5])
    same(fricxr.surface.hdc(profile, lags=lags), ref)


@pytest.mark.parametrize("kw", [dict(lag_min="0.01 mm", lag_max=q(2.0, "mm")), dict(lag_min=q(10.0, "um"))])
def test_fit_bifractal_lag_range(profile, kw):
    h = fricxr.surface.hdc(profile)
    si = {k: float(fricxr.quantity.magnitude(v, "m")) for k, v in kw.items()}
    same(quiet(fricxr.surface.fit_bifractal, h, **kw), quiet(fricxr.surface.fit_bifractal, h, **si), rtol=1e-7)


def test_fit_psd_wavenumber_range(road_psd):
    ref = quiet(fricxr.surface.fit_psd, road_psd, q_min=1e3, q_max=1e5)
    same(quiet(fricxr.surface.fit_psd, road_psd, q_min="1/mm", q_max=q(100.0, "1/mm")), ref, rtol=1e-7)


def test_bifractal_psd_wavenumber(granite, road_psd):
    qs = xr.DataArray(np.logspace(-1, 3, 41), dims="wavenumber", attrs={"units": "1/mm"})
    same(fricxr.surface.bifractal_psd(granite, qs), road_psd)


def test_to_velocity_frame_velocity_and_xi_par(profile):
    spec = fricxr.surface.psd(profile)
    same(fricxr.surface.to_velocity_frame(spec, "1 mm/s", q(2.49, "mm")),
         fricxr.surface.to_velocity_frame(spec, 1e-3, 2.49e-3))


def test_descriptor_lengths_in_mm(material, granite):
    mm = granite.copy()
    for k in ("xi_perp", "xi_par", "lambda2"):
        mm[k] = (granite[k] * 1e3).assign_attrs(units="mm")
    v = np.array([1e-3])
    same(quiet(fricxr.friction.simulate, material, mm, v, 12.3e3, b=7.0, temperature=20.0),
         quiet(fricxr.friction.simulate, material, granite, v, 12.3e3, b=7.0, temperature=20.0))


# ----------------------------------------------------------------------------------------- friction

SIM_SI = dict(velocity=np.array([1e-3]), pressure=12.3e3, b=7.0, tau0=2e4, vc=1e-3, n=0.3, temperature=40.0)


@pytest.mark.parametrize("name, value", [
    ("velocity", xr.DataArray([1.0], dims="velocity", attrs={"units": "mm/s"})),
    ("velocity", ["3.6 m/h"]),
    ("pressure", "12.3 kPa"), ("pressure", q(0.123, "bar")),
    ("tau0", "20 kPa"), ("tau0", q(0.02, "MPa")),
    ("vc", "1 mm/s"), ("vc", q(3.6, "m/h")),
    ("temperature", "313.15 K"), ("temperature", q(104.0, "degF")),
    ("b", q(700.0, "percent")),
])
def test_simulate_argument_units(material, granite, name, value):
    ref = quiet(fricxr.friction.simulate, material, granite, **SIM_SI)
    got = quiet(fricxr.friction.simulate, material, granite, **{**SIM_SI, name: value})
    np.testing.assert_allclose(got["mu"].values.ravel(), ref["mu"].values.ravel(), rtol=1e-10)


PERSSON_SI = dict(velocity=np.array([1e-3]), pressure=0.3e6, temperature=20.0, q0=1e3, q1=1e5)


@pytest.mark.parametrize("name, value", [
    ("q0", "1/mm"), ("q0", q(1.0, "1/mm")), ("q1", "100 1/mm"), ("q1", q(0.1, "1/um")),
    ("pressure", "0.3 MPa"), ("velocity", xr.DataArray([1.0], dims="velocity", attrs={"units": "mm/s"})),
    ("temperature", "293.15 K"),
])
def test_persson_argument_units(material, road_psd, name, value):
    ref = quiet(fricxr.friction.persson, material, road_psd, **PERSSON_SI)
    got = quiet(fricxr.friction.persson, material, road_psd, **{**PERSSON_SI, name: value})
    np.testing.assert_allclose(got["mu_visc"].values.ravel(), ref["mu_visc"].values.ravel(), rtol=1e-10)


@pytest.mark.parametrize("q1", [[1e5, 1e6], np.array([1e5, 1e6]), "fast"])
def test_persson_q1_that_is_not_one_number_is_a_model_error(material, road_psd, q1):
    with pytest.raises(ModelError, match="q1"):
        fricxr.friction.persson(material, road_psd, [1e-3], 0.3e6, temperature=20.0, q1=q1)


def test_compare_theories_velocities(material, granite, road_psd):
    v = np.logspace(-4, -2, 5)
    dik = quiet(fricxr.friction.simulate, material, granite, v, 0.3e6, b=7.0, temperature=20.0)
    per = quiet(fricxr.friction.persson, material, road_psd, v, 0.3e6, temperature=20.0)
    vel = xr.DataArray([0.1, 1.0], dims="velocity", attrs={"units": "mm/s"})
    same(fricxr.friction.compare_theories(dik, per, vel), fricxr.friction.compare_theories(dik, per, [1e-4, 1e-3]))


def test_resolve_material_temperature(material):
    same(quiet(fricxr.friction.resolve_material, material, "313.15 K"),
         quiet(fricxr.friction.resolve_material, material, 40.0))


# ----------------------------------------------------------------------------------------- fit

V = np.logspace(-6, 0, 25)
MU1, AC = 0.1 * (V / 1e-3) ** 0.15, 2e-3 * (V / 1e-3) ** -0.1
BASIS = xr.Dataset({"mu_hys": ("velocity", MU1), "contact_area_ratio": ("velocity", AC)}, coords={"velocity": V})
DRY = fricxr.constructors.friction_dataset(V, F.friction_model(V, MU1, AC, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0][None],
                      dims=("condition", "velocity"), coords={"condition": ["dry"]})
FIT_SI = dict(pressure=12.3e3, basis=BASIS, modulus_ratio=400.0, n=0.3, velocity_range=(1e-5, None),
              vc_bounds=(1e-9, 1.0))


@pytest.mark.parametrize("name, value", [
    ("pressure", "12.3 kPa"), ("pressure", q(12.3, "kPa")),
    ("velocity_range", ("10 um/s", None)), ("velocity_range", (q(0.01, "mm/s"), None)),
    ("vc_bounds", ("1e-6 mm/s", "1000 mm/s")), ("vc_bounds", (q(1e-6, "mm/s"), q(3.6, "km/h"))),
])
def test_fit_argument_units(name, value):
    ref = quiet(F.fit, DRY, **FIT_SI)
    got = quiet(F.fit, DRY, **{**FIT_SI, name: value})
    for k in ("b", "tau0", "vc"):
        assert float(got[k]) == pytest.approx(float(ref[k]), rel=1e-7), k


def test_fit_velocity_coordinate_in_mm_per_s():
    mm = DRY.assign_coords(velocity=("velocity", V * 1e3, {"units": "mm/s"}))
    got = quiet(F.fit, mm, pressure=12.3e3, basis=BASIS, modulus_ratio=400.0, n=0.3)
    assert float(got["b"]) == pytest.approx(7.0, rel=1e-6) and float(got["vc"]) == pytest.approx(2e-3, rel=1e-5)


@pytest.mark.parametrize("tref", ["293.15 K", q(68.0, "degF")])
def test_friction_master_curve_reference_temperature(tref):
    v = np.logspace(-4, -1, 4)
    mu = fricxr.constructors.friction_dataset(v, np.ones((2, 4)), dims=("temperature", "velocity"), coords={"temperature": [20.0, 40.0]})
    tab = xr.Dataset({"log_aT": ("temperature", [0.0, -2.5], {"units": "1"})},
                     coords={"temperature": ("temperature", [20.0, 40.0], {"units": "degC"})},
                     attrs={"reference_temperature": 20.0})
    same(fricxr.friction.friction_master_curve(mu, tab, tref), fricxr.friction.friction_master_curve(mu, tab, 20.0))


# ----------------------------------------------------------------------------------------- the one check

@pytest.mark.parametrize("name, value, expected", [
    ("reference_temperature", q(50.0, "degF"), 10.0), ("pressure", "12.3 kPa", 12300.0),
    ("wavenumber", "1/mm", 1000.0), ("lag", q(0.01, "mm"), 1e-5), ("velocity", "3.6 km/h", 1.0),
    ("xi_par", "2.49 mm", 2.49e-3), ("relaxation_time", "5 ms", 5e-3), ("storage_modulus", "1 GPa", 1e9),
])
def test_check_parameter_converts(name, value, expected):
    assert schema.check_parameter(name, value, scalar=True) == pytest.approx(expected, rel=1e-12)


def test_check_parameter_refuses_a_unit_of_the_wrong_kind():
    with pytest.raises(FricxrError, match="pressure"):
        schema.check_parameter("pressure", "12 mm/s")


@pytest.mark.parametrize("kw, si", [(dict(lambda_floor="1 nm", resolution="1 um"), dict(lambda_floor=1e-9, resolution=1e-6)),
                                    (dict(lambda_floor=q(1e-3, "um")), dict(lambda_floor=1e-9)),
                                    (dict(sample_thickness="1 nm", nominal_area="25 mm^2", closure="persson"),
                                     dict(sample_thickness=1e-9, nominal_area=2.5e-5, closure="persson"))])
def test_simulate_length_options(material, granite, kw, si):
    got = quiet(fricxr.friction.simulate, material, granite, [1e-3], 12.3e3, b=7.0, temperature=20.0, **kw)
    ref = quiet(fricxr.friction.simulate, material, granite, [1e-3], 12.3e3, b=7.0, temperature=20.0, **si)
    same(got, ref)
    for key in ("lambda_floor", "sample_thickness"):
        if key in si:
            assert got.attrs[key] == si[key]
    if "nominal_area" in si:   # the thin sample and the small area set both flags: the lengths arrived in SI
        assert bool(got.flag_excitation_depth.all()) and bool(got.flag_gap_mean_field_limit.all())
