"""The labelled-input rule (docs/CONVENTIONS.md, "Labelled inputs"): the issue's reproducers and the rule itself.

A 1-D DataArray over its own dimension (velocity over ``velocity``) is computed with the values it is
labelled with, in SI; units on the data or on the coordinate are honoured; disagreement is a SchemaError
naming both; non-numeric arrays are refused.
"""

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import schema
from fricxr.datasets import load
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import FricxrError, FricxrTypeError, SchemaError, UnitError
from fricxr.friction import simulate
from fricxr.friction.material.inputs import as_parameter, as_pressure, as_velocity
from fricxr.quantity import as_dataarray, magnitude


def own(values, name, data_unit=None, coord_unit=None, coord=None):
    """A 1-D DataArray over its own dim with optional units on the data and the coordinate."""
    coord = values if coord is None else coord
    attrs = {} if data_unit is None else {"units": data_unit}
    cattrs = {} if coord_unit is None else {"units": coord_unit}
    return xr.DataArray(np.asarray(values, float), dims=name, name=name, attrs=attrs,
                        coords={name: (name, np.asarray(coord, float), cattrs)})


@pytest.fixture(scope="module")
def dik_inputs():
    return synthetic_compound(450.0, 0.6, 1.2e6), load("busse2010_surfaces").sel(substrate="granite")


