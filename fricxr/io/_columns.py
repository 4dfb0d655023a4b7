"""Column helpers shared by the readers: names, units in headers, log10 columns, masking of infinities."""

from __future__ import annotations

import re
import warnings

import numpy as np

from ..errors import DataQualityWarning, UnitError
from .. import units as _units


_LOG_PREFIX = re.compile(r"(?i)^\s*(log10|log_10|log|lg|ln)(?:\s*[\(\[]\s*([^\)\]]+?)\s*[\)\]](.*)|[\s_\-]+(.+))$")


def parse_column(name: str):
    """Key, unit and log kind of a column name.

    ``'log10 v (m/s)'`` -> ``('v', 'm/s', 'log10')``; ``'log(aT)'`` -> ``('at', None, 'log10')``;
    ``'ln f'`` -> ``('f', None, 'ln')``; ``"E' (MPa)"`` -> ``("e'", 'MPa', None)``.  ``log`` and
    ``lg`` mean log10.
    """
    text = str(name).strip()
    log = None
    m = _LOG_PREFIX.match(text)
    if m:
        kind = m.group(1).lower()
        log = "ln" if kind == "ln" else "log10"
        inner = m.group(2) if m.group(2) is not None else m.group(4)
        rest = m.group(3) or ""
        unit = unit_from_name(rest) if rest.strip() else unit_from_name(inner)
        return normalise_name(inner), unit, log
    return normalise_name(text), unit_from_name(text), None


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
