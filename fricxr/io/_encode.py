"""Encoding of Datasets for exact netCDF round trips: attributes and values netCDF cannot hold are
tagged (JSON, escapes, complex parts) and restored (:func:`encode`, :func:`decode`).
"""

from __future__ import annotations

import datetime as _dt
import json
import re
import unicodedata
import warnings

import numpy as np
import xarray as xr

from .. import _json
from ..errors import DataQualityWarning, FricxrTypeError, ReadError


ENCODING_ATTR = "fricxr_encoding"
ENGINE = "netcdf4"

#: variable attributes that xarray or netCDF interpret as encoding; stored under a prefix
_RESERVED = ("_FillValue", "missing_value", "scale_factor", "add_offset", "_Unsigned", "calendar", "dtype",
             "coordinates", "compress", "_Encoding", "chunksizes", "contiguous", "zlib", "complevel",
             "shuffle", "fletcher32", "endian", "least_significant_digit", "_NCProperties", "_Netcdf4Dimid",
             "_Netcdf4Coordinates", "_nc3_strict", "flag_values_", "units_")
_ESCAPE = "fricxr_attr__"
_COMPLEX_DIM = "fricxr_complex_part"
#: numpy dtypes that netCDF-4 attributes hold natively
_NATIVE = {np.dtype(t) for t in ("i1", "u1", "i2", "u2", "i4", "u4", "i8", "u8", "f4", "f8")}


# --------------------------------------------------------------------------
# typed JSON: exact for nested Python / numpy values
# --------------------------------------------------------------------------

def _to_tagged(obj, where, depth=0):
    """JSON-able form of ``obj`` that :func:`_from_tagged` turns back into an identical value."""
    if depth > _json.MAX_VALUE_DEPTH:
        raise FricxrTypeError(f"{where}: the value is nested deeper than {_json.MAX_VALUE_DEPTH} levels of "
                              "containers; netCDF archives hold shallower values (flatten it or store it as text).")
    if isinstance(obj, np.generic):  # first: np.str_ and np.float64 are also str and float
        if obj.dtype.kind in "Mm":
            return {"__np__": obj.dtype.str, "v": str(obj)}
        if obj.dtype.kind in "OV":
            raise FricxrTypeError(f"{where}: numpy {obj.dtype} value cannot be stored in netCDF.")
        return {"__np__": obj.dtype.str, "v": _to_tagged(obj.item(), where, depth + 1)}
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, int) and not isinstance(obj, np.generic):
        return obj
    if isinstance(obj, float) and not isinstance(obj, np.generic):
        return {"__float__": repr(obj)} if not np.isfinite(obj) else obj
    if isinstance(obj, complex) and not isinstance(obj, np.generic):
        return {"__complex__": [repr(float(obj.real)), repr(float(obj.imag))]}
    if isinstance(obj, np.generic):
        if obj.dtype.kind in "MmOV":
            if obj.dtype.kind in "Mm":
                return {"__np__": obj.dtype.str, "v": str(obj)}
            raise FricxrTypeError(f"{where}: numpy {obj.dtype} value cannot be stored in netCDF.")
        return {"__np__": obj.dtype.str, "v": _to_tagged(obj.item(), where, depth + 1)}
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "OV":
            raise FricxrTypeError(f"{where}: numpy {obj.dtype} arrays cannot be stored as attributes; "
                                  "convert to a numeric or string array.")
        vals = [str(v) for v in obj.ravel()] if obj.dtype.kind in "Mm" else [_to_tagged(v, where, depth + 1) for v in obj.ravel().tolist()]
        return {"__nd__": obj.dtype.str, "shape": list(obj.shape), "v": vals}
    if isinstance(obj, tuple):
        return {"__tuple__": [_to_tagged(v, where, depth + 1) for v in obj]}
    if isinstance(obj, list):
        return [_to_tagged(v, where, depth + 1) for v in obj]
    if isinstance(obj, dict):
        if all(isinstance(k, str) for k in obj) and not any(k.startswith("__") for k in obj):
            return {k: _to_tagged(v, where, depth + 1) for k, v in obj.items()}
        return {"__dict__": [[_to_tagged(k, where, depth + 1), _to_tagged(v, where, depth + 1)] for k, v in obj.items()]}
    if isinstance(obj, _dt.datetime):
        return {"__datetime__": obj.isoformat()}
    if isinstance(obj, _dt.date):
        return {"__date__": obj.isoformat()}
    raise FricxrTypeError(
        f"{where}: a value of type {type(obj).__name__} cannot be stored in netCDF; use strings, numbers, bools, "
        "None, numpy arrays, or lists/tuples/dicts of those.")


