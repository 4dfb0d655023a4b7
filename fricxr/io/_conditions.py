"""Test conditions written in a friction file's preamble: the temperature and the nominal pressure.

Labs write them as ``temperature: 20 °C`` / ``pressure = 12.3 kPa`` lines or in a
free comment (``# dry friction, 20 °C, replica road R1, 12.3 kPa``).  A value is
taken only when it is stated once (or always the same); a number counts as a
temperature only with °C, degC, ℃, °F or a spaced ``K`` (so that compound names
such as S4K are not read as 4 K), and as a pressure only with a pressure unit;
a range (``20-40 °C``) is no single value and is not taken.
"""

from __future__ import annotations

import re

from .. import units as _units

# a number that is not the tail of a word, a longer number or a range (S4K, 1.5, 20-40 °C)
_NUMBER = r"(?<![\w.\-–])(?<!\d,)([-+]?\d+(?:[.,]\d+)?(?:[eE][-+]?\d+)?)"
_TEMPERATURE = re.compile(_NUMBER + r"\s*(°\s*C|deg\s*C|℃|°\s*F|deg\s*F)(?![A-Za-z])|" + _NUMBER + r"\s+(K)\b")
_PRESSURE = re.compile(_NUMBER + r"\s*(kPa|MPa|GPa|hPa|Pa|mbar|bar|psi|N/mm²|N/mm2|N/mm\^2|N/cm²|N/cm2|N/cm\^2|"
                                 r"N/m²|N/m2|N/m\^2)(?![A-Za-z\d])")
# a minus sign typed as U+2212 (or a hyphen look-alike) is a minus: '−20 °C' is not 20 °C
_MINUS = str.maketrans({"\u2212": "-", "\u2010": "-", "\u2011": "-", "\ufe63": "-", "\uff0d": "-"})
_UNIT_SPELLING = {"°C": "degC", "degC": "degC", "℃": "degC", "°F": "degF", "degF": "degF", "K": "K"}


#: words that announce a condition: a line with one of them and a number that gives no value is reported
_MENTIONS = {"temperature": re.compile(r"(?i)\b(temp(erature)?|t_?test)\b|(^|[\s,;(])T\s*[=:]|"
                                       r"(?<![\w.])\d+(?:[.,]\d+)?\s*C\b"),   # '20 C': a bare C is no unit
             "pressure": re.compile(r"(?i)\b(pressure|nominal[\s_]+pressure|contact[\s_]+pressure)\b|"
                                    r"(^|[\s,;(])(p|p0|σ0|σ|sigma0?)\s*[=:]")}


def _float(text):
    return float(text.replace(",", "."))     # '12,3 kPa': a decimal comma


def _temperatures(text):
    out = []
    for m in _TEMPERATURE.finditer(text):
        value, unit = (m.group(1), m.group(2)) if m.group(1) is not None else (m.group(3), m.group(4))
        unit = _UNIT_SPELLING[re.sub(r"\s+", "", unit)]
        out.append(float(_units.to_canonical(_float(value), unit, "degC", what="preamble temperature")))
    return out


def _pressures(text):
    out = []
    for m in _PRESSURE.finditer(text):
        unit = m.group(2).replace("²", "^2")
        unit = unit[:-1] + "^2" if unit.endswith(("mm2", "cm2", "/m2")) else unit
        out.append(float(_units.to_canonical(_float(m.group(1)), unit, "Pa", what="preamble pressure")))
    return out


def _one(values):
    """The value when all agree (to 1e-9 relative), else None."""
    if not values or any(abs(v - values[0]) > 1e-9 * max(abs(values[0]), 1.0) for v in values):
        return None
    return values[0]


def preamble_conditions(meta: dict, lines=None) -> dict:
    """``{'temperature': degC, 'pressure': Pa, 'temperature_text': ..., 'pressure_text': ...}`` from a preamble.

    ``lines`` are the preamble's lines as written (any order and spelling:
    ``# 20 °C, 12.3 kPa``, ``12,3 kPa`` with a decimal comma, ``℃``); without them the
    ``meta`` dict of ``key: value`` lines is read.  Keys are present only for a value
    stated once (or always the same); ``*_ambiguous`` lists the values when the
    preamble states different ones, and ``not_understood`` the lines that name a
    condition with a number that gives no value (``T = 20``, ``pressure: 12.3``).
    """
    texts = [str(t) for t in lines if str(t).strip()] if lines is not None else [f"{k}: {v}" for k, v in meta.items()]
    texts = [t.translate(_MINUS) for t in texts]
    found = {}
    unread = []
    for name, parse in (("temperature", _temperatures), ("pressure", _pressures)):
        values, where = [], []
        for text in texts:
            got = parse(text)
            values += got
            where += [text] * len(got)
            if not got and _MENTIONS[name].search(text) and re.search(r"\d", text):
                unread.append(f"{name}: {text.strip()[:80]!r}")
        one = _one(values)
        if one is not None:
            found[name] = one
            found[f"{name}_text"] = where[0][:120]
        elif values:
            found[f"{name}_ambiguous"] = values
    if unread:
        found["not_understood"] = unread
    return found
