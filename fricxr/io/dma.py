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
    a units row under the header or from the ``units`` argument).

All give a ``dma_sweep`` Dataset (THEORY.md §3.1): moduli [Pa] over nominal
isotherm ``temperature`` [degC] x ``frequency`` [Hz], ``measured_temperature`` kept.
Moduli are never converted between shear and tensile here.
"""

from __future__ import annotations

import json
import re
import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _files, _table

FORMATS = ("trios", "eplexor", "pyvisco", "csv")

# column-name aliases (normalised with _columns.normalise_name)
_ROLE_ALIASES = {
    "temperature": ("temperature", "temp", "t", "nominal_temperature", "t_nominal"),
    "measured_temperature": ("measured_temperature", "t_measured", "temperature_measured"),
    "frequency": ("frequency", "freq", "f"),
    "omega": ("omega", "angular_frequency", "w", "angular_freq"),
    "storage_modulus": ("storage_modulus", "storage", "e'", "g'", "e_stor", "g_stor", "e_storage", "g_storage",
                        "e1", "g1", "e_prime", "g_prime"),
    "loss_modulus": ("loss_modulus", "loss", "e''", "g''", "e_loss", "g_loss", "e2", "g2", "e_double_prime",
                     "g_double_prime"),
    "block": ("set", "block", "step", "isotherm", "segment"),
}


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------

def read_dma(path, format: str | None = None, *, encoding: str | None = None, columns=None,
             units: dict | None = None, reference_temperature: float | None = None,
             deformation: str | None = None, temperature_resolution: float | None = None) -> xr.Dataset:
    """Read a multi-temperature frequency sweep into a ``dma_sweep`` Dataset.

    Parameters
    ----------
    path : str or path-like
        The export file.
    format : {'trios', 'eplexor', 'pyvisco', 'csv'}, optional
        File format; detected from the content when omitted.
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
    """
    p = _files.check_path(path)
    fmt = format or detect_dma_format(p)
    if fmt not in FORMATS:
        raise ReadError(f"{p}: unknown DMA format {fmt!r}; use one of {FORMATS}.")
    if fmt == "eplexor":
        blocks, meta = _eplexor_blocks(p, temperature_resolution)
    else:
        text, used = _encoding.read_text(p, encoding)
        if fmt == "trios":
            blocks, meta = _trios_blocks(p, text, temperature_resolution)
        else:
            blocks, meta = _csv_blocks(p, text, units, temperature_resolution, fmt, columns, used)
        meta["encoding"] = used
    if reference_temperature is not None:
        meta["reference_temperature"] = float(reference_temperature)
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
    return schema.add_provenance(ds, "read_dma", source=p, parameters={
        "format": fmt, "units": units, "deformation": deformation, "encoding": encoding,
        "columns": None if columns is None else list(columns), "reference_temperature": reference_temperature,
        "temperature_resolution": temperature_resolution})


def detect_dma_format(path) -> str:
    """Guess the DMA export format of ``path`` from its first bytes."""
    p = _files.check_path(path)
    head = _files.read_bytes(p)[:4096]
    if head.startswith(b"\xd0\xcf\x11\xe0") or p.suffix.lower() in (".xls", ".xlsx"):
        return "eplexor"
    text = head.decode("latin-1")
    if "[Step]" in text or text.lstrip("\ufeff\xef\xbb\xbf").startswith("[Version]") or "TRIOS" in text.upper()[:200]:
        return "trios"
    first = text.lstrip("\ufeff").replace("\xef\xbb\xbf", "").split("\n", 1)[0]
    names = {_columns.normalise_name(c) for c in re.split(r"[,;\t]", first)}
    if {"e_stor", "e_loss"} <= names or {"g_stor", "g_loss"} <= names:
        return "pyvisco"
    return "csv"


_LOG_AT_KEYS = ("log_at", "logat", "log_a_t", "log10_at", "log_shift", "log10_a_t", "log_shift_factor")
_AT_KEYS = ("at", "a_t", "a", "shift", "shift_factor", "shiftfactor", "a_t_shift", "horizontal_shift")
_TREF_KEYS = ("reference_temperature", "tref", "t_ref", "ref_temp", "ref_temperature", "reference_temp",
              "reference", "t_reference", "tr", "t_r", "ref_temp_", "reference_temperature_degc")


def _tref_from_meta(meta, p):
    """(reference temperature [degC], key) from preamble lines such as 'Tref: 40 °C' (None if absent)."""
    for key in _TREF_KEYS:
        if key in meta:
            value, unit = _columns.number_and_unit(meta[key])
            if value is not None:
                return float(_units.to_canonical(value, unit or "degC", "degC", what=f"{p}: {key}")), key
    return None, None


def read_shift_table(path, *, encoding: str | None = None, reference_temperature: float | None = None,
                     log: bool | None = None, temperature_resolution: float | None = None) -> xr.Dataset:
    """Read tabulated shift factors (Eplexor ``Shiftlist`` sheet, pyvisco CSV, lab tables).

    Parameters
    ----------
    path : str or path-like
        An Eplexor master-curve ``.xls`` (sheet ``Shiftlist``) or a text table with a
        temperature column and a shift column: ``log_aT`` (also ``log10 aT``,
        ``log(aT)``) or linear ``aT``.  Units row, ``#`` comment header and a preamble
        (e.g. ``Tref: 40 °C``) are optional; T in degC unless stated.
    encoding : str, optional
        Text encoding; detected when omitted.
    reference_temperature : float, optional
        [degC] Overrides the file.  Without it: the file's statement (Shiftlist, a
        preamble line), else the temperature where aT = 1 (a row with log aT = 0, else
        interpolated between the rows around it), noted in
        ``attrs['reference_temperature_source']``.
    log : bool, optional
        True: the shift column holds log10 aT; False: linear aT.  Default: from the
        column name (``log...`` is log10, ``aT`` is linear).
    temperature_resolution : float, optional
        [K] Round the tabulated (measured) temperatures to this step for the
        ``temperature`` coordinate, keeping the raw ones as ``measured_temperature``
        (default: 2.5 K for Eplexor sheets, none for text).

    Returns
    -------
    xarray.Dataset
        ``log_aT`` over ascending ``temperature`` [degC]; attrs ``reference_temperature``
        [degC] and, when the file has a WLF fit, ``wlf_C1`` [1] and ``wlf_C2`` [K]
        (Ferry convention log a_T = -C1 (T - Tr)/(C2 + T - Tr), THEORY.md §3.2).
        Reduced frequency is a_T * f (a_T > 1 below the reference temperature).
    """
    p = _files.check_path(path)
    attrs: dict = {}
    if _files.read_bytes(p)[:4] == b"\xd0\xcf\x11\xe0" or p.suffix.lower() == ".xls":
        temps, log_at, attrs = _eplexor_shiftlist(p)
        res = 2.5 if temperature_resolution is None else temperature_resolution
        if "reference_temperature" in attrs:
            attrs["reference_temperature_source"] = "Shiftlist sheet"
    else:
        text, used = _encoding.read_text(p, encoding)
        tables: list = []
        names, unit_row, data = _table.parse_table(text, p, table_out=tables)
        table = tables[0]
        parsed = [_columns.parse_column(n) for n in names]
        keys = [k for k, _, _ in parsed]
        it = _find(keys, _ROLE_ALIASES["temperature"])
        ia = next((j for j, (k, _, lg) in enumerate(parsed) if k in _LOG_AT_KEYS
                   or (lg is not None and k in _AT_KEYS)), None)
        linear = False
        if ia is None:
            ia = _find(keys, _AT_KEYS)
            linear = ia is not None
        if it is None or ia is None:
            raise ReadError(f"{p}: needs a temperature column (T) and a shift column (log_aT, log10 aT or aT); "
                            f"found {names}. Name the columns in a header row (a '#' comment line works too).")
        if log is not None:
            linear = not log
        t_unit = (unit_row[it] if unit_row and unit_row[it] else None) or parsed[it][1] or "degC"
        try:
            temps = _units.to_canonical(data[:, it], t_unit, "degC", what=f"{p}: {names[it]}")
        except UnitError as exc:
            raise UnitError(f"{exc}{_encoding.encoding_hint(t_unit, used)}") from None
        raw = data[:, ia]
        if linear:
            bad = np.isfinite(raw) & (raw <= 0)
            if bad.any():
                raise ReadError(f"{p}: column {names[ia]!r} is read as linear aT but holds values <= 0 (rows "
                                f"{(np.flatnonzero(bad)[:5] + 1).tolist()}); if it holds log10 aT pass log=True.")
            with np.errstate(divide="ignore"):
                log_at = np.log10(raw)
            attrs["shift_column"] = f"{names[ia]} (linear aT, converted to log10)"
        else:
            log_at = raw / np.log(10) if parsed[ia][2] == "ln" else raw
            attrs["shift_column"] = f"{names[ia]} (log10 aT)" if parsed[ia][2] != "ln" else f"{names[ia]} (ln aT)"
        tref, key = _tref_from_meta(table.meta, p)
        if tref is not None:
            attrs["reference_temperature"] = tref
            attrs["reference_temperature_source"] = f"file preamble ({key})"
        attrs.update({f"meta_{k}": str(v) for k, v in table.meta.items()})
        for c in ("C1", "C2"):  # WLF constants stated in the preamble ('C1: 8.86', 'WLF C2 = 101.6 K')
            key = next((k for k in (c.lower(), f"wlf_{c.lower()}") if k in table.meta), None)
            value, unit = _columns.number_and_unit(table.meta[key]) if key else (None, None)
            if value is not None and (c == "C1" or unit in (None, "K", "degC", "°C")):
                attrs[f"wlf_{c}"] = float(value)
        if table.notes:
            attrs["reader_notes"] = "; ".join(table.notes)
        attrs["encoding"] = used
        res = temperature_resolution
    if reference_temperature is not None:
        attrs["reference_temperature"] = float(reference_temperature)
        attrs["reference_temperature_source"] = "argument reference_temperature"
    good = np.isfinite(temps) & np.isfinite(log_at)
    if not good.all():
        warnings.warn(f"{p}: {int((~good).sum())} row(s) without temperature or shift factor dropped.",
                      DataQualityWarning, stacklevel=2)
    temps, log_at = temps[good], log_at[good]
    if "reference_temperature" not in attrs:
        attrs["reference_temperature"], attrs["reference_temperature_source"] = _tref_from_shifts(p, temps, log_at)
    nominal = temps if not res else np.round(temps / res) * res
    order = np.argsort(nominal)
    nominal, temps, log_at = nominal[order], temps[order], log_at[order]
    _check_unique(nominal, p, "temperature")
    ds = xr.Dataset(
        {"log_aT": schema.set_attrs(xr.DataArray(log_at, dims="temperature"), "log_aT")},
        coords={"temperature": schema.set_attrs(xr.DataArray(nominal, dims="temperature"), "temperature")},
        attrs={"source_format": "eplexor" if "wlf_C1" in attrs or p.suffix.lower() == ".xls" else "csv", **attrs},
    )
    if res:
        ds["measured_temperature"] = schema.set_attrs(xr.DataArray(temps, dims="temperature"), "measured_temperature")
    schema.validate(ds, "shifts")
    return schema.add_provenance(ds, "read_shift_table", source=p, parameters={
        "reference_temperature": reference_temperature, "temperature_resolution": temperature_resolution,
        "encoding": encoding, "log": log})


def _tref_from_shifts(p, temps, log_at):
    """Reference temperature where log aT = 0: a row, else linear interpolation between neighbours."""
    zero = np.flatnonzero(np.abs(log_at) <= 1e-9)
    if zero.size == 1:
        return float(temps[zero[0]]), "row where aT = 1 (the file states no reference temperature)"
    if zero.size > 1:
        raise SchemaError(f"{p}: the reference temperature is not stated and {zero.size} rows have aT = 1 "
                          f"(T = {temps[zero].tolist()} degC); pass reference_temperature=<degC>.")
    order = np.argsort(temps)
    t, la = temps[order], log_at[order]
    cross = np.flatnonzero(np.sign(la[:-1]) * np.sign(la[1:]) < 0)
    if cross.size == 1 and np.all(np.diff(la) < 0):
        i = int(cross[0])
        tref = float(t[i] + (t[i + 1] - t[i]) * la[i] / (la[i] - la[i + 1]))
        warnings.warn(f"{p}: the reference temperature is not stated and no row has aT = 1; interpolated "
                      f"Tref = {tref:.4g} degC between {t[i]:g} and {t[i + 1]:g} degC. Pass reference_temperature= "
                      "if it is known.", DataQualityWarning, stacklevel=3)
        return tref, f"interpolated where aT = 1 between {t[i]:g} and {t[i + 1]:g} degC"
    raise SchemaError(f"{p}: the reference temperature is not stated and no row has aT = 1 (log aT = 0); "
                      "pass reference_temperature=<degC>.")


def read_master_curve(path, *, encoding: str | None = None, columns=None, units: dict | None = None,
                      reference_temperature: float | None = None, deformation: str | None = None,
                      shifts=None) -> xr.Dataset:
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

    Returns
    -------
    xarray.Dataset
        ``master_curve`` kind: moduli [Pa] over reduced ``frequency`` [Hz], attrs
        ``reference_temperature`` [degC] and ``deformation``.
    """
    p = _files.check_path(path)
    attrs: dict = {}
    logs: dict = {}
    if _files.read_bytes(p)[:4] == b"\xd0\xcf\x11\xe0" or p.suffix.lower() == ".xls":
        book = _open_xls(p)
        names, unit_row, data = _xls_table(p, book)
        if "Shiftlist" in book.sheet_names():
            _, _, attrs = _eplexor_shiftlist(p, book)
            if "reference_temperature" in attrs:
                attrs["reference_temperature_source"] = "Shiftlist sheet"
        attrs.update(_eplexor_header(book))
        cols = _dma_columns(p, names, require_temperature=False)
        unit_of = {role: unit_row[j] for role, j in cols.items()}
        used = None
    else:
        text, used = _encoding.read_text(p, encoding)
        tables: list = []
        names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables)
        table = tables[0]
        cols = _dma_columns(p, names, require_temperature=False)
        logs = _logs(names, cols)
        unit_of = {role: (unit_row[j] if unit_row else None) for role, j in cols.items()}
        tref, key = _tref_from_meta(table.meta, p)
        if tref is not None:
            attrs["reference_temperature"] = tref
            attrs["reference_temperature_source"] = f"file preamble ({key})"
        attrs.update({f"meta_{k}": str(v) for k, v in table.meta.items()})
        if table.notes:
            attrs["reader_notes"] = "; ".join(table.notes)
        attrs["encoding"] = used
    if reference_temperature is not None:
        attrs["reference_temperature"] = float(reference_temperature)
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
    ds = schema.master_curve(f[order], e1[order], e2[order], reference_temperature=attrs.pop("reference_temperature"),
                             deformation=deformation, attrs={"source_format": "eplexor" if p.suffix.lower() == ".xls" else "csv", **attrs})
    return schema.add_provenance(ds, "read_master_curve", source=p, parameters={
        "reference_temperature": reference_temperature, "units": units, "deformation": requested,
        "encoding": encoding, "columns": None if columns is None else list(columns),
        "shifts": None if shifts is None or isinstance(shifts, xr.Dataset) else str(shifts)})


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


