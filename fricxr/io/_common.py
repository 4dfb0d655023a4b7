"""Helpers shared by the readers: file checks, text decoding, table parsing, masking."""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import DataQualityWarning, FricxrError, OutputExistsError, ReadError, UnitError, WriteError
from .. import units as _units


def check_path(path) -> Path:
    """Return ``path`` as a Path after checking that it is a readable, non-empty file.

    Raises
    ------
    ReadError
        For a missing file, a directory or an empty file (the message names the path).
    """
    if isinstance(path, (bytes, bytearray)):
        path = os.fsdecode(path)
    try:
        p = Path(os.fspath(path))
    except TypeError:
        raise ReadError(f"expected a file path (str or os.PathLike), got {type(path).__name__}.") from None
    try:
        exists, is_dir = p.exists(), p.is_dir()
    except OSError as exc:  # e.g. a path through a folder without search permission
        raise ReadError(f"{p}: cannot be accessed ({exc.strerror or exc}); check the permissions of its folders.") from None
    if not exists:
        folder = _missing_folder(p)
        if folder is not None:
            raise ReadError(f"{p}: no such directory {str(folder)!r}; check the path "
                            f"(current directory is {os.getcwd()}).")
        raise ReadError(f"{p}: no such file; check the path (current directory is {os.getcwd()}).")
    if is_dir:
        raise ReadError(f"{p}: is a directory, not a file; pass the path of one data file inside it.")
    if p.stat().st_size == 0:
        raise ReadError(f"{p}: the file is empty (0 bytes); re-export the data from the instrument.")
    if not os.access(p, os.R_OK):
        raise ReadError(f"{p}: permission denied (the file is not readable by this user); "
                        "change its permissions or copy it somewhere readable.")
    return p


def _missing_folder(p: Path):
    """The first folder on the way to ``p`` that does not exist (None if all exist)."""
    parent = p.absolute().parent
    missing = None
    while not parent.exists():
        missing, parent = parent, parent.parent
        if parent == parent.parent:
            break
    return missing


def read_bytes(path: Path) -> bytes:
    """``path.read_bytes()`` with OS errors turned into a ReadError naming the file."""
    try:
        return path.read_bytes()
    except PermissionError:
        raise ReadError(f"{path}: permission denied (the file is not readable by this user); "
                        "change its permissions or copy it somewhere readable.") from None
    except OSError as exc:
        raise ReadError(f"{path}: cannot be read ({exc.strerror or exc}).") from None


def output_path(path, *, overwrite: bool = False) -> Path:
    """Check an output path before writing: its folder exists and is writable; no silent replacement.

    Raises
    ------
    WriteError
        Missing folder, a directory given as the file, an unwritable folder.
    OutputExistsError
        The file exists and ``overwrite`` is False.
    """
    if isinstance(path, (bytes, bytearray)):
        path = os.fsdecode(path)
    try:
        p = Path(os.fspath(path))
    except TypeError:
        raise WriteError(f"expected an output file path (str or os.PathLike), got {type(path).__name__}.") from None
    if p.is_dir():
        raise WriteError(f"{p}: is a directory; give a file name such as {str(p / 'data.nc')!r}.")
    folder = p.absolute().parent
    if not folder.is_dir():
        missing = _missing_folder(p) or folder
        raise WriteError(f"{p}: no such directory {str(missing)!r}; create it first "
                         f"(os.makedirs({str(folder)!r})) or choose another output path.")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise WriteError(f"{p}: permission denied: the folder {str(folder)!r} is not writable; "
                         "choose another output folder.")
    if p.exists() and not overwrite:
        raise OutputExistsError(f"{p}: the file already exists; pass overwrite=True to replace it "
                                "(CLI: --overwrite) or choose another name.")
    return p


