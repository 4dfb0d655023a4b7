"""Profile layouts that state their sampling in a header instead of an x column.

``"length-n"``
    A stylus export whose first line is the evaluation length in mm, the second
    the number of points N, then one height per line: the step is length / N
    (the sampling pitch: 4 mm with 8000 points is 0.5 µm).  The heights' unit is
    not in the file (``height_unit=``).
``"xml"``
    An XML profile with its unit, spacing and number of points in tags beside the
    data points (``<UNITS>um</UNITS>``, ``<SPACING>0.25</SPACING>``,
    ``<POINTS>2000</POINTS>``; the spacing in the stated unit).  The points are the
    numbers of the data element (one per child element such as ``<P>``, or
    separated by white space).  Documents with a DOCTYPE or entity declarations
    are refused (untrusted input).
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from .. import units as _units
from ..errors import DataQualityWarning, ReadError, UnitError
from .detect import length_n_header

#: tags (lower case, without namespace) that state a unit, a spacing, a count, or hold the data
_UNIT_TAGS = ("units", "unit", "zunit", "z_unit", "heightunit", "height_unit", "lengthunit")
_XUNIT_TAGS = ("xunit", "x_unit", "spacingunit", "spacing_unit")
_SPACING_TAGS = ("spacing", "dx", "step", "increment", "xspacing", "x_spacing", "samplingdistance", "resolution")
_POINTS_TAGS = ("points", "npoints", "n_points", "numpoints", "number_of_points", "count", "n")
_DATA_TAGS = ("data", "points_data", "datapoints", "values", "profile_data", "heights", "z")


def _count_check(p, announced, found, what):
    if announced is not None and announced != found:
        warnings.warn(f"{p}: the {what} announces {announced} points but the file holds {found}; the file may be "
                      "cut or the header wrong.", DataQualityWarning, stacklevel=5)


def length_n(p, text, x_unit, height_unit, dx, forced=False):
    """(x, h, attrs, x unit, height unit) of a "length, N, values" export.

    Detected (not forced), the count must match the values: two numbers heading a column of heights could
    be heights themselves.
    """
    lines = [ln.strip() for ln in text.split("\n") if ln.strip()]
    found = length_n_header(lines[:8])
    if found is None:
        raise ReadError(f"{p}: not a 'length, N, values' export (the first two lines are not a length and a "
                        "number of points); pass format='text' for a plain table.")
    length, n = found
    comma = "," in lines[0] or any("," in v for v in lines[2:12])       # decimal commas (one value per line)
    try:
        h = np.array([float(v.replace(",", ".") if comma else v) for v in lines[2:]], float)
    except ValueError:
        bad = next(i for i, v in enumerate(lines[2:]) if not _is_float(v))
        raise ReadError(f"{p}: value {bad + 1} after the length and count lines, {lines[2 + bad]!r}, is not a "
                        "number; a 'length, N, values' export holds one height per line.") from None
    if not forced and h.size != n:
        raise ReadError(f"{p}: the first two lines read as an evaluation length ({length:g} mm) and a number of "
                        f"points ({n}), but {h.size} values follow: a cut 'length, N, values' export (pass "
                        "format='length-n' to read it anyway) or a column of heights (pass format='text' and dx=).")
    _count_check(p, n, h.size, "second line")
    xu = x_unit or "mm"
    step = _step(p, dx, xu) if dx is not None else length / n
    if height_unit is None:
        raise UnitError(f"{p}: a 'length, N, values' export ({length:g} mm, {n} points) does not state the unit "
                        "of its heights; pass height_unit='um' (or 'nm', 'mm').")
    attrs = {"meta_evaluation_length": f"{length:g} {xu}", "meta_n": str(n),
             "reader_notes": f"x built from the evaluation length {length:g} {xu} / {n} points"}
    return np.arange(h.size) * step, h, attrs, xu, height_unit


def _is_float(v):
    try:
        float(v.replace(",", "."))
        return True
    except ValueError:
        return False


def _step(p, dx, unit):
    """The step ``dx`` (a number in ``unit``, or a quantity string) in ``unit``."""
    if isinstance(dx, str):
        from ._columns import number_and_unit

        value, u = number_and_unit(dx)
        if value is None or not value > 0:
            raise ReadError(f"{p}: dx={dx!r}; give a positive step such as dx='0.5 um' or a number in x_unit.")
        return float(_units.convert(value, u, unit)) if u else value
    return float(dx)


def _local(tag):
    return tag.rsplit("}", 1)[-1].lower()


def xml_profile(p, text, x_unit, height_unit, dx):
    """(x, h, attrs, x unit, height unit) of an XML profile (module docstring)."""
    import xml.etree.ElementTree as ET

    if re.search(r"<!DOCTYPE|<!ENTITY", text[:100000], re.I):
        raise ReadError(f"{p}: the XML declares a DOCTYPE or entities; fricxr does not expand them (untrusted "
                        "input). Remove the declaration or export the profile as text.")
    try:
        root = ET.fromstring(text.encode("utf-8") if text.lstrip().startswith("<?xml") else text)
    except ET.ParseError as exc:
        raise ReadError(f"{p}: is not well-formed XML ({exc}); the file is cut or damaged.") from None
    tags: dict = {}
    data = None
    for el in root.iter():
        name = _local(el.tag)
        value = (el.text or "").strip()
        if name in _DATA_TAGS and data is None and (len(el) or len((el.text or "").split()) > 1):
            data = el
        elif value and len(el) == 0:
            tags.setdefault(name, value)
            unit_attr = next((v for k, v in el.attrib.items() if _local(k) in ("unit", "units")), None)
            if unit_attr and name in _SPACING_TAGS:          # <SPACING unit="mm">0.25</SPACING>
                tags.setdefault("spacingunit", unit_attr)
    if data is None:
        data = _largest_numeric(root)
    if data is None:
        raise ReadError(f"{p}: no data element ({'/'.join(_DATA_TAGS[:3])}) in the XML profile; tags found: "
                        f"{sorted(tags)[:12]}.")
    x_attr = None
    if len(data):
        parts = [_point_value(c) for c in data]
        xs = [next((v for k, v in c.attrib.items() if _local(k) in ("x", "pos", "position")), None) for c in data]
        x_attr = xs if all(v is not None for v in xs) else None
    else:
        parts = re.split(r"[\s,;]+", (data.text or "").strip())
    try:
        h = np.array([float(v) if v is not None and v.strip() else np.nan for v in parts], float)
        xv = None if x_attr is None else np.array([float(v) for v in x_attr], float)
    except ValueError:
        raise ReadError(f"{p}: a data point of the XML profile is not a number; check the data element.") from None
    unit = next((tags[t] for t in _UNIT_TAGS if t in tags), None)
    hu = height_unit or (_clean(unit) if unit else None)
    xu = x_unit or _clean(next((tags[t] for t in _XUNIT_TAGS if t in tags), None) or unit) if (x_unit or unit) else None
    spacing = next((tags[t] for t in _SPACING_TAGS if t in tags), None)
    if spacing is not None and "spacingunit" in tags and not _has_unit(spacing):
        spacing = f"{spacing} {_clean(tags['spacingunit'])}"
    if xv is not None and dx is None:           # <P x="0.25" z="1.2"/>: the positions are in the file
        for u, arg in ((xu, "x_unit"), (hu, "height_unit")):
            if u is None:
                raise UnitError(f"{p}: the XML profile states no unit (a tag such as <UNITS>um</UNITS>); pass "
                                f"{arg}='um'.")
        attrs = {f"meta_{k}": v[:200] for k, v in tags.items()}
        return xv, h, attrs, xu, hu
    if dx is None and spacing is None:
        raise ReadError(f"{p}: the XML profile states no spacing (a tag such as <SPACING>); pass dx= (a step in "
                        "x_unit).")
    for u, arg in ((xu, "x_unit"), (hu, "height_unit")):
        if u is None:
            raise UnitError(f"{p}: the XML profile states no unit (a tag such as <UNITS>um</UNITS>); pass {arg}='um'.")
        _units.check_convertible(u, "m", what=f"{p}: {arg}")
    step = _step(p, dx if dx is not None else spacing, xu)
    n = next((tags[t] for t in _POINTS_TAGS if t in tags), None)
    _count_check(p, int(float(n)) if n and _is_float(n) else None, h.size, f"<{'POINTS'}> tag")
    attrs = {f"meta_{k}": v[:200] for k, v in tags.items()}
    attrs["reader_notes"] = f"x built from the spacing {step:g} {xu}"
    return np.arange(h.size) * step, h, attrs, xu, hu


def _largest_numeric(root):
    """The element holding the most numbers (children with numeric text or attributes, or a numeric list)."""
    best, count = None, 9               # fewer than ten numbers is a header field, not a profile
    for el in root.iter():
        if len(el):
            n = sum(1 for c in el if _is_float(str(_point_value(c) or "x")))
        else:
            n = sum(1 for v in re.split(r"[\s,;]+", (el.text or "").strip()) if v and _is_float(v))
        if n > count:
            best, count = el, n
    return best


def _point_value(el):
    """The height of one data element: its text, else its z/height/value attribute."""
    if (el.text or "").strip():
        return el.text
    return next((v for k, v in el.attrib.items() if _local(k) in ("z", "h", "height", "value", "y")), None)


def _has_unit(text):
    from ._columns import number_and_unit

    return number_and_unit(text)[1] is not None


def _clean(unit):
    if unit is None:
        return None
    u = unit.strip().strip("[]()").strip()
    return {"micron": "um", "microns": "um", "micrometer": "um", "micrometre": "um"}.get(u.lower(), u)