# --------------------------------------------------------------------------
# format parsers -> list of blocks {temperature, frequency, storage, loss, measured}
# (already in canonical units: degC, Hz, Pa)
# --------------------------------------------------------------------------

def _trios_blocks(p, text, resolution):
    lines = text.split("\n")
    meta = {"source_format": "trios", "instrument": "TA Instruments TRIOS export"}
    for ln in lines:
        if ln.startswith("[Step]"):
            break
        key, _, value = ln.partition("\t")
        if key in ("Instrument type", "Trios version", "Run date", "Name", "Company name") and value.strip():
            meta.setdefault("trios_" + key.lower().replace(" ", "_"), value.strip())
    starts = [i for i, ln in enumerate(lines) if ln.strip() == "[Step]"]
    if not starts:
        raise ReadError(f"{p}: no [Step] block found; this is not a TRIOS multi-step text export "
                        "(export 'LIMS text' with all steps, or pass format='csv').")
    instrument = meta.get("trios_instrument_type", "")
    meta["deformation"] = "tensile" if re.search(r"RSA|DMA", instrument, re.I) else "shear"
    blocks, skipped = [], []
    for k, s in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(lines)
        block = _trios_step(p, lines[s + 1:end], s + 1, resolution)
        if block is None:
            skipped.append(k)
        else:
            blocks.append(block)
    if not blocks:
        raise ReadError(f"{p}: none of the {len(starts)} [Step] blocks has storage and loss modulus columns.")
    if skipped:
        meta["skipped_steps"] = json.dumps(skipped)
    return blocks, meta


