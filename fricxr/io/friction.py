"""Reader of friction measurements: a CSV of sliding velocity and friction coefficient.

Optional columns ``filler`` [phr], ``sample`` (label such as S4K), ``substrate`` and
``condition`` ("wet"/"dry") become dimensions (``sample`` a label coordinate along
``filler``), as in the data model of :mod:`fricxr.schema` (kind ``"friction"``).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import DataQualityWarning, FricxrError, ReadError, SchemaError, UnitError
from . import _columns, _encoding, _files, _table, detect
from .options import ReadOptions
from ._conditions import preamble_conditions

_ALIASES = {
    "velocity": ("velocity", "v", "speed", "sliding_velocity", "sliding_speed", "vel", "velocity_m_s"),
    "mu": ("mu", "cof", "friction_coefficient", "friction", "coefficient_of_friction", "mu_measured", "μ", "µ",
           "friction_coeff", "coeff_of_friction"),
    "filler": ("filler", "filler_content", "phr", "silica", "filler_phr"),
    "sample": ("sample", "compound", "sample_name"),
    "substrate": ("substrate", "surface", "track"),
    "condition": ("condition", "lubrication", "wet_dry", "state"),
}
_CASE_DIMS = ("filler", "sample", "substrate", "condition")


#: largest friction coefficient a measured table is taken at face value for (simulate's bound, kernel.MU_BOUND)
MU_PLAUSIBLE = 10.0


def _with_preamble_conditions(ds, meta, lines=None, path=None):
    """Scalar ``temperature`` [degC] and ``pressure`` [Pa] coordinates from the preamble, when it states them once."""
    found = preamble_conditions(meta, lines)
    notes = [ds.attrs["reader_notes"]] if "reader_notes" in ds.attrs else []
    if found.get("not_understood"):
        said = "; ".join(found["not_understood"][:4])
        warnings.warn(f"{path}: the preamble names a test condition that was not understood ({said}); write it with "
                      "its unit (e.g. '20 °C', '293.15 K', '12.3 kPa', '0.2 MPa') or give temperature=/pressure= "
                      "to the fit.", DataQualityWarning, stacklevel=3)
        notes.append(f"condition(s) not understood in the preamble: {said}")
        ds.attrs["flag_condition_not_understood"] = 1
    for name, unit, long_name in (("temperature", "degC", "test temperature"), ("pressure", "Pa", "nominal pressure")):
        if name in found and name not in ds.coords:
            ds = ds.assign_coords({name: found[name]})
            ds[name].attrs = {"units": unit, "long_name": long_name,
                              "source": f"file preamble: {found[f'{name}_text']!r}"}
            notes.append(f"{long_name} {found[name]:g} {unit} from the preamble")
        elif f"{name}_ambiguous" in found:
            notes.append(f"the preamble states several values of the {long_name} "
                         f"({', '.join(f'{v:g}' for v in found[f'{name}_ambiguous'])} {unit}); none was taken")
    if notes:
        ds.attrs["reader_notes"] = "; ".join(notes)
    return ds


def read_friction(path, *, encoding: str | None = None, columns=None, velocity_unit: str | None = None,
                  log_velocity: bool | None = None, units: dict | None = None, aggregate: str | None = None,
                  delimiter: str = "auto", options=None, **layout) -> xr.Dataset:
    """Read a friction table into a ``friction`` Dataset.

    Parameters
    ----------
    path : str or path-like
        Text table with a header row (``velocity``, ``mu`` and optionally ``filler``,
        ``sample``, ``substrate``, ``condition``; a ``#`` comment line works too) and,
        under it, an optional units row (for example ``mm/s, 1, phr, , , ``).  A
        preamble before the table is kept in attrs (``meta_<key>``); a test
        temperature and a nominal pressure it states once (``temperature: 20 °C``,
        ``# dry, 20 °C, 12.3 kPa``) become the scalar coordinates ``temperature``
        [°C] and ``pressure`` [Pa], which :func:`fricxr.friction.fit` uses.
    encoding : str, optional
        Text encoding; detected when omitted.
    columns : sequence of str, optional
        Column names in file order for a headerless file (or replacing its header),
        e.g. ``['velocity', 'mu']`` or ``['log10 velocity', 'mu']``.
    velocity_unit : str, optional
        Unit of the velocity column (e.g. ``'mm/s'``, ``'km/h'``); overrides the file.
    log_velocity : bool, optional
        True: the velocity column holds log10 of the velocity (in ``velocity_unit``,
        default m/s); default: from the column name (``log10 v``, ``log v [m/s]``).
    units : dict, optional
        ``{'velocity': 'mm/s'}`` etc. when the file has no units row (overrides it).
    aggregate : {'mean'}, optional
        Repeated (case, velocity) rows raise an error by default; ``'mean'`` averages
        them and stores the count of each point in ``n_repeats``.
    options : fricxr.io.ReadOptions, optional
        The read options; ``format`` and ``sheet`` (of an ``.xlsx``/``.xls`` workbook, name or
        index from 0) may also be given as keywords.
    delimiter : str, optional

    Returns
    -------
    xarray.Dataset
        ``mu`` [1] over the case dims present and ``velocity`` [m/s]; NaN where a case
        was not measured at a velocity.

    Examples
    --------
    >>> import fricxr
    >>> dry = fricxr.io.read_friction(fricxr.datasets.path("lab_dry_friction"))   # log10 v column
    >>> dry.sizes["velocity"], float(dry["temperature"]), float(dry["pressure"])  # from the preamble
    (25, 20.0, 12300.0)
    """
    _columns.check_units_arg(units, "read_friction", "{'velocity': 'mm/s'}")
    if aggregate not in (None, "mean"):
        raise SchemaError(f"read_friction: aggregate={aggregate!r}; use aggregate='mean' to average repeated "
                          "(case, velocity) rows, or omit it to have them refused.")
    o = ReadOptions.of("read_friction", options, **layout)
    p = _files.check_path(path)
    det = detect.sniff(p, "friction", o.format)
    text, used = detect.read_text(det, encoding, o.sheet)
    sheet, used = (used, None) if det.container in ("xlsx", "xls") else (None, used)
    table = _read(p, text, delimiter, columns)
    names, unit_row, cols = table.names, table.units, _column_values(table)
    parsed = [_columns.parse_column(n) for n in names]
    keys = [k for k, _, _ in parsed]
    role = {}
    for r, aliases in _ALIASES.items():
        for a in aliases:
            if a in keys:
                role[r] = keys.index(a)
                break
    for need in ("velocity", "mu"):
        if need not in role:
            raise ReadError(f"{p}: no {need!r} column among {names}; name the columns velocity and mu "
                            "(optional: filler, sample, substrate, condition), or pass columns=['velocity', 'mu'].")
    _columns.check_units_keys(units, tuple(_ALIASES) + ("mu",), names, p, "read_friction")
    given = dict(units or {})
    if velocity_unit is not None:
        given["velocity"] = velocity_unit
    jv = role["velocity"]
    v_log = parsed[jv][2] if log_velocity is None else ("log10" if log_velocity else None)
    file_unit = (unit_row[jv] if unit_row else None) or parsed[jv][1]
    if v_log and not file_unit and "velocity" not in given:
        file_unit = "m/s"  # log10 v without a unit: m/s, as the schema
    try:
        v_unit = _columns.resolve_unit(names[jv], "velocity", file_unit, given, p, "m/s")
    except UnitError as exc:
        raise UnitError(f"{exc}{_encoding.encoding_hint(file_unit, used)}") from None
    v = _columns.unlog(_floats(p, cols[jv], names[jv], table), v_log)
    v = _units.to_canonical(v, v_unit, "m/s", what=f"{p}: velocity")
    conditions = [d.condition for d in map(_columns.describe_column, names)]
    mu_cols = [j for j, k in enumerate(keys) if k in _ALIASES["mu"]]
    if len(mu_cols) > 1 and (len({conditions[j] for j in mu_cols}) < len(mu_cols) or "condition" in role):
        raise ReadError(f"{p}: several friction columns {[names[j] for j in mu_cols]}; name them by condition "
                        "(mu_dry, mu_wet) or keep one and pass columns= to rename the others.")
    if len(mu_cols) > 1 or (conditions[role["mu"]] and "condition" not in role):
        mu_cols = mu_cols if len(mu_cols) > 1 else [role["mu"]]
    else:
        mu_cols = [role["mu"]]
    mus = []
    for jm in mu_cols:
        mu_unit = _columns.resolve_unit(names[jm], "mu", unit_row[jm] if unit_row else None, given, p, "1")
        mus.append(_units.to_canonical(_floats(p, cols[jm], names[jm], table), mu_unit, "1", what=f"{p}: mu"))
    bad = ~np.isfinite(v) | (v <= 0)
    if bad.any():
        rows = (np.flatnonzero(bad)[:5] + 1).tolist()
        raise ReadError(f"{p}: velocity missing, infinite or <= 0 in data row(s) {rows}; velocities must be positive"
                        + ("" if v_log else " (if the column holds log10 v, pass log_velocity=True)") + ".")
    mus = [_columns.mask_nonfinite(mu, "mu", p, where=lambda idx: [f"row {i[0] + 1}" for i in idx]) for mu in mus]
    case = {}
    for dim in _CASE_DIMS:
        if dim in role:
            raw = cols[role[dim]]
            if dim == "filler":
                unit = _columns.resolve_unit(names[role[dim]], "filler", unit_row[role[dim]] if unit_row else None,
                                      given or {"filler": "phr"}, p, "phr")
                case[dim] = _units.to_canonical(_floats(p, raw, names[role[dim]], table), unit, "phr",
                                                what=f"{p}: filler")
            else:
                vals = np.array([s.strip() for s in raw], dtype=object)
                if dim == "condition":
                    vals = np.array([s.lower() for s in vals], dtype=object)
                case[dim] = vals
    if conditions[mu_cols[0]] and "condition" not in role:
        # the condition stated in the friction column's name (mu_dry, μ wet): one block of rows per column
        n = v.size
        case = {d: np.concatenate([vals] * len(mu_cols)) for d, vals in case.items()}
        case["condition"] = np.array([conditions[j] for j in mu_cols for _ in range(n)], dtype=object)
        v = np.concatenate([v] * len(mu_cols))
    mu = np.concatenate(mus)
    ds = _grid(p, v, mu, case, aggregate)
    ds.attrs.update(source_format="csv", encoding=used)
    high = np.isfinite(mu) & (mu > MU_PLAUSIBLE)
    ds.attrs["flag_mu_implausible"] = int(high.any())
    if high.any():       # a percent column without its unit, or another quantity taken for mu
        warnings.warn(f"{p}: {int(high.sum())} friction coefficient(s) above {MU_PLAUSIBLE:g} (up to "
                      f"{float(np.max(mu[high])):.4g}); rubber friction stays below that. If the column is in percent "
                      "write 'mu (%)' or pass units={'mu': '%'}; check that the column is the friction coefficient.",
                      DataQualityWarning, stacklevel=2)
    ds.attrs.update(table.attrs())
    if conditions[mu_cols[0]] and "condition" not in role:
        ds.attrs["condition_from"] = "the friction column name(s) " + ", ".join(repr(names[j]) for j in mu_cols)
    if v_log:
        ds.attrs["velocity_column"] = f"{names[jv]} (log10 of the velocity in {v_unit}, converted)"
    ds = _with_preamble_conditions(ds, table.meta, table.preamble, p)
    try:
        schema.validate(ds, "friction")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    ds = schema.add_provenance(ds, "io.read_friction", source=p, parameters={
        "units": units, "aggregate": aggregate, "encoding": encoding, "velocity_unit": velocity_unit,
        "log_velocity": log_velocity, "columns": None if columns is None else list(columns), **o.given()})
    return detect.record(ds, det, layout="table", encoding=used, sheet=sheet, units=f"velocity {v_unit}")


def _read(p, text, delimiter, columns):
    table = _table.read_table(text, p, delimiter=delimiter, columns=columns, mixed=True)
    if len(table.names) < 2:
        raise ReadError(f"{p}: the header {table.names} has one column for the delimiter {table.delimiter!r}; "
                        "pass delimiter=',' or ';' or '\\t'.")
    return table


def _column_values(table):
    rows = table.cells()
    return [[r[j] for r in rows] for j in range(table.ncols)]


def _floats(p, cells, name, table=None):
    out = np.empty(len(cells))
    first = table.first_line if table is not None else 1
    for i, c in enumerate(cells):
        try:
            out[i] = _table.to_float(c)
        except ValueError:
            raise ReadError(f"{p}: data row {i + 1} (line {first + i}), column {name!r}: {c!r} is not a "
                            "number.") from None
    return out


def _grid(p, v, mu, case, aggregate):
    dims = [d for d in ("filler", "substrate", "condition") if d in case]
    sample_coord = None
    if "sample" in case:
        if "filler" in case:
            pairs = {}
            for f, s in zip(case["filler"], case["sample"]):
                if pairs.setdefault(float(f), s) != s:
                    raise SchemaError(f"{p}: filler {f:g} phr has two sample labels ({pairs[float(f)]!r}, {s!r}); "
                                      "each filler content needs one label.")
            sample_coord = pairs
        else:
            dims.insert(0, "sample")
    levels = {d: np.unique(case[d]) if d == "filler" else np.array(sorted(set(case[d])), dtype=object) for d in dims}
    vs = np.unique(v)
    shape = [levels[d].size for d in dims] + [vs.size]
    position = {d: {x: i for i, x in enumerate(levels[d])} for d in dims if d != "filler"}   # one lookup per row
    index = [np.searchsorted(levels[d], case[d]) if d == "filler" else
             np.array([position[d][x] for x in case[d]], dtype=np.int64) for d in dims] + [np.searchsorted(vs, v)]
    flat = np.ravel_multi_index(index, shape)
    counts = np.bincount(flat, minlength=int(np.prod(shape)))
    if counts.max() > 1 and aggregate != "mean":
        k = int(np.flatnonzero(counts > 1)[0])
        where = np.unravel_index(k, shape)
        desc = ", ".join(f"{d}={levels[d][i]}" for d, i in zip(dims, where[:-1]))
        raise SchemaError(f"{p}: the point ({desc + ', ' if desc else ''}velocity={vs[where[-1]]:.4g} m/s) appears "
                          f"{counts[k]} times; remove repeats or pass aggregate='mean'.")
    total = np.bincount(flat, weights=np.nan_to_num(mu), minlength=counts.size)
    valid = np.bincount(flat, weights=np.isfinite(mu).astype(float), minlength=counts.size)
    with np.errstate(invalid="ignore", divide="ignore"):
        values = np.where(valid > 0, total / np.where(valid > 0, valid, 1), np.nan).reshape(shape)
    coords = {"velocity": ("velocity", vs, {"units": "m/s", "long_name": schema.VARIABLES["velocity"][1]})}
    for d in dims:
        if d == "filler":
            coords[d] = (d, levels[d].astype(float), {"units": "phr", "long_name": schema.VARIABLES[d][1]})
        else:
            coords[d] = (d, levels[d].astype(str), {"long_name": schema.VARIABLES[d][1]})
    if sample_coord is not None:
        coords["sample"] = ("filler", np.array([sample_coord[float(f)] for f in levels["filler"]], dtype=str),
                            {"long_name": schema.VARIABLES["sample"][1]})
    ds = xr.Dataset({"mu": (tuple(dims) + ("velocity",), values,
                            {"units": "1", "long_name": schema.VARIABLES["mu"][1]})}, coords=coords)
    if counts.max() > 1:
        ds["n_repeats"] = (tuple(dims) + ("velocity",), counts.reshape(shape).astype("int32"),
                           {"units": "1", "long_name": "number of averaged repeats"})
    return ds


__all__ = ["read_friction"]
