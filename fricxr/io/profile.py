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

This module holds :func:`read_profile`, :func:`find_plates` and the Dataset assembly; the format
parsers are in :mod:`._profile_formats`, :func:`read_topography` (SurfaceTopography) in
:mod:`._topography`.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, FricxrError, ReadError, SchemaError, UnitError
from ..rules import numbers
from . import _areal_text, _columns, _encoding, _files, _nodata, _profile_layouts, detect
from ._profile_formats import _captif, _dektak, _plain
from ._topography import read_topography  # noqa: F401  (public here)
from .options import ReadOptions


log = logging.getLogger("fricxr.io")

FORMATS = detect.KIND_FORMATS["profile"]

#: captif-slp's plate rule: heights above 30 mm are plate, cut 2 mm inside the last/first edge
PLATE_THRESHOLD_MM = 30.0
PLATE_BUFFER_MM = 2.0


def read_profile(path, options=None, /, **layout) -> xr.Dataset:
    """Read a line profile (or an x, y, z map) into a ``profile`` Dataset.

    Parameters
    ----------
    path : str or path-like
    options : fricxr.io.ReadOptions, optional
        How to read what the file does not state; its fields may also be given as keywords
        (``read_profile(path, x_unit='mm', dx='0.5 um')``).  The fields this reader takes:
    format : {'captif', 'dektak', 'text', 'length-n', 'xml', 'topography'}, optional
        Detected from the content when omitted (:func:`fricxr.io.detect.sniff`): CAPTIF
        ``*****DATA*****`` files, Dektak CSV, "length, N, values" stylus exports, XML profiles,
        text tables (also a workbook's sheet); a binary map goes to :func:`read_topography`.
    x_unit, y_unit, height_unit : str, optional
        Units of the columns (e.g. ``'mm'``, ``'um'``); override the file's.  Needed for plain
        text that states no units (in a units row or line such as ``µm µm``, in the header such
        as ``height (µm)``, or in a preamble line such as ``unit: um``).  ``y_unit``: the y column
        of an x, y, z map (default: the unit of x).
    dx : float or str, optional
        The step of a file of heights only (a number in ``x_unit``, or ``'0.5 um'``); overrides
        the file's (a preamble ``dx: 0.01 mm``, the length/N of a "length, N, values" export,
        ``<SPACING>`` of an XML profile).
    nodata : 'auto', None, float or list
        Fill values of undefined points (default ``'auto'``: runs of one identical extreme value
        and known instrument codes such as -25400 µm = -1 inch, 1e38, -999999); they become NaN
        dropouts, counted in ``attrs['nodata_count']``, with a warning.  None keeps every value.
    encoding : str, optional
        Text encoding; detected when omitted (UTF-8 with or without BOM, UTF-16,
        CP949/EUC-KR, CP1252, Latin-1).
    columns : sequence of str, optional
        Plain text: names of the columns of a headerless file (or replacing its
        header), in file order, from ``'x'``, ``'height'`` (or ``'z'``) and
        ``'line'``; other names are ignored columns.  Default for headerless files:
        x, z[, line].  ``columns=['x', 'y', 'z']`` (or a header naming x, y and z)
        reads an areal export, one pixel per row, as a map over (y, x) (positions
        on a regular grid; missing pixels are NaN, counted in
        ``attrs['undefined_count']``).
    sheet : str or int, optional
        The sheet of an ``.xlsx``/``.xls`` workbook (default: the first with a table of numbers).
    trim_plates, plate_threshold, plate_buffer
        CAPTIF only: detect the raised reference plates (forward-filled height above
        ``plate_threshold`` [mm], default 30) and keep the range between them,
        ``plate_buffer`` [mm] (default 2) inside each plate edge (the captif-slp rule).  The kept
        range is written to ``attrs['trim_start']``, ``attrs['trim_end']`` [m] and logged.
    resample : bool
        Interpolate a non-uniform x grid (or an irregular x, y, z map) linearly onto a uniform
        one.  Default False: the positions are kept and the non-uniformity is reported
        (``attrs['uniform_grid'] = 0`` and a :class:`~fricxr.DataQualityWarning`).
    uniform_rtol : float
        The grid counts as uniform when no position deviates from the uniform grid
        x0 + i·dx (dx the mean step) by more than ``uniform_rtol * dx`` (default 0.05;
        positions rounded in the export, like CAPTIF's 37/38 µm steps, stay uniform;
        Dektak's 0.1 µm rounding of a 0.156 µm step does not).

    Returns
    -------
    xarray.Dataset
        ``height`` [m] over ``x`` [m] (and ``line`` for several scans in one text file,
        or over (``y``, ``x``) for an areal x, y, z export);
        attrs ``dropout_fraction``, ``dx`` [m] (mean spacing), ``uniform_grid`` (0/1),
        ``read_as`` (what the front door decided, one line) and ``detected_*``, the metadata
        of a plain-text preamble as ``meta_<key>`` (e.g. ``meta_n``, ``meta_dx``) and provenance.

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
    if isinstance(options, str):                 # read_profile(path, 'captif'): the format
        options, layout = None, {**layout, "format": options}
    o = ReadOptions.of("read_profile", options, **layout)
    p = _files.check_path(path)
    det = detect.sniff(p, "profile", o.format)
    if det.format == "binary":
        raise ReadError(f"{p}: looks like a binary file, not a text profile ({'; '.join(det.notes)}); an instrument "
                        "map (x3p, sur, opd, sdf, gwy, ...) is read with fricxr.io.read_topography (pip install "
                        "'fricxr[topography]'); format='topography' tries SurfaceTopography's readers.")
    if det.format == "topography":
        from ._topography import read_topography as _map

        return _map(p, o)
    text, used = detect.read_text(det, o.encoding, o.sheet)
    sheet, used = (used, None) if det.container in ("xlsx", "xls") else (None, used)
    fmt = det.format
    params = {"detection": det.format, **o.given()}
    _refuse_dx(p, o, fmt)
    if fmt == "captif":
        x, h, attrs, xu, hu = _captif(p, text)
        xu, hu = o.x_unit or xu, o.height_unit or hu
        if o.trim_plates:               # the raised plates first: a level far above the road is not a fill value
            x, h, attrs = _trim_plates(p, x, h, attrs, xu, hu, o.plate_threshold, o.plate_buffer)
        lines = None
    elif fmt == "dektak":
        x, h, attrs, xu, hu = _dektak(p, text)
        xu, hu = o.x_unit or xu, o.height_unit or hu
        lines = None
    elif fmt in ("length-n", "xml"):
        if fmt == "length-n":
            x, h, attrs, xu, hu = _profile_layouts.length_n(p, text, o.x_unit, o.height_unit, o.dx, det.forced)
        else:
            x, h, attrs, xu, hu = _profile_layouts.xml_profile(p, text, o.x_unit, o.height_unit, o.dx)
        lines = None
    else:
        parsed = _plain(p, text, o.x_unit, o.height_unit, o.columns, used, o.y_unit, o.dx)
        if isinstance(parsed, _areal_text.ArealColumns):          # x, y, z rows: a map over (y, x)
            parsed.attrs.update(encoding=used)
            ds = _areal_text.build(p, parsed, params, o)
            return detect.record(ds, det, layout="x-y-z map", units=_units_text(parsed.units, "xyz"), encoding=used,
                                 sheet=sheet)
        x, h, lines, attrs, xu, hu = parsed
    h = _nodata.apply(h, hu, o.nodata, p, attrs)
    attrs.update(source_format=fmt, encoding=used)
    x = _to_m(x, xu, p, "x", "x_unit", used)
    h = _to_m(h, hu, p, "height", "height_unit", used)
    ds = _build(p, x, h, lines, attrs, o.resample, o.uniform_rtol)
    ds = schema.add_provenance(ds, "io.read_profile", source=p, parameters=params)
    heights_only = "x built from" in str(attrs.get("reader_notes", ""))
    layout_ = det.layout if det.layout and det.layout != "workbook" else (
        "heights" if heights_only else "x-z" + (", line" if lines is not None else ""))
    return detect.record(ds, det, layout=layout_, units=_units_text((xu, hu), "xz"), encoding=used, sheet=sheet)


def _units_text(units, axes):
    return ", ".join(f"{a} {u}" for a, u in zip(axes, units) if u)


def _refuse_dx(p, o, fmt):
    if o.dx is not None and fmt in ("captif", "dektak"):
        raise ReadError(f"{p}: dx={o.dx!r} describes a file of heights only; this {fmt} profile has an x column. "
                        "Leave dx out.")


def _to_m(values, unit, p, what, arg, used):
    try:
        return _units.to_canonical(values, unit, "m", what=f"{p}: {what}")
    except UnitError as exc:
        raise UnitError(f"{exc} Pass {arg}= to state the unit.{_encoding.encoding_hint(unit, used)}") from None


def find_plates(x, h, threshold=PLATE_THRESHOLD_MM, buffer=PLATE_BUFFER_MM):
    """Reference-plate edges of a CAPTIF profile (the captif-slp rule).

    Heights are forward-filled over dropouts and compared with ``threshold``.  In the
    first half the last plate/no-plate transition plus ``buffer`` is the start, in the
    second half the first transition minus ``buffer`` is the end (same units as x, h).

    Returns
    -------
    (start, end) : floats or None where no plate edge was found.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(100.0)
    >>> h = np.where((x < 10) | (x > 89), 50.0, 0.0)                 # plates at both ends
    >>> find_plates(x, h)
    (12.0, 88.0)
    """
    h = numbers(h, "h", "find_plates")
    if h.ndim != 1:
        raise SchemaError(f"find_plates: h must be a 1-D profile, got shape {h.shape}.")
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
    if not np.all(np.isfinite(x)):      # before the spacing: NaN positions would pass every comparison below
        rows = (np.flatnonzero(~np.isfinite(x)) + 1).tolist()
        raise SchemaError(f"{p}: x is missing (NaN/inf) in data row(s) {rows[:5]}; every row needs a position — fix "
                          "or delete those rows.")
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


__all__ = ["read_profile", "read_topography", "find_plates", "FORMATS"]
