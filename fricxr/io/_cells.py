"""Cells of text tables: numbers, splitting and quotes, comment lines."""

from __future__ import annotations

import numpy as np


def to_float(cell: str) -> float:
    """Parse a number cell; empty or 'NaN' gives NaN, a non-number raises ValueError."""
    c = cell.strip()
    if c == "" or c.lower() in ("nan", "na", "n/a", "--"):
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


def _is_comment(line: str) -> bool:
    return line.lstrip().startswith(_COMMENT)


def _uncomment(line: str) -> str:
    s = line.lstrip()
    for c in _COMMENT:
        if s.startswith(c):
            return s.lstrip(c[0]).lstrip("/").strip()
    return s.strip()
