"""netCDF archive: exact attribute round trips, atomic writes, clear errors, trees."""

import datetime
import os

import numpy as np
import pytest
import xarray as xr

from fricxr.errors import DataQualityWarning, FricxrTypeError, OutputExistsError, ReadError, WriteError
from fricxr.io import _files
from fricxr.io import open_dataset, open_datatree, to_netcdf

ATTRS = {
    "flag": True, "np_flag": np.bool_(False), "nothing": None, "int_keys": {1: "a", (2, 3): [1, 2.5]},
    "pair": (1, "x"), "nul": "a\x00b", "half": np.float16(1.5), "z": 1 + 2j, "npz": np.complex128(1 - 1j),
    "when": datetime.datetime(2020, 1, 2, 3, 4, 5), "day": datetime.date(2021, 5, 6),
    "npwhen": np.datetime64("2020-01-01"), "one": np.array([1.0]), "grid": np.arange(6).reshape(2, 3),
    "empty_array": np.array([]), "huge": 2 ** 70, "npstr": np.str_("x"), "_private": 3,
    "mixed": [1, None, "x", {"k": 1}], "strings": np.array(["ab", "c"]), "i8": np.int8(3),
    "u64": np.uint64(2 ** 63), "f4": np.array([1, 2], dtype="f4"), "bools": np.array([True, False]),
    "blank": "", "surrogate": "\udc80x", "fricxr_encoding": "user text", "inf": float("inf"),
    "a/b": 1, " lead": 2, "tab\there": 3, "e\u0301": 4, "\ud800": 5, "-x": 6,
}


def _same(a, b):
    if isinstance(b, (np.ndarray, np.generic)):
        return type(a) is type(b) and a.dtype == b.dtype and np.array_equal(a, b)
    return type(a) is type(b) and a == b


def _dataset():
    return xr.Dataset(
        {"v": ("x", [1.0, 2.0, np.nan], {"_FillValue": 1.0, "scale_factor": 2.0, "missing_value": 2.0,
                                          "units": "days since 2000-01-01", "add_offset": 5, "calendar": "noleap"}),
         "labels": ("x", np.array(["a", None, "c"], dtype=object)),
         "half": ("x", np.array([1, 2, 3], dtype="f2")),
         "fixed": ("x", np.array(["a", "bb", "ccc"])),
         "ok": ("x", np.array([True, False, True])),
         "modulus": ("x", np.array([1e6 + 2e5j, np.nan + 1j, -3.5e-300j])),
         "nul": ("x", np.array(["a\x00b", "c", "\udc80"])),
         "nul_obj": ("x", np.array(["a\x00", None, "ok"], dtype=object)),
         "z64": (("x", "y"), (np.arange(6).reshape(3, 2) * np.complex64(1 - 0.5j)).astype("c8"))},
        coords={"x": [1, 2, 3]}, attrs=ATTRS)


def test_every_attribute_type_round_trips_exactly(tmp_path):
    ds = _dataset()
    back = open_dataset(to_netcdf(ds, tmp_path / "a.nc"))
    xr.testing.assert_identical(back, ds)
    for key, value in ATTRS.items():
        assert _same(back.attrs[key], value), key
    # the reserved variable attrs are kept as attrs, not applied: 1.0 stays 1.0, 2.0 stays 2.0
    np.testing.assert_array_equal(back.v.values, [1.0, 2.0, np.nan])
    assert back.v.attrs["_FillValue"] == 1.0 and back.v.dtype == np.float64
    assert back.half.dtype == np.float16 and back.fixed.dtype == np.dtype("<U3")
    assert back.labels.values[0] == "a" and np.isnan(back.labels.values[1])
    assert back.modulus.dtype == np.complex128 and back.z64.dtype == np.complex64 and "fricxr_complex_part" not in back.dims


def test_plain_xarray_reads_the_file(tmp_path):
    p = to_netcdf(_dataset(), tmp_path / "a.nc")
    with xr.open_dataset(p, engine="netcdf4") as plain:
        np.testing.assert_array_equal(plain.v.values, [1.0, 2.0, np.nan])


