"""What a file cannot say about itself: one read-options object shared by the readers (:class:`ReadOptions`).

Each field is a keyword of the readers (``read_profile(path, dx=0.5e-3, x_unit='mm')``)
and a command-line flag of the same name (``--dx``, ``--x-unit``); the readers take
``options=ReadOptions(...)`` or the same fields as keywords (shorthands), and refuse
a field that does not describe their kind of file.  Every field left at its default
is inferred from the file where the file states it.
"""

from __future__ import annotations

import dataclasses
import math
import numbers

from ..errors import ReadError, SchemaError

#: the fields each reader takes (the others describe other kinds of files)
APPLIES = {
    "read_profile": ("format", "encoding", "columns", "x_unit", "y_unit", "height_unit", "dx", "nodata", "sheet",
                     "resample", "uniform_rtol", "trim_plates", "plate_threshold", "plate_buffer"),
    "read_topography": ("format", "encoding", "columns", "x_unit", "y_unit", "height_unit", "dx", "nodata", "sheet",
                        "resample", "uniform_rtol"),
    "read_dma": ("format", "encoding", "columns", "layout", "sheet"),
    "read_master_curve": ("format", "encoding", "columns", "sheet"),
    "read_shift_table": ("format", "encoding", "sheet"),
    "read_friction": ("format", "encoding", "columns", "sheet"),
    "read_psd": ("format", "encoding", "sheet"),
}

LAYOUTS = ("long", "wide")


def _meta(help_, flag=None):
    return {"help": help_, "flag": flag}


