"""Careless inputs (issue 12): units converted, parameters checked, no raw exceptions,
degenerate fits flagged — for every public function of fricxr.surface."""

import numpy as np
import pytest
import xarray as xr

import fricxr.surface as S
from fricxr import schema
from fricxr.errors import FitError, FitWarning, ModelError, SchemaError, UnitError
from fricxr.surface.fit import ROUGHNESS_FIT_FLAGS


def line(h, *, hu="m", xu="m", dx=1e-6):
    h = np.asarray(h, float)
    return xr.Dataset({"height": ("x", h, {"units": hu})},
                      coords={"x": ("x", np.arange(h.size) * dx, {"units": xu})})


@pytest.fixture(scope="module")
def walk():
    return np.cumsum(np.random.default_rng(5).standard_normal(3000)) * 1e-6


@pytest.mark.parametrize(("unit", "factor"), [("mm", 1e3), ("um", 1e6), ("µm", 1e6), ("nm", 1e9)])
def test_length_units_give_the_si_results(walk, unit, factor):
    si = line(walk)
    other = line(walk * factor, hu=unit, xu=unit, dx=1e-6 * factor)
    a, b = S.level(si), S.level(other)
    assert b["height"].attrs["units"] == "m" and b["height"].attrs["original_units"] == unit
    np.testing.assert_allclose(b["height"].values, a["height"].values, rtol=1e-9, atol=1e-21)
    np.testing.assert_allclose(b["x"].values, a["x"].values, rtol=1e-12)
    ha, hb = S.hdc(a), S.hdc(b)
    np.testing.assert_allclose(hb["lag"].values, ha["lag"].values, rtol=1e-12)
    np.testing.assert_allclose(hb["hdc"].values, ha["hdc"].values, rtol=1e-9)
    assert float(S.rms_height(other)) == pytest.approx(float(S.rms_height(si)), rel=1e-12)
    assert float(S.height_distribution(other)["sigma_hd"]) == pytest.approx(float(np.std(walk)), rel=1e-12)
    fa, fb = S.fit_s_parameter(a), S.fit_s_parameter(b)
    assert float(fb["s"]) == pytest.approx(float(fa["s"]), rel=1e-10)


def test_hdc_in_other_units_fits_the_same(walk):
    lag = np.logspace(-6, -2, 40)
    truth = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6)
    c = S.bifractal_hdc(lag, **truth)
    si = xr.Dataset({"hdc": ("lag", c, {"units": "m^2"})}, coords={"lag": ("lag", lag, {"units": "m"})})
    mm = xr.Dataset({"hdc": ("lag", c * 1e12, {"units": "um^2"})}, coords={"lag": ("lag", lag * 1e3, {"units": "mm"})})
    a, b = S.fit_bifractal(si), S.fit_bifractal(mm)
    for k in truth:
        assert float(b[k]) == pytest.approx(float(a[k]), rel=1e-9)
        assert float(a[k]) == pytest.approx(truth[k], rel=1e-10)     # exact model data: the truth comes back


def test_wrong_units_name_the_variable(walk):
    with pytest.raises(UnitError, match="height"):
        S.hdc(line(walk, hu="Pa"))
    with pytest.raises(UnitError, match="'x'"):
        S.level(line(walk, xu="s"))


@pytest.mark.parametrize("case", ["all_nan", "constant", "three_points", "nan_x", "zero_dx", "repeated_x"])
def test_bad_profiles_raise_fricxr_errors(walk, case):
    p = {"all_nan": line(np.full(100, np.nan)),
         "constant": line(np.full(100, 2e-6)),
         "three_points": line(walk[:3]),
         "nan_x": line(walk).assign_coords(x=("x", np.r_[np.nan, np.arange(1, 3000) * 1e-6], {"units": "m"})),
         "zero_dx": line(walk).assign_coords(x=("x", np.zeros(3000), {"units": "m"})),
         "repeated_x": line(walk).assign_coords(x=("x", np.r_[0.0, np.arange(2999) * 1e-6], {"units": "m"}))}[case]
    funcs = [S.height_distribution, S.fit_s_parameter, S.summit_height_distribution]
    if case != "constant":   # a constant profile levels to zeros and has an HDC of zeros: valid results
        funcs += [S.level, S.rms_height, S.hdc]
    for f in funcs:
        with pytest.raises(SchemaError):
            f(p)
    if case == "constant":
        assert np.all(S.hdc(p)["hdc"].values == 0.0)
        with pytest.raises(FitError, match="usable"):
            S.fit_bifractal(S.hdc(p))


@pytest.mark.parametrize("kwargs", [dict(lags=[np.nan, 1e-5]), dict(lags=[]), dict(lags=[-1e-6]), dict(lags="every"),
                                    dict(per_decade=0), dict(per_decade=2.5), dict(max_fraction=np.nan),
                                    dict(max_fraction=1.5), dict(lags=[1.0])])
def test_hdc_options_are_checked(walk, kwargs):
    with pytest.raises((SchemaError, ModelError)):
        S.hdc(line(walk), **kwargs)


