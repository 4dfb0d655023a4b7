"""Readers of surface-profile measurements.

Formats
-------
``"captif"``
    CAPTIF stationary laser profilometer ``.dat``: ``key<TAB>value`` header, a
    ``*****DATA*****`` line, columns ``Data Point No:``, ``Distance (mm)``, ``Depth (mm)``
    (larger = higher), literal ``NaN`` dropouts, raised reference plates at both ends.
``"dektak"``
    Bruker/Veeco Dektak CSV (Latin-1): ``Scan Parameters`` and ``Analytical Results``
    blocks, then ``Scan Data`` with ``Lateral um, Raw Micrometer`` columns.
``"text"``
    plain two- or three-column text: x, z [, line]; header and units row optional.

All give a ``profile`` Dataset (``height`` [m] over ``x`` [m], optionally ``line``).
Dropouts stay NaN; nothing is levelled or filtered (THEORY.md §2.1 is a later step).
"""

from __future__ import annotations

import io
import logging
import re
import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, FricxrError, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _files, _table

log = logging.getLogger("fricxr.io")

FORMATS = ("captif", "dektak", "text")

#: captif-slp's plate rule: heights above 30 mm are plate, cut 2 mm inside the last/first edge
PLATE_THRESHOLD_MM = 30.0
PLATE_BUFFER_MM = 2.0


def read_profile(path, format: str | None = None, *, x_unit: str | None = None, height_unit: str | None = None,
                 encoding: str | None = None, columns=None, trim_plates: bool = True,
                 plate_threshold: float = PLATE_THRESHOLD_MM, plate_buffer: float = PLATE_BUFFER_MM,
                 resample: bool = False, uniform_rtol: float = 0.05) -> xr.Dataset:
    """Read a line profile into a ``profile`` Dataset.

    Parameters
    ----------
    path : str or path-like
    format : {'captif', 'dektak', 'text'}, optional
        Detected from the content when omitted.
    x_unit, height_unit : str, optional
        Units of the columns (e.g. ``'mm'``, ``'um'``); override the file's.  Needed
        for plain text that states no units (in a units row, in the header such as
        ``height (µm)``, or in a preamble line such as ``unit: um``).
    encoding : str, optional
        Text encoding; detected when omitted (UTF-8 with or without BOM, UTF-16,
        CP949/EUC-KR, CP1252, Latin-1).
    columns : sequence of str, optional
        Plain text: names of the columns of a headerless file (or replacing its
        header), in file order, from ``'x'``, ``'height'`` (or ``'z'``) and
        ``'line'``; other names are ignored columns.  Default for headerless files:
        x, z[, line].
    trim_plates : bool
        CAPTIF only: detect the raised reference plates (forward-filled height above
        ``plate_threshold`` [mm]) and keep the range between them, ``plate_buffer`` [mm]
        inside each plate edge (the captif-slp rule).  The kept range is written to
        ``attrs['trim_start']``, ``attrs['trim_end']`` [m] and logged.
    resample : bool
        Interpolate a non-uniform x grid linearly onto a uniform one (same first and
        last position and number of points).  Default False: the positions are kept
        and the non-uniformity is reported (``attrs['uniform_grid'] = 0`` and a
        :class:`~fricxr.DataQualityWarning`).
    uniform_rtol : float
        The grid counts as uniform when no position deviates from the uniform grid
        x0 + i·dx by more than ``uniform_rtol * dx`` (positions rounded in the export,
        like CAPTIF's 37/38 µm steps, stay uniform; Dektak's 0.1 µm rounding of a
        0.156 µm step does not).

    Returns
    -------
    xarray.Dataset
        ``height`` [m] over ``x`` [m] (and ``line`` for several scans in one text file);
        attrs ``dropout_fraction``, ``dx`` [m] (mean spacing), ``uniform_grid`` (0/1),
        the metadata of a plain-text preamble as ``meta_<key>`` (e.g. ``meta_n``,
        ``meta_dx``) and provenance.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> import fricxr.io as fio
    >>> _ = (tmp / "road.txt").write_text("name: road A\\nunit: mm\\n# x  height\\n"
    ...                                     + "".join(f"{i * 0.1:.1f} {i % 3 * 0.01:.2f}\\n" for i in range(40)))
    >>> ds = fio.read_profile(tmp / "road.txt")
    >>> ds.attrs["meta_name"], float(ds.x[1]), ds.height.attrs["units"]
    ('road A', 0.0001, 'm')
    """
    p = _files.check_path(path)
    text, used = _encoding.read_text(p, encoding)
    fmt = format or _detect(text)
    if fmt not in FORMATS:
        raise ReadError(f"{p}: unknown profile format {fmt!r}; use one of {FORMATS}.")
    params = {"format": fmt, "x_unit": x_unit, "height_unit": height_unit, "resample": resample,
              "encoding": encoding, "columns": None if columns is None else list(columns)}
    if fmt == "captif":
        x, h, attrs, xu, hu = _captif(p, text)
        params.update(trim_plates=trim_plates, plate_threshold=plate_threshold, plate_buffer=plate_buffer)
        xu, hu = x_unit or xu, height_unit or hu
        if trim_plates:
            x, h, attrs = _trim_plates(p, x, h, attrs, xu, hu, plate_threshold, plate_buffer)
        lines = None
    elif fmt == "dektak":
        x, h, attrs, xu, hu = _dektak(p, text)
        xu, hu = x_unit or xu, height_unit or hu
        lines = None
    else:
        x, h, lines, attrs, xu, hu = _plain(p, text, x_unit, height_unit, columns, used)
    attrs.update(source_format=fmt, encoding=used)
    x = _to_m(x, xu, p, "x", "x_unit", used)
    h = _to_m(h, hu, p, "height", "height_unit", used)
    ds = _build(p, x, h, lines, attrs, resample, uniform_rtol)
    return schema.add_provenance(ds, "read_profile", source=p, parameters=params)


