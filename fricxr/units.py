"""The one place where units are parsed and converted.

fricxr stores every quantity in SI (m, s, Pa, m/s, Hz, Pa·s), temperatures in
degC, as a ``attrs["units"]`` string.  Conversion happens only at the edges
(readers, constructors, display) through :func:`to_canonical` and
:func:`convert`, which are built on pint.

Angular frequencies need care: pint treats the radian as dimensionless, so a
plain conversion would map 1 rad/s to 1 Hz.  Here a unit containing ``rad`` is
converted as an angular frequency (1 rad/s = 1/(2π) Hz).
"""

from __future__ import annotations

import functools
import re

import numpy as np

from .errors import UnitError

#: Spellings met in instrument files that pint does not know, mapped to pint's.
_ALIASES = {
    "°c": "degC",
    "ºc": "degC",
    "deg c": "degC",
    "degc": "degC",
    "celsius": "degC",
    "c": "degC",
    "°f": "degF",
    "k": "K",
    "kelvin": "K",
    "µm": "um",
    "μm": "um",
    "micron": "um",
    "microns": "um",
    "micrometer": "um",
    "mm/sec": "mm/s",
    "-": "1",
    "": "1",
    "1": "1",
    "dimensionless": "1",
    "%": "percent",
    "phr": "phr",
    "rad/sec": "rad/s",
    "hz": "Hz",
    "khz": "kHz",
    "pa": "Pa",
    "kpa": "kPa",
    "mpa": "MPa",
    "gpa": "GPa",
    # pint's cycle and revolution are 2*pi rad; in fricxr a cycle per second is 1 Hz
    "cycles/s": "Hz",
    "cycle/s": "Hz",
    "cps": "Hz",
    "rpm": "1/min",
}

#: Spellings whose case matters (checked before the case-insensitive aliases):
#: 'mPa' is millipascal, not the megapascal that the alias 'mpa' stands for.
_CASE_SENSITIVE = {"mPa": "mPa", "mHz": "mHz"}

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


@functools.lru_cache(maxsize=1)
def registry():
    """The shared pint unit registry (created on first use)."""
    import pint

    ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    # parts per hundred rubber: a mass fraction label, kept as its own unit.
    ureg.define("phr = [filler_content]")
    return ureg


def normalise(unit: str) -> str:
    """Return the pint spelling of a unit string met in a file or argument."""
    if unit is None:
        raise UnitError("unit is None: give a unit string such as 'Pa', 'Hz' or 'm'.")
    text = str(unit).strip()
    bare = text.replace("[", "").replace("]", "").strip()
    if bare in _CASE_SENSITIVE:
        return _CASE_SENSITIVE[bare]
    key = bare.lower()
    if key in _ALIASES:
        return _ALIASES[key]
    text = text.replace("µ", "u").replace("μ", "u").replace("°C", "degC").replace("°", "deg")
    return text


def _quantity(unit: str, what: str):
    ureg = registry()
    try:
        return ureg.Quantity(1.0, normalise(unit))
    except Exception as exc:  # pint raises several unrelated classes
        raise UnitError(
            f"{what}: unknown unit {unit!r}. Use a unit such as 'Pa', 'MPa', 'Hz', "
            "'rad/s', 'm', 'um', 'mm/s' or 'degC'."
        ) from exc


def is_angular(unit: str) -> bool:
    """True for angular-frequency units such as 'rad/s'."""
    return bool(re.search(r"rad", normalise(unit)))


def convert(values, from_unit: str, to_unit: str, *, what: str = "value"):
    """Convert ``values`` from ``from_unit`` to ``to_unit``.

    Offsets (degC, K) are handled; angular frequency (rad/s) converts to Hz
    with the factor 1/(2π), not 1.

    Raises
    ------
    UnitError
        If either unit is unknown or the two are not of the same dimension.
    """
    values = np.asarray(values, dtype=float)
    src, dst = normalise(from_unit), normalise(to_unit)
    if src == dst:
        return values.copy()
    ureg = registry()
    q_src, q_dst = _quantity(from_unit, what), _quantity(to_unit, what)
    if q_src.dimensionality != q_dst.dimensionality:
        raise UnitError(
            f"{what}: cannot convert {from_unit!r} to {to_unit!r} "
            f"({q_src.dimensionality} is not {q_dst.dimensionality})."
        )
    angular_src, angular_dst = is_angular(src), is_angular(dst)
    factor = 1.0
    if angular_src and not angular_dst:
        factor = 1.0 / (2.0 * np.pi)
    elif angular_dst and not angular_src:
        factor = 2.0 * np.pi
    q = ureg.Quantity(values * factor, src)
    try:
        return np.asarray(q.to(dst).magnitude, dtype=float)
    except Exception as exc:
        raise UnitError(f"{what}: cannot convert {from_unit!r} to {to_unit!r}.") from exc


def check_convertible(unit: str, canonical: str, *, what: str = "value") -> None:
    """Raise :class:`UnitError` unless ``unit`` converts to ``canonical``."""
    q_src, q_dst = _quantity(unit, what), _quantity(canonical, what)
    if q_src.dimensionality != q_dst.dimensionality:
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


__all__ = ["CANONICAL", "convert", "to_canonical", "check_convertible", "same_unit", "is_angular", "normalise", "registry"]
