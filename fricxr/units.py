"""The one place where units are parsed and converted.

fricxr stores every quantity in SI (m, s, Pa, m/s, Hz, Pa·s), temperatures in
degC, as an ``attrs["units"]`` string.  Conversion happens only at the edges
(readers, constructors, display) through :func:`to_canonical` and
:func:`convert`.

The units met in instrument files are converted with one explicit table,
:data:`TABLE` (unit -> dimension, factor, offset: ``SI = value * factor +
offset``), checked by the tests against hand-computed factors; anything else goes
through pint.  Rotation rates need the table: pint treats the radian as
dimensionless and a cycle, turn or revolution as 2π rad, so a plain pint
conversion maps 1 rad/s to 1 Hz and 1 cycle/min to 2π/60 Hz.  Here a frequency is
cycles per second: 1 rad/s = 1/(2π) Hz, 1 deg/s = 1/360 Hz, 1 turn/s =
1 cycle/s = 1 Hz, 1 rpm = 1 cycle/min = 1/60 Hz.
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np

from .errors import UnitError

#: Spellings met in instrument files, mapped to the spelling used in :data:`TABLE` or by pint.
_ALIASES = {
    "°c": "degC", "ºc": "degC", "deg c": "degC", "degc": "degC", "celsius": "degC", "c": "degC",
    "° c": "degC", "degree celsius": "degC", "degrees celsius": "degC", "oc": "degC",
    "°f": "degF", "degf": "degF", "ºf": "degF", "fahrenheit": "degF",
    "k": "K", "kelvin": "K", "°k": "K",
    "µm": "um", "μm": "um", "㎛": "um", "㎜": "mm", "µs": "us", "μs": "us", "℃": "degC", "° c.": "degC", "micron": "um", "microns": "um", "micrometer": "um", "micrometre": "um",
    "mm/sec": "mm/s", "m/sec": "m/s", "km/hr": "km/h", "kph": "km/h", "kmh": "km/h", "km/hour": "km/h",
    "-": "1", "": "1", "1": "1", "dimensionless": "1", "%": "percent", "phr": "phr",
    "rad/sec": "rad/s", "hz": "Hz", "khz": "kHz", "pa": "Pa", "kpa": "kPa", "mpa": "MPa", "gpa": "GPa",
    "å": "angstrom", "angstroms": "angstrom", "sec": "s", "second": "s", "seconds": "s",
    "r/min": "rpm", "u/min": "rpm", "rev/min": "rpm", "1/min": "1/min", "r/s": "rps", "rev/s": "rps",
}

#: Spellings whose case matters (checked before the case-insensitive aliases):
#: 'mPa' is millipascal, not the megapascal that the alias 'mpa' stands for.
_CASE_SENSITIVE = {"mPa": "mPa", "mHz": "mHz", "MHz": "MHz", "Ms": "Ms"}

#: Canonical unit of each physical dimension used in fricxr.
CANONICAL = {
    "length": "m",
    "area": "m^2",
    "time": "s",
    "frequency": "Hz",
    "velocity": "m/s",
    "pressure": "Pa",
    "temperature": "degC",
    "temperature_difference": "K",
    "dimensionless": "1",
    "filler": "phr",
    "inverse_length": "1/m",
    "energy_per_mole": "J/mol",
}

_PSI = 0.45359237 * 9.80665 / 0.0254 ** 2  # lbf/in^2 in Pa

#: The conversion table: unit -> (dimension, factor, offset) with SI = value * factor + offset
#: (SI here means the canonical unit of the dimension, degC for temperatures).
TABLE: dict[str, tuple[str, float, float]] = {
    # length
    "m": ("length", 1.0, 0.0), "mm": ("length", 1e-3, 0.0), "cm": ("length", 1e-2, 0.0),
    "um": ("length", 1e-6, 0.0), "nm": ("length", 1e-9, 0.0), "km": ("length", 1e3, 0.0),
    "angstrom": ("length", 1e-10, 0.0), "in": ("length", 0.0254, 0.0), "inch": ("length", 0.0254, 0.0),
    # time
    "s": ("time", 1.0, 0.0), "ms": ("time", 1e-3, 0.0), "us": ("time", 1e-6, 0.0), "ns": ("time", 1e-9, 0.0),
    "min": ("time", 60.0, 0.0), "h": ("time", 3600.0, 0.0),
    # frequency (cycles per second)
    "Hz": ("frequency", 1.0, 0.0), "kHz": ("frequency", 1e3, 0.0), "MHz": ("frequency", 1e6, 0.0),
    "mHz": ("frequency", 1e-3, 0.0), "1/s": ("frequency", 1.0, 0.0), "s^-1": ("frequency", 1.0, 0.0),
    "1/min": ("frequency", 1 / 60, 0.0), "min^-1": ("frequency", 1 / 60, 0.0),
    "rpm": ("frequency", 1 / 60, 0.0), "rps": ("frequency", 1.0, 0.0), "cps": ("frequency", 1.0, 0.0),
    "cpm": ("frequency", 1 / 60, 0.0),
    # velocity
    "m/s": ("velocity", 1.0, 0.0), "mm/s": ("velocity", 1e-3, 0.0), "um/s": ("velocity", 1e-6, 0.0),
    "cm/s": ("velocity", 1e-2, 0.0), "km/s": ("velocity", 1e3, 0.0), "mm/min": ("velocity", 1e-3 / 60, 0.0),
    "m/min": ("velocity", 1 / 60, 0.0), "km/h": ("velocity", 1 / 3.6, 0.0), "m/h": ("velocity", 1 / 3600, 0.0),
    "mph": ("velocity", 0.44704, 0.0),
    # pressure / modulus
    "Pa": ("pressure", 1.0, 0.0), "hPa": ("pressure", 1e2, 0.0), "kPa": ("pressure", 1e3, 0.0),
    "MPa": ("pressure", 1e6, 0.0), "GPa": ("pressure", 1e9, 0.0), "mPa": ("pressure", 1e-3, 0.0),
    "bar": ("pressure", 1e5, 0.0), "mbar": ("pressure", 1e2, 0.0), "psi": ("pressure", _PSI, 0.0),
    "ksi": ("pressure", 1e3 * _PSI, 0.0), "N/m^2": ("pressure", 1.0, 0.0), "N/mm^2": ("pressure", 1e6, 0.0),
    "dyn/cm^2": ("pressure", 0.1, 0.0),
    # temperature (canonical degC)
    "degC": ("temperature", 1.0, 0.0), "K": ("temperature", 1.0, -273.15),
    "degF": ("temperature", 5 / 9, -32 * 5 / 9),
    # force and angle (other columns of DMA exports: force, phase), so that their units rows are recognised
    "N": ("force", 1.0, 0.0), "kN": ("force", 1e3, 0.0), "mN": ("force", 1e-3, 0.0),
    "deg": ("angle", 1.0, 0.0),
    # dimensionless
    "1": ("dimensionless", 1.0, 0.0), "percent": ("dimensionless", 1e-2, 0.0),
    "phr": ("filler", 1.0, 0.0),
    # inverse length (wavenumbers)
    "1/m": ("inverse_length", 1.0, 0.0), "1/mm": ("inverse_length", 1e3, 0.0),
    "1/um": ("inverse_length", 1e6, 0.0), "1/nm": ("inverse_length", 1e9, 0.0),
    "m^-1": ("inverse_length", 1.0, 0.0),
}

#: Fraction of one cycle per angle unit and seconds per time unit, for rotation rates
#: written as <angle>/<time> (rad/s, deg/min, cycles/min, turn/s, rev/h ...).
_ANGLE = {"rad": 1 / (2 * math.pi), "radian": 1 / (2 * math.pi), "radians": 1 / (2 * math.pi),
          "deg": 1 / 360, "degree": 1 / 360, "degrees": 1 / 360, "°": 1 / 360,
          "turn": 1.0, "turns": 1.0, "rev": 1.0, "revs": 1.0, "revolution": 1.0, "revolutions": 1.0,
          "cycle": 1.0, "cycles": 1.0, "cyc": 1.0}
_TIME = {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3, "min": 60.0, "minute": 60.0,
         "minutes": 60.0, "h": 3600.0, "hr": 3600.0, "hour": 3600.0, "hours": 3600.0}
_ROTATION = re.compile(r"^\s*(?P<angle>[a-z°]+)\s*(?:/|\s+per\s+)\s*(?P<time>[a-z]+)\s*$"
                       r"|^\s*(?P<angle2>[a-z°]+)\s*[\s.*·]\s*(?P<time2>[a-z]+)\s*(?:\^|\*\*)?\s*-1\s*$")


def _rotation(unit_lower: str):
    """Hz per unit of a rotation rate such as 'rad/s' or 'cycles/min' (None if it is not one)."""
    m = _ROTATION.match(unit_lower.replace("⁻¹", "^-1"))
    if not m:
        return None
    angle = m.group("angle") or m.group("angle2")
    time = m.group("time") or m.group("time2")
    if angle in _ANGLE and time in _TIME:
        return _ANGLE[angle] / _TIME[time]
    return None


@functools.lru_cache(maxsize=1)
def registry():
    """The shared pint unit registry (created on first use, only for units outside :data:`TABLE`)."""
    import pint

    ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    # parts per hundred rubber: a mass fraction label, kept as its own unit.
    ureg.define("phr = [filler_content]")
    return ureg


#: superscript exponents as people type them in headers (m², µm³, m⁴, mm⁻¹)
_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_SUPERSCRIPT_POWER = re.compile("⁻?[⁰¹²³⁴⁵⁶⁷⁸⁹]+")


def normalise(unit: str) -> str:
    """Return the canonical spelling of a unit string met in a file or argument."""
    if unit is None:
        raise UnitError("unit is None: give a unit string such as 'Pa', 'Hz' or 'm'.")
    text = str(unit).strip()
    bare = text.replace("[", "").replace("]", "").strip()
    if bare in _CASE_SENSITIVE:
        return _CASE_SENSITIVE[bare]
    key = bare.lower()
    if key in _ALIASES:
        return _ALIASES[key]
    text = bare.replace("µ", "u").replace("μ", "u").replace("°C", "degC").replace("°F", "degF")
    text = text.replace("**", "^").replace("·", "*")
    text = _SUPERSCRIPT_POWER.sub(lambda m: "^" + m.group(0).translate(_SUPERSCRIPT), text)   # 'µm³' -> 'um^3'
    text = re.sub(r"\s*/\s*", "/", text)
    if text in TABLE:
        return text
    if text.lower() in _ALIASES:
        return _ALIASES[text.lower()]
    for key in TABLE:  # case-insensitive match when it is unambiguous (e.g. 'MM/S', 'KPA')
        if key.lower() == text.lower() and sum(k.lower() == key.lower() for k in TABLE) == 1:
            return key
    return text.replace("°", "deg")


@functools.lru_cache(maxsize=512)
def _lookup(unit: str):
    """(dimension, factor, offset) of a unit, from the table, the rotation rule or pint."""
    norm = normalise(unit)
    if norm in TABLE:
        return TABLE[norm]
    rot = _rotation(norm.lower())
    if rot is not None:
        return ("frequency", rot, 0.0)
    return None


def _quantity(unit: str, what: str):
    ureg = registry()
    try:
        return ureg.Quantity(1.0, normalise(unit))
    except Exception:  # pint raises several unrelated classes
        raise UnitError(
            f"{what}: unknown unit {unit!r}. Use a unit such as 'Pa', 'MPa', 'Hz', "
            "'rad/s', 'm', 'um', 'mm/s' or 'degC'."
        ) from None


def is_known(unit: str) -> bool:
    """True if ``unit`` is a unit of :data:`TABLE`, a rotation rate, or a compound unit pint parses.

    Single words that pint happens to know (``T`` tesla, ``h`` Planck ...) count only
    when they are in the table, so that column names are not mistaken for units.
    """
    try:
        if _lookup(unit) is not None:
            return True
    except UnitError:
        return False
    norm = normalise(unit)
    if not re.search(r"[/^*.\d]", norm):
        return False
    try:
        _quantity(unit, "unit")
        return True
    except UnitError:
        return False


def is_angular(unit: str) -> bool:
    """True for angular-frequency units such as 'rad/s' (radians per time)."""
    return bool(re.search(r"rad", normalise(unit)))


def convert(values, from_unit: str, to_unit: str, *, what: str = "value"):
    """Convert ``values`` from ``from_unit`` to ``to_unit``.

    Offsets (degC, K, degF) are handled; rotation rates are cycles per second
    (1 rad/s = 1/(2π) Hz, 1 deg/s = 1/360 Hz, 1 cycle/min = 1 rpm = 1/60 Hz).

    Raises
    ------
    UnitError
        If either unit is unknown or the two are not of the same dimension.
    """
    values = np.asarray(values, dtype=float)
    src, dst = normalise(from_unit), normalise(to_unit)
    if src == dst:
        return values.copy()
    a, b = _lookup(from_unit), _lookup(to_unit)
    if a is not None and b is not None:
        if a[0] != b[0]:
            raise UnitError(f"{what}: cannot convert {from_unit!r} to {to_unit!r} ({a[0]} is not {b[0]}).")
        return _affine(values, a, b)
    if (a is not None and a[0] == "frequency") or (b is not None and b[0] == "frequency"):
        # a rotation/frequency unit on one side and a pint unit on the other: go through Hz
        hz = ("frequency", 1.0, 0.0)
        if a is not None:
            return _pint(_affine(values, a, hz), "Hz", to_unit, what)
        return _affine(_pint(values, from_unit, "Hz", what), hz, b)
    return _pint(values, from_unit, to_unit, what)


def affine_map(from_unit: str, to_unit: str, *, what: str = "value") -> tuple[float, float]:
    """(factor, offset) with value_in_to_unit = factor * value_in_from_unit + offset.

    Every unit fricxr converts is affine (scale, plus an offset for temperatures),
    so this pair converts arrays lazily, e.g. dask arrays, without touching their values.
    """
    zero, one = to_canonical(np.array([0.0, 1.0]), from_unit, to_unit, what=what)
    return float(one - zero), float(zero)


def _affine(values, a, b):
    si = values * a[1] + a[2] if (a[1] != 1.0 or a[2] != 0.0) else values.copy()
    if b[1] == 1.0 and b[2] == 0.0:
        return si
    return (si - b[2]) / b[1]


def _pint(values, from_unit, to_unit, what):
    q_src, q_dst = _quantity(from_unit, what), _quantity(to_unit, what)
    if q_src.dimensionality != q_dst.dimensionality:
        raise UnitError(
            f"{what}: cannot convert {from_unit!r} to {to_unit!r} "
            f"({q_src.dimensionality} is not {q_dst.dimensionality})."
        )
    ureg = registry()
    try:
        return np.asarray(ureg.Quantity(values, normalise(from_unit)).to(normalise(to_unit)).magnitude, dtype=float)
    except Exception as exc:  # noqa: BLE001 - pint raises several classes
        raise UnitError(f"{what}: cannot convert {from_unit!r} to {to_unit!r} ({exc}).") from None


def check_convertible(unit: str, canonical: str, *, what: str = "value") -> None:
    """Raise :class:`UnitError` unless ``unit`` converts to ``canonical``."""
    a, b = _lookup(unit), _lookup(canonical)
    if a is not None and b is not None:
        ok = a[0] == b[0]
    else:
        try:
            convert(1.0, unit, canonical, what=what)
            ok = True
        except UnitError as exc:
            if "unknown unit" in str(exc):
                raise
            ok = False
    if not ok:
        raise UnitError(
            f"{what}: unit {unit!r} is not convertible to the canonical unit "
            f"{canonical!r}; give the data in a unit of that dimension."
        )


def to_canonical(values, unit: str, canonical: str, *, what: str = "value"):
    """Convert ``values`` given in ``unit`` to the canonical unit ``canonical``."""
    if unit is None:
        raise UnitError(
            f"{what}: no unit given. Pass the unit explicitly (canonical is {canonical!r})."
        )
    check_convertible(unit, canonical, what=what)
    return convert(values, unit, canonical, what=what)


def same_unit(a: str, b: str) -> bool:
    """True if two unit strings denote the same unit (same scale and offset)."""
    try:
        return normalise(a) == normalise(b) or bool(
            np.isclose(convert(1.0, a, b), 1.0) and np.isclose(convert(2.0, a, b), 2.0)
        )
    except UnitError:
        return False


__all__ = ["CANONICAL", "TABLE", "affine_map", "parse_quantity", "convert", "is_known", "to_canonical", "check_convertible", "same_unit", "is_angular",
           "normalise", "registry"]


# --------------------------------------------------------------------------
# quantities written as text: "50 degF", "12.3 kPa", "1/mm"
# --------------------------------------------------------------------------

_QUANTITY = re.compile(r"^\s*(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?P<unit>.*?)\s*$")


def parse_quantity(text: str, *, what: str = "value") -> tuple[float, str]:
    """``(number, unit)`` of a quantity written as text, e.g. ``"50 degF"``, ``"12.3 kPa"``, ``"1/mm"``.

    A leading number is required; a unit starting with ``/`` belongs to it (``"1/mm"`` is one
    per millimetre); no unit means the canonical unit of the argument (returned as ``None``).

    Raises
    ------
    UnitError
        If the text does not start with a number or its unit is unknown.

    Examples
    --------
    >>> parse_quantity("50 degF"), parse_quantity("1/mm"), parse_quantity("3e-3")
    ((50.0, 'degF'), (1.0, '1/mm'), (0.003, None))
    """
    m = _QUANTITY.match(str(text))
    if m is None:
        raise UnitError(f"{what}: {text!r} is not a quantity; write a number and a unit, e.g. '12.3 kPa' or '50 degC'.")
    number, unit = float(m.group("number")), m.group("unit")
    if unit.startswith("/"):
        unit = "1" + unit
    if not unit:
        return number, None
    if not is_known(unit) and _lookup(unit) is None:
        raise UnitError(f"{what}: unknown unit {unit!r} in {text!r}; use a unit such as 'Pa', 'mm/s', 'degC' or '1/m'.")
    return number, unit