def _trios_step(p, lines, line0, resolution):
    info, var_row, unit_row, rows = {}, None, None, []
    for i, ln in enumerate(lines):
        cells = ln.split("\t")
        key = cells[0].strip()
        if key == "Variables":
            var_row = [c.strip() for c in cells[1:]]
        elif key == "Units":
            unit_row = [c.strip() for c in cells[1:]]
        elif key == "Data point":
            rows.append((line0 + i + 1, cells[1:]))
        elif key:
            info[key] = "\t".join(cells[1:]).strip()
    name = info.get("Step name", "")
    if var_row is None:
        return None
    if unit_row is None:
        raise UnitError(f"{p}: [Step] at line {line0} ({name!r}) has a Variables row but no Units row; "
                        "re-export with units.")
    need = {"storage_modulus": "Storage modulus", "loss_modulus": "Loss modulus", "measured": "Temperature"}
    idx = {}
    for role, col in need.items():
        if col not in var_row:
            return None
        idx[role] = var_row.index(col)
    if "Frequency" in var_row:
        idx["frequency"] = var_row.index("Frequency")
    elif "Angular frequency" in var_row:
        idx["frequency"] = var_row.index("Angular frequency")
    else:
        return None
    if not rows:
        return None
    short = [lineno for lineno, cells in rows if len(cells) < len(var_row)]
    expected = info.get("Number of points", "")
    vals = {}
    for role, j in idx.items():
        col = np.full(len(rows), np.nan)
        for r, (lineno, cells) in enumerate(rows):
            cell = cells[j].strip() if j < len(cells) else ""
            try:
                col[r] = _table.to_float(cell)
            except ValueError:
                raise ReadError(f"{p}: line {lineno}, column {var_row[j]!r}: {cell!r} is not a number.") from None
        unit = unit_row[j] if j < len(unit_row) else ""
        canon = {"frequency": "Hz", "measured": "degC"}.get(role, "Pa")
        if unit == "":
            raise UnitError(f"{p}: step {name!r}: column {var_row[j]!r} has an empty unit; expected a unit like {canon!r}.")
        vals[role] = _units.to_canonical(col, unit, canon, what=f"{p}: {var_row[j]!r}")
    no_f = ~np.isfinite(vals["frequency"])
    if short or no_f.any() or (expected.isdigit() and int(expected) != len(rows)):
        warnings.warn(
            f"{p}: step {name!r}: {len(rows)} data rows for {expected or '?'} announced points"
            + (f"; row(s) at line(s) {short[:3]} have missing cells (read as NaN)" if short else "")
            + (f"; {int(no_f.sum())} row(s) without a frequency left out" if no_f.any() else "")
            + "; the file looks truncated.", DataQualityWarning, stacklevel=5)
        vals = {k: v[~no_f] for k, v in vals.items()}
        if not vals["frequency"].size:
            return None
    m = re.search(r"\(\s*([-+]?\d+(?:\.\d+)?)\s*(°\s*C|degC|C|K)\s*\)", name)
    if m:
        nominal = float(m.group(1))
        if m.group(2) == "K":
            nominal = float(_units.convert(nominal, "K", "degC"))
    else:
        if not np.isfinite(vals["measured"]).any():
            raise ReadError(f"{p}: step {name!r} (line {line0}) states no temperature in its name and has no "
                            "measured temperature; cannot place the isotherm.")
        nominal = _round(np.nanmean(vals["measured"]), resolution or 1.0)
    return {"temperature": nominal, "frequency": vals["frequency"], "storage": vals["storage_modulus"],
            "loss": vals["loss_modulus"], "measured": vals["measured"], "label": name or f"step at line {line0}"}


