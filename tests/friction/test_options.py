"""The options objects: one mechanism (options= plus keyword overrides) for simulate, persson and fit (issue 22)."""

import dataclasses
import json
import warnings

import numpy as np
import pytest

from fricxr.friction.dik.options import FINE_NUMERICS
from fricxr.dma.laws import wlf_log_aT
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import ModelError
from fricxr.friction import persson, simulate
from fricxr.friction.options import MODULUS_PER_DECADE, WLF_CHAPTER, resolve_options
from fricxr.friction.persson.options import PerssonOptions
from fricxr.friction.dik.options import SimulateOptions
from fricxr.friction.dik.reference import simulate_point

P0 = 12.3e3
V = np.logspace(-4, -2, 4)


@pytest.fixture(scope="module")
def mat():
    return synthetic_compound(450.0, 0.6, 1.2e6)


@pytest.fixture(scope="module")
def granite(dik_surfaces):
    return dik_surfaces.sel(substrate="granite")


def _sim(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(*args, **kwargs)


def test_options_object_dict_and_keywords_give_the_same_result(mat, granite):
    by_kw = _sim(mat, granite, V, P0, b=7.0, temperature=30.0, penetration="summit", z_max=2.5)
    by_obj = _sim(mat, granite, V, P0, b=7.0, temperature=30.0,
                  options=SimulateOptions(penetration="summit", z_max=2.5))
    by_dict = _sim(mat, granite, V, P0, b=7.0, temperature=30.0, options={"penetration": "summit", "z_max": 2.5})
    default = _sim(mat, granite, V, P0, b=7.0, temperature=30.0)
    np.testing.assert_array_equal(by_kw.mu.values, by_obj.mu.values)
    np.testing.assert_array_equal(by_kw.mu.values, by_dict.mu.values)
    assert not np.allclose(by_kw.mu.values, default.mu.values, rtol=1e-3)   # the option did change the model
    assert by_obj.attrs["penetration_depth_definition"] == "summit"
    recorded = json.loads(by_obj.attrs["friction.simulate_parameters"])
    assert recorded["penetration"] == "summit" and recorded["z_max"] == 2.5
    assert recorded["table_per_decade"] == MODULUS_PER_DECADE


def test_keyword_overrides_win_over_the_options_object(mat, granite):
    base = SimulateOptions(penetration="summit", engine="numpy")
    out = _sim(mat, granite, V, P0, temperature=30.0, options=base, penetration="conditional")
    assert out.attrs["penetration_depth_definition"] == "conditional"
    assert json.loads(out.attrs["friction.simulate_parameters"])["engine"] == "numpy"
    assert base.penetration == "summit"     # the caller's object is not modified


def test_unknown_keyword_names_it_and_the_valid_ones(mat, granite):
    with pytest.raises(ModelError, match=r"simulate: unknown keyword 'penetraton'; the options are .*penetration"):
        simulate(mat, granite, V, P0, temperature=30.0, penetraton="summit")
    with pytest.raises(ModelError, match=r"unknown keywords 'foo', 'bar'"):
        resolve_options(SimulateOptions, None, {"foo": 1, "bar": 2}, what="simulate")
    with pytest.raises(ModelError, match=r"unknown options field 'q_per_decade'.*SimulateOptions"):
        simulate(mat, granite, V, P0, temperature=30.0, options={"q_per_decade": 3})
    with pytest.raises(ModelError, match=r"options=PerssonOptions: give a SimulateOptions"):
        simulate(mat, granite, V, P0, temperature=30.0, options=PerssonOptions())


def test_override_values_are_validated_like_fields(mat, granite):
    with pytest.raises(ModelError, match="penetration='deep'"):
        simulate(mat, granite, V, P0, temperature=30.0, penetration="deep")
    with pytest.raises(ModelError, match="scan_per_decade=0"):
        resolve_options(SimulateOptions, SimulateOptions(), {"scan_per_decade": 0}, what="simulate")
    with pytest.raises(ModelError, match="allow="):
        simulate(mat, granite, V, P0, temperature=30.0, allow=[("n", 0, 1)])


def test_allow_is_an_option(mat, granite):
    # n = 0.8 is outside the physical range of the adhesion exponent: refused, naming the parameter, the
    # value, the range and the way out
    with pytest.raises(ModelError, match=r"n = 0\.8 is outside \(0, 0\.5\].*allow="):
        _sim(mat, granite, V, P0, temperature=30.0, b=7.0, tau0=2e4, vc=1e-3, n=0.8)
    out = _sim(mat, granite, V, P0, temperature=30.0, b=7.0, tau0=2e4, vc=1e-3, n=0.8, allow={"n": (0, 1)},
               options=FINE_NUMERICS)   # the reference comparison at 1e-8
    assert json.loads(out.attrs["friction.simulate_parameters"])["allow"] == {"n": [0, 1]}
    # allowed, n = 0.8 is really used: every output equals the scalar reference (quadrature and brentq,
    # dik/reference.py) at n = 0.8 and the WLF shift of 30 degC, and mu_adh differs from the n = 0.5 result
    sub = {k: float(granite[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
    log_aT = float(wlf_log_aT(30.0, *WLF_CHAPTER, 20.0))
    for i, v in enumerate(V):
        ref = simulate_point(v, P0, sub, mat.relaxation_time.values, mat.relaxation_strength.values,
                             float(mat.equilibrium_modulus), b=7.0, tau0=2e4, vc=1e-3,
                             modulus_ratio=float(mat.modulus_ratio), n=0.8, log_aT=log_aT)
        for k, val in ref.items():
            assert float(out[k][i]) == pytest.approx(val, rel=1e-8), k
    half = _sim(mat, granite, V, P0, temperature=30.0, b=7.0, tau0=2e4, vc=1e-3, n=0.5)
    assert np.all(np.abs(out.mu_adh.values / half.mu_adh.values - 1) > 0.01)


def test_shared_numerical_defaults():
    assert SimulateOptions().table_per_decade == PerssonOptions().modulus_per_decade == MODULUS_PER_DECADE == 128
    assert SimulateOptions().wlf == PerssonOptions().wlf == WLF_CHAPTER


def test_persson_options_and_overrides(mat):
    import fricxr

    road = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite"),
                                        np.logspace(2, 6, 41))
    kw = dict(temperature=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = persson(mat, road, [1e-3, 1e-2], 0.3e6, options=PerssonOptions(gamma=0.5, q_per_decade=12), **kw)
        b = persson(mat, road, [1e-3, 1e-2], 0.3e6, gamma=0.5, q_per_decade=12, **kw)
        c = persson(mat, road, [1e-3, 1e-2], 0.3e6, options={"gamma": 0.5}, q_per_decade=12, **kw)
        basic = persson(mat, road, [1e-3, 1e-2], 0.3e6, q_per_decade=12, **kw)
    np.testing.assert_array_equal(a.mu_visc.values, b.mu_visc.values)
    np.testing.assert_array_equal(a.mu_visc.values, c.mu_visc.values)
    # S(q) = gamma + (1 - gamma) P^2 <= 1 lowers mu
    assert np.all(a.mu_visc.values < basic.mu_visc.values)
    rec = json.loads(a.attrs["friction.persson_parameters"])
    assert rec["gamma"] == 0.5 and rec["q_per_decade"] == 12 and rec["poisson"] == 0.5
    with pytest.raises(ModelError, match="persson: unknown keyword 'penetration'.*PerssonOptions"):
        persson(mat, road, [1e-3], 0.3e6, penetration="summit", **kw)


def test_nested_options_route_keywords_to_the_inner_object():
    from fricxr.friction.fitting import FitOptions

    opts = resolve_options(FitOptions, SimulateOptions(engine="numpy"), {"penetration": "summit", "joint": True},
                           what="fit")
    assert opts.joint is True
    assert opts.model == SimulateOptions(engine="numpy", penetration="summit")
    from_dict = resolve_options(FitOptions, {"model": {"z_max": 2.0}, "residual": "linear"}, None, what="fit")
    assert from_dict.model.z_max == 2.0 and from_dict.residual == "linear"


def test_no_field_name_is_shared_between_fit_and_model_options():
    from fricxr.friction.fitting import FitOptions

    fit_fields = {f.name for f in dataclasses.fields(FitOptions)}
    model_fields = {f.name for f in dataclasses.fields(SimulateOptions)}
    assert not fit_fields & model_fields


def test_fit_passes_its_model_options_to_the_simulation_of_the_basis(monkeypatch, mat, granite):
    """fit(..., penetration=...) and fit(options=SimulateOptions(...)) reach simulate through simulate_basis."""
    from fricxr import constructors
    from fricxr.errors import FitError
    from fricxr.friction import fit
    from fricxr.friction.fitting import labelled

    seen = []

    def fake_basis(material, surface, velocity, pressure, *, options, **kwargs):
        seen.append((options, kwargs))
        raise FitError("stop here")

    monkeypatch.setattr(labelled, "simulate_basis", fake_basis)
    meas = constructors.friction_dataset(V, np.full((1, V.size), 0.5), dims=("condition", "velocity"),
                                         coords={"condition": ["wet"]})
    for call in (dict(penetration="summit", residual="linear"),
                 dict(options=SimulateOptions(penetration="summit"), residual="linear"),
                 dict(options={"model": {"penetration": "summit"}, "residual": "linear"})):
        with pytest.raises(FitError, match="stop here"):
            fit(meas, mat, granite, P0, shifts=None, **call)
    assert [opts.penetration for opts, _ in seen] == ["summit"] * 3
    assert all(kw == {} for _, kw in seen)                          # no shift table given, none passed
    with pytest.raises(ModelError, match="fit: unknown keyword 'residuals'.*residual"):
        fit(meas, mat, granite, P0, residuals="linear")