@pytest.mark.parametrize("bad, match", [
    (lambda ds: ds.assign(o=("x", np.array([1, "a", object()], dtype=object))), "object arrays"),
    (lambda ds: ds.assign_attrs(f=lambda: 1), "cannot be stored"),
    (lambda ds: ds.assign_attrs({3: 1}), "attribute name"),
    (lambda ds: ds.stack(s=["x"]), "multi-index"),
])
def test_unstorable_content_is_a_clear_error_and_writes_nothing(tmp_path, bad, match):
    p = tmp_path / "a.nc"
    with pytest.raises(FricxrTypeError, match=match):
        to_netcdf(bad(_dataset()), p)
    assert os.listdir(tmp_path) == []


def test_existing_file_is_never_replaced_silently(tmp_path):
    p = to_netcdf(_dataset(), tmp_path / "a.nc")
    before = p.read_bytes()
    with pytest.raises(OutputExistsError, match="overwrite=True"):
        to_netcdf(_dataset().assign(v=("x", [7.0, 8.0, 9.0])), p)
    assert p.read_bytes() == before
    to_netcdf(_dataset().assign(v=("x", [7.0, 8.0, 9.0])), p, overwrite=True)
    np.testing.assert_array_equal(open_dataset(p).v.values, [7.0, 8.0, 9.0])
    assert isinstance(OutputExistsError("x"), FileExistsError)


def test_failed_write_halfway_keeps_old_file_and_leaves_no_stub(tmp_path, monkeypatch):
    p = to_netcdf(_dataset(), tmp_path / "a.nc")
    before = p.read_bytes()
    real = xr.Dataset.dump_to_store

    def half(self, store, *a, **k):  # writes part of the file, then fails like a full disk
        real(self, store, *a, **k)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "dump_to_store", half)
    with pytest.raises(WriteError, match="left unchanged"):
        to_netcdf({"a": _dataset(), "b": _dataset()}, p, overwrite=True)
    with pytest.raises(WriteError, match="no file was created"):
        to_netcdf(_dataset(), tmp_path / "new.nc")
    assert p.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["a.nc"]


def test_output_folder_errors(tmp_path, monkeypatch):
    with pytest.raises(WriteError, match="no such directory"):
        to_netcdf(_dataset(), tmp_path / "missing" / "deeper" / "a.nc")
    with pytest.raises(WriteError, match="is a directory"):
        to_netcdf(_dataset(), tmp_path)
    import tempfile

    def read_only(*a, **k):
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    with pytest.raises(WriteError, match="Read-only file system"):
        to_netcdf(_dataset(), tmp_path / "a.nc")
    monkeypatch.setattr(_files.os, "access", lambda *a, **k: False)
    with pytest.raises(WriteError, match="not writable"):
        to_netcdf(_dataset(), tmp_path / "a.nc")


def test_read_errors_name_the_cause(tmp_path, monkeypatch):
    p = to_netcdf({"dma": _dataset(), "surface": {"psd": _dataset()}}, tmp_path / "a.nc")
    with pytest.raises(ReadError, match=r"no group 'nope'; its groups are \['/dma', '/surface', '/surface/psd'\]"):
        open_dataset(p, group="nope")
    with pytest.raises(ReadError, match="no such directory"):
        open_dataset(tmp_path / "nodir" / "a.nc")
    with pytest.raises(ReadError, match="no such file"):
        open_dataset(tmp_path / "b.nc")
    xr.testing.assert_identical(open_dataset(p, group="surface/psd"), _dataset())
    monkeypatch.setattr(_files.os, "access", lambda *a, **k: False)
    with pytest.raises(ReadError, match="permission denied"):
        open_dataset(p)


