"""netCDF archive: every dataset kind round-trips exactly (fricxr.io.to_netcdf + open_dataset)."""

import json
import warnings

import lmfit
import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, ReadError, fitresult, schema
from fricxr.io import open_dataset, read_dma, read_friction, read_profile, read_shift_table, to_netcdf
from fricxr.io.netcdf import ENCODING_ATTR


def _roundtrip(ds, tmp_path, name="x.nc"):
    p = tmp_path / name
    to_netcdf(ds, p)
    back = open_dataset(p)
    xr.testing.assert_identical(back, ds)
    for key in list(ds.variables):
        assert back[key].dtype == ds[key].dtype, key
        assert back[key].attrs == ds[key].attrs, key
    for key, value in ds.attrs.items():
        assert type(back.attrs[key]) is type(value), key
    assert ENCODING_ATTR not in back.attrs
    return back


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **k)


def test_dma_sweep_with_nan_mask_and_provenance(ares, tmp_path):
    ds = _quiet(read_dma, ares)
    back = _roundtrip(ds, tmp_path)
    assert int(back.loss_modulus.isnull().sum()) == 1
    assert back.attrs["source_sha256"] == ds.attrs["source_sha256"]
    assert json.loads(back.attrs["masked_points"])[0]["temperature"] == -40.0
    assert json.loads(back.attrs["io.read_dma_parameters"])["format"] == "trios"


def test_shifts_and_master(pyvisco, tmp_path):
    from fricxr.io import read_master_curve

    _roundtrip(read_shift_table(pyvisco / "examples/freq_Eplexor_master.xls"), tmp_path, "s.nc")
    _roundtrip(read_master_curve(pyvisco / "examples/freq_Eplexor_master_shear.xls"), tmp_path, "m.nc")


def test_profile_with_dropouts(captif, tmp_path):
    ds = _quiet(read_profile, captif / "20211011_aylesbury_dec_station_0.dat")
    back = _roundtrip(ds, tmp_path)
    assert int(back.height.isnull().sum()) == int(ds.height.isnull().sum()) > 2000


def test_areal_profile_and_lines(tmp_path):
    rng = np.random.default_rng(0)
    a = constructors.areal_profile_dataset(rng.normal(size=(4, 20)), np.arange(20) * 1e-6, np.arange(4) * 2e-6)
    _roundtrip(a, tmp_path, "a.nc")
    b = constructors.profile_dataset(rng.normal(size=(3, 20)), dx=1e-6, lines=[0, 1, 2])
    _roundtrip(b, tmp_path, "b.nc")


def test_friction_string_coords_and_bools(tmp_path):
    mu = np.arange(2 * 2 * 2 * 3, dtype=float).reshape(2, 2, 2, 3) / 30
    mu[0, 1, 0, 2] = np.nan
    ds = constructors.friction_dataset([1e-5, 1e-3, 3e-2], mu, dims=("filler", "substrate", "condition", "velocity"),
                         coords={"filler": [0.0, 40.0], "substrate": ["granite", "asphalt"],
                                 "condition": ["wet", "dry"]})
    ds = ds.assign_coords(sample=("filler", np.array(["S0K", "S4K"])))
    ds["valid"] = (("filler", "velocity"), np.array([[True, False, True], [True, True, False]]))
    ds.attrs.update(flag=True, nothing=None, meta={"a": [1, 2]}, n=3, ratio=0.5, names=["x", "y"],
                    arr=np.array([1.0, np.nan]), barr=np.array([True, False]))
    ds.mu.attrs["fitted"] = False
    back = _roundtrip(ds, tmp_path)
    assert back.valid.dtype == bool and back.sample.dtype == np.dtype("<U3")
    assert back.attrs["flag"] is True and back.attrs["nothing"] is None and back.mu.attrs["fitted"] is False
    assert back.attrs["meta"] == {"a": [1, 2]} and back.attrs["names"] == ["x", "y"]
    assert back.attrs["barr"].dtype == bool