@dataclasses.dataclass(frozen=True)
class ReadOptions:
    """How to read a file, for what the file does not state (each field: a keyword and a flag of the same name).

    Attributes
    ----------
    format : str, optional
        Force the reader's format (``--format``); detected from the content when omitted.
    encoding : str, optional
        Text encoding (``--encoding``); detected when omitted.
    columns : sequence of str, optional
        Column names in file order (``--columns``) for a headerless file or one with an unusable header.
    x_unit, y_unit, height_unit : str, optional
        Units of the positions (x, y) and heights of profiles and maps (``--x-unit``, ``--y-unit``,
        ``--height-unit``); each axis its own, y defaults to the unit of x.
    dx : float or str, optional
        The sampling step of a profile of heights only: a number in ``x_unit`` (m without it) or a
        quantity such as ``'0.5 um'`` (``--dx``).  Overrides the file's.
    nodata : 'auto', None, float or sequence of float
        Values that mark undefined points, in the file's height unit (``--nodata``).  ``'auto'``
        (default): runs of one identical extreme value and known instrument codes (±1 inch, 1e38,
        9.99e37, -999999, the largest int16/int32 ...) are detected (:mod:`fricxr.io._nodata`);
        None or ``'off'``: no value is undefined; numbers: exactly these values.
    layout : {'long', 'wide'}, optional
        DMA tables: ``'wide'`` for one G'/G'' (E'/E'') column group per temperature with the
        temperatures in a row above the column names (``--layout``); detected when omitted.
    sheet : str or int, optional
        The sheet of a workbook (name, or index from 0) (``--sheet``); default: the first sheet with
        a table of numbers.
    resample : bool
        Interpolate a non-uniform profile or an irregular x, y, z map onto a uniform grid.
    uniform_rtol : float
        A grid counts as regular when no position deviates from x0 + i·dx (dx the mean step) by more
        than ``uniform_rtol * dx`` (profiles and maps alike; default 0.05).
    trim_plates, plate_threshold, plate_buffer
        CAPTIF profiles: the reference-plate trimming (see :func:`fricxr.io.read_profile`).
    """

    format: str | None = dataclasses.field(default=None, metadata=_meta("force the reader's format"))
    encoding: str | None = dataclasses.field(default=None, metadata=_meta("text encoding (default: detected)"))
    columns: tuple | None = dataclasses.field(default=None, metadata=_meta("column names in file order"))
    x_unit: str | None = dataclasses.field(default=None, metadata=_meta("unit of the x positions"))
    y_unit: str | None = dataclasses.field(default=None, metadata=_meta("unit of the y positions of a map"))
    height_unit: str | None = dataclasses.field(default=None, metadata=_meta("unit of the heights"))
    dx: float | str | None = dataclasses.field(default=None, metadata=_meta("sampling step of a heights-only profile"))
    nodata: object = dataclasses.field(default="auto", metadata=_meta("values that mark undefined points"))
    layout: str | None = dataclasses.field(default=None, metadata=_meta("'wide': one column group per temperature"))
    sheet: str | int | None = dataclasses.field(default=None, metadata=_meta("sheet of a workbook"))
    resample: bool = dataclasses.field(default=False, metadata=_meta("interpolate onto a uniform grid"))
    uniform_rtol: float = dataclasses.field(default=0.05, metadata=_meta("grid tolerance, in mean steps"))
    trim_plates: bool = dataclasses.field(default=True, metadata=_meta("CAPTIF: trim the reference plates"))
    plate_threshold: float = dataclasses.field(default=30.0, metadata=_meta("CAPTIF plate height [mm]"))
    plate_buffer: float = dataclasses.field(default=2.0, metadata=_meta("CAPTIF plate buffer [mm]"))

    def __post_init__(self):
        if self.columns is not None:
            if isinstance(self.columns, (str, bytes)) or not all(isinstance(c, str) for c in self.columns):
                shown = repr(self.columns) if len(repr(self.columns)) < 80 else repr(self.columns)[:77] + "..."
                raise ReadError(f"columns={shown} must be a list of column names (strings) in file order, e.g. "
                                "columns=['x', 'height'].")
            object.__setattr__(self, "columns", tuple(self.columns))
        for name in ("x_unit", "y_unit", "height_unit", "encoding", "format"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, str) or not v.strip()):
                raise SchemaError(f"{name}={v!r} must be a non-empty string (e.g. {name}='um').")
        if self.layout is not None and self.layout not in LAYOUTS:
            raise SchemaError(f"layout={self.layout!r}; use layout='wide' (one column group per temperature, the "
                              "temperatures in a row above the column names) or 'long', or omit it to detect it.")
        if self.dx is not None and not isinstance(self.dx, str):
            if not isinstance(self.dx, numbers.Real) or isinstance(self.dx, bool) or not (
                    math.isfinite(self.dx) and self.dx > 0):
                raise SchemaError(f"dx={self.dx!r} must be a positive step (a number in x_unit, or e.g. '0.5 um').")
        if not isinstance(self.uniform_rtol, numbers.Real) or not 0 <= self.uniform_rtol < 0.5:
            raise SchemaError(f"uniform_rtol={self.uniform_rtol!r}; give a fraction of a step in [0, 0.5).")
        if self.sheet is not None and (isinstance(self.sheet, bool) or not isinstance(self.sheet, (str, int))):
            raise SchemaError(f"sheet={self.sheet!r}; give the sheet's name or its index from 0.")

    @classmethod
    def of(cls, reader: str, options=None, **given) -> "ReadOptions":
        """``options`` (a ReadOptions, a dict or None) updated with the keywords ``given`` that are not None.

        Raises SchemaError for a keyword that is no field, or a field that does not describe the
        files of ``reader`` (:data:`APPLIES`).
        """
        if options is None:
            base = cls()
        elif isinstance(options, cls):
            base = options
        elif isinstance(options, dict):
            base = cls.of(reader, None, **options)
        else:
            raise SchemaError(f"{reader}: options={options!r} must be a fricxr.io.ReadOptions (or a dict of its "
                              "fields).")
        fields = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(given) - fields)
        if unknown:
            raise SchemaError(f"{reader}: unexpected keyword(s) {unknown}; the read options are "
                              f"{sorted(APPLIES[reader])}.")
        set_ = {k: v for k, v in given.items() if v is not None or k == "nodata"}   # nodata=None: keep every value
        out = dataclasses.replace(base, **set_) if set_ else base
        foreign = [f.name for f in dataclasses.fields(cls) if f.name not in APPLIES[reader]
                   and getattr(out, f.name) != f.default]
        if foreign:
            raise SchemaError(f"{reader}: {', '.join(f'{k}=' for k in foreign)} does not describe the files this "
                              f"reader reads (its options: {sorted(APPLIES[reader])}); leave it out.")
        return out

    def given(self) -> dict:
        """The fields that differ from their defaults (for the provenance)."""
        return {f.name: (list(v) if isinstance(v, tuple) else v) for f in dataclasses.fields(self)
                if (v := getattr(self, f.name)) != f.default}


__all__ = ["ReadOptions", "APPLIES", "LAYOUTS"]
