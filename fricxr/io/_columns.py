"""Column helpers shared by the readers: names, units in headers, log10 columns, masking of infinities."""

from __future__ import annotations

import math
import numbers
import re
import warnings
from typing import NamedTuple

import numpy as np

from ..errors import DataQualityWarning, SchemaError, UnitError
from .. import units as _units


_LOG_PREFIX = re.compile(r"(?i)^\s*(log10|log_10|log|lg|ln)(?:\s*[\(\[]\s*(.+?)\s*[\)\]](.*)|[\s_\-]+(.+))$")
#: condition words a column name may end with (``mu_dry``, ``μ wet``, ``mu (wet)``)
_CONDITION = re.compile(r"(?i)^(?P<name>.*?\S)[\s_\-]*[\(\[]?\s*(?P<cond>dry|wet)\s*[\)\]]?$")


class ColumnName(NamedTuple):
    """What a column name says: ``key`` (normalised name), ``unit`` (or None), ``log`` ('log10', 'ln' or None),
    ``condition`` ('dry', 'wet' or None) and ``bare`` (the name without unit, log marker and condition, case kept)."""

    key: str
    unit: str | None
    log: str | None
    condition: str | None
    bare: str


def describe_column(name: str) -> ColumnName:
    """Key, unit, log kind and condition of a column name as people write them.

    Units are read from brackets (``x (µm)``, ``E' [MPa]``, ``E' Storage Modulus (MPa)``),
    from ``in`` (``x in µm``), from a ``/`` (``z / nm``, ``v/(m/s)``) and from a
    ``_<unit>`` suffix (``Distance_m``, ``Profile_mm``, ``v_m_s``) when the suffix is a
    known unit.  ``log10``, ``log``, ``lg`` (log10) and ``ln`` mark a column of
    logarithms (``log10(v_m/s)``, ``log v``, ``lg(f/Hz)``).  ``_dry``/``wet``
    suffixes give the condition (``mu_dry``, ``μ wet``).

    Examples
    --------
    >>> describe_column("log10(v_m/s)")[:4]
    ('v', 'm/s', 'log10', None)
    >>> describe_column("Profile_mm")[:2], describe_column("x in µm")[:2]
    (('profile', 'mm'), ('x', 'µm'))
    >>> describe_column("mu_dry")[:4]
    ('mu', None, None, 'dry')
    """
    text = str(name).strip()
    log = None
    m = _LOG_PREFIX.match(text)
    if m:
        log = "ln" if m.group(1).lower() == "ln" else "log10"
        if m.group(2) is not None:
            inner, rest = m.group(2), (m.group(3) or "").strip()
            text = inner + (" " + rest if rest else "")
        else:
            text = m.group(4)
    condition = None
    b = re.search(r"(?i)\s*[\(\[]\s*(dry|wet)\s*[\)\]]", text)
    if b and text[:b.start()].strip():
        condition, text = b.group(1).lower(), (text[:b.start()] + text[b.end():]).strip()
    text = re.sub(r"(?i)\b(re|im)\s*\(\s*([eg])\s*\)", r"\1_\2", text)    # 'Re(E)' -> 'Re_E'
    bare, unit = _split_unit(text)
    c = _CONDITION.match(bare) if condition is None else None
    if c and normalise_name(c.group("name")):
        bare, condition = c.group("name"), c.group("cond").lower()
        if unit is None:
            bare, unit = _split_unit(bare)
    return ColumnName(normalise_name(bare), unit, log, condition, bare.strip())


def _split_unit(text):
    """(name, unit or None): the unit in brackets, after ``in`` or ``/``, or as a ``_unit`` suffix."""
    text = text.strip()
    m = re.search(r"[\(\[]\s*([^\)\]]*?)\s*[\)\]]\s*$", text)
    if m and text[:m.start()].strip():
        inner = m.group(1)
        # 'v/(m/s)': the brackets belong to the unit after the slash
        head = text[:m.start()].rstrip()
        if head.endswith("/") and head[:-1].strip():
            return head[:-1].strip(), inner or None
        return head, inner or None
    m = re.search(r"[\(\[]\s*([^\)\]]*?)\s*[\)\]]", text)
    if m and text[:m.start()].strip():   # 'E' (MPa) storage': unit in brackets inside the name
        return (text[:m.start()] + text[m.end():]).strip(), m.group(1) or None
    m = re.match(r"^(.*?\S)\s+in\s+(\S.*)$", text)
    if m and _is_unit(m.group(2)):
        return m.group(1), m.group(2).strip()
    parts = text.split("_")
    for k in range(min(3, len(parts) - 1), 0, -1):   # 'v_m_s' -> m/s, 'Distance_m' -> m, 'v_m/s' -> m/s
        head, tail = "_".join(parts[:-k]), parts[-k:]
        if not normalise_name(head):
            continue
        for unit in ("/".join(tail), "_".join(tail)) if k > 1 else (tail[0],):
            if _is_suffix_unit(unit):
                return head, unit
    m = re.match(r"^([^/]*?[^\s/])\s*/\s*(\S.*)$", text)
    if m and _is_unit(m.group(2)) and not _table_unit(text):
        return m.group(1), m.group(2).strip()
    return text, None


def _is_unit(text):
    text = text.strip()
    return bool(text) and text not in ("1",) and _units.is_known(text)


