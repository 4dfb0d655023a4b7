"""Bit-flag tables, written once for every stage.

A stage (shift factors, the DIK model, a fit, Persson's model …) marks each
result with an integer whose bits say what went wrong or is suspicious.  In
files the integer variable carries the CF attributes ``flag_masks`` and
``flag_meanings`` so that any netCDF tool can decode it; in memory each bit is
also given as a boolean variable ``flag_<name>`` for easy selection.

>>> import numpy as np, xarray as xr
>>> table = Flags("fit_flag", "fit flags", ["at_bound", "not_converged"])
>>> table.bit("not_converged")
2
>>> table.names_of(3)
['at_bound', 'not_converged']
>>> ds = table.attach(xr.Dataset(), xr.DataArray(np.array([0, 2]), dims="case"))
>>> ds["fit_flag"].attrs["flag_meanings"]
'at_bound not_converged'
>>> ds["flag_not_converged"].values.tolist()
[False, True]
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import xarray as xr

from .errors import SchemaError

__all__ = ["Flags", "derived_booleans", "expand", "restore_booleans"]


class Flags:
    """An ordered table of named bit flags.

    Parameters
    ----------
    variable : str
        Name of the integer flag variable in result Datasets (e.g. ``"flags"``).
    long_name : str
        Its CF ``long_name``.
    names : sequence of str, or mapping name -> bit
        The flag names; bit ``i`` is ``1 << i`` in the given order.  A mapping
        gives explicit bit values (to keep the values of existing archives).
    """

    def __init__(self, variable: str, long_name: str, names: Iterable[str] | Mapping[str, int]):
        if isinstance(names, Mapping):
            bits = {str(k): int(v) for k, v in names.items()}
        else:
            bits = {str(name): 1 << i for i, name in enumerate(names)}
        for name, bit in bits.items():
            if bit <= 0 or bit & (bit - 1):
                raise SchemaError(f"flag {name!r}: bit value {bit} is not a power of two.")
        if len(set(bits.values())) != len(bits):
            raise SchemaError(f"flag table {variable!r}: two flags share a bit: {bits}.")
        self.variable = variable
        self.long_name = long_name
        self.bits: dict[str, int] = bits

    def __repr__(self) -> str:
        return f"Flags({self.variable!r}, {list(self.bits)})"

    def __iter__(self):
        return iter(self.bits)

    def __contains__(self, name) -> bool:
        return name in self.bits

    def bit(self, name: str) -> int:
        """Bit value of ``name``."""
        try:
            return self.bits[name]
        except KeyError:
            raise SchemaError(f"{self.variable}: unknown flag {name!r}; known flags are {list(self.bits)}.") from None

    __getitem__ = bit

    def mask(self, *names: str) -> int:
        """Bitwise OR of the named flags."""
        out = 0
        for name in names:
            out |= self.bit(name)
        return out

    def names_of(self, value) -> list[str]:
        """Names of the flags set in the integer ``value``."""
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float, np.floating, np.ndarray)):
            from .errors import FricxrTypeError

            raise FricxrTypeError(f"flag_names: {str(value)[:40]!r} is not a flag value; give the integer of a "
                                  "'flags' variable (e.g. int(ds.flags[0])).")
        try:
            value = int(value)
        except (TypeError, ValueError, OverflowError):
            from .errors import FricxrTypeError

            raise FricxrTypeError(f"flag_names: {str(value)[:40]!r} is not one finite integer flag value.") from None
        return [name for name, bit in self.bits.items() if value & bit]

    def any(self, values, *names: str):
        """Boolean array: is any of ``names`` (all flags when none given) set in ``values``?"""
        mask = self.mask(*names) if names else self.mask(*self.bits)
        return (np.asarray(values).astype(np.int64) & mask) != 0

    def cf_attrs(self) -> dict:
        """CF attributes of the integer flag variable."""
        return {"long_name": self.long_name, "units": "1",
                "flag_masks": np.array(list(self.bits.values()), dtype=np.int32),
                "flag_meanings": " ".join(self.bits)}

    def attach(self, ds: xr.Dataset, values, *, booleans: bool = True) -> xr.Dataset:
        """Return ``ds`` with the flag variable (and ``flag_<name>`` booleans) set from ``values``.

        ``values`` is an integer DataArray (or an array with the dims of a
        variable already in ``ds``, given as a DataArray).
        """
        if not isinstance(values, xr.DataArray):
            values = xr.DataArray(np.asarray(values))
        flag = values.astype(np.int32)
        flag.attrs = self.cf_attrs()
        new = {self.variable: flag}
        if booleans:
            new.update(_booleans(flag, self.long_name, self.bits.items()))
        return ds.assign(new)          # one merge for all of them (one ``__setitem__`` each cost a merge each)

    def from_dataset(self, ds: xr.Dataset) -> xr.DataArray:
        """The integer flag variable of ``ds`` (rebuilt from ``flag_<name>`` booleans if needed)."""
        if self.variable in ds:
            return ds[self.variable].astype(np.int64)
        total = None
        for name, bit in self.bits.items():
            key = f"flag_{name}"
            if key in ds:
                part = ds[key].astype(np.int64) * bit
                total = part if total is None else total | part
        if total is None:
            raise SchemaError(f"dataset has no {self.variable!r} variable and no flag_<name> booleans.")
        return total


def _boolean_attrs(long_name, name) -> dict:
    return {"long_name": f"{long_name}: {name.replace('_', ' ')}", "units": "1"}


def _booleans(flag: xr.DataArray, long_name, bits) -> dict:
    """``flag_<name>`` boolean DataArrays of an integer flag variable."""
    out = {}
    for name, bit in bits:
        b = flag.copy(data=(flag.data & bit) != 0)
        b.attrs = _boolean_attrs(long_name, name)          # not the integer's CF attributes
        out[f"flag_{name}"] = b
    return out


def _cf_bits(var) -> list:
    """(name, bit) pairs of a CF flag variable (``flag_meanings`` and ``flag_masks``), [] if it is none."""
    meanings, masks = var.attrs.get("flag_meanings"), var.attrs.get("flag_masks")
    if not isinstance(meanings, str) or masks is None or var.dtype.kind not in "iu":
        return []
    names, masks = meanings.split(), np.atleast_1d(np.asarray(masks))
    if len(names) != masks.size or masks.dtype.kind not in "iu":
        return []
    return [(name, int(bit)) for name, bit in zip(names, masks)]


def derived_booleans(ds: xr.Dataset) -> dict:
    """``{boolean name: (flag variable, bit)}`` of the ``flag_<name>`` variables that repeat a CF flag integer.

    A boolean counts only when it is exactly what :meth:`Flags.attach` makes of the
    integer (same dims, values and attributes), so dropping it and :func:`expand`-ing
    the integer gives it back identically.  The archives store the integer only.
    """
    out = {}
    for var_name, var in ds.data_vars.items():
        long_name = var.attrs.get("long_name", "")
        for name, bit in _cf_bits(var):
            key = f"flag_{name}"
            b = ds.data_vars.get(key)
            if (b is None or b.dtype != bool or b.dims != var.dims or b.attrs != _boolean_attrs(long_name, name)
                    or not np.array_equal(np.asarray(b.values), (np.asarray(var.values) & bit) != 0)):
                continue
            out[key] = (var_name, bit)
    return out


def expand(ds: xr.Dataset, variables=None) -> xr.Dataset:
    """``ds`` with a ``flag_<name>`` boolean for every bit of its CF flag integers (those named in ``variables``).

    The inverse of storing the integer only: a file written by fricxr and read with
    plain xarray holds ``flags`` (with ``flag_meanings``, ``flag_masks``) but not the
    booleans; ``fricxr.open_dataset`` expands them itself.  Booleans already present
    are kept.
    """
    new = {}
    for var_name, var in ds.data_vars.items():
        if variables is not None and var_name not in variables:
            continue
        bits = [(n, b) for n, b in _cf_bits(var) if f"flag_{n}" not in ds]
        new.update(_booleans(var, var.attrs.get("long_name", ""), bits))
    return ds.assign(new) if new else ds


def restore_booleans(ds: xr.Dataset, record: dict) -> xr.Dataset:
    """The booleans :func:`derived_booleans` listed (``{name: [flag variable, bit]}``), rebuilt from the integers.

    Entries that do not fit the file (no such integer variable, not an integer bit) are skipped.
    """
    new = {}
    for key, entry in record.items():
        if not (isinstance(key, str) and key.startswith("flag_") and isinstance(entry, list) and len(entry) == 2):
            continue
        var_name, bit = entry
        var = ds.data_vars.get(var_name) if isinstance(var_name, str) else None
        if var is None or var.dtype.kind not in "iu" or not isinstance(bit, int) or isinstance(bit, bool) or key in ds:
            continue
        new.update(_booleans(var, var.attrs.get("long_name", ""), [(key[len("flag_"):], bit)]))
    return ds.assign(new) if new else ds