def _to_m(values, unit, p, what, arg, used):
    try:
        return _units.to_canonical(values, unit, "m", what=f"{p}: {what}")
    except UnitError as exc:
        raise UnitError(f"{exc} Pass {arg}= to state the unit.{_encoding.encoding_hint(unit, used)}") from None


def _detect(text):
    head = text[:3000]
    if "*****DATA*****" in head:
        return "captif"
    if "Scan Data" in text[:20000] and ("Scan Parameters" in head or "Lateral" in text[:20000]):
        return "dektak"
    return "text"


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


def find_plates(x, h, threshold=PLATE_THRESHOLD_MM, buffer=PLATE_BUFFER_MM):
    """Reference-plate edges of a CAPTIF profile (the captif-slp rule).

    Heights are forward-filled over dropouts and compared with ``threshold``.  In the
    first half the last plate/no-plate transition plus ``buffer`` is the start, in the
    second half the first transition minus ``buffer`` is the end (same units as x, h).

    Returns
    -------
    (start, end) : floats or None where no plate edge was found.
    """
    h = np.asarray(h, float)
    valid = ~np.isnan(h)
    idx = np.where(valid, np.arange(h.size), 0)
    np.maximum.accumulate(idx, out=idx)
    filled = h[idx]
    plate = filled > threshold  # NaN before the first valid sample counts as no plate
    if not plate.any():
        return None, None
    change = np.r_[False, plate[1:] != plate[:-1]]
    mid = int(np.ceil(h.size / 2))
    first, second = np.flatnonzero(change[:mid]), np.flatnonzero(change[mid:]) + mid
    start = float(x[first[-1]] + buffer) if first.size else None
    end = float(x[second[0]] - buffer) if second.size else None
    return start, end


def _trim_plates(p, x, h, attrs, xu, hu, threshold, buffer):
    thr = float(_units.convert(threshold, "mm", hu))
    buf = float(_units.convert(buffer, "mm", xu))
    start, end = find_plates(x, h, thr, buf)
    keep = np.ones(x.size, bool)
    if end is not None:
        keep &= x < end
    if start is not None:
        keep &= x >= start
    n0 = x.size
    x, h = x[keep], h[keep]
    to_m = float(_units.convert(1.0, xu, "m"))
    attrs["trim_rule"] = f"captif-slp reference plates: height > {threshold:g} mm, buffer {buffer:g} mm"
    attrs["trim_start"] = np.nan if start is None else start * to_m
    attrs["trim_end"] = np.nan if end is None else end * to_m
    attrs["trim_points_removed"] = int(n0 - x.size)
    msg = (f"{p.name}: kept x = {x[0] if x.size else np.nan:g} .. {x[-1] if x.size else np.nan:g} {xu} "
           f"between the reference plates (start {start}, end {end} {xu}); {n0 - x.size} of {n0} points removed.")
    attrs["trim_message"] = msg
    log.info(msg)
    if start is None or end is None:
        warnings.warn(f"{p}: reference plate not found at the {'start' if start is None else 'end'} "
                      f"(no height above {threshold:g} mm); that end was not trimmed.", DataQualityWarning, stacklevel=4)
    return x, h, attrs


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


