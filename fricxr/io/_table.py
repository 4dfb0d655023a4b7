"""The shared text-table engine: delimiters, headers, units rows, preambles, log10 columns
(:class:`Table`, :func:`read_table`).
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import ReadError
from .. import units as _units
from ._cells import _MISSING_LOWER, MISSING, _COMMENT, _is_comment, _uncomment, is_numeric_row, split, to_float, unquote  # noqa: F401
from ._rows import _drop_cut_row, _drop_footer, _points_for_decimal_commas


def sniff_delimiter(lines: list[str], path) -> str | None:
    """Delimiter of a small table: tab, comma, semicolon or white space (None)."""
    sample = [ln for ln in lines[:50] if ln.strip()]
    for delim in ("\t", ",", ";"):
        counts = [ln.count(delim) for ln in sample]
        if counts and min(counts) >= 1:
            return delim
    if sample and all(len(ln.split()) >= 2 for ln in sample):
        return None
    raise ReadError(
        f"{path}: cannot find the column delimiter (tried tab, comma, semicolon and white space); "
        "every data row needs at least two columns separated by one of these."
    )


_META_LINE = re.compile(r"^\s*([^:=\t,;]{1,60}?)\s*(?::|=|\t|,|;)\s*(.*?)\s*$")


class Table:
    """A parsed text table: header, optional units row, data rows, preamble metadata.

    Attributes
    ----------
    names : list of str
        Column names (from the header row, a ``#`` comment header, or ``columns=``).
    units : list of str or None
        The units row, None when the file has none.
    data : ndarray (nrows, ncols) of float
        NaN for empty or non-numeric cells (see :meth:`floats` for strict parsing).
    meta : dict
        ``key: value`` / ``key = value`` lines of the preamble before the table.
    notes : list of str
        What the parser did that a user should know (comment header, truncated row).
    preamble : list of str
        The lines before the header as written (comment marks removed).
    """

    def __init__(self, path, names, units, rows, first_line, delimiter, meta, notes, header_line):
        self.path, self.names, self.units, self.rows = path, names, units, rows
        self.first_line, self.delimiter, self.meta, self.notes = first_line, delimiter, meta, notes
        self.header_line = header_line
        self.preamble: list[str] = []
        self.mixed = False          # text columns (labels) allowed: they read as NaN
        self._data = None

    @property
    def ncols(self):
        return len(self.names)

    def cells(self):
        """Data rows as lists of stripped strings (padded to ``ncols``)."""
        n = self.ncols
        return [(split(r, self.delimiter) + [""] * n)[:n] for r in self.rows]

    @property
    def data(self) -> np.ndarray:
        if self._data is None:
            self._data = self._parse()
        return self._data

    def _parse(self):
        n = self.ncols
        fast = _fast_numeric(self.rows, self.delimiter, n)
        if fast is not None:
            return fast
        out = np.full((len(self.rows), n), np.nan)
        text_cols = self._text_columns() if self.mixed else set()
        for i, raw in enumerate(self.rows):
            cells = split(raw, self.delimiter)
            if len(cells) > n and any(c for c in cells[n:]):
                raise ReadError(f"{self.path}: line {self.first_line + i}: {len(cells)} cells for {n} columns "
                                f"{self.names}; check the delimiter or the header.")
            for j, c in enumerate(cells[:n]):
                if j in text_cols:
                    continue
                try:
                    out[i, j] = to_float(c)
                except ValueError:
                    hint = ("it looks like a decimal comma; replace decimal commas by points (fricxr reads '.' "
                            "as the decimal mark)" if re.fullmatch(r"[-+]?\d+,\d+", c) else
                            "fix the cell or remove the row (a units row must come right after the header)")
                    raise ReadError(f"{self.path}: line {self.first_line + i}, column {self.names[j]!r}: {c!r} is not "
                                    f"a number; {hint}.") from None
        return out

    def _text_columns(self):
        """Columns where no cell is a number (labels such as an action or sample name)."""
        rows = self.cells()
        return {j for j in range(self.ncols) if not any(_is_number(r[j]) for r in rows if r[j])}

    def attrs(self, extra_notes=()) -> dict:
        """The preamble as ``meta_<key>`` attrs and the reader's notes as ``reader_notes`` (when there are any)."""
        out = {f"meta_{k}": str(v) for k, v in self.meta.items()}
        notes = list(self.notes) + list(extra_notes)
        if notes:
            out["reader_notes"] = "; ".join(notes)
        return out


def _is_number(cell):
    try:
        to_float(cell)
        return True
    except ValueError:
        return False


def _fast_numeric(rows, delim, n):
    """All rows as floats through pandas' C parser (None when a cell is not a number)."""
    if not rows:
        return np.empty((0, n))
    # pandas' usecols drops cells beyond the n-th silently: rows with more (non-empty) cells than the header
    # go to the row-by-row parser, which names them
    if delim is None:
        if any(len(r.split()) > n for r in rows):
            return None
    elif any(r.count(delim) >= n and any(c for c in split(r, delim)[n:]) for r in rows):
        return None
    import io as _io

    import pandas as pd

    try:
        df = pd.read_csv(_io.StringIO("\n".join(rows)), sep=r"\s+" if delim is None else delim, header=None,
                         names=list(range(n)), usecols=range(n), dtype=float, engine="c", quotechar='"',
                         na_values=sorted(MISSING), keep_default_na=True,
                         skip_blank_lines=False, index_col=False)
    except (ValueError, TypeError, IndexError, pd.errors.ParserError):
        return None
    if len(df) != len(rows):
        return None
    return df.to_numpy(float)


def _numeric_cells(line, delim, mixed=False):
    """Number of cells of a data row (0 if the line is not one).

    A data row is all numbers (first cell not empty); with ``mixed``, rows with at
    least two numbers and text labels (sample names, conditions) count too.
    """
    cells = split(line, delim)
    if delim is not None and len(cells) > 1 and cells[-1] == "":
        cells = cells[:-1]  # trailing delimiter
    if not cells or (cells[0] == "" and delim is None):
        return 0
    if mixed:
        numbers = blank = 0
        for c in cells:
            if c.strip().lower() in _MISSING_LOWER:     # '', 'NA', '#N/A', 'null', 'nan': a missing value
                blank += 1
                continue
            try:
                float(c)
                numbers += 1
            except ValueError:
                pass
        # text labels need two numbers beside them; a row of one number and empty cells is a row with missing values
        return len(cells) if numbers >= 2 or (numbers and numbers + blank == len(cells)) else 0
    return len(cells) if is_numeric_row(cells) else 0


def _find_data(lines, min_cols, mixed=False):
    """(index of the first data line, delimiter, ncols): the first run of numeric rows of equal width."""
    content = [i for i, ln in enumerate(lines) if ln.strip() and not _is_comment(ln)]
    for pos, i in enumerate(content):
        for delim in ("\t", ",", ";", None):
            if delim is not None and delim not in lines[i]:
                continue
            widths = _widths(lines[i], delim, mixed)
            if not widths or max(widths) < min_cols:
                continue
            for k in content[pos + 1: pos + 3]:
                row = _widths(lines[k], delim, mixed)
                if widths & row:
                    widths = widths & row
                elif not (k == content[-1] and row and 0 < min(row) <= min(widths)):  # a cut last row may be shorter
                    widths = set()
                    break
            wide = sorted(w for w in widths if w >= min_cols)
            if wide:        # rows whose last cells are empty ('0.00,') count with the columns they leave empty
                return i, delim, wide[0]
    return None


def _widths(line, delim, mixed):
    """The column counts a data row may stand for: its cell count, and one more when its last cell is empty
    (``0,10,12,`` is a trailing delimiter, or a row whose last value is missing: the rows around tell)."""
    n = _numeric_cells(line, delim, mixed)
    if not n:
        return set()
    if delim is not None and line.rstrip("\r\n").rstrip(" ").endswith(delim) and len(split(line, delim)) == n + 1:
        return {n, n + 1}
    return {n}


def split_header(line: str, delim, n: int):
    """Split a header line into ``n`` names (None when it does not fit).

    Tries the data delimiter, then tabs/two spaces, then words where a bracketed unit
    joins the word before it and ``log10``/``log``/``ln`` the word after it
    (``# freq (Hz)  E' (Pa)`` or ``log10 v (m/s) mu``).
    """
    text = _uncomment(line) if _is_comment(line) else line.strip()
    tries = []
    if delim is not None:
        cells = split(text, delim)
        if len(cells) == n + 1 and cells[-1] == "":
            cells = cells[:-1]
        if len(cells) == n and any(cells):  # empty cells allowed here (units rows such as 'mm/s,,phr,,')
            return cells
    for d in ("\t", ",", ";"):
        if d != delim and d in text:
            tries.append(split(text, d))
    tries.append([c.strip() for c in re.split(r"\t|\s{2,}", text.strip()) if c.strip()])
    words = text.split()
    merged: list[str] = []
    join_next = False
    for w in words:
        if merged and (join_next or w[:1] in "([" or w in ("/", "in")):
            merged[-1] += " " + w
            join_next = w in ("/", "in")
        else:
            merged.append(w)
            join_next = bool(re.fullmatch(r"(?i)log10|log_10|log|lg|ln", w))
    tries.append(merged)
    for cells in tries:
        if len(cells) == n and all(c for c in cells):
            return [unquote(c) for c in cells]
    bracketed = re.findall(r"\[[^\[\]]*\]", text)
    if len(bracketed) == n - 1 and re.fullmatch(r"\s*(\[[^\[\]]*\]\s*)+", text):
        return [""] + bracketed   # a units row with no unit for the first (index) column
    return None


def looks_like_units(cells, share: float = 1.0) -> bool:
    """True if at least ``share`` of the non-empty cells are units (``mm``, ``[Pa]``, ``°C``, ``1/s``, ``-``, ``1``)
    and at least one is a real unit."""
    known = total = real = 0
    for c in cells:
        c = c.strip().strip("[]()").strip()
        if c == "":
            continue
        total += 1
        if c in ("1", "-", "--"):
            known += 1
        elif not is_numeric_row([c]) and _units.is_known(c):
            known += 1
            real += 1
    return real > 0 and known >= share * total


def _meta(lines) -> dict:
    """``key: value`` / ``key = value`` / ``key<TAB>value`` lines of a preamble as a dict."""
    out = {}
    free = []
    repeats: dict = {}
    for ln in lines:
        text = _uncomment(ln) if _is_comment(ln) else ln.strip()
        if not text:
            continue
        m = _META_LINE.match(text)
        if m and m.group(2) != "":
            key = re.sub(r"\W+", "_", m.group(1).strip().lower()).strip("_") or "field"
            base = key
            k = repeats.get(base, 1)
            while key in out:                     # 'note', 'note_2', ...: counted per name, not searched from 2
                k += 1
                key = f"{base}_{k}"
            repeats[base] = k
            out[key] = m.group(2).strip().strip('"')
        else:
            free.append(text)
    if free:
        out["preamble"] = "\n".join(free)[:2000]
    return out


def read_table(text: str, path, *, delimiter="auto", columns=None, min_cols: int = 2,
               default_columns=None, mixed: bool = False) -> Table:
    """Parse a delimited text table as labs export it.

    * a header row, or the last ``#`` comment line before the data when it has one
      name per column (``# freq (Hz)  E' (Pa)  E'' (Pa)``);
    * an optional units row right under the header;
    * any preamble before the header (``name: road A``, ``N = 1024``, ``dx, 0.01 mm``)
      is kept in :attr:`Table.meta`;
    * headerless numeric files when ``columns`` names the columns;
    * a last row cut inside its last number (no final newline, fewer digits than every
      value above it, or missing cells) is dropped with a
      :class:`~fricxr.DataQualityWarning`.

    Raises
    ------
    ReadError
        No numeric rows, no header (and no ``columns``), an unknown delimiter.
    """
    if columns is not None and (isinstance(columns, (str, bytes)) or not all(isinstance(c, str) for c in columns)):
        shown = repr(columns) if len(repr(columns)) < 80 else repr(columns)[:77] + "..."
        raise ReadError(f"{path}: columns={shown} must be a list of column names (strings) in file order, e.g. "
                        "columns=['frequency', \"E'\", \"E''\"].")
    lines = text.split("\n")
    notes = []
    comma_lines = _points_for_decimal_commas(lines, delimiter)
    found = _locate(lines if comma_lines is None else comma_lines, delimiter, min_cols, mixed)
    if found is None:
        _no_table_error(lines, path, delimiter, min_cols)
    if comma_lines is not None:
        lines = comma_lines
        notes.append("decimal commas read as decimal points")
    start, delim, n = found
    before = [i for i in range(start) if lines[i].strip()]
    count = None
    if before and n >= 2 and re.fullmatch(r"\s*\d+\s*", lines[before[-1]]):
        count = int(lines[before.pop()])       # a point count between the header (or units line) and the data
        notes.append(f"line {start} read as the number of points ({count})")
    names = units = None
    header_line = None
    pre_end = start
    if before:
        last = before[-1]
        cand = _header_candidate(lines[last], delim, n)
        prev = before[-2] if len(before) > 1 else None
        prev_cand = _header_candidate(lines[prev], delim, n) if prev is not None else None
        if (cand is not None and prev_cand is not None and looks_like_units(cand, 0.5)
                and not looks_like_units(prev_cand, 0.5) and not is_numeric_row(prev_cand)):
            names, units, header_line, pre_end = prev_cand, cand, prev, prev
        elif cand is not None and not is_numeric_row(cand) and not looks_like_units(cand):
            names, header_line, pre_end = cand, last, last
        elif cand is not None and looks_like_units(cand) and prev_cand is None:
            units, pre_end = cand, last
        if header_line is not None and _is_comment(lines[header_line]):
            notes.append(f"column names taken from the comment line {header_line + 1}")
    if columns is not None:
        cols = [str(c) for c in columns]
        if len(cols) != n:
            raise ReadError(f"{path}: columns={cols} names {len(cols)} columns but the table has {n}"
                            + (f" ({names})" if names else "") + ".")
        if names is not None:
            notes.append(f"header {names} replaced by columns={cols}")
            units = _units_kept(names, cols, units, notes)
        names = cols
    if names is None and default_columns is not None and n <= len(default_columns):
        names = list(default_columns[:n])
        notes.append(f"no header row: columns taken as {names}")
    if names is None:
        first = lines[start].strip()[:60]
        raise ReadError(f"{path}: the table has no header row (first data line {start + 1}: {first!r}); pass "
                        f"columns= with {n} names (and the units), or add a header row.")
    meta = _meta([lines[i] for i in range(pre_end)])
    if count is not None:
        meta.setdefault("n", str(count))
    rows = [ln for ln in lines[start:] if ln.strip() and not _is_comment(ln)]
    rows = _drop_footer(rows, delim, n, mixed, notes)
    rows = _drop_cut_row(rows, text, delim, n, path, notes)
    if not rows:
        raise ReadError(f"{path}: no data rows after the header; the file holds no measurements.")
    table = Table(path, names, units, rows, start + 1, delim, meta, notes, header_line)
    table.preamble = [_uncomment(lines[i]) if _is_comment(lines[i]) else lines[i].strip()
                      for i in range(pre_end) if lines[i].strip()]
    return table


def _units_kept(header, cols, units, notes):
    """The units row for names given by ``columns=``: the file's units row, else the units the header's names state
    (``Distance_m`` -> m) for the columns whose new name states none."""
    if units is not None:
        return units
    from ._columns import describe_column

    kept = [describe_column(h).unit if describe_column(c).unit is None else None for h, c in zip(header, cols)]
    if not any(kept):
        return None
    notes.append("units of the header kept: " + ", ".join(f"{c}: {u}" for c, u in zip(cols, kept) if u))
    return [u or "" for u in kept]


def _locate(lines, delimiter, min_cols, mixed):
    if delimiter != "auto":
        return _find_data_with(lines, delimiter, min_cols, mixed)
    return _find_data(lines, min_cols, mixed)


def _header_candidate(line, delim, n):
    cells = split_header(line, delim, n)
    if cells is not None and n == 1 and re.search(r"\S\s*[:=]\s*\S", cells[0]):
        return None  # 'unit: um' above a single column is metadata, not a column name
    return cells


def _no_table_error(lines, path, delimiter, min_cols):
    content = [(i, ln) for i, ln in enumerate(lines) if ln.strip() and not _is_comment(ln)]
    if len(content) < 2:
        raise ReadError(f"{path}: needs a header row and at least one data row; found {len(content)} "
                        "non-empty line(s).")
    for i, ln in content:
        for d in (";", "\t", None):
            for j, c in enumerate(split(ln, d)):
                if re.fullmatch(r"[-+]?\d+,\d+", c):
                    raise ReadError(f"{path}: line {i + 1}, column {j + 1}: {c!r} is not a number; it looks like a "
                                    "decimal comma; replace decimal commas by points (fricxr reads '.' as the "
                                    "decimal mark).")
    if delimiter != "auto":
        raise ReadError(f"{path}: with delimiter={delimiter!r} no row has {min_cols} or more numeric columns (the "
                        f"header {content[0][1][:60]!r} has one column for the delimiter {delimiter!r}); pass "
                        "another delimiter= or leave it out to detect it.")
    raise ReadError(
        f"{path}: cannot find the column delimiter or a table of numbers (tried tab, comma, semicolon and white "
        f"space; every data row needs at least {min_cols} numeric columns separated by one of these).")


def _find_data_with(lines, delim, min_cols, mixed=False):
    for i, ln in enumerate(lines):
        if ln.strip() and not _is_comment(ln):
            n = _numeric_cells(ln, delim, mixed)
            if n >= min_cols:
                return i, delim, n
    return None


def parse_table(text: str, path, *, delimiter="auto", expect_units: bool | None = None, columns=None,
                table_out: list | None = None, mixed: bool = False):
    """Parse a table (see :func:`read_table`); return ``(names, units_row_or_None, data)``.

    ``table_out``, when a list, receives the :class:`Table` (for its metadata and notes).
    ``mixed``: rows may hold text labels; columns of text only read as NaN.
    """
    table = read_table(text, path, delimiter=delimiter, columns=columns, mixed=mixed)
    table.mixed = mixed
    if table_out is not None:
        table_out.append(table)
    units = None if expect_units is False else table.units
    return table.names, units, table.data
