"""The foundation core: units (pint at the edges), the schema constructors/validate, fit results."""

import json

import lmfit
import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import constructors, FricxrTypeError, SchemaError, UnitError, fitresult, schema, units


# ------------------------------------------------------------------ units

@pytest.mark.parametrize("src, dst, value, expected", [
    ("rad/s", "Hz", 2 * np.pi, 1.0),
    ("Hz", "rad/s", 1.0, 2 * np.pi),
    ("rad/sec", "Hz", 1.0, 1 / (2 * np.pi)),
    ("1/s", "Hz", 3.0, 3.0),
    ("kHz", "Hz", 1.0, 1e3),
    ("cycles/s", "Hz", 5.0, 5.0),
    ("rpm", "Hz", 60.0, 1.0),
    ("MPa", "Pa", 1.0, 1e6),
    ("mPa", "Pa", 1.0, 1e-3),
    ("kPa", "Pa", 12.3, 12.3e3),
    ("GPa", "Pa", 2.0, 2e9),
    ("[Pa]", "Pa", 1.0, 1.0),
    ("°C", "K", 20.0, 293.15),
    ("K", "degC", 273.15, 0.0),
    ("C", "degC", 5.0, 5.0),
    ("deg C", "degC", 5.0, 5.0),
    ("degF", "degC", 212.0, 100.0),
    ("mm/s", "m/s", 30.0, 0.03),
    ("µm", "m", 310.0, 310e-6),
    ("μm", "m", 1.0, 1e-6),
    ("um", "m", 1.0, 1e-6),
    ("nm", "m", 1.0, 1e-9),
    ("%", "1", 5.0, 0.05),
    ("-", "1", 2.0, 2.0),
    ("1/MPa", "1/Pa", 1.0, 1e-6),
])
def test_convert(src, dst, value, expected):
    assert float(units.convert(value, src, dst)) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_convert_arrays_and_no_in_place():
    a = np.array([1.0, 2.0])
    out = units.convert(a, "mm", "mm")
    out[0] = 99
    assert a[0] == 1.0
    np.testing.assert_allclose(units.to_canonical([1, 2], "mm", "m"), [1e-3, 2e-3])


def test_unit_errors():
    with pytest.raises(UnitError, match="storage: unknown unit 'furlong-pa'"):
        units.convert(1.0, "furlong-pa", "Pa", what="storage")
    with pytest.raises(UnitError, match=r"cannot convert 'm' to 'Pa'"):
        units.convert(1.0, "m", "Pa")
    with pytest.raises(UnitError, match="not convertible to the canonical unit 'Hz'"):
        units.check_convertible("m", "Hz")
    with pytest.raises(UnitError, match="no unit given"):
        units.to_canonical(1.0, None, "Pa")
    with pytest.raises(UnitError):
        units.normalise(None)


def test_same_unit_and_angular():
    assert units.same_unit("degC", "°C") and units.same_unit("Hz", "1/s")
    assert not units.same_unit("K", "degC") and not units.same_unit("rad/s", "Hz")
    assert not units.same_unit("mPa", "MPa")
    assert units.is_angular("rad/s") and not units.is_angular("Hz")
    assert units.convert(1.0, "phr", "phr") == 1.0


# ------------------------------------------------------------------ constructors

def test_dma_sweep_constructor_converts():
    ds = constructors.dma_sweep_dataset([293.15, 273.15], [2 * np.pi, 20 * np.pi], [[1, 2], [3, 4]], [[0.1, 0.2], [0.3, 0.4]],
                          temperature_unit="K", frequency_unit="rad/s", modulus_unit="MPa", deformation="tensile")
    np.testing.assert_allclose(ds.temperature, [20, 0], atol=1e-12)
    np.testing.assert_allclose(ds.frequency, [1, 10])
    assert float(ds.storage_modulus[1, 1]) == 4e6 and ds.attrs["deformation"] == "tensile"
    assert ds.storage_modulus.attrs == {"units": "Pa", "long_name": "storage modulus"}
    with pytest.raises(SchemaError, match="use 'shear' or 'tensile'"):
        constructors.dma_sweep_dataset([0], [1], [[1]], [[1]], deformation="bulk")