def atomic_write(path, writer, *, overwrite: bool = False) -> Path:
    """Write a file through a temporary file in the same folder, renamed into place when complete.

    ``writer(tmp_path)`` writes the whole file to ``tmp_path``.  If it fails, the
    temporary file is removed and an existing file at ``path`` is left untouched; the
    error is re-raised (a non-fricxr exception as :class:`~fricxr.errors.WriteError`).

    Returns
    -------
    pathlib.Path
        The written path.
    """
    import tempfile

    p = output_path(path, overwrite=overwrite)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.absolute().parent, prefix=f".{p.name}.", suffix=".part")
    except OSError as exc:  # read-only file system, quota, ...
        raise WriteError(f"{p}: cannot create a file in {str(p.absolute().parent)!r} ({exc.strerror or exc}); "
                         "choose another output folder.") from None
    os.close(fd)
    try:
        writer(Path(tmp))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        if p.exists() and not overwrite:  # created meanwhile by someone else
            raise OutputExistsError(f"{p}: the file appeared while writing; pass overwrite=True to replace it.")
        os.replace(tmp, p)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, FricxrError) or not isinstance(exc, Exception):
            raise
        raise WriteError(f"{p}: could not be written ({type(exc).__name__}: {exc}); "
                         + ("the existing file was left unchanged." if p.exists() else "no file was created.")) from exc
    return p


def decode_bytes(raw: bytes, path, encoding: str | None = None) -> tuple[str, str]:
    """Decode the bytes of a text export; return ``(text, encoding_used)``.

    Without ``encoding``: a BOM decides (UTF-8, UTF-16 LE/BE, UTF-32); UTF-16 without
    BOM is recognised from its NUL bytes; then strict UTF-8; then UTF-8 when only a
    few bytes at the end are broken (a :class:`~fricxr.DataQualityWarning` names
    them); then Korean CP949/EUC-KR when the text decodes to Hangul; then CP1252 when
    it uses bytes 0x80-0x9F; else Latin-1 (instrument software often writes
    ISO-8859-1, e.g. the Dektak's µ byte 0xB5 or a degree sign 0xB0).
    """
    if encoding is not None:
        try:
            text = raw.decode(encoding)
        except LookupError:
            raise ReadError(f"{path}: unknown encoding {encoding!r}; use e.g. encoding='utf-8', 'utf-16', "
                            "'cp949', 'cp1252' or 'latin-1'.") from None
        except UnicodeDecodeError as exc:
            raise ReadError(f"{path}: cannot be decoded as {encoding!r} ({exc}); pass another encoding= "
                            "(e.g. 'utf-8', 'utf-16', 'cp949', 'cp1252', 'latin-1') or omit it to detect it.") from None
        return text.lstrip("\ufeff"), encoding
    for bom, enc in ((b"\xef\xbb\xbf", "utf-8-sig"), (b"\xff\xfe\x00\x00", "utf-32"), (b"\x00\x00\xfe\xff", "utf-32"),
                     (b"\xff\xfe", "utf-16"), (b"\xfe\xff", "utf-16")):
        if raw.startswith(bom):
            try:
                return raw.decode(enc).lstrip("\ufeff"), enc.replace("-sig", "")
            except UnicodeDecodeError:
                return _broken_tail(raw, enc, path)
    head = raw[:4096]
    if len(head) >= 4 and head.count(b"\x00") >= len(head) // 4:
        even, odd = head[0::2].count(b"\x00"), head[1::2].count(b"\x00")
        enc = "utf-16-le" if odd > 3 * max(even, 1) else ("utf-16-be" if even > 3 * max(odd, 1) else None)
        if enc is None:
            raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
        try:
            return raw.decode(enc), enc
        except UnicodeDecodeError:
            return _broken_tail(raw, enc, path)
    if b"\x00" in head:
        raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError as exc:
        if len(raw) - exc.start <= 16 and exc.start >= 32:  # valid UTF-8 up to a few broken bytes at the end
            return _broken_tail(raw, "utf-8", path)
    korean = _try_korean(raw)
    if korean is not None:
        return korean, "cp949"
    if re.search(rb"[\x80-\x9f]", raw):
        try:
            return raw.decode("cp1252"), "cp1252"
        except UnicodeDecodeError:
            pass
    return raw.decode("latin-1"), "latin-1"


def _broken_tail(raw, enc, path):
    text = raw.decode(enc, errors="replace")
    n = text.count("\ufffd")
    warnings.warn(f"{path}: {n} byte sequence(s) near the end are not valid {enc}; they were replaced by U+FFFD "
                  "(the file may be cut or padded); the text before them was read as " + enc + ".",
                  DataQualityWarning, stacklevel=4)
    return text.lstrip("\ufeff"), enc


