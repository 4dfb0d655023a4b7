"""DMA columns and sweeps: column roles and aliases, unit conversion, the plain/long CSV layout and the
assembly of temperature blocks into one sweep Dataset.
"""

from __future__ import annotations

import json
import warnings

import numpy as np

from .. import constructors, schema
from .. import units as _units
from ..errors import DataQualityWarning, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _table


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


def _csv_blocks(p, text, units, resolution, fmt, columns=None, used=None):
    tables: list = []
    names, unit_row, data = _table.parse_table(text, p, columns=columns, table_out=tables)
    cols = _dma_columns(p, names)
    logs = _logs(names, cols)
    unit_of = {role: (unit_row[j] if unit_row else None) for role, j in cols.items()}
    meta = {"source_format": fmt, "deformation": _deformation_from_names([names[cols["storage_modulus"]]])}
    meta.update(tables[0].attrs())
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
    ds = constructors.dma_sweep_dataset(temps, grid, e1, e2, deformation=meta["deformation"], attrs=attrs)
    ds["measured_temperature"] = (("temperature", "frequency"), tm,
                                  {"units": "degC", "long_name": schema.VARIABLES["measured_temperature"][1]})
    return ds