def test_friction_reader_output(tmp_path):
    p = tmp_path / "f.csv"
    p.write_text("velocity,mu,sample,filler,condition\nmm/s,1,,phr,\n0.1,0.5,S0K,0,wet\n1,0.6,S0K,0,wet\n"
                 "0.1,0.9,S4K,40,dry\n")
    _roundtrip(read_friction(p), tmp_path)


def _fit_dataset():
    x = np.linspace(0, 1, 30)
    y = 2.0 * x + 0.5 + 0.01 * np.sin(40 * x)
    model = lmfit.models.LinearModel()
    res = model.fit(y, model.make_params(slope=1, intercept=0), x=x)
    return fitresult.to_dataset(res, units={"slope": "Pa", "intercept": "Pa"})


def test_fit_result(tmp_path):
    ds = _fit_dataset()
    back = _roundtrip(ds, tmp_path)
    assert back.correlation.dims == ("parameter", "parameter_2")
    np.testing.assert_array_equal(back.correlation.values, ds.correlation.values)
    assert float(back.slope_stderr) == float(ds.slope_stderr) > 0
    p = fitresult.parameters(back)
    assert p["slope"].value == pytest.approx(2.0, abs=0.01)
    assert p["slope"].correl["intercept"] == pytest.approx(float(ds.correlation.sel(parameter="slope", parameter_2="intercept")))
    stacked = xr.concat([ds, ds], dim=xr.DataArray(np.array(["granite", "asphalt"]), dims="substrate", name="substrate"))
    _roundtrip(stacked, tmp_path, "stack.nc")


def test_plain_xarray_roundtrip(ares, tmp_path):
    """Files written by plain ds.to_netcdf open with fricxr.open_dataset as far as xarray allows."""
    ds = _quiet(read_dma, ares)
    fit = _fit_dataset()
    for k, d in enumerate((ds, fit)):
        p = tmp_path / f"plain{k}.nc"
        d.to_netcdf(p)
        back = open_dataset(p)
        xr.testing.assert_identical(back, d)
        assert all(type(back.attrs[a]) is type(v) for a, v in d.attrs.items() if isinstance(v, (int, float, str)))


def test_input_not_modified(tmp_path):
    ds = constructors.profile_dataset(np.ones(20), dx=1.0, attrs={"flag": True})
    to_netcdf(ds, tmp_path / "p.nc")
    assert ds.attrs == {"flag": True}


def test_dask_chunked_open(ares, tmp_path):
    pytest.importorskip("dask")
    ds = _quiet(read_dma, ares)
    to_netcdf(ds, tmp_path / "d.nc")
    lazy = open_dataset(tmp_path / "d.nc", chunks={"temperature": 5})
    assert lazy.storage_modulus.chunks is not None
    xr.testing.assert_identical(lazy.compute(), ds)
    lazy.close()


def test_truncated_and_corrupt(ares, tmp_path):
    ds = _quiet(read_dma, ares)
    good = tmp_path / "good.nc"
    to_netcdf(ds, good)
    raw = good.read_bytes()
    cut = tmp_path / "truncated.nc"
    cut.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ReadError, match=r"truncated\.nc.*truncated, corrupt or not netCDF"):
        open_dataset(cut)
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"this is not a netCDF file\n" * 10)
    with pytest.raises(ReadError, match=r"junk\.nc"):
        open_dataset(junk)
    with pytest.raises(ReadError, match="no such file"):
        open_dataset(tmp_path / "missing.nc")
    with pytest.raises(ReadError, match="is a directory"):
        open_dataset(tmp_path)


def test_dask_chunked_write(ares, tmp_path):
    pytest.importorskip("dask")
    ds = _quiet(read_dma, ares)
    to_netcdf(ds.chunk({"temperature": 4}), tmp_path / "c.nc")
    xr.testing.assert_identical(open_dataset(tmp_path / "c.nc"), ds)


from hypothesis import given, settings, strategies as st  # noqa: E402