def _try_korean(raw: bytes):
    """CP949 text if the non-ASCII bytes decode mainly to Hangul (None otherwise)."""
    try:
        text = raw.decode("cp949")
    except UnicodeDecodeError:
        return None
    wide = [c for c in text if ord(c) > 127]
    if not wide:
        return None
    hangul = sum(1 for c in wide if "\uac00" <= c <= "\ud7a3" or "\u3131" <= c <= "\u318e")
    if hangul < 0.5 * len(wide):
        return None
    # most characters in the common KS X 1001 set: rules out Latin-1 such as 'µm' (0xB5 0x6D), which
    # CP949 would decode to a rare extension syllable
    ks = 0
    for c in wide:
        code = c.encode("cp949")
        ks += len(code) == 2 and code[0] >= 0xA1 and code[1] >= 0xA1
    return text if ks >= 0.5 * len(wide) else None


def read_text(path: Path, encoding: str | None = None) -> tuple[str, str]:
    """Read and decode a text file (see :func:`decode_bytes`); return ``(text, encoding_used)``.

    Line ends (CRLF, LF, CR, even CR CR LF) are normalised to LF.
    """
    raw = read_bytes(path)
    text, used = decode_bytes(raw, path, encoding)
    text = text.lstrip("\ufeff")
    if "\r" in text:
        text = re.sub(r"\r+\n", "\n", text).replace("\r", "\n")
    if not text.strip():
        raise ReadError(f"{path}: contains only white space; re-export the data.")
    return text, used


def encoding_hint(unit: str, used: str | None) -> str:
    """A hint at ``encoding=`` when a unit string looks garbled by a wrong decoding."""
    if unit is None:
        return ""
    odd = [c for c in str(unit) if ord(c) > 127 and c not in "µμ°º²³⁻¹·Å"]
    if not odd:
        return ""
    return (f" The text was decoded as {used or 'utf-8/latin-1'} and {unit!r} looks garbled: pass the file's "
            "encoding, e.g. encoding='cp949' (Korean), 'utf-16', 'cp1252' or 'utf-8'.")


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
_LOG_PREFIX = re.compile(r"(?i)^\s*(log10|log_10|log|lg|ln)(?:\s*[\(\[]\s*([^\)\]]+?)\s*[\)\]](.*)|[\s_\-]+(.+))$")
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
    """

    def __init__(self, path, names, units, rows, first_line, delimiter, meta, notes, header_line):
        self.path, self.names, self.units, self.rows = path, names, units, rows
        self.first_line, self.delimiter, self.meta, self.notes = first_line, delimiter, meta, notes
        self.header_line = header_line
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
        for i, raw in enumerate(self.rows):
            cells = split(raw, self.delimiter)
            if len(cells) > n and any(c for c in cells[n:]):
                raise ReadError(f"{self.path}: line {self.first_line + i}: {len(cells)} cells for {n} columns "
                                f"{self.names}; check the delimiter or the header.")
            for j, c in enumerate(cells[:n]):
                try:
                    out[i, j] = to_float(c)
                except ValueError:
                    hint = ("it looks like a decimal comma; replace decimal commas by points (fricxr reads '.' "
                            "as the decimal mark)" if re.fullmatch(r"[-+]?\d+,\d+", c) else
                            "fix the cell or remove the row (a units row must come right after the header)")
                    raise ReadError(f"{self.path}: line {self.first_line + i}, column {self.names[j]!r}: {c!r} is not "
                                    f"a number; {hint}.") from None
        return out

    def column(self, j) -> np.ndarray:
        return self.data[:, j]


def _fast_numeric(rows, delim, n):
    """All rows as floats through pandas' C parser (None when a cell is not a number)."""
    if not rows:
        return np.empty((0, n))
    import io as _io

    import pandas as pd

    try:
        df = pd.read_csv(_io.StringIO("\n".join(rows)), sep=r"\s+" if delim is None else delim, header=None,
                         names=list(range(n)), usecols=range(n), dtype=float, engine="c", quotechar='"',
                         na_values=["NaN", "nan", "NA", "N/A", "n/a", "--", ""], keep_default_na=True,
                         skip_blank_lines=False, index_col=False)
    except (ValueError, TypeError, IndexError, pd.errors.ParserError):
        return None
    if len(df) != len(rows):
        return None
    return df.to_numpy(float)


def split(line: str, delim: str | None) -> list[str]:
    """Split a table line, stripping each cell (and surrounding quotes)."""
    cells = line.split(delim) if delim is not None else line.split()
    return [c.strip().strip('"').strip() for c in cells]