def _plain(p, text, x_unit, height_unit, columns, used):
    try:
        table = _table.read_table(text, p, columns=columns, default_columns=("x", "z", "line"))
    except ReadError:
        single = _table.read_table(text, p, columns=columns, default_columns=("height",), min_cols=1)
        if single.ncols != 1:
            raise
        return _heights_only(p, single, x_unit, height_unit, used)
    _check_count(p, table)
    names, unit_row = table.names, table.units
    parsed = [_columns.parse_column(n) for n in names]
    keys = [k for k, _, _ in parsed]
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
    attrs = {f"meta_{k}": str(v) for k, v in meta.items()}
    if table.notes:
        attrs["reader_notes"] = "; ".join(table.notes)
    return x, h, lines, attrs, xu, hu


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


def _heights_only(p, table, x_unit, height_unit, used):
    """A single column of heights with the spacing stated in the preamble (``dx: 0.01 mm``)."""
    meta = table.meta
    key = next((k for k in _DX_KEYS if k in meta and _columns.number_and_unit(meta[k])[0] is not None), None)
    if key is None:
        raise ReadError(f"{p}: the table has one column (heights) and the preamble states no spacing; add a line "
                        "such as 'dx: 0.01 mm' before the data, or an x column.")
    dx, unit = _columns.number_and_unit(meta[key])
    if not dx > 0:
        raise ReadError(f"{p}: the spacing {key} = {meta[key]!r} must be positive.")
    xu = x_unit or unit or next((str(meta[k]) for k in _X_UNIT_KEYS + _BOTH_UNIT_KEYS if k in meta), None)
    hu = height_unit or (table.units[0] if table.units and table.units[0] else None)
    hu = hu or _columns.parse_column(table.names[0])[1] or next(
        (str(meta[k]).strip("[]() ") for k in _H_UNIT_KEYS + _BOTH_UNIT_KEYS if k in meta), None)
    for unit_, what, arg in ((xu, "x", "x_unit"), (hu, "height", "height_unit")):
        if unit_ is None:
            raise UnitError(f"{p}: the {what} unit is not stated; pass {arg}='um' (or 'mm', 'm', 'nm').")
    _check_count(p, table)
    h = table.data[:, 0]
    x = np.arange(h.size) * dx
    attrs = {f"meta_{k}": str(v) for k, v in meta.items()}
    attrs["reader_notes"] = "; ".join(table.notes + [f"x built from {key} = {meta[key]}"])
    return x, h, None, attrs, xu, hu


def _pick(keys, names, default):
    for j, k in enumerate(keys):
        if k in names:
            return j
    return default if default is not None and default < len(keys) else None


# --------------------------------------------------------------------------
# assembly
# --------------------------------------------------------------------------

def _build(p, x, h, lines, attrs, resample, rtol):
    h = _columns.mask_nonfinite(h, "height", p, where=lambda idx: [f"x = {x[i[0]]:.6g} m" for i in idx])
    if lines is None:
        vals, counts = np.unique(x, return_counts=True)
        if (counts > 1).any():
            d = vals[counts > 1]
            raise SchemaError(f"{p}: {int((counts > 1).sum())} x position(s) appear more than once (first: "
                              f"{', '.join(f'{v:.6g}' for v in d[:5])} m); remove the duplicated rows.")
        height, dims, coords = h, ("x",), {}
    else:
        labels = np.unique(lines)
        xs = np.unique(x)
        height = np.full((labels.size, xs.size), np.nan)
        li, xi = np.searchsorted(labels, lines), np.searchsorted(xs, x)
        if np.unique(li * xs.size + xi).size != x.size:
            raise SchemaError(f"{p}: a line has the same x position twice; remove the duplicated rows.")
        height[li, xi] = h
        x = xs
        dims, coords = ("line", "x"), {"line": ("line", labels.astype(int) if np.all(labels == np.round(labels)) else labels)}
    n = x.size
    if n < schema.KINDS["profile"]["min_points"]:
        raise SchemaError(f"{p}: only {n} profile points; at least {schema.KINDS['profile']['min_points']} are needed "
                          "for any roughness analysis (check the file and the plate trimming).")
    if not np.any(np.isfinite(height)):
        raise SchemaError(f"{p}: every height value is NaN (all dropouts); nothing to analyse. "
                          "Check the file or the trimming range.")
    dx = np.diff(x)
    if lines is None and n > 1 and np.all(dx < 0):  # a scan recorded backwards: reverse it
        x, height, dx = x[::-1], height[::-1], -dx[::-1]
        attrs = {**attrs, "reversed": 1}
        log.info("%s: x decreases along the file; the profile was reversed.", p.name)
    if np.any(dx <= 0):
        i = int(np.flatnonzero(dx <= 0)[0])
        raise SchemaError(f"{p}: x is not increasing: row {i + 2} has x = {x[i + 1]:.6g} m after {x[i]:.6g} m. "
                          "Positions must increase along the scan; sort the rows or check the x column.")
    mean_dx = (x[-1] - x[0]) / (n - 1)
    deviation = float(np.max(np.abs(x - (x[0] + mean_dx * np.arange(n)))))
    uniform = bool(deviation <= rtol * mean_dx)
    attrs = dict(attrs)
    attrs.update(dx=float(mean_dx), dx_min=float(dx.min()), dx_max=float(dx.max()), uniform_grid=int(uniform),
                 max_grid_deviation=deviation)
    nan_frac = float(np.mean(np.isnan(height)))
    attrs["dropout_fraction"] = nan_frac
    if not uniform:
        if resample:
            xu = x[0] + mean_dx * np.arange(n)
            height = _interp_keep_nan(xu, x, height)
            attrs.update(resampled=1, resampled_from=f"non-uniform grid, dx {dx.min():.4g}..{dx.max():.4g} m",
                         uniform_grid=1, dx_min=float(mean_dx), dx_max=float(mean_dx), max_grid_deviation=0.0)
            x = xu
        else:
            warnings.warn(
                f"{p}: the x spacing is not uniform (dx from {dx.min():.4g} to {dx.max():.4g} m, mean {mean_dx:.4g} m; "
                f"positions deviate up to {deviation:.3g} m from a uniform grid); positions kept as read. Pass resample=True to interpolate onto a uniform grid.",
                DataQualityWarning, stacklevel=3)
    if nan_frac > 0:
        log.info("%s: %.2f %% of the heights are dropouts (NaN, kept).", p.name, 100 * nan_frac)
    ds = xr.Dataset({"height": (dims, height)}, coords={"x": ("x", x), **coords}, attrs=attrs)
    ds = schema.annotate(ds)
    try:
        return schema.validate(ds, "profile")
    except FricxrError as exc:  # prefix the file name
        raise type(exc)(f"{p}: {exc}") from None