def _table_unit(text):
    """True for a unit of the conversion table or a rotation rate ('m/s', '1/m', 'rad/s'), not a pint compound."""
    try:
        return _units._lookup(text) is not None
    except UnitError:
        return False


def _is_suffix_unit(text):
    """A ``_unit`` suffix: a known unit, except the short ones that end ordinary names (``mu_s``, ``T_C``, ``x_in``)."""
    return text not in ("1", "in", "h", "s", "c", "C", "k", "K", "min", "percent", "-", "") and _is_unit(text)


def parse_column(name: str):
    """Key, unit and log kind of a column name (see :func:`describe_column`).

    ``'log10 v (m/s)'`` -> ``('v', 'm/s', 'log10')``; ``'log(aT)'`` -> ``('at', None, 'log10')``;
    ``'ln f'`` -> ``('f', None, 'ln')``; ``"E' (MPa)"`` -> ``("e'", 'MPa', None)``.  ``log`` and
    ``lg`` mean log10.
    """
    d = describe_column(name)
    return d.key, d.unit, d.log


def unlog(values, log):
    """Linear values of a log column (``'log10'`` or ``'ln'``); unchanged for None."""
    if log is None:
        return values
    with np.errstate(over="ignore"):
        return np.power(10.0, values) if log == "log10" else np.exp(values)


def number_and_unit(text):
    """(value, unit or None) from ``'40 °C'``, ``'0.01 mm'``, ``'1024'`` (None, None if no number)."""
    m = re.match(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$", str(text))
    if not m:
        return None, None
    unit = m.group(2).strip().strip("[]()").strip() or None
    return float(m.group(1)), unit


def normalise_name(name: str) -> str:
    """Lower-case column name without spaces, brackets and units in brackets."""
    n = re.sub(r"[\(\[].*?[\)\]]", "", str(name)).strip().lower()
    return re.sub(r"[\s_\-\.]+", "_", n).strip("_")


def unit_from_name(name: str) -> str | None:
    """Unit in brackets inside a column name, e.g. 'velocity (mm/s)' -> 'mm/s'."""
    m = re.search(r"[\(\[]\s*([^\)\]]*?)\s*[\)\]]", str(name))
    return m.group(1) if m else None


def check_units_arg(units, reader: str, example: str):
    """A reader's ``units=`` argument: None or a dict of quantity or column name -> unit string."""
    if units is None:
        return None
    if not isinstance(units, dict):
        raise SchemaError(f"{reader}: units={units!r} is not a dict; give the unit of each column, e.g. "
                          f"units={example}.")
    for key, value in units.items():
        if not isinstance(key, str) or not isinstance(value, str) or not value.strip():
            raise SchemaError(f"{reader}: units={{{key!r}: {value!r}}}: keys are quantity or column names and values "
                              f"unit strings, e.g. units={example}.")
    return units


def check_resolution_arg(value, reader: str):
    """A ``temperature_resolution=`` argument [K]: None, or one finite number >= 0 (0: no rounding)."""
    if value is None:
        return None
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value) or value < 0:
        raise SchemaError(f"{reader}: temperature_resolution={value!r}; give the rounding step of the isotherm "
                          "temperatures in K as a number >= 0 (e.g. 2.5), or omit it.")
    return float(value)


def check_units_keys(given, roles, names, path, reader: str) -> None:
    """A ``units=`` key must name a quantity of the reader or a column of the file (SchemaError listing both)."""
    if not given:
        return
    known = set(roles) | {str(n) for n in names} | {parse_column(n)[0] for n in names}
    unknown = sorted(str(k) for k in given if k not in known)
    if unknown:
        raise SchemaError(f"{path}: {reader}: units= has unknown key{'s' if len(unknown) > 1 else ''} {unknown}; the "
                          f"known keys are the quantities {sorted(set(roles))} and the columns {[str(n) for n in names]}.")


def resolve_unit(column: str, role: str, file_unit, given: dict | None, path, canonical: str) -> str:
    """Decide the unit of a column: explicit argument > units row > unit in the header name.

    Raises UnitError naming the file and column if there is none, or if it is unknown.
    """
    unit = None
    if given:
        unit = given.get(role) or given.get(column)
    if unit is None and file_unit not in (None, ""):
        unit = file_unit
    if unit is None:
        unit = unit_from_name(column)
    if unit is None:
        if canonical == "1":
            return "1"
        raise UnitError(
            f"{path}: column {column!r} ({role}) has no unit: the file has no units row. "
            f"Add a units row under the header or pass units={{'{role}': '{canonical}'}}."
        )
    try:
        _units.check_convertible(unit, canonical, what=f"{path}: column {column!r}")
    except UnitError as exc:
        raise UnitError(f"{exc} Fix the units row or pass units={{'{role}': '<unit>'}}.") from None
    return unit


def mask_nonfinite(values: np.ndarray, what: str, path, where=None) -> np.ndarray:
    """Replace inf by NaN with a DataQualityWarning listing the positions."""
    values = np.array(values, dtype=float)
    bad = np.isinf(values)
    if bad.any():
        idx = np.argwhere(bad)[:5]
        warnings.warn(
            f"{path}: {what} has {int(bad.sum())} infinite value(s) (first at {where(idx) if where else idx.tolist()}); "
            "masked to NaN.", DataQualityWarning, stacklevel=3)
        values[bad] = np.nan
    return values