def _open_xls(p):
    import xlrd

    import io

    raw = _files.read_bytes(p)
    log = io.StringIO()  # xlrd prints its complaints to stdout by default
    try:
        return xlrd.open_workbook(file_contents=raw, logfile=log)
    except Exception as exc:  # xlrd raises XLRDError, struct.error, AssertionError on corrupt input
        said = " ".join(log.getvalue().split())[:200]
        raise ReadError(f"{p}: cannot be read as an Excel .xls workbook ({type(exc).__name__}: {exc}"
                        + (f"; xlrd: {said}" if said else "") + "); the file is truncated or not an Eplexor "
                        "export.") from None


def _xls_table(p, book, sheet="Exported Data"):
    if sheet not in book.sheet_names():
        raise ReadError(f"{p}: no sheet {sheet!r} (sheets: {book.sheet_names()}); not an Eplexor export.")
    sh = book.sheet_by_name(sheet)
    if sh.nrows < 3:
        raise ReadError(f"{p}: sheet {sheet!r} has {sh.nrows} row(s); expected names, units and data rows.")
    names = [str(c).strip() for c in sh.row_values(0)]
    unit_row = [str(c).strip() for c in sh.row_values(1)]
    data = np.full((sh.nrows - 2, len(names)), np.nan)
    for i in range(2, sh.nrows):
        for j, v in enumerate(sh.row_values(i)[: len(names)]):
            if isinstance(v, (int, float)):
                data[i - 2, j] = v
            else:
                try:
                    data[i - 2, j] = _table.to_float(str(v))
                except ValueError:
                    pass  # text cells in non-numeric columns
    return names, unit_row, data