def test_master_curve_sorted():
    m = constructors.master_curve_dataset([10, 1, 100], [2, 1, 3], [0.2, 0.1, 0.3], reference_temperature=293.15,
                            temperature_unit="K")
    np.testing.assert_array_equal(m.frequency, [1, 10, 100])
    np.testing.assert_array_equal(m.storage_modulus, [1, 2, 3])
    assert m.attrs["reference_temperature"] == pytest.approx(20.0)


def test_profile_constructors():
    p = constructors.profile_dataset(np.zeros(20), dx=37.5, x_unit="um", height_unit="mm")
    assert float(p.x[-1]) == pytest.approx(19 * 37.5e-6)
    lines = constructors.profile_dataset(np.zeros((3, 20)), dx=1e-6)
    assert lines.height.dims == ("line", "x") and list(lines.line.values) == [0, 1, 2]
    with pytest.raises(SchemaError, match="give the positions x or the spacing dx"):
        constructors.profile_dataset(np.zeros(20))
    with pytest.raises(SchemaError, match="expected 1-D"):
        constructors.profile_dataset(np.zeros((2, 2, 20)), dx=1.0)
    a = constructors.areal_profile_dataset(np.zeros((4, 20)), np.arange(20.0), np.arange(4.0), x_unit="um", y_unit="um")
    assert a.height.dims == ("y", "x") and a.y.attrs["units"] == "m"


def test_friction_constructor():
    ds = constructors.friction_dataset([0.01, 0.1], [[0.5, 0.6], [0.7, 0.8]], velocity_unit="mm/s", dims=("substrate", "velocity"),
                         coords={"substrate": ["granite", "asphalt"]})
    np.testing.assert_allclose(ds.velocity, [1e-5, 1e-4])
    assert ds.substrate.dtype.kind == "U"


# ------------------------------------------------------------------ validate

def _sweep():
    return constructors.dma_sweep_dataset([0, 20], [1, 10], np.ones((2, 2)), np.ones((2, 2)))


def test_validate_passes_and_returns_same():
    ds = _sweep()
    before = ds.copy(deep=True)
    assert fricxr.validate(ds, "dma_sweep") is ds
    xr.testing.assert_identical(ds, before)  # validation never touches its input
    hdc = (ds.storage_modulus.rename("hdc").rename(temperature="lag").drop_vars("frequency")
           .isel(frequency=0).assign_coords(lag=("lag", [1.0, 2.0], {"units": "m"})).assign_attrs(units="m^2"))
    assert fricxr.validate(hdc, "hdc") is hdc
    with pytest.raises(UnitError, match="hdc"):
        fricxr.validate(hdc.assign_attrs(units="Pa"), "hdc")


@pytest.mark.parametrize("mutate, match", [
    (lambda ds: ds.drop_vars("loss_modulus"), "variable 'loss_modulus' is missing"),
    (lambda ds: ds.assign_coords(frequency=("frequency", [1.0, 1.0], {"units": "Hz"})), r"duplicated values \[1.\]"),
    (lambda ds: xr.concat([ds, ds.isel(frequency=[0]).assign_coords(frequency=[0.5])], "frequency"),
     "not monotonic"),
    (lambda ds: ds.assign_coords(frequency=("frequency", [0.0, 1.0], {"units": "Hz"})), "must be positive"),
    (lambda ds: ds.assign_coords(frequency=("frequency", [np.nan, 1.0], {"units": "Hz"})), "NaN or inf"),
    (lambda ds: ds.assign(storage_modulus=ds.storage_modulus * np.inf), "contains inf"),
    (lambda ds: ds.assign(storage_modulus=-ds.storage_modulus), "negative values"),
    (lambda ds: ds.assign_attrs(deformation="bulk"), "set 'shear' .G. or 'tensile' .E."),
])
def test_validate_errors(mutate, match):
    with pytest.raises(SchemaError, match=match):
        fricxr.validate(mutate(_sweep()), "dma_sweep")


