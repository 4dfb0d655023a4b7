"""Reader of shift-factor tables (log aT or aT over temperature, reference temperature from the
preamble or the data).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _files, _table
from ._eplexor import _eplexor_shiftlist
from ._sweep import _ROLE_ALIASES, _check_unique, _find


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


def _tref_argument(value, reader: str) -> float:
    """A ``reference_temperature=`` argument [degC] as a float: one finite number above absolute zero."""
    if isinstance(value, (str, bytes, bool)) or np.ndim(value) != 0:
        raise SchemaError(f"{reader}: reference_temperature = {value!r} is not one number; give the reference "
                          "temperature in degC as a float (e.g. reference_temperature=40.0).")
    if isinstance(value, xr.DataArray) and value.attrs.get("units"):
        value = _units.to_canonical(float(value), value.attrs["units"], "degC", what=f"{reader}: reference_temperature")
    return float(schema.check_parameter("reference_temperature", value, what=reader))


def read_shift_table(path, *, encoding: str | None = None, reference_temperature: float | None = None,
                     log: bool | None = None, temperature_resolution: float | None = None, options=None,
                     **layout) -> xr.Dataset:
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

    Examples
    --------
    >>> import fricxr
    >>> shifts = fricxr.io.read_shift_table(fricxr.datasets.path("lab_shifts"))   # linear a_T column
    >>> shifts.sizes["temperature"], shifts.attrs["reference_temperature"]      # T_ref where a_T = 1
    (12, 40.0)
    """
    _columns.check_resolution_arg(temperature_resolution, "read_shift_table")
    from . import _workbook, detect
    from .options import ReadOptions

    o = ReadOptions.of("read_shift_table", options, **layout)
    p = _files.check_path(path)
    det = detect.sniff(p, "shifts", o.format)
    attrs: dict = {}
    sheet = used = None
    if det.container == "xls" and o.sheet is None and {"Shiftlist", "Exported Data"} & set(
            _workbook.sheet_names(p, "xls")):
        temps, log_at, attrs = _eplexor_shiftlist(p)
        res = 2.5 if temperature_resolution is None else temperature_resolution
        if "reference_temperature" in attrs:
            attrs["reference_temperature_source"] = "Shiftlist sheet"
    else:
        text, used = detect.read_text(det, encoding, o.sheet)
        if det.container in ("xlsx", "xls"):
            sheet, used = used, None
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
        cold = np.isfinite(temps) & (temps <= -273.15)
        if cold.any():
            raise ReadError(f"{p}: temperature at or below absolute zero (-273.15 degC) in row(s) "
                            f"{(np.flatnonzero(cold)[:5] + 1).tolist()}; check the temperature column and its unit "
                            "(a kelvin column needs 'K' in its name or units row).")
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
        attrs.update(table.attrs())
        for c in ("C1", "C2"):  # WLF constants stated in the preamble ('C1: 8.86', 'WLF C2 = 101.6 K')
            key = next((k for k in (c.lower(), f"wlf_{c.lower()}") if k in table.meta), None)
            value, unit = _columns.number_and_unit(table.meta[key]) if key else (None, None)
            if value is not None and (c == "C1" or unit in (None, "K", "degC", "°C")):
                attrs[f"wlf_{c}"] = float(value)
        attrs["encoding"] = used
        res = temperature_resolution
    if reference_temperature is not None:
        attrs["reference_temperature"] = _tref_argument(reference_temperature, "read_shift_table")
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
        attrs={"source_format": "eplexor" if p.suffix.lower() == ".xls" else "csv", **attrs},
    )
    if res:
        ds["measured_temperature"] = schema.set_attrs(xr.DataArray(temps, dims="temperature"), "measured_temperature")
    schema.validate(ds, "shifts")
    ds = schema.add_provenance(ds, "io.read_shift_table", source=p, parameters={
        "reference_temperature": reference_temperature, "temperature_resolution": temperature_resolution,
        "encoding": encoding, "log": log, **o.given()})
    return detect.record(ds, det, layout="shift table", encoding=used, sheet=sheet)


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
