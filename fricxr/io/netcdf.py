"""The netCDF archive: exact round trips of every fricxr dataset kind.

netCDF-4 cannot hold everything an xarray Dataset can: it has no bool attributes, no
None, no dict or nested-list attributes, it turns fixed-width numpy strings (``<U3``)
into variable-length strings (read back as ``object``) and Python scalars into numpy
scalars.  :func:`to_netcdf` encodes those and writes one global attribute
``fricxr_encoding`` (JSON) saying what was encoded; :func:`open_dataset` decodes it so
that ``open_dataset(p).identical(ds)`` holds and attribute types are the original
ones.  A file written by plain ``ds.to_netcdf`` is restored as far as possible
(strings back to numpy unicode, numpy scalar attributes to Python scalars).
"""

from __future__ import annotations

import json
import os

import numpy as np
import xarray as xr

from ..errors import FricxrTypeError, ReadError
from . import _common as C

ENCODING_ATTR = "fricxr_encoding"
ENGINE = "netcdf4"


# --------------------------------------------------------------------------
# attributes
# --------------------------------------------------------------------------

def _encode_attrs(attrs: dict) -> tuple[dict, dict]:
    """netCDF-safe copy of ``attrs`` and a {name: type-tag} record for decoding."""
    out, tags = {}, {}
    for key, value in attrs.items():
        if isinstance(value, (bool, np.bool_)):
            out[key], tags[key] = np.int8(bool(value)), "bool"
        elif value is None:
            out[key], tags[key] = "", "none"
        elif isinstance(value, str):
            out[key] = value
        elif isinstance(value, int):
            out[key], tags[key] = np.int64(value), "int"
        elif isinstance(value, float):
            out[key], tags[key] = np.float64(value), "float"
        elif isinstance(value, np.generic):
            out[key] = value
        elif isinstance(value, np.ndarray):
            if value.dtype == bool:
                out[key], tags[key] = value.astype("int8"), "bool_array"
            elif value.dtype.kind in "US":
                out[key], tags[key] = json.dumps(value.tolist()), "str_array"
            else:
                out[key] = value
        elif isinstance(value, (dict, list, tuple)):
            try:
                out[key] = json.dumps(value)
            except TypeError:
                raise FricxrTypeError(
                    f"attribute {key!r}: {type(value).__name__} holding non-JSON values cannot be stored in netCDF; "
                    "convert it to strings or numbers first.") from None
            tags[key] = "tuple" if isinstance(value, tuple) else "json"
        else:
            raise FricxrTypeError(
                f"attribute {key!r} of type {type(value).__name__} cannot be stored in netCDF; use a string, a number, "
                "a list/dict of those, or a numpy array.")
    return out, tags


def _decode_attrs(attrs: dict, tags: dict | None) -> dict:
    out = {}
    for key, value in attrs.items():
        tag = (tags or {}).get(key)
        if tag == "bool":
            out[key] = bool(value)
        elif tag == "none":
            out[key] = None
        elif tag == "int":
            out[key] = int(value)
        elif tag == "float":
            out[key] = float(value)
        elif tag == "bool_array":
            out[key] = np.asarray(value).astype(bool)
        elif tag == "str_array":
            out[key] = np.array(json.loads(value))
        elif tag == "json":
            out[key] = json.loads(value)
        elif tag == "tuple":
            out[key] = tuple(json.loads(value))
        elif tags is None and isinstance(value, np.generic):
            out[key] = value.item()  # file not written by fricxr: prefer Python scalars
        else:
            out[key] = value
    return out


# --------------------------------------------------------------------------
# datasets
# --------------------------------------------------------------------------

