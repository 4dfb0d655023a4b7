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
    fd, tmp = tempfile.mkstemp(dir=p.absolute().parent, prefix=f".{p.name}.", suffix=".part")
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


def read_text(path: Path, encoding: str | None = None) -> tuple[str, str]:
    """Decode a text file; return ``(text, encoding_used)``.

    Tries UTF-8 (a BOM is removed), then Latin-1 (instrument software often writes
    ISO-8859-1, e.g. the Dektak's µ byte 0xB5 or a degree sign 0xB0).  Line ends
    (CRLF, LF, CR, even CR CR LF) are normalised to LF.
    """
    raw = read_bytes(path)
    if b"\x00" in raw[:4096] and not raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ReadError(f"{path}: looks like a binary file, not a text export; check the file type.")
    if encoding is not None:
        try:
            text = raw.decode(encoding)
        except (UnicodeDecodeError, LookupError) as exc:
            raise ReadError(f"{path}: cannot be decoded as {encoding!r} ({exc}); try encoding='latin-1'.") from None
        used = encoding
    else:
        try:
            text, used = raw.decode("utf-8-sig"), "utf-8"
        except UnicodeDecodeError:
            text, used = raw.decode("latin-1"), "latin-1"
    text = text.lstrip("\ufeff")
    text = re.sub(r"\r+\n", "\n", text).replace("\r", "\n")
    if not text.strip():
        raise ReadError(f"{path}: contains only white space; re-export the data.")
    return text, used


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


def split(line: str, delim: str | None) -> list[str]:
    """Split a table line, stripping each cell."""
    cells = line.split(delim) if delim is not None else line.split()
    return [c.strip().strip('"').strip() for c in cells]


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


def parse_table(text: str, path, *, delimiter="auto", expect_units: bool | None = None):
    """Parse a simple delimited table with a header row and an optional units row.

    Returns
    -------
    names : list of str
    units : list of str or None
        None when the file has no units row.
    data : ndarray, shape (nrows, ncols) of float
    """
    lines = [ln for ln in text.split("\n") if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 2:
        raise ReadError(f"{path}: needs a header row and at least one data row; found {len(lines)} non-empty line(s).")
    delim = sniff_delimiter(lines, path) if delimiter == "auto" else delimiter
    names = split(lines[0], delim)
    if is_numeric_row(names):
        raise ReadError(f"{path}: the first row {lines[0][:60]!r} holds numbers; add a header row with the column names.")
    if len(names) < 2:
        raise ReadError(
            f"{path}: the header {lines[0][:60]!r} has a single column with the delimiter {delim!r}; "
            "the file probably uses another delimiter (pass delimiter=',' or ';' or '\\t')."
        )
    rows = [split(ln, delim) for ln in lines[1:]]
    unit_row = None
    if rows and not is_numeric_row(rows[0]):
        unit_row, rows = rows[0], rows[1:]
    if expect_units is False:
        unit_row = None
    if not rows:
        raise ReadError(f"{path}: no data rows after the header; the file holds no measurements.")
    ncol = len(names)
    while ncol > 1 and names[ncol - 1] == "":
        ncol -= 1
    names = names[:ncol]
    data = np.full((len(rows), ncol), np.nan)
    for i, cells in enumerate(rows):
        cells = cells[:ncol] + [""] * (ncol - len(cells))
        if len(cells) > ncol and any(c for c in cells[ncol:]):
            raise ReadError(f"{path}: data row {i + 1} has more columns than the header; check the delimiter.")
        for j, c in enumerate(cells[:ncol]):
            try:
                data[i, j] = to_float(c)
            except ValueError:
                hint = ("it looks like a decimal comma; replace decimal commas by points (fricxr reads '.' "
                        "as the decimal mark)" if re.fullmatch(r"[-+]?\d+,\d+", c) else
                        "fix the cell or remove the row (a units row must come right after the header)")
                raise ReadError(f"{path}: data row {i + 1}, column {names[j]!r}: {c!r} is not a number; {hint}.") from None
    if unit_row is not None:
        unit_row = (unit_row[:ncol] + [""] * ncol)[:ncol]
    return names, unit_row, data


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


__all__ = ["check_path", "read_bytes", "output_path", "atomic_write", "read_text", "parse_table", "normalise_name", "resolve_unit", "mask_nonfinite"]