def test_validate_duplicate_message_names_the_duplicate():
    ds = _sweep().assign_coords(temperature=("temperature", [20.0, 20.0], {"units": "degC"}))
    with pytest.raises(SchemaError, match=r"duplicated values \[20.\]"):
        fricxr.validate(ds, "dma_sweep")
    three = constructors.dma_sweep_dataset([0, 10, 20], [1, 10], np.ones((3, 2)), np.ones((3, 2)))
    bad = three.assign_coords(temperature=("temperature", [30.0, 10.0, 10.0], {"units": "degC"}))
    with pytest.raises(SchemaError, match=r"duplicated values \[10.\]"):
        fricxr.validate(bad, "dma_sweep")


def test_validate_units():
    ds = _sweep()
    ds["storage_modulus"].attrs["units"] = "MPa"
    with pytest.raises(UnitError, match="'storage_modulus' is in 'MPa'; fricxr works in 'Pa'.*to_canonical_units"):
        fricxr.validate(ds, "dma_sweep")
    fixed = fricxr.to_canonical_units(ds)
    assert float(fixed.storage_modulus[0, 0]) == 1e6 and ds.storage_modulus.attrs["units"] == "MPa"
    del ds["storage_modulus"].attrs["units"]
    with pytest.raises(UnitError, match="has no attrs\\['units'\\]"):
        fricxr.validate(ds, "dma_sweep")
    ds["storage_modulus"].attrs["units"] = "m"
    with pytest.raises(UnitError, match="not convertible"):
        fricxr.validate(ds, "dma_sweep")


def test_to_canonical_units_coordinates():
    ds = _sweep().assign_coords(frequency=("frequency", [2 * np.pi, 20 * np.pi], {"units": "rad/s"}))
    out = fricxr.to_canonical_units(ds)
    np.testing.assert_allclose(out.frequency, [1, 10])
    assert out.frequency.attrs["units"] == "Hz"


def test_validate_types_and_kinds():
    with pytest.raises(FricxrTypeError, match="expected an xarray Dataset or DataArray, got list"):
        fricxr.validate([1, 2], "profile")
    with pytest.raises(SchemaError, match="unknown kind"):
        fricxr.validate(_sweep(), "nope")
    with pytest.raises(SchemaError, match="has no name"):
        fricxr.validate(xr.DataArray(np.ones(20), dims="x"), "profile")
    with pytest.raises(SchemaError, match="at least 16"):
        constructors.profile_dataset(np.ones(15), dx=1.0)
    with pytest.raises(SchemaError, match="all NaN"):
        constructors.profile_dataset(np.full(20, np.nan), dx=1.0)


def test_shifts_kind_requires_reference_temperature():
    ds = xr.Dataset({"log_aT": ("temperature", [1.0, 0.0], {"units": "1"})},
                    coords={"temperature": ("temperature", [0.0, 20.0], {"units": "degC"})})
    with pytest.raises(SchemaError, match="reference_temperature"):
        fricxr.validate(ds, "shifts")
    fricxr.validate(ds.assign_attrs(reference_temperature=20.0), "shifts")


def test_annotate_and_set_attrs():
    da = xr.DataArray([1.0], dims="x", coords={"x": [0.0]}, name="height")
    out = schema.annotate(da)
    assert out.attrs["units"] == "m" and out.x.attrs["units"] == "m" and "units" not in da.attrs
    assert schema.set_attrs(da, extra=1).attrs == {"units": "m", "long_name": "height", "extra": 1}
    with pytest.raises(SchemaError, match="not a canonical fricxr name"):
        schema.canonical_unit("nope")