_labels = st.lists(st.text(alphabet="abcdefgµ°äK- ", min_size=1, max_size=6), min_size=1, max_size=3, unique=True)


@settings(max_examples=25, deadline=None)
@given(subs=_labels, conds=st.lists(st.sampled_from(["wet", "dry"]), min_size=1, max_size=2, unique=True),
       nv=st.integers(1, 5), seed=st.integers(0, 2**16), flag=st.booleans(),
       nan_frac=st.floats(0, 1))
def test_roundtrip_property(tmp_path_factory, subs, conds, nv, seed, flag, nan_frac):
    rng = np.random.default_rng(seed)
    mu = rng.uniform(0, 2, size=(len(subs), len(conds), nv))
    mu[rng.uniform(size=mu.shape) < nan_frac] = np.nan
    ds = constructors.friction_dataset(np.sort(rng.uniform(1e-6, 1, nv)) + np.arange(nv), mu,
                         dims=("substrate", "condition", "velocity"),
                         coords={"substrate": subs, "condition": conds})
    ds.attrs.update(flag=flag, count=int(seed), label=subs[0], weights=list(rng.uniform(size=2)))
    p = tmp_path_factory.mktemp("h") / "r.nc"
    to_netcdf(ds, p)
    back = open_dataset(p)
    xr.testing.assert_identical(back, ds)
    assert back.attrs == ds.attrs and back.substrate.dtype == ds.substrate.dtype


def test_prony_and_time_like_units(tmp_path):
    """Prony representation (THEORY.md §11.1); variables in 's'/'seconds'/'days' stay floats, not timedeltas."""
    ds = xr.Dataset(
        {"relaxation_strength": (("filler", "relaxation_time"), np.ones((2, 3)), {"units": "Pa"}),
         "equilibrium_modulus": (("filler",), [1e6, 2e6], {"units": "Pa"}),
         "duration": ((), 5.0, {"units": "seconds"}), "age": (("filler",), [1.0, 2.0], {"units": "days"})},
        coords={"relaxation_time": ("relaxation_time", [1e-3, 1e-2, 1e-1], {"units": "s"}),
                "filler": ("filler", [0.0, 40.0], {"units": "phr"})},
        attrs={"representation": "prony", "deformation": "shear", "reference_temperature": 20.0,
               "frequency_min": 0.1, "frequency_max": 100.0})
    back = _roundtrip(ds, tmp_path)
    assert back.duration.dtype == np.float64 and back.age.dtype == np.float64


@pytest.mark.parametrize("name", ["a/b", " lead", "trail ", "x" * 300, "-dash", "tab\there"])
def test_names_netcdf_cannot_store_are_refused_before_writing(tmp_path, name):
    # these reached the netCDF library and came back as its RuntimeError/ValueError inside a WriteError
    from fricxr.errors import FricxrTypeError

    ds = xr.Dataset({name: ("x", [1.0, 2.0])})
    with pytest.raises(FricxrTypeError, match=r"cannot be stored in netCDF.*rename it"):
        to_netcdf(ds, tmp_path / "a.nc")
    with pytest.raises(FricxrTypeError, match="cannot be stored"):
        to_netcdf(xr.Dataset({"v": (name, [1.0])}), tmp_path / "b.nc")     # as a dimension
    assert not list(tmp_path.iterdir())                                               # nothing left behind


def test_group_names_netcdf_cannot_store_are_refused(tmp_path):
    from fricxr.errors import FricxrTypeError

    with pytest.raises(FricxrTypeError, match=r"group 'a/\.\./c': name '\.\.' cannot be stored"):
        to_netcdf({"a/../c": xr.Dataset({"v": ("x", [1.0])})}, tmp_path / "t.nc")
    to_netcdf({"µ_stage": xr.Dataset({"v": ("x", [1.0])})}, tmp_path / "ok.nc")
    assert float(open_dataset(tmp_path / "ok.nc", group="µ_stage")["v"][0]) == 1.0