#: widest element a stored dtype may declare [bytes]: '<U100000000' in a 40-byte record would
#: otherwise allocate 800 MB per element on reading
MAX_ITEMSIZE = 1 << 20


def _safe_dtype(text):
    dt = np.dtype(str(text))
    if dt.kind not in "biufcUSMm":
        raise ValueError(f"dtype {text!r} not allowed")
    if dt.itemsize > MAX_ITEMSIZE:
        raise ValueError(f"dtype {text!r} declares {dt.itemsize} bytes per element (at most {MAX_ITEMSIZE})")
    return dt


def _from_tagged(obj):
    if isinstance(obj, list):
        return [_from_tagged(v) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if len(obj) == 1:
        (key, val), = obj.items()
        if key == "__float__":
            return float(val)
        if key == "__complex__":
            return complex(float(val[0]), float(val[1]))
        if key == "__tuple__":
            return tuple(_from_tagged(v) for v in val)
        if key == "__dict__":
            return {_hashable(_from_tagged(k)): _from_tagged(v) for k, v in val}
        if key == "__datetime__":
            return _dt.datetime.fromisoformat(val)
        if key == "__date__":
            return _dt.date.fromisoformat(val)
    if set(obj) == {"__np__", "v"}:
        dt = _safe_dtype(obj["__np__"])
        return np.array(_from_tagged(obj["v"]) if dt.kind not in "Mm" else obj["v"], dtype=dt)[()]
    if set(obj) == {"__nd__", "shape", "v"}:
        dt = _safe_dtype(obj["__nd__"])
        vals = obj["v"] if dt.kind in "Mm" else [_from_tagged(v) for v in obj["v"]]
        return np.array(vals, dtype=dt).reshape([int(n) for n in obj["shape"]])
    return {k: _from_tagged(v) for k, v in obj.items()}


def _hashable(k):
    return tuple(_hashable(v) for v in k) if isinstance(k, list) else k


# --------------------------------------------------------------------------
# attributes
# --------------------------------------------------------------------------

def _tjson(value, where):
    return json.dumps(_to_tagged(value, where), allow_nan=False)  # at most 3 JSON levels per container level


def _encode_attrs(attrs: dict, where: str, variable: bool) -> tuple[dict, dict]:
    """netCDF-safe copy of ``attrs`` and a {name: type-tag} record for decoding."""
    out, tags = {}, {}
    for key, value in attrs.items():
        if not isinstance(key, str):
            raise FricxrTypeError(f"{where}: attribute name {key!r} is a {type(key).__name__}; netCDF attribute names "
                                  "are strings.")
        name = key
        time_units = (variable and key == "units" and isinstance(value, str) and " since " in value)
        if (key == ENCODING_ATTR or key.startswith(_ESCAPE) or (variable and key in _RESERVED) or key.startswith("_")
                or time_units or not _legal_name(key)):
            name = _ESCAPE + key
            if not _legal_name(name):
                name = f"{_ESCAPE}{len(tags.get('__renamed__', {}))}"
            tags.setdefault("__renamed__", {})[name] = key
        w = f"{where}: attribute {key!r}"
        if isinstance(value, (bool, np.bool_)):
            out[name], tags[name] = np.int8(bool(value)), ("bool" if isinstance(value, bool) else "np_bool")
        elif value is None:
            out[name], tags[name] = "", "none"
        elif isinstance(value, str) and not isinstance(value, np.str_):
            if "\x00" in value or not _utf8(value):
                out[name], tags[name] = _tjson(value, w), "tjson"
            else:
                out[name] = value
        elif isinstance(value, np.str_):
            out[name], tags[name] = _tjson(str(value), w), "np_str"
        elif isinstance(value, int) and not isinstance(value, np.generic):
            if -2**63 <= value < 2**63:
                out[name], tags[name] = np.int64(value), "int"
            else:
                out[name], tags[name] = _tjson(value, w), "tjson"
        elif isinstance(value, float) and not isinstance(value, np.generic):
            out[name], tags[name] = np.float64(value), "float"
        elif isinstance(value, np.generic) and value.dtype in _NATIVE:
            out[name] = value
        elif isinstance(value, np.ndarray) and value.ndim == 1 and value.size and value.dtype in _NATIVE:
            out[name], tags[name] = value, f"array:{value.dtype.str}"
        elif isinstance(value, np.ndarray) and value.ndim == 1 and value.size and value.dtype == bool:
            out[name], tags[name] = value.astype("int8"), "bool_array"
        else:
            out[name], tags[name] = _tjson(value, w), "tjson"
    return out, tags


_ILLEGAL = re.compile(r"[\x00-\x1f\x7f/]")


def _legal_name(name: str) -> bool:
    """True if netCDF-4 stores ``name`` as it is (letters/digits/_/UTF-8 first, no control chars, NFC)."""
    if not name or name[0] in " -.+@#" or name.endswith(" ") or _ILLEGAL.search(name):
        return False
    if not (name[0].isalnum() or name[0] == "_" or ord(name[0]) > 127):
        return False
    return _utf8(name) and unicodedata.normalize("NFC", name) == name


def _check_stored_name(name, where: str, what: str) -> None:
    """Refuse a variable, dimension or group name netCDF-4 cannot store, before the library fails on it."""
    text = str(name)
    if _legal_name(text) and len(text.encode("utf-8")) <= 256:
        return
    fix = text.strip().replace("/", "_").lstrip(" -.+@#") or "name"
    raise FricxrTypeError(
        f"{where}: {what} name {text[:80]!r} cannot be stored in netCDF (a name starts with a letter, digit, '_' or a "
        "non-ASCII character, has no '/' or control characters, does not end with a space and has at most 256 "
        + (f"bytes); rename it, e.g. {fix[:40]!r}." if what.startswith("group") else
           f"bytes); rename it, e.g. ds.rename({{{text[:40]!r}: {fix[:40]!r}}})."))


def _needs_json(text: str) -> bool:
    """netCDF strings end at NUL and must be UTF-8: such strings are stored JSON-escaped."""
    return "\x00" in text or not _utf8(text)


def _utf8(text):
    try:
        text.encode("utf-8")
        return True
    except UnicodeEncodeError:
        return False


def _decode_value(value, tag):
    if tag == "bool":
        return bool(value)
    if tag == "np_bool":
        return np.bool_(bool(value))
    if tag == "none":
        return None
    if tag == "int":
        return int(value)
    if tag == "float":
        return float(value)
    if tag == "np_str":
        return np.str_(_json.loads(value))
    if isinstance(tag, str) and tag.startswith("array:"):
        return np.atleast_1d(np.asarray(value)).astype(_safe_dtype(tag[6:]))
    if tag == "bool_array":
        return np.atleast_1d(np.asarray(value)).astype(bool)
    if tag == "str_array":  # files of fricxr <= 0.1
        return np.array(_json.loads(value))
    if tag == "json":
        return _json.loads(value)
    if tag == "tuple":
        return tuple(_json.loads(value))
    if tag == "tjson":
        return _from_tagged(_json.loads(value))
    raise ValueError(f"unknown tag {tag!r}")


def _decode_attrs(attrs: dict, tags, where: str) -> dict:
    out = {}
    tags = tags if isinstance(tags, dict) else {}
    renamed = tags.get("__renamed__") if isinstance(tags.get("__renamed__"), dict) else {}
    for key, value in attrs.items():
        tag = tags.get(key)
        name = renamed.get(key, key) if isinstance(renamed.get(key, key), str) else key
        if tag is None:
            out[name] = value
            continue
        try:
            out[name] = _decode_value(value, tag)
        except (ValueError, TypeError, KeyError, IndexError, AttributeError, OverflowError) as exc:
            warnings.warn(f"{where}: attribute {key!r} could not be decoded as {tag!r} ({exc}); kept as stored.",
                          DataQualityWarning, stacklevel=4)
            out[name] = value
    return out


# --------------------------------------------------------------------------
# datasets
# --------------------------------------------------------------------------

def encode(ds: xr.Dataset, *, where: str = "to_netcdf") -> xr.Dataset:
    """netCDF-safe copy of ``ds`` with the ``fricxr_encoding`` record (input unchanged).

    Raises
    ------
    FricxrTypeError
        For content netCDF cannot hold (complex or object variables of other than
        strings/None, attribute values of unknown types); the message names it.
    """
    if isinstance(ds, xr.DataArray):
        raise FricxrTypeError(f"{where}: expected a Dataset; convert with da.to_dataset(name=...) first.")
    if not isinstance(ds, xr.Dataset):
        raise FricxrTypeError(f"{where}: expected an xarray Dataset, DataTree or dict of them, got {type(ds).__name__}.")
    record = {"format": 2, "variables": {}, "attrs": {}}
    for dim, index in ds.indexes.items():
        if type(index).__name__ == "MultiIndex":
            raise FricxrTypeError(f"{where}: coordinate {dim!r} is a multi-index ({list(index.names)}), which netCDF "
                                  f"cannot hold; write ds.reset_index({dim!r}) and rebuild it with set_index after "
                                  "reading.")
    for name in list(ds.variables) + [d for d in ds.dims if d not in ds.variables]:
        _check_stored_name(name, where, "variable" if name in ds.variables else "dimension")
    from ..flags import derived_booleans

    derived = derived_booleans(ds)       # flag_<name> booleans of a CF flag integer: the integer is stored only
    if derived:
        record["flags"] = {k: [v, bit] for k, (v, bit) in derived.items()}
    new_vars = {}
    for name, var in ds.variables.items():
        if name in derived:
            continue
        entry = {}
        kind = var.dtype.kind
        w = f"{where}: variable {name!r}"
        data = None
        dims = var.dims
        if kind == "c":  # netCDF has no complex type: real and imaginary parts along an extra dimension
            if var.dims and var.dims[-1] == _COMPLEX_DIM:
                raise FricxrTypeError(f"{w}: the dimension name {_COMPLEX_DIM!r} is reserved by fricxr.")
            values = np.asarray(var.values)
            entry["dtype"] = var.dtype.str
            entry["complex"] = True
            data = np.stack([values.real, values.imag], axis=-1)
            dims = var.dims + (_COMPLEX_DIM,)
        if kind == "V":
            raise FricxrTypeError(f"{w} has a structured dtype {var.dtype}; netCDF cannot hold it.")
        if var.dtype == np.float16:
            entry["dtype"] = "<f2"
            data = var.values.astype("f4")
        elif kind in "US":
            entry["dtype"] = var.dtype.str
            values = var.values
            if kind == "U" and any(_needs_json(str(v)) for v in values.ravel()):
                entry["json"] = True
                data = np.array([json.dumps(str(v)) for v in values.ravel()], dtype=object).reshape(var.shape)
        elif kind == "O":
            entry["dtype"] = "object"
            flat = var.values.ravel()
            missing = {"none": [], "nan": []}
            for i, v in enumerate(flat):
                if v is None:
                    missing["none"].append(i)
                elif isinstance(v, float) and np.isnan(v):  # xarray turns None into NaN
                    missing["nan"].append(i)
                elif not isinstance(v, str):
                    raise FricxrTypeError(f"{w}: object arrays can be stored only when they hold strings (and "
                                          f"None/NaN); found a {type(v).__name__}. Convert it to a numeric or "
                                          "string array.")
            for key, idx in missing.items():
                if idx:
                    entry[key] = idx
            if any(isinstance(v, str) and _needs_json(v) for v in flat):  # NUL or lone surrogates
                entry["json"] = True
                data = np.array([json.dumps(v) if isinstance(v, str) else "" for v in flat],
                                dtype=object).reshape(var.shape)
            elif missing["none"] or missing["nan"]:
                data = np.array([v if isinstance(v, str) else "" for v in flat], dtype=object).reshape(var.shape)
        attrs, tags = _encode_attrs(var.attrs, w, variable=True)
        if tags:
            entry["attrs"] = tags
        if entry:
            record["variables"][str(name)] = entry
        # encoding of a previously read file is dropped: xarray picks a lossless one
        new_vars[name] = xr.Variable(dims, var.data if data is None else data, attrs)
    out = xr.Dataset({k: v for k, v in new_vars.items() if k not in ds.coords},
                     coords={k: v for k, v in new_vars.items() if k in ds.coords})
    attrs, tags = _encode_attrs(ds.attrs, where, variable=False)
    record["attrs"] = tags
    out.attrs = {**attrs, ENCODING_ATTR: json.dumps(record, sort_keys=True)}
    return out


def _record(ds, where):
    raw = ds.attrs.get(ENCODING_ATTR)
    if raw is None:
        return None
    try:
        record = _json.loads(raw)
        if not isinstance(record, dict) or not isinstance(record.get("variables", {}), dict):
            raise ValueError("not a JSON object with a 'variables' mapping")
        return record
    except (TypeError, ValueError) as exc:
        warnings.warn(f"{where}: the {ENCODING_ATTR!r} attribute is damaged ({exc}); the file was read as a plain "
                      "netCDF file (bool, None, dict and string-type attributes are not restored).",
                      DataQualityWarning, stacklevel=4)
        return {"damaged": True}


def decode(ds: xr.Dataset, *, where: str = "netCDF file") -> xr.Dataset:
    """Undo :func:`encode` on a Dataset read from netCDF (or tidy a plain xarray file).

    A damaged record gives a :class:`~fricxr.DataQualityWarning` and a plain reading.
    Only JSON and numbers are read; nothing is unpickled or evaluated.  JSON nested
    deeper than fricxr writes (a stack-exhaustion attempt) is a :class:`~fricxr.errors.ReadError`.
    """
    try:
        return _decode(ds, where)
    except _json.JSONDepthError as exc:
        raise ReadError(f"{where}: {exc} (fricxr writes at most {_json.MAX_DEPTH}); the file is damaged or "
                        "crafted and was not read.") from None


def _decode(ds, where):
    record = _record(ds, where)
    plain = record is None or record.get("damaged")
    variables = {} if plain else record.get("variables", {})
    coords, data = {}, {}
    for name, var in ds.variables.items():
        entry = variables.get(str(name), {})
        entry = entry if isinstance(entry, dict) else {}
        attrs = (_plain_attrs(var.attrs) if plain
                 else _decode_attrs(var.attrs, entry.get("attrs"), f"{where}: variable {name!r}"))
        dtype = entry.get("dtype")
        values = None
        if plain and var.dtype.kind == "O" and _all_str(var):
            dtype = "str"
        dims = var.dims
        try:
            values = _restore_values(var, entry, dtype)
            if entry.get("complex") is True and values is not None:
                dims = var.dims[:-1]
        except (ValueError, TypeError, IndexError, KeyError) as exc:
            warnings.warn(f"{where}: variable {name!r}: stored type {dtype!r} could not be restored ({exc}).",
                          DataQualityWarning, stacklevel=3)
            values = None
        new = xr.Variable(dims, var.data if values is None else values, attrs, var.encoding)
        (coords if name in ds.coords else data)[name] = new
    out = xr.Dataset({k: v for k, v in data.items()}, coords=coords)
    flags = {} if plain else record.get("flags", {})
    if isinstance(flags, dict) and flags:        # the flag_<name> booleans that the archive leaves to the integer
        from ..flags import restore_booleans

        out = restore_booleans(out, flags)
    attrs = {k: v for k, v in ds.attrs.items() if k != ENCODING_ATTR}
    out.attrs = _plain_attrs(attrs) if plain else _decode_attrs(attrs, record.get("attrs"), where)
    return out


def _restore_values(var, entry, dtype):
    """The original values of a variable from its stored form (None: keep as read)."""
    if entry.get("complex") is True and var.dims and var.dims[-1] == _COMPLEX_DIM and var.shape[-1] == 2:
        parts = np.asarray(var.values)
        return (parts[..., 0] + 1j * parts[..., 1]).astype(_safe_dtype(dtype or "<c16"))
    values = None
    if entry.get("json") is True:
        values = np.array([_json.loads(v) if v else "" for v in np.asarray(var.values, dtype=object).ravel()],
                          dtype=object).reshape(var.shape)
    if isinstance(entry.get("none"), list) or isinstance(entry.get("nan"), list):
        values = np.array(var.values if values is None else values, dtype=object).ravel()
        for key, fill in (("none", None), ("nan", np.nan)):
            for i in entry.get(key) or []:
                values[int(i)] = fill
        values = values.reshape(var.shape)
    if dtype == "object" and (var.dtype if values is None else values.dtype) != object:
        values = np.asarray(var.values if values is None else values).astype(object)
    elif dtype and dtype != "object":
        target = np.dtype("U") if dtype == "str" else _safe_dtype(dtype)
        current = var.dtype if values is None else values.dtype
        if current != target:
            values = np.asarray(var.values if values is None else values).astype(
                str if dtype == "str" else target)
    return values


def _plain_attrs(attrs):
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in attrs.items()}


def _all_str(var) -> bool:
    values = np.asarray(var.values).ravel()
    return values.size > 0 and all(isinstance(v, str) for v in values)
