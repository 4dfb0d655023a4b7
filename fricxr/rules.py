"""The one input rule: every value fricxr accepts is checked here against its :mod:`fricxr.registry` entry.

:func:`check` applies an entry (type, unit, range, choices, pair members, mapping keys) to one value and
returns it normalised (a plain float in the canonical unit, an int, a bool, a tuple, a dict); the options
classes call it field by field in ``__post_init__`` (:func:`check_fields`), so a field is checked the same
way at construction, in ``options=`` dicts, in ``**overrides`` and from the CLI's flags.
:func:`check_keys` refuses unknown keys listing the known ones; :func:`sorted_along` sorts a labelled
input along a coordinate the registry orders (or refuses it); :func:`align_labels` is the one check
that two labelled inputs of a call carry the same labels, with an error naming both.

The rules: a bool is never a number and a number never a bool (``'False'`` is an error, not True); a
string is never split into a tuple; a number may carry a unit (``'1.15 g/cm^3'``, a DataArray with
``attrs['units']``, a pint Quantity) and is converted; NaN and inf are refused; bounds are the
entry's; None only where the entry allows it.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .errors import FricxrError, FricxrTypeError, ModelError, SchemaError
from .registry import ENTRIES, PHYSICAL_RANGES, QUANTITY_ATTRS, VARIABLES, Entry

__all__ = ["check", "check_fields", "check_keys", "check_bool", "sorted_along", "align_labels", "attr_quantity",
           "quantity_attrs"]

_KEY_TABLES = {"PHYSICAL_RANGES": PHYSICAL_RANGES, "VARIABLES": VARIABLES}


def _range_text(e: Entry) -> str:
    return f"{'[' if e.low_inclusive else '('}{e.low:g}, {e.high:g}{']' if e.high_inclusive else ')'}"


def _fail(error, what, name, value, text):
    return error(f"{what}: {name}={value!r}: {text}")


def check_bool(value, name: str, *, what: str, error=ModelError) -> bool:
    """``value`` if it is a real bool (numpy bools too); anything else is an error (``'False'`` is not False).

    >>> check_bool(False, "joint", what="fit")
    False
    >>> check_bool("False", "joint", what="fit")
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: fit: joint='False': give True or False (a bool, not text or a number).
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise _fail(error, what, name, value, "give True or False (a bool, not text or a number).")


def _number(value, e: Entry, name, what, error):
    """A finite float in ``e.unit`` from a number, a labelled scalar, a pint Quantity or a quantity string."""
    if isinstance(value, (bool, np.bool_)) or (isinstance(value, np.ndarray) and value.dtype.kind == "b"):
        raise _fail(error, what, name, value, f"a bool is not a number; give a number ({e.meaning}).")
    from .quantity import magnitude

    try:
        arr = magnitude(value, e.unit, name=name, what=what)
    except FricxrError as exc:
        raise error(str(exc)) from None
    if arr.size != 1:
        raise _fail(error, what, name, value, f"give one number ({e.meaning}), not {arr.size} values.")
    out = float(arr.reshape(()))
    if not math.isfinite(out):
        raise _fail(error, what, name, value, f"give a finite number ({e.meaning}), not NaN or inf.")
    below = out < e.low if e.low_inclusive else out <= e.low
    above = out > e.high if e.high_inclusive else out >= e.high
    if below or above:
        unit = "" if e.unit == "1" else f" {e.unit}"
        raise _fail(error, what, name, value, f"{out:g}{unit} is outside {_range_text(e)}: {e.meaning}.")
    return out


def _integer(value, e, name, what, error):
    if isinstance(value, (bool, np.bool_)) or isinstance(value, str):
        raise _fail(error, what, name, value, f"give a whole number in {_range_text(e)} ({e.meaning}).")
    out = _number(value, e, name, what, error)
    if out != int(out):
        raise _fail(error, what, name, value, f"give a whole number in {_range_text(e)} ({e.meaning}).")
    return int(out)


def _is_two_items(value) -> bool:
    """A sequence of exactly two items: not text or a mapping, and not a 0-d array or DataArray
    (those have ``__len__`` but raise TypeError from it), nor a ragged or nested sequence."""
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__len__"):
        return False
    try:
        return np.ndim(value) == 1 and len(value) == 2
    except (TypeError, ValueError):  # ragged sequences: numpy cannot give them a shape
        return False


def _pair(value, e, name, what, error):
    if not _is_two_items(value):
        raise _fail(error, what, name, value, f"give two numbers as a tuple ({e.meaning}).")
    return tuple(check(item, v, what=what, error=error, label=f"{name}[{i}]")
                 for i, (item, v) in enumerate(zip(e.items, value)))


