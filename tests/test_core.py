"""The shared core: unit conformance at the door, physical ranges, flag tables."""

import dask.array as da
import numpy as np
import pytest
import xarray as xr

from fricxr import schema
from fricxr.errors import ModelError, SchemaError, UnitError
from fricxr.flags import Flags


def _sweep(temperature_unit="K", frequency_unit="rad/s", modulus_unit="MPa", chunk=False):
    storage = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    data = da.from_array(storage, chunks=(1, 3)) if chunk else storage
    return xr.Dataset(
        {"storage_modulus": (("temperature", "frequency"), data, {"units": modulus_unit}),
         "loss_modulus": (("temperature", "frequency"), storage / 10, {"units": modulus_unit})},
        coords={"temperature": ("temperature", [273.15, 373.15], {"units": temperature_unit}),
                "frequency": ("frequency", [2 * np.pi, 4 * np.pi, 6 * np.pi], {"units": frequency_unit})},
        attrs={"deformation": "shear"})


def test_conform_converts_data_and_coordinates_to_si_and_keeps_the_input():
    sweep = _sweep()
    out = schema.conform(sweep, "dma_sweep")
    np.testing.assert_allclose(out.temperature.values, [0.0, 100.0], atol=1e-12)
    np.testing.assert_allclose(out.frequency.values, [1.0, 2.0, 3.0], rtol=1e-14)
    np.testing.assert_allclose(out.storage_modulus.values[1], [4e6, 5e6, 6e6], rtol=1e-14)
    assert out.storage_modulus.attrs["units"] == "Pa" and out.storage_modulus.attrs["original_units"] == "MPa"
    # the caller's object is untouched
    assert sweep.temperature.attrs["units"] == "K" and sweep.storage_modulus.values[0, 0] == 1.0


def test_conform_stays_lazy_on_dask():
    out = schema.conform(_sweep(chunk=True), "dma_sweep")
    assert isinstance(out.storage_modulus.data, da.Array)
    assert float(out.storage_modulus[1, 2]) == pytest.approx(6e6, rel=1e-14)


def test_conform_rejects_a_unit_of_the_wrong_kind_naming_the_variable():
    with pytest.raises(UnitError, match="storage_modulus"):
        schema.conform(_sweep(modulus_unit="m/s"), "dma_sweep")


def test_conform_psd_unit_depends_on_its_dimension():
    psd = xr.Dataset({"psd": ("wavenumber", [1.0, 2.0], {"units": "um^4"})},
                     coords={"wavenumber": ("wavenumber", [1.0, 2.0], {"units": "1/mm"})},
                     attrs={"psd_dimension": 2})
    out = schema.conform(psd, "psd")
    np.testing.assert_allclose(out.psd.values, [1e-24, 2e-24], rtol=1e-14)
    np.testing.assert_allclose(out.wavenumber.values, [1e3, 2e3], rtol=1e-14)
    with pytest.raises(UnitError, match="psd"):
        schema.conform(psd.assign_attrs(psd_dimension=1), "psd")   # m^4 is not a profile PSD unit
    with pytest.raises(SchemaError, match="psd_dimension"):
        schema.conform(psd.assign_attrs(psd_dimension=3), "psd")


@pytest.mark.parametrize("name, good, bad", [
    ("b", 10.0, 0.0), ("n", 0.5, 0.51), ("n", 0.1, 0.0), ("D1", 2.0, 3.0), ("temperature", -273.0, -273.15),
    ("modulus_ratio", 1e-3, -1.0), ("poisson", 0.5, 0.6), ("xi_par", 1e-9, 0.0),
])
def test_check_parameter_enforces_the_physical_range(name, good, bad):
    assert float(schema.check_parameter(name, good)) == good
    with pytest.raises(ModelError, match=name):
        schema.check_parameter(name, bad)


def test_check_parameter_rejects_non_finite_and_allows_explicit_ranges():
    with pytest.raises(ModelError, match="NaN or inf"):
        schema.check_parameter("tau0", [1e6, np.nan])
    assert float(schema.check_parameter("n", 0.7, allow=(0, 1))) == 0.7
    da_in = xr.DataArray([0.2, 0.3], dims="filler")
    assert isinstance(schema.check_parameter("n", da_in), xr.DataArray)


def test_flags_round_trip_names_bits_and_cf_attributes():
    table = Flags("flags", "model flags", ["a", "b", "c"])
    assert [table.bit(n) for n in table] == [1, 2, 4] and table.mask("a", "c") == 5
    assert table.names_of(6) == ["b", "c"]
    ds = table.attach(xr.Dataset(), xr.DataArray([0, 5, 2], dims="v"))
    assert ds["flags"].attrs["flag_masks"].tolist() == [1, 2, 4]
    assert ds["flag_c"].values.tolist() == [False, True, False]
    assert table.from_dataset(ds.drop_vars("flags")).values.tolist() == [0, 5, 2]
    assert table.any([0, 5, 2], "b").tolist() == [False, False, True]
    explicit = Flags("fit_flag", "fit flags", {"x": 1, "y": 8})
    assert explicit.names_of(9) == ["x", "y"]
    with pytest.raises(SchemaError):
        Flags("f", "f", {"x": 3})
