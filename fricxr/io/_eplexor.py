"""Netzsch/Gabo Eplexor Excel workbooks: the exported data sheet, the header and the Shiftlist sheet."""

from __future__ import annotations

import re

import numpy as np

from .. import units as _units
from ..errors import ReadError
from . import _files, _table
from ._sweep import _check_coords_finite, _converted, _deformation_from_names, _dma_columns, _round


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
    cols = _dma_columns(p, names, unit_row=unit_row)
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