def _interp_keep_nan(xu, x, height):
    """Linear interpolation; a target point next to a NaN sample stays NaN."""
    def one(row):
        ok = np.isfinite(row)
        out = np.interp(xu, x[ok], row[ok]) if ok.any() else np.full(xu.size, np.nan)
        nan_near = np.interp(xu, x, (~ok).astype(float)) > 0
        out[nan_near] = np.nan
        return out
    return one(height) if height.ndim == 1 else np.stack([one(r) for r in height])


def read_topography(path, **kwargs) -> xr.Dataset:
    """Read any topography format known to SurfaceTopography (optional dependency).

    Parameters
    ----------
    path : str or path-like
    **kwargs
        Passed to ``reader.topography(...)`` (for example ``unit='um'``,
        ``physical_sizes=...``, ``channel_index=...``).

    Returns
    -------
    xarray.Dataset
        ``profile`` kind: ``height`` [m] over ``x`` [m] for line scans (uniform or not),
        over (``y``, ``x``) for areal scans.

    Raises
    ------
    FricxrError
        If SurfaceTopography is not installed (``pip install 'fricxr[topography]'``).
    ReadError
        If it cannot read the file.
    """
    p = _files.check_path(path)
    try:
        import SurfaceTopography as st
    except ImportError:
        raise ReadError(
            f"{p}: read_topography needs the optional package SurfaceTopography, which is not installed; "
            "install it with pip install 'fricxr[topography]' (or pip install SurfaceTopography), "
            "or use fricxr.io.read_profile for CAPTIF, Dektak and plain-text files.") from None
    try:
        reader = st.open_topography(str(p))
        topo = reader.topography(**kwargs)
    except Exception as exc:  # the library raises many reader-specific classes
        raise ReadError(f"{p}: SurfaceTopography cannot read it ({type(exc).__name__}: {exc}).") from None
    unit = topo.unit
    if unit is None:
        raise UnitError(f"{p}: the file states no length unit; pass unit='um' (or 'nm', 'mm', 'm').")
    to_m = float(_units.convert(1.0, str(unit), "m", what=f"{p}: unit"))
    attrs = {"source_format": f"SurfaceTopography:{type(reader).__name__}", "topography_unit": str(unit)}
    if topo.dim == 1:
        x, h = topo.positions_and_heights()
        ds = xr.Dataset({"height": ("x", np.asarray(h, float) * to_m)}, coords={"x": ("x", np.asarray(x, float) * to_m)},
                        attrs=attrs)
    else:
        x, y = topo.positions()
        h = np.asarray(topo.heights(), float)  # shape (nx, ny)
        ds = xr.Dataset({"height": (("y", "x"), h.T * to_m)},
                        coords={"x": ("x", np.asarray(x, float)[:, 0] * to_m), "y": ("y", np.asarray(y, float)[0, :] * to_m)},
                        attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    return schema.add_provenance(ds, "read_topography", source=p, parameters=kwargs)


__all__ = ["read_profile", "read_topography", "find_plates", "FORMATS"]
