"""Readers of dynamic-mechanical (DMA / rheometer) exports.

Formats
-------
``"trios"``
    TA Instruments TRIOS text ("LIMS") export: INI-style header sections, then one
    ``[Step]`` block per isotherm with ``Variables`` and ``Units`` rows (ARES-G2, shear).
``"eplexor"``
    Netzsch/Gabo Eplexor ``.xls`` workbook, sheet ``Exported Data`` (names row, units
    row, one block of consecutive rows per isotherm); E' is tensile, G' is shear.
``"pyvisco"``
    pyvisco's CSV form of the same data (``f, E_stor, E_loss, T, Set`` + units row).
``"csv"``
    plain long-format CSV: temperature, frequency, storage and loss columns (units from
    a units row under the header, from the column names, or from the ``units``
    argument).  The same path reads GABO/Eplexor-style ASCII exports (``Ts``/``Tr``,
    units row, footer), TA Universal Analysis text (``Sig1 Temperature (°C)`` lines
    then ``StartOfData``), NETZSCH Proteus ASCII (``##Temp./°C;Freq./Hz;E'/MPa``),
    Anton Paar RheoCompass-style single-interval text and RepTate-style ``.osc``.
    Measured temperatures that change from row to row are grouped into one isotherm
    per frequency sweep (a note says so).

All give a ``dma_sweep`` Dataset (THEORY.md §3.1): moduli [Pa] over nominal
isotherm ``temperature`` [degC] x ``frequency`` [Hz], ``measured_temperature`` kept.
Moduli are never converted between shear and tensile here.

This module holds the public readers and the format detection; the TRIOS and Eplexor parsers are
in :mod:`._trios` and :mod:`._eplexor`, the column roles, plain CSV layout and sweep assembly in
:mod:`._sweep`, the shift-table reader in :mod:`._shifts`.
"""

from __future__ import annotations

import dataclasses
import json
import re
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from .. import constructors, schema
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _files, _table, _wide, _workbook, detect
from ._eplexor import _eplexor_blocks, _eplexor_header, _eplexor_shiftlist, _open_xls, _xls_table
from ._shifts import _tref_argument, _tref_from_meta, read_shift_table
from ._sweep import (_assemble, _check_unique, _converted, _csv_blocks, _deformation_from_names, _dma_columns, _logs,
                     _mask_moduli)
from ._trios import _trios_blocks, universal_analysis_table
from .options import ReadOptions


DMA_FORMATS = detect.KIND_FORMATS["dma"]


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------