def _eplexor_header(book) -> dict:
    out = {"instrument": "Eplexor"}
    if "Data header" not in book.sheet_names():
        return out
    sh = book.sheet_by_name("Data header")
    for i in range(sh.nrows):
        row = [str(c).strip() for c in sh.row_values(i)]
        key = row[0]
        if key == "Measurement type:" and len(row) > 1:
            out["measurement_type"] = row[1]
        elif key == "Date / Time:" and len(row) > 1:
            out["measurement_date"] = row[1]
        elif key.startswith("Material / Remark:"):
            out["material"] = key.split(":", 1)[1].strip()
        elif key == "Operator Name:" and len(row) > 1:
            out["software"] = row[1]
    return out


def _eplexor_blocks(p, resolution):
    book = _open_xls(p)
    if "Shiftlist" in book.sheet_names():
        raise ReadError(f"{p}: is an Eplexor master-curve workbook (it has a Shiftlist sheet); "
                        "read it with fricxr.io.read_master_curve (and read_shift_table for its shifts).")
    names, unit_row, data = _xls_table(p, book)
    cols = _dma_columns(p, names)
    unit_of = {role: unit_row[j] for role, j in cols.items()}
    meta = {"source_format": "eplexor", **_eplexor_header(book),
            "deformation": _deformation_from_names([names[cols["storage_modulus"]]])}
    f, e1, e2, temp = _converted(p, names, cols, unit_of, None, data)
    keep = ~(np.isnan(f) & np.isnan(temp) & np.isnan(e1))
    f, e1, e2, temp = f[keep], e1[keep], e2[keep], temp[keep]
    _check_coords_finite(p, f, temp)
    # a new isotherm starts where the sweep frequency drops back
    block = np.cumsum(np.r_[0, np.diff(f) < 0])
    res = 2.5 if resolution is None else resolution
    blocks = []
    for b in np.unique(block):
        sel = block == b
        blocks.append({"temperature": _round(np.mean(temp[sel]), res), "frequency": f[sel], "storage": e1[sel],
                       "loss": e2[sel], "measured": temp[sel], "label": f"block {b} (rows {np.flatnonzero(sel)[0] + 3}-"
                                                                         f"{np.flatnonzero(sel)[-1] + 3})"})
    meta["temperature_resolution"] = res
    return blocks, meta