def _is_comment(line: str) -> bool:
    return line.lstrip().startswith(_COMMENT)


def _uncomment(line: str) -> str:
    s = line.lstrip()
    for c in _COMMENT:
        if s.startswith(c):
            return s.lstrip(c[0]).lstrip("/").strip()
    return s.strip()


def _numeric_cells(line, delim, mixed=False):
    """Number of cells of a data row (0 if the line is not one).

    A data row is all numbers (first cell not empty); with ``mixed``, rows with at
    least two numbers and text labels (sample names, conditions) count too.
    """
    cells = split(line, delim)
    if delim is not None and len(cells) > 1 and cells[-1] == "":
        cells = cells[:-1]  # trailing delimiter
    if not cells or cells[0] == "":
        return 0
    if mixed:
        numbers = 0
        for c in cells:
            try:
                float(c)
                numbers += 1
            except ValueError:
                pass
        return len(cells) if numbers >= 2 else 0
    return len(cells) if is_numeric_row(cells) else 0


def _find_data(lines, min_cols, mixed=False):
    """(index of the first data line, delimiter, ncols): the first run of numeric rows of equal width."""
    content = [i for i, ln in enumerate(lines) if ln.strip() and not _is_comment(ln)]
    for pos, i in enumerate(content):
        for delim in ("\t", ",", ";", None):
            if delim is not None and delim not in lines[i]:
                continue
            n = _numeric_cells(lines[i], delim, mixed)
            if n < min_cols:
                continue
            ok = True
            for k in content[pos + 1: pos + 3]:
                m = _numeric_cells(lines[k], delim, mixed)
                if m != n and not (k == content[-1] and 0 < m <= n):  # a cut last row may be shorter
                    ok = False
                    break
            if ok:
                return i, delim, n
    return None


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
            return [c.strip('"').strip() for c in cells]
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
            return [c.strip('"').strip() for c in cells]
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
    for ln in lines:
        text = _uncomment(ln) if _is_comment(ln) else ln.strip()
        if not text:
            continue
        m = _META_LINE.match(text)
        if m and m.group(2) != "":
            key = re.sub(r"\W+", "_", m.group(1).strip().lower()).strip("_") or "field"
            base, k = key, 2
            while key in out:
                key, k = f"{base}_{k}", k + 1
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
    lines = text.split("\n")
    if delimiter != "auto":
        found = _find_data_with(lines, delimiter, min_cols, mixed)
    else:
        found = _find_data(lines, min_cols, mixed)
    if found is None:
        _no_table_error(lines, path, delimiter, min_cols)
    start, delim, n = found
    before = [i for i in range(start) if lines[i].strip()]
    names = units = None
    header_line = None
    notes = []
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
        names = cols
    if names is None and default_columns is not None and n <= len(default_columns):
        names = list(default_columns[:n])
        notes.append(f"no header row: columns taken as {names}")
    if names is None:
        first = lines[start].strip()[:60]
        raise ReadError(f"{path}: the table has no header row (first data line {start + 1}: {first!r}); pass "
                        f"columns= with {n} names (and the units), or add a header row.")
    meta = _meta([lines[i] for i in range(pre_end)])
    rows = [ln for ln in lines[start:] if ln.strip() and not _is_comment(ln)]
    rows = _drop_cut_row(rows, text, delim, n, path, notes)
    if not rows:
        raise ReadError(f"{path}: no data rows after the header; the file holds no measurements.")
    return Table(path, names, units, rows, start + 1, delim, meta, notes, header_line)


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


def parse_table(text: str, path, *, delimiter="auto", expect_units: bool | None = None, columns=None,
                table_out: list | None = None):
    """Parse a table (see :func:`read_table`); return ``(names, units_row_or_None, data)``.

    ``table_out``, when a list, receives the :class:`Table` (for its metadata and notes).
    """
    table = read_table(text, path, delimiter=delimiter, columns=columns)
    if table_out is not None:
        table_out.append(table)
    units = None if expect_units is False else table.units
    return table.names, units, table.data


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


__all__ = ["check_path", "read_bytes", "output_path", "atomic_write", "read_text", "decode_bytes", "read_table",
           "Table", "parse_column", "unlog", "number_and_unit", "split_header", "encoding_hint", "parse_table", "normalise_name", "resolve_unit", "mask_nonfinite"]