def read_dma(path, format: str | None = None, *, encoding: str | None = None, columns=None,
             units: dict | None = None, reference_temperature: float | None = None,
             deformation: str | None = None, temperature_resolution: float | None = None, options=None,
             **layout) -> xr.Dataset:
    """Read a multi-temperature frequency sweep into a ``dma_sweep`` Dataset.

    Parameters
    ----------
    path : str, path-like, or a list of them
        The export file; a list of files, or a glob pattern such as ``'T*.txt'``, for a
        study exported one file per isotherm (GABO/Eplexor ASCII, one sweep per file):
        their isotherms are combined on ``temperature`` (the frequency grids may differ;
        a frequency missing in an isotherm is NaN), the file names are in
        ``attrs['source_files']``.  Two files with the same isotherm temperature are an
        error.
    format : {'trios', 'eplexor', 'pyvisco', 'csv', 'wide'}, optional
        File format; detected from the content (of each file) when omitted
        (:func:`fricxr.io.detect.sniff`; ``.xlsx`` workbooks need ``pip install "fricxr[xlsx]"``).
    units : dict, optional
        Units of the columns when the file has no units row, with keys
        ``'temperature'``, ``'frequency'`` (``'Hz'`` or ``'rad/s'``) and ``'modulus'``
        (or ``'storage_modulus'``/``'loss_modulus'``).  They override a units row.
    deformation : {'shear', 'tensile'}, optional
        What the moduli are.  Default: from the file (E' tensile, G' shear, TRIOS
        rheometer shear).  Nothing is converted.
    temperature_resolution : float, optional
        [K] Nominal isotherm temperatures are the mean measured temperature of each
        block rounded to this step (default 2.5 K for Eplexor blocks).  For a plain CSV
        without a block column, rows are grouped by temperature rounded to this step
        (default: exact values).
    encoding : str, optional
        Text encoding; detected when omitted (UTF-8 with or without BOM, UTF-16,
        CP949/EUC-KR, CP1252, Latin-1).
    columns : sequence of str, optional
        Plain CSV: column names in file order for a headerless file (or replacing its
        header), e.g. ``['temperature', 'frequency', "E'", "E''"]``; a name such as
        ``'log10 frequency'`` marks a column of log10 values.  A header row may also be
        a ``#`` comment line; ``log10 f (Hz)``-style names are recognised.
    reference_temperature : float, optional
        [degC] Stored in ``attrs['reference_temperature']`` for later stages.
    options : fricxr.io.ReadOptions, optional
        The read options; ``layout`` and ``sheet`` may also be given as keywords:
    layout : {'long', 'wide'}, optional
        ``'wide'``: one G'/G'' (E'/E'') column group per temperature, the temperatures
        (``20 °C``) in a row above the column names; detected when omitted.
    sheet : str or int, optional
        The sheet of an ``.xlsx``/``.xls`` workbook (name or index from 0; default: the first
        sheet with a table of numbers; an Eplexor workbook's ``Exported Data``).

    Set and measured temperature: a set-temperature column (``Ts``, read as GABO's
    "T soll", the set point; ``T_set``, ``setpoint``) places the isotherms and a
    measured one (``Tr``, "T real", the sensor's reading; ``T_measured``,
    ``T_sample``) is kept as ``measured_temperature``; when the "set" column varies
    from row to row and the "measured" one does not, the two are swapped (with a
    note).  A measured temperature more than 2 K from its set temperature gives a
    :class:`~fricxr.DataQualityWarning`, ``attrs['flag_temperature_mismatch'] = 1``
    and the worst difference per isotherm in ``attrs['temperature_mismatch']``.
    Time columns (``t``, ``time``) are never a temperature; trailing footer lines
    without numbers are ignored (noted in ``attrs['reader_notes']``).

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus`` [Pa] and ``measured_temperature`` [degC]
        over (``temperature`` [degC], ``frequency`` [Hz]); NaN where an isotherm has no
        point at a frequency or a point was masked (negative or infinite modulus, with a
        :class:`~fricxr.DataQualityWarning`; masked points are listed in
        ``attrs['masked_points']``).

    Raises
    ------
    ReadError, UnitError, SchemaError
        Missing/empty/unreadable file, missing or unknown units, duplicated isotherms.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.io.read_dma(fricxr.datasets.path("ares_3m468mp"))     # a TA TRIOS export
    >>> dict(sweeps.sizes), sweeps["storage_modulus"].attrs["units"]
    ({'temperature': 20, 'frequency': 17}, 'Pa')
    """
    _columns.check_units_arg(units, "read_dma", "{'frequency': 'rad/s', 'modulus': 'MPa'}")
    _columns.check_resolution_arg(temperature_resolution, "read_dma")
    o = ReadOptions.of("read_dma", options, **layout)
    paths = _dma_paths(path)
    blocks, metas = [], []
    for p in paths:
        b, m, fmt, det = _read_blocks(p, format, encoding, units, temperature_resolution, columns, o)
        if len(paths) > 1:
            for block in b:
                block["label"] = f"{p.name}: {block['label']}"
        blocks += b
        metas.append(m)
    p = paths[0] if len(paths) == 1 else paths[0].parent
    meta = metas[0] if len(paths) == 1 else _combined_meta(paths, metas)
    if reference_temperature is not None:
        meta["reference_temperature"] = _tref_argument(reference_temperature, "read_dma")
    if deformation is not None:
        found = meta.get("deformation")
        if fmt != "trios" and found is not None and found != deformation:
            warnings.warn(f"{p}: the column names say {found} moduli but deformation={deformation!r} was given; "
                          f"labelled {deformation!r} as requested, values NOT converted (E = 3G is a separate, "
                          "explicit step).", DataQualityWarning, stacklevel=2)
        meta["deformation"] = deformation
    if meta.get("deformation") is None:
        raise SchemaError(
            f"{p}: cannot tell whether the moduli are shear (G) or tensile (E) from the column names; "
            "pass deformation='shear' or deformation='tensile'.")
    ds = _assemble(p, blocks, meta)
    ds = schema.add_provenance(ds, "io.read_dma", source=p if len(paths) == 1 else None, parameters={
        "format": format or fmt, "units": units, "deformation": deformation, "encoding": encoding,
        "columns": None if columns is None else list(columns), "reference_temperature": reference_temperature,
        "temperature_resolution": temperature_resolution, "detection": fmt, **o.given()})
    sheet = meta.get("sheet")
    return detect.record(ds, dataclasses.replace(det, format=fmt), layout="wide" if fmt == "wide" else (det.layout or "long"),
                         encoding=None if sheet else meta.get("encoding"), sheet=sheet,
                         units=f"{ds.attrs.get('deformation', '')} moduli")