def _csv_blocks(p, text, units, resolution, fmt, columns=None, used=None):
    tables: list = []
    names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables)
    cols = _dma_columns(p, names)
    logs = _logs(names, cols)
    unit_of = {role: (unit_row[j] if unit_row else None) for role, j in cols.items()}
    meta = {"source_format": fmt, "deformation": _deformation_from_names([names[cols["storage_modulus"]]])}
    meta.update({f"meta_{k}": str(v) for k, v in tables[0].meta.items()})
    if tables[0].notes:
        meta["reader_notes"] = "; ".join(tables[0].notes)
    f, e1, e2, temp = _converted(p, names, cols, unit_of, units, data, logs, used)
    measured = temp
    if "measured_temperature" in cols:
        measured = _units.to_canonical(data[:, cols["measured_temperature"]],
                                       _columns.resolve_unit(names[cols["measured_temperature"]], "temperature",
                                                      unit_of["measured_temperature"], units, p, "degC"),
                                       "degC", what="measured_temperature")
    _check_coords_finite(p, f, temp)
    blocks = []
    if "block" in cols:
        ids = data[:, cols["block"]]
        res = 2.5 if resolution is None else resolution
        groups = [(ids == b, None) for b in _unique_in_order(ids)]
    else:
        res = resolution
        key = temp if not res else np.round(temp / res) * res
        groups = [(key == t, t) for t in _unique_in_order(key)]
    for sel, t in groups:
        nominal = t if t is not None else _round(np.mean(temp[sel]), res)
        blocks.append({"temperature": float(nominal), "frequency": f[sel], "storage": e1[sel], "loss": e2[sel],
                       "measured": measured[sel], "label": f"isotherm {nominal:g} degC"})
    if res:
        meta["temperature_resolution"] = res
    return blocks, meta


# --------------------------------------------------------------------------
# shared pieces
# --------------------------------------------------------------------------

def _find(keys, aliases):
    for a in aliases:
        if a in keys:
            return keys.index(a)
    return None


def _logs(names, cols):
    """{role: 'log10' | 'ln'} for the columns whose names say they hold logarithms."""
    return {role: _columns.parse_column(names[j])[2] for role, j in cols.items() if _columns.parse_column(names[j])[2]}


def _dma_columns(p, names, require_temperature=True):
    keys = [_columns.parse_column(n)[0] for n in names]
    cols = {}
    for role in ("temperature", "measured_temperature", "frequency", "omega", "storage_modulus", "loss_modulus", "block"):
        j = _find(keys, _ROLE_ALIASES[role])
        if j is not None:
            cols[role] = j
    if "frequency" not in cols and "omega" in cols:
        cols["frequency"] = cols.pop("omega")
    cols.pop("omega", None)
    missing = [r for r in ("frequency", "storage_modulus", "loss_modulus") + (("temperature",) if require_temperature else ())
               if r not in cols]
    if missing == ["temperature"]:
        raise ReadError(f"{p}: no temperature column among {names}; a sweep needs one. If this is a master curve "
                        "over reduced frequency, read it with fricxr.io.read_master_curve.")
    if missing:
        raise ReadError(
            f"{p}: cannot find the column(s) {missing} among {names}. Name them temperature, frequency, "
            "storage_modulus, loss_modulus (or T, f, E'/G', E''/G''), with a units row below the header.")
    return cols