def run(material, surface, velocity, pressure=12.3e3, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(material, surface, velocity, pressure, b=7.0, temperature=kw.pop("temperature", 20.0), **kw)


# --------------------------------------------------------------------------- the examples


def test_velocity_without_units_over_a_mm_per_s_coordinate_is_computed_in_mm_per_s(dik_inputs):
    got = run(*dik_inputs, own([10.0, 20.0], "velocity", coord_unit="mm/s"))
    ref = run(*dik_inputs, np.array([0.01, 0.02]))
    np.testing.assert_allclose(got["velocity"].values, [0.01, 0.02], rtol=1e-12)
    np.testing.assert_allclose(got["mu"].values, ref["mu"].values, rtol=1e-12)


def test_velocity_with_units_on_the_data_only_labels_the_result_with_the_converted_values(dik_inputs):
    got = run(*dik_inputs, own([1.0, 10.0], "velocity", data_unit="mm/s"))
    ref = run(*dik_inputs, np.array([1e-3, 1e-2]))
    np.testing.assert_allclose(got["velocity"].values, [1e-3, 1e-2], rtol=1e-12)
    np.testing.assert_allclose(got["mu"].values, ref["mu"].values, rtol=1e-12)


def test_velocity_data_that_differ_from_their_own_coordinate_are_refused_naming_both(dik_inputs):
    with pytest.raises(SchemaError, match=r"velocity values \[1\.0.*own coordinate 'velocity' \[2\.0"):
        run(*dik_inputs, own([1.0, 3.0], "velocity", coord=[2.0, 3.0]))


def test_pressure_over_a_kpa_coordinate_is_computed_in_kpa(dik_inputs):
    v = np.array([1e-3])
    got = run(*dik_inputs, v, own([50.0], "pressure", coord_unit="kPa"))
    ref = run(*dik_inputs, v, 50e3)
    np.testing.assert_allclose(got["pressure"].values, [50e3])
    np.testing.assert_allclose(got["mu"].values.ravel(), ref["mu"].values.ravel(), rtol=1e-12)


def test_temperature_in_kelvin_on_the_coordinate_is_computed_at_40_degC(dik_inputs):
    v = np.array([1e-3])
    got = run(*dik_inputs, v, temperature=own([313.15], "temperature", coord_unit="K"))
    ref = run(*dik_inputs, v, temperature=40.0)
    np.testing.assert_allclose(got["temperature"].values, [40.0], atol=1e-12)
    np.testing.assert_allclose(got["mu"].values.ravel(), ref["mu"].values.ravel(), rtol=1e-12)


def test_datetime_velocity_is_refused(dik_inputs):
    t = np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[ns]")
    with pytest.raises(FricxrTypeError, match="datetime"):
        run(*dik_inputs, xr.DataArray(t, dims="velocity"))
    with pytest.raises(FricxrError, match="datetime"):
        run(*dik_inputs, t)


# --------------------------------------------------------------------------- the rule, unit by unit


@pytest.mark.parametrize("data_unit, coord_unit, expected", [
    (None, None, [10.0, 20.0]),          # plain numbers: canonical
    (None, "mm/s", [0.01, 0.02]),        # the coordinate's unit applies to the data
    ("mm/s", None, [0.01, 0.02]),        # the data's unit applies to the coordinate
    ("mm/s", "mm/s", [0.01, 0.02]),      # both, agreeing
    ("km/h", "km/h", [10 / 3.6, 20 / 3.6]),
])
def test_own_coordinate_rule_gives_equal_data_and_coordinate_in_si(data_unit, coord_unit, expected):
    out = as_velocity(own([10.0, 20.0], "velocity", data_unit, coord_unit))
    np.testing.assert_allclose(out.values, expected, rtol=1e-12)
    np.testing.assert_allclose(out["velocity"].values, expected, rtol=1e-12)
    assert out.attrs["units"] == "m/s" and out["velocity"].attrs["units"] == "m/s"


def test_own_coordinate_with_two_different_units_is_refused_naming_both():
    with pytest.raises(SchemaError, match=r"in 'mm/s' but its own coordinate 'velocity' in 'm/s'"):
        as_velocity(own([10.0, 20.0], "velocity", "mm/s", "m/s", coord=[0.01, 0.02]))


def test_own_coordinate_of_the_wrong_dimension_is_a_unit_error():
    with pytest.raises(UnitError, match="velocity"):
        as_velocity(own([10.0, 20.0], "velocity", coord_unit="kPa"))


def test_one_d_array_over_its_own_dim_without_coordinate_gets_the_values_as_coordinate():
    out = as_pressure(xr.DataArray([10.0, 20.0], dims="pressure", attrs={"units": "kPa"}))
    np.testing.assert_allclose(out["pressure"].values, [1e4, 2e4])


def test_other_coordinates_are_converted_and_the_input_is_not_modified():
    p = xr.DataArray([1.0, 2.0], dims="velocity", attrs={"units": "kPa"},
                     coords={"velocity": ("velocity", [1.0, 2.0], {"units": "mm/s"})})
    before = p.copy(deep=True)
    out = as_pressure(p)
    np.testing.assert_allclose(out.values, [1e3, 2e3])
    np.testing.assert_allclose(out["velocity"].values, [1e-3, 2e-3])
    xr.testing.assert_identical(p, before)


@pytest.mark.parametrize("values", [
    np.array(["a", "b"]), np.array([1 + 1j, 2j]), np.array([1.0, "x"], dtype=object),
    np.array([1, 2], dtype="timedelta64[s]"), np.array(["2020-01-01"], dtype="datetime64[D]"),
])
def test_non_numeric_arrays_are_refused(values):
    with pytest.raises(FricxrError):
        as_parameter("pressure", xr.DataArray(values, dims="filler"))
    with pytest.raises(FricxrError):
        as_parameter("velocity", values, dim="velocity")


@pytest.mark.parametrize("dtype", ["<U3", "datetime64[ns]", "complex128", "object"])
def test_non_numeric_coordinates_of_a_dataset_are_refused_by_conform(dtype):
    values = {"<U3": ["a", "b"], "datetime64[ns]": np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[ns]"),
              "complex128": [1 + 0j, 2 + 0j], "object": np.array([1.0, 2.0], dtype=object)}[dtype]
    ds = xr.Dataset({"mu": ("velocity", [0.5, 0.6])}, coords={"velocity": ("velocity", values, {"units": "m/s"})})
    with pytest.raises(FricxrError, match="velocity"):
        schema.conform(ds, "friction")


def test_label_coordinates_may_hold_text():
    ds = xr.Dataset({"mu": (("substrate", "velocity"), [[0.5, 0.6]])},
                    coords={"velocity": ("velocity", [1.0, 2.0], {"units": "m/s"}), "substrate": ["granite"]})
    assert schema.conform(ds, "friction")["substrate"].values.tolist() == ["granite"]


@pytest.mark.parametrize("text, unit, expected", [
    ("50 degF", "degC", 10.0), ("12.3 kPa", "Pa", 12300.0), ("1/mm", "1/m", 1000.0),
    ("2.5e-3", "m", 2.5e-3), ("313.15 K", "degC", 40.0), ("3.6 km/h", "m/s", 1.0),
])
def test_magnitude_of_a_string(text, unit, expected):
    assert float(magnitude(text, unit)) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text", ["fast", "12 kPa", "1e5 degC"])
def test_magnitude_of_a_bad_string_is_a_fricxr_error(text):
    with pytest.raises(FricxrError):
        magnitude(text, "m/s", name="velocity")


def test_scalar_dataarray_with_units():
    out = as_dataarray(xr.DataArray(50.0, attrs={"units": "degF"}), "reference_temperature", "degC")
    assert float(out) == pytest.approx(10.0) and out.attrs["units"] == "degC"


# --------------------------------------------------------------------------- bounds (issue 21, item 3)


@pytest.mark.parametrize("name, value", [("q_per_decade", 10 ** 7), ("angle_nodes", 10 ** 5), ("angle_per_decade", 10 ** 5),
                                         ("modulus_per_decade", 10 ** 5), ("table_per_decade", 10 ** 5)])
def test_persson_node_counts_have_upper_bounds(name, value):
    from fricxr.errors import ModelError
    from fricxr.friction.options import MAX_NODES
    from fricxr.friction.persson.options import PerssonOptions

    with pytest.raises(ModelError, match=name):
        PerssonOptions(**{name: value})
    assert getattr(PerssonOptions(**{name: MAX_NODES[name]}), name) == MAX_NODES[name]


@pytest.mark.parametrize("name", ["scan_per_decade", "hysteresis_per_decade", "table_per_decade"])
def test_simulate_node_counts_have_upper_bounds(name):
    from fricxr.errors import ModelError
    from fricxr.friction.dik.options import SimulateOptions

    with pytest.raises(ModelError, match=name):
        SimulateOptions(**{name: 10 ** 5})


def test_persson_mu_of_a_psd_read_as_one_m4_everywhere_is_flagged_and_warned():
    """The issue's read_psd example: C = 1 m^4 at every q gives mu ~ 1e12 — flagged, not silent."""
    from fricxr.errors import ExtrapolationWarning
    from fricxr.friction import persson, PERSSON_FLAGS

    q = np.logspace(2, 6, 41)
    psd = xr.Dataset({"psd": ("wavenumber", np.ones(q.size), {"units": "m^4"})},
                     coords={"wavenumber": ("wavenumber", q, {"units": "1/m"})}, attrs={"psd_dimension": 2})
    with pytest.warns(ExtrapolationWarning, match="mu_above_bound"):
        res = persson(synthetic_compound(300.0, 0.45), psd, [1e-3, 1e-1], 0.3e6, temperature=20.0)
    assert float(res["mu_visc"].min()) > 1e3
    assert np.all(PERSSON_FLAGS.any(res["persson_flags"].values, "mu_above_bound"))
    assert np.all(res["flag_mu_above_bound"].values)


def test_fit_of_mu_in_percent_is_flagged_with_the_implausible_value_named():
    from fricxr.errors import FitWarning
    from fricxr.friction import fitting as F
    from fricxr.friction.fitting.flags import FIT_FLAGS

    v = np.logspace(-6, 0, 25)
    mu1, ac = 0.1 * (v / 1e-3) ** 0.15, 2e-3 * (v / 1e-3) ** -0.1
    dry = F.friction_model(v, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]
    meas = fricxr.constructors.friction_dataset(v, 100 * np.stack([7 * mu1, dry]), dims=("condition", "velocity"),
                           coords={"condition": ["wet", "dry"]})
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": v})
    with pytest.warns(FitWarning, match=r"b = 700"):
        out = F.fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3)
    assert float(out["b"]) == pytest.approx(700.0, rel=1e-6)   # the value is kept, and flagged
    for cond in ("wet", "dry"):
        names = FIT_FLAGS.names_of(int(out["fit_flag"].sel(condition=cond)))
        assert names == ["parameter_implausible", "mu_above_bound"], (cond, names)