def _dma_paths(path):
    """The files to read: one path, a list of paths, or a glob pattern (``'T*.txt'``), sorted."""
    if isinstance(path, (list, tuple)):
        if not path:
            raise ReadError("read_dma: the list of files is empty; give one file per isotherm (or a pattern).")
        return [_files.check_path(q) for q in path]
    text = str(path)
    if any(c in text for c in "*?[") and not Path(text).expanduser().exists():
        pattern = Path(text).expanduser()
        found = sorted(q for q in pattern.parent.glob(pattern.name) if q.is_file())
        if not found:
            raise ReadError(f"{text}: no file matches this pattern; check the folder and the pattern.")
        return [_files.check_path(q) for q in found]
    return [_files.check_path(path)]


def _read_blocks(p, format, encoding, units, temperature_resolution, columns, o=None):
    o = o or ReadOptions()
    det = detect.sniff(p, "dma", format)
    fmt = det.format
    if det.container == "xls" and o.sheet is None and fmt == "eplexor" and "Exported Data" in _workbook.sheet_names(
            p, "xls"):
        blocks, meta = _eplexor_blocks(p, temperature_resolution)
        return blocks, meta, fmt, det
    if fmt == "eplexor" and det.container != "xls":
        raise ReadError(f"{p}: format='eplexor' reads Netzsch Eplexor .xls workbooks; this file is "
                        f"{det.container}. Leave format out to detect it.")
    text, used = detect.read_text(det, encoding, o.sheet)
    if det.container in ("xlsx", "xls"):
        fmt = detect._dma_format(text) if format is None else format
        meta_sheet = {"sheet": used}
    else:
        meta_sheet = {}
    if fmt == "trios":
        blocks, meta = _trios_blocks(p, text, temperature_resolution)
    else:
        wide = o.layout == "wide" or fmt == "wide" or (o.layout is None and _wide.is_wide(text, p))
        if wide:
            text, fmt = _wide.as_long(text, p), "wide"
        ua = universal_analysis_table(text) if fmt == "csv" else None
        blocks, meta = _csv_blocks(p, ua or text, units, temperature_resolution, fmt, columns, used)
        if ua is not None:
            meta["source_format"] = "ta-universal-analysis"
            instrument = str(meta.get("meta_instrument", ""))
            if meta.get("deformation") is None and re.search(r"DMA|RSA", instrument):
                meta["deformation"] = "tensile"        # a DMA (Q800, RSA): Young's moduli, as for TRIOS
            elif meta.get("deformation") is None and re.search(r"\bAR|ARES|rheometer", instrument, re.I):
                meta["deformation"] = "shear"
    meta["encoding"] = used
    meta.update(meta_sheet)
    return blocks, meta, fmt, det


def _combined_meta(paths, metas):
    """One metadata dict for files read together: what they agree on, the per-file rest under its file name."""
    deformations = {m.get("deformation") for m in metas} - {None}
    if len(deformations) > 1:
        which = {p.name: m.get("deformation") for p, m in zip(paths, metas)}
        raise SchemaError(f"the files mix shear and tensile moduli ({which}); read them separately.")
    from ..provenance import file_sha256

    out = {"source_files": json.dumps([str(p) for p in paths]),
           "source_sha256": json.dumps([file_sha256(p) for p in paths]), "deformation": next(iter(deformations), None)}
    keys = set().union(*metas) - {"deformation", "reader_notes"}
    for k in sorted(keys):
        values = [m.get(k) for m in metas]
        if all(v == values[0] for v in values):
            out[k] = values[0]
    notes = [f"{p.name}: {m['reader_notes']}" for p, m in zip(paths, metas) if m.get("reader_notes")]
    notes.insert(0, f"{len(paths)} files combined on temperature")
    out["reader_notes"] = "; ".join(notes)
    return out