def _deformation_from_names(names):
    for n in names:
        n = str(n).strip().lower()
        if n.startswith("e"):
            return "tensile"
        if n.startswith("g"):
            return "shear"
    return None


def _converted(p, names, cols, unit_of, given, data, logs=None, used=None):
    logs = logs or {}
    given = dict(given or {})
    if "modulus" in given:
        given.setdefault("storage_modulus", given["modulus"])
        given.setdefault("loss_modulus", given["modulus"])
    out = []
    for role, canon in (("frequency", "Hz"), ("storage_modulus", "Pa"), ("loss_modulus", "Pa"), ("temperature", "degC")):
        if role not in cols:
            out.append(None)
            continue
        j = cols[role]
        file_unit = unit_of.get(role) or _columns.parse_column(names[j])[1]
        try:
            unit = _columns.resolve_unit(names[j], role, file_unit, given, p, canon)
        except UnitError as exc:
            raise UnitError(f"{exc}{_encoding.encoding_hint(file_unit, used)}") from None
        values = _columns.unlog(data[:, j], logs.get(role))
        out.append(_units.to_canonical(values, unit, canon, what=f"{p}: column {names[j]!r}"))
    return out


def _check_coords_finite(p, f, temp):
    for what, v in (("frequency", f), ("temperature", temp)):
        bad = ~np.isfinite(v)
        if bad.any():
            rows = (np.flatnonzero(bad)[:5] + 1).tolist()
            raise ReadError(f"{p}: {what} is missing (NaN/inf) in data row(s) {rows}; fix or delete those rows.")
        if what == "frequency" and np.any(v <= 0):
            rows = (np.flatnonzero(v <= 0)[:5] + 1).tolist()
            raise ReadError(f"{p}: frequency <= 0 in data row(s) {rows}; frequencies must be positive.")


def _unique_in_order(a):
    _, idx = np.unique(a, return_index=True)
    return a[np.sort(idx)]


def _round(value, resolution):
    if not resolution:
        return float(value)
    return float(np.round(value / resolution) * resolution)


def _check_unique(values, p, what):
    d = np.diff(np.sort(values))
    if np.any(d == 0):
        dup = np.unique(np.sort(values)[1:][d == 0])
        raise SchemaError(f"{p}: duplicated {what} values {dup[:5].tolist()}; remove or average the repeated rows.")


def _frequency_grid(blocks, rtol=2e-3):
    """Common nominal frequency grid: cluster all frequencies within a relative tolerance."""
    allf = np.sort(np.concatenate([b["frequency"] for b in blocks]))
    edges = np.r_[0, np.flatnonzero(np.diff(np.log(allf)) > np.log1p(rtol)) + 1, allf.size]
    return np.array([np.median(allf[a:b]) for a, b in zip(edges[:-1], edges[1:])])


def _mask_moduli(p, e1, e2, temps, freqs):
    """NaN-mask negative or infinite moduli with a DataQualityWarning; return a record of them."""
    masked = []
    e1, e2 = np.array(e1, float), np.array(e2, float)
    for name, arr in (("storage_modulus", e1), ("loss_modulus", e2)):
        bad = np.isinf(arr) | (arr < 0)
        for idx in zip(*np.nonzero(bad)):
            rec = {"variable": name, "value": float(arr[idx]) if np.isfinite(arr[idx]) else str(arr[idx]),
                   "reason": "negative" if np.isfinite(arr[idx]) else "infinite"}
            if temps is not None:
                rec["temperature"] = float(temps[idx[0]])
                rec["frequency"] = float(freqs[idx[-1]])
            else:
                rec["frequency"] = float(freqs[idx[0]])
            masked.append(rec)
        arr[bad] = np.nan
    if masked:
        where = "; ".join(
            f"{m['variable']} = {m['value']} at " + (f"T = {m['temperature']:g} degC, " if "temperature" in m else "")
            + f"f = {m['frequency']:.4g} Hz" for m in masked[:5])
        warnings.warn(f"{p}: {len(masked)} point(s) masked to NaN ({where}); "
                      "a modulus must be finite and >= 0. The values are kept in attrs['masked_points'].",
                      DataQualityWarning, stacklevel=4)
    return e1, e2, masked


