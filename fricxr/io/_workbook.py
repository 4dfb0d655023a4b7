"""Workbooks (``.xlsx`` through openpyxl, ``.xls`` through xlrd) as the text the table readers parse.

A sheet becomes tab-separated rows, one per worksheet row, numbers written
exactly (``repr`` of the float), empty cells empty, so that the header, units
row, preamble and layout rules of the text readers apply unchanged.  The sheet
is the one given (``sheet=`` name or 0-based index), else the first sheet that
holds a table of numbers.  openpyxl is an optional extra
(``pip install "fricxr[xlsx]"``); formulas are read as the values the workbook
last computed (a workbook saved by a program that does not compute them reads
as empty cells, with a note).
"""

from __future__ import annotations

import datetime as _dt
import io
import math

from ..errors import ReadError
from . import _files

#: cells read per sheet at most (a sheet beyond this is not a measurement table)
MAX_CELLS = 5_000_000


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return repr(float(v)) if not (isinstance(v, float) and math.isnan(v)) else "NaN"
    if isinstance(v, (_dt.datetime, _dt.date, _dt.time)):
        return v.isoformat()
    return " ".join(str(v).split())


def _numbers(rows) -> int:
    return sum(isinstance(v, (int, float)) and not isinstance(v, bool) for r in rows for v in r)


def _xlsx_sheets(p):
    try:
        import openpyxl
    except ImportError:
        raise ReadError(f"{p}: is an .xlsx workbook; reading it needs the optional package openpyxl: "
                        "pip install 'fricxr[xlsx]' (or pip install openpyxl), or save the sheet as CSV.") from None
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")        # openpyxl's notes on styles and extensions
            wb = openpyxl.load_workbook(io.BytesIO(_files.read_bytes(p)), read_only=True, data_only=True)
    except Exception as exc:  # noqa: BLE001 - openpyxl raises many classes on damaged archives
        raise ReadError(f"{p}: cannot be read as an .xlsx workbook ({type(exc).__name__}: {exc}); the file is "
                        "truncated or damaged, copy or export it again.") from None

    def rows(name):
        out, cells = [], 0
        for r in wb[name].iter_rows(values_only=True):
            out.append(list(r))
            cells += len(r)
            if cells > MAX_CELLS:
                raise ReadError(f"{p}: sheet {name!r} has more than {MAX_CELLS} cells; not a measurement table.")
        return out
    return wb.sheetnames, rows


def _xls_sheets(p):
    from ._eplexor import _open_xls

    book = _open_xls(p)

    def rows(name):
        sh = book.sheet_by_name(name)
        out = []
        for i in range(sh.nrows):
            types, values = sh.row_types(i), sh.row_values(i)
            out.append([None if t == 0 else v for t, v in zip(types, values)])
        return out
    return book.sheet_names(), rows


def _text(table):
    lines = ["\t".join(_cell(v) for v in r).rstrip("\t") for r in table]
    while lines and not lines[-1].strip():
        lines.pop()
    return "\n".join(lines) + "\n"


def sheet_text(p, container: str, sheet=None, prefer=None) -> tuple[str, str]:
    """(tab-separated text of the chosen sheet, ``"xlsx sheet 'Name'"``).

    Without ``sheet``: the first sheet that holds a table of numbers and, when ``prefer`` (a function of
    the sheet's text) is given, that it accepts; else the first sheet with numbers.
    """
    names, rows = _xlsx_sheets(p) if container == "xlsx" else _xls_sheets(p)
    if sheet is not None:
        name = _chosen(p, names, sheet)
        text = _text(rows(name))
        if not text.strip():
            raise ReadError(f"{p}: sheet {name!r} is empty; pass sheet= naming the sheet with the data "
                            f"(sheets: {names}).")
        return text, f"{container} sheet {name!r}"
    first = None
    for name in names:
        table = rows(name)
        if _numbers(table) < 4:
            continue
        text = _text(table)
        if prefer is None or prefer(text):
            return text, f"{container} sheet {name!r}"
        first = first or (text, name)
    if first is None:
        raise ReadError(f"{p}: no sheet of the workbook holds a table of numbers (sheets: {names}); pass sheet= "
                        "naming the sheet with the data.")
    return first[0], f"{container} sheet {first[1]!r}"


def _chosen(p, names, sheet):
    if isinstance(sheet, int) and not isinstance(sheet, bool):
        if not 0 <= sheet < len(names):
            raise ReadError(f"{p}: sheet={sheet} is out of range; the workbook has {len(names)} sheet(s) {names} "
                            "(sheet= counts from 0).")
        return names[sheet]
    if isinstance(sheet, str) and sheet.strip().isdigit() and sheet not in names:
        return _chosen(p, names, int(sheet))
    if sheet not in names:
        raise ReadError(f"{p}: no sheet {sheet!r}; the workbook's sheets are {names}.")
    return sheet


def sheet_names(p, container: str) -> list:
    """The sheet names of a workbook."""
    return list((_xlsx_sheets(p) if container == "xlsx" else _xls_sheets(p))[0])
