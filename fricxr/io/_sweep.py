"""DMA columns and sweeps: column roles and aliases, unit conversion, the plain/long CSV layout and the
assembly of temperature blocks into one sweep Dataset.
"""

from __future__ import annotations

import json
import re
import warnings

import numpy as np

from .. import constructors, schema
from .. import units as _units
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _table


# column-name aliases (normalised with _columns.normalise_name)
_ROLE_ALIASES = {
    "temperature": ("temperature", "temp", "t", "nominal_temperature", "t_nominal"),
    # set (programmed) temperature: GABO/Eplexor ASCII 'Ts' (German 'T soll', the set point), TRIOS-like names
    "set_temperature": ("ts", "t_set", "t_soll", "tsoll", "set_temperature", "temperature_set", "setpoint",
                        "set_point", "t_setpoint", "temperature_setpoint", "nominal_temperature", "t_nominal"),
    # measured temperature: GABO/Eplexor ASCII 'Tr' ('T real', the sensor's reading), sample temperature
    "measured_temperature": ("measured_temperature", "t_measured", "temperature_measured", "tr", "t_real", "t_ist",
                             "t_sample", "sample_temperature", "t_actual", "actual_temperature"),
    "frequency": ("frequency", "freq", "f"),
    "omega": ("omega", "angular_frequency", "w", "angular_freq", "ω"),
    "storage_modulus": ("storage_modulus", "storage", "e'", "g'", "e_stor", "g_stor", "e_storage", "g_storage",
                        "e1", "g1", "e_prime", "g_prime", "re_e", "re_g", "ree", "reg", "e_re", "e_real", "real_e",
                        "g_real", "storage_modulus_e'", "storage_modulus_g'"),
    "loss_modulus": ("loss_modulus", "loss", "e''", "g''", 'e"', 'g"', "im_e", "im_g", "ime", "img", "e_im",
                     "e_imag", "imag_e", "g_imag", "loss_modulus_e''", "loss_modulus_g''", "e_loss", "g_loss", "e2", "g2", "e_double_prime",
                     "g_double_prime"),
    "block": ("set", "block", "step", "isotherm", "segment"),
}


def _csv_blocks(p, text, units, resolution, fmt, columns=None, used=None):
    tables: list = []
    first = None
    try:
        names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables)
    except ReadError as exc:
        first = exc
        try:        # rows with text labels (an action or step name): those columns are left out
            names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables, mixed=True)
        except ReadError:
            raise first from None
    cols = _dma_columns(p, names, unit_row=unit_row)
    if first is not None and set(cols.values()) & tables[-1]._text_columns():
        raise first         # a column the sweep needs holds no number: the strict reading's error says why
    logs = _logs(names, cols)
    unit_of = {role: (unit_row[j] if unit_row else None) for role, j in cols.items()}
    meta = {"source_format": fmt, "deformation": _deformation_from_names([names[cols["storage_modulus"]]])}
    meta.update(tables[0].attrs())
    f, e1, e2, temp = _converted(p, names, cols, unit_of, units, data, logs, used)
    measured = temp
    if "measured_temperature" in cols and cols["measured_temperature"] != cols["temperature"]:
        measured = _units.to_canonical(data[:, cols["measured_temperature"]],
                                       _columns.resolve_unit(names[cols["measured_temperature"]], "temperature",
                                                      unit_of["measured_temperature"], units, p, "degC"),
                                       "degC", what="measured_temperature")
    _check_coords_finite(p, f, temp)
    if measured is not temp and _looks_swapped(temp, measured):
        temp, measured = measured, temp
        meta["reader_notes"] = "; ".join(filter(None, [meta.get("reader_notes"), (
            f"{names[cols['temperature']]!r} varies from row to row and {names[cols['measured_temperature']]!r} "
            "does not: the latter was taken as the set temperature")]))
    blocks = []
    if "block" in cols:
        ids = data[:, cols["block"]]
        res = 2.5 if resolution is None else resolution
        groups = [(ids == b, None) for b in _unique_in_order(ids)]
    else:
        res = resolution
        key = temp if not res else np.round(temp / res) * res
        groups = [(key == t, t) for t in _unique_in_order(key)]
        sweeps = np.cumsum(np.r_[0, np.diff(f) < 0])          # a new sweep starts where the frequency drops back
        split = [np.unique(temp[sweeps == b]).size > 1 for b in np.unique(sweeps)]
        spread = max(float(np.ptp(temp[sweeps == b])) for b in np.unique(sweeps))
        if resolution is None and any(split) and spread < 3.0:
            # measured temperatures (changing within a sweep, by less than 3 K) with repeated frequency sweeps:
            # one isotherm per sweep, named by its mean temperature rounded to 0.5 K
            res = 0.5
            groups = [(sweeps == b, None) for b in np.unique(sweeps)]
            meta["reader_notes"] = "; ".join(filter(None, [meta.get("reader_notes"), (
                f"the temperature differs from row to row: one isotherm per frequency sweep ({len(groups)} in all), "
                "each at its mean temperature rounded to 0.5 K (pass temperature_resolution= to "
                "group by temperature instead)")]))
    for sel, t in groups:
        nominal = t if t is not None else _round(np.mean(temp[sel]), res)
        blocks.append({"temperature": float(nominal), "frequency": f[sel], "storage": e1[sel], "loss": e2[sel],
                       "measured": measured[sel], "label": f"isotherm {nominal:g} degC"})
    if res:
        meta["temperature_resolution"] = res
    return blocks, meta


