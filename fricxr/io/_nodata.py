"""Undefined points that instruments write as numbers (fill values), found and turned into NaN dropouts.

Profilometers and map software mark points they could not measure with a code
instead of leaving them empty: a stylus out of range at −25400 µm (−1 inch),
1e38 or 9.99e37 (float fill values), −999999, the largest int16/int32
(32767, −32768, 2147483647, ...).  Read as heights they dominate every
statistic (a profile with −25400 µm on half its points has an rms of 12.8 mm
instead of 93 µm).  :func:`find` marks as undefined:

* **known codes** (:data:`KNOWN_CODES`; ±1 inch in whatever length unit the
  file uses), when they lie outside the range of the other points;
* **runs of one identical extreme value**: the smallest or largest value of
  the data, occurring at least twice, and separated from all other points by
  more than twice their range (a physical surface has no such gap).

Their count goes to ``attrs['nodata_count']``, the values to
``attrs['nodata_values']`` and a :class:`~fricxr.DataQualityWarning` says it;
downstream they are dropouts like any NaN (HDC, PSD, levelling, the plots'
dropout share).  ``nodata=None`` keeps every value; ``nodata=<values>`` takes
exactly those.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np

from .. import units as _units
from ..errors import DataQualityWarning, SchemaError

#: fill values written by instruments and their software (values in the file's unit)
KNOWN_CODES = (1e38, -1e38, 9.99e37, -9.99e37, 9.9e37, -9.9e37, 1.70141e38, -1.70141e38, 3.4028235e38,
               -3.4028235e38, -999999.0, 999999.0, -99999.0, 99999.0, 32767.0, -32767.0, -32768.0,
               2147483647.0, -2147483647.0, -2147483648.0, 65535.0, 4294967295.0)
#: one inch [m]: a stylus's out-of-range code in every length unit (±25400 µm, ±25.4 mm)
INCH_M = 0.0254
#: a code must lie further than this many ranges of the other points from them
GAP_FACTOR = 2.0


def _parse(nodata):
    """None (off), 'auto', or an array of values."""
    if nodata is None or nodata is False or (isinstance(nodata, str) and nodata.lower() in ("off", "none")):
        return None
    if isinstance(nodata, str) and nodata.lower() == "auto":
        return "auto"
    if isinstance(nodata, str):
        try:
            return np.array([float(v) for v in nodata.replace(";", ",").split(",") if v.strip()])
        except ValueError:
            raise SchemaError(f"nodata={nodata!r}; give the fill value(s) as numbers (e.g. nodata=-25400 or "
                              "'-25400,1e38'), 'auto' or None.") from None
    values = np.atleast_1d(np.asarray(nodata, dtype=object))
    if not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in values):
        raise SchemaError(f"nodata={nodata!r}; give the fill value(s) as numbers, 'auto' or None.")
    return values.astype(float)


def _separated(v, rest):
    """True when ``v`` lies more than GAP_FACTOR ranges of ``rest`` outside ``rest``."""
    if rest.size == 0:
        return True
    lo, hi = float(rest.min()), float(rest.max())
    spread = max(hi - lo, 1e-300)
    return v < lo - GAP_FACTOR * spread or v > hi + GAP_FACTOR * spread


def find(values, unit: str | None, nodata="auto"):
    """(mask of undefined points, the values found) of heights ``values`` in ``unit``."""
    values = np.asarray(values, dtype=float)
    rule = _parse(nodata)
    mask = np.zeros(values.shape, bool)
    if rule is None:
        return mask, []
    finite = np.isfinite(values)
    if isinstance(rule, np.ndarray):
        mask = finite & np.isin(values, rule)
        return mask, sorted({float(v) for v in values[mask]})
    codes = set(KNOWN_CODES)
    try:
        inch = float(_units.convert(INCH_M, "m", unit)) if unit else None
    except Exception:  # noqa: BLE001 - a unit that is no length: no inch code
        inch = None
    if inch:
        codes |= {inch, -inch}
    found = []
    data = values[finite]
    for _ in range(4):                      # a second code may hide behind the first (-25400 and 1e38)
        if data.size < 3:
            break
        candidates = {float(data.min()), float(data.max())}
        hit = None
        for v in sorted(candidates, key=abs, reverse=True):
            same = data == v
            rest = data[~same]
            known = any(np.isclose(v, c, rtol=1e-6, atol=0) for c in codes)
            if (known or same.sum() >= 2) and rest.size >= 2 and _separated(v, rest):
                hit = v
                break
        if hit is None:
            break
        found.append(hit)
        mask |= finite & (values == hit)
        data = data[data != hit]
    return mask, found


def apply(values, unit, nodata, where, attrs: dict, stacklevel=4):
    """``values`` with the undefined points NaN; the count and values written to ``attrs``, with a warning."""
    mask, found = find(values, unit, nodata)
    n = int(mask.sum())
    if not n:
        return np.asarray(values, dtype=float)
    out = np.array(values, dtype=float)
    out[mask] = np.nan
    shown = ", ".join(f"{v:g} {unit or ''}".strip() for v in found)
    inch = [v for v in found if unit and _is_inch(v, unit)]
    why = " (±1 inch: a stylus's out-of-range code)" if inch else ""
    attrs["nodata_count"] = int(attrs.get("nodata_count", 0)) + n
    attrs["nodata_values"] = shown
    attrs["flag_nodata"] = 1
    warnings.warn(f"{where}: {n} of {values.size} points ({100 * n / values.size:.1f} %) hold the fill value "
                  f"{shown}{why}, far outside the other heights; they are undefined points (NaN dropouts), not "
                  "surface. Pass nodata=None to keep them as heights, or nodata=<value> to name the fill value.",
                  DataQualityWarning, stacklevel=stacklevel)
    return out


def _is_inch(v, unit):
    try:
        return np.isclose(abs(float(_units.convert(v, unit, "m"))), INCH_M, rtol=1e-6)
    except Exception:  # noqa: BLE001
        return False
