"""Reader of two-column power-spectrum files (wavenumber q, PSD C(q)).

Layout: ``#`` comment lines anywhere, an optional header line naming the two
columns, then rows of two numbers separated by commas, semicolons, tabs or
white space.  What the reader looks for:

* **log10 columns**: a column name with ``log`` (``log10(q)``, ``log q``,
  ``lg C``), or ``log=True``; values are then 10**x.
* **units**: in brackets in the column name (``q [1/um]``, ``C (um^4)``,
  ``log10(C/m^4)``; the names may stand in a ``#`` comment line right above the
  data), in a units row under the header, in a comment ``# wavenumber_unit: 1/mm`` /
  ``# psd_unit: m^3``, or given as keywords.  Without any, q is taken in 1/m
  and C in m^3 or m^4 by its dimension, and the provenance says so.
* **dimension** (1: one-sided profile PSD [m^3]; 2: isotropic areal PSD
  [m^4]): the keyword, a comment ``# psd_dimension: 2``, the PSD unit's length
  power (m^3 → 1, m^4 → 2), or words in the comments/header (``2D``,
  ``areal``, ``isotropic``, ``C2D`` / ``1D``, ``profile``, ``C1D``).  When none
  of these tells, a ReadError asks for ``psd_dimension=``.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from ._encoding import read_text
from ._files import check_path
from ._table import is_numeric_row, looks_like_units, sniff_delimiter, split, split_header, to_float

__all__ = ["read_psd"]

_KEY = re.compile(r"^\s*#\s*(psd_dimension|wavenumber_unit|psd_unit|log)\s*[:=]\s*(\S+)", re.I)


def _unit_in(name):
    """Unit inside brackets or after a '/' in a log10(x/unit) name (``C(q)`` states none)."""
    unit = _unit_candidate(name)
    return unit if unit is not None and _units.is_known(unit) else None


def _unit_candidate(name):
    m = re.search(r"log\w*\s*\(\s*[^/()]+/\s*\(?([^()]+?)\)?\s*\)", name, re.I)
    if m:
        return m.group(1).strip()
    m = re.search(r"[\[\(]\s*([^\[\]\(\)]*?)\s*[\]\)]\s*$", name)
    # 'log10(C)' is the log's argument, 'log10 C (m^3)' a unit after the quantity's name
    if m and (not re.match(r"^log", name.strip(), re.I) or re.match(r"(?i)^\s*(log10|log_10|log|lg)\s+[^\s(\[]", name)):
        return m.group(1).strip() or None
    m = re.search(r"[\[]\s*([^\[\]]*?)\s*[\]]", name)
    return m.group(1).strip() if m else None


def _comment_header(lines, first_data):
    """Column names from the last ``#`` comment line above the data, when it names two columns (else None)."""
    above = lines[:lines.index(first_data)] if first_data in lines else []
    for ln in reversed(above):
        if not ln.strip():
            continue
        if not ln.lstrip().startswith("#") or _KEY.match(ln):
            return None
        names = split_header(ln, None, 2)
        return names if names is not None and not is_numeric_row(names) else None
    return None


def _length_power(unit, path):
    try:
        dims = _units.registry().Quantity(1.0, _units.normalise(unit)).dimensionality
    except Exception:  # noqa: BLE001 - pint raises many types
        raise UnitError(f"{path}: PSD unit {unit!r} is not understood; give psd_unit='m^4' (or 'um^3', ...).") from None
    if set(dims) - {"[length]"}:
        raise UnitError(f"{path}: PSD unit {unit!r} is not a length power (m^3 or m^4).")
    return int(round(dims.get("[length]", 0)))


def _words_dimension(text):
    t = text.lower()
    two = re.search(r"\b(2-?d|areal|isotropic|c2d|two-dimensional)\b", t)
    one = re.search(r"\b(1-?d|profile|line|c1d|one-dimensional)\b", t)
    if two and not one:
        return 2
    if one and not two:
        return 1
    return None