def test_provenance(tmp_path):
    p = tmp_path / "f.txt"
    p.write_bytes(b"abc")
    ds = schema.add_provenance(_sweep(), "step_a", parameters={"a": np.float64(1.5), "arr": np.arange(2)}, source=p)
    ds = schema.add_provenance(ds, "step_b")
    assert ds.attrs["source_file"] == "f.txt"
    assert ds.attrs["source_sha256"] == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    assert json.loads(ds.attrs["step_a_parameters"]) == {"a": 1.5, "arr": [0, 1]}
    assert ds.attrs["history"].count("\n") == 1 and ds.attrs["history"].endswith("step_b")
    assert ds.attrs["fricxr_version"] == fricxr.__version__


# ------------------------------------------------------------------ fit results

def test_fitresult_roundtrip_params():
    x = np.linspace(0, 1, 40)
    y = 3.0 * np.exp(-x / 0.2) + 0.01 * np.cos(30 * x)
    model = lmfit.models.ExponentialModel()
    res = model.fit(y, model.make_params(amplitude=1, decay=1), x=x)
    ds = fitresult.to_dataset(res, units={"decay": "s"})
    assert ds.decay.attrs["units"] == "s" and ds.amplitude.attrs["units"] == "1"
    for name in ("amplitude", "decay"):  # the Dataset holds exactly lmfit's numbers
        assert float(ds[name]) == res.params[name].value
        assert float(ds[f"{name}_stderr"]) == res.params[name].stderr
    assert ds.correlation.sel(parameter="amplitude", parameter_2="amplitude") == 1.0
    c = float(ds.correlation.sel(parameter="amplitude", parameter_2="decay"))
    assert c == float(ds.correlation.sel(parameter="decay", parameter_2="amplitude"))
    assert c == pytest.approx(res.params["amplitude"].correl["decay"], abs=1e-12)
    assert ds.attrs["fit_success"] == 1 and ds.attrs["ndata"] == 40 and ds.attrs["nvarys"] == 2
    assert ds.attrs["chisqr"] == pytest.approx(res.chisqr, rel=1e-12)
    s = fitresult.summary(ds)
    # the cosine ripple moves the decay by 3.4e-4 (0.17 %) from the true 0.2
    assert s["decay"][0] == pytest.approx(0.2, rel=0.005) and s["decay"][1] == pytest.approx(4.56e-4, rel=0.01)
    p = fitresult.parameters(ds)
    assert p["decay"].value == pytest.approx(float(ds.decay))
    without = ds.copy()
    del without.attrs["lmfit_params"]
    q = fitresult.parameters(without)
    assert q["decay"].stderr == pytest.approx(float(ds.decay_stderr))
    assert json.loads(fitresult.dumps_report({"b": 2, "a": [1, 2]})) == {"a": [1, 2], "b": 2}


def _fricxr_imports(module):
    """The fricxr modules a module imports when it is imported (its module-level relative imports)."""
    import ast
    import inspect

    found = set()
    for node in ast.parse(inspect.getsource(module)).body:
        if isinstance(node, ast.ImportFrom) and node.level:
            found |= {node.module} if node.module else {a.name for a in node.names}
    return found


def test_the_registry_imports_only_leaf_modules_and_old_names_are_deprecated_aliases():
    from fricxr import constructors, errors, provenance, quantity, ranges, registry

    assert _fricxr_imports(registry) == set()   # the leaf: nothing of fricxr
    leaves = {"errors", "units", "ranges", "provenance", "registry", "quantity", "rules"}
    assert _fricxr_imports(schema) <= leaves   # not constructors (built on it; the deprecated aliases load them lazily)
    for leaf in (errors, units, provenance):
        assert _fricxr_imports(leaf) <= {"errors"}, leaf.__name__
    assert _fricxr_imports(quantity) <= {"errors", "units", "registry"}
    assert _fricxr_imports(ranges) <= {"errors", "quantity", "registry"}
    assert "schema" in _fricxr_imports(constructors)
    with pytest.warns(DeprecationWarning, match="fricxr.constructors.friction_dataset"):
        old = schema.friction
    assert old is constructors.friction_dataset
    with pytest.raises(AttributeError, match="no attribute 'frictions'"):
        schema.frictions  # noqa: B018