def _looks_swapped(set_t, measured):
    """True when the 'set' column changes from row to row while the 'measured' one holds a few steps."""
    n = set_t.size
    distinct = lambda v: np.unique(np.round(v[np.isfinite(v)], 2)).size  # noqa: E731
    return n >= 4 and distinct(set_t) > distinct(measured) and distinct(measured) <= max(1, n // 4)


#: [K] a measured temperature farther than this from its isotherm's set temperature is flagged
TEMPERATURE_MISMATCH = 2.0


def _temperature_mismatch(p, blocks, attrs):
    """Warn (and record in attrs) where the measured temperature is more than 2 K from the set temperature."""
    worst = {}
    for b in blocks:
        m = np.asarray(b["measured"], float)
        if m.size and np.isfinite(m).any():
            d = float(np.nanmax(np.abs(m - b["temperature"])))
            if d > TEMPERATURE_MISMATCH:
                worst[b["label"]] = round(d, 3)
    attrs["flag_temperature_mismatch"] = int(bool(worst))
    if worst:
        attrs["temperature_mismatch"] = json.dumps(worst)
        listed = "; ".join(f"{k}: {v:g} K" for k, v in list(worst.items())[:5])
        warnings.warn(f"{p}: the measured temperature is more than {TEMPERATURE_MISMATCH:g} K away from the set "
                      f"temperature in {len(worst)} isotherm(s) ({listed}); the isotherms are placed at the set "
                      "temperature, the measured one is kept in 'measured_temperature'. Check the sample's "
                      "thermocouple or the equilibration time. Recorded in attrs['temperature_mismatch'].",
                      DataQualityWarning, stacklevel=4)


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


#: names of time columns: never a temperature (lower-case 't' is time in DMA exports, 'T' temperature)
_TIME_NAMES = ("time", "zeit", "elapsed_time", "step_time", "time_elapsed", "test_time")
#: the dimension a role's unit must have (a column whose stated unit has another dimension is not that role)
_ROLE_DIMENSION = {"temperature": "temperature", "set_temperature": "temperature",
                   "measured_temperature": "temperature", "frequency": "frequency", "omega": "frequency",
                   "storage_modulus": "pressure", "loss_modulus": "pressure"}


def _dimension(unit):
    if unit in (None, ""):
        return None
    try:
        found = _units._lookup(unit)
    except UnitError:
        return None
    return found[0] if found is not None else None


def _fits(role, d, dim):
    """Whether a described column can hold ``role`` (its unit's dimension, the case of one-letter names)."""
    want = _ROLE_DIMENSION.get(role)
    if want is not None and dim is not None and dim != want and len(d.key) <= 2:
        return False            # a short name ('t', 'f', 'Ts') whose unit is of another kind is another quantity
    if role in ("temperature", "set_temperature", "measured_temperature"):
        if d.key in _TIME_NAMES or dim == "time":
            return False
        if d.key == "t" and d.bare != "T" and dim != "temperature":
            return False        # 't' is time unless its unit says temperature
    if role == "frequency" and d.key == "f" and d.bare == "F" and dim != "frequency":
        return False            # 'F' is force
    return True


def _dma_columns(p, names, require_temperature=True, unit_row=None):
    """Column index of each role found among ``names`` (units from ``unit_row`` or the names decide ties).

    A set-temperature column (``Ts``, ``T_set``) is the isotherm temperature and a
    measured one (``Tr``, ``T_measured``) becomes ``measured_temperature``; time
    columns (``t``, ``time``) are never taken for a temperature, nor ``F`` (force)
    for the frequency.
    """
    described = [_columns.describe_column(n) for n in names]
    dims = [_dimension((unit_row[j] if unit_row and j < len(unit_row) and unit_row[j] else None) or d.unit)
            for j, d in enumerate(described)]
    keys = [d.key for d in described]
    firsts = [k.split("_")[0] for k in keys]
    cols, taken = {}, set()
    for role in ("set_temperature", "temperature", "measured_temperature", "frequency", "omega", "storage_modulus",
                 "loss_modulus", "block"):
        for alias in _ROLE_ALIASES[role]:
            j = next((j for j, k in enumerate(keys) if k == alias and j not in taken
                      and _fits(role, described[j], dims[j])), None)
            if j is not None:
                cols[role] = j
                taken.add(j)
                break
    words = {"storage_modulus": ("storage modulus", "elastic component", "elastic modulus"),
             "loss_modulus": ("loss modulus", "viscous component", "viscous modulus")}
    for role in ("storage_modulus", "loss_modulus"):
        if role not in cols:        # "E' Storage Modulus (MPa)": the symbol leads the name; or the words say it
            j = next((j for j, k in enumerate(firsts) if k in _ROLE_ALIASES[role] and j not in taken
                      and _fits(role, described[j], dims[j])), None)
            if j is None:
                j = next((j for j, n in enumerate(names) if j not in taken and not re.search(r"(?i)tan|factor", n)
                          and any(w in " ".join(str(n).lower().split()) for w in words[role])), None)
            if j is not None:
                cols[role] = j
                taken.add(j)
    if "set_temperature" in cols:
        if "temperature" in cols and "measured_temperature" not in cols:
            cols["measured_temperature"] = cols["temperature"]
        cols["temperature"] = cols.pop("set_temperature")
    if "temperature" not in cols and "measured_temperature" in cols:
        cols["temperature"] = cols["measured_temperature"]      # only a measured temperature: it names the isotherm
    if "frequency" not in cols and "omega" in cols:
        cols["frequency"] = cols.pop("omega")
    cols.pop("omega", None)
    missing = [r for r in ("frequency", "storage_modulus", "loss_modulus") + (("temperature",) if require_temperature else ())
               if r not in cols]
    shown = names if len(names) <= 30 else names[:30] + [f"... ({len(names)} columns)"]   # a bounded message
    if missing == ["temperature"]:
        raise ReadError(f"{p}: no temperature column among {shown}; a sweep needs one. If this is a master curve "
                        "over reduced frequency, read it with fricxr.io.read_master_curve.")
    if missing:
        raise ReadError(
            f"{p}: cannot find the column(s) {missing} among {shown}. Name them temperature, frequency, "
            "storage_modulus, loss_modulus (or T, f, E'/G', E''/G''), with a units row below the header.")
    return cols


def _deformation_from_names(names):
    """'tensile' for E (Young's), 'shear' for G, from the modulus column's name (``E'``, ``Re E``, ``log G'``)."""
    for n in names:
        n = re.sub(r"(?i)^\s*(log10|log|lg|ln)\b[\s(_]*", "", str(n).strip())
        n = re.sub(r"(?i)^\s*(re|im|real|imag)\b[\s(_]*", "", n).strip().lower()
        if n.startswith("e") or re.match(r"(young|tensile|elongation)", n):
            return "tensile"
        if n.startswith("g") or n.startswith("shear"):
            return "shear"
    return None


def _converted(p, names, cols, unit_of, given, data, logs=None, used=None):
    logs = logs or {}
    _columns.check_units_keys(given, ("frequency", "storage_modulus", "loss_modulus", "temperature", "modulus"),
                              names, p, "DMA reader")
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
        if what == "temperature" and np.any(v <= -273.15):
            rows = (np.flatnonzero(v <= -273.15)[:5] + 1).tolist()
            raise ReadError(f"{p}: temperature at or below absolute zero (-273.15 degC) in data row(s) {rows} "
                            f"(e.g. {float(v[v <= -273.15][0]):g} degC); check the temperature column and its unit "
                            "(a kelvin column needs 'K' in its name or units row).")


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


#: [Pa] a modulus above this is an instrument's fill value, no material's (diamond: 1.2e12 Pa)
MODULUS_FILL = 1e15


def _mask_moduli(p, e1, e2, temps, freqs):
    """NaN-mask negative, infinite or fill-value moduli (above :data:`MODULUS_FILL` Pa: 1e38 or 9.99e37 written
    for a missing point) with a DataQualityWarning; return a record of them."""
    masked = []
    e1, e2 = np.array(e1, float), np.array(e2, float)
    for name, arr in (("storage_modulus", e1), ("loss_modulus", e2)):
        bad = np.isinf(arr) | (arr < 0) | (arr > MODULUS_FILL)
        for idx in zip(*np.nonzero(bad)):
            v = arr[idx]
            rec = {"variable": name, "value": float(v) if np.isfinite(v) else str(v),
                   "reason": "negative" if v < 0 else ("infinite" if not np.isfinite(v) else "fill value")}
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
                      "a modulus must be finite, >= 0 and not a fill value (1e38, 9.99e37: above 1e15 Pa). The "
                      "values are kept in attrs['masked_points'].",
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
    _temperature_mismatch(p, blocks, attrs)
    if masked:
        attrs["masked_points"] = json.dumps(masked)
    ds = constructors.dma_sweep_dataset(temps, grid, e1, e2, deformation=meta["deformation"], attrs=attrs)
    ds["measured_temperature"] = (("temperature", "frequency"), tm,
                                  {"units": "degC", "long_name": schema.VARIABLES["measured_temperature"][1]})
    return ds