def test_simulate_flags_an_implausible_b_and_keeps_a_plausible_one_clean(dik_inputs):
    from fricxr.errors import ExtrapolationWarning
    from fricxr.friction.dik.model import FLAGS

    with pytest.warns(ExtrapolationWarning, match="parameter_implausible"):
        bad = simulate(*dik_inputs, [1e-3], 12.3e3, b=3e7, temperature=20.0)
    # b = 3e7 also makes the excited layer b<z_p> kilometres deep (THEORY.md §5)
    assert FLAGS.names_of(int(bad["flags"].max())) == ["mu_above_bound", "parameter_implausible", "excitation_depth"]
    good = run(*dik_inputs, [1e-3])
    assert int(good["flags"].max()) == 0


def test_inputs_that_disagree_on_a_shared_dimension_are_a_model_error(dik_inputs):
    from fricxr.errors import ModelError

    b = xr.DataArray([7.0, 8.0], dims="velocity", coords={"velocity": [1e-3, 2e-3]})
    with pytest.raises(ModelError, match="b and velocity|velocity and b"):
        simulate(*dik_inputs, [1e-3, 5e-3], 12.3e3, b=b, temperature=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        same = simulate(*dik_inputs, [1e-3, 2e-3], 12.3e3, b=b, temperature=20.0)   # the same velocities: fine
    np.testing.assert_allclose(same["mu_hys"].values[1] / same["mu_hys"].values[0],
                               8.0 / 7.0 * run(*dik_inputs, [2e-3])["mu"].values[0] / run(*dik_inputs, [1e-3])["mu"].values[0])


@pytest.mark.parametrize("tref", [[20.0, 30.0], np.array([20.0, 30.0]), xr.DataArray([20.0, 30.0], dims="t")])
def test_a_reference_temperature_that_is_not_one_number_is_a_model_error(tref):
    from fricxr.dma import shift_factors
    from fricxr.errors import ModelError

    sweeps = load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    with pytest.raises(ModelError, match="reference_temperature"):
        shift_factors(sweeps, tref)


def test_dask_temperature_is_accepted(dik_inputs):
    t = xr.DataArray([20.0, 40.0], dims="temperature", coords={"temperature": [20.0, 40.0]}).chunk()
    got = run(*dik_inputs, [1e-3], temperature=t)
    ref = run(*dik_inputs, [1e-3], temperature=xr.DataArray([20.0, 40.0], dims="temperature",
                                                           coords={"temperature": [20.0, 40.0]}))
    np.testing.assert_allclose(got["mu"].values, ref["mu"].values, rtol=1e-12)
