"""Cells of text tables: numbers, splitting and quotes, comment lines."""

from __future__ import annotations

import re

import numpy as np


#: cells that mean "no value" (pandas' default missing-value markers, which the fast parser of a table
#: applies, and '--'/'---'): the row-by-row reading and the search for the data rows must agree with it
MISSING = frozenset(["", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND", "1.#QNAN",
                     "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null", "--", "---"])
_MISSING_LOWER = frozenset(m.lower() for m in MISSING)


def to_float(cell: str) -> float:
    """Parse a number cell; empty or a missing-value marker ('NaN', 'NA', '#N/A', 'null', '--') gives NaN,
    a non-number raises ValueError."""
    c = cell.strip()
    if c.lower() in _MISSING_LOWER:
        return np.nan
    return float(c)


def is_numeric_row(cells: list[str]) -> bool:
    """True if every non-empty cell of a row is a number (or NaN)."""
    seen = False
    for c in cells:
        if c == "":
            continue
        try:
            to_float(c)
        except ValueError:
            return False
        seen = True
    return seen


_COMMENT = ("#", "%", "//")


def split(line: str, delim: str | None) -> list[str]:
    """Split a table line, stripping each cell and the quotes around it (a ``"`` inside a name stays: ``E"``)."""
    cells = line.split(delim) if delim is not None else line.split()
    return [unquote(c) for c in cells]


def unquote(cell: str) -> str:
    """A cell without the quotes that enclose it: ``"X(μm)"`` -> ``X(μm)``; a doubled quote inside is one quote
    and a quote inside a name stays (``E"`` is the loss modulus)."""
    c = cell.strip()
    if len(c) >= 2 and c[0] == '"' and c[-1] == '"':
        c = c[1:-1].replace('""', '"')
    elif c.startswith('"') and c.count('"') == 1:
        c = c[1:]            # an opening quote whose closing one went with the delimiter
    return c.strip()


#: a row that starts with a spreadsheet's missing-value cell is data, not a '#' comment
_LEADING_NA = re.compile(r"#(N/A|NA)(?=$|[\s,;])")


def _is_comment(line: str) -> bool:
    s = line.lstrip()
    return s.startswith(_COMMENT) and not _LEADING_NA.match(s)


def _uncomment(line: str) -> str:
    s = line.lstrip()
    for c in _COMMENT:
        if s.startswith(c):
            return s.lstrip(c[0]).lstrip("/").strip()
    return s.strip()
