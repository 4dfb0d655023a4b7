"""Row-level repairs of text tables: decimal commas, footer lines, a last row cut by the end of the file."""

from __future__ import annotations

import re
import warnings

from ..errors import DataQualityWarning
from ._cells import _is_comment, split, to_float


#: a number written with a decimal comma: 12,5  -0,003  ,5  1,5E-03 (not '1,' and not 1.234,5: thousands marks
#: stay an error)
_COMMA_NUMBER = re.compile(r"[-+]?\d*,\d+(?:[eE][-+]?\d+)?")


def _points_for_decimal_commas(lines, delimiter):
    """The lines with decimal commas turned into points, or None when the file does not use them.

    Only for tables whose columns are separated by semicolons, tabs or white space
    (with comma-separated columns a comma cannot also be the decimal mark), and
    only when at least two rows hold two or more such numbers.  A cell changes
    only when it is a number with a decimal comma as a whole, so text cells of the
    header and preamble stay as they are.
    """
    # the evidence is sought in (at most) 200 lines with a comma among the first 2000: a file
    # without commas, or a comma-separated one, costs next to nothing however long it is
    sample = []
    for ln in lines[:2000]:
        if "," in ln and ln.strip() and not _is_comment(ln):
            sample.append(ln)
            if len(sample) == 200:
                break
    candidates = [delimiter] if delimiter != "auto" else [";", "\t", None]
    best, best_count = None, 0
    for delim in candidates:
        if delim == ",":
            continue
        count = sum(sum(bool(_COMMA_NUMBER.fullmatch(c)) for c in split(ln, delim)) >= 2 for ln in sample)
        if count > best_count:
            best, best_count = delim, count
    if best_count < 2:          # two rows of two such numbers each: evidence, not a stray cell
        return None

    def convert(line):
        if "," not in line or _is_comment(line):
            return line
        cells = line.split(best) if best is not None else line.split()
        if not any(_COMMA_NUMBER.fullmatch(c.strip().strip('"').strip()) for c in cells):
            return line
        out = [c.replace(",", ".") if _COMMA_NUMBER.fullmatch(c.strip().strip('"').strip()) else c for c in cells]
        return (best if best is not None else "\t").join(out)

    return [convert(ln) for ln in lines]


def _drop_footer(rows, delim, n, mixed, notes):
    """Drop trailing lines that hold no number (an export's footer such as ``]5[JAL03-01_Freq0.1-100_``)."""
    def footer(row):
        cells = [c for c in split(row, delim) if c]
        if not any(_parses(c) for c in cells):
            return True
        # 'End of data: 5 points': text first; a table with text columns (mixed) keeps such rows
        return not mixed and not _parses(cells[0]) and len(cells) < n

    k = len(rows)
    while k > 1 and footer(rows[k - 1]):
        k -= 1
    if k < len(rows):
        footer = [r.strip()[:60] for r in rows[k:]]
        notes.append(f"{len(footer)} trailing footer line(s) that are no data rows ignored: {footer[:3]}")
    return rows[:k]


def _parses(cell):
    try:
        to_float(cell)
        return True
    except ValueError:
        return False


def _digits(cell):
    return len(re.sub(r"[^0-9]", "", cell.split("e")[0].split("E")[0]))


def _drop_cut_row(rows, text, delim, n, path, notes):
    """Drop a last row that the end of the file cut (with a warning)."""
    if len(rows) < 3 or text.endswith("\n") or text.endswith("\r"):
        return rows
    last = split(rows[-1], delim)
    if delim is not None and len(last) > n and last[-1] == "":
        last = last[:-1]
    cut = None
    if len(last) < n:
        cut = f"{len(last)} of {n} cells"
    elif last[-1] and not _parses(last[-1]) and any(_parses(c) for c in split(rows[-2], delim)[len(last) - 1:len(last)]):
        cut = f"its last cell {last[-1]!r} is a fragment, not a number"
    else:
        j = len(last) - 1
        above = [cells[j] for cells in (split(r, delim) for r in rows[-21:-1])
                 if len(cells) > j and cells[j] and _digits(cells[j]) > 0]
        d = _digits(last[-1])
        if above and d < min(_digits(c) for c in above) and ("e" in last[-1].lower()) == all(
                "e" in c.lower() for c in above):
            cut = f"its last number {last[-1]!r} has fewer digits than every value above it"
    if cut is None:
        return rows
    warnings.warn(f"{path}: the file ends without a line break inside its last row ({cut}); the file looks cut "
                  f"off, so that row ({rows[-1].strip()[:60]!r}) was dropped. Re-export the file if data are missing.",
                  DataQualityWarning, stacklevel=4)
    notes.append(f"last row {rows[-1].strip()[:60]!r} dropped: file cut ({cut})")
    return rows[:-1]
