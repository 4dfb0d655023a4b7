"""Property and fuzz tests of fit (issue 12): random physical parameters and random junk inputs."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fricxr import constructors, schema
from fricxr.errors import FitError, FricxrError, ModelError
from fricxr.friction import fitting as F

P0 = 12.3e3
V = np.logspace(-6, 0, 16)
MU1 = 0.1 * (V / 1e-3) ** 0.15
AC = 2e-3 * (V / 1e-3) ** -0.1
BASIS = xr.Dataset({"mu_hys": ("velocity", MU1), "contact_area_ratio": ("velocity", AC)}, coords={"velocity": V})

physical = st.fixed_dictionaries({
    "b": st.floats(1.5, 50.0), "tau0": st.floats(1e3, 3e5), "log10_vc": st.floats(-5.0, -1.0),
    "modulus_ratio": st.floats(20.0, 1000.0), "n": st.floats(0.15, 0.5), "noise": st.sampled_from([0.0, 0.02]),
    "dry_only": st.booleans(), "seed": st.integers(0, 2 ** 16),
})


def _measurement(p):
    vc = 10.0 ** p["log10_vc"]
    dry = F.friction_model(V, MU1, AC, p["b"], p["tau0"], vc, p["modulus_ratio"], p["n"], P0)[0]
    mu = np.stack([p["b"] * MU1, dry]) * (1 + p["noise"] * np.random.default_rng(p["seed"]).standard_normal((2, V.size)))
    ds = constructors.friction_dataset(V, mu, dims=("condition", "velocity"), coords={"condition": ["wet", "dry"]})
    return ds.sel(condition=["dry"]) if p["dry_only"] else ds


def check_physical(p):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = F.fit(_measurement(p), pressure=P0, basis=BASIS, modulus_ratio=p["modulus_ratio"], n=p["n"])
    flag = int(out["fit_flag"].sel(condition="dry"))
    names = ("b", "tau0", "vc")
    if flag & F.FATAL_FLAGS:
        assert all(np.isnan(float(out[k])) for k in ("tau0", "vc"))
        assert str(out["fit_message"].sel(condition="dry").values)
        return
    values = [float(out[k]) for k in names]
    assert all(np.isfinite(values)) and all(x > 0 for x in values)
    assert np.all(np.isfinite(out["mu_simulated"].sel(condition="dry")))
    if flag == 0 and p["noise"] == 0:  # a clean fit of exact data is the truth
        truth = (p["b"], p["tau0"], 10.0 ** p["log10_vc"])
        np.testing.assert_allclose(values, truth, rtol=1e-7)   # achieved <= 3.4e-12 over 150 clean fits
    if flag == 0:
        assert str(out["fit_message"].sel(condition="dry").values) == ""


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(physical)
def test_fuzz_physical_parameters(p):
    check_physical(p)


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(physical)
def test_fuzz_physical_parameters_slow(p):
    check_physical(p)


GOOD = _measurement({"b": 7.0, "tau0": 15e3, "log10_vc": -2.7, "modulus_ratio": 400.0, "n": 0.3, "noise": 0.0,
                     "dry_only": False, "seed": 0})
junk_number = st.sampled_from([-1.0, 0.0, np.nan, np.inf, -np.inf, "x", None, [1.0, -2.0], object()])
junk_pair = st.sampled_from([(1.0, 0.1), (np.nan, 1.0), (0.0, 1.0), (-1.0, 1.0), "ab", (1.0,), (1.0, np.inf), None, 3])


def junk_measurement():
    v = GOOD["velocity"].values
    mu = GOOD["mu"]
    return st.sampled_from([
        None, 3.0, np.ones(5), xr.Dataset(), GOOD.drop_vars("condition"), GOOD.rename(mu="friction"),
        GOOD.assign(mu=-mu), GOOD.assign(mu=mu * np.inf), GOOD.assign(mu=mu * np.nan),
        GOOD.isel(velocity=slice(0, 0)), GOOD.isel(velocity=slice(0, 2)),
        GOOD.assign_coords(velocity=np.r_[v[:-1], v[0]]), GOOD.assign_coords(velocity=-v),
        GOOD.assign_coords(velocity=("velocity", v, {"units": "furlong/fortnight"})),
        GOOD.assign_coords(velocity=("velocity", v, {"units": "kg"})),
        GOOD.assign_coords(condition=["wet", "wet"]), GOOD.assign_coords(condition=["dry", "icy"]),
        GOOD.expand_dims(filler=[1.0, 2.0]), GOOD.assign(mu=mu.astype(complex)),
    ])


junk = st.fixed_dictionaries({}, optional={
    "measured": junk_measurement(), "b": junk_number, "pressure": junk_number, "modulus_ratio": junk_number,
    "n": st.sampled_from([0.0, 0.7, -0.2, np.nan, "n"]), "weights": junk_number,
    "vc_bounds": junk_pair, "b_range": junk_pair, "residual": st.sampled_from(["squared", 3, None]),
    "grid_per_decade": st.sampled_from([0, -1, np.nan, "many", 10 ** 9]), "min_signal": st.sampled_from([-1.0, np.nan]),
    "band": st.sampled_from([1.5, -0.1, 0.0, "x"]), "velocity_range": st.sampled_from([(1.0,), "a", (2.0, 1.0), 5]),
    "condition": st.sampled_from(["icy", 3, ["wet", "icy"]]), "errors": st.sampled_from(["ignore", 1]),
    "basis": st.sampled_from([xr.Dataset(), BASIS.isel(velocity=slice(0, 3)), BASIS.rename(mu_hys="x"), 3]),
})


def check_junk(kw):
    kw = dict(kw)
    measured = kw.pop("measured", GOOD)
    args = {"pressure": P0, "basis": BASIS, "modulus_ratio": 400.0, "n": 0.3, **kw}
    if args.get("pressure") is None:
        args["pressure"] = P0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out = F.fit(measured, **args)
        except FricxrError as exc:
            assert str(exc)
            return
    # accepted: never a silent NaN or a silently implausible value — a NaN or out-of-range parameter carries a flag
    assert isinstance(out, xr.Dataset) and "fit_flag" in out
    clean = np.asarray(out["fit_flag"].values == 0)
    for name in ("b", "tau0", "vc"):
        value = xr.broadcast(out[name], out["fit_flag"])[0].transpose(*out["fit_flag"].dims).values
        dry_only_param = name != "b"
        rows = np.asarray([str(c) == "dry" for c in out["condition"].values]) if dry_only_param else True
        rows = np.broadcast_to(np.reshape(rows, (-1,) + (1,) * (clean.ndim - 1)) if clean.ndim else rows, clean.shape)
        assert np.all(np.isfinite(value) | ~clean | ~rows), (name, kw)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(junk)
def test_fuzz_junk_inputs_raise_fricxr_errors_only(kw):
    check_junk(kw)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(junk)
def test_fuzz_junk_inputs_slow(kw):
    check_junk(kw)


def test_unphysical_parameters_are_model_errors():
    for bad in (-1.0, 0.0, np.nan, np.inf):
        with pytest.raises(ModelError, match=r"fit: b (=|contains) .*excitation-depth factor"):
            F.fit(GOOD, pressure=P0, basis=BASIS, modulus_ratio=400.0, n=0.3, b=bad)
    with pytest.raises(ModelError, match=r"fit: n = 0\.7 is outside .*adhesion exponent"):
        F.fit(GOOD, pressure=P0, basis=BASIS, modulus_ratio=400.0, n=0.7)
    with pytest.raises(ModelError, match="modulus_ratio"):
        F.fit(GOOD, pressure=P0, basis=BASIS, modulus_ratio=-3.0, n=0.3)
    with pytest.raises(FitError, match="pressure"):
        F.fit(GOOD, pressure=np.nan, basis=BASIS, modulus_ratio=400.0, n=0.3)


def test_negative_weights_name_the_weights():
    with pytest.raises(FitError, match="weights") as info:
        F.fit(GOOD, pressure=P0, basis=BASIS, modulus_ratio=400.0, n=0.3, weights=-1.0)
    assert "velocity range" not in str(info.value)


def test_zero_data_points_dropped_are_flagged():
    mu = GOOD["mu"].copy()
    mu[1, 3] = 0.0
    with pytest.warns(Warning, match="mu <= 0"):
        out = F.fit(GOOD.assign(mu=mu), pressure=P0, basis=BASIS, modulus_ratio=400.0, n=0.3)
    assert int(out["fit_flag"].sel(condition="dry")) & F.FLAG_NONPOSITIVE_DATA


def test_data_that_do_not_constrain_a_parameter_are_flagged():
    """Dry friction equal to the wet one (sign-reversed adhesion signal): no success reported."""
    flat = GOOD.copy()
    flat["mu"] = xr.concat([GOOD["mu"].sel(condition="wet")] * 2, dim="condition").assign_coords(
        condition=["wet", "dry"]) * xr.DataArray([1.0, 0.9], dims="condition", coords={"condition": ["wet", "dry"]})
    with pytest.warns(Warning, match="adhesion"):
        out = F.fit(flat, pressure=P0, basis=BASIS, modulus_ratio=400.0, n=0.3)
    assert int(out["fit_flag"].sel(condition="dry")) & F.FLAG_NO_ADHESION_SIGNAL
    assert np.isnan(float(out["tau0"]))