_LOG_NAME = re.compile(r"^\s*(log10|log_10|log|lg)\b|^\s*(log10|log|lg)\s*[\(\[]", re.I)
#: a first column of spatial frequency f = 1/λ (cycles per length) rather than q = 2π/λ
_SPATIAL_FREQUENCY = re.compile(r"(?i)(^|[\s(])f\s*=\s*1\s*/\s*(λ|lambda)|^\s*1\s*/\s*(λ|lambda)|spatial[\s_-]*freq"
                                r"|^\s*(log10|log|lg)?[\s(]*f\s*([\[(/]|$)|^\s*(log10|log|lg)?[\s(]*f_?x?\s*\[")
_ANGULAR = re.compile(r"(?i)2\s*(π|pi)\s*/\s*(λ|lambda)|^\s*(log10|log|lg)?[\s(]*(q|k|wavenumber|wave_number)\b")
_WAVELENGTH = re.compile(r"(?i)^\s*(log10|log|lg)?[\s(]*(λ|lambda|wavelength)\s*([\[(/]|$)")


def _dimension_key(value, path):
    """1 or 2 from a ``# psd_dimension:`` comment (``2``, ``2D``, ``2-D``, ``areal``, ``1d``, ``profile``)."""
    v = value.strip().lower()
    m = re.fullmatch(r"([12])\s*(-?\s*d)?", v)
    if m:
        return int(m.group(1))
    words = _words_dimension(v)
    if words is None:
        raise ReadError(f"{path}: the comment 'psd_dimension: {value}' is not understood; write "
                        "'# psd_dimension: 1' (profile PSD, m^3) or '# psd_dimension: 2' (isotropic areal, m^4).")
    return words


def _abscissa(name, given, path):
    """'q' (q = 2π/λ) or 'f' (f = 1/λ) for the first column (``given`` wins), or a ReadError for a wavelength."""
    if given is not None:
        if given not in ("q", "f"):
            raise ReadError(f"{path}: abscissa={given!r}; use 'q' (q = 2π/λ) or 'f' (spatial frequency 1/λ).")
        return given
    if _WAVELENGTH.search(name or ""):
        raise ReadError(f"{path}: the first column {name!r} is a wavelength; give the PSD over q = 2π/λ "
                        "(or f = 1/λ with abscissa='f'): a PSD density per wavelength cannot be converted "
                        "without knowing how it was normalised.")
    if _SPATIAL_FREQUENCY.search(name or "") and not _ANGULAR.search(name or ""):
        return "f"
    return "q"