def check_keys(mapping, known, *, name: str, what: str, error=ModelError) -> dict:
    """``mapping`` as a dict after refusing keys not in ``known`` (the message lists the known ones)."""
    if not isinstance(mapping, dict):
        raise _fail(error, what, name, mapping, "give a dict.")
    unknown = sorted(str(k) for k in mapping if k not in known)
    if unknown:
        raise error(f"{what}: {name}= has unknown key{'s' if len(unknown) > 1 else ''} {unknown}; "
                    f"the known keys are {sorted(known)}.")
    return dict(mapping)


def check(name: str, value, *, what: str, error=ModelError, label: str | None = None):
    """``value`` checked against the registry entry ``name`` and normalised.

    Parameters
    ----------
    name : str
        A key of :data:`fricxr.registry.ENTRIES`.
    value : object
        What the user gave.
    what : str
        The calling function or options class, for the message.
    error : type
        The FricxrError subclass raised (ModelError for the models, FitError for fits).
    label : str, optional
        The name shown in the message (default ``name``).

    Returns
    -------
    float, int, bool, str, tuple, dict, None or the value itself (callables, datasets)

    Examples
    --------
    >>> round(check("density", "1.15 g/cm^3", what="PerssonOptions"), 9)
    1150.0
    >>> check("wlf", (3.85, 91.2), what="simulate")
    (3.85, 91.2)
    >>> check("wlf", (-3.85, 91.2), what="simulate")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: simulate: wlf[0]=-3.85: -3.85 is outside (0, inf): WLF C1 in Ferry's sign ...
    """
    e = ENTRIES[name]
    label = label or name
    types = e.types
    if value is None:
        if "none" in types:
            return None
        raise _fail(error, what, label, value, f"None is not allowed; give {_expected(e)}.")
    if "choice" in types and isinstance(value, str) and value in e.choices:
        return value
    if "callable" in types and callable(value) and not isinstance(value, (str, type)):
        return value
    if "bool" in types:
        return check_bool(value, label, what=what, error=error)
    if "dataset" in types and isinstance(value, (xr.Dataset, xr.DataArray)):
        return value
    if "mapping" in types:
        table = _KEY_TABLES[e.keys]
        return check_keys(value, table, name=label, what=what, error=error)
    if "pair" in types:
        return _pair(value, e, label, what, error)
    if "integer" in types:
        return _integer(value, e, label, what, error)
    if "number" in types:
        if not (isinstance(value, str) and "choice" in types):
            return _number(value, e, label, what, error)
        try:  # text that is neither a choice nor a number: the message names both
            return _number(value, e, label, what, error)
        except FricxrError:
            raise _fail(error, what, label, value, f"give {_expected(e)}.") from None
    raise _fail(error, what, label, value, f"give {_expected(e)}.")


def _expected(e: Entry) -> str:
    parts = []
    if "bool" in e.types:
        parts.append("True or False")
    if "choice" in e.types:
        parts.append(" or ".join(repr(c) for c in e.choices))
    if "number" in e.types:
        parts.append(f"a number in {_range_text(e)}" + ("" if e.unit == "1" else f" [{e.unit}]"))
    if "integer" in e.types:
        parts.append(f"a whole number in {_range_text(e)}")
    if "pair" in e.types:
        parts.append("two numbers")
    if "callable" in e.types:
        parts.append("a callable")
    if "none" in e.types:
        parts.append("None")
    return (" or ".join(parts) or "a value") + f" ({e.meaning})"


def check_fields(obj, names, *, what: str | None = None, error=ModelError) -> None:
    """Check and normalise the fields ``names`` of a frozen options dataclass in place (``__post_init__``)."""
    what = what or type(obj).__name__
    for name in names:
        object.__setattr__(obj, name, check(name, getattr(obj, name), what=what, error=error))


# ------------------------------------------------------------------------------------ order and alignment

def sorted_along(obj, dim: str, *, name: str, what: str, descending_ok: bool = True):
    """``obj`` sorted along ``dim`` (data with it) when the registry orders ``dim``; refused when not sortable.

    A strictly descending coordinate is reversed (``descending_ok``); an unsorted one is sorted, with
    the data; duplicated or non-finite values are a SchemaError naming ``name`` and ``dim``.
    """
    if dim not in getattr(obj, "dims", ()) or dim not in obj.coords:
        return obj
    values = np.asarray(obj[dim].values)
    if values.dtype.kind not in "fiu" or values.size < 2:
        return obj
    values = values.astype(float)
    if not np.all(np.isfinite(values)):
        raise SchemaError(f"{what}: {name} has NaN or inf values of its coordinate {dim!r}; drop them.")
    steps = np.diff(values)
    if np.all(steps > 0):
        return obj
    if np.any(steps == 0) or np.unique(values).size != values.size:
        raise SchemaError(f"{what}: {name} has duplicated {dim!r} values; average or drop them "
                          f"(e.g. {name}.groupby('{dim}').mean()).")
    if not descending_ok and not np.all(steps < 0):
        raise SchemaError(f"{what}: {name} is not sorted along {dim!r}; sort it with .sortby('{dim}').")
    return obj.sortby(dim)