def encode(ds: xr.Dataset) -> xr.Dataset:
    """netCDF-safe copy of ``ds`` with the ``fricxr_encoding`` record (input unchanged)."""
    if isinstance(ds, xr.DataArray):
        raise FricxrTypeError("to_netcdf: expected a Dataset; convert with da.to_dataset(name=...) first.")
    if not isinstance(ds, xr.Dataset):
        raise FricxrTypeError(f"to_netcdf: expected an xarray Dataset, got {type(ds).__name__}.")
    if ENCODING_ATTR in ds.attrs:
        raise FricxrTypeError(f"to_netcdf: attrs[{ENCODING_ATTR!r}] is reserved for fricxr; remove it.")
    out = ds.copy(deep=False)
    record = {"format": 1, "variables": {}, "attrs": {}}
    for name, var in out.variables.items():
        entry = {}
        kind = var.dtype.kind
        if kind in "US":
            entry["dtype"] = var.dtype.str
        elif kind == "O":
            entry["dtype"] = "object"
        attrs, tags = _encode_attrs(var.attrs)
        var.attrs = attrs
        if tags:
            entry["attrs"] = tags
        if entry:
            record["variables"][str(name)] = entry
    attrs, tags = _encode_attrs(ds.attrs)
    record["attrs"] = tags
    out.attrs = {**attrs, ENCODING_ATTR: json.dumps(record, sort_keys=True)}
    return out


def decode(ds: xr.Dataset) -> xr.Dataset:
    """Undo :func:`encode` on a Dataset read from netCDF (or tidy a plain xarray file)."""
    raw = ds.attrs.get(ENCODING_ATTR)
    record = json.loads(raw) if raw else None
    out = ds.copy(deep=False)
    variables = (record or {}).get("variables", {})
    coords, data = {}, {}
    for name, var in list(out.variables.items()):
        entry = variables.get(str(name), {})
        var.attrs = _decode_attrs(var.attrs, entry.get("attrs") if record else None)
        dtype = entry.get("dtype")
        if record is None and var.dtype.kind == "O" and _all_str(var):
            dtype = "str"
        if dtype and dtype != "object" and var.dtype != np.dtype(dtype):
            new = xr.Variable(var.dims, np.asarray(var.values).astype(dtype), var.attrs, var.encoding)
            (coords if name in out.coords else data)[name] = new
    if coords:
        out = out.assign_coords(coords)
    for name, new in data.items():
        out[name] = new
    attrs = {k: v for k, v in out.attrs.items() if k != ENCODING_ATTR}
    out.attrs = _decode_attrs(attrs, record.get("attrs", {}) if record else None)
    return out


def _all_str(var) -> bool:
    values = np.asarray(var.values).ravel()
    return values.size > 0 and all(isinstance(v, str) for v in values)


def to_netcdf(ds: xr.Dataset, path, **kwargs) -> None:
    """Write ``ds`` to a netCDF-4 file so that :func:`open_dataset` gives it back identically.

    Bool variables and attributes, None, dict/list attributes, fixed-width string
    dtypes and Python scalar attribute types are encoded (record in the global
    attribute ``fricxr_encoding``).  Keyword arguments go to ``xarray.Dataset.to_netcdf``.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ReadError(f"{path}: is a directory; give a file name such as {os.path.join(path, 'data.nc')!r}.")
    kwargs.setdefault("engine", ENGINE)
    kwargs.setdefault("format", "NETCDF4")
    encode(ds).to_netcdf(path, **kwargs)


def open_dataset(path, *, chunks=None, **kwargs) -> xr.Dataset:
    """Open a netCDF file written by fricxr (or plain xarray) and restore what encoding lost.

    Parameters
    ----------
    path : str or path-like
    chunks : optional
        Passed to xarray (dask arrays, lazy).  Without it the data are loaded into
        memory and the file is closed, so that a corrupt file fails here.

    Raises
    ------
    ReadError
        Missing, empty, truncated or corrupt file (the message names it).
    """
    p = C.check_path(path)
    kwargs.setdefault("engine", ENGINE)
    try:
        if chunks is None:
            with xr.open_dataset(p, **kwargs) as src:
                ds = src.load()
        else:
            ds = xr.open_dataset(p, chunks=chunks, **kwargs)
    except (OSError, RuntimeError, ValueError, KeyError, IndexError) as exc:
        size = p.stat().st_size
        raise ReadError(
            f"{p}: cannot be read as netCDF ({type(exc).__name__}: {exc}); the file ({size} bytes) is truncated, "
            "corrupt or not netCDF. Re-create it with fricxr.io.to_netcdf.") from None
    return decode(ds)


__all__ = ["to_netcdf", "open_dataset", "encode", "decode", "ENCODING_ATTR"]