def read_psd(path, *, psd_dimension: int | None = None, wavenumber_unit: str | None = None,
             psd_unit: str | None = None, log: bool | None = None, encoding: str | None = None,
             abscissa: str | None = None, options=None, **layout) -> xr.Dataset:
    """Read a two-column PSD file (q, C(q)) into a PSD Dataset (module docstring).

    Parameters
    ----------
    path : str or path-like
        Text/CSV file.
    psd_dimension : {1, 2}, optional
        1: one-sided profile PSD; 2: isotropic areal PSD (⟨h²⟩ = 2π ∫ q C dq).
        Default: from the file (unit, comment or words); a ReadError if it cannot be told.
    wavenumber_unit, psd_unit : str, optional
        Units of the columns (after undoing log10), overriding the file.
    log : bool, optional
        Whether both columns hold log10 values.  Default: detected per column, from
        the column that carries the marker (``log10 q, C [m^4]`` takes log10 of q only).
    abscissa : {'q', 'f'}, optional
        What the first column is: ``'q'``, the wavenumber 2π/λ, or ``'f'``, the
        spatial frequency 1/λ.  Default: from the header (``f = 1/λ [1/m]``,
        ``spatial frequency``, ``f (1/um)`` give ``'f'``; ``q``, ``k``, ``2π/λ`` or no
        header ``'q'``).  A spatial-frequency file is converted to q = 2π f with the
        PSD converted so that the variance is kept: C(q) = C_f(f) / (2π) for a
        profile PSD (C dq = C_f df) and C(q) = C_f(f) / (2π)² for an isotropic areal
        one (q C dq = f C_f df); ``attrs['abscissa']`` records it.  A wavelength column
        is refused.
    encoding : str, optional
        Text encoding (default UTF-8, then Latin-1).

    Returns
    -------
    xarray.Dataset
        ``psd`` [m^3 or m^4] over ``wavenumber`` [1/m] (sorted), attrs
        ``psd_dimension`` and provenance.  Non-positive or non-finite PSD
        values are masked (NaN) with a DataQualityWarning; rows with a
        non-positive wavenumber are dropped with one.

    Examples
    --------
    >>> import tempfile, os, fricxr
    >>> text = "# isotropic road PSD\\nq [1/m], C [m^4]\\n1e3, 1e-18\\n1e4, 1e-21\\n1e5, 1e-24\\n"
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "road.csv")
    ...     _ = open(p, "w").write(text)
    ...     c = fricxr.io.read_psd(p)
    >>> c.attrs["psd_dimension"], c.psd.attrs["units"], c.sizes["wavenumber"]
    (2, 'm^4', 3)
    """
    if psd_dimension is not None and (isinstance(psd_dimension, bool) or psd_dimension not in (1, 2)):
        raise SchemaError(f"read_psd: psd_dimension={psd_dimension!r}; use 1 (profile PSD, m^3) or 2 (isotropic "
                          "areal PSD, m^4), or omit it to take it from the file.")
    if log is not None and not isinstance(log, (bool, np.bool_)):
        raise SchemaError(f"read_psd: log={log!r}; use True (both columns hold log10 values), False, or omit it to "
                          "detect it per column from the header.")
    from . import detect
    from .options import ReadOptions

    o = ReadOptions.of("read_psd", options, **layout)
    p = check_path(path)
    det = detect.sniff(p, "psd", o.format)
    text, used = detect.read_text(det, encoding, o.sheet)
    lines = text.split("\n")
    comments = [ln for ln in lines if ln.lstrip().startswith("#")]
    body = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    keys = {}
    for ln in comments:
        m = _KEY.match(ln)
        if m:
            keys[m.group(1).lower()] = m.group(2)
    if not body:
        raise ReadError(f"{p}: no data rows (only comments); the file holds no spectrum.")
    delim = sniff_delimiter(body, p)
    header = row_units = None
    if not is_numeric_row(split(body[0], delim)):
        header, body = split_header(body[0], delim, 2) or split(body[0], delim), body[1:]
        if body and not is_numeric_row(split(body[0], delim)) and looks_like_units(split(body[0], delim), 0.5):
            row_units, body = split(body[0], delim), body[1:]        # a units row under the header
    else:
        header = _comment_header(lines, body[0])
    rows = []
    width = None
    for i, ln in enumerate(body):
        cells = [c for c in split(ln, delim) if c != ""]
        if len(cells) < 2:
            raise ReadError(f"{p}: data row {i + 1} ({ln[:40]!r}) has fewer than two columns.")
        width = width or max(len(cells), len(header or ()))
        if len(cells) > width:    # a stray delimiter or a decimal comma: its q and C would be other numbers
            raise ReadError(f"{p}: data row {i + 1} ({ln[:40]!r}) has {len(cells)} cells where the table has {width}; "
                            "check for a decimal comma or a stray delimiter in that row.")
        try:
            rows.append((to_float(cells[0]), to_float(cells[1])))
        except ValueError:
            raise ReadError(f"{p}: data row {i + 1}: {ln[:40]!r} is not two numbers (q, C).") from None
    if len(rows) < 3:
        raise ReadError(f"{p}: only {len(rows)} data row(s); a spectrum needs at least 3.")
    data = np.array(rows, dtype=float)
    names = header[:2] if header is not None and len(header) >= 2 else ["", ""]

    if log is None and "log" in keys and keys["log"].lower() in ("1", "true", "yes", "log10"):
        log = True
    logs = (bool(log), bool(log)) if log is not None else tuple(bool(_LOG_NAME.match(n)) for n in names)
    with np.errstate(over="ignore"):
        q = 10.0 ** data[:, 0] if logs[0] else data[:, 0]
        c = 10.0 ** data[:, 1] if logs[1] else data[:, 1]
    kind = _abscissa(names[0], abscissa, p)

    row_units = (row_units or []) + [None, None]
    q_unit = wavenumber_unit or keys.get("wavenumber_unit") or row_units[0] or _unit_in(names[0])
    c_unit = psd_unit or keys.get("psd_unit") or row_units[1] or _unit_in(names[1])
    dim = psd_dimension
    source = "argument"
    if dim is None and "psd_dimension" in keys:
        dim, source = _dimension_key(keys["psd_dimension"], p), "file comment"
    if dim is None and c_unit is not None:
        dim, source = {3: 1, 4: 2}.get(_length_power(c_unit, p)), "PSD unit"
    if dim is None:
        dim = _words_dimension(" ".join(comments + [" ".join(names)]))
        source = "words in the file"
    if dim not in (1, 2):
        raise ReadError(f"{p}: cannot tell whether this is a profile (1-D, m^3) or an isotropic areal (2-D, m^4) PSD; "
                        "pass psd_dimension=1 or 2 (or add a comment '# psd_dimension: 2' or the unit to the header).")
    canon = schema.PSD_UNITS[dim]
    if c_unit is not None and _length_power(c_unit, p) != dim + 2:
        raise UnitError(f"{p}: PSD unit {c_unit!r} does not fit psd_dimension={dim} (expected a unit like {canon}).")
    assumed = []
    if q_unit is None:
        q_unit = "1/m"
        assumed.append("wavenumber in 1/m")
    if c_unit is None:
        c_unit = canon
        assumed.append(f"psd in {canon}")
    q = _units.to_canonical(q, q_unit, "1/m", what=f"{p}: wavenumber")
    c = _units.to_canonical(c, c_unit, canon, what=f"{p}: psd")
    if kind == "f":      # f = 1/λ -> q = 2π f, keeping the variance: C dq = C_f df (1-D), q C dq = f C_f df (2-D)
        q, c = 2 * np.pi * q, c / (2 * np.pi) ** dim

    good_q = np.isfinite(q) & (q > 0)
    if not good_q.all():
        warnings.warn(f"{p}: {int((~good_q).sum())} row(s) with a non-positive or missing wavenumber dropped.",
                      DataQualityWarning, stacklevel=2)
        q, c = q[good_q], c[good_q]
    bad = ~(np.isfinite(c) & (c > 0))
    if bad.any():
        warnings.warn(f"{p}: {int(bad.sum())} non-positive or non-finite PSD value(s) masked to NaN.",
                      DataQualityWarning, stacklevel=2)
        c = np.where(bad, np.nan, c)
    order = np.argsort(q)
    q, c = q[order], c[order]
    if np.any(np.diff(q) == 0):
        raise ReadError(f"{p}: repeated wavenumbers {np.unique(q[1:][np.diff(q) == 0])[:3]}; average or drop them.")
    long_name = ("one-sided profile PSD (integral over q = variance)" if dim == 1 else
                 "isotropic areal PSD (2 pi integral q C dq = variance)")
    ds = xr.Dataset({"psd": ("wavenumber", c, {"units": canon, "long_name": long_name, "psd_dimension": dim})},
                    coords={"wavenumber": ("wavenumber", q, {"units": "1/m", "long_name": "wavenumber q = 2 pi / wavelength"})},
                    attrs={"psd_dimension": dim, "psd_dimension_source": source,
                           "log10_columns": int(any(logs)),
                           "log10_of": ",".join(n for n, lg in zip(("wavenumber", "psd"), logs) if lg) or "none",
                           "abscissa": ("q = 2 pi / wavelength" if kind == "q" else
                                        "read as f = 1 / wavelength, converted to q = 2 pi f (psd / (2 pi)^dim)"),
                           "encoding": used, "units_assumed": ", ".join(assumed) or "none"})
    ds = schema.conform(ds, "psd")
    ds = schema.add_provenance(ds, "io.read_psd", source=p,
                               parameters={"psd_dimension": dim, "wavenumber_unit": q_unit, "psd_unit": c_unit,
                                           "log": log, "abscissa": kind, **o.given()})
    return detect.record(ds, det, layout=f"{dim}-D PSD", units=f"q {q_unit}, C {c_unit}",
                         encoding=None if det.container in ("xlsx", "xls") else used,
                         sheet=used if det.container in ("xlsx", "xls") else None)