@pytest.mark.parametrize("z_max", [np.nan, np.inf, -np.inf, "top", "nansigma"])
def test_fit_s_never_succeeds_on_a_bad_z_max(walk, z_max):
    with pytest.raises((ModelError, SchemaError), match="z_max"):
        S.fit_s_parameter(line(walk), z_max=z_max)


@pytest.mark.parametrize("kwargs", [dict(bins=0), dict(bins=-3), dict(bins=[np.nan, 0.0, 1.0]), dict(s0=np.nan),
                                    dict(s0=-1.0), dict(min_height=np.nan), dict(min_height="low")])
def test_fit_s_options_are_checked(walk, kwargs):
    with pytest.raises((ModelError, SchemaError)):
        S.fit_s_parameter(line(walk), **kwargs)


def test_far_fixed_point_is_refused(walk):
    with pytest.raises(ModelError, match="near the surface"):
        S.fit_s_parameter(line(walk), z_max=1.0)                # 1 m above a µm surface: a unit slip
    fit = S.fit_s_parameter(line(walk), z_max="50sigma")        # far but allowed: s -> 1, a proper optimum
    assert float(fit["s"]) == pytest.approx(1.0, abs=0.01) and int(fit["roughness_flag"]) == 0


def test_degenerate_fits_are_flagged():
    import lmfit

    from fricxr.surface.fit import degenerate_flags

    def fit(data, dead=False):
        p = lmfit.Parameters()
        p.add("a", value=1.0, min=0.0, max=10.0)
        if dead:
            p.add("b", value=1.0)                               # does not enter the model
        x = np.linspace(0, 1, 20)
        return lmfit.minimize(lambda q: q["a"] * x + (0 * q["b"] if dead else 0) - data * x, p)

    assert degenerate_flags(fit(3.0), ["a"], what="t") == (0, [])
    flag, notes = degenerate_flags(fit(30.0), ["a"], what="t")   # wants a = 30 > 10
    assert ROUGHNESS_FIT_FLAGS.names_of(flag)[0] == "at_bound" and "bound" in notes[0]
    flag, _ = degenerate_flags(fit(3.0, dead=True), ["a", "b"], what="t")
    assert ROUGHNESS_FIT_FLAGS.names_of(flag) == ["not_moved", "poorly_determined"]


def test_monofractal_data_flag_the_bifractal_fit():
    lag = np.logspace(-6, -2, 40)
    c = S.monofractal_hdc(lag, 2.3, 3e-4, 2e-3)
    hd = xr.Dataset({"hdc": ("lag", c, {"units": "m^2"})}, coords={"lag": ("lag", lag, {"units": "m"})})
    with pytest.warns(FitWarning, match="no second scaling range"):
        fit = S.fit_bifractal(hd)
    assert bool(fit["flag_no_second_range"])
    mono = S.fit_monofractal(hd)
    assert int(mono["roughness_flag"]) == 0
    assert float(mono["D1"]) == pytest.approx(2.3, abs=1e-9)
    assert mono["roughness_flag"].attrs["flag_meanings"] == " ".join(ROUGHNESS_FIT_FLAGS)


def test_bifractal_and_monofractal_share_one_model():
    from fricxr.surface.bifractal import law_parameters, log_model
    assert law_parameters(S.bifractal_hdc) == ["D1", "D2", "xi_perp", "xi_par", "lambda2"]
    assert law_parameters(S.monofractal_hdc) == ["D1", "xi_perp", "xi_par"]
    m = log_model(S.monofractal_hdc)
    assert m.param_names == ["D1", "xi_perp", "xi_par"]
    lag = np.array([1e-5, 1e-4])
    np.testing.assert_allclose(m.eval(lag=lag, D1=2.3, xi_perp=3e-4, xi_par=2e-3),
                               np.log10(S.monofractal_hdc(lag, 2.3, 3e-4, 2e-3)), rtol=1e-15, atol=0)


@pytest.mark.parametrize(("name", "value"), [("D1", np.nan), ("D1", 3.0), ("D2", 2.0), ("xi_perp", 0.0),
                                             ("xi_par", -1e-3), ("lambda2", np.inf), ("dx", 0.0), ("n", 2.5),
                                             ("lines", 0), ("D1", "a")])
def test_synthetic_descriptors_are_checked(name, value):
    args = dict(D1=2.3, D2=2.1, xi_perp=3e-4, xi_par=2e-3, lambda2=1e-4, n=2**16, dx=1e-6, lines=None)
    args[name] = value
    with pytest.raises(ModelError, match=name):
        S.synthetic_profile(**args)


def test_attrs_come_from_the_schema(walk):
    p = S.level(line(walk))
    outs = [S.hdc(p), S.summits(p), S.height_distribution(p), S.fit_s_parameter(p), S.rms_height(p).to_dataset()]
    for ds in outs:
        for name, var in ds.variables.items():
            if name in schema.VARIABLES:
                assert (var.attrs["units"], var.attrs["long_name"]) == schema.VARIABLES[name], name