def test_unreadable_bytes_are_a_read_error(tmp_path, monkeypatch):
    p = tmp_path / "t.csv"
    p.write_text("x,z\n1,2\n")

    def deny(self):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(type(p), "read_bytes", deny)
    with pytest.raises(ReadError, match="permission denied"):
        _files.read_bytes(p)


@pytest.mark.parametrize("record", ["{not json", "[1, 2]", '{"variables": 3}'])
def test_damaged_encoding_record_warns_and_reads(tmp_path, record):
    ds = xr.Dataset({"a": ("x", [1.0, 2.0])}, attrs={"n": np.int8(1)})
    p = tmp_path / "d.nc"
    ds.assign_attrs(fricxr_encoding=record).to_netcdf(p, engine="netcdf4")
    with pytest.warns(DataQualityWarning, match="damaged"):
        back = open_dataset(p)
    np.testing.assert_array_equal(back.a.values, [1.0, 2.0])
    assert back.attrs == {"n": 1}


def _products():
    t = np.array([0.0, 20.0, 40.0])
    shifts = xr.Dataset({"log_aT": ("temperature", [2.0, 0.0, -1.5], {"units": "1"})},
                        coords={"temperature": ("temperature", t, {"units": "degC"})},
                        attrs={"reference_temperature": 20.0, "history": "read_shift_table"})
    mu = xr.Dataset({"mu": ("velocity", [0.9, 1.1], {"units": "1"}),
                     "mu_flag": ("velocity", np.array([0, 3], "int32"),
                                 {"flag_masks": np.array([1, 2], "int32"), "flag_meanings": "a b"})},
                    coords={"velocity": ("velocity", [0.01, 1.0], {"units": "m/s"})}, attrs={"converged": True})
    return {"dma": {"shifts": shifts}, "friction": {"measured": mu, "simulated": mu.assign(mu=mu.mu * 1.01)}}


def test_tree_round_trip_from_dict_and_datatree(tmp_path):
    products = _products()
    tree = open_datatree(to_netcdf(products, tmp_path / "all.nc"))
    assert set(tree.groups) == {"/", "/dma", "/dma/shifts", "/friction", "/friction/measured", "/friction/simulated"}
    for stage, items in products.items():
        for name, ds in items.items():
            got = tree[f"{stage}/{name}"].to_dataset(inherit=False)
            xr.testing.assert_identical(got, ds)
            assert got.attrs == ds.attrs
    assert tree["friction/measured"].attrs["converged"] is True
    assert tree["friction/measured"]["mu_flag"].attrs["flag_masks"].tolist() == [1, 2]
    again = open_datatree(to_netcdf(tree, tmp_path / "again.nc"))
    assert again.identical(tree)
    with pytest.warns(DataQualityWarning, match="open_datatree"):
        root = open_dataset(tmp_path / "all.nc")
    assert not root.variables
    plain = xr.open_datatree(tmp_path / "all.nc", engine="netcdf4")
    np.testing.assert_array_equal(plain["dma/shifts"]["log_aT"].values, [2.0, 0.0, -1.5])
    assert plain["dma/shifts"]["temperature"].attrs["units"] == "degC"


def test_open_datatree_of_a_flat_file_and_bad_inputs(tmp_path):
    ds = _products()["dma"]["shifts"]
    tree = open_datatree(to_netcdf(ds, tmp_path / "flat.nc"))
    xr.testing.assert_identical(tree.to_dataset(), ds)
    with pytest.raises(FricxrTypeError, match="dict of stage"):
        to_netcdf([ds], tmp_path / "x.nc")
    with pytest.raises(FricxrTypeError, match="group name"):
        to_netcdf({"": ds}, tmp_path / "x.nc")
    tree = open_datatree(to_netcdf({"dma": ds, "/": xr.Dataset(attrs={"title": "run 1"})}, tmp_path / "r.nc"))
    assert tree.attrs == {"title": "run 1"} and tree["dma"].to_dataset().identical(ds)
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(range(200)))
    with pytest.raises(ReadError, match="truncated"):
        open_datatree(junk)