def align_labels(a, b, dim: str, *, names: tuple[str, str], what: str):
    """``b`` reindexed to ``a``'s labels along ``dim`` when both carry the same set; a SchemaError naming both otherwise.

    An input without ``dim`` (one value for all) aligns with anything; labels in another order are put
    in ``a``'s order; missing or extra labels are refused (no row is computed from another's data).
    """
    if dim not in getattr(a, "dims", ()) or dim not in getattr(b, "dims", ()):
        return b
    la = [str(v) for v in np.asarray(a[dim].values)] if dim in a.coords else None
    lb = [str(v) for v in np.asarray(b[dim].values)] if dim in b.coords else None
    if la is None or lb is None:
        if a.sizes[dim] != b.sizes[dim]:
            raise SchemaError(f"{what}: {names[0]} has {a.sizes[dim]} {dim!r} entries and {names[1]} "
                              f"{b.sizes[dim]}; give both the same {dim!r} labels.")
        return b
    if la == lb:
        return b
    if sorted(la) != sorted(lb):
        raise SchemaError(f"{what}: {names[0]} is over {dim} {la} but {names[1]} over {lb}; give both the same "
                          f"{dim!r} labels (select with .sel({dim}=...)).")
    return b.sel({dim: a[dim].values})


def is_bool_like(value) -> bool:
    """True for a Python or numpy bool (never a number in fricxr)."""
    return isinstance(value, (bool, np.bool_))


def known_keys(table: str) -> frozenset:
    """The keys of a registry table by name ('PHYSICAL_RANGES', 'VARIABLES')."""
    if table not in _KEY_TABLES:
        raise FricxrTypeError(f"no registry table {table!r}; known are {sorted(_KEY_TABLES)}.")
    return frozenset(_KEY_TABLES[table])


def quantity_attrs(attrs, *, what: str) -> dict:
    """A copy of ``attrs`` with every quantity attribute of :data:`fricxr.registry.QUANTITY_ATTRS` a float in its unit."""
    out = dict(attrs)
    for key, (unit, finite) in QUANTITY_ATTRS.items():
        if key in out and out[key] is not None:
            number = attr_quantity(out, key, unit, what=what, finite=finite)
            if not (isinstance(out[key], float) and out[key] == number):
                out[key] = number
    return out


def attr_quantity(attrs, key: str, unit: str, *, what: str, finite: bool = True) -> float:
    """``attrs[key]`` as one finite float in ``unit``: a number, or a quantity string ('2 um', '20 degC').

    Text that is not a quantity, a quantity of another kind, a bool or several values are a SchemaError
    naming the attribute (values read from files and archives go through here).

    >>> attr_quantity({"sampling_step": "2 um"}, "sampling_step", "m", what="surface")
    2e-06
    >>> attr_quantity({"reference_temperature": "20 degC"}, "reference_temperature", "degC", what="master curve")
    20.0
    """
    value = attrs[key]
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.reshape(())[()]
    if isinstance(value, bytes):
        value = value.decode("utf-8", errors="replace")
    if isinstance(value, (bool, np.bool_)):
        raise SchemaError(f"{what}: attrs[{key!r}] = {value!r} is a bool, not a quantity in {unit}.")
    from .quantity import magnitude

    try:
        arr = magnitude(value, unit, name=f"attrs[{key!r}]", what=what)
    except FricxrError as exc:
        raise SchemaError(f"{exc} (attrs[{key!r}]: give a number in {unit} or a quantity such as '1 {unit}').") from None
    if arr.size != 1 or np.any(np.isnan(arr)) or (finite and not np.all(np.isfinite(arr))):
        raise SchemaError(f"{what}: attrs[{key!r}] = {value!r}: give one {'finite ' if finite else ''}number in {unit}.")
    return float(arr.reshape(()))


def numbers(value, name: str, what: str) -> np.ndarray:
    """``np.asarray(value, dtype=float)`` for the array kernels, with a FricxrTypeError naming ``name`` for text,
    None, mappings or objects that are not numbers (the kernels' one conversion)."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise FricxrTypeError(f"{what}: {name} = {str(value)[:40]!r} is not a number or an array of numbers; "
                              "give floats in the canonical unit.") from None
