"""Parsers of profile exports: CAPTIF laser profiles, Dektak stylus scans and plain text tables (x and
height columns, or heights only with a spacing).
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np

from .. import units as _units
from ..errors import DataQualityWarning, ReadError, UnitError
from . import _areal_text, _columns, _encoding, _table


# --------------------------------------------------------------------------
# formats
# --------------------------------------------------------------------------

def _numeric_block(p, lines, first_line, ncols, names, text=None):
    """Parse numeric rows (delimiter tab/comma/space) into an (n, ncols) float array.

    ``NaN`` and empty cells become NaN; any other non-number raises a ReadError naming
    the line and column.
    """
    import pandas as pd

    delim = "\t" if "\t" in lines[0] else ("," if "," in lines[0] else None)
    if text is not None:
        lines = _table._drop_cut_row(lines, text, delim, ncols, p, [])
    body = "\n".join(lines)
    try:
        df = pd.read_csv(io.StringIO(body), sep=delim if delim else r"\s+", header=None, usecols=range(ncols),
                         names=list(range(ncols)), na_values=["NaN", "nan"], keep_default_na=True,
                         engine="c" if delim else "python")
    except (ValueError, IndexError, pd.errors.ParserError) as exc:
        raise ReadError(f"{p}: cannot parse the data rows from line {first_line} on ({exc}); "
                        f"expected {ncols} numeric columns {names}.") from None
    data = np.empty((len(df), ncols))
    for j in range(ncols):
        col = df[j]
        numeric = pd.to_numeric(col, errors="coerce")
        bad = numeric.isna().to_numpy() & col.notna().to_numpy()
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ReadError(f"{p}: line {first_line + i}, column {names[j]!r}: {col.iloc[i]!r} is not a number.")
        data[:, j] = numeric.to_numpy(float)
    return data


def _captif(p, text):
    lines = text.split("\n")
    try:
        k = next(i for i, ln in enumerate(lines) if ln.strip().startswith("*****DATA"))
    except StopIteration:
        raise ReadError(f"{p}: no '*****DATA*****' line; not a CAPTIF SLP profile.") from None
    attrs = {}
    for ln in lines[:k]:
        parts = [c.strip() for c in ln.split("\t")]
        if len(parts) >= 2 and parts[0]:
            key = "captif_" + re.sub(r"[^0-9a-zA-Z]+", "_", parts[0]).strip("_").lower()
            attrs[key] = parts[1]
    if k + 1 >= len(lines):
        raise ReadError(f"{p}: the file ends after the data marker; no column header or data (truncated?).")
    header = [c.strip() for c in lines[k + 1].split("\t")]
    try:
        jx = next(j for j, c in enumerate(header) if c.lower().startswith("distance"))
        jz = next(j for j, c in enumerate(header) if c.lower().startswith(("depth", "height")))
    except StopIteration:
        raise ReadError(f"{p}: header {header} lacks 'Distance (mm)' and 'Depth (mm)' columns.") from None
    xu = _columns.unit_from_name(header[jx]) or "mm"
    hu = _columns.unit_from_name(header[jz]) or "mm"
    rows = [ln for ln in lines[k + 2:] if ln.strip()]
    if not rows:
        raise ReadError(f"{p}: no data rows after the CAPTIF header (truncated file?).")
    data = _numeric_block(p, rows, k + 3, len(header), header, text)
    x, h = data[:, jx], data[:, jz]
    if np.isnan(x).any():
        i = int(np.flatnonzero(np.isnan(x))[0])
        raise ReadError(f"{p}: line {k + 3 + i}: the distance is missing; every row needs a position.")
    order = np.argsort(x, kind="stable")
    return x[order], h[order], attrs, xu, hu


def _dektak(p, text):
    lines = text.split("\n")
    attrs, section = {}, None
    k = None
    for i, ln in enumerate(lines):
        s = ln.strip()
        if s in ("Scan Parameters", "Analytical Results"):
            section = s
            continue
        if s == "Scan Data":
            k = i
            break
        if not s or section is None:
            continue
        cells = [c.strip() for c in s.split(",")]
        if section == "Scan Parameters" and len(cells) >= 2:
            attrs["dektak_" + re.sub(r"[^0-9a-zA-Z]+", "_", cells[0]).strip("_").lower()] = ", ".join(cells[1:])
        elif section == "Analytical Results" and len(cells) >= 6 and cells[0] != "Function":
            attrs["instrument_" + cells[0]] = cells[-1]
    if k is None or k + 1 >= len(lines):
        raise ReadError(f"{p}: no 'Scan Data' block with a header; not a Dektak CSV export (or truncated).")
    header = [c.strip() for c in lines[k + 1].split(",")]
    names = [c for c in header if c]
    if len(names) < 2:
        raise ReadError(f"{p}: the Scan Data header {header} needs two columns (lateral, height).")
    xu, hu = _dektak_unit(p, names[0]), _dektak_unit(p, names[1])
    rows = [ln for ln in lines[k + 2:] if ln.strip()]
    if not rows:
        raise ReadError(f"{p}: the Scan Data block has no rows (truncated file?).")
    data = _numeric_block(p, rows, k + 3, 2, names[:2], text)
    return data[:, 0], data[:, 1], attrs, xu, hu


_UNIT_WORDS = {"um": "um", "µm": "um", "micrometer": "um", "micron": "um", "nm": "nm", "nanometer": "nm",
               "mm": "mm", "millimeter": "mm", "m": "m", "a": "angstrom", "å": "angstrom", "angstrom": "angstrom"}


def _dektak_unit(p, name):
    for word in reversed(re.split(r"[\s\(\)\[\]]+", name.strip())):
        if word.lower() in _UNIT_WORDS:
            return _UNIT_WORDS[word.lower()]
    raise UnitError(f"{p}: cannot find a length unit in the column name {name!r}; pass x_unit= and height_unit=."
                    + _encoding.encoding_hint(name, None))


_X_NAMES = ("x", "distance", "position", "lateral", "pos", "length", "s", "x_position", "scan_length")
_H_NAMES = ("z", "h", "height", "depth", "heights", "raw", "profile", "y", "z_height", "높이")
_LINE_NAMES = ("line", "scan", "profile_no", "line_no", "track", "run")
#: preamble keys stating units (normalised by _table._meta)
_X_UNIT_KEYS = ("x_unit", "unit_x", "xunit", "x_units", "lateral_unit", "distance_unit", "x")
_H_UNIT_KEYS = ("height_unit", "z_unit", "h_unit", "unit_z", "unit_h", "zunit", "height_units", "z_units", "z", "height")
_BOTH_UNIT_KEYS = ("unit", "units", "length_unit", "unit_of_length")


_DX_KEYS = ("dx", "spacing", "x_spacing", "sampling_interval", "step", "x_step", "increment", "delta_x",
            "sample_spacing", "resolution", "dx_mm", "dx_um")
_N_KEYS = ("n", "points", "number_of_points", "n_points", "npoints", "samples", "number_of_samples")


def _plain(p, text, x_unit, height_unit, columns, used, y_unit=None, dx=None):
    try:
        table = _table.read_table(text, p, columns=columns, default_columns=("x", "z", "line"))
    except ReadError:
        single = _table.read_table(text, p, columns=columns, default_columns=("height",), min_cols=1)
        if single.ncols != 1:
            raise
        return _heights_only(p, single, x_unit, height_unit, used, dx)
    if dx is not None:
        raise ReadError(f"{p}: dx={dx!r} describes a file of heights only; this table has {table.ncols} columns "
                        f"({table.names}). Leave dx out, or pass columns= naming one column 'height'.")
    _check_count(p, table)
    names, unit_row = table.names, table.units
    parsed = [_columns.parse_column(n) for n in names]
    keys = [k for k, _, _ in parsed]
    areal = _areal_text.areal_columns(keys)
    if areal is not None:           # x, y, z columns: a map (issue 18)
        return _areal(table, areal, parsed, (x_unit, y_unit, height_unit))
    if columns is None and table.ncols == 3 and areal is None and _areal_text.looks_areal(table.data):
        # the first two columns form a regular grid and the third is no line number: an x, y, z map
        table.notes.append("the first two columns form a regular grid: read as an x, y, z map (pass "
                           "columns=['x', 'height', 'line'] for profiles with a line column)")
        parsed = [(k, u, lg) for (_, u, lg), k in zip(parsed, ("x", "y", "z"))]
        return _areal(table, (0, 1, 2), parsed, (x_unit, y_unit, height_unit))
    jx = _pick(keys, _X_NAMES, 0)
    jh = _pick(keys, _H_NAMES + ("height",), 1 if jx != 1 else 0)
    jl = _pick(keys, _LINE_NAMES, 2 if table.ncols == 3 and {0, 1} == {jx, jh} else None)
    if table.ncols not in (2, 3) and columns is None and (jx is None or jh is None):
        raise ReadError(f"{p}: plain profile text needs 2 columns (x, z) or 3 (x, z, line); found {table.ncols} "
                        f"({names}). Pass columns= naming them, e.g. columns=['x', 'height', 'ignored'].")
    if jx is None or jh is None or jx == jh:
        raise ReadError(f"{p}: cannot tell the x and height columns among {names}; pass columns= "
                        "(e.g. columns=['x', 'height']).")
    meta = table.meta
    units = []
    for j, (given, what, arg, keys_) in enumerate(((x_unit, "x", "x_unit", _X_UNIT_KEYS),
                                                   (height_unit, "height", "height_unit", _H_UNIT_KEYS))):
        col = (jx, jh)[j]
        from_meta = next((meta[k] for k in keys_ + _BOTH_UNIT_KEYS if k in meta and _units.is_known(
            str(meta[k]).strip("[]() "))), None)
        unit = (given or (unit_row[col] if unit_row and unit_row[col] else None) or parsed[col][1]
                or (str(from_meta).strip("[]() ") if from_meta else None))
        if unit is None:
            raise UnitError(f"{p}: the {what} column has no unit (no units row, no unit in the header, none in a "
                            f"preamble line such as 'unit: um'); pass {arg}='um' (or 'mm', 'm', 'nm').")
        try:
            _units.check_convertible(unit, "m", what=f"{p}: {what} column")
        except UnitError as exc:
            raise UnitError(f"{exc} Pass {arg}= to state the unit.{_encoding.encoding_hint(unit, used)}") from None
        units.append(unit)
    xu, hu = units
    data = table.data
    x, h = _columns.unlog(data[:, jx], parsed[jx][2]), _columns.unlog(data[:, jh], parsed[jh][2])
    lines = data[:, jl] if jl is not None else None
    return x, h, lines, table.attrs(), xu, hu


def _areal(table, cols, parsed, given):
    """The columns of an areal x, y, z table with a unit per axis (y defaults to the unit of x)."""
    meta, unit_row = table.meta, table.units
    both = next((str(meta[k]).strip("[]() ") for k in _BOTH_UNIT_KEYS if k in meta), None)
    units = []
    for j, unit in zip(cols, given):
        units.append(unit or (unit_row[j] if unit_row and unit_row[j] else None) or parsed[j][1] or both)
    if units[1] is None:
        units[1] = units[0]
    data = table.data
    return _areal_text.ArealColumns(data[:, cols[0]], data[:, cols[1]], data[:, cols[2]], tuple(units), table.attrs())


def _check_count(p, table):
    """Warn when a preamble announces another number of points than the file holds."""
    for key in _N_KEYS:
        if key in table.meta:
            value, _ = _columns.number_and_unit(table.meta[key])
            if value is not None and value == int(value) and int(value) != len(table.rows):
                warnings.warn(f"{p}: the preamble announces {key} = {int(value)} points but the file holds "
                              f"{len(table.rows)} rows; the file may be cut or the preamble wrong.",
                              DataQualityWarning, stacklevel=5)
            return


def _heights_only(p, table, x_unit, height_unit, used, given_dx=None):
    """A single column of heights with the spacing stated in the preamble (``dx: 0.01 mm``) or by ``dx=``."""
    meta = table.meta
    key = next((k for k in _DX_KEYS if k in meta and _columns.number_and_unit(meta[k])[0] is not None), None)
    if given_dx is not None:
        dx, unit = _columns.number_and_unit(given_dx) if isinstance(given_dx, str) else (float(given_dx), None)
        key = "dx"
        meta = {**meta, "dx": str(given_dx)}
    elif key is None:
        raise ReadError(f"{p}: the table has one column (heights) and the preamble states no spacing; pass dx= "
                        "(the step, e.g. dx='0.5 um'), or add a line such as 'dx: 0.01 mm' before the data.")
    else:
        dx, unit = _columns.number_and_unit(meta[key])
    if not dx > 0:
        raise ReadError(f"{p}: the spacing {key} = {meta[key]!r} must be positive.")
    xu = x_unit or unit or ("m" if given_dx is not None else None) or next(
        (str(meta[k]) for k in _X_UNIT_KEYS + _BOTH_UNIT_KEYS if k in meta), None)
    hu = height_unit or (table.units[0] if table.units and table.units[0] else None)
    hu = hu or _columns.parse_column(table.names[0])[1] or next(
        (str(meta[k]).strip("[]() ") for k in _H_UNIT_KEYS + _BOTH_UNIT_KEYS if k in meta), None)
    for unit_, what, arg in ((xu, "x", "x_unit"), (hu, "height", "height_unit")):
        if unit_ is None:
            raise UnitError(f"{p}: the {what} unit is not stated; pass {arg}='um' (or 'mm', 'm', 'nm').")
    _check_count(p, table)
    h = table.data[:, 0]
    x = np.arange(h.size) * dx
    return x, h, None, table.attrs([f"x built from {key} = {meta[key]}"]), xu, hu


def _pick(keys, names, default):
    for j, k in enumerate(keys):
        if k in names:
            return j
    return default if default is not None and default < len(keys) else None