def detect_dma_format(path) -> str:
    """Guess the DMA export format of ``path`` from its first bytes (:func:`fricxr.io.detect.sniff`).

    Examples
    --------
    >>> import fricxr
    >>> detect_dma_format(fricxr.datasets.path("ares_3m468mp")), detect_dma_format(fricxr.datasets.path("eplexor_raw"))
    ('trios', 'eplexor')
    """
    det = detect.sniff(path, "dma")
    return det.format if det.container != "xlsx" else "csv"


def read_master_curve(path, *, encoding: str | None = None, columns=None, units: dict | None = None,
                      reference_temperature: float | None = None, deformation: str | None = None,
                      shifts=None, options=None, **layout) -> xr.Dataset:
    """Read a tabulated master curve (Eplexor master ``.xls`` or a text table f, storage, loss).

    The reference temperature comes from, in this order: the argument, the file
    (Shiftlist sheet, or a preamble line such as ``Tref: 40 °C``), ``shifts`` (a shift
    table path or Dataset: its reference temperature, e.g. where aT = 1), or a shift
    table beside the file (``<stem>__shift_factors.csv``, ``<stem>_shift*.*``, or the
    only file named ``*shift*`` in the folder).  Where it came from is recorded in
    ``attrs['reference_temperature_source']``.

    Parameters
    ----------
    path : str or path-like
    encoding : str, optional
        Text encoding; detected when omitted.
    columns : sequence of str, optional
        Column names in file order for a headerless file (or replacing its header),
        e.g. ``['frequency', "E'", "E''"]`` or ``['log10 frequency', ...]``.
    units : dict, optional
        ``{'frequency': 'rad/s', 'modulus': 'MPa'}`` when the file states none.
    reference_temperature : float, optional
        [degC]
    deformation : {'shear', 'tensile'}, optional
    shifts : str, path-like or xarray.Dataset, optional
        The shift table that belongs to the curve.
    options : fricxr.io.ReadOptions, optional
        The read options; ``format`` and ``sheet`` (of an ``.xlsx``/``.xls`` workbook) may also
        be given as keywords.

    Returns
    -------
    xarray.Dataset
        ``master_curve`` kind: moduli [Pa] over reduced ``frequency`` [Hz], attrs
        ``reference_temperature`` [degC] and ``deformation``.

    Examples
    --------
    >>> import fricxr
    >>> master = fricxr.io.read_master_curve(fricxr.datasets.path("lab_master_curve"))   # CP1252, '#' header
    >>> master.sizes["frequency"], master.attrs["reference_temperature"]
    (121, 40.0)
    """
    _columns.check_units_arg(units, "read_master_curve", "{'frequency': 'rad/s', 'modulus': 'MPa'}")
    o = ReadOptions.of("read_master_curve", options, **layout)
    p = _files.check_path(path)
    det = detect.sniff(p, "master_curve", o.format)
    attrs: dict = {}
    logs: dict = {}
    sheet = None
    if det.container == "xls" and o.sheet is None and {"Shiftlist", "Exported Data"} & set(
            _workbook.sheet_names(p, "xls")):
        book = _open_xls(p)
        names, unit_row, data = _xls_table(p, book)
        if "Shiftlist" in book.sheet_names():
            _, _, attrs = _eplexor_shiftlist(p, book)
            if "reference_temperature" in attrs:
                attrs["reference_temperature_source"] = "Shiftlist sheet"
        attrs.update(_eplexor_header(book))
        cols = _dma_columns(p, names, require_temperature=False, unit_row=unit_row)
        unit_of = {role: unit_row[j] for role, j in cols.items()}
        used = None
    else:
        text, used = detect.read_text(det, encoding, o.sheet)
        if det.container in ("xlsx", "xls"):
            sheet, used = used, None
        tables: list = []
        names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables)
        table = tables[0]
        cols = _dma_columns(p, names, require_temperature=False, unit_row=unit_row)
        logs = _logs(names, cols)
        unit_of = {role: (unit_row[j] if unit_row else None) for role, j in cols.items()}
        tref, key = _tref_from_meta(table.meta, p)
        if tref is not None:
            attrs["reference_temperature"] = tref
            attrs["reference_temperature_source"] = f"file preamble ({key})"
        attrs.update(table.attrs())
        attrs["encoding"] = used
    if reference_temperature is not None:
        given = _tref_argument(reference_temperature, "read_master_curve")
        stated = attrs.get("reference_temperature")
        if stated is not None and abs(float(stated) - given) > 1e-6:   # a file statement is never silently overridden
            raise ReadError(f"{p}: reference_temperature={given:g} degC contradicts the file, which states "
                            f"{float(stated):g} degC ({attrs.get('reference_temperature_source', 'in the file')}); "
                            "omit reference_temperature to use the file's, or correct the file.")
        attrs["reference_temperature"] = given
        attrs["reference_temperature_source"] = "argument reference_temperature"
    if "reference_temperature" not in attrs and shifts is not None:
        sh = shifts if isinstance(shifts, xr.Dataset) else read_shift_table(shifts)
        attrs["reference_temperature"] = float(sh.attrs["reference_temperature"])
        attrs["reference_temperature_source"] = "shift table " + (
            str(sh.attrs.get("source_file", "Dataset")) if isinstance(shifts, xr.Dataset) else str(shifts))
    if "reference_temperature" not in attrs:
        for sibling in _sibling_shift_tables(p):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", DataQualityWarning)
                    sh = read_shift_table(sibling)
            except (ReadError, SchemaError, UnitError):
                continue
            attrs["reference_temperature"] = sh.attrs["reference_temperature"]
            attrs["reference_temperature_source"] = f"shift table beside the file: {sibling.name} (" + str(
                sh.attrs.get("reference_temperature_source", "stated")) + ")"
            break
    if "reference_temperature" not in attrs:
        raise SchemaError(f"{p}: the master curve's reference temperature is not in the file; "
                          "pass reference_temperature=<degC> or shifts=<its shift table>.")
    requested = deformation
    deformation = deformation or _deformation_from_names([names[cols["storage_modulus"]]])
    if deformation is None:
        raise SchemaError(f"{p}: cannot tell shear from tensile; pass deformation='shear' or 'tensile'.")
    f, e1, e2 = _converted(p, names, cols, unit_of, units, data, logs, used)[:3]
    e1, e2, masked = _mask_moduli(p, e1, e2, None, f)
    order = np.argsort(f)
    _check_unique(f[order], p, "frequency")
    if masked:
        attrs["masked_points"] = json.dumps(masked)
    fmt = "eplexor" if det.container == "xls" and sheet is None else "csv"
    ds = constructors.master_curve_dataset(f[order], e1[order], e2[order], reference_temperature=attrs.pop("reference_temperature"),
                             deformation=deformation, attrs={"source_format": fmt, **attrs})
    ds = schema.add_provenance(ds, "io.read_master_curve", source=p, parameters={
        "reference_temperature": reference_temperature, "units": units, "deformation": requested,
        "encoding": encoding, "columns": None if columns is None else list(columns),
        "shifts": None if shifts is None or isinstance(shifts, xr.Dataset) else str(shifts), **o.given()})
    return detect.record(ds, dataclasses.replace(det, format=fmt), layout="master curve", encoding=used, sheet=sheet,
                         units=f"{deformation} moduli")


def _sibling_shift_tables(p):
    """Shift tables that belong to the file ``p`` (same folder), most specific first."""
    folder = p.parent
    exact = [p.with_name(p.stem + "__shift_factors.csv")]
    named = sorted(q for q in folder.glob(p.stem + "_shift*") if q.is_file() and q != p)
    others = [q for q in folder.iterdir() if q.is_file() and "shift" in q.name.lower() and q != p
              and q.suffix.lower() in (".csv", ".txt", ".dat", ".tsv")] if folder.is_dir() else []
    out = [q for q in exact if q.is_file()] + named
    if not out and len(others) > 1:  # 'T1_master.csv' -> prefer 'T1_shifts.csv'
        prefix = re.split(r"(?i)[_\- ]?(?:master|mc)", p.stem)[0]
        others = [q for q in others if prefix and q.name.startswith(prefix)]
    if not out and len(others) == 1:
        out = others
    return out


__all__ = ["read_dma", "read_shift_table", "read_master_curve", "detect_dma_format", "DMA_FORMATS"]