def _assemble(p, blocks, meta):
    temps = np.array([b["temperature"] for b in blocks], float)
    if np.unique(temps).size != temps.size:
        vals, counts = np.unique(temps, return_counts=True)
        dup = vals[counts > 1]
        labels = [b["label"] for b in blocks if b["temperature"] in dup][:4]
        raise SchemaError(
            f"{p}: duplicated isotherm temperature(s) {dup.tolist()} degC ({labels}). Remove the repeated sweep, "
            "or pass temperature_resolution= (smaller step) so that the isotherms get distinct nominal temperatures.")
    grid = _frequency_grid(blocks)
    nT, nf = temps.size, grid.size
    e1, e2, tm = (np.full((nT, nf), np.nan) for _ in range(3))
    unsorted = []
    for i, b in enumerate(blocks):
        f = b["frequency"]
        j = np.abs(np.log(f)[:, None] - np.log(grid)[None, :]).argmin(axis=1)
        if np.unique(j).size != j.size:
            sj = np.sort(j)
            jj = sj[1:][np.diff(sj) == 0]
            raise SchemaError(f"{p}: {b['label']} (T = {b['temperature']:g} degC) has the frequency "
                              f"{grid[jj[0]]:.4g} Hz more than once; remove the repeated row.")
        d = np.diff(f)
        if f.size > 2 and not (np.all(d > 0) or np.all(d < 0)):
            unsorted.append(b["temperature"])
        e1[i, j], e2[i, j], tm[i, j] = b["storage"], b["loss"], b["measured"]
    if unsorted:
        warnings.warn(f"{p}: the frequency is not monotonic within the isotherm(s) {unsorted[:5]} degC; "
                      "the points were sorted onto the common frequency grid (none dropped).",
                      DataQualityWarning, stacklevel=3)
    order = np.argsort(temps)
    temps, e1, e2, tm = temps[order], e1[order], e2[order], tm[order]
    e1, e2, masked = _mask_moduli(p, e1, e2, temps, grid)
    attrs = {k: v for k, v in meta.items() if k != "deformation" and v is not None}
    if masked:
        attrs["masked_points"] = json.dumps(masked)
    ds = schema.dma_sweep(temps, grid, e1, e2, deformation=meta["deformation"], attrs=attrs)
    ds["measured_temperature"] = (("temperature", "frequency"), tm,
                                  {"units": "degC", "long_name": schema.VARIABLES["measured_temperature"][1]})
    return ds


__all__ = ["read_dma", "read_shift_table", "read_master_curve", "detect_dma_format", "FORMATS"]


def _eplexor_shiftlist(p, book=None):
    """Temperatures [degC], log aT and attrs (reference temperature, WLF C1/C2) of a Shiftlist sheet."""
    book = book or _open_xls(p)
    if "Shiftlist" not in book.sheet_names():
        raise ReadError(f"{p}: no 'Shiftlist' sheet (sheets: {book.sheet_names()}); only Eplexor master-curve "
                        "workbooks carry shift factors.")
    sh = book.sheet_by_name("Shiftlist")
    attrs, temps, shifts = {}, [], []
    for i in range(sh.nrows):
        row = sh.row_values(i)
        key = str(row[0]).strip()
        if key.lower().startswith("ref"):
            m = re.match(r"\s*([-+]?\d+(?:\.\d+)?)\s*(.*)", str(row[1]))
            if not m:
                raise ReadError(f"{p}: Shiftlist row {i + 1}: cannot read the reference temperature {row[1]!r}.")
            unit = m.group(2).strip() or "degC"
            attrs["reference_temperature"] = float(_units.to_canonical(float(m.group(1)), unit, "degC",
                                                                       what=f"{p}: Ref.Temp."))
        elif key.upper() == "WLF":
            for cell in row[1:]:
                m = re.match(r"\s*(C[12])\s*:\s*([-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)", str(cell))
                if m:
                    attrs[f"wlf_{m.group(1)}"] = float(m.group(2))
        elif isinstance(row[0], float) and isinstance(row[1], float):
            temps.append(row[0])
            shifts.append(row[1])
    if not temps:
        raise ReadError(f"{p}: the Shiftlist sheet has no rows of temperature and shift.")
    if "wlf_C1" in attrs:
        attrs["wlf_reference_temperature"] = attrs.get("reference_temperature", np.nan)
        attrs["wlf_convention"] = "log10 aT = -C1 (T - Tr) / (C2 + T - Tr), C2 in K"
    return np.array(temps, float), np.array(shifts, float), attrs